"""A re-plan after an engine failure: the chosen problem solved from the actual state.

The pilot delay is flown from the state that showed the failure, then a warm-started solve from the
nearest analysed point's solution.  On the ground a rejection is procedure.GroundRejection (no
optimisation), a continuation lifts off at once at the current speed, as the decision analysis models
it.  When a re-plan fails or is late, ``fallback`` gives the precomputed trajectory of the nearest point.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..model.states import DISTANCE, airspeed_ft_s
from ..model.trajectory import Trajectory
from ..model.trim import TrimError
from ..model.units import KNOT_TO_FT_S
from ..optimal.case import DEFAULT_NODES
from ..optimal.optimizer import optimizer
from ..takeoff.pilot_delay import initial_condition, pilot_delay
from ..takeoff.procedure import GroundRejection
from ..takeoff.rules import BRAKING_G, PROBLEM_OF, RTO
from .plan import DecisionPlan


@dataclass
class ReplanRequest:
    """The first state that shows the failure, and what the advisor decided."""

    time_s: float  # simulated time of that state
    state: list  # states.STATE_NAMES, model units
    control: list  # thrust lb, stick in, nacelle rad
    power_before_failure_hp: float
    action: str  # rules.CONTINUE or REJECT
    on_ground: bool
    max_iterations: int = 100
    test_delay_s: float = 0.0  # added to the solve (tests of the too-late fallback only)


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
    index: int  # the analysed point it started from
    detail: str = ""
    warm_from: str = ""


def replan(plan: DecisionPlan, request: ReplanRequest) -> ReplanResult:
    """Solve the chosen problem from the actual state after a failure (see the module docstring)."""
    started = time.perf_counter()
    params, procedure = plan.params, plan.procedure
    problem = PROBLEM_OF[request.action]
    state = np.asarray(request.state, dtype=float)
    distance = float(state[DISTANCE])
    index = plan.nearest(distance)
    delay = params.pilot_delay_s
    speed_ft_s = airspeed_ft_s(state)
    if request.on_ground and problem == RTO:
        rejection = GroundRejection(distance, speed_ft_s, procedure.acceleration_g, delay)
        return ReplanResult(RTO, "optimal", f"analytic: delay then braking at {BRAKING_G:g} g", rejection.runway_ft,
                            request.time_s + delay, rejection.trajectory(params), 0, 0.0,
                            time.perf_counter() - started, index, "ground rejection: no optimisation needed")
    if request.on_ground:  # lift off at once at the current speed (the decision analysis' ground CTO)
        speed_kn = speed_ft_s / KNOT_TO_FT_S
        at = replace(procedure, liftoff_speed_kn=speed_kn, failure_height_ft=0.0)
        try:
            initial = initial_condition(at, params)
        except TrimError as error:
            return ReplanResult(problem, "infeasible", str(error), None, request.time_s + delay, None, 0, 0.0,
                                time.perf_counter() - started, index, f"no lift-off at {speed_kn:.1f} kn")
        shift = distance - initial.failure.distance_ft  # to the actual distance
        initial.state[DISTANCE] += shift
        initial.failure.distance_ft += shift
    else:
        initial = pilot_delay(state, request.control, request.power_before_failure_hp, params)
    opt = optimizer(problem, "radau", DEFAULT_NODES - 1)
    warm_index, warm = plan.nearest_warm_start(problem, distance)
    if request.test_delay_s:
        time.sleep(request.test_delay_s)
    solution, _ = opt.solve(initial, params, plan.governor, warm=warm, check=False,
                            max_iterations=request.max_iterations)
    optimal = solution.status == "optimal"
    return ReplanResult(problem, solution.status, solution.solver_status, solution.runway_ft if optimal else None,
                        request.time_s + delay, solution.trajectory if optimal else None, solution.iterations,
                        solution.solve_time_s, time.perf_counter() - started, index,
                        warm_from=f"analysed point {warm_index}" if warm is not None else "profile guess")


def fallback(plan: DecisionPlan, request: ReplanRequest, reason: str) -> ReplanResult:
    """The precomputed trajectory of the nearest analysed point, labelled as a fallback."""
    problem = PROBLEM_OF[request.action]
    index = plan.nearest(float(request.state[DISTANCE]))
    reference = plan.reference(index, problem)
    return ReplanResult(problem, reference.status, "precomputed", reference.runway_required_ft,
                        request.time_s + plan.params.pilot_delay_s, reference.trajectory, 0, 0.0, 0.0, index,
                        f"fallback to the precomputed plan: {reason}")
