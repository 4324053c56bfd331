"""A re-plan after an engine failure: the chosen problem solved from the actual state (whatif.py's failure
now, from the first state that shows the failure, for the aircraft as the performance monitor last
believed it to be).  When the chosen action does not fit the runway available the other problem is solved
too (``ReplanResult.alternative``): failure_response.py may then change the action.  When a re-plan fails
or is late, ``fallback`` gives the precomputed trajectory of the analysed point nearest the failure state.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

from ..model.states import DISTANCE
from ..model.trajectory import Trajectory
from ..takeoff.rules import CTO, PROBLEM_OF, RTO
from .plan import DecisionPlan
from .whatif import Aircraft, FlightState, solve_failure_at

REPLAN_MAX_ITERATIONS = 100  # IPOPT's cap for a re-plan (the advisor's replan_max_iterations default)


@dataclass
class ReplanRequest:
    """The first state that shows the failure, and what the advisor decided."""

    time_s: float  # simulated time of that state
    state: list  # states.STATE_NAMES, model units
    control: list  # thrust lb, stick in, nacelle rad
    power_before_failure_hp: float
    action: str  # rules.CONTINUE or REJECT
    on_ground: bool
    max_iterations: int = REPLAN_MAX_ITERATIONS
    test_delay_s: float = 0.0  # added to the solve (tests of the too-late fallback only)
    aircraft: Aircraft | None = None  # what the solve assumes (None: the plan's aircraft)
    runway_available_ft: float = math.nan  # the other problem is solved too when the chosen one exceeds it

    @property
    def flight(self) -> FlightState:
        return FlightState(self.time_s, tuple(self.state), tuple(self.control), self.power_before_failure_hp,
                           self.on_ground)

    @classmethod
    def at(cls, flight: FlightState, power_before_failure_hp: float, action: str, aircraft: Aircraft | None,
           max_iterations: int = REPLAN_MAX_ITERATIONS, runway_available_ft: float = math.nan) -> "ReplanRequest":
        """The request for a failure that showed at ``flight``."""
        return cls(flight.time_s, list(flight.state), list(flight.control), power_before_failure_hp, action,
                   flight.on_ground, max_iterations, 0.0, aircraft, runway_available_ft)


@dataclass
class ReplanResult:
    problem: str
    status: str  # optimal, infeasible, failed
    solver_status: str
    runway_required_ft: float | None
    start_time_s: float  # simulated time of the trajectory's t = 0: the end of the pilot delay
    trajectory: Trajectory | None
    iterations: int
    solve_time_s: float
    total_time_s: float
    index: int  # the analysed point nearest the failure state
    detail: str = ""
    warm_from: str = ""
    uses_estimate: bool = False
    alternative: "ReplanResult | None" = None  # the other problem, solved when this one did not fit

    @property
    def possible(self) -> bool:
        return self.status == "optimal" and self.runway_required_ft is not None and self.trajectory is not None

    def fits(self, runway_available_ft: float) -> bool:
        return self.possible and self.runway_required_ft <= runway_available_ft


def replan(plan: DecisionPlan, request: ReplanRequest) -> ReplanResult:
    """Solve the chosen problem from the actual state after a failure, and the other one when the chosen one
    does not fit ``request.runway_available_ft`` (see the module docstring)."""
    started = time.perf_counter()
    chosen = PROBLEM_OF[request.action]
    result = _solve(plan, request, chosen, started)
    if math.isfinite(request.runway_available_ft) and not result.fits(request.runway_available_ft):
        other = RTO if chosen == CTO else CTO
        result = replace(result, alternative=_solve(plan, request, other, time.perf_counter()),
                         total_time_s=time.perf_counter() - started)
    return result


def _solve(plan: DecisionPlan, request: ReplanRequest, problem: str, started: float) -> ReplanResult:
    flight = request.flight
    aircraft = request.aircraft or Aircraft(plan.params, plan.procedure)
    answer, _ = solve_failure_at(problem, flight, aircraft, plan, max_iterations=request.max_iterations,
                                 test_delay_s=request.test_delay_s)
    return ReplanResult(problem, answer.status, answer.solver_status, answer.runway_required_ft,
                        answer.start_time_s, answer.trajectory, answer.iterations, answer.solve_time_s,
                        time.perf_counter() - started, plan.nearest(flight.distance_ft), answer.detail,
                        answer.warm_from, answer.uses_estimate)


def fallback(plan: DecisionPlan, request: ReplanRequest, reason: str, action: str | None = None) -> ReplanResult:
    """The precomputed trajectory of the nearest analysed point for ``action`` (default the request's),
    labelled as a fallback."""
    problem = PROBLEM_OF[action or request.action]
    index = plan.nearest(float(request.state[DISTANCE]))
    reference = plan.reference(index, problem)
    return ReplanResult(problem, reference.status, "precomputed", reference.runway_required_ft,
                        request.time_s + plan.params.pilot_delay_s, reference.trajectory, 0, 0.0, 0.0, index,
                        f"fallback to the precomputed plan: {reason}")
