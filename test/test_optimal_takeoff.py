"""The optimal CTO and RTO: converged, every constraint met, re-flown, mesh-converged."""

import numpy as np
import pytest

from tiltrotor_advisor.optimal_takeoff import GOVERNOR_BOUNDS, optimizer
from tiltrotor_advisor.parameters import Parameters
from tiltrotor_advisor.solve import solve_case
from tiltrotor_advisor.takeoff import TakeoffProcedure

P = Parameters()
TOL = 1e-6


@pytest.fixture(scope="module")
def cto():
    return solve_case("cto", TakeoffProcedure(), P, with_warm=True)


@pytest.fixture(scope="module")
def rto():
    return solve_case("rto", TakeoffProcedure(), P, with_warm=True)


def _path_constraints_hold(result, governor="off"):
    tr = {k: np.array(v) for k, v in result["trajectory"].items()}
    low, high = GOVERNOR_BOUNDS[governor]
    assert np.all(np.abs(tr["theta_deg"]) <= 40 + TOL)  # (31)
    assert np.all(tr["omega_rad_s"] >= low * 61.68 - TOL) and np.all(tr["omega_rad_s"] <= high * 61.68 + TOL)
    assert np.all(tr["h_ft"] >= -TOL)
    ct_sigma = tr["thrust_coefficient"] / P.solidity  # (32)
    assert np.all(ct_sigma >= 0.0001 - TOL) and np.all(ct_sigma <= 0.17 + TOL)
    assert np.all(np.abs(tr["stick_in"]) <= 5 + TOL)
    assert np.all((tr["nacelle_deg"] >= -TOL) & (tr["nacelle_deg"] <= 95 + TOL))
    # (33): rates between points (the control states are linear inside each interval)
    dt = np.diff(tr["time_s"])
    assert np.all(np.abs(np.diff(tr["nacelle_deg"])) / dt <= 7.5 + 1e-5)
    assert np.all(np.abs(np.diff(tr["stick_in"] / 5)) / (dt * 61.68 / 100) <= 0.5 + 1e-5)


def test_nominal_cto_is_optimal_and_meets_every_constraint(cto):
    result, _ = cto
    assert result["status"] == "optimal"
    end = result["terminal"]
    assert end["height_ft"] >= 35 - TOL  # (35)
    assert end["climb_rate_fpm"] >= 100 - 1e-4  # (36)
    for key in ["w_dot_ft_s2", "u_dot_ft_s2", "pitch_rate_deg_s", "q_dot_deg_s2"]:  # (37)-(40)
        assert abs(end[key]) < 1e-6, key
    assert end["omega_dot_rad_s2"] >= -1e-6  # (41)
    _path_constraints_hold(result)
    assert 600 < result["runway_ft"] < 800
    assert result["runway_ft"] == pytest.approx(result["trajectory"]["x_ft"][-1])


def test_nominal_rto_is_optimal_and_meets_every_constraint(rto):
    result, _ = rto
    assert result["status"] == "optimal"
    end = result["terminal"]
    assert abs(end["height_ft"]) < TOL  # (43)
    assert end["touchdown_speed_ft_s"] <= 100 + TOL  # (44)
    assert end["sink_rate_ft_s"] <= 10 + TOL  # (45)
    assert -5 - TOL <= end["pitch_deg"] <= 10 + TOL  # (46)
    assert end["nacelle_deg"] >= 60 - TOL  # (47)
    _path_constraints_hold(result)
    braking = end["touchdown_speed_ft_s"] ** 2 / (2 * 0.2 * 32.174)
    assert result["runway_ft"] == pytest.approx(end["touchdown_distance_ft"] + braking)


def test_the_paper_findings_hold_for_the_nominal_case(cto, rto):
    assert rto[0]["runway_ft"] > cto[0]["runway_ft"]  # RTO needs more runway than CTO
    omega = np.array(rto[0]["trajectory"]["omega_rad_s"]) / 61.68  # the RTO touches both rotor-speed limits
    assert omega.max() > 1.10 - 1e-4 and omega.min() < 0.78 + 1e-4


def test_resimulation_of_the_optimal_controls_agrees(cto, rto):
    for result, _ in (cto, rto):
        assert result["max_resimulation_error_ft"] < 2.0  # measured: below 1e-3 ft
        assert abs(result["resimulation"]["final_x_ft"] - result["trajectory"]["x_ft"][-1]) < 2.0


def test_warm_start_from_its_own_solution_takes_few_iterations(cto):
    result, warm = cto
    again = solve_case("cto", TakeoffProcedure(), P, warm=warm)
    assert again["status"] == "optimal" and again["iterations"] <= 5
    assert again["runway_ft"] == pytest.approx(result["runway_ft"], abs=1e-3)


def test_parameters_change_without_rebuilding_the_solver(cto):
    before = optimizer("cto", "radau", 20)
    heavier = solve_case("cto", TakeoffProcedure(), P.with_values(k_ind=1.2), warm=cto[1])
    assert optimizer("cto", "radau", 20) is before
    assert heavier["status"] == "optimal" and heavier["runway_ft"] > cto[0]["runway_ft"]


def test_mesh_doubling_changes_the_runway_by_less_than_a_foot(cto, rto):
    for kind, (result, _) in (("cto", cto), ("rto", rto)):
        fine = solve_case(kind, TakeoffProcedure(), P, nodes=41, warm=None)
        assert fine["status"] == "optimal"
        assert abs(fine["runway_ft"] - result["runway_ft"]) < 1.0, kind


def test_paper_transcription_converges_for_the_nominal_cto():
    result = solve_case("cto", TakeoffProcedure(), P, nodes=21, transcription="paper")
    assert result["status"] == "optimal"
    assert result["terminal"]["height_ft"] >= 35 - TOL
    assert result["max_resimulation_error_ft"] < 2.0


def test_governor_on_holds_rotor_speed_in_its_band():
    result = solve_case("cto", TakeoffProcedure(), P, governor="on")
    assert result["status"] == "optimal"
    _path_constraints_hold(result, "on")
