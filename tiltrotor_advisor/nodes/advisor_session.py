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

from ..advisory.plan import DecisionPlan, PlanReference
from ..advisory.planner_process import PlannerProcess
from ..advisory.replan import ReplanRequest, ReplanResult, fallback
from ..advisory.takeoff_advisor import TakeoffAdvisor
from ..advisory.whatif import WHATIF_MAX_ITERATIONS
from ..advisory.whatif_process import WhatIfPlanner
from ..model.parameters import Parameters
from ..model.states import DISTANCE, HEIGHT, airspeed_ft_s
from ..model.units import KNOT_TO_FT_S
from ..takeoff.procedure import TakeoffProcedure
from ..takeoff.rules import PROBLEMS
from . import conversion

SUBSCRIBER_WAIT_S = 10.0
WHATIF_READY_WAIT_S = 120.0  # a first start compiles the model in each worker


@dataclass(frozen=True)
class AdvisorConfig:
    """Everything a session is built for (nodes/advisor.py reads it from the parameters)."""

    params: Parameters
    procedure: TakeoffProcedure
    governor: str
    runway_available_ft: float
    replan_timeout_s: float = 0.8
    replan_max_iterations: int = 100
    test_replan_delay_s: float = 0.0
    whatif: bool = True
    whatif_max_iterations: int = WHATIF_MAX_ITERATIONS
    wait_for_subscribers: int = 0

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
        self.error = ""  # why there is no plan (the planner failed)
        self.lock = threading.Lock()
        self.plan_status, self.plan_detail = Advisory.PLAN_NONE, reason
        self.ready = threading.Event()  # the plan is there, or the planner failed (``error``)
        self.announce = False  # set by activation: publish the references once the plan is there
        self.announced = False
        self.published_index = None
        self.pending_index = None  # analysed point whose CTO/RTO are to be published (off the state callback)
        self.failure = None  # dict once a failure has been seen
        self.planner = PlannerProcess(config.params, config.procedure, config.governor, config.replan_max_iterations)
        # started now, so that their imports overlap the planning
        self.whatif = WhatIfPlanner(PROBLEMS if config.whatif else (), config.params, config.procedure,
                                    config.governor, config.whatif_max_iterations)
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

    # --- failure -> re-plan -------------------------------------------------------------------
    def failure_detected(self, values: dict, power_before_hp: float) -> None:
        state, control = conversion.model_state(values)
        if not math.isfinite(power_before_hp):
            power_before_hp = values["power_required_hp"]
        config = self.config
        with self.lock:
            stood, aircraft = self.core.failure_advice, self.core.failure_aircraft()
        request = ReplanRequest(values["time_s"], state, control, power_before_hp, stood.action,
                                values["on_ground"], config.replan_max_iterations, config.test_replan_delay_s,
                                aircraft)
        self.failure = {"action": stood.action, "request": request, "detected": time.monotonic(),
                        "deadline": time.monotonic() + config.replan_timeout_s, "answered": False}
        self._set_status(Advisory.PLAN_REPLANNING,
                         f"engine failure at {values['distance_ft']:.0f} ft, {values['height_ft']:.1f} ft: "
                         f"{stood.action.upper()} ({stood.reason_detail}); re-planning from the actual state"
                         + (f" for the estimated aircraft ({aircraft.describe()})" if aircraft.uses_estimate else ""))
        self.log.warning(self.plan_detail)
        self.planner.send(request)

    def publish_nearest(self, index: int) -> None:
        """Ask the listener to publish the CTO and RTO for a failure at analysed point ``index``."""
        if index != self.published_index:
            self.published_index = index
            with self.lock:
                self.pending_index = index

    def _listen(self) -> None:
        """The planner's answers (plan, re-plans), the re-plan deadline and the references."""
        while self.running:
            message = self.planner.receive(0.005)
            with self.lock:
                index, self.pending_index = self.pending_index, None
            if index is not None and self.failure is None and self.announced:
                self._publish_precomputed(index)
            for error in self.whatif.serve(self.core, self.lock) if self.core is not None else ():
                self.log.error(error)
            if self.announce and not self.announced and self.plan is not None:
                self._wait_for_subscribers()
                self.announced = True
                self.published_index = 0
                self._publish_precomputed(0)  # for a failure at brake release, until states arrive
            failure = self.failure
            if failure is not None and not failure["answered"] and time.monotonic() > failure["deadline"]:
                self._fly_fallback("the re-plan took longer than replan_timeout_s = "
                                   f"{self.config.replan_timeout_s:g} s")
            if message is None:
                continue
            what, payload = message
            if what == "plan":
                self._install(payload)
            elif what == "replanned":
                self._replanned(payload)
            elif what in ("error", "replan_error", "exited"):
                detail = f"planner: {payload}"
                if self.running:
                    self.log.error(detail)
                if self.plan is None:
                    self.error = detail
                    self._set_status(Advisory.PLAN_NONE, detail)
                    self.ready.set()
                if failure is not None and not failure["answered"]:
                    self._fly_fallback(detail)
                if what == "exited":
                    return

    def _install(self, plan: DecisionPlan) -> None:
        core = TakeoffAdvisor(plan, self.config.runway_available_ft)
        # the takeoff, released when the plan is announced, does not share the cores with their start
        for error in self.whatif.load(WHATIF_READY_WAIT_S, lambda: self.running):
            self.log.warning(error)
        with self.lock:
            self.core = core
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
        failure = self.failure
        if failure is None or failure["answered"]:
            self.log.warning(f"re-plan answer after the fallback was flown ({result.total_time_s:.3f} s), ignored")
            return
        if result.status != "optimal":
            self._fly_fallback(f"the re-plan ended {result.status} ({result.solver_status})")
            return
        failure["answered"] = True
        state = failure["request"].state
        reference = PlanReference(result.problem, result.status, result.runway_required_ft, state[DISTANCE],
                                  state[HEIGHT], airspeed_ft_s(state) / KNOT_TO_FT_S, result.trajectory)
        self._publish_active(reference, "replanned", result.start_time_s)
        latency = time.monotonic() - failure["detected"]
        how = (f"{result.iterations} iterations, from {result.warm_from}" if result.warm_from
               else result.detail or result.solver_status)
        self._set_status(Advisory.PLAN_REPLANNED,
                         f"{result.problem.upper()} re-planned from the actual state in {latency * 1e3:.0f} ms "
                         f"({how}): runway required {result.runway_required_ft:.0f} ft")
        self.log.info(self.plan_detail)

    def _fly_fallback(self, reason: str) -> None:
        failure = self.failure
        failure["answered"] = True
        backup = fallback(self.plan, failure["request"], reason)
        reference = self.plan.reference(backup.index, backup.problem)
        self._publish_active(reference, "fallback", backup.start_time_s)
        self._set_status(Advisory.PLAN_FALLBACK,
                         f"{reason}: flying the precomputed {backup.problem.upper()} for a failure at "
                         f"{reference.failure_distance_ft:.0f} ft")
        self.log.warning(self.plan_detail)
        self.node.publish_health(level="warn", text=self.plan_detail)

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

    def _publish_active(self, reference: PlanReference, source: str, start_time_s: float) -> None:
        stamp = self.node.get_clock().now().to_msg()
        self.node.publish_reference("active", conversion.reference_message(reference, stamp, source, True,
                                                                           start_time_s),
                                    conversion.path_message(reference, stamp))

    def close(self) -> None:
        """Stop the listener and the planner and what-if processes (waits for them, a few seconds at most)."""
        self.running = False
        if self.listener is not threading.current_thread():
            self.listener.join(timeout=5.0)
        self.planner.close()
        self.whatif.close()
