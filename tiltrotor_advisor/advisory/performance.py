"""Performance monitoring: is the aircraft performing as the plan assumes?  The effective weight and the
acceleration along the path, estimated from the state stream before a failure.

Takeoff-performance monitors (NASA Langley's TOPMS, Srivatsan 1985; Middleton et al., J. Aircraft 31(3),
1994) compared the measured ground-roll acceleration with the expected one.  This one reads the model
itself: the body-axis force equations (1)-(2) of MODEL.md,

    m (w' - q u) = Z + m g cos(theta)        m (u' + q w) = X - m g sin(theta),

where the forces X, Z (aerodynamics and both rotors at the measured thrust, stick, nacelle and state) do not
depend on the mass.  With the rates w', u' measured (a least-squares slope over the last WINDOW_S of states)
each state gives one estimate of the weight W = m g that explains them:

    g X = W (u' + q w + g sin(theta)),   g Z = W (w' - q u - g cos(theta))   ->  1/W by least squares.

X and Z come from one evaluation of the model (model/dynamics.py) at the planned weight.  Whatever the plan
has wrong that acts like weight -- a heavier load, a weaker wing -- shows in it: the weight is *effective*.
The power does the same for the air: at the measured thrust and state the rotors' power required (eq. 19)
depends on the density and not on the weight, so the density that makes the model's power the measured
power (a secant step on two evaluations) is the *effective air density*, estimated first and used in the
weight's forces.  The acceleration along the path is the slope of the airspeed, compared with the procedure's.

The estimate is the median of the latest RECENT_SAMPLES per-state estimates (robust to the step in the
rates where the procedure lifts off), its uncertainty the standard error of that median (1.2533 x the
scaled median absolute deviation / sqrt(n)); it is *confident* with at least MIN_SAMPLES estimates and an
uncertainty under CONFIDENT_UNCERTAINTY of the weight.  Thresholds of the flag (PERFORMANCE_BELOW_PLAN /
ABOVE_PLAN): WEIGHT_THRESHOLD of the planned weight, ACCELERATION_THRESHOLD_G or DENSITY_THRESHOLD;
docs/advisory.md gives the measurements that chose them.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..model.dynamics import model
from ..model.parameters import Parameters
from ..model.states import PITCH, PITCH_RATE, U, W, airspeed_ft_s
from ..model.units import GRAVITY_FT_S2, HP_TO_FT_LB_S

WINDOW_S = 0.3  # states the rates are fitted over (at 50 Hz, 15)
MIN_SAMPLES = 25  # per-state estimates before the estimate can be confident (0.5 s at 50 Hz)
CONFIDENT_UNCERTAINTY = 0.005  # standard error of the weight estimate, as a fraction of the weight
WEIGHT_THRESHOLD = 0.025  # effective weight beyond the plan's by more than this fraction: flagged
ACCELERATION_THRESHOLD_G = 0.02  # acceleration along the path short of (or beyond) the procedure's by this
DENSITY_THRESHOLD = 0.05  # effective air density below (above) the plan's by more than this fraction
DENSITY_RANGE = (0.5, 1.5)  # effective density as a fraction of the planned one: outside it, not used
# what the estimate must differ from the plan by before the what-if solves use it: a few times its error on
# a clean simulated takeoff (0.3 % of the weight, 1 % of the density, 0.001 g; docs/advisory.md)
WEIGHT_DEADBAND = 0.01
DENSITY_DEADBAND = 0.02
ACCELERATION_DEADBAND_G = 0.005
RECENT_SAMPLES = 250  # the median is over at most this many latest estimates (5 s at 50 Hz)

UNKNOWN, NOMINAL, BELOW_PLAN, ABOVE_PLAN = "unknown", "nominal", "below_plan", "above_plan"
PERFORMANCE_LEVELS = (UNKNOWN, NOMINAL, BELOW_PLAN, ABOVE_PLAN)  # Advisory.PERFORMANCE_* in this order


@dataclass(frozen=True)
class PerformanceEstimate:
    """What the monitor can say now."""

    weight_lb: float  # effective weight (NaN: no estimate yet)
    weight_uncertainty_lb: float  # standard error (NaN: no estimate yet)
    air_density: float  # effective, slug/ft^3 (NaN: no estimate yet)
    planned_air_density: float
    acceleration_g: float  # along the path, measured (NaN: no estimate yet)
    planned_weight_lb: float
    planned_acceleration_g: float
    samples: int
    confident: bool
    level: str  # one of PERFORMANCE_LEVELS

    @property
    def weight_excess(self) -> float:
        """(effective - planned) / planned weight."""
        return (self.weight_lb - self.planned_weight_lb) / self.planned_weight_lb

    @property
    def acceleration_shortfall_g(self) -> float:
        """Planned minus measured acceleration (positive: slower than planned)."""
        return self.planned_acceleration_g - self.acceleration_g

    def describe(self) -> str:
        if not math.isfinite(self.weight_lb):
            return "no performance estimate yet"
        return (f"effective weight {self.weight_lb:.0f} +- {self.weight_uncertainty_lb:.0f} lb "
                f"(planned {self.planned_weight_lb:.0f}), air density "
                f"{self.air_density / self.planned_air_density:.3f} of planned, "
                f"acceleration {self.acceleration_g:.3f} g "
                f"(planned {self.planned_acceleration_g:.3f}), {self.samples} samples"
                + ("" if self.confident else ", not yet confident") + f": {self.level.replace('_', ' ')}")


def _slope(times: np.ndarray, values: np.ndarray) -> float:
    t = times - times.mean()
    return float(np.dot(t, values - values.mean()) / np.dot(t, t))


class PerformanceMonitor:
    """Feed it every state before the failure (``update``); ``estimate`` says what it knows.

    ``params`` and ``planned_acceleration_g`` are what the advisor was told.  States on the ground and in
    the air are fitted apart (the rates jump at lift-off); a state after an engine failure is not used (the
    estimate stays as it was, for the re-plan).
    """

    def __init__(self, params: Parameters, planned_acceleration_g: float):
        self.params = params
        self.planned_acceleration_g = planned_acceleration_g
        self._parameters = params.as_vector()
        self._density_index = Parameters.names().index("air_density")
        self._window: deque = deque()
        self._window_on_ground: bool | None = None
        self._weights: deque = deque(maxlen=RECENT_SAMPLES)
        self._densities: deque = deque(maxlen=RECENT_SAMPLES)
        self._accelerations: deque = deque(maxlen=RECENT_SAMPLES)
        self.samples = 0

    def update(self, time_s: float, state, control, power_required_hp: float, on_ground: bool) -> None:
        """One state before the failure: model units (states.STATE_NAMES; thrust per rotor lb, stick in,
        nacelle rad) and the power required it shows (hp)."""
        if self._window_on_ground is not None and on_ground != self._window_on_ground:
            self._window.clear()
        self._window_on_ground = on_ground
        if self._window and time_s <= self._window[-1][0]:  # a repeated or older state
            return
        self._window.append((time_s, float(state[U]), float(state[W]), airspeed_ft_s(state)))
        while self._window[-1][0] - self._window[0][0] > WINDOW_S:
            self._window.popleft()
        if len(self._window) < 5:
            return
        times, u, w, speed = (np.array(column) for column in zip(*self._window))
        u_dot, w_dot = _slope(times, u), _slope(times, w)
        g, planned = GRAVITY_FT_S2, self.params.weight_lb
        density = self._effective_density(state, control, power_required_hp)
        parameters = self._parameters if not math.isfinite(density) else self._at_density(density)
        derivative = np.array(model().derivative(state, control, 0.0, parameters)).ravel()
        theta, q = float(state[PITCH]), float(state[PITCH_RATE])
        # eqs. (1)-(2) at the planned weight give the forces: g X = W (u'_model + q w + g sin theta)
        force_x = planned * (derivative[1] + q * state[W] + g * math.sin(theta))
        force_z = planned * (derivative[0] - q * state[U] - g * math.cos(theta))
        measured_x = u_dot + q * state[W] + g * math.sin(theta)
        measured_z = w_dot - q * state[U] - g * math.cos(theta)
        denominator = force_x * measured_x + force_z * measured_z
        if denominator <= 0.0:  # forces and rates disagree in direction: no weight explains them
            return
        self._weights.append((force_x * force_x + force_z * force_z) / denominator)
        self._densities.append(density if math.isfinite(density) else self.params.air_density)
        self._accelerations.append(_slope(times, speed) / g)
        self.samples += 1

    def _at_density(self, density: float) -> list:
        """The parameter vector with another air density.  Not through Parameters.with_values: it validates
        every parameter (0.9 ms of the 2.7 ms a state took here) and would raise for a density inside
        DENSITY_RANGE but outside the parameter's own range (0.0015-0.0030 slug/ft^3), which the secant steps
        may try; the model's equations hold there as well."""
        vector = list(self._parameters)
        vector[self._density_index] = float(density)
        return vector

    def _effective_density(self, state, control, power_required_hp: float) -> float:
        """The density at which the model's power required is the measured one (NaN if none in DENSITY_RANGE)."""
        planned = self.params.air_density
        outputs = model().outputs

        def power_hp(density):
            return float(outputs(state, control, self._at_density(density))[0]) / HP_TO_FT_LB_S

        low, high = planned, planned * 1.1
        p_low, p_high = power_hp(low), power_hp(high)
        if not (math.isfinite(power_required_hp) and power_required_hp > 0.0) or p_high == p_low:
            return math.nan
        density = low + (power_required_hp - p_low) * (high - low) / (p_high - p_low)
        if not DENSITY_RANGE[0] * planned <= density <= DENSITY_RANGE[1] * planned:
            return math.nan
        p_new = power_hp(density)  # a second secant step: the power is not linear in the density
        if p_new != p_high:
            density = density + (power_required_hp - p_new) * (density - high) / (p_new - p_high)
        return density if DENSITY_RANGE[0] * planned <= density <= DENSITY_RANGE[1] * planned else math.nan

    def estimate(self) -> PerformanceEstimate:
        planned_w, planned_a = self.params.weight_lb, self.planned_acceleration_g
        planned_rho = self.params.air_density
        if not self._weights:
            return PerformanceEstimate(math.nan, math.nan, math.nan, planned_rho, math.nan, planned_w, planned_a, 0,
                                       False, UNKNOWN)
        weights = np.array(self._weights)
        weight = float(np.median(weights))
        n = len(weights)
        spread = 1.4826 * float(np.median(np.abs(weights - weight)))
        uncertainty = 1.2533 * spread / math.sqrt(n)
        acceleration = float(np.median(np.array(self._accelerations)))
        density = float(np.median(np.array(self._densities)))
        confident = n >= MIN_SAMPLES and uncertainty <= CONFIDENT_UNCERTAINTY * weight
        level = UNKNOWN
        if confident:
            excess, shortfall = (weight - planned_w) / planned_w, planned_a - acceleration
            thinner = 1.0 - density / planned_rho
            level = (BELOW_PLAN if excess > WEIGHT_THRESHOLD or shortfall > ACCELERATION_THRESHOLD_G
                     or thinner > DENSITY_THRESHOLD else
                     ABOVE_PLAN if excess < -WEIGHT_THRESHOLD or shortfall < -ACCELERATION_THRESHOLD_G
                     or thinner < -DENSITY_THRESHOLD else NOMINAL)
        return PerformanceEstimate(weight, uncertainty, density, planned_rho, acceleration, planned_w, planned_a,
                                   self.samples, confident, level)
