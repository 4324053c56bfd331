"""One verification of every solved trajectory (issue 24): an answer that does not re-fly is not optimal.

IPOPT's optimum is a point of the discretised problem.  It is an answer only if the aircraft can fly it:
its controls, flown again by an integrator of their own (resimulation.py), must

* stay within RESIMULATION_TOLERANCE_FT of the optimizer's distance and height at every mesh point;
* meet every terminal requirement of the problem (problems.py) at the re-flown end point, each within its
  ``reflown_tolerance``;
* never be behind brake release (x < 0), under the ground (h < 0) or flying backwards over the runway
  (x falling from one mesh point to the next), each beyond the same distance tolerance;
* keep every path limit of the NLP's bounds (31)-(32) (pitch, rotor speed in the governor's band, C_T/sigma
  as CTbar, stick, nacelle) and the control rate limits (33) on the re-flown path, within PATH_TOLERANCES.

A solve that IPOPT calls optimal and that fails any of these is ``unverified`` (optimizer.py): it counts as
not possible wherever a decision is made and is never a runway.  The verification says why, with figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model.states import DISTANCE, HEIGHT
from .ode import AUGMENTED, N_STATES, OMEGA0, SCALE, SECONDS_PER_TAU, takeoff_ode
from .problems import ANGLE_TOLERANCE_RAD, HEIGHT_TOLERANCE_FT, STATEMENTS, EndPoint
from .resimulation import Reflight, reflight

FAST_INTEGRATOR = "rk4"  # for the answers that must come in time and for the analyses' many solves
RESIMULATION_TOLERANCE_FT = 2.0  # the target: no answer "optimal" with a re-simulation error over 2 ft
# how far outside a path limit a re-flown mesh point may be, per augmented state (physical units): the
# angles by a degree, the rotor speed by 0.1 % (a quarter of the governor-on band), CTbar by 1 % of its
# upper limit's scale (CTbar is about 10 at C_T/sigma = 0.17), the stick and the power fraction by 1 % of their
# travel; the body
# velocities, the pitch rate and the distance have no path limit
PATH_TOLERANCES = np.array([math.inf, math.inf, ANGLE_TOLERANCE_RAD, math.inf, 1e-3 * OMEGA0, HEIGHT_TOLERANCE_FT,
                            math.inf, 0.1, 0.01, ANGLE_TOLERANCE_RAD, 0.01])
PATH_NAMES = ("w_ft_s", "u_ft_s", "pitch_rad", "pitch_rate_rad_s", "rotor_speed_rad_s", "height_ft", "distance_ft",
              "ctbar", "stick_fraction", "nacelle_rad", "power_fraction")
RATE_TOLERANCE = 0.01  # of each control rate limit
RATE_NAMES = ("ctbar_rate", "stick_rate", "nacelle_rate", "power_fraction_rate")


@dataclass
class Verification:
    """Whether a solved trajectory re-flies, and why not (``reasons``, one sentence each, with the figures)."""

    verified: bool
    reasons: list = field(default_factory=list)
    integrator: str = "cvodes"
    max_resimulation_error_ft: float = math.nan
    resimulation: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"verified": self.verified, "reasons": list(self.reasons), "integrator": self.integrator,
                "tolerance_ft": RESIMULATION_TOLERANCE_FT,
                "max_resimulation_error_ft": self.max_resimulation_error_ft}


def verify(optimizer, values: list, parameters: np.ndarray, params, governor: str, rate_limit_scale: float = 1.0,
           integrator: str = "cvodes") -> Verification:
    """Re-fly the solution ``values`` (``optimizer.unpack(w)``) of ``optimizer``'s NLP at ``parameters``
    (its parameter vector) with ``integrator`` and judge it by the module's rules."""
    flight = reflight(optimizer.transcription, values, parameters, integrator)
    deviations = flight.deviations()
    error = max(deviations["max_x_error_ft"], deviations["max_h_error_ft"])
    reasons = []
    if not error <= RESIMULATION_TOLERANCE_FT:  # NaN (an integrator that blew up) fails too
        reasons.append(f"re-flown {error:.3g} ft off the optimizer's path (tolerance {RESIMULATION_TOLERANCE_FT} ft)")
    if np.all(np.isfinite(flight.flown)):
        reasons += _path_reasons(optimizer, flight, params, governor, rate_limit_scale)
        reasons += _terminal_reasons(optimizer.problem, flight, parameters, params)
    else:
        reasons.append("the re-flight diverged (not finite)")
    return Verification(not reasons, reasons, integrator, error, deviations)


def _path_reasons(optimizer, flight: Reflight, params, governor: str, rate_limit_scale: float) -> list:
    reasons = []
    flown = flight.flown
    distance, height = flown[DISTANCE], flown[HEIGHT]
    if distance.min() < -HEIGHT_TOLERANCE_FT:
        reasons.append(f"behind brake release: x = {distance.min():.1f} ft at t = "
                       f"{flight.times_s[distance.argmin()]:.2f} s")
    backwards = np.diff(distance)
    if backwards.min() < -HEIGHT_TOLERANCE_FT:
        k = int(backwards.argmin())
        reasons.append(f"flies backwards: x falls {-backwards[k]:.1f} ft between t = {flight.times_s[k]:.2f} and "
                       f"{flight.times_s[k + 1]:.2f} s")
    if height.min() < -HEIGHT_TOLERANCE_FT:
        reasons.append(f"under the ground: h = {height.min():.1f} ft at t = {flight.times_s[height.argmin()]:.2f} s")
    low, high = optimizer._state_bounds(params, governor)
    rows = flown.shape[0]
    low, high, tolerance = low[:rows] * SCALE[:rows], high[:rows] * SCALE[:rows], PATH_TOLERANCES[:rows]
    for i in range(rows):
        if i in (HEIGHT, DISTANCE):
            continue  # said above, with their own words
        below, above = low[i] - flown[i].min(), flown[i].max() - high[i]
        if below > tolerance[i] or above > tolerance[i]:
            worst = flown[i].min() if below > above else flown[i].max()
            reasons.append(f"{PATH_NAMES[i]} {worst:.4g} outside [{low[i]:.4g}, {high[i]:.4g}] on the re-flown path")
    if flight.control_rates is not None:
        limits = optimizer.rate_limits(params, rate_limit_scale)
        excess = np.abs(flight.control_rates).max(axis=1) - limits * (1.0 + RATE_TOLERANCE)
        for name, over, limit in zip(RATE_NAMES, excess, limits):
            if over > 0:
                reasons.append(f"{name} exceeds its limit {limit:.4g} by {over:.3g} (scaled, per tau)")
    return reasons


def _terminal_reasons(problem: str, flight: Reflight, parameters: np.ndarray, params) -> list:
    """The problem's terminal requirements at the re-flown end point (the rates from the ODE there)."""
    end_state = flight.flown[:, -1]
    augmented = end_state if end_state.size > N_STATES else np.r_[end_state, flight.optimized[N_STATES:, -1]]
    tau_f = flight.times_s[-1] / SECONDS_PER_TAU
    evaluate = takeoff_ode().evaluator("values")
    scaled = augmented / SCALE
    _, dx_dt, _ = evaluate(scaled[:N_STATES], scaled[N_STATES:], tau_f, parameters[AUGMENTED:])
    _, requirements = STATEMENTS[problem](EndPoint(augmented, np.array(dx_dt).ravel()), params)
    reasons = []
    for r in requirements:
        value = float(r.expression)
        if value < r.low - r.reflown_tolerance or value > r.high + r.reflown_tolerance:
            reasons.append(f"{r.name} {r.equation} = {value:.4g} at the re-flown end, outside [{r.low:.4g}, "
                           f"{r.high:.4g}] (tolerance {r.reflown_tolerance:.3g})")
    return reasons
