"""State-to-advisory latency at 50 Hz and re-plan time after a failure, over real DDS between processes.

Run: .venv/bin/python bench/ros_latency.py   (part of `make bench`)
The advisor node runs as its own process; this process publishes aircraft states at 50 Hz along the
nominal takeoff (the simulation core, no failure) and times each advisory from the state's
header stamp (publish time) to its arrival here; then it publishes a failure state and times the active
reference trajectory's arrival.  Each failure needs a fresh advisor (it re-plans once), so the re-plan
figure is over FAILURE_HEIGHTS_FT, one advisor each.
The first advisor is run twice, without and with message authentication (issue 16: a key file, every state
signed here and verified there, every advisory signed there and verified here), for the latency of each.
Targets: advisory latency p99 under 20 ms (issue 5) and under 10 ms with authentication on (issue 16);
re-plan under 200 ms.
"""

from __future__ import annotations

import json
import math
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

P99_TARGET_MS, AUTHENTICATED_P99_TARGET_MS, REPLAN_TARGET_MS = 20.0, 10.0, 200.0
STATES = 1000  # 20 s at 50 Hz
FAILURE_HEIGHTS_FT = (5.0, 10.0, 20.0, 30.0)


def _nominal_states(count: int) -> tuple[list, float]:
    """The states of the nominal takeoff, and the mean time of one 0.02 s simulator step (ms)."""
    from tiltrotor_advisor.simulation.takeoff_simulation import TakeoffSimulation
    from tiltrotor_advisor.model.parameters import Parameters
    simulation = TakeoffSimulation(Parameters())
    started = time.perf_counter()
    states = [simulation.step(0.02) for _ in range(count)]
    return states, (time.perf_counter() - started) / count * 1e3


def _failure_state(height_ft: float):
    from tiltrotor_advisor.model.units import KNOT_TO_FT_S
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.states import ground_speed_ft_s
    from tiltrotor_advisor.advisory.planner_process import warm_up_request
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    from tiltrotor_advisor.takeoff.rules import CONTINUE
    request = warm_up_request(TakeoffProcedure(failure_height_ft=height_ft), Parameters(), CONTINUE, 100)
    return SimpleNamespace(time_s=request.time_s, state=request.state, control=request.control,
                           power_available_hp=request.power_before_failure_hp,
                           power_required_hp=request.power_before_failure_hp, engine_status=(0, 1),
                           phase="pilot_delay", airspeed_kn=math.hypot(*request.state[:2]) / KNOT_TO_FT_S,
                           flight_path_angle_deg=8.0, wind_kn=0.0,  # still air: the ground speed is x'
                           ground_speed_kn=ground_speed_ft_s(request.state) / KNOT_TO_FT_S)


def _run_advisor(environment, logs: Path, index: int, states: list, failure_height_ft: float,
                 key_file: Path | None = None) -> dict:
    import rclpy
    from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory
    from tiltrotor_advisor.nodes.qos import LATCHED, STREAM
    from tiltrotor_advisor.nodes.conversion import state_message
    from tiltrotor_advisor.nodes.harness import Collector, start_node, stop_process
    from tiltrotor_advisor.security.authentication import authentic
    from tiltrotor_advisor.security.keys import load_key
    log = logs / f"advisor_{index}{'_keyed' if key_file else ''}.log"
    # the failure comes after the nominal states in state time: a step the input guard allows here
    parameters = {"runway_available_ft": 1000.0, "max_state_step_s": 60.0}
    key = load_key(key_file) if key_file else None
    if key_file:
        parameters["auth_key_file"] = str(key_file)
    process = start_node("advisor", parameters, log, environment)
    collector = Collector(f"bench_{index}", {"/tiltrotor/advisory": (Advisory, STREAM),
                                             "/tiltrotor/reference/active": (ReferenceTrajectory, LATCHED)},
                          {"/tiltrotor/state": (AircraftState, STREAM)}, key=key)
    received_bytes = []  # the advisories as they came, to verify
    collector.node.create_subscription(Advisory, "/tiltrotor/advisory", received_bytes.append, STREAM, raw=True)
    clock = rclpy.clock.Clock()
    try:
        deadline = time.monotonic() + 300.0
        while not any(m.status == Advisory.STATUS_OK for m in collector.received("/tiltrotor/advisory")):
            if time.monotonic() > deadline or process.poll() is not None:
                raise RuntimeError("the advisor did not become ready:\n" + log.read_text())
            collector.publish("/tiltrotor/state", state_message(states[0], clock.now().to_msg()))
            time.sleep(0.05)
        first = len(collector.received("/tiltrotor/advisory"))
        period = 0.02
        next_time = time.monotonic()
        for simulated in states:
            collector.publish("/tiltrotor/state", state_message(simulated, clock.now().to_msg()))
            next_time += period
            time.sleep(max(0.0, next_time - time.monotonic()))  # the 50 Hz pace of the simulator
        collector.wait_for("/tiltrotor/advisory", lambda m: m.state_time_s == states[-1].time_s, after=first,
                           timeout_s=10.0)  # the last state answered
        arrived = [(wall, m) for _, wall, m in collector.received_with_times("/tiltrotor/advisory")[first:]
                   if m.status == Advisory.STATUS_OK]
        if key is not None:  # every advisory verifies here too (its cost is the subscriber's, not in the latency)
            unverified = [data for data in received_bytes if not authentic(key, data)]
            if unverified or len(received_bytes) < len(arrived) or not all(m.authenticated for _, m in arrived):
                raise RuntimeError(f"{len(unverified)} advisories of {len(received_bytes)} did not verify")
        latencies = [(wall - (m.state_stamp.sec * 10 ** 9 + m.state_stamp.nanosec)) / 1e6 for wall, m in arrived]
        decision = [m.decision_time_ms for _, m in arrived]
        failure = state_message(_failure_state(failure_height_ft), clock.now().to_msg())
        failure.time_s = max(failure.time_s, states[-1].time_s + 0.02)
        sent_ns = failure.header.stamp.sec * 10 ** 9 + failure.header.stamp.nanosec
        collector.publish("/tiltrotor/state", failure)
        collector.wait_for("/tiltrotor/reference/active", timeout_s=30.0)
        _, wall, active = collector.received_with_times("/tiltrotor/reference/active")[0]
        return {"sent": len(states), "answered": len(latencies), "latencies_ms": latencies,
                "decision_ms": decision, "replan_ms": (wall - sent_ns) / 1e6,
                "replan_source": {0: "precomputed", 1: "replanned", 2: "fallback"}[active.source],
                "replan_runway_ft": active.runway_required_ft}
    finally:
        collector.close()
        stop_process(process)


def main() -> dict:
    import rclpy
    from tiltrotor_advisor.nodes.harness import private_environment
    environment = private_environment()
    states, step_ms = _nominal_states(STATES)  # step_ms: the simulator node's work per 50 Hz tick
    logs = Path(tempfile.mkdtemp(prefix="ros_latency_"))
    from tiltrotor_advisor.security.keys import write_key
    key_file = write_key(logs / "auth.key")
    rclpy.init()
    try:
        runs = [_run_advisor(environment, logs, i, states if i == 0 else states[:100], height)
                for i, height in enumerate(FAILURE_HEIGHTS_FT)]
        keyed = _run_advisor(environment, logs, 0, states, FAILURE_HEIGHTS_FT[0], key_file)
    finally:
        rclpy.shutdown()
    keyed_latencies = np.array(keyed["latencies_ms"])
    latencies = np.array(runs[0]["latencies_ms"])
    decision = np.array(runs[0]["decision_ms"])
    replans = np.array([r["replan_ms"] for r in runs])
    figures = {
        "states_sent": runs[0]["sent"], "advisories_received": runs[0]["answered"],
        "latency_p50_ms": float(np.percentile(latencies, 50)), "latency_p99_ms": float(np.percentile(latencies, 99)),
        "latency_max_ms": float(latencies.max()),
        "callback_p50_ms": float(np.percentile(decision, 50)), "callback_p99_ms": float(np.percentile(decision, 99)),
        "simulator_step_mean_ms": step_ms, "replan_ms": replans.tolist(), "replan_median_ms": float(np.median(replans)),
        "replan_max_ms": float(replans.max()), "replan_sources": [r["replan_source"] for r in runs],
        "replan_failure_heights_ft": list(FAILURE_HEIGHTS_FT),
        "replan_runways_ft": [r["replan_runway_ft"] for r in runs],
        "latency_p99_target_ms": P99_TARGET_MS, "latency_p99_met": bool(np.percentile(latencies, 99) < P99_TARGET_MS),
        "replan_target_ms": REPLAN_TARGET_MS, "replan_met": bool(replans.max() < REPLAN_TARGET_MS),
        "authenticated_advisories_received": keyed["answered"],
        "authenticated_latency_p50_ms": float(np.percentile(keyed_latencies, 50)),
        "authenticated_latency_p99_ms": float(np.percentile(keyed_latencies, 99)),
        "authenticated_latency_max_ms": float(keyed_latencies.max()),
        "authenticated_callback_p99_ms": float(np.percentile(keyed["decision_ms"], 99)),
        "authenticated_to_plain_p99_ratio": float(np.percentile(keyed_latencies, 99) / np.percentile(latencies, 99)),
        "authenticated_latency_p99_target_ms": AUTHENTICATED_P99_TARGET_MS,
        "authenticated_latency_p99_met": bool(np.percentile(keyed_latencies, 99) < AUTHENTICATED_P99_TARGET_MS),
    }
    print(f"advisory latency at 50 Hz over DDS ({figures['advisories_received']}/{figures['states_sent']} answered): "
          f"p50 {figures['latency_p50_ms']:.2f} ms, p99 {figures['latency_p99_ms']:.2f} ms, max "
          f"{figures['latency_max_ms']:.2f} ms (target p99 < {P99_TARGET_MS:g} ms: "
          f"{'met' if figures['latency_p99_met'] else 'NOT met'}); in the callback p50 {figures['callback_p50_ms']:.2f} "
          f"/ p99 {figures['callback_p99_ms']:.2f} ms")
    print(f"with authentication ({figures['authenticated_advisories_received']}/{STATES} answered, every advisory "
          f"verified): p50 {figures['authenticated_latency_p50_ms']:.2f} ms, p99 "
          f"{figures['authenticated_latency_p99_ms']:.2f} ms, max {figures['authenticated_latency_max_ms']:.2f} ms, "
          f"p99 {figures['authenticated_to_plain_p99_ratio']:.2f} x without (target p99 < "
          f"{AUTHENTICATED_P99_TARGET_MS:g} ms: {'met' if figures['authenticated_latency_p99_met'] else 'NOT met'}); "
          f"in the callback p99 {figures['authenticated_callback_p99_ms']:.2f} ms")
    print(f"re-plan after a failure (state published -> active trajectory received), failures at "
          f"{', '.join(f'{h:g}' for h in FAILURE_HEIGHTS_FT)} ft: "
          f"{', '.join(f'{r:.0f}' for r in replans)} ms, median {figures['replan_median_ms']:.0f} ms, max "
          f"{figures['replan_max_ms']:.0f} ms (target < {REPLAN_TARGET_MS:g} ms: "
          f"{'met' if figures['replan_met'] else 'NOT met'}); sources {figures['replan_sources']}")
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2), file=sys.stderr)
