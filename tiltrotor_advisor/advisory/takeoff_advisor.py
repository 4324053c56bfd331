"""The advisor's logic for one takeoff, ROS-free: the advisor node runs it with the what-if planner in its
own processes, the campaign (analysis/campaign.py) in-process on simulated time.

Feed it every state (``on_state``: the advice, within a millisecond: it never solves); ask it what the
what-if planner should solve next (``whatif_request``: the latest state before a failure, for the aircraft
as the performance monitor believes it to be once its estimate is confident); give it the answers
(``on_answer``).  From the first state that shows an engine failed the action is the one advised for the
state before it (what the crew were told to do) and the monitor stops learning (its estimate is the one the
re-plan uses: ``failure_aircraft``).
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..model.dynamics import model
from ..takeoff.rules import CTO, RTO
from .advice import Advice, advise, plan_runway_now
from .performance import PerformanceEstimate, PerformanceMonitor
from .plan import DecisionPlan
from .whatif import (LIFTOFF_LOOKAHEAD_S, WHATIF_MAX_ITERATIONS, Aircraft, FailureAnswer, FlightState,
                     assumed_aircraft, liftoff_ahead)
from .wind import ESTIMATED, WindAssumption, WindEstimator

PROBE_MAX_ITERATIONS = 15


class TakeoffAdvisor:

    def __init__(self, plan: DecisionPlan, runway_available_ft: float):
        self.plan = plan
        self.runway_available_ft = float(runway_available_ft)
        self.monitor = PerformanceMonitor(plan.params, plan.procedure.acceleration_g)
        self.wind = WindEstimator(plan.params.wind_kn)  # stops learning at the failure, as the monitor
        self.answers: dict[str, FailureAnswer] = {}
        self.latest: FlightState | None = None  # the latest state before any failure
        self.last_advice: Advice | None = None  # for the latest state before any failure
        self.failure_advice: Advice | None = None  # the advice that stood when the failure showed
        self.failure_state: FlightState | None = None
        model()  # built now (about a second), not in the first state's callback
        plan.state_index

    @property
    def engine_failed(self) -> bool:
        return self.failure_advice is not None

    def performance(self) -> PerformanceEstimate:
        return self.monitor.estimate()

    def aircraft(self, estimate: PerformanceEstimate | None = None, wind: WindAssumption | None = None) -> Aircraft:
        """What the what-if solves and the re-plan assume now: the monitor's estimate, and the wind estimate
        where it departs from the configured wind (wind.py); either given if already at hand."""
        aircraft = assumed_aircraft(self.plan, estimate or self.monitor.estimate())
        wind = wind or self.wind.assumption()
        if wind.source == ESTIMATED:
            aircraft = replace(aircraft, params=aircraft.params.with_values(wind_kn=wind.wind_kn), uses_estimate=True)
        return aircraft

    def on_state(self, flight: FlightState, engine_failed: bool) -> Advice:
        """The advice for this state; the first failed state freezes the action (``failure_advice``)."""
        newer = self.latest is None or flight.time_s > self.latest.time_s  # a repeated state is one sample
        if not engine_failed and not self.engine_failed and newer:
            self.wind.update(flight.state, flight.measured_airspeed_ft_s)
        wind = self.wind.assumption()
        flight = replace(flight, headwind_ft_s=wind.headwind_ft_s)  # its airspeed in the wind assumed
        if not engine_failed and not self.engine_failed:
            self.monitor.update(flight.time_s, flight.state, flight.control, flight.power_required_hp,
                                flight.on_ground)
            self.latest = flight
        estimate = self.monitor.estimate()
        advice = replace(advise(self.plan, flight, self.runway_available_ft, self.aircraft(estimate, wind),
                                self.answers, estimate), wind=wind)
        if engine_failed and not self.engine_failed:
            self.failure_advice = self.last_advice or advice
            self.failure_state = flight
        if not self.engine_failed:
            self.last_advice = advice
            return advice
        stood = self.failure_advice  # what is being done
        return replace(advice, action=stood.action, reason=stood.reason, reason_detail=stood.reason_detail)

    def whatif_request(self, problem: str, newer_than_s: float | None = None
                       ) -> tuple[FlightState, Aircraft, int] | None:
        """What the what-if planner of ``problem`` should solve now: the state, the aircraft and IPOPT's
        iteration cap (None: nothing new; no what-if after the failure).  On the ground roll a rejection is
        analytic, so the RTO planner solves the climb's RTO from the lift-off ahead instead, from
        LIFTOFF_LOOKAHEAD_S before it (whatif.liftoff_ahead): the climb has a what-if answer from its first
        state, where the paper puts the optimal TDP.

        A CTO on the ground roll at a speed where the plan has none possible is a probe: PROBE_MAX_ITERATIONS,
        enough to converge from the plan's nearest solution if this aircraft can lift off there after all, few
        enough that a probe that cannot ends in about 0.1 s instead of 0.3 s (no answer it gives is worse than
        the plan's, which says not possible; measured in docs/advisory.md)."""
        flight = self.latest
        if self.engine_failed or flight is None:
            return None
        if newer_than_s is not None and flight.time_s <= newer_than_s:
            return None
        aircraft = self.aircraft()
        if problem == RTO and flight.on_ground:  # analytic now; the RTO planner solves the climb's ahead
            if liftoff_ahead(flight, aircraft.procedure)[0] > LIFTOFF_LOOKAHEAD_S:
                return None
            return replace(flight, predict_liftoff=True), aircraft, WHATIF_MAX_ITERATIONS
        cap = WHATIF_MAX_ITERATIONS
        if problem == CTO and flight.on_ground:
            planned = plan_runway_now(self.plan, flight.distance_ft, flight.height_ft, flight.speed_kn, True,
                                      self.plan.procedure.acceleration_g)[CTO]
            if not math.isfinite(planned):
                cap = PROBE_MAX_ITERATIONS
        return flight, aircraft, cap

    def on_answer(self, answer: FailureAnswer) -> None:
        current = self.answers.get(answer.problem)
        if current is None or answer.state_time_s >= current.state_time_s:
            self.answers[answer.problem] = answer

    def act_on(self, active) -> None:
        """The failure response's answer (failure_response.ActiveReference): when its re-plan changed the action,
        the advice says the new action and why from now on."""
        if active.changed_action and self.failure_advice is not None:
            self.failure_advice = replace(self.failure_advice, action=active.action, reason=active.reason,
                                          reason_detail=active.detail)

    def failure_aircraft(self) -> Aircraft:
        """What the re-plan after the failure assumes: the estimate as it stood at the failure."""
        return self.aircraft()
