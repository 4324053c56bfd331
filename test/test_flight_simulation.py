"""The closed-loop takeoff simulation (simulation/): procedure, delay, references, braking, inputs.

The CTO and RTO references are the nominal optimal solutions (optimal.case.solve_case); with the compiled model
cached that is about a second each, the first run on a machine compiles for a few tens of seconds.
"""

import math
import time
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

import spec
from spec import BRAKING_G, GRAVITY_FT_S2, KNOT_FT_S as KNOT_TO_FT_S
from tiltrotor_advisor.optimal.decision import failure_cases, ground_rto_runway_ft
from tiltrotor_advisor.model.trajectory import REQUIRED, Trajectory
from tiltrotor_advisor.simulation.nominal import FailureTrigger
from tiltrotor_advisor.simulation.reference import FlightReference
from tiltrotor_advisor.simulation.takeoff_simulation import TakeoffSimulation
from tiltrotor_advisor.model.parameters import ParameterError, Parameters
from tiltrotor_advisor.optimal.case import solve_case
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure, failure_point
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
from tiltrotor_advisor.takeoff.procedure import GroundRejection

DT = 0.02  # the node's 50 Hz


def _speed(state):
    return math.hypot(state[0], state[1])


def _run(sim, report=None, limit_s=40.0):
    """Step to the end; hand the reference over when the engine fails, as the advisor would.

    Returns the compute time of each step (s).
    """
    times, handed_over = [], report is None
    while not sim.state.done and sim.state.time_s < limit_s:
        started = time.perf_counter()
        sim.step(DT)
        times.append(time.perf_counter() - started)
        if not handed_over and "failure" in sim.events:
            start_s = sim.events["failure"]["time_s"] + sim.params.pilot_delay_s
            sim.set_reference(FlightReference(report.problem, start_s, report.runway_ft, report.trajectory))
            handed_over = True
    return np.array(times)


@pytest.fixture(scope="module")
def references():
    procedure, params = TakeoffProcedure(), Parameters()
    return {kind: solve_case(kind, procedure, params, check=False) for kind in ("cto", "rto")}


def test_without_failure_the_path_is_the_procedure():
    procedure, params = TakeoffProcedure(), Parameters()
    sim = TakeoffSimulation(params, procedure)
    phases, worst = [], 0.0
    while not sim.state.done:
        s = sim.step(DT)
        phases.append(s.phase)
        speed = _speed(s.state)
        if s.phase == "ground_roll":  # failure_point with V_L = this speed: ground run and time to it
            assert s.state[5] == 0.0 and s.engine_status == (0, 0)
            _, _, t, run = failure_point(replace(procedure, liftoff_speed_kn=speed / KNOT_TO_FT_S,
                                                 failure_height_ft=0.0))
            worst = max(worst, abs(run - s.state[6]), abs(t - s.time_s) * speed)
        else:  # failure_point at this height: distance, speed and time
            distance, v, t, _ = failure_point(replace(procedure, failure_height_ft=s.state[5]))
            worst = max(worst, abs(distance - s.state[6]), abs(v - speed), abs(t - s.time_s) * v)
            assert abs(s.flight_path_angle_deg - procedure.climb_angle_deg) < 1e-6
    assert worst < 1e-6
    liftoff = sim.events["liftoff"]
    distance, speed, time_s, _ = failure_point(replace(procedure, failure_height_ft=0.0))
    assert abs(liftoff["x_ft"] - distance) < 0.5 and abs(liftoff["speed_kn"] * KNOT_TO_FT_S - speed) < 1e-6
    assert abs(liftoff["time_s"] - time_s) < 1e-9
    assert list(dict.fromkeys(phases)) == ["ground_roll", "climb", "climb_out"]
    assert s.done and abs(s.state[5] - 50.0) < 1e-9  # the run ends at 50 ft
    assert abs(s.power_required_hp - s.power_available_hp) < 1e-9 < s.power_required_hp


def test_delay_after_a_failure_at_10_ft_ends_at_the_initial_condition():
    params = Parameters()
    initial = initial_condition(TakeoffProcedure(), params)
    sim = TakeoffSimulation(params, failure=FailureTrigger(height_ft=10.0, engine=0))
    while "delay_end" not in sim.events:
        s = sim.step(DT)
        if "failure" in sim.events:
            assert s.engine_status == (1, 0) and s.phase == "pilot_delay"
    assert abs(sim.events["failure"]["x_ft"] - initial.failure.distance_ft) < 1e-9
    end = np.array(sim.events["delay_end"]["state"])
    error = np.abs(end - np.array(initial.state))
    assert error[5] < 0.1 and error[6] < 0.1 and error[0] < 0.05 and error[1] < 0.05  # ft, ft/s
    assert error.max() < 1e-6  # in fact: the same DAE, RK4 at 100 Hz against IDAS at 1e-10
    assert abs(sim.events["delay_end"]["control"][0] - initial.control[0]) < 1e-3
    s = sim.step(DT)  # no reference: the delay's controls are held, the integration goes on
    assert s.waiting_for_reference and s.phase == "pilot_delay" and s.time_since_failure_s > 1.0
    assert s.control[1:] == pytest.approx(initial.control[1:])


def test_flying_the_optimal_cto_tracks_it_to_the_screen(references):
    report = references["cto"]
    sim = TakeoffSimulation(Parameters(), failure=FailureTrigger(height_ft=10.0))
    times = _run(sim, report)
    s = sim.state
    assert s.done and s.phase == "climb_out" and "screen" in sim.events
    assert s.state[5] == pytest.approx(35.0) and sim.ground_contacts == 0
    print(f"\nCTO tracking {sim.tracking}; runway {sim.runway_used_ft:.2f} ft, reference {report.runway_ft:.2f} ft"
          f"\nstep({DT}): mean {times.mean() * 1e3:.3f} ms, max {times.max() * 1e3:.3f} ms over {len(times)} steps")
    assert sim.tracking["max_height_error_ft"] < 0.5 and sim.tracking["max_distance_error_ft"] < 0.5
    assert abs(sim.runway_used_ft - report.runway_ft) < 2.0


def test_flying_the_optimal_rto_stops_where_it_planned(references):
    report = references["rto"]
    sim = TakeoffSimulation(Parameters(), failure=FailureTrigger(height_ft=10.0))
    times = _run(sim, report)
    s = sim.state
    touchdown = sim.events["touchdown"]
    print(f"\nRTO tracking {sim.tracking}; stop {sim.runway_used_ft:.2f} ft, reference {report.runway_ft:.2f} ft; "
          f"touchdown sink {touchdown['sink_rate_ft_s']:.2f} ft/s"
          f"\nstep({DT}): mean {times.mean() * 1e3:.3f} ms, max {times.max() * 1e3:.3f} ms over {len(times)} steps")
    assert s.done and s.phase == "stopped" and _speed(s.state) < 1e-9 and s.state[5] == 0.0
    assert sim.tracking["max_height_error_ft"] < 0.5 and sim.tracking["max_distance_error_ft"] < 0.5
    assert abs(sim.runway_used_ft - report.runway_ft) < 2.0
    braking = sim.runway_used_ft - touchdown["x_ft"]
    assert braking == pytest.approx(touchdown["ground_speed_ft_s"] ** 2 / (2 * BRAKING_G * GRAVITY_FT_S2))


def test_the_rto_is_flown_with_its_power_fraction_and_not_without_it(references):
    """Issue 24: the optimal RTO lowers the engines' power in the flare (the power fraction, optimal/ode.py);
    the simulator delivers that share of P_a.  The same controls with the engines at all of P_a (the
    trajectory without the column, as a reference recorded before it) put the surplus into the rotor: it
    overspeeds past the governor-off band (1.14 Omega0 measured, the band ends at 1.10)."""
    report = references["rto"]
    fraction = report.trajectory["power_fraction"]
    assert fraction.min() < 0.9
    sim = TakeoffSimulation(Parameters(), failure=FailureTrigger(height_ft=10.0))
    shares, handed_over = [], False
    while not sim.state.done and sim.state.time_s < 60.0:
        shares.append(sim.step(DT).power_fraction)
        if not handed_over and "failure" in sim.events:
            start_s = sim.events["failure"]["time_s"] + sim.params.pilot_delay_s
            sim.set_reference(FlightReference("rto", start_s, report.runway_ft, report.trajectory))
            handed_over = True
    assert min(shares) == pytest.approx(fraction.min(), abs=0.02) and shares[0] == 1.0
    without = Trajectory(report.trajectory.time_s, {name: report.trajectory[name] for name in report.trajectory.names
                                                    if name != "power_fraction"})
    assert np.all(without.power_fractions() == 1.0)
    full_power = TakeoffSimulation(Parameters(), failure=FailureTrigger(height_ft=10.0))
    _run(full_power, SimpleNamespace(problem="rto", runway_ft=report.runway_ft, trajectory=without))
    assert abs(sim.runway_used_ft - report.runway_ft) < 2.0 and sim.tracking["max_rotor_speed_error_rad_s"] < 0.5
    assert full_power.tracking["max_rotor_speed_error_rad_s"] > 2.0  # 4.2 rad/s measured: the overspeed


def test_with_the_governor_on_the_governed_cto_is_flown_too():
    procedure, params = TakeoffProcedure(), Parameters()
    report = solve_case("cto", procedure, params, governor="on", check=False)
    sim = TakeoffSimulation(params, procedure, FailureTrigger(height_ft=10.0), governor="on")
    _run(sim, report)
    assert sim.state.phase == "climb_out" and abs(sim.runway_used_ft - report.runway_ft) < 2.0
    omega = sim.state.state[4] / spec.ROTOR_SPEED_RAD_S
    assert 0.997 < omega < 1.003 and sim.tracking["max_rotor_speed_error_rad_s"] < 0.05


@pytest.mark.parametrize("decision", ["reject", None])
def test_ground_roll_rejection_stops_where_the_decision_analysis_says(decision):
    procedure, params = TakeoffProcedure(), Parameters()
    case = next(c for c in failure_cases(procedure) if c.phase == "ground" and c.speed_kn == 36.0)
    sim = TakeoffSimulation(params, procedure, FailureTrigger(distance_ft=case.distance_ft))
    if decision:
        sim.set_decision(decision)
    phases = []
    while not sim.state.done:
        phases.append(sim.step(DT).phase)
    assert list(dict.fromkeys(phases)) == ["ground_roll", "pilot_delay", "braking", "stopped"]
    assert abs(sim.runway_used_ft - ground_rto_runway_ft(case, procedure, params)) < 1.0
    assert bool(sim.notes) == (decision is None)  # no decision: rejected, and said so
    # the advisor's picture of the same braking run (what it publishes for a ground rejection)
    failure = sim.events["failure"]
    rejection = GroundRejection(failure["x_ft"], failure["speed_kn"] * KNOT_TO_FT_S, procedure.acceleration_g,
                                params.pilot_delay_s)
    assert rejection.runway_ft == pytest.approx(sim.runway_used_ft)
    assert rejection.trajectory(params)["distance_ft"][-1] == pytest.approx(sim.runway_used_ft)
    sim.set_reference(FlightReference("rto", sim.events["delay_end"]["time_s"], rejection.runway_ft,
                                      rejection.trajectory(params)))  # accepted; never flown in the air


def test_ground_roll_continuation_lifts_off_at_the_failure_speed():
    procedure, params = TakeoffProcedure(), Parameters()
    case = next(c for c in failure_cases(procedure) if c.phase == "ground" and c.speed_kn == 36.0)
    initial = initial_condition(case.procedure, params)  # the decision analysis' ground CTO start
    sim = TakeoffSimulation(params, procedure, FailureTrigger(time_s=case.speed_kn * KNOT_TO_FT_S
                                                              / (procedure.acceleration_g * GRAVITY_FT_S2)))
    sim.set_decision("continue")
    while "delay_end" not in sim.events:
        sim.step(DT)
    assert sim.events["failure"]["h_ft"] == 0.0 and sim.events["failure"]["decision"] == "continue"
    assert np.abs(np.array(sim.events["delay_end"]["state"]) - np.array(initial.state)).max() < 1e-6


def test_a_finished_run_stays_finished():
    sim = TakeoffSimulation(Parameters(), failure=FailureTrigger(distance_ft=100.0))
    sim.set_decision("reject")
    while not sim.state.done:
        sim.step(0.5)  # long steps are split into control periods
    final = sim.state
    assert sim.step(DT) == final and final.phase == "stopped"


@pytest.mark.parametrize("make, fragment", [
    (lambda: TakeoffSimulation(Parameters(weight_lb=20000.0)), "weight_lb = 20000 lb is outside its valid range"),
    (lambda: TakeoffSimulation(Parameters(), TakeoffProcedure(climb_angle_deg=30.0)),
     "climb_angle_deg = 30.0 deg is outside its valid range 2 to 20 deg"),
    (lambda: TakeoffSimulation(Parameters(), governor="auto"), "governor = 'auto' is not valid: one of off, on"),
    (lambda: TakeoffSimulation(Parameters(), failure=FailureTrigger(height_ft=60.0)),
     "failure height_ft = 60.0 ft is outside its valid range 0 to 50 ft"),
    (lambda: TakeoffSimulation(Parameters(), failure=FailureTrigger(time_s=-1.0)),
     "failure time_s = -1.0 s is outside its valid range 0 to"),
    (lambda: TakeoffSimulation(Parameters(), failure=FailureTrigger(time_s=5.0, height_ft=5.0)),
     "sets time_s and height_ft: set at most one"),
    (lambda: TakeoffSimulation(Parameters(), failure=FailureTrigger(engine=2)), "failure engine = 2 is not valid"),
])
def test_bad_setup_is_rejected(make, fragment):
    with pytest.raises(ParameterError) as error:
        make()
    assert fragment in str(error.value)


LEVEL = Trajectory([0.0, 1.0], {name: [0.0, 0.0] for name in REQUIRED})  # a valid trajectory to misuse


@pytest.fixture(scope="module")
def simulation():
    return TakeoffSimulation(Parameters(), failure=FailureTrigger(height_ft=10.0))


@pytest.mark.parametrize("call, fragment", [
    (lambda s: s.step(0.0), "step dt_s = 0.0 s is outside its valid range (0, 1] s"),
    (lambda s: s.step(float("nan")), "step dt_s = nan s"),
    (lambda s: s.set_decision("abort"), "decision = 'abort' is not valid: one of continue, reject"),
    (lambda s: s.set_reference({"kind": "cto"}), "reference must be a FlightReference, got dict"),
    (lambda s: s.set_reference(FlightReference("landing", 12.5, 700.0, LEVEL)),
     "reference problem = 'landing' is not valid: one of cto, rto"),
    (lambda s: s.set_reference(FlightReference("cto", None, 700.0, LEVEL)),
     "reference start_time_s = None must be a finite number"),
    (lambda s: s.set_reference(FlightReference("cto", 12.5, 700.0, {"time_s": [0.0, 1.0]})),
     "reference trajectory must be a Trajectory, got dict"),
    (lambda s: FlightReference("rto", 12.5, 700.0, Trajectory(LEVEL.time_s, {
        **{name: LEVEL[name] for name in LEVEL.names}, "power_fraction": np.full(len(LEVEL), 1.5)})),
     "reference power_fraction from 1.5 to 1.5 is outside its valid range [0, 1]"),
    (lambda s: Trajectory([0.0, 1.0], {"w_ft_s": [0.0, 0.0]}), "trajectory lacks u_ft_s, pitch_deg"),
    (lambda s: Trajectory([0.0, 0.0], {name: [0.0, 0.0] for name in REQUIRED}),
     "trajectory time_s must start at 0 and increase strictly"),
    (lambda s: Trajectory([0.0, 1.0], {**{name: [0.0, 0.0] for name in REQUIRED}, "height_ft": [0.0, math.nan]}),
     "trajectory height_ft hold non-finite values"),
])
def test_bad_calls_are_rejected(simulation, call, fragment):
    with pytest.raises(ParameterError) as error:
        call(simulation)
    assert fragment in str(error.value)
