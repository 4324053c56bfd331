"""Faults the advisor node survives (issue 23), over real DDS with the node as a process: a what-if or re-plan
process killed or hung mid-roll is restarted while /diagnostics says ERROR, an engine failure while the
re-plan process is down gets the fallback at once, never a crash, and a source that pauses gives STALE even
beside two CPU-bound processes."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory

from tiltrotor_advisor.nodes.harness import Collector, private_environment, start_node, stop_process
from tiltrotor_advisor.nodes.qos import LATCHED, STREAM
from test_advisor_node import failure_state, ground_state

TOPICS = {"/tiltrotor/advisory": (Advisory, STREAM), "/tiltrotor/reference/active": (ReferenceTrajectory, LATCHED),
          "/diagnostics": (DiagnosticArray, 10)}
STATE = "/tiltrotor/state"


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    environment = private_environment()
    rclpy.init()
    folder = tmp_path_factory.mktemp("faults")
    yield {**environment, "TILTROTOR_PLAN_CACHE_DIR": str(folder / "plans")}, folder  # one plan for the module
    rclpy.shutdown()


class Feeder:
    """Ground-roll states at 50 Hz from a thread, their time advancing, until ``stop``; ``pause`` holds them."""

    def __init__(self, collector):
        self.collector, self.running, self.paused = collector, True, threading.Event()
        self.time_s = 1.0
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while self.running:
            if not self.paused.is_set():
                self.time_s += 0.02
                speed = min(5.0 + 2.0 * self.time_s, 30.0)  # kn: a slow roll that stays before the TDP
                self.collector.publish(STATE, ground_state(3.0 * self.time_s, speed, self.time_s))
            time.sleep(0.02)

    def stop(self):
        self.running = False
        self.thread.join()


def _values(message) -> dict:
    return {kv.key: kv.value for kv in message.status[0].values}


def _pids(collector) -> dict:
    """{'re-plan': pid, 'what-if cto': pid, ...} from the advisor's /diagnostics."""
    message = collector.wait_for("/diagnostics", lambda m: "processes" in _values(m), timeout_s=10.0,
                                 after=len(collector.received("/diagnostics")))
    pids = {}
    for entry in _values(message)["processes"].split(", "):
        name, pid = entry.rsplit(" ", 1)
        pids[name] = int(pid)
    return pids


def _start(ros, name, **parameters):
    environment, folder = ros
    log = folder / f"{name}.log"
    process = start_node("advisor", {"runway_available_ft": 1000.0, "max_state_step_s": 30.0, "worker_hang_s": 1.0,
                                     **parameters}, log, environment)
    collector = Collector(f"test_{name}", TOPICS, {STATE: (AircraftState, STREAM)})
    deadline = time.monotonic() + 300.0
    while not any(m.status == Advisory.STATUS_OK for m in collector.received("/tiltrotor/advisory")):
        assert process.poll() is None and time.monotonic() < deadline, log.read_text()
        collector.publish(STATE, ground_state(1.0, 5.0, 0.5))
        time.sleep(0.05)
    return process, collector, log


def _stop(process, collector, log, feeder=None):
    if feeder is not None:
        feeder.stop()
    collector.close()
    code = stop_process(process)
    assert code == 0, log.read_text()[-3000:]


def _error_then_recovered(collector, down: str, old_pid: int, name: str, timeout_s=120.0):
    """/diagnostics says ERROR naming what is down, then (the process restarted) no longer, with a new pid."""
    after = len(collector.received("/diagnostics"))
    try:
        error = collector.wait_for("/diagnostics", lambda m: m.status[0].level == DiagnosticStatus.ERROR
                                   and down in m.status[0].message, timeout_s=30.0, after=after)
    except AssertionError as timeout:
        seen = [(m.status[0].level, m.status[0].message) for m in collector.received("/diagnostics")[after:]]
        raise AssertionError(f"{timeout}; seen: {seen}") from None
    assert "restarting" in error.status[0].message
    after = next(i for i, m in enumerate(collector.received("/diagnostics")) if m is error) + 1
    recovered = collector.wait_for("/diagnostics", lambda m: "down" not in _values(m) and "processes" in _values(m)
                                   and m.status[0].level != DiagnosticStatus.ERROR,
                                   timeout_s=timeout_s, after=after)
    assert int(_values(recovered)["restarts"]) >= 1
    assert _pids(collector)[name] != old_pid


def test_a_whatif_worker_killed_mid_roll_is_restarted_and_diagnostics_say_error_meanwhile(ros):
    process, collector, log = _start(ros, "whatif_killed")
    feeder = Feeder(collector)
    try:
        pid = _pids(collector)["what-if cto"]
        os.kill(pid, signal.SIGKILL)
        _error_then_recovered(collector, "what-if cto planner", pid, "what-if cto")
        assert process.poll() is None
    finally:
        _stop(process, collector, log, feeder)


def test_a_hung_whatif_worker_is_treated_as_dead(ros):
    """SIGSTOP: the worker neither answers nor exits; after worker_hang_s = 1 s with a request outstanding it
    is killed and started anew."""
    process, collector, log = _start(ros, "whatif_hung")
    feeder = Feeder(collector)
    try:
        pid = _pids(collector)["what-if cto"]
        os.kill(pid, signal.SIGSTOP)
        _error_then_recovered(collector, "what-if cto planner", pid, "what-if cto")
        assert "hung" in log.read_text()
    finally:
        _stop(process, collector, log, feeder)


@pytest.mark.parametrize("fault", [signal.SIGKILL, signal.SIGSTOP])
def test_a_failure_while_the_replan_process_is_down_gets_the_fallback_in_time(ros, fault):
    """The re-plan process killed (or hung) mid-roll, then an engine failure: the fallback is flown within the
    re-plan timeout, the advisory says why, the node lives on and the re-plan process is started anew."""
    process, collector, log = _start(ros, f"planner_{fault.name}")
    feeder = Feeder(collector)
    try:
        pid = _pids(collector)["re-plan"]
        os.kill(pid, fault)
        time.sleep(0.3)
        feeder.stop()
        message, _ = failure_state()
        sent = time.monotonic()
        collector.publish(STATE, message)
        active = collector.wait_for("/tiltrotor/reference/active", timeout_s=10.0)
        assert time.monotonic() - sent < 2.0  # within the 0.8 s timeout, plus DDS and the executor
        assert active.source == ReferenceTrajectory.SOURCE_FALLBACK and active.points
        advisory = collector.publish_until(STATE, message, "/tiltrotor/advisory",
                                           lambda m: m.plan_status == Advisory.PLAN_FALLBACK, timeout_s=5.0)
        assert advisory.engine_failed and ("planner" in advisory.plan_detail or "took longer" in advisory.plan_detail)
        assert process.poll() is None
        error = collector.wait_for("/diagnostics", lambda m: m.status[0].level == DiagnosticStatus.ERROR
                                   and "re-plan process" in m.status[0].message, timeout_s=30.0)
        assert "down" in _values(error)
        collector.wait_for("/diagnostics", lambda m: "down" not in _values(m) and "processes" in _values(m),
                           timeout_s=120.0, after=len(collector.received("/diagnostics")))
        assert _pids(collector)["re-plan"] != pid
    finally:
        _stop(process, collector, log)


def test_a_paused_source_gives_stale_beside_two_cpu_bound_processes(ros):
    process, collector, log = _start(ros, "paused")
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    feeder = Feeder(collector)
    try:
        time.sleep(1.0)
        after = len(collector.received("/tiltrotor/advisory"))
        feeder.paused.set()
        paused_at = time.monotonic()
        stale = collector.wait_for("/tiltrotor/advisory", lambda m: m.status == Advisory.STATUS_STALE,
                                   timeout_s=5.0, after=after)
        assert "no state" in stale.status_detail or "behind" in stale.status_detail
        assert time.monotonic() - paused_at < 1.0  # during the pause of 1 s
        time.sleep(max(0.0, 1.0 - (time.monotonic() - paused_at)))
        feeder.paused.clear()
    finally:
        for burner in burners:
            burner.kill()
            burner.wait()
        _stop(process, collector, log, feeder)
