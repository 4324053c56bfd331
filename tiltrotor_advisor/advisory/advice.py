"""The advice for one aircraft state: is the state usable, is it past the TDP, what runway does a failure
now need by each action, and so which action.

* Usable: every number finite and inside VALID_RANGES; otherwise the advisor keeps its last valid advice.
* Past the TDP (the procedure, as a flight manual prints it, category-A style): the TDP is a speed on the
  ground roll or a height in the climb.  A TDP on the ground roll is passed at that airspeed (or by lifting
  off); one in the climb at that height.  Never by distance from brake release: an aircraft that
  accelerates slowly is far down the runway at a low speed.
* Runway required for a failure now, per action, from the best source there is (``RUNWAY_SOURCES``):
  - ``analytic``: a rejection on the ground roll is procedure.GroundRejection from the actual distance and
    speed, at the aircraft's acceleration (exact in this model: no optimisation);
  - ``whatif``: the latest what-if answer (whatif.py, solved from an actual state a moment ago, not older
    than WHATIF_MAX_AGE_S and in the same phase), carried to this state by the change of the plan's
    estimate between the two states; a ground CTO (lift off at once) also carries into the climb, and the
    climb's RTO is solved from the lift-off ahead while still rolling, so the first seconds of the climb
    have what-if answers too;
  - ``plan``: the precomputed plan indexed by the state (``plan_runway_now``): the runway still to go after a
    failure at this speed (ground roll) or height (climb), added to the actual distance.
* The action: advisory/choice.py, from the procedure's action and the two runways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..takeoff.procedure import GroundRejection
from ..takeoff.rules import CONTINUE, CTO, PROBLEMS, REJECT, RTO
from .choice import Choice, Option, choose
from .performance import PerformanceEstimate
from .plan import DecisionPlan
from .wind import WindAssumption
from .whatif import Aircraft, FailureAnswer, FlightState

# A state outside these is not used (the advisor keeps its last valid advice).
VALID_RANGES = {
    "w_ft_s": (-100.0, 100.0), "u_ft_s": (-20.0, 400.0), "pitch_deg": (-45.0, 45.0),
    "pitch_rate_deg_s": (-90.0, 90.0), "rotor_speed_rad_s": (20.0, 100.0), "height_ft": (-5.0, 5000.0),
    "distance_ft": (-50.0, 50000.0), "airspeed_kn": (0.0, 250.0), "thrust_lb": (0.0, 60000.0),
    "stick_in": (-20.0, 20.0), "nacelle_deg": (0.0, 120.0), "power_available_hp": (0.0, 10000.0),
    "power_required_hp": (-10000.0, 10000.0),
}
WHATIF_MAX_AGE_S = 1.0  # of state time: an older what-if answer is not used (the plan answers)
TDP_SPEED_TOLERANCE_KN = 1e-6
TDP_HEIGHT_TOLERANCE_FT = 1e-6
ANALYTIC, WHATIF, PLAN = "analytic", "whatif", "plan"
RUNWAY_SOURCES = (PLAN, WHATIF, ANALYTIC)  # Advisory.SOURCE_* in this order


def invalid_fields(values: dict) -> list[str]:
    """Why a state cannot be used: one line per bad value with its valid range (empty: usable)."""
    problems = []
    for name, (low, high) in VALID_RANGES.items():
        value = values.get(name)
        if value is None:
            problems.append(f"{name} missing")
        elif not math.isfinite(value):
            problems.append(f"{name} = {value} is not finite")
        elif not low <= value <= high:
            problems.append(f"{name} = {value:g} is outside {low:g} to {high:g}")
    return problems


def past_tdp(tdp: dict | None, flight: FlightState) -> bool:
    """The procedure's TDP passed: its speed on the ground roll (or lifted off), its height in the climb."""
    if tdp is None:
        return False
    if tdp["phase"] == "ground":
        return not flight.on_ground or flight.speed_kn > tdp["speed_kn"] + TDP_SPEED_TOLERANCE_KN
    return not flight.on_ground and flight.height_ft > tdp["height_ft"] + TDP_HEIGHT_TOLERANCE_FT


def _interpolated(x: float, xs: np.ndarray, ys: np.ndarray) -> float:
    """Linear in x between the points either side, held at the ends; NaN if a neighbour is NaN."""
    if len(xs) == 0:
        return math.nan
    return float(np.interp(x, xs, ys))


def plan_runway_now(plan: DecisionPlan, distance_ft: float, height_ft: float, speed_kn: float, on_ground: bool,
                    acceleration_g: float, wind_kn: float | None = None) -> dict:
    """{problem: runway required (ft; NaN: not possible)} for a failure at this point, from the plan indexed
    by the state: the runway still to go after a failure at the plan's point with this airspeed (ground roll)
    or height (climb), added to the actual distance.  A ground rejection is analytic (at ``acceleration_g``,
    braking from the airspeed less the headwind ``wind_kn``, the plan's unless given)."""
    index = plan.state_index["ground" if on_ground else "climb"]
    x = speed_kn if on_ground else height_ft
    required = {problem: distance_ft + _interpolated(x, index["key"], index[problem]) for problem in PROBLEMS}
    if on_ground:
        wind_kn = plan.params.wind_kn if wind_kn is None else wind_kn
        required[RTO] = GroundRejection.at_airspeed(distance_ft, speed_kn, wind_kn, acceleration_g,
                                                    plan.params).runway_ft
    return required


@dataclass(frozen=True)
class RunwayRequired:
    """One action's runway required for a failure now and where the number came from."""

    runway_ft: float  # NaN: not possible
    source: str  # one of RUNWAY_SOURCES
    status: str  # the what-if answer's status (optimal, infeasible, failed), or "" without one
    whatif_state_time_s: float  # the state the what-if answer was solved for (NaN: none used)
    uncertain: bool = False  # a plan figure for an aircraft the monitor has found off-plan (choice.py)

    @property
    def option(self) -> Option:
        return Option(self.runway_ft, self.uncertain)


def runway_required(problem: str, plan: DecisionPlan, flight: FlightState, aircraft: Aircraft,
                    answer: FailureAnswer | None, estimate_now: dict) -> RunwayRequired:
    """The runway a failure now needs by ``problem`` (see the module docstring for the sources)."""
    if problem == RTO and flight.on_ground:
        return RunwayRequired(estimate_now[RTO], ANALYTIC, "optimal", math.nan)
    # the same phase, or a ground CTO (lift off at once) carried into the climb just after lift-off
    phase_matches = answer is not None and (answer.on_ground == flight.on_ground
                                            or (problem == CTO and answer.on_ground and not flight.on_ground))
    fresh = phase_matches and 0.0 <= flight.time_s - answer.state_time_s <= WHATIF_MAX_AGE_S
    if not fresh:  # the plan's aircraft: uncertain for one the monitor has confidently found to differ
        return RunwayRequired(estimate_now[problem], PLAN, answer.status if answer is not None else "", math.nan,
                              uncertain=aircraft.uses_estimate)
    if not answer.possible:
        return RunwayRequired(math.nan, WHATIF, answer.status, answer.state_time_s)
    then = plan_runway_now(plan, answer.distance_ft, answer.height_ft, answer.speed_kn, answer.on_ground,
                           aircraft.procedure.acceleration_g, aircraft.params.wind_kn)
    change = estimate_now[problem] - then[problem]
    if not math.isfinite(change):  # the plan has no gradient there: the runway still to go is kept
        change = flight.distance_ft - answer.distance_ft
    return RunwayRequired(answer.runway_or_nan + change, WHATIF, answer.status, answer.state_time_s)


@dataclass(frozen=True)
class Advice:
    """The advisory for one state (the node converts it to tiltrotor_msgs/Advisory)."""

    past_tdp: bool
    procedural_action: str  # what the TDP says: rules.CONTINUE after it, REJECT at or before it
    action: str  # what to do if an engine fails now (choice.py)
    reason: str  # choice.REASONS
    reason_detail: str
    cto: RunwayRequired
    rto: RunwayRequired
    runway_available_ft: float
    nearest_index: int  # the analysed failure point nearest to the state
    performance: PerformanceEstimate | None
    aircraft: Aircraft  # what the runways required assume
    wind: WindAssumption | None = None  # the wind assumed (aircraft.params.wind_kn) and the estimate

    @property
    def cto_runway_required_ft(self) -> float:
        return self.cto.runway_ft

    @property
    def rto_runway_required_ft(self) -> float:
        return self.rto.runway_ft

    @property
    def cto_margin_ft(self) -> float:
        return self.runway_available_ft - self.cto.runway_ft

    @property
    def rto_margin_ft(self) -> float:
        return self.runway_available_ft - self.rto.runway_ft


def advise(plan: DecisionPlan, flight: FlightState, runway_available_ft: float, aircraft: Aircraft | None = None,
           answers: dict | None = None, performance: PerformanceEstimate | None = None) -> Advice:
    """Past the TDP, the runway each action needs for a failure now, and the action.

    ``aircraft``: what the runways assume (default: the plan's); ``answers``: {problem: the latest
    FailureAnswer} of the what-if planner; ``performance``: the monitor's estimate, carried in the advice.
    """
    aircraft = aircraft or Aircraft(plan.params, plan.procedure)
    answers = answers or {}
    past = past_tdp(plan.tdp, flight)
    procedural = CONTINUE if past else REJECT
    estimate_now = plan_runway_now(plan, flight.distance_ft, flight.height_ft, flight.speed_kn, flight.on_ground,
                                   aircraft.procedure.acceleration_g, aircraft.params.wind_kn)
    cto, rto = (runway_required(problem, plan, flight, aircraft, answers.get(problem), estimate_now)
                for problem in (CTO, RTO))
    choice: Choice = choose(procedural, cto.option, rto.option, runway_available_ft)
    return Advice(past, procedural, choice.action, choice.reason, choice.detail, cto, rto, runway_available_ft,
                  plan.nearest(flight.distance_ft), performance, aircraft)
