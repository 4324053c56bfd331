"""Issue 24: one verification of every solved trajectory (tiltrotor_advisor/optimal/verification.py).

An answer that does not re-fly is not optimal: its status is ``unverified``, it is never a runway, and the
verification says why.  Each rule of the verification is shown failing on a solution made wrong on purpose,
and the light RTO that used to fly behind brake release is shown to re-fly.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.model.states import DISTANCE
from tiltrotor_advisor.optimal import verification
from tiltrotor_advisor.optimal.case import solve_case
from tiltrotor_advisor.optimal.optimizer import optimizer
from tiltrotor_advisor.optimal.ode import SCALE
from tiltrotor_advisor.optimal.resimulation import reflight
from tiltrotor_advisor.optimal.verification import RESIMULATION_TOLERANCE_FT, verify
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure


@lru_cache(maxsize=None)
def nominal(problem: str):
    """(optimizer, unpacked solution, NLP parameter vector, CaseResult) of the nominal case."""
    params = Parameters()
    result = solve_case(problem, TakeoffProcedure(), params)
    opt = optimizer(problem, "radau", 20)
    parameters = opt.nlp_inputs(result.initial, params, with_guess=False)["p"]
    return opt, opt.unpack(result.warm["x"]), parameters, result


@pytest.mark.parametrize("problem", ["cto", "rto"])
def test_the_nominal_answers_are_verified_and_both_integrators_agree(problem):
    opt, values, parameters, result = nominal(problem)
    assert result.status == "optimal" and result.verification["verified"], result.verification
    assert result.verification["reasons"] == []
    reference = reflight(opt.transcription, values, parameters, "cvodes")
    fast = reflight(opt.transcription, values, parameters, "rk4")
    assert np.max(np.abs(fast.flown[5:7] - reference.flown[5:7])) < 1e-3  # height and distance, ft
    fast_verdict = verify(opt, values, parameters, Parameters(), "off", integrator="rk4")
    assert fast_verdict.verified and fast_verdict.max_resimulation_error_ft < 0.1


def test_a_path_that_does_not_re_fly_is_caught():
    """The nominal CTO's controls flown by an aircraft 1,500 lb heavier than the optimizer's: off its path."""
    opt, values, parameters, _ = nominal("cto")
    params = Parameters()
    heavier = opt.nlp_inputs(initial_condition(TakeoffProcedure(), params),
                             replace(params, weight_lb=params.weight_lb + 1500), with_guess=False)["p"]
    heavier[:10] = parameters[:10]  # the same start, a heavier aircraft flying it
    verdict = verify(opt, values, heavier, params, "off")
    assert not verdict.verified
    assert verdict.max_resimulation_error_ft > RESIMULATION_TOLERANCE_FT
    assert any("off the optimizer's path" in reason for reason in verdict.reasons), verdict.reasons
    assert any("(35)" in reason or "(36)" in reason for reason in verdict.reasons), verdict.reasons


def test_a_limit_left_on_the_re_flown_path_is_caught():
    """The governor-off RTO trades rotor speed; judged against the governor-on band it leaves its limit."""
    opt, values, parameters, _ = nominal("rto")
    verdict = verify(opt, values, parameters, Parameters(), "on")
    assert not verdict.verified
    assert any(reason.startswith("rotor_speed_rad_s") for reason in verdict.reasons), verdict.reasons


def test_a_path_behind_brake_release_is_caught():
    """The nominal RTO moved 1,000 ft back (start and optimizer's states alike): x < 0 on the re-flown path."""
    opt, values, parameters, _ = nominal("rto")
    moved = parameters.copy()
    moved[DISTANCE] -= 1000.0 / SCALE[DISTANCE]
    shifted = [values[0].copy(), *values[1:]]
    shifted[0][DISTANCE] -= 1000.0 / SCALE[DISTANCE]
    verdict = verify(opt, shifted, moved, Parameters(), "off")
    assert any(reason.startswith("behind brake release") for reason in verdict.reasons), verdict.reasons
    assert verdict.max_resimulation_error_ft < RESIMULATION_TOLERANCE_FT  # only that rule fails


def test_an_optimum_that_fails_verification_is_unverified_and_never_a_runway(monkeypatch):
    """With a tolerance no re-flight meets, IPOPT's optimum is reported ``unverified``, with no runway."""
    monkeypatch.setattr(verification, "RESIMULATION_TOLERANCE_FT", 1e-12)
    result = solve_case("rto", TakeoffProcedure(), Parameters(), starts="profile")
    assert result.solver_status == "Solve_Succeeded"
    assert result.status == "unverified" and not result.optimal
    assert result.runway_ft is None and result.final_time_s is None
    assert result.unconverged_runway_ft > 0
    assert result.verification["verified"] is False and result.verification["reasons"]
    assert result.to_json()["verification"]["tolerance_ft"] == 1e-12  # the tolerance it was judged by


def test_the_light_rto_never_touches_down_behind_brake_release():
    """Issue 24: at 12,000 lb the RTO climbed, flew backwards and touched down 1,580 ft behind brake release
    (885 ft re-simulation error), reported optimal.  The ground-speed path constraint (x' >= 0 wherever the ODE is
    imposed, transcription.py) forbids that path; the answer re-flies."""
    result = solve_case("rto", TakeoffProcedure(), replace(Parameters(), weight_lb=12000.0))
    assert result.status == "optimal", (result.status, result.verification)
    assert result.max_resimulation_error_ft < RESIMULATION_TOLERANCE_FT
    distance = np.asarray(result.trajectory["distance_ft"])
    assert np.all(np.diff(distance) >= -0.01)  # never backwards (x' >= 0 at the points, hovering between)
    assert distance[-1] == pytest.approx(distance.max())
    assert result.runway_ft >= distance.max()


def test_a_light_fast_rto_that_does_not_re_fly_on_the_default_mesh_is_refined_and_verified():
    """Issue 24: at 10,000 lb with a 50 kn lift-off the failure at 10 ft gives a 14 s RTO whose 21-node
    optimum re-flies 3.75 ft off (every start); on twice the intervals, from itself, it re-flies within 1 ft.
    The default mesh's answer is not passed off: the refined one is the answer and says so."""
    procedure = TakeoffProcedure(liftoff_speed_kn=50.0, failure_height_ft=10.0)
    result = solve_case("rto", procedure, Parameters().with_values(weight_lb=10000.0))
    coarse = [s for s in result.starts if s["start"] != result.start]
    assert coarse and all(s["status"] == "unverified" for s in coarse)
    assert result.status == "optimal" and "refined to 41 nodes" in result.start
    assert result.inputs["nodes"] == 21 and result.inputs["mesh_nodes"] == 41
    assert result.verification["verified"] and result.max_resimulation_error_ft < RESIMULATION_TOLERANCE_FT
    assert len(result.trajectory) == 1 + 40 * 3  # the refined mesh's points
    assert len(result.warm["x"]) == len(solve_case("rto", procedure, Parameters().with_values(
        weight_lb=10000.0), starts="profile", check=False).warm["x"])  # the warm start stays the 21-node one


def test_the_rtos_ground_speed_path_constraint_covers_every_collocation_point():
    assert optimizer("cto", "radau", 20).n_ground_speeds == 0  # the CTO never turns back (problems.FORWARD_ONLY)
    for problem in ("rto",):
        opt = optimizer(problem, "radau", 20)
        assert opt.n_ground_speeds == 20 * opt.transcription.degree
        _, _, g_low, g_high = opt.bounds(Parameters(), "off", 1.0)
        rows = slice(opt.n_equalities + opt.n_rate_constraints,
                     opt.n_equalities + opt.n_rate_constraints + opt.n_ground_speeds)
        assert np.all(g_low[rows] == 0.0) and np.all(np.isinf(g_high[rows]))


ENVELOPE_CORNERS = [  # (weight lb, governor, lift-off speed kn, failure height ft, wind kn): bench/envelope_verification.py
    (16000.0, "on", 50.0, 35.0, 20.0),  # heavy, governed, fast, high, into a strong headwind
    (13000.0, "off", 30.0, 0.0, -10.0),  # a slow lift-off with a tailwind
]


@pytest.mark.parametrize("weight, governor, liftoff, height, wind", ENVELOPE_CORNERS)
def test_the_envelope_corners_are_verified_or_not_possible(weight, governor, liftoff, height, wind):
    """The small version of the envelope sweep: no answer is a runway unless it re-flies within 2 ft, keeps
    its limits and meets its terminal requirements on the re-flown path."""
    procedure = TakeoffProcedure(liftoff_speed_kn=liftoff, failure_height_ft=height)
    params = Parameters().with_values(weight_lb=weight, wind_kn=wind)
    for problem in ("cto", "rto"):
        result = solve_case(problem, procedure, params, governor=governor)
        assert result.status in ("optimal", "unverified", "infeasible", "failed")
        if result.status == "optimal":
            assert result.verification["verified"] and result.verification["reasons"] == []
            assert result.max_resimulation_error_ft <= RESIMULATION_TOLERANCE_FT
            assert result.runway_ft >= max(result.trajectory["distance_ft"]) - 1e-6
        else:
            assert result.runway_ft is None
