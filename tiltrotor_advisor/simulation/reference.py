"""The reference the simulator flies after the pilot delay: a Trajectory of the CTO or the RTO, placed in
simulated time (its t = 0 is the end of the delay), with what the simulator needs past its end."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.parameters import ParameterError
from ..model.states import DISTANCE, HEIGHT, climb_rate_ft_s, ground_speed_ft_s
from ..model.trajectory import Trajectory
from ..takeoff.rules import PROBLEMS


POWER_FRACTION_SLACK = 1e-6


@dataclass(frozen=True)
class FlightReference:
    """``trajectory`` of ``problem`` (cto or rto) starting at simulated time ``start_time_s``."""

    problem: str
    start_time_s: float
    runway_required_ft: float
    trajectory: Trajectory

    def __post_init__(self):
        if self.problem not in PROBLEMS:
            raise ParameterError(f"reference problem = {self.problem!r} is not valid: one of {', '.join(PROBLEMS)}")
        for name in ("start_time_s", "runway_required_ft"):
            value = getattr(self, name)
            if not isinstance(value, (int, float, np.floating)) or isinstance(value, bool) \
                    or not math.isfinite(value):
                raise ParameterError(f"reference {name} = {value!r} must be a finite number")
        if not isinstance(self.trajectory, Trajectory):
            raise ParameterError(f"reference trajectory must be a Trajectory, got {type(self.trajectory).__name__}")
        states, controls = self.trajectory.states().T, self.trajectory.controls().T
        fractions = self.trajectory.power_fractions()
        # more than P_a no engine gives, less than none; an optimum may sit 1e-8 outside its bounds (IPOPT)
        if fractions.min() < -POWER_FRACTION_SLACK or fractions.max() > 1.0 + POWER_FRACTION_SLACK:
            raise ParameterError(f"reference power_fraction from {fractions.min():g} to {fractions.max():g} is "
                                 f"outside its valid range [0, 1]")
        object.__setattr__(self, "_states", states)
        # the controls and, last, the power fraction: interpolated together
        object.__setattr__(self, "_controls", np.column_stack([controls, np.clip(fractions, 0.0, 1.0)]))
        object.__setattr__(self, "_final_climb_rate", climb_rate_ft_s(states[-1]))
        object.__setattr__(self, "_final_ground_speed", ground_speed_ft_s(states[-1]))

    @property
    def end_s(self) -> float:
        return self.trajectory.duration_s

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, float]:
        """Reference state, control (model units) and the share of P_a the engines deliver at simulated time
        ``t``; past the end the final values, with h and x going on at their final rates (the height target of a
        late touchdown keeps sinking)."""
        tau = t - self.start_time_s
        if tau >= self.end_s:
            state = self._states[-1].copy()
            state[HEIGHT] += self._final_climb_rate * (tau - self.end_s)
            state[DISTANCE] += self._final_ground_speed * (tau - self.end_s)
            controls = self._controls[-1]
        else:
            times = self.trajectory.time_s
            tau = max(tau, 0.0)
            i = min(int(np.searchsorted(times, tau, side="right")) - 1, len(times) - 2)
            f = (tau - times[i]) / (times[i + 1] - times[i])
            state = self._states[i] + f * (self._states[i + 1] - self._states[i])
            controls = self._controls[i] + f * (self._controls[i + 1] - self._controls[i])
        return state, controls[:-1].copy(), float(controls[-1])
