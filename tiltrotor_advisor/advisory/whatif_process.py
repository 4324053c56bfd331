"""The what-if planner: one process per problem (CTO, RTO), so both solve at once on two cores and no solve
ever holds up the state callback.

Each worker starts with the node (importing CasADi and the model while the planner plans), waits for the
word that the decision plan is in the disk cache (``load``), reads it, flies one solve at the procedure's own
failure point so that every solver is built and every compiled library loaded, says ``ready`` -- the node
releases the takeoff only then, so no start-up competes with it -- and then answers requests (a FlightState and an
Aircraft) with FailureAnswers, each warm-started from its previous answer.  The node sends a worker the
latest state whenever it is free (advisory/takeoff_advisor.py says what).  Answers travel without their
trajectories: the advisory needs the runway, the status and the state it was solved for.
"""

from __future__ import annotations

import os
import threading
import time
import traceback
from dataclasses import replace

from ..model.parameters import Parameters
from ..takeoff.pilot_delay import initial_condition
from ..takeoff.procedure import TakeoffProcedure
from .plan import compute_plan
from .whatif import WHATIF_MAX_ITERATIONS, Aircraft, FailureAnswer, FlightState, solve_failure_at
from .worker_process import Progress, WorkerProcess, requests

# the workers' scheduling priority below the nodes' (nice 10 of 19): a what-if answer is best effort, the
# advisory for every state is not
NICENESS = 10
HANG_S = 5.0  # a worker with a request outstanding that uses no CPU this long hangs (worker_process.Progress)
MAX_RESTARTS = 3  # a worker that dies more often than this is given up (the plan answers for it)


def _nominal_failure_state(procedure: TakeoffProcedure, params: Parameters) -> FlightState:
    initial = initial_condition(procedure, params)
    history = initial.delay_history
    control = (history["thrust_lb"][0], initial.control[1], initial.control[2])
    return FlightState(initial.failure.time_s, tuple(history["states"][0]), control,
                       initial.failure.power_before_failure_hp, False)


def _serve(connection, problem: str, params: Parameters, procedure: TakeoffProcedure, governor: str,
           max_iterations: int, niceness: int = NICENESS) -> None:
    os.nice(niceness)  # real time: the state callback, the simulator and the recorder come first
    try:
        if connection.recv() != "load":  # None: closed before the plan was there
            return
        plan = compute_plan(params, procedure, governor)
        solve_failure_at(problem, _nominal_failure_state(procedure, params), Aircraft(params, procedure), plan,
                         max_iterations=max_iterations)
        connection.send(("ready", problem))
    except Exception as error:  # the node reports it and advises from the plan
        connection.send(("error", f"{type(error).__name__}: {error}\n{traceback.format_exc()}"))
        return
    warm = None
    for flight, aircraft, cap in requests(connection):
        try:
            answer, warm_next = solve_failure_at(problem, flight, aircraft, plan, warm=warm,
                                                 max_iterations=min(cap, max_iterations))
            warm = warm_next  # None after a failed solve: the next one starts from the plan's nearest point
            connection.send(("answer", replace(answer, trajectory=None)))
        except Exception as error:
            warm = None
            connection.send(("whatif_error", f"{type(error).__name__}: {error}"))


class WhatIfProcess(WorkerProcess):
    """One what-if worker: ``send`` a (FlightState, Aircraft, iteration cap) when ``free``; ``receive`` its
    answers (the cap is the lower of the request's and the worker's own)."""

    def __init__(self, problem: str, params: Parameters, procedure: TakeoffProcedure = TakeoffProcedure(),
                 governor: str = "off", max_iterations: int = WHATIF_MAX_ITERATIONS, niceness: int = NICENESS):
        super().__init__(_serve, (problem, params, procedure, governor, max_iterations, niceness),
                         f"tiltrotor_whatif_{problem}")
        self.problem = problem
        self.ready = False
        self.busy = False
        self.progress: Progress | None = None  # of the request outstanding
        self.sent_state_time_s: float | None = None
        self.loaded = False

    @property
    def free(self) -> bool:
        return self.ready and not self.busy

    def load(self) -> None:
        """The decision plan is in the disk cache: read it, warm up, say ready."""
        self.loaded = True
        self._connection.send("load")

    def restart(self) -> None:
        """A fresh worker (this one died or hangs); it loads the plan again if this one had."""
        super().restart()
        self.ready = self.busy = False
        self.sent_state_time_s, self.progress = None, None
        if self.loaded:
            self.load()

    def send(self, flight: FlightState, aircraft: Aircraft, max_iterations: int) -> None:
        self.busy, self.progress = True, Progress(self.process.pid, time.monotonic())
        self.sent_state_time_s = flight.time_s
        self._connection.send((flight, aircraft, max_iterations))

    def receive(self, timeout_s: float = 0.0):
        """(what, payload) or None; ("exited", code) if the worker died."""
        message = super().receive(timeout_s)
        if message is not None and message[0] == "ready":
            self.ready = True
        elif message is not None and message[0] in ("answer", "whatif_error"):
            self.busy, self.progress = False, None
        return message


class WhatIfPlanner:
    """The what-if workers of one advisor (one per problem) and the traffic between them and its core.

    ``load`` once the plan is cached (waits until they are ready, ``ready_wait_s`` at most); ``serve``, off the
    state callback, passes their answers to the core and the core's latest state to every free worker
    (real time); ``collect`` only keeps each answer for ``answer`` (lockstep: the core asks).  A worker that
    died, or hangs on a request (no CPU used for ``hang_s``: worker_process.Progress), is killed and started anew
    (``restarts``), at most
    ``max_restarts`` times; ``down`` says which are not answering now.  Both return the errors met."""

    def __init__(self, problems, params: Parameters, procedure: TakeoffProcedure, governor: str,
                 max_iterations: int = WHATIF_MAX_ITERATIONS, hang_s: float = HANG_S,
                 max_restarts: int = MAX_RESTARTS, niceness: int = NICENESS):
        self.workers = [WhatIfProcess(problem, params, procedure, governor, max_iterations, niceness)
                        for problem in problems]
        self.hang_s, self.max_restarts = hang_s, max_restarts
        self.errors: list[str] = []
        self.restarts = 0
        self.lost: list[str] = []  # problems given up on (restarted max_restarts times)
        self.answers: dict[str, FailureAnswer] = {}  # collect(): the latest answer of each problem
        self.arrived = threading.Condition()

    def worker(self, problem: str) -> WhatIfProcess | None:
        return next((w for w in self.workers if w.problem == problem), None)

    def _note(self, worker: WhatIfProcess, message) -> str | None:
        what, payload = message
        if what not in ("error", "whatif_error", "exited"):
            return None
        error = f"what-if {worker.problem} planner: {payload}"
        if what != "whatif_error":
            error += self._restart(worker)
        self.errors.append(error)
        return error

    def _restart(self, worker: WhatIfProcess) -> str:
        if worker.starts > self.max_restarts:
            worker.kill()
            self.workers.remove(worker)
            self.lost.append(worker.problem)
            return f"; given up after {self.max_restarts} restarts: the plan answers for it"
        worker.restart()
        self.restarts += 1
        return f"; restarted ({worker.starts - 1} of {self.max_restarts})"

    def _check_hung(self, worker: WhatIfProcess) -> str | None:
        why = worker.progress.hung(self.hang_s, time.monotonic()) if worker.busy and worker.progress else None
        if why is not None:
            error = (f"what-if {worker.problem} planner: hung on its request ({why})"
                     + self._restart(worker))
            self.errors.append(error)
            return error
        return None

    def load(self, ready_wait_s: float, running=lambda: True) -> list[str]:
        for worker in self.workers:
            worker.load()
        errors, waited_until = [], time.monotonic() + ready_wait_s
        while running() and time.monotonic() < waited_until and not all(w.ready for w in self.workers):
            for worker in list(self.workers):
                message = worker.receive(0.01)
                if message is not None and (error := self._note(worker, message)):
                    errors.append(error)
        if not all(w.ready for w in self.workers):
            errors.append(f"the what-if planners were not ready within {ready_wait_s:g} s; the plan answers until "
                          "they are")
        return errors

    def serve(self, core, lock) -> list[str]:
        errors = []
        for worker in list(self.workers):
            message = worker.receive()
            if message is not None:
                if message[0] == "answer":
                    with lock:
                        core.on_answer(message[1])
                elif error := self._note(worker, message):
                    errors.append(error)
                    continue
            if error := self._check_hung(worker):
                errors.append(error)
                continue
            if worker.free:
                with lock:
                    request = core.whatif_request(worker.problem, worker.sent_state_time_s)
                if request is not None:
                    worker.send(*request)
        return errors

    # --- lockstep: the core asks (advisory/lockstep.py's Planners) ------------------------------------------
    def collect(self) -> list[str]:
        """Keep each worker's answer for ``answer``; restart the dead and the hung."""
        errors = []
        for worker in list(self.workers):
            message = worker.receive()
            if message is not None and message[0] == "answer":
                with self.arrived:
                    self.answers[worker.problem] = message[1]
                    self.arrived.notify_all()
            elif message is not None and message[0] == "whatif_error":
                with self.arrived:
                    self.answers[worker.problem] = None
                    self.arrived.notify_all()
                errors.append(self._note(worker, message))
            elif message is not None and (error := self._note(worker, message)):
                errors.append(error)
                with self.arrived:
                    self.arrived.notify_all()
            elif error := self._check_hung(worker):
                errors.append(error)
                with self.arrived:
                    self.arrived.notify_all()
        return errors

    def submit(self, problem: str, request: tuple) -> None:
        worker = self.worker(problem)
        if worker is None or not worker.ready:
            raise LookupError(f"the what-if {problem} planner is down")
        with self.arrived:
            self.answers.pop(problem, None)
        worker.send(*request)

    def answer(self, problem: str, wait_s: float) -> FailureAnswer | None:
        """The answer to the request submitted, waiting up to ``wait_s`` for it; LookupError if the worker died
        or hangs meanwhile (it is restarted)."""
        worker = self.worker(problem)
        deadline = time.monotonic() + wait_s
        with self.arrived:
            while problem not in self.answers:
                if worker is None or worker not in self.workers or not worker.busy:
                    raise LookupError(f"the what-if {problem} planner was lost before it answered")
                left = deadline - time.monotonic()
                if left <= 0.0:
                    raise LookupError(f"the what-if {problem} planner did not answer within {wait_s:g} s")
                self.arrived.wait(min(left, 0.05))
            return self.answers.pop(problem)

    def down(self) -> list[str]:
        """The problems whose planner is not answering now (starting again, or given up)."""
        return [w.problem for w in self.workers if w.loaded and not w.ready] + list(self.lost)

    def describe(self) -> str:
        return self.errors[-1] if self.errors else ("running" if self.workers else "off")

    def close(self) -> None:
        for worker in self.workers:
            worker.close()
