"""Issue 14 over DDS: `tiltrotor demo --actual ...`, the three nodes as processes, an aircraft that differs from
the one the advisor was told.  The advisor must read the aircraft, not assume the plan."""

import json
import subprocess

import pytest

import reference_answers
from tiltrotor_advisor.launch import ros_environment
from tiltrotor_advisor.recording.bag_reader import read_bag
from test_demo import _is_the_reference_answer

RUNWAY_FT = 1000.0


def _demo(tmp_path, *options):
    """In lockstep (simulated time): each what-if answer is used its fixed simulated latency after its state,
    whatever the load (issue 23: at a real-time factor of 4 under load the advisory had said 932 ft for a CTO
    that used 754)."""
    command = reference_answers.demo_command(tmp_path / "bags", tmp_path / "out", *options)
    done = subprocess.run(command, capture_output=True, text=True, timeout=900, env=ros_environment())
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout)


def test_slow_acceleration_with_a_ground_failure_past_the_nominal_tdp_distance_is_rejected(tmp_path):
    """0.15 g instead of 0.2 g, failure at 320 ft (33 kn; the nominal TDP is at 287 ft but 36 kn): REJECT,
    and the aircraft stops within the runway."""
    label = "slower_0.15g_failure_on_the_ground_at_320ft"
    result = _demo(tmp_path, *reference_answers.DEMO_RUNS[label])
    _is_the_reference_answer(result, label)
    stood = result["decision"]["at_failure"]
    assert 300.0 < result["decision"]["failure"]["distance_ft"] < 325.0
    assert result["decision"]["failure"]["airspeed_kn"] < result["decision"]["past_tdp"]["tdp_speed_kn"] \
        if result["decision"]["past_tdp"] else True
    assert stood["advised_action"] == "REJECT" and result["decision"]["detected"]["action"] == "REJECT"
    assert stood["rto_source"] == "ANALYTIC"
    assert stood["measured_acceleration_g"] == pytest.approx(0.15, abs=0.005)
    assert stood["performance"] == "BELOW_PLAN"
    runway = result["runway"]
    assert runway["kind"] == "RTO" and runway["used_ft"] < RUNWAY_FT
    assert runway["used_ft"] == pytest.approx(stood["rto_runway_required_ft"], abs=10.0)
    assert result["run"]["actual"] == {"acceleration_g": 0.15}


def test_heavier_than_configured_is_flagged_before_the_failure_and_the_action_is_possible(tmp_path):
    """1,000 lb heavier than the advisor's 14,000 lb, failure at 10 ft: PERFORMANCE_BELOW_PLAN before the failure,
    the what-if on the estimated aircraft, and the action taken one its what-if says is possible."""
    label = "heavier_15000lb_failure_at_10ft"
    result = _demo(tmp_path, *reference_answers.DEMO_RUNS[label])
    _is_the_reference_answer(result, label)
    stood = result["decision"]["at_failure"]
    assert stood["performance"] == "BELOW_PLAN" and stood["whatif_uses_estimate"]
    assert stood["estimated_weight_lb"] == pytest.approx(15000.0, rel=0.03)
    action = stood["advised_action"].lower()
    problem = "cto" if action == "continue" else "rto"
    assert stood[f"{problem}_source"] == "WHATIF"
    assert stood[f"{problem}_runway_required_ft"] is not None
    assert stood[f"{problem}_runway_required_ft"] <= RUNWAY_FT
    assert result["decision"]["detected"]["action"] == stood["advised_action"]
    # flagged before the failure: the advisories of the ground roll already say so
    recording = read_bag(result["run"]["bag"])
    advisories, codes = recording.advisories, recording.codes
    below = codes.value(codes.performance, "BELOW_PLAN")
    failure_time = result["decision"]["failure"]["time_s"]
    flagged = advisories["state_time_s"][advisories["performance"] == below]
    assert flagged.size and flagged.min() < failure_time - 5.0
    runway = result["runway"]
    assert runway["used_ft"] == pytest.approx(stood[f"{problem}_runway_required_ft"], rel=0.03)
