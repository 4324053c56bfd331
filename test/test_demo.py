"""`tiltrotor demo` end to end: three node processes over real DDS, a bag, its analysis, and rosbags."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

import reference_answers
from tiltrotor_advisor.launch import ros_environment

REFERENCE = reference_answers.stored()["groups"]["demo"]["answers"]


def _demo(tmp_path: Path, *options: str) -> dict:
    command = reference_answers.demo_command(tmp_path / "bags", tmp_path / "out", *options)
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, env=ros_environment())
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout)


def _is_the_reference_answer(result: dict, label: str) -> None:
    """The run's decision and runway are the reference answers (test/reference_answers.json)."""
    problems = reference_answers.differences("demo", {label: REFERENCE[label]},
                                             {label: reference_answers.demo_answers(result)})
    assert not problems, "\n".join(problems)


def _read_with_rosbags(bag: str) -> dict:
    counts, state_times, answered = {}, set(), set()
    with AnyReader([Path(bag)]) as reader:
        for connection, _, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)  # every message decodes, custom types too
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
            if connection.topic == "/tiltrotor/state":
                state_times.add(message.time_s)
            elif connection.topic == "/tiltrotor/advisory":
                answered.add(message.state_time_s)
    counts["states_without_advisory"] = len(state_times - answered)
    return counts


def test_the_10_ft_demo_authenticated_continues_as_without_and_the_bag_shows_every_message_signed(tmp_path):
    """The demo's own scenario (an engine failure at 10 ft), every node with one key (issue 16): the takeoff
    is the reference answer flown without a key (test/reference_answers.py flies it so) to its 0.01 ft, every
    recorded state, advisory and reference authenticates and is in sequence; with another key none does; a key
    others can read is refused.  (One run for both: the ground-roll demo below flies without a key.)"""
    from tiltrotor_advisor.security.keys import write_key
    key = write_key(tmp_path / "auth.key")
    result = _demo(tmp_path, *reference_answers.DEMO_RUNS["failure_at_10ft"], "--auth-key-file", str(key))
    _is_the_reference_answer(result, "failure_at_10ft")
    decision, runway = result["decision"], result["runway"]
    assert decision["detected"]["action"] == "CONTINUE"
    assert result["decision"]["active_reference"]["source"] == "REPLANNED"
    assert runway["kind"] == "CTO" and runway["used_ft"] == pytest.approx(runway["planned_ft"], abs=5.0)
    assert 650.0 < runway["planned_ft"] < 800.0
    assert result["tracking"]["height_ft"]["max_abs"] < 2.0
    assert result["advisory_status"]["INPUT_REJECTED"] == 0 and result["advisory_status"]["INPUT_INVALID"] == 0
    assert (tmp_path / "out" / "demo.png").stat().st_size > 10_000
    counts = _read_with_rosbags(result["run"]["bag"])
    assert counts["/tiltrotor/state"] == result["recording"]["states"] > 300
    assert counts["/tiltrotor/reference/active"] == 1 and counts["states_without_advisory"] == 0
    assert all(code == 0 for code in result["run"]["exit_codes"].values())

    auth = result["authentication"]
    assert auth["all_authentic"], auth
    topics = auth["topics"]
    for topic in ("/tiltrotor/state", "/tiltrotor/advisory", "/tiltrotor/reference/cto", "/tiltrotor/reference/rto",
                  "/tiltrotor/reference/active"):
        assert topics[topic]["messages"] > 0 and topics[topic]["authentic"] == topics[topic]["messages"], topic
    recorder_log = Path(result["run"]["logs"]["recorder"]).read_text()
    summary = next(line for line in recorder_log.splitlines() if line.startswith("recorder: authentication:"))
    assert "/tiltrotor/state" in summary and not re.search(r" [1-9][0-9]* not", summary), summary

    other = write_key(tmp_path / "other.key")
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "analyze", result["run"]["bag"],
                           "--auth-key-file", str(other), "--json"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    forged = json.loads(done.stdout)["authentication"]
    assert not forged["all_authentic"] and all(c["authentic"] == 0 for c in forged["topics"].values())
    other.chmod(0o644)
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "analyze", result["run"]["bag"],
                           "--auth-key-file", str(other)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "readable by group or others" in done.stderr and str(other) in done.stderr


def test_demo_rejects_a_failure_on_the_ground_roll_before_the_tdp(tmp_path):
    result = _demo(tmp_path, *reference_answers.DEMO_RUNS["failure_on_the_ground_roll_at_150ft"])
    _is_the_reference_answer(result, "failure_on_the_ground_roll_at_150ft")
    assert result["decision"]["detected"]["action"] == "REJECT"
    assert result["decision"]["detected"]["past_tdp"] is False
    runway = result["runway"]
    assert runway["kind"] == "RTO" and runway["used_ft"] == pytest.approx(runway["planned_ft"], abs=2.0)
    counts = _read_with_rosbags(result["run"]["bag"])
    assert counts["/tiltrotor/state"] == result["recording"]["states"] and counts["states_without_advisory"] == 0


def test_demo_bad_input_exits_2_before_starting_anything(tmp_path):
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "demo", "--runway-available", "-5",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "-5" in done.stderr and "above 0" in done.stderr
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "demo", "--weight", "20000",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "20000" in done.stderr and "16000" in done.stderr
    assert not (tmp_path / "out" / "logs").exists()


def test_private_domains_are_drawn_from_the_slice_given_and_a_bad_slice_is_named(monkeypatch):
    from tiltrotor_advisor.launch import DOMAIN_IDS_VARIABLE, private_domain_ids
    monkeypatch.setenv(DOMAIN_IDS_VARIABLE, "150-154")
    assert private_domain_ids() == range(150, 155)
    assert {int(ros_environment()["ROS_DOMAIN_ID"]) for _ in range(50)} <= set(range(150, 155))
    assert ros_environment(7)["ROS_DOMAIN_ID"] == "7"
    assert ros_environment()["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    for bad in ("150", "160-150", "200-300", "a-b"):
        monkeypatch.setenv(DOMAIN_IDS_VARIABLE, bad)
        with pytest.raises(ValueError, match=f"TILTROTOR_DOMAIN_IDS = '{bad}' is not valid: LOW-HIGH, 0 <= LOW <= "
                                             "HIGH <= 232"):
            private_domain_ids()
