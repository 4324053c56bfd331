"""The advisor's response to an engine failure, ROS-free, on an injected clock: what the advisor node and
the campaign both run (nothing of it is written twice).

From the first state that shows the failure (``begin``) the response

1. asks for a re-plan: the action advised for the state before the failure, solved from the failure state
   for the aircraft as the performance monitor believed it to be, and the other action too when that one
   does not fit the runway available (replan.py); it goes to a planner (``send``: the planner process in
   the node, an in-process solve in the campaign);
2. takes the answer (``on_result``) once it is in and, in lockstep, once the clock has reached the time it
   is due (``answer_due_s``: the failure's time plus the simulated re-plan latency); the injected
   ``test_delay_s`` holds any answer back that long after the failure (tests of the fallback only);
3. flies the re-planned trajectory of the action that the re-plan shows best by advisory/choice.py's rule:
   the advised action while it fits, else the other if *it* fits (the advice changes and says why), else
   the advised one;
4. flies the fallback, the precomputed trajectory of the analysed point nearest the failure, when the
   re-plan did not converge, when ``replan_timeout_s`` passes on the clock first (``poll``), or when the
   planner is lost (``planner_lost``: it died, hung or its pipe broke).  Never a crash, never nothing.

The clock is seconds on any time base: the node's monotonic clock in real time, the simulated state time in
lockstep and in the campaign.  Every step is said in ``status`` / ``detail`` (the Advisory's plan status).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from ..model.states import DISTANCE, HEIGHT, airspeed_ft_s
from ..model.units import KNOT_TO_FT_S
from ..takeoff.rules import CONTINUE, PROBLEM_OF, REJECT
from .choice import ACTION_OF, PROCEDURE, Option, choose
from .plan import DecisionPlan, PlanReference
from .replan import REPLAN_MAX_ITERATIONS, ReplanRequest, ReplanResult, fallback
from .whatif import Aircraft, FlightState

REPLANNING, REPLANNED, FALLBACK = "replanning", "replanned", "fallback"  # Advisory.PLAN_* by these names
REPLAN_TIMEOUT_S = 0.8  # the advisor's replan_timeout_s default: under the 1 s pilot delay


@dataclass(frozen=True)
class ResponseSettings:
    """The response's knobs (the advisor's replan_* parameters)."""

    timeout_s: float = REPLAN_TIMEOUT_S
    max_iterations: int = REPLAN_MAX_ITERATIONS
    test_delay_s: float = 0.0
    answer_latency_s: float = 0.0  # lockstep: an answer is used no sooner than this after the failure


@dataclass(frozen=True)
class ActiveReference:
    """What to fly after the pilot delay, and where it came from."""

    source: str  # REPLANNED or FALLBACK
    action: str  # rules.CONTINUE or REJECT
    reference: PlanReference
    start_time_s: float  # simulated time of its t = 0: the end of the pilot delay
    detail: str
    changed_action: bool = False  # the re-plan showed the advised action does not fit and the other does
    reason: str = ""  # choice.REASONS of the action flown (when changed)


class FailureResponse:
    """One failure's response (see the module docstring); ``clock()`` is seconds on the caller's time base."""

    def __init__(self, plan: DecisionPlan, runway_available_ft: float, settings: ResponseSettings,
                 clock: Callable[[], float], send: Callable[[ReplanRequest], None]):
        self.plan, self.runway_available_ft, self.settings = plan, float(runway_available_ft), settings
        self.clock, self._send = clock, send
        self.request: ReplanRequest | None = None
        self.advised_action: str | None = None
        self.result: ReplanResult | None = None  # the planner's answer, once in
        self.active: ActiveReference | None = None
        self.detected_s = math.nan
        self.status, self.detail = REPLANNING, ""

    # --- the failure -------------------------------------------------------------------------------
    def begin(self, failed: FlightState, advised_action: str, aircraft: Aircraft | None,
              power_before_failure_hp: float, describe: str = "") -> ReplanRequest:
        """The first state that shows the failure: the re-plan request, sent to the planner.  The power before
        the failure is the last state's before it (NaN: none seen, the failed state's own is taken)."""
        if self.request is not None:
            raise RuntimeError("a failure response begins once")
        if not math.isfinite(power_before_failure_hp):
            power_before_failure_hp = failed.power_required_hp
        self.detected_s = self.clock()
        self.advised_action = advised_action
        self.request = ReplanRequest.at(failed, power_before_failure_hp, advised_action, aircraft,
                                        self.settings.max_iterations, self.runway_available_ft)
        self.detail = (f"engine failure at {failed.distance_ft:.0f} ft, {failed.height_ft:.1f} ft: "
                       f"{advised_action.upper()}{describe}; re-planning from the actual state"
                       + (f" for the estimated aircraft ({aircraft.describe()})"
                          if aircraft is not None and aircraft.uses_estimate else ""))
        try:
            self._send(self.request)
        except (BrokenPipeError, EOFError, OSError) as error:
            self.planner_lost(f"the planner cannot be reached ({type(error).__name__})")
        return self.request

    @property
    def started(self) -> bool:
        return self.request is not None

    @property
    def answered(self) -> bool:
        return self.active is not None

    @property
    def deadline_s(self) -> float:
        return self.detected_s + self.settings.timeout_s

    @property
    def answer_due_s(self) -> float:
        """When an answer may be used, on the clock: no sooner than the lockstep latency or the test delay."""
        return self.detected_s + max(self.settings.answer_latency_s, self.settings.test_delay_s)

    @property
    def answer_in_time(self) -> bool:
        """An answer can be used before the deadline (not when the latency or the test delay is longer)."""
        return self.answer_due_s <= self.deadline_s

    @property
    def waiting_for_answer(self) -> bool:
        """An answer is due by now and has not come in (lockstep: the state waits for it)."""
        return (self.started and not self.answered and self.result is None and self.answer_in_time
                and self.clock() >= self.answer_due_s)

    # --- answers -------------------------------------------------------------------------------------
    def on_result(self, result: ReplanResult) -> ActiveReference | None:
        """The planner's answer; what to fly now if it settles the response (else None)."""
        if self.answered or self.request is None:
            return None  # after the fallback was flown: too late
        self.result = result
        return self.poll()

    def planner_lost(self, reason: str) -> ActiveReference | None:
        """The planner died, hung or cannot be reached: the fallback, at once."""
        if self.answered or self.request is None:
            return None
        return self._fly_fallback(f"planner: {reason}")

    def poll(self) -> ActiveReference | None:
        """What to fly now, if the time has come: the answer when due, the fallback at the deadline."""
        if self.answered or self.request is None:
            return None
        now = self.clock()
        if self.result is not None and now >= self.answer_due_s and self.answer_in_time:
            return self._take(self.result)
        if now > self.deadline_s:
            return self._fly_fallback(f"the re-plan took longer than replan_timeout_s = "
                                      f"{self.settings.timeout_s:g} s")
        return None

    def _take(self, result: ReplanResult) -> ActiveReference:
        advised = self.advised_action
        if result.status != "optimal":
            alternative = result.alternative
            if alternative is not None and alternative.fits(self.runway_available_ft):
                return self._replanned(alternative, changed=True, reason=choose(
                    advised, *self._options(result), self.runway_available_ft))
            return self._fly_fallback(f"the re-plan ended {result.status} ({result.solver_status})")
        if result.alternative is None or result.fits(self.runway_available_ft):
            return self._replanned(result)
        choice = choose(advised, *self._options(result), self.runway_available_ft)
        if choice.action != advised and result.alternative.fits(self.runway_available_ft):
            return self._replanned(result.alternative, changed=True, reason=choice)
        return self._replanned(result, note=f"; {choice.detail}")

    def _options(self, result: ReplanResult) -> tuple[Option, Option]:
        """(CTO, RTO) runways of the re-plan, NaN where not possible."""
        answers = {result.problem: result, result.alternative.problem: result.alternative}
        runway = {problem: (r.runway_required_ft if r.possible else math.nan) for problem, r in answers.items()}
        return Option(runway[PROBLEM_OF[CONTINUE]]), Option(runway[PROBLEM_OF[REJECT]])

    def _replanned(self, result: ReplanResult, changed: bool = False, reason=None, note: str = "") -> ActiveReference:
        state = self.request.state
        reference = PlanReference(result.problem, result.status, result.runway_required_ft, float(state[DISTANCE]),
                                  float(state[HEIGHT]), airspeed_ft_s(state) / KNOT_TO_FT_S, result.trajectory)
        action = ACTION_OF[result.problem]
        latency = self.clock() - self.detected_s
        how = (f"{result.iterations} iterations, from {result.warm_from}" if result.warm_from
               else result.detail or result.solver_status)
        detail = (f"{result.problem.upper()} re-planned from the actual state {latency * 1e3:.0f} ms after the "
                  f"failure ({how}): runway required {result.runway_required_ft:.0f} ft{note}")
        if changed:
            detail = (f"{action.upper()} instead of {self.advised_action.upper()}: the re-plan from the failure "
                      f"state shows {reason.detail.replace('the procedure says', 'the advice was')}; {detail}")
        self.status, self.detail = REPLANNED, detail
        self.active = ActiveReference(REPLANNED, action, reference, result.start_time_s, detail, changed,
                                      reason.reason if changed else PROCEDURE)
        return self.active

    def _fly_fallback(self, why: str) -> ActiveReference:
        backup = fallback(self.plan, self.request, why, self.advised_action)
        reference = self.plan.reference(backup.index, backup.problem)
        detail = (f"{why}: flying the precomputed {backup.problem.upper()} for a failure at "
                  f"{reference.failure_distance_ft:.0f} ft")
        self.status, self.detail = FALLBACK, detail
        self.active = ActiveReference(FALLBACK, self.advised_action, reference, backup.start_time_s, detail)
        return self.active
