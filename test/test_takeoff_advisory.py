"""The advisor's core (no ROS): plan, advice for a failure now, re-plan from the actual state, fallback."""

import math
import pickle

import numpy as np
import pytest

import spec
from spec import KNOT_FT_S as KNOT_TO_FT_S
from tiltrotor_advisor.optimal.decision import ground_rto_runway_ft, FailureCase
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.advisory.planner_process import PlannerProcess, warm_up_request
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
from tiltrotor_advisor.advisory.plan import (CONTINUE, REJECT, advise, braking_trajectory,
                                                compute_plan, fallback, invalid_fields, plan_key, replan)


@pytest.fixture(scope="module")
def plan_folder(tmp_path_factory):
    return tmp_path_factory.mktemp("plans")


@pytest.fixture(scope="module")
def plan(plan_folder):
    return compute_plan(Parameters(), cache_folder=plan_folder)


def test_plan_is_cached_on_disk_keyed_by_the_parameters(plan, plan_folder):
    assert not plan.from_cache  # computed afresh in this module's own folder
    again = compute_plan(Parameters(), cache_folder=plan_folder)
    assert again.from_cache and again.key == plan.key
    assert again.decision == plan.decision
    assert plan_key(Parameters().with_values(weight_lb=14100.0), TakeoffProcedure(), "off") != plan.key
    assert plan_key(Parameters(), TakeoffProcedure(), "on") != plan.key
    assert plan_key(Parameters().with_assignments(["k_ind=1.2"]), TakeoffProcedure(), "off") != plan.key
    pickle.dumps(plan.summary())  # crosses the process boundary


def test_advice_follows_the_tdp_rule(plan):
    summary = plan.summary()
    tdp = summary["decision"]["tdp"]
    before = advise(summary, tdp["distance_ft"] - 1.0, 1000.0)
    at = advise(summary, tdp["distance_ft"], 1000.0)
    after = advise(summary, tdp["distance_ft"] + 1.0, 1000.0)
    assert (before.action, at.action, after.action) == (REJECT, REJECT, CONTINUE)
    assert not at.past_tdp and after.past_tdp
    # at an analysed climb point the runway required is that point's
    entry = next(e for e in summary["curve"] if e["phase"] == "climb" and e["height_ft"] == 10.0)
    advice = advise(summary, entry["failure_distance_ft"], 1000.0)
    assert advice.cto_runway_required_ft == pytest.approx(entry["cto_runway_ft"])
    assert advice.rto_runway_required_ft == pytest.approx(entry["rto_runway_ft"])
    assert advice.cto_margin_ft == pytest.approx(1000.0 - entry["cto_runway_ft"])
    # between two points: between their values
    a, b = summary["curve"][-3], summary["curve"][-2]
    middle = advise(summary, 0.5 * (a["failure_distance_ft"] + b["failure_distance_ft"]), 1000.0)
    low, high = sorted([a["rto_runway_ft"], b["rto_runway_ft"]])
    assert low <= middle.rto_runway_required_ft <= high


def test_cto_not_possible_is_nan_not_a_number_made_up(plan):
    summary = plan.summary()
    impossible = [e for e in summary["curve"] if e["cto_status"] != "optimal"]
    assert impossible, "the nominal analysis has ground points where no CTO is possible"
    advice = advise(summary, impossible[0]["failure_distance_ft"], 1000.0)
    assert math.isnan(advice.cto_runway_required_ft) and math.isnan(advice.cto_margin_ft)


def test_invalid_fields_name_the_value_and_the_range():
    # the nominal failure state (MODEL.md section 6: 10 ft, 425 ft, 44 kn in the 8 deg climb)
    good = {"w_ft_s": 1.0, "u_ft_s": 74.0, "pitch_deg": 8.7, "pitch_rate_deg_s": 0.0, "rotor_speed_rad_s": 61.68,
            "height_ft": 10.0, "distance_ft": 425.0, "airspeed_kn": 43.9, "thrust_lb": 7700.0, "stick_in": 0.4,
            "nacelle_deg": 70.0, "power_available_hp": 2150.0, "power_required_hp": 2150.0}
    assert invalid_fields(good) == []
    assert any("rotor_speed_rad_s missing" in p for p in invalid_fields({**good, "rotor_speed_rad_s": None}))
    bad = dict(good, height_ft=math.nan, airspeed_kn=math.inf, pitch_deg=80.0)
    problems = invalid_fields(bad)
    assert any("height_ft" in p and "not finite" in p for p in problems)
    assert any("airspeed_kn" in p for p in problems)
    assert any("pitch_deg = 80" in p and "-45 to 45" in p for p in problems)


def test_replan_from_the_failure_state_reproduces_the_analysis(plan):
    """A failure exactly at an analysed point: the re-plan, from the state before the delay, finds that runway."""
    params, procedure = Parameters(), TakeoffProcedure()
    entry = next(e for e in plan.curve if e["phase"] == "climb" and e["height_ft"] == 10.0)
    for action, kind in ((CONTINUE, "cto"), (REJECT, "rto")):
        result = replan(plan, warm_up_request(procedure, params, action, 100))
        assert result.kind == kind and result.status == "optimal"
        assert result.runway_required_ft == pytest.approx(entry[f"{kind}_runway_ft"], abs=0.5)
        assert result.start_time_s == pytest.approx(entry[kind]["failure_point"]["time_s"] + spec.PILOT_DELAY_S)
        assert result.iterations < 30  # warm from the neighbouring analysed solution


def test_replan_that_fails_says_so_and_fallback_is_labelled(plan):
    request = warm_up_request(TakeoffProcedure(failure_height_ft=12.0), Parameters(), REJECT, 1)
    result = replan(plan, request)
    assert result.status == "failed" and result.trajectory is None and result.runway_required_ft is None
    backup = fallback(plan, request, "the re-plan failed")
    assert backup.status == "optimal" and backup.trajectory and "fallback" in backup.detail
    assert backup.runway_required_ft == plan.reference(plan.nearest(request.state[6]), "rto")["runway_required_ft"]


def test_ground_rejection_is_the_delay_and_braking_of_the_decision_analysis():
    params, procedure = Parameters(), TakeoffProcedure()
    speed_kn, distance = 30.0, 200.0
    braking = braking_trajectory(distance, speed_kn * KNOT_TO_FT_S, params, procedure.acceleration_g,
                                 params.pilot_delay_s)
    case = FailureCase("ground", procedure, distance, 0.0, speed_kn)
    assert braking["runway_ft"] == pytest.approx(ground_rto_runway_ft(case, procedure, params))
    assert braking["x_ft"][-1] == pytest.approx(braking["runway_ft"]) and braking["u_ft_s"][-1] == pytest.approx(0.0)
    assert np.all(np.diff(braking["x_ft"]) >= 0)


def test_planner_process_answers_a_replan():
    planner = PlannerProcess(Parameters())
    try:
        kind, summary = planner.receive(300.0)
        assert kind == "plan", summary
        planner.send(warm_up_request(TakeoffProcedure(failure_height_ft=10.0), Parameters(), CONTINUE, 100))
        kind, result = planner.receive(60.0)
        assert kind == "replanned" and result["status"] == "optimal" and result["kind"] == "cto"
        assert result["runway_required_ft"] == pytest.approx(
            next(e for e in summary["curve"] if e["height_ft"] == 10.0 and e["phase"] == "climb")["cto_runway_ft"],
            abs=0.5)
    finally:
        planner.close()
    assert not planner.process.is_alive()
