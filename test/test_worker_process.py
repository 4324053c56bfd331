"""A worker hangs by what it does, not by how busy the machine is (advisory/worker_process.Progress)."""

import signal
import subprocess
import sys
import time

import pytest

from tiltrotor_advisor.advisory import worker_process
from tiltrotor_advisor.advisory.worker_process import Progress, cpu_seconds_and_state

BUSY = [sys.executable, "-c", "while True: pass"]
IDLE = [sys.executable, "-c", "import time; time.sleep(600)"]


@pytest.fixture
def process():
    started = []

    def start(command):
        started.append(subprocess.Popen(command))
        return started[-1]
    yield start
    for child in started:
        child.kill()
        child.wait()


def _verdict(child, hang_s: float, watch_s: float):
    """What Progress says of ``child`` after watching it ``watch_s`` (checked every 50 ms)."""
    progress, why = Progress(child.pid, time.monotonic()), None
    until = time.monotonic() + watch_s
    while time.monotonic() < until and why is None:
        time.sleep(0.05)
        why = progress.hung(hang_s, time.monotonic())
    return why


def test_a_worker_that_computes_never_hangs_beside_two_cpu_bound_processes(process):
    for _ in range(2):
        process(BUSY)
    assert _verdict(process(BUSY), hang_s=0.5, watch_s=3.0) is None


def test_a_stopped_or_blocked_worker_hangs_after_hang_s_of_no_cpu(process):
    stopped = process(BUSY)
    stopped.send_signal(signal.SIGSTOP)
    why = _verdict(stopped, hang_s=0.5, watch_s=30.0)
    assert why is not None and "no CPU used for" in why and "state T" in why
    blocked = process(IDLE)
    assert "no CPU used for" in _verdict(blocked, hang_s=0.5, watch_s=30.0)


def test_a_request_that_uses_too_much_cpu_is_a_runaway(process, monkeypatch):
    monkeypatch.setattr(worker_process, "RUNAWAY_CPU_S", 0.3)
    why = _verdict(process(BUSY), hang_s=600.0, watch_s=120.0)
    assert why is not None and "of CPU on one request (runaway)" in why


def test_the_cpu_time_and_state_are_read_from_proc(process):
    child = process(BUSY)
    time.sleep(0.3)
    cpu_s, state = cpu_seconds_and_state(child.pid)
    assert cpu_s >= 0.0 and state in "RS"
    child.kill()
    child.wait()
    assert cpu_seconds_and_state(child.pid) is None  # reaped: gone
