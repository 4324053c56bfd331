"""A worker in its own process and the pipe to it: what the planner process and the what-if workers share.

The worker is spawned (a fresh interpreter: no solver state copied from the node) and daemonic; ``receive``
returns its next message within a timeout, or ("exited", code) once it has died; ``close`` asks it to end
(a None on the pipe), then terminates it if it has not within 2 s; ``restart`` kills it (a worker that died
or hangs) and starts a fresh one with the same arguments.  In the worker, ``requests`` gives the node's
messages until then.

Whether a worker with a request outstanding hangs is decided by what it does, not by how long the machine
takes (``Progress``): it hangs when it has neither used CPU nor been runnable for ``hang_s`` of wall time
(stopped, deadlocked, blocked), or when one request has used RUNAWAY_CPU_S of CPU (a solve bounded by its
iteration cap uses at most a few seconds).  A worker that waits for a core on a busy machine is runnable, so
it is never taken for a hung one however long the wait.
"""

from __future__ import annotations

import multiprocessing
import os
from pathlib import Path

RUNAWAY_CPU_S = 30.0  # CPU seconds one request may use: the re-plan's two capped solves take about 2


def cpu_seconds_and_state(pid: int) -> tuple[float, str] | None:
    """The process's CPU time (user + system, s) and its state letter (R running or runnable, S sleeping, T
    stopped, ...) from /proc/PID/stat (proc(5)); None once it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()  # after the command name, which may hold spaces
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK"), fields[0]


class Progress:
    """Whether a worker works on its outstanding request (the module docstring's rule)."""

    def __init__(self, pid: int, now: float):
        sample = cpu_seconds_and_state(pid)
        self.pid, self.started_cpu_s = pid, sample[0] if sample else 0.0
        self.last_cpu_s, self.last_progress = self.started_cpu_s, now

    def hung(self, hang_s: float, now: float) -> str | None:
        """Why the worker hangs (None: it works, or waits for a core)."""
        sample = cpu_seconds_and_state(self.pid)
        if sample is None:
            return None  # gone: receive reports the exit
        cpu_s, state = sample
        if cpu_s > self.last_cpu_s or state == "R":
            self.last_cpu_s, self.last_progress = cpu_s, now
        if cpu_s - self.started_cpu_s > RUNAWAY_CPU_S:
            return f"{cpu_s - self.started_cpu_s:.0f} s of CPU on one request (runaway)"
        if now - self.last_progress > hang_s:
            return f"no CPU used for {now - self.last_progress:.1f} s (state {state})"
        return None


def requests(connection):
    """In the worker: each message the node sends, until it sends None or the pipe breaks."""
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        yield message


class WorkerProcess:

    def __init__(self, target, args: tuple, name: str):
        """Start ``target(connection, *args)`` in a spawned process called ``name``."""
        self._target, self._args, self.name = target, args, name
        self.starts = 0
        self._start()

    def _start(self) -> None:
        context = multiprocessing.get_context("spawn")
        self._connection, child = context.Pipe()
        self.process = context.Process(target=self._target, args=(child, *self._args), name=self.name, daemon=True)
        self.process.start()
        child.close()
        self.starts += 1

    def restart(self) -> None:
        """Kill the worker (it died or hangs) and start a fresh one."""
        self.kill()
        self._start()

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(timeout=2.0)
        self._connection.close()

    def receive(self, timeout_s: float = 0.0):
        """(what, payload) or None if nothing came within ``timeout_s``; ("exited", code) if the worker died."""
        try:
            if self._connection.poll(timeout_s):
                return self._connection.recv()
        except (EOFError, OSError, ValueError):  # ValueError: a closed pipe (killed)
            pass
        if not self.process.is_alive():
            return ("exited", self.process.exitcode)
        return None

    def close(self) -> None:
        try:
            self._connection.send(None)
        except (BrokenPipeError, OSError, ValueError):
            pass
        self.process.join(timeout=2.0)
        if self.process.is_alive():
            self.process.terminate()
