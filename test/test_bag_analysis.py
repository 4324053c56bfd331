"""Offline analysis of recorded runs, on synthetic rosbag2 MCAP bags with known numbers."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

from tiltrotor_advisor.recording.analysis_figure import analysis_figure
from tiltrotor_advisor.recording.analysis_text import summary_text
from tiltrotor_advisor.recording.bag_analysis import analyze
from tiltrotor_advisor.recording.bag_reader import read_bag
import spec

MSG_DIR = Path(__file__).resolve().parents[1] / "msg_defs" / "tiltrotor_msgs" / "msg"
WALL0_NS = 1_700_000_000 * 10**9  # wall clock at brake release
DT = 0.02
LATENCY_NS = [1_000_000 + 100_000 * (k % 10) for k in range(10)]  # 1.0 ... 1.9 ms, repeating
SPIKE_NS = 25_000_000  # one slow advisory
REPLAN_NS = 150_000_000  # active reference published 150 ms after the failure state

# CTO scenario: lift-off at 4 s, failure at 6 s (10 ft), pilot delay to 7 s (15 ft), then 16 ft/s up: 35 ft at
# 8.25 s, 495 ft from brake release, between two states; the simulator's CLIMB_OUT from the first state above it
# (8.26 s, 495.6 ft: the runway used).  The active reference lies 2 ft below, 5 ft ahead, 1 kn faster than flown;
# flown pitch is 1 deg above it for its first 1.5 s, 3 deg above after.
CTO = dict(failure_k=300, start_s=7.0, states=526, tdp_k=250, detect_k=301, kind=0,
           pitch_violation=(150, 41.5), rotor_dip=((325, 47.0), (400, 45.0), (401, 46.0), (402, 45.5)))


def typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"tiltrotor_msgs/msg/{path.stem}"))
    store.register(types)
    return store


def stamp(store, ns):
    return store.types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def header(store, ns):
    return store.types["std_msgs/msg/Header"](stamp=stamp(store, ns), frame_id="runway")


def cto_state(k):
    """Known flown values at state k of the CTO scenario."""
    t = k / 50.0
    if t < 4.0:
        h, phase = 0.0, 0
    elif t < 7.0:
        h, phase = 5.0 * (t - 4.0), 1 if k < CTO["failure_k"] else 2
    else:
        h = 15.0 + 16.0 * (t - 7.0)
        phase = 3 if h < 35.0 else 6
    tau = t - CTO["start_s"]
    pitch = 0.0 if t < 7.0 else 5.0 + tau + (1.0 if tau < 1.5 - 1e-9 else 3.0)
    return dict(time_s=t, height_ft=h, distance_ft=60.0 * t, airspeed_kn=35.0, pitch_deg=pitch, phase=phase,
                rotor_speed_rad_s=61.68, nacelle_deg=75.0, thrust_lb=15000.0 - 10.0 * t, stick_in=0.1 * t)


def rto_state(k):
    """RTO scenario: failure at 2 s on the ground, braking at 20 ft/s^2 from 3 s, stopped at 6 s, 270 ft."""
    t = k / 50.0
    if t < 3.0:
        x, u, phase = 60.0 * t, 60.0, 0 if k < 100 else 2
    elif t < 6.0 - 1e-9:
        x, u, phase = 180.0 + 60.0 * (t - 3.0) - 10.0 * (t - 3.0) ** 2, 60.0 - 20.0 * (t - 3.0), 5
    else:
        x, u, phase = 270.0, 0.0, 7
    return dict(time_s=t, height_ft=0.0, distance_ft=x, u_ft_s=u, airspeed_kn=u / 1.6878, pitch_deg=0.0,
                phase=phase, rotor_speed_rad_s=61.68, nacelle_deg=75.0, thrust_lb=12000.0, stick_in=0.0)


def aircraft_state(store, values, failed, stamp_ns):
    fields = dict(w_ft_s=0.0, u_ft_s=60.0, pitch_rate_deg_s=0.0, flight_path_angle_deg=0.0,
                  power_available_hp=2700.0, power_required_hp=2000.0)
    fields.update(values)
    fields.setdefault("ground_speed_kn", fields["u_ft_s"] / 1.6878098571011957)  # level: u, in kn
    fields.setdefault("wind_kn", 0.0)
    return store.types["tiltrotor_msgs/msg/AircraftState"](
        header=header(store, stamp_ns), engine_status=np.array([0, 1 if failed else 0], dtype=np.uint8), **fields,
        **UNSIGNED)


ADVICE_FROM_THE_AIRCRAFT = dict(  # the fields of issue 14, as a nominal advisory would fill them
    procedural_action=0, reason=0, reason_detail="REJECT needs 650 ft of 900 ft, as the procedure says", cto_source=1,
    rto_source=2, cto_whatif_status="optimal", rto_whatif_status="optimal", cto_whatif_state_time_s=0.0,
    rto_whatif_state_time_s=0.0, cto_whatif_age_s=0.1, rto_whatif_age_s=0.0, performance=2,
    performance_confident=True, estimated_weight_lb=15010.0, estimated_weight_uncertainty_lb=3.0,
    estimated_air_density=0.0023769, measured_acceleration_g=0.2, acceleration_shortfall_g=0.0,
    whatif_uses_estimate=True, performance_detail="",
    wind_assumed_kn=0.0, wind_source=0, wind_estimated_kn=0.3, wind_estimate_uncertainty_kn=0.1,  # and of issue 15
    input_issue=0, state_sequence=0, states_rejected=0, authenticated=False, weight_lb=14000.0,  # of issue 16
    state_publishers=1)
UNSIGNED = dict(sequence=0, mac=np.zeros(32, dtype=np.uint8))  # issue 16: no key, so no mac


def advisory(store, k, state_stamp_ns, state_time_s, latency_ns, *, status=0, past_tdp=False, action=0,
             engine_failed=False, plan_status=1, decision_time_ms=0.5):
    return store.types["tiltrotor_msgs/msg/Advisory"](**ADVICE_FROM_THE_AIRCRAFT, **UNSIGNED,
        header=header(store, state_stamp_ns + latency_ns), state_stamp=stamp(store, state_stamp_ns),
        state_time_s=state_time_s, status=status, status_detail="", past_tdp=past_tdp, action=action,
        engine_failed=engine_failed, takeoff_allowed=True, runway_available_ft=900.0, cto_runway_required_ft=700.0,
        rto_runway_required_ft=650.0, cto_margin_ft=200.0, rto_margin_ft=250.0, field_length_required_ft=700.0,
        balanced_field_length_ft=690.0, tdp_distance_ft=300.0, tdp_height_ft=5.0, tdp_speed_kn=35.0,
        plan_status=plan_status, plan_detail="", decision_time_ms=decision_time_ms)


def reference(store, stamp_ns, kind, source, runway_ft, start_s, samples, active=False):
    """samples(tau) gives the point's values; points every 0.1 s for 3 s."""
    point_type = store.types["tiltrotor_msgs/msg/TrajectoryPoint"]
    duration = store.types["builtin_interfaces/msg/Duration"]
    points = []
    for i in range(31):
        values = dict(w_ft_s=0.0, u_ft_s=60.0, pitch_deg=0.0, pitch_rate_deg_s=0.0, rotor_speed_rad_s=61.68,
                      thrust_lb=14000.0, stick_in=0.5, nacelle_deg=75.0, power_required_hp=1500.0,
                      power_available_hp=1500.0, power_fraction=1.0)
        values.update(samples(i * 0.1))
        points.append(point_type(time_from_start=duration(sec=i // 10, nanosec=(i % 10) * 100_000_000), **values))
    return store.types["tiltrotor_msgs/msg/ReferenceTrajectory"](
        header=header(store, stamp_ns), kind=kind, source=source, active=active, solver_status="optimal",
        runway_required_ft=runway_ft, failure_distance_ft=360.0, failure_height_ft=10.0, failure_speed_kn=35.0,
        start_time_s=start_s, points=points, **UNSIGNED)


def cto_reference(tau):
    return dict(height_ft=15.0 + 16.0 * tau - 2.0, distance_ft=60.0 * (7.0 + tau) + 5.0, airspeed_kn=36.0,
                pitch_deg=5.0 + tau)


def write_bag(path, scenario, drop=()):
    """A run: states at 50 Hz, one advisory per state (then 3 STALE), CTO/RTO plans and the active reference."""
    store = typestore()
    n, failure_k = scenario["states"], scenario.get("failure_k")
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        topics = {"/tiltrotor/state": "AircraftState", "/tiltrotor/advisory": "Advisory",
                  "/tiltrotor/reference/cto": "ReferenceTrajectory", "/tiltrotor/reference/rto": "ReferenceTrajectory",
                  "/tiltrotor/reference/active": "ReferenceTrajectory"}
        connections = {topic: writer.add_connection(topic, f"tiltrotor_msgs/msg/{name}", typestore=store)
                       for topic, name in topics.items() if topic not in drop}

        def put(topic, message, ns):
            if topic in connections:
                writer.write(connections[topic], ns, store.serialize_cdr(message, message.__msgtype__))

        def plan(k, kind, runway_ft):
            topic = "/tiltrotor/reference/" + ("cto", "rto")[kind]
            put(topic, reference(store, WALL0_NS + int(k * DT * 1e9) + 5_000_000, kind, 0, runway_ft,
                                 k * DT + 1.0, cto_reference), WALL0_NS + int(k * DT * 1e9) + 5_000_000)

        plan(5, 0, 1234.0)
        plan(5, 1, 600.0)
        plan(275, 0, 1300.0)  # the plans current at the failure
        plan(275, 1, 640.0)
        plan(failure_k + 20 if failure_k else n, 0, 9999.0)  # after the failure: not the one for it
        pending, plan_status = None, 1
        for k in range(n):
            ns = WALL0_NS + k * 20_000_000
            if pending and pending[0] <= ns:
                put("/tiltrotor/reference/active", pending[1], pending[0])
                pending = None
            failed = failure_k is not None and k >= failure_k
            values = scenario["state"](k)
            if k == scenario.get("pitch_violation", (None,))[0]:
                values["pitch_deg"] = scenario["pitch_violation"][1]
            for dip_k, omega in scenario.get("rotor_dip", ()):
                if k == dip_k:
                    values["rotor_speed_rad_s"] = omega
            put("/tiltrotor/state", aircraft_state(store, values, failed, ns), ns)
            if k in scenario.get("garbage_k", ()):  # a record that is no AircraftState (a hostile publisher)
                writer.write(connections["/tiltrotor/state"], ns + 1, b"\x00\x01\x00\x00" + bytes(range(7)))
            detected = failure_k is not None and k >= scenario["detect_k"]
            latency = SPIKE_NS if k == 100 else LATENCY_NS[k % 10]
            past = k >= scenario.get("tdp_k", n)
            plan_status = 0 if k < 5 else (3 if detected and ns > WALL0_NS + failure_k * 20_000_000 + REPLAN_NS
                                           else 2 if detected else 1)
            put("/tiltrotor/advisory", advisory(store, k, ns, values["time_s"], latency,
                                                status=3 if k < 5 else 0, past_tdp=past,
                                                action=scenario.get("action", 1 if past else 0),
                                                engine_failed=detected, plan_status=plan_status,
                                                decision_time_ms=2.0 if k % 50 == 0 else 0.5), ns + latency)
            if k == failure_k:
                pending = (ns + REPLAN_NS, reference(store, ns + REPLAN_NS, scenario["kind"], 1, 1280.0,
                                                     scenario["start_s"], scenario["reference"], active=True))
        last_ns = WALL0_NS + (n - 1) * 20_000_000
        for i in range(1, 4):  # the states stopped: STALE advisories about the last one
            put("/tiltrotor/advisory", advisory(store, n, last_ns, (n - 1) * DT, i * 50_000_000, status=1,
                                                plan_status=plan_status), last_ns + i * 50_000_000)
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("bags")
    cto = dict(CTO, state=cto_state, reference=cto_reference)
    rto = dict(states=350, failure_k=100, detect_k=102, start_s=3.0, kind=1, action=0, state=rto_state,
               reference=lambda tau: dict(height_ft=0.0, distance_ft=180.0 + 60.0 * tau - 10.0 * tau ** 2,
                                          airspeed_kn=(60.0 - 20.0 * tau) / 1.6878, pitch_deg=0.0))
    quiet = dict(states=200, state=cto_state)
    return {"cto": write_bag(root / "cto_run", cto), "rto": write_bag(root / "rto_run", rto),
            "quiet": write_bag(root / "quiet_run", quiet, drop={"/tiltrotor/advisory", "/tiltrotor/reference/active"}),
            "root": root}


@pytest.fixture(scope="module")
def cto(bags):
    return analyze(read_bag(bags["cto"]))


def test_the_decision_and_its_timing_are_recovered(cto):
    decision = cto["decision"]
    assert decision["past_tdp"]["state_time_s"] == pytest.approx(5.0)
    failure = decision["failure"]
    assert failure["time_s"] == pytest.approx(6.0) and failure["engines"] == ["right"]
    assert failure["distance_ft"] == pytest.approx(360.0) and failure["height_ft"] == pytest.approx(10.0)
    detected = decision["detected"]
    assert detected["action"] == "CONTINUE" and detected["past_tdp"]
    assert detected["delay_after_failure_s"] == pytest.approx(0.02)
    assert detected["latency_after_failure_ms"] == pytest.approx(20.0 + LATENCY_NS[301 % 10] / 1e6)
    active = decision["active_reference"]
    assert active["replan_latency_ms"] == pytest.approx(150.0)
    assert active["source"] == "REPLANNED" and active["solver_status"] == "optimal" and active["kind"] == "CTO"
    assert active["published_at_state_time_s"] == pytest.approx(6.14)


def test_the_advice_that_stood_at_the_failure_is_recovered(cto):
    """Issue 14: the advised action and why, both runways required and their sources, and the runway used."""
    stood = cto["decision"]["at_failure"]
    assert stood["advised_action"] == "CONTINUE" and stood["procedural_action"] == "REJECT"
    assert stood["reason"] == "PROCEDURE" and stood["reason_detail"].endswith("as the procedure says")
    assert (stood["cto_runway_required_ft"], stood["rto_runway_required_ft"]) == (700.0, 650.0)
    assert (stood["cto_source"], stood["rto_source"]) == ("WHATIF", "ANALYTIC")
    assert stood["performance"] == "BELOW_PLAN" and stood["estimated_weight_lb"] == 15010.0
    assert stood["whatif_uses_estimate"] is True
    assert stood["runway_used_ft"] == pytest.approx(495.6)


def test_runway_planned_against_used(cto):
    runway = cto["runway"]
    assert runway["kind"] == "CTO" and runway["kind_from"] == "active reference"
    assert runway["planned_ft"] == 1280.0
    assert runway["precomputed_ft"] == 1300.0  # the last CTO plan before the failure, not the later one
    assert runway["advisory_required_ft"] == 700.0
    assert runway["used_ft"] == pytest.approx(495.6)  # the first CLIMB_OUT state, not the crossing of 35 ft
    assert runway["used_at_time_s"] == pytest.approx(8.26)
    assert runway["used_minus_planned_ft"] == pytest.approx(495.6 - 1280.0)
    assert runway["margin_ft"] == pytest.approx(900.0 - 495.6)


def test_a_recording_without_the_climb_out_takes_the_crossing_of_the_screen_height_and_says_so(tmp_path):
    def never_climbing_out(k):
        values = cto_state(k)
        return dict(values, phase=3) if values["phase"] == 6 else values  # the CTO phase to the end

    result = analyze(read_bag(write_bag(tmp_path / "no_climb_out", dict(CTO, state=never_climbing_out,
                                                                          reference=cto_reference))))
    runway = result["runway"]
    assert runway["used_ft"] == pytest.approx(495.0) and runway["used_at_time_s"] == pytest.approx(8.25)
    assert any("never reached its climb-out" in note for note in result["notes"]), result["notes"]


def test_tracking_error_against_the_known_offsets(cto):
    tracking = cto["tracking"]
    assert tracking["samples"] == 151  # 7.00 to 10.00 s
    assert tracking["from_time_s"] == pytest.approx(7.0) and tracking["to_time_s"] == pytest.approx(10.0)
    for name, offset in [("height_ft", 2.0), ("distance_ft", -5.0), ("airspeed_kn", -1.0)]:
        assert tracking[name]["max_abs"] == pytest.approx(abs(offset))
        assert tracking[name]["rms"] == pytest.approx(abs(offset))
        assert tracking[name]["mean"] == pytest.approx(offset)
    pitch = tracking["pitch_deg"]
    assert pitch["max_abs"] == pytest.approx(3.0) and pitch["at_time_s"] == pytest.approx(8.5)
    assert pitch["rms"] == pytest.approx(math.sqrt((75 * 1.0 + 76 * 9.0) / 151))


def test_planted_constraint_violations_are_found(cto):
    constraints = cto["constraints"]
    pitch = constraints["pitch"]
    assert (pitch["count"], pitch["worst"], pitch["time_s"]) == (1, 41.5, pytest.approx(3.0))
    assert pitch["limit"] == list(spec.PITCH_RANGE_DEG)
    rotor = constraints["rotor_speed"]
    low = spec.GOVERNOR_OFF_ROTOR_SPEED_RATIO[0] * spec.ROTOR_SPEED_RAD_S
    assert rotor["limit"][0] == pytest.approx(low) and rotor["from_time_s"] == 7.0
    # the dip to 47 rad/s at 6.5 s is inside the pilot delay: not counted
    assert (rotor["count"], rotor["worst"], rotor["time_s"]) == (3, 45.0, pytest.approx(8.0))
    assert constraints["nacelle"]["count"] == 0 and constraints["height_airborne"]["count"] == 0
    climb = constraints["cto_climb_rate_at_35ft"]
    assert climb["worst"] == pytest.approx(960.0) and climb["count"] == 0 and climb["samples"] == 1


def test_advisory_latency_and_status_counts(cto):
    latency = cto["advisory_latency"]
    expected = np.array([SPIKE_NS if k == 100 else LATENCY_NS[k % 10] for k in range(526)]) / 1e6
    assert latency["advisories"] == 526 and latency["excluded_stale"] == 3  # STALE ones are 50-150 ms late
    assert latency["p50_ms"] == pytest.approx(1.4)  # 52 at 1.0 ms and 53 each at 1.1 to 1.4 ms below the middle
    assert latency["p99_ms"] == pytest.approx(np.percentile(expected, 99))
    assert latency["max_ms"] == pytest.approx(25.0)
    assert latency["decision_time_p50_ms"] == pytest.approx(0.5)
    assert latency["decision_time_max_ms"] == pytest.approx(2.0)
    assert cto["advisory_status"] == {"OK": 521, "STALE": 3, "INPUT_INVALID": 0, "INITIALISING": 5, "INPUT_REJECTED": 0,
                                      "INACTIVE": 0, "INPUT_SUSPECT": 0}
    plans = cto["plan_status"]
    assert plans["NONE"] == 5 and plans["PRECOMPUTED"] == 296 and plans["FALLBACK"] == 0
    assert plans["REPLANNING"] == 7 and plans["REPLANNED"] == 526 - 5 - 296 - 7 + 3


def test_rto_runway_used_is_where_it_stopped(bags):
    result = analyze(read_bag(bags["rto"]))
    runway = result["runway"]
    assert runway["kind"] == "RTO" and runway["precomputed_ft"] == 600.0  # the one at 5.5 s is after the failure
    assert runway["used_ft"] == pytest.approx(270.0) and runway["used_at_time_s"] == pytest.approx(6.0)
    assert result["decision"]["detected"]["action"] == "REJECT"
    tracking = result["tracking"]  # flown = the reference's parabola; the error is its linear interpolation
    assert 0.0 < tracking["distance_ft"]["max_abs"] <= 10.0 * 0.05 ** 2 + 1e-9
    assert result["constraints"]["cto_climb_rate_at_35ft"]["samples"] == 0


def test_a_run_without_failure_or_advisories_reports_what_is_missing(bags, tmp_path):
    recording = read_bag(bags["quiet"])
    result = analyze(recording)
    assert result["decision"]["failure"] is None and result["decision"]["detected"] is None
    assert result["decision"]["past_tdp"] is None and result["decision"]["active_reference"] is None
    assert result["tracking"] is None and result["advisory_latency"] is None
    assert result["runway"]["kind"] is None and result["runway"]["used_ft"] is None
    assert result["constraints"]["rotor_speed"]["samples"] == 0
    assert sum(result["advisory_status"].values()) == 0
    assert {"no engine failure in the recording", "no /tiltrotor/advisory messages"} <= set(result["notes"])
    assert "engine failure: none" in summary_text(result)
    assert analysis_figure(recording, result, tmp_path / "quiet.png").stat().st_size > 10_000


def test_the_mcap_file_alone_and_a_folder_without_metadata_are_read(bags, tmp_path):
    mcap = next(bags["cto"].glob("*.mcap"))
    assert analyze(read_bag(mcap))["runway"]["used_ft"] == pytest.approx(495.6)
    bare = tmp_path / "no_metadata"
    bare.mkdir()
    (bare / "no_metadata_0.mcap").write_bytes(mcap.read_bytes())
    result = analyze(read_bag(bare))
    assert result["decision"]["failure"]["time_s"] == pytest.approx(6.0)
    assert any("metadata.yaml is missing" in note for note in result["notes"])


def tiltrotor(*args):
    return subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", *args], capture_output=True, text=True)


def test_cli_writes_json_and_figure(bags, tmp_path):
    run = tiltrotor("analyze", str(bags["cto"]), "--json", "--out", str(tmp_path / "out"))
    assert run.returncode == 0, run.stderr
    printed = json.loads(run.stdout)
    assert {"bag", "topics", "recording", "decision", "runway", "tracking", "constraints", "advisory_latency",
            "advisory_status", "plan_status", "notes"} <= set(printed)
    assert printed["runway"]["used_ft"] == pytest.approx(495.6)
    assert json.loads((tmp_path / "out" / "analysis.json").read_text()) == printed
    assert (tmp_path / "out" / "analysis.png").stat().st_size > 20_000
    text = tiltrotor("analyze", str(bags["cto"]))
    assert text.returncode == 0, text.stderr
    assert "VIOLATION pitch: 1 of 526 samples" in text.stdout and "re-plan latency 150.0 ms" in text.stdout


def missing(bags, root):
    return root / "nowhere"


def text_file(bags, root):
    (root / "notes.txt").write_text("not a bag")
    return root / "notes.txt"


def empty_folder(bags, root):
    (root / "empty").mkdir()
    return root / "empty"


def killed_recorder(bags, root):
    """The recorder died: the MCAP file stops mid-way, with no summary or footer, and no metadata.yaml."""
    (root / "killed").mkdir()
    data = next(bags["cto"].glob("*.mcap")).read_bytes()
    (root / "killed" / "killed_0.mcap").write_bytes(data[: len(data) // 2])
    return root / "killed"


def no_state_topic(bags, root):
    return write_bag(root / "no_state", dict(CTO, state=cto_state, reference=cto_reference, states=50),
                     drop={"/tiltrotor/state"})


@pytest.mark.parametrize("make, fragment", [
    (missing, "no such bag"), (text_file, "not a rosbag2 bag"), (empty_folder, "not a rosbag2 bag"),
    (killed_recorder, "incomplete"), (no_state_topic, "no /tiltrotor/state topic")])
def test_cli_bad_input_exits_2_naming_the_path(bags, tmp_path, make, fragment):
    path = make(bags, tmp_path)
    run = tiltrotor("analyze", str(path))
    assert run.returncode == 2, run.stdout + run.stderr
    assert run.stdout == "" and str(path) in run.stderr and fragment in run.stderr
    if make is killed_recorder:  # the advice works: recover, then the analysis reads what was recorded
        assert f"tiltrotor recover-bag {path}" in run.stderr
        assert tiltrotor("recover-bag", str(path)).returncode == 0
        assert (path / "metadata.yaml").exists() and (path / "killed_0.mcap.truncated").exists()
        # this half file (written by rosbags, one chunk) kept no finished chunk: said clearly, no traceback
        again = tiltrotor("analyze", str(path))
        assert again.returncode == 2 and "no /tiltrotor/state topic" in again.stderr


def test_records_that_are_no_message_are_skipped_and_said_and_a_key_finds_no_signed_message(tmp_path):
    """Issue 16: a bag with undecodable state records still reads (they are skipped, with a note); with a key,
    the unsigned records of this fixture are counted and none authenticates."""
    path = write_bag(tmp_path / "garbage_run", dict(CTO, state=cto_state, reference=cto_reference, states=60,
                                                    failure_k=None, garbage_k=(10, 20, 30)))
    recording = read_bag(path)
    assert recording.states["time_s"].size == 60 and recording.authentication is None
    assert any("/tiltrotor/state: 3 records" in note and "skipped" in note for note in recording.notes)
    keyed = read_bag(path, key=bytes(32))
    state = keyed.authentication["topics"]["/tiltrotor/state"]
    assert state == {"messages": 63, "authentic": 0, "replayed_or_out_of_sequence": 0}
    assert not keyed.authentication["all_authentic"]
    result = analyze(keyed)
    assert result["authentication"] == keyed.authentication
