"""The advice for one aircraft state, from the decision plan: is the state usable, is it past the TDP, and
what runway does a failure now need.

* Usable: every number finite and inside VALID_RANGES; otherwise the advisor keeps its last valid advice.
* Past the TDP: the TDP rule is "reject a failure at or before it, continue after it", applied to the
  distance from brake release.
* CTO and RTO runway required for a failure now: linear in distance between the analysed points either
  side (clamped at the ends; a CTO that is not possible at either neighbour is not possible now: NaN), and
  their margins to the runway available.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..takeoff.rules import CONTINUE, CTO, REJECT, RTO
from .plan import DecisionPlan

# A state outside these is not used (the advisor keeps its last valid advice).
VALID_RANGES = {
    "w_ft_s": (-100.0, 100.0), "u_ft_s": (-20.0, 400.0), "pitch_deg": (-45.0, 45.0),
    "pitch_rate_deg_s": (-90.0, 90.0), "rotor_speed_rad_s": (20.0, 100.0), "height_ft": (-5.0, 5000.0),
    "distance_ft": (-50.0, 50000.0), "airspeed_kn": (0.0, 250.0), "thrust_lb": (0.0, 60000.0),
    "stick_in": (-20.0, 20.0), "nacelle_deg": (0.0, 120.0), "power_available_hp": (0.0, 10000.0),
    "power_required_hp": (-10000.0, 10000.0),
}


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


@dataclass
class Advice:
    """The advisory for one state (the node converts it to tiltrotor_msgs/Advisory)."""

    past_tdp: bool
    action: str  # rules.CONTINUE or REJECT: what to do if an engine fails now
    cto_runway_required_ft: float  # NaN: not possible
    rto_runway_required_ft: float
    cto_margin_ft: float
    rto_margin_ft: float
    nearest_index: int  # the analysed failure point nearest to the state


def advise(plan: DecisionPlan, distance_ft: float, runway_available_ft: float) -> Advice:
    """Past the TDP, the action for a failure now, and the runway it needs."""
    tdp = plan.tdp
    past = tdp is not None and distance_ft > tdp["distance_ft"] + 1e-6
    distances = plan.distances_ft
    required = {problem: float(np.interp(distance_ft, distances, plan.runway_required_ft(problem)))
                for problem in (CTO, RTO)}  # NaN where a neighbour is NaN
    return Advice(past, CONTINUE if past else REJECT, required[CTO], required[RTO],
                  runway_available_ft - required[CTO], runway_available_ft - required[RTO],
                  plan.nearest(distance_ft))
