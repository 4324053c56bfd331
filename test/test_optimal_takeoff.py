"""The optimal CTO and RTO: converged, every constraint met, re-flown, mesh-converged."""

import numpy as np
import pytest

import spec
from tiltrotor_advisor.optimal.optimizer import optimizer
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.optimal.case import solve_case
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

P = Parameters()
TOL = 1e-6


@pytest.fixture(scope="module")
def cto():
    return solve_case("cto", TakeoffProcedure(), P)


@pytest.fixture(scope="module")
def rto():
    return solve_case("rto", TakeoffProcedure(), P)


def _path_constraints_hold(result, governor="off"):
    """(31)-(33) and the governor band of section 10 at every point, with the spec's numbers."""
    tr = result.trajectory
    low, high = spec.ROTOR_SPEED_RATIO[governor]
    pitch_low, pitch_high = spec.PITCH_RANGE_DEG
    assert np.all((tr["pitch_deg"] >= pitch_low - TOL) & (tr["pitch_deg"] <= pitch_high + TOL))  # (31)
    omega = tr["rotor_speed_rad_s"] / spec.ROTOR_SPEED_RAD_S
    assert np.all((omega >= low - TOL) & (omega <= high + TOL))
    assert np.all(tr["height_ft"] >= -TOL)
    ct_sigma = tr["thrust_coefficient"] / spec.SOLIDITY  # (32)
    ct_low, ct_high = spec.CT_OVER_SIGMA_RANGE
    assert np.all((ct_sigma >= ct_low - TOL) & (ct_sigma <= ct_high + TOL))
    assert np.all(np.abs(tr["stick_in"]) <= spec.STICK_MAX_IN + TOL)
    nacelle_low, nacelle_high = spec.NACELLE_RANGE_DEG
    assert np.all((tr["nacelle_deg"] >= nacelle_low - TOL) & (tr["nacelle_deg"] <= nacelle_high + TOL))
    # (33): rates between points (the control states are linear inside each interval); tau = 0.01 Omega0 t
    dt = np.diff(tr.time_s)
    dtau = dt * spec.ROTOR_SPEED_RAD_S / 100
    assert np.all(np.abs(np.diff(tr["nacelle_deg"])) / dt <= spec.NACELLE_RATE_DEG_S + 1e-5)
    assert np.all(np.abs(np.diff(tr["stick_in"] / spec.STICK_MAX_IN)) / dtau <= spec.STICK_RATE_LIMIT + 1e-5)
    return tr


def test_nominal_cto_is_optimal_and_meets_every_constraint(cto):
    result = cto
    assert result.status == "optimal"
    end = result.terminal
    # (35) binds: the least runway climbs to exactly the screen height (more height costs distance)
    assert spec.CTO_HEIGHT_FT - TOL <= end["height_ft"] <= spec.CTO_HEIGHT_FT + 1e-4
    assert end["climb_rate_fpm"] >= spec.CTO_CLIMB_RATE_FPM - 1e-4  # (36), not binding governor off
    for key in ["w_dot_ft_s2", "u_dot_ft_s2", "pitch_rate_deg_s", "q_dot_deg_s2"]:  # (37)-(40)
        assert abs(end[key]) < 1e-6, key
    assert end["omega_dot_rad_s2"] >= -1e-6  # (41)
    tr = _path_constraints_hold(result)
    # the thrust limit (32) holds; since issue 17's model changes (K_ind 1.10, the profile drag rising with blade
    # loading) it no longer binds: the continuation pulls hard (C_T/sigma 0.153 measured) but short of 0.17
    loading = tr["thrust_coefficient"].max() / spec.SOLIDITY
    assert 0.12 < loading < spec.CT_OVER_SIGMA_RANGE[1] - 1e-3
    assert 600 < result.runway_ft < 800
    assert result.runway_ft == pytest.approx(result.trajectory["distance_ft"][-1])


def test_nominal_rto_is_optimal_and_meets_every_constraint(rto):
    result = rto
    assert result.status == "optimal"
    end = result.terminal
    assert abs(end["height_ft"]) < TOL  # (43)
    assert 0.0 < end["touchdown_speed_ft_s"] <= spec.RTO_TOUCHDOWN_SPEED_FT_S + TOL  # (44)
    # (45) and the upper limit of (46) bind: the least runway lands as steeply and as nose-high as allowed
    assert end["sink_rate_ft_s"] == pytest.approx(spec.RTO_SINK_RATE_FT_S, abs=1e-5)
    assert end["pitch_deg"] == pytest.approx(spec.RTO_PITCH_RANGE_DEG[1], abs=1e-5)
    assert end["nacelle_deg"] >= spec.RTO_NACELLE_MIN_DEG - TOL  # (47)
    tr = _path_constraints_hold(result)
    assert tr["pitch_deg"].max() == pytest.approx(spec.PITCH_RANGE_DEG[1], abs=1e-5)  # the flare reaches (31)
    # the RTO starts from a gentle and a hard flare (issue 17): from the gentle one alone the nominal RTO ended in
    # another local optimum, a dive that touched down fast and braked long, while the engines had to deliver all
    # of P_a.  With the power fraction (issue 24) both reach the same flare (docs/results.md)
    starts = {s["start"]: s for s in result.starts}
    assert set(starts) == {"profile guess", "profile guess, hard flare"}
    assert all(s["status"] == "optimal" and abs(s["runway_ft"] - result.runway_ft) < 0.5 for s in starts.values())
    # the engines deliver less than P_a in the flare (ode.py): the fraction falls below 1 and never under its floor
    fraction = result.trajectory["power_fraction"]
    assert fraction[0] == 1.0 and P.power_fraction_min - 1e-6 <= fraction.min() < 0.9
    assert end["touchdown_speed_ft_s"] < 20.0  # the slow-touchdown flare
    braking = end["touchdown_speed_ft_s"] ** 2 / (2 * spec.BRAKING_G * spec.GRAVITY_FT_S2)  # (42)
    assert end["braking_distance_ft"] == pytest.approx(braking)
    assert result.runway_ft == pytest.approx(end["touchdown_distance_ft"] + braking)


def test_the_paper_findings_hold_for_the_nominal_case(cto, rto):
    assert rto.runway_ft > cto.runway_ft  # RTO needs more runway than CTO
    omega = rto.trajectory["rotor_speed_rad_s"] / spec.ROTOR_SPEED_RAD_S
    low, high = spec.GOVERNOR_OFF_ROTOR_SPEED_RATIO  # the RTO touches both rotor-speed limits: the upper one
    # exactly; the lower one, since issue 17, within 1 % (with issue 24's power fraction 0.780 at 13,000, 14,000
    # and 15,000 lb; docs/results.md)
    assert omega.max() == pytest.approx(high, abs=1e-6)
    assert low - 1e-6 <= omega.min() <= low + 0.01


def test_resimulation_of_the_optimal_controls_agrees(cto, rto):
    for result in (cto, rto):
        assert result.max_resimulation_error_ft < 2.0  # measured: below 1e-3 ft
        assert abs(result.resimulation["final_x_ft"] - result.trajectory["distance_ft"][-1]) < 2.0


def test_warm_start_from_its_own_solution_takes_few_iterations(cto):
    again = solve_case("cto", TakeoffProcedure(), P, warm=cto.warm)
    assert again.status == "optimal" and again.iterations <= 5
    assert again.runway_ft == pytest.approx(cto.runway_ft, abs=1e-3)


def test_parameters_change_without_rebuilding_the_solver(cto):
    before = optimizer("cto", "radau", 20)
    heavier = solve_case("cto", TakeoffProcedure(), P.with_values(k_ind=1.2), warm=cto.warm)
    assert optimizer("cto", "radau", 20) is before
    assert heavier.status == "optimal" and heavier.runway_ft > cto.runway_ft


def test_mesh_doubling_changes_the_runway_by_less_than_a_foot(cto, rto):
    for problem, result in (("cto", cto), ("rto", rto)):
        fine = solve_case(problem, TakeoffProcedure(), P, nodes=41, warm=None)
        assert fine.status == "optimal"
        assert abs(fine.runway_ft - result.runway_ft) < 1.0, problem


def _ends_at_its_terminal_point(result):
    """The published trajectory's last point is the end point the terminal constraints bind."""
    trajectory, end = result.trajectory, result.terminal
    names = [name for name in ("height_ft", "pitch_deg", "nacelle_deg", "airspeed_kn") if name in end]
    assert len(names) >= 3
    for name in names:
        assert trajectory[name][-1] == pytest.approx(end[name], rel=1e-12, abs=1e-9), name
    assert trajectory.time_s[0] == 0.0
    assert trajectory.time_s[-1] == pytest.approx(result.final_time_s, rel=1e-12)


def test_paper_transcription_converges_for_the_nominal_cto():
    result = solve_case("cto", TakeoffProcedure(), P, nodes=21, transcription="paper")
    assert result.status == "optimal"
    assert result.terminal["height_ft"] == pytest.approx(spec.CTO_HEIGHT_FT, abs=1e-4)
    assert result.max_resimulation_error_ft < 2.0
    _ends_at_its_terminal_point(result)


def test_the_trajectories_end_at_their_terminal_points(cto, rto):
    _ends_at_its_terminal_point(cto)
    _ends_at_its_terminal_point(rto)


def test_governor_on_holds_rotor_speed_in_its_band():
    result = solve_case("cto", TakeoffProcedure(), P, governor="on")
    assert result.status == "optimal"
    tr = _path_constraints_hold(result, "on")
    omega = tr["rotor_speed_rad_s"] / spec.ROTOR_SPEED_RAD_S  # the band's lower edge binds as the rotor slows
    assert omega.min() == pytest.approx(spec.GOVERNOR_ON_ROTOR_SPEED_RATIO[0], abs=1e-6)
    # (36) holds; since issue 17 it no longer binds (the one-engine margin at 45-50 kn grew from 37 to 172 hp:
    # 406 ft/min measured at the screen height, docs/results.md) and (35) alone ends the climb
    assert result.terminal["climb_rate_fpm"] > spec.CTO_CLIMB_RATE_FPM + 50.0
    assert result.terminal["height_ft"] == pytest.approx(spec.CTO_HEIGHT_FT, abs=1e-4)


def test_both_transcriptions_default_to_the_papers_21_nodes():
    from tiltrotor_advisor.optimal.transcription import make_transcription
    assert make_transcription("radau").intervals == make_transcription("paper").intervals == 20  # MODEL.md 11
    assert (make_transcription("radau", 8).intervals, make_transcription("paper", 30).intervals) == (8, 30)
    with pytest.raises(ValueError, match="transcription 'euler' is not one of radau, paper"):
        make_transcription("euler")


@pytest.mark.parametrize("name", ["radau", "paper"])
def test_the_first_guess_samples_the_profile_where_each_variable_lives(name):
    """Radau: states at the collocation points after the start, controls at each interval's end; the paper's
    transcription: states at the nodes after the start, controls (constant on an interval) at its start."""
    from tiltrotor_advisor.optimal.transcription import make_transcription
    transcription = make_transcription(name, 4)
    states, controls, final_time = transcription.guess(lambda fractions: np.tile(fractions, (10, 1)), 3.0)
    ends = np.arange(5) / 4
    if name == "radau":
        assert np.allclose(states, np.tile(transcription.node_fractions()[1:], (7, 1)))
        assert np.allclose(controls, np.tile(ends[1:], (3, 1)))
    else:
        assert np.allclose(states, np.tile(ends[1:], (7, 1)))
        assert np.allclose(controls, np.tile(ends[:-1], (3, 1)))
    assert final_time.tolist() == [3.0]


def test_ipopt_expecting_infeasibility_proves_the_envelope_edge_and_keeps_the_optima_inside_it():
    """The envelope sweep's CTO at 15,000 lb (governor on, 40 kn, failure at lift-off, 10 kn tailwind) ran
    IPOPT out of its 3,000 iterations on every mesh; told to expect an infeasible problem (case.py's last try)
    IPOPT proves it infeasible.  25 lb lighter the CTO exists (3,774 ft, the runway rising without bound towards
    the edge), and the same options find the same optimum as the default ones."""
    opt = optimizer("cto", "radau", 20)
    procedure = TakeoffProcedure(liftoff_speed_kn=40.0, failure_height_ft=0.0)

    def solve(weight_lb, **options):
        params = P.with_values(weight_lb=weight_lb, wind_kn=-10.0)
        return opt.solve(initial_condition(procedure, params), params, "on", check=False, **options)[0]

    assert solve(15000.0, expect_infeasible=True).status == "infeasible"
    inside, inside_expecting = solve(14975.0), solve(14975.0, expect_infeasible=True)
    assert inside.status == inside_expecting.status == "optimal"
    assert inside_expecting.runway_ft == pytest.approx(inside.runway_ft, abs=0.01)
    assert inside.runway_ft > 3000.0
