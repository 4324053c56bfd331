"""A worker in its own process and the pipe to it: what the planner process and the what-if workers share.

The worker is spawned (a fresh interpreter: no solver state copied from the node) and daemonic; ``receive``
returns its next message within a timeout, or ("exited", code) once it has died; ``close`` asks it to end
(a None on the pipe), then terminates it if it has not within 2 s; ``restart`` kills it (a worker that died
or hangs) and starts a fresh one with the same arguments.  In the worker, ``requests`` gives the node's
messages until then.
"""

from __future__ import annotations

import multiprocessing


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
