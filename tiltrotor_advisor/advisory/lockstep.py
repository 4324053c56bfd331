"""The advisor on simulated time, ROS-free: each state advised, what-if answers and the failure response
taken at fixed simulated latencies, so that what it says depends on what is computed, never on when.

``LockstepAdvisor`` is what the campaign (campaign/closed_loop.py, solving in-process) and the advisor node
with ``lockstep`` (nodes/advisor_session.py, its planner processes) both run.  Its rule:

* each what-if planner (CTO, RTO) takes the latest state when it has no request outstanding; its answer is
  used from the first state at least ``Cadence.latency_s(problem)`` later (a planner that has not answered by
  then is waited for: ``Planners.whatif_answer(..., wait=True)``);
* the first state that shows the failure begins the failure response (failure_response.py), whose clock is
  the state time: the re-plan's answer is used from ``Cadence.replan_latency_s`` after the failure, and the
  fallback flown if it is not there by ``replan_timeout_s``.

The latencies are what the solves take on this machine when it is idle (docs/advisory.md: CTO what-ifs
28-29 Hz, RTO 10-11 Hz, the re-plan 42-56 ms), rounded up to the simulator's 20 ms steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Protocol

from ..takeoff.rules import CTO, PROBLEMS
from .advice import Advice
from .failure_response import ActiveReference, FailureResponse, ResponseSettings
from .plan import DecisionPlan
from .replan import ReplanRequest, ReplanResult, replan
from .takeoff_advisor import TakeoffAdvisor
from .whatif import FailureAnswer, FlightState, solve_failure_at

CTO_LATENCY_S = 0.04  # simulated: a CTO what-if takes 35 ms idle (28-29 Hz)
RTO_LATENCY_S = 0.1  # simulated: an RTO what-if takes 90-100 ms idle (10-11 Hz)
REPLAN_LATENCY_S = 0.1  # simulated: a re-plan takes 42-56 ms idle (up to two solves: the other action too)


@dataclass(frozen=True)
class Cadence:
    """When answers are used, in simulated time after the state they were asked for."""

    cto_latency_s: float = CTO_LATENCY_S
    rto_latency_s: float = RTO_LATENCY_S
    replan_latency_s: float = REPLAN_LATENCY_S

    def latency_s(self, problem: str) -> float:
        """A what-if answer's, by problem."""
        return self.cto_latency_s if problem == CTO else self.rto_latency_s

    def __post_init__(self):
        for name in ("cto_latency_s", "rto_latency_s", "replan_latency_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 10.0):
                raise ValueError(f"{name} = {value!r} s is outside its valid range 0 to 10 s")


class Planners(Protocol):
    """Who solves: ``submit_*`` a request, ``*_answer`` its answer (None while not in; ``wait``: until it is
    in, or the planner is lost: then LookupError with the reason)."""

    def submit_whatif(self, problem: str, request: tuple) -> None: ...

    def whatif_answer(self, problem: str, wait: bool) -> FailureAnswer | None: ...

    def submit_replan(self, request: ReplanRequest) -> None: ...

    def replan_answer(self, wait: bool) -> ReplanResult | None: ...


@dataclass(frozen=True)
class Step:
    """What one state gives: the advice, the trajectory to fly when the failure response settled at this
    state, and the what-if answers used at it."""

    advice: Advice
    active: ActiveReference | None = None
    whatif_ages_s: tuple = ()  # of the answers behind the advice (before the failure)


class LockstepAdvisor:

    def __init__(self, plan: DecisionPlan, runway_available_ft: float, planners: Planners,
                 settings: ResponseSettings = ResponseSettings(), cadence: Cadence = Cadence(),
                 problems=PROBLEMS):
        self.plan, self.planners, self.cadence, self.problems = plan, planners, cadence, tuple(problems)
        self.core = TakeoffAdvisor(plan, runway_available_ft)
        self.now_s = 0.0
        self.response = FailureResponse(plan, runway_available_ft, replace(settings,
                                                                           answer_latency_s=cadence.replan_latency_s),
                                        clock=lambda: self.now_s, send=planners.submit_replan)
        self.due_s: dict[str, float] = {}  # problem -> when its outstanding what-if answer is used
        self.power_before_failure_hp = math.nan
        self.advice_at_failure: Advice | None = None  # what stood when the failure showed (before any re-plan)
        self.reported = False  # the failure response's answer has been handed out (Step.active)

    def on_state(self, flight: FlightState, engine_failed: bool) -> Step:
        """Advise one state (see the module docstring)."""
        self.now_s = flight.time_s
        for problem, due in list(self.due_s.items()):
            if flight.time_s >= due:
                del self.due_s[problem]
                try:
                    answer = self.planners.whatif_answer(problem, wait=True)
                except LookupError:
                    continue  # that planner is lost: the plan answers for it
                if answer is not None:
                    self.core.on_answer(answer)
        first_failure = engine_failed and not self.core.engine_failed
        advice = self.core.on_state(flight, engine_failed)
        if first_failure:
            stood = self.advice_at_failure = self.core.failure_advice
            self.response.begin(self.core.failure_state, stood.action, self.core.failure_aircraft(),
                                self.power_before_failure_hp, f" ({stood.reason_detail})")
        elif not engine_failed and not self.core.engine_failed:
            self.power_before_failure_hp = flight.power_required_hp
        active = None
        if self.response.started and not self.reported:
            self._respond()
            if self.response.answered:  # settled at this state (or at once at the failure: the planner is down)
                active, self.reported = self.response.active, True
        if active is not None:
            self.core.act_on(active)
            if active.changed_action:
                advice = replace(advice, action=active.action, reason=active.reason, reason_detail=active.detail)
        ages = ()
        if not self.core.engine_failed:
            ages = tuple(flight.time_s - used.whatif_state_time_s for used in (advice.cto, advice.rto)
                         if math.isfinite(used.whatif_state_time_s))
            self._ask_whatifs(flight.time_s)
        return Step(advice, active, ages)

    def _respond(self) -> None:
        response = self.response
        if response.answered:
            return
        if response.waiting_for_answer:
            try:
                result = self.planners.replan_answer(wait=True)
            except LookupError as lost:
                response.planner_lost(str(lost))
                return
            if result is not None:
                response.on_result(result)
        response.poll()

    def _ask_whatifs(self, time_s: float) -> None:
        for problem in self.problems:
            if problem in self.due_s:
                continue
            request = self.core.whatif_request(problem)
            if request is None:
                continue
            self.planners.submit_whatif(problem, request)
            self.due_s[problem] = time_s + self.cadence.latency_s(problem)


class InProcessPlanners:
    """Planners that solve at once, in this process (the campaign's): each answer is held until asked for,
    each what-if warm-started from its previous answer as a what-if worker does."""

    def __init__(self, plan: DecisionPlan):
        self.plan = plan
        self.warm: dict[str, dict | None] = {}
        self.answers: dict[str, FailureAnswer] = {}
        self.result: ReplanResult | None = None

    def submit_whatif(self, problem: str, request: tuple) -> None:
        flight, aircraft, cap = request
        self.answers[problem], self.warm[problem] = solve_failure_at(problem, flight, aircraft, self.plan,
                                                                     warm=self.warm.get(problem),
                                                                     max_iterations=cap)

    def whatif_answer(self, problem: str, wait: bool) -> FailureAnswer | None:
        return self.answers.pop(problem, None)

    def submit_replan(self, request: ReplanRequest) -> None:
        self.result = replan(self.plan, request)

    def replan_answer(self, wait: bool) -> ReplanResult | None:
        result, self.result = self.result, None
        return result
