"""One takeoff flown closed loop in-process, faster than real time: the simulator (simulation/) and the
advisor on simulated time (advisory/lockstep.py: its core, the what-if cadence and the failure response,
the same objects the advisor node runs with ``lockstep``), the solves in this process.

What the run shows depends on what is computed, never on how busy the machine is: each what-if answer is
used a fixed simulated latency after the state it was asked for (``Cadence``), the re-plan likewise, and the
failure response (failure_response.py) settles on the state time.

The oracle of a run: the CTO and RTO solved from the actual failure state for the actual aircraft
(whatif.solve_failure_at with the true parameters and acceleration, cold-capable iteration cap).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from ..advisory.failure_response import ResponseSettings
from ..advisory.lockstep import Cadence, InProcessPlanners, LockstepAdvisor
from ..advisory.plan import DecisionPlan
from ..advisory.whatif import Aircraft, FlightState, solve_failure_at
from ..model.parameters import Parameters
from ..model.states import HEIGHT
from ..model.units import KNOT_TO_FT_S
from ..simulation.nominal import FailureTrigger
from ..simulation.reference import FlightReference
from ..simulation.takeoff_simulation import TakeoffSimulation
from ..takeoff.procedure import TakeoffProcedure
from ..takeoff.rules import CONTINUE, CTO, ON_THE_GROUND, PROBLEM_OF, PROBLEMS, RTO

STEP_S = 0.02  # the simulator's 50 Hz
ORACLE_MAX_ITERATIONS = 3000


@dataclass
class RunOutcome:
    """What one closed-loop run shows (JSON-ready with ``as_dict``)."""

    failure: dict  # the failure state (time, distance, height, speed, on the ground); {} without a failure
    advised_action: str | None  # for the state before the failure
    procedural_action: str | None
    reason: str | None
    advisory_runway_ft: dict = field(default_factory=dict)  # cto, rto: the advisory's at the failure
    advisory_sources: dict = field(default_factory=dict)
    oracle_runway_ft: dict = field(default_factory=dict)  # cto, rto: NaN where not possible
    oracle_status: dict = field(default_factory=dict)
    runway_used_ft: float | None = None  # what the flown takeoff used
    whatif_ages_s: list = field(default_factory=list)  # of the answers the advisories used, before the failure
    performance_level: str | None = None
    uses_estimate: bool = False
    notes: list = field(default_factory=list)
    flown_action: str | None = None  # the action of the trajectory flown (the re-plan may change it)
    flown_source: str | None = None  # replanned or fallback
    flown_runway_ft: float | None = None  # the runway required the flown trajectory was planned with
    response_detail: str = ""  # what the failure response said

    def as_dict(self) -> dict:
        return asdict(self)


def flight_state(simulated) -> FlightState:
    """A simulated state as the advisor reads it (as nodes/conversion.py reads the message)."""
    on_ground = simulated.phase in ON_THE_GROUND or simulated.state[HEIGHT] <= 0.0
    return FlightState(simulated.time_s, tuple(simulated.state), tuple(simulated.control),
                       simulated.power_required_hp, on_ground,
                       measured_airspeed_ft_s=simulated.airspeed_kn * KNOT_TO_FT_S)


def fly(plan: DecisionPlan, runway_available_ft: float, actual_params: Parameters,
        actual_procedure: TakeoffProcedure, failure: FailureTrigger | None, cadence: Cadence = Cadence(),
        oracle: bool = True, settings: ResponseSettings = ResponseSettings(),
        planners: InProcessPlanners | None = None) -> RunOutcome:
    """Fly one takeoff (see the module docstring); ``planners`` default to a fresh InProcessPlanners."""
    simulation = TakeoffSimulation(actual_params, actual_procedure, failure, plan.governor)
    advisor = LockstepAdvisor(plan, runway_available_ft, planners or InProcessPlanners(plan), settings, cadence)
    outcome = RunOutcome({}, None, None, None)
    simulated = simulation.state
    step = advisor.on_state(flight_state(simulated), False)
    while not simulated.done:
        simulation.set_decision(step.advice.action)  # what the crew would do if the engine failed now
        simulated = simulation.step(STEP_S)
        failed = any(simulated.engine_status)
        before = advisor.core.engine_failed
        step = advisor.on_state(flight_state(simulated), failed)
        outcome.whatif_ages_s += list(step.whatif_ages_s)
        if failed and not before:
            _record_failure(advisor, outcome)
            if oracle:
                _oracle(plan, advisor.core.latest, outcome, actual_params, actual_procedure)
        if step.active is not None:
            _fly(step.active, advisor, simulation, outcome)
    outcome.runway_used_ft = simulation.runway_used_ft if failure is not None and failure.is_set else None
    outcome.notes += list(simulation.notes)
    outcome.performance_level = advisor.core.performance().level
    return outcome


def _record_failure(advisor: LockstepAdvisor, outcome: RunOutcome) -> None:
    """The advice that stood for the state before the failure."""
    stood, before = advisor.advice_at_failure, advisor.core.latest
    outcome.failure = {"time_s": before.time_s, "distance_ft": before.distance_ft, "height_ft": before.height_ft,
                       "speed_kn": before.speed_kn, "on_ground": before.on_ground}
    outcome.advised_action, outcome.procedural_action = stood.action, stood.procedural_action
    outcome.reason = stood.reason
    outcome.advisory_runway_ft = {CTO: stood.cto.runway_ft, RTO: stood.rto.runway_ft}
    outcome.advisory_sources = {CTO: stood.cto.source, RTO: stood.rto.source}
    outcome.uses_estimate = stood.aircraft.uses_estimate


def _fly(active, advisor: LockstepAdvisor, simulation: TakeoffSimulation, outcome: RunOutcome) -> None:
    """The failure response's trajectory to the simulated crew (a ground rejection brakes by itself)."""
    outcome.flown_action, outcome.flown_source = active.action, active.source
    outcome.flown_runway_ft = active.reference.runway_required_ft
    outcome.response_detail = active.detail
    if active.source != "replanned":
        outcome.notes.append(f"{active.detail}")
    reference = active.reference
    if advisor.core.failure_state.on_ground and reference.problem == RTO:
        return
    if reference.trajectory is not None and reference.runway_required_ft is not None:
        simulation.set_reference(FlightReference(reference.problem, active.start_time_s,
                                                 reference.runway_required_ft, reference.trajectory))


def _oracle(plan, before: FlightState, outcome: RunOutcome, actual_params, actual_procedure) -> None:
    truth = Aircraft(actual_params, actual_procedure)
    for problem in PROBLEMS:
        answer, _ = solve_failure_at(problem, before, truth, plan, max_iterations=ORACLE_MAX_ITERATIONS)
        outcome.oracle_runway_ft[problem] = answer.runway_or_nan
        outcome.oracle_status[problem] = answer.status


def advised_is_safe(outcome: RunOutcome, runway_available_ft: float) -> bool | None:
    """The oracle's verdict on the advised action (None without a failure)."""
    if outcome.advised_action is None:
        return None
    problem = PROBLEM_OF[outcome.advised_action]
    runway = outcome.oracle_runway_ft.get(problem, math.nan)
    return math.isfinite(runway) and runway <= runway_available_ft


def other_is_safe(outcome: RunOutcome, runway_available_ft: float) -> bool | None:
    if outcome.advised_action is None:
        return None
    problem = RTO if outcome.advised_action == CONTINUE else CTO
    runway = outcome.oracle_runway_ft.get(problem, math.nan)
    return math.isfinite(runway) and runway <= runway_available_ft
