"""One configuration of the advisor at work: the plan, the processes that solve from it and the references.

A session is built at configure (and again when a parameter that shapes the plan changes on the ground) for
one ``AdvisorConfig``: it starts the planner process (the decision plan, then re-plans after a failure) and
the what-if processes (the CTO and RTO from the latest state), and a listener thread that takes their
answers, keeps the re-plan deadline and publishes the CTO and RTO references.  The state callback asks the
session's ``core`` (advisory/takeoff_advisor.py) under ``lock`` and never waits for a solve.  ``close`` stops
the thread and the processes.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace

from tiltrotor_msgs.msg import Advisory

from ..advisory.failure_response import (FALLBACK, REPLAN_TIMEOUT_S, REPLANNED, ActiveReference, FailureResponse,
                                         ResponseSettings)
from ..advisory.lockstep import Cadence, LockstepAdvisor
from ..advisory.plan import DecisionPlan
from ..advisory.planner_process import PlannerProcess
from ..advisory.replan import REPLAN_MAX_ITERATIONS, ReplanRequest, ReplanResult
from ..advisory.takeoff_advisor import TakeoffAdvisor
from ..advisory.whatif import WHATIF_MAX_ITERATIONS, FlightState
from ..advisory.whatif_process import HANG_S, NICENESS, WhatIfPlanner
from ..advisory.worker_process import Progress
from ..model.parameters import Parameters
from ..takeoff.procedure import TakeoffProcedure
from ..takeoff.rules import PROBLEMS
from . import conversion

SUBSCRIBER_WAIT_S = 10.0
WHATIF_READY_WAIT_S = 120.0  # a first start compiles the model in each worker
LOCKSTEP_WAIT_S = 30.0  # lockstep: STALE only after this long (wall clock) without a state
PLAN_STATUS = {REPLANNED: Advisory.PLAN_REPLANNED, FALLBACK: Advisory.PLAN_FALLBACK}


@dataclass(frozen=True)
class AdvisorConfig:
    """Everything a session is built for (nodes/advisor.py reads it from the parameters)."""

    params: Parameters
    procedure: TakeoffProcedure
    governor: str
    runway_available_ft: float
    replan_timeout_s: float = REPLAN_TIMEOUT_S
    replan_max_iterations: int = REPLAN_MAX_ITERATIONS
    test_replan_delay_s: float = 0.0
    whatif: bool = True
    whatif_max_iterations: int = WHATIF_MAX_ITERATIONS
    wait_for_subscribers: int = 0
    lockstep: bool = False  # simulated time: answers used at the cadence's latencies (advisory/lockstep.py)
    cadence: Cadence = Cadence()
    lockstep_wait_s: float = LOCKSTEP_WAIT_S
    worker_hang_s: float = HANG_S

    @property
    def response_settings(self) -> ResponseSettings:
        return ResponseSettings(self.replan_timeout_s, self.replan_max_iterations, self.test_replan_delay_s)

    def shapes_the_plan_differently(self, other: "AdvisorConfig") -> bool:
        """A change that needs a new plan (anything but the runway available)."""
        return replace(self, runway_available_ft=other.runway_available_ft) != other

    def describe(self) -> str:
        return (f"{self.params.weight_lb:g} lb, runway {self.runway_available_ft:g} ft, governor {self.governor}, "
                f"wind {self.params.wind_kn:g} kn")


class AdvisorSession:

    def __init__(self, node, config: AdvisorConfig, reason: str = "computing the decision plan"):
        self.node, self.config = node, config
        self.log = node.get_logger()
        self.plan: DecisionPlan | None = None  # from the planner process, without its warm starts
        self.core: TakeoffAdvisor | None = None  # the advisor's logic, once the plan is there
        self.lockstep: LockstepAdvisor | None = None  # with config.lockstep: the core with its cadence
        self.error = ""  # why there is no plan (the planner failed)
        self.lock = threading.Lock()
        self.plan_status, self.plan_detail = Advisory.PLAN_NONE, reason
        self.ready = threading.Event()  # the plan is there, or the planner failed (``error``)
        self.announce = False  # set by activation: publish the references once the plan is there
        self.announced = False
        self.published_index = None
        self.pending_index = None  # analysed point whose CTO/RTO are to be published (off the state callback)
        self.response: FailureResponse | None = None  # real time: the failure response, once a failure is seen
        self.settled: ActiveReference | None = None  # what the failure response settled on, once published
        self.planner = PlannerProcess(config.params, config.procedure, config.governor, config.replan_max_iterations)
        self.planner_up = False  # the planner has sent its plan (again, after a restart) and answers re-plans
        self.planner_progress: Progress | None = None  # of the re-plan request outstanding (None: none)
        self.planner_restarts = 0
        self.replan_answers: list = []  # lockstep: the planner's answers for the core to take
        self.replan_arrived = threading.Condition()
        # started now, so that their imports overlap the planning
        # lockstep: the simulation waits for every what-if answer, so nothing is gained by lowering their priority
        self.whatif = WhatIfPlanner(PROBLEMS if config.whatif else (), config.params, config.procedure,
                                    config.governor, config.whatif_max_iterations, config.worker_hang_s,
                                    niceness=0 if config.lockstep else NICENESS)
        self.running = True
        self.listener = threading.Thread(target=self._listen, name="planner_listener", daemon=True)
        self.listener.start()

    def status(self) -> tuple[int, str]:
        with self.lock:
            return self.plan_status, self.plan_detail

    def _set_status(self, status: int, detail: str) -> None:
        with self.lock:
            self.plan_status, self.plan_detail = status, detail

    def set_runway_available(self, runway_ft: float) -> None:
        with self.lock:
            self.config = replace(self.config, runway_available_ft=float(runway_ft))
            if self.core is not None:
                self.core.runway_available_ft = float(runway_ft)

    @property
    def failure(self):
        """The failure response once a failure has been seen (None before)."""
        if self.lockstep is not None:
            return self.lockstep.response if self.lockstep.response.started else None
        return self.response

    def down(self) -> list[str]:
        """What is not answering now: a planner or what-if process starting again or given up."""
        down = [f"what-if {problem} planner" for problem in self.whatif.down()]
        if self.plan is not None and not self.planner_up:
            down.insert(0, "re-plan process")
        return down

    def processes(self) -> str:
        """The worker processes and their pids (for /diagnostics: an operator, or a fault test, can find them)."""
        return ", ".join([f"re-plan {self.planner.process.pid}"]
                         + [f"what-if {w.problem} {w.process.pid}" for w in self.whatif.workers])

    # --- state -> advice --------------------------------------------------------------------------------
    def advise(self, flight: FlightState, engine_failed: bool, power_before_hp: float, describe_failure):
        """The advice for one state (under ``lock``), and the trajectory to fly if the failure response settled
        at it; ``describe_failure()`` is called once, for the log, at the first failed state."""
        if self.lockstep is not None:  # not under ``lock``: it may wait for an answer the listener takes in
            first = engine_failed and not self.core.engine_failed
            step = self.lockstep.on_state(flight, engine_failed)
            if first:
                self._failure_started(self.lockstep.response, describe_failure())
            if step.active is not None:
                self._settled(step.active)
            return step.advice
        with self.lock:
            first = engine_failed and not self.core.engine_failed
            advice = self.core.on_state(flight, engine_failed)
        if first:
            self._failure_detected(power_before_hp, describe_failure())
        return advice

    # --- failure -> re-plan (real time) ---------------------------------------------------------------
    def _failure_detected(self, power_before_hp: float, where: str) -> None:
        config = self.config
        with self.lock:
            stood, aircraft, failed = self.core.failure_advice, self.core.failure_aircraft(), self.core.failure_state
        response = FailureResponse(self.plan, config.runway_available_ft, config.response_settings, time.monotonic,
                                   self._send_replan)
        self.response = response  # before begin: a lost planner settles it at once
        response.begin(failed, stood.action, aircraft, power_before_hp, f" ({stood.reason_detail})")
        self._failure_started(response, where)

    def _send_replan(self, request: ReplanRequest) -> None:
        if not self.planner_up:
            raise BrokenPipeError("the re-plan process is down (restarting)")
        self.planner_progress = Progress(self.planner.process.pid, time.monotonic())
        self.planner.send(request)

    def _failure_started(self, response: FailureResponse, where: str) -> None:
        self.log.warning(f"{where}: {response.detail}")
        if response.answered:  # at once: the planner is down
            if self.lockstep is None:
                self._settled(response.active)
            return
        self._set_status(Advisory.PLAN_REPLANNING, response.detail)

    def _settled(self, active: ActiveReference) -> None:
        """The failure response has its answer: publish it (once) and say so."""
        with self.lock:
            if active is self.settled:
                return
            self.settled = active
            self.core.act_on(active)
        self._publish_active(active)
        self._set_status(PLAN_STATUS[active.source], active.detail)
        if active.source == FALLBACK:
            self.log.warning(active.detail)
            self.node.publish_health(level="warn", text=active.detail)
        else:
            self.log.info(active.detail)

    def publish_nearest(self, index: int) -> None:
        """Ask the listener to publish the CTO and RTO for a failure at analysed point ``index``."""
        if index != self.published_index:
            self.published_index = index
            with self.lock:
                self.pending_index = index

    # --- lockstep: what LockstepAdvisor asks of its planners (advisory/lockstep.py's Planners) -------------
    def submit_whatif(self, problem: str, request: tuple) -> None:
        try:
            self.whatif.submit(problem, request)
        except (LookupError, BrokenPipeError, OSError) as error:
            self.log.warning(f"what-if {problem} not asked: {error}")

    def whatif_answer(self, problem: str, wait: bool):
        if self.whatif.worker(problem) is None:
            raise LookupError(f"no what-if {problem} planner")
        return self.whatif.answer(problem, math.inf if wait else 0.0)  # until it answers or hangs

    def submit_replan(self, request: ReplanRequest) -> None:
        with self.replan_arrived:
            self.replan_answers.clear()
        self._send_replan(request)

    def replan_answer(self, wait: bool) -> ReplanResult | None:
        """The re-plan's answer; with ``wait``, until it comes or the process is lost (it died, or hangs: the
        listener's Progress check restarts it)."""
        with self.replan_arrived:
            while not self.replan_answers:
                if not self.planner_up:
                    raise LookupError("the re-plan process was lost before it answered")
                if not wait:
                    return None
                self.replan_arrived.wait(0.05)
            return self.replan_answers.pop(0)

    # --- the listener ----------------------------------------------------------------------------------
    def _listen(self) -> None:
        """The planner's answers (plan, re-plans), the re-plan deadline, the workers' health and the references."""
        while self.running:
            message = self.planner.receive(0.005)
            with self.lock:
                index, self.pending_index = self.pending_index, None
            if index is not None and self.failure is None and self.announced:
                self._publish_precomputed(index)
            if self.core is not None:
                errors = self.whatif.collect() if self.lockstep is not None else self.whatif.serve(self.core, self.lock)
                for error in errors:
                    self.log.error(error)
                if errors:  # at once, not at the next 1 Hz report: a worker may be back within a second
                    self.node.publish_health()
            if self.announce and not self.announced and self.plan is not None:
                self._wait_for_subscribers()
                self.announced = True
                self.published_index = 0
                self._publish_precomputed(0)  # for a failure at brake release, until states arrive
            response = self.response
            if response is not None and not response.answered and (active := response.poll()) is not None:
                self._settled(active)
            # (not when a message came: it may be the answer, sent while this thread waited for a core)
            if message is None and self.planner_up and self.planner_progress is not None \
                    and (why := self.planner_progress.hung(self.config.worker_hang_s, time.monotonic())):
                self._restart_planner(f"hung on the re-plan ({why})")
            if message is None:
                continue
            what, payload = message
            if what == "plan":
                self._install(payload)
            elif what == "replanned":
                self.planner_progress = None
                self._replanned(payload)
            elif what in ("error", "replan_error", "exited"):
                self._planner_error(what, payload)
                if what == "exited" and self.plan is None:
                    return

    def _planner_error(self, what: str, payload) -> None:
        detail = f"planner: {payload}"
        if self.running:
            self.log.error(detail)
        if self.plan is None:
            self.error = detail
            self._set_status(Advisory.PLAN_NONE, detail)
            self.ready.set()
            return
        if what == "replan_error":
            self.planner_progress = None
            self._lost(detail)
        elif what in ("exited", "error") and self.running:
            self._restart_planner(detail)

    def _restart_planner(self, why: str) -> None:
        self.planner_up = False
        self.planner_progress = None
        self._lost(f"the re-plan process {why}")
        if not self.running:
            return
        self.planner_restarts += 1
        self.log.error(f"re-plan process: {why}; restarting it (restart {self.planner_restarts})")
        self.node.publish_health(level="error", text=f"re-plan process down: {why}")
        self.planner.restart()

    def _lost(self, why: str) -> None:
        """The planner cannot answer the re-plan outstanding: the failure response flies the fallback."""
        response = self.response
        if response is not None and (active := response.planner_lost(why)) is not None:
            self._settled(active)
        with self.replan_arrived:
            self.replan_arrived.notify_all()

    def _install(self, plan: DecisionPlan) -> None:
        if self.plan is not None:  # a restarted planner, with its plan again: it answers re-plans again
            self.planner_up = True
            self.log.info("re-plan process up again")
            return
        # the takeoff, released when the plan is announced, does not share the cores with their start
        for error in self.whatif.load(WHATIF_READY_WAIT_S, lambda: self.running):
            self.log.warning(error)
        lockstep = (LockstepAdvisor(plan, self.config.runway_available_ft, self, self.config.response_settings,
                                    self.config.cadence, [w.problem for w in self.whatif.workers])
                    if self.config.lockstep else None)
        core = lockstep.core if lockstep is not None else TakeoffAdvisor(plan, self.config.runway_available_ft)
        with self.lock:
            self.core = core
            self.lockstep = lockstep
        self.planner_up = True
        self.plan = plan
        tdp = plan.tdp or {}
        required = plan.field_length_required_ft
        self._set_status(Advisory.PLAN_PRECOMPUTED,
                         f"decision plan {'read from the cache' if plan.from_cache else 'computed'} "
                         f"({plan.compute_time_s:.1f} s) for {self.config.describe()}; TDP at "
                         f"{tdp.get('distance_ft', math.nan):.0f} ft, field length required "
                         + (f"{required:.0f} ft" if required is not None else "none (no TDP works)"))
        self.log.info(self.plan_detail)
        self.ready.set()

    def _replanned(self, result: ReplanResult) -> None:
        if self.lockstep is not None:
            with self.replan_arrived:
                self.replan_answers.append(result)
                self.replan_arrived.notify_all()
            return
        response = self.response
        if response is None or response.answered:
            self.log.warning(f"re-plan answer after the fallback was flown ({result.total_time_s:.3f} s), ignored")
            return
        if (active := response.on_result(result)) is not None:
            self._settled(active)

    # --- publishing ------------------------------------------------------------------------------
    def _wait_for_subscribers(self) -> None:
        wanted = self.config.wait_for_subscribers
        publisher = self.node.advisory_publisher
        waited_until = time.monotonic() + SUBSCRIBER_WAIT_S
        while publisher.get_subscription_count() < wanted and time.monotonic() < waited_until and self.running:
            time.sleep(0.01)
        count = publisher.get_subscription_count()
        if count < wanted:
            self.log.warning(f"{count} of wait_for_subscribers = {wanted} subscriptions to the advisory topic "
                             f"after {SUBSCRIBER_WAIT_S:g} s; going on")

    def _publish_precomputed(self, index: int) -> None:
        stamp = self.node.get_clock().now().to_msg()
        for problem in PROBLEMS:
            reference = self.plan.reference(index, problem)
            self.node.publish_reference(problem, conversion.reference_message(reference, stamp, "precomputed", False,
                                                                              math.nan),
                                        conversion.path_message(reference, stamp))

    def _publish_active(self, active: ActiveReference) -> None:
        stamp = self.node.get_clock().now().to_msg()
        self.node.publish_reference("active", conversion.reference_message(active.reference, stamp, active.source,
                                                                           True, active.start_time_s),
                                    conversion.path_message(active.reference, stamp))

    def close(self) -> None:
        """Stop the listener and the planner and what-if processes (waits for them, a few seconds at most)."""
        self.running = False
        if self.listener is not threading.current_thread():
            self.listener.join(timeout=5.0)
        self.planner.close()
        self.whatif.close()
