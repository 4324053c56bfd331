"""How the takeoff ODE (ode.py) is discretised, kept apart from what is optimised (problems.py).

Two transcriptions give the same pieces to the problem:

* ``radau`` (default): Legendre-Gauss-Radau collocation of degree 3 on N equal
  intervals, the controls continuous and linear inside each interval (their
  values at the interval ends are the variables, the rate limits bound
  their change over an interval);
* ``paper``: the reference paper's scheme, states piecewise linear between
  N + 1 equally spaced nodes (21 by default), dynamics imposed at
  mid-intervals, controls piecewise constant with the rate limits on the
  jump between neighbouring intervals (and from the end-of-delay controls).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from ..model.states import DISTANCE
from .ode import N_CONTROLS, N_STATES, SCALE, SECONDS_PER_TAU, takeoff_ode

TRANSCRIPTIONS = ("radau", "paper")
DEFAULT_INTERVALS = {"radau": 20, "paper": 20}


@dataclass
class Discretisation:
    """What a transcription hands to the problem."""

    variables: list  # (MX symbol, role) with role "states", "controls" or "final time"
    equalities: ca.MX  # = 0
    rate_constraints: ca.MX  # bounded by the rate limits (empty for radau: rates are variables)
    ground_speeds: ca.MX  # x' (scaled) wherever the ODE is imposed: >= 0 in the problems of problems.FORWARD_ONLY
    final_state: ca.MX  # physical augmented state at t_f (11)
    final_rate: ca.MX  # physical d/dt of the 7 states at t_f
    final_time_s: ca.MX
    evaluations: list  # composite_nlp.Evaluation: the ODE at points, standing in the expressions above


class RadauTranscription:
    """Legendre-Gauss-Radau collocation of the seven states; the controls linear inside each interval.

    The variables are the states at the collocation points and the control
    values at the interval ends (the first end is the end-of-delay control).
    A control is linear inside its interval, so the rate limits (33) are
    constraints on the change over each interval, and the controls need no
    collocation of their own: the same NLP as carrying them as states driven
    by piecewise-constant rates, with 12 variables and 12 equalities fewer
    per interval.
    """

    name = "radau"
    degree = 3

    def __init__(self, intervals: int):
        self.intervals = intervals
        self.points = np.array(ca.collocation_points(self.degree, "radau"))
        self.C, _, _ = ca.collocation_coeff(list(self.points))

    def build(self, initial_bar: ca.MX, P: ca.MX) -> Discretisation:
        n, d = self.intervals, self.degree
        tau_f = ca.MX.sym("tau_f")
        X = ca.MX.sym("X", N_STATES, n * d)  # collocation points; the last of each interval is its end
        U = ca.MX.sym("U", N_CONTROLS, n)  # controls at the interval ends
        h = tau_f / n
        ends = ca.horzcat(initial_bar[N_STATES:], U)
        taus = tau_f * ca.DM(self.node_fractions()[1:]).T
        controls = ca.mtimes(ends, ca.sparsify(ca.DM(self._interpolation)))
        ode_at_points, dX, _ = takeoff_ode().evaluation("values", "ode_at_collocation_points", X, controls, taus, P)
        # the collocation equations interval after interval: the polynomial's slopes at its points equal h f
        equalities = ca.vec(ca.mtimes(ca.horzcat(initial_bar[:N_STATES], X),
                                         ca.sparsify(ca.DM(self._differentiation))) - h * dX)
        rate_constraints = ca.vec((ends[:, 1:] - ends[:, :-1]) / h)  # rows cycle CTbar, sbar, nacelle, power fraction
        # the end point again on its own, so that the terminal rates (and the RTO objective) bring one point's
        # derivatives, not all of them, into the objective gradient
        ode_at_end, _, dx_dt_end = takeoff_ode().evaluation("values", "ode_at_final_point", X[:, -1], U[:, -1],
                                                            tau_f, P)
        final = ca.vertcat(X[:, -1], U[:, -1]) * SCALE
        return Discretisation([(X, "states"), (U, "controls"), (tau_f, "final time")], equalities,
                              rate_constraints, ca.vec(dX[DISTANCE, :]), final, dx_dt_end, tau_f * SECONDS_PER_TAU,
                              [ode_at_points, ode_at_end])

    @cached_property
    def _interpolation(self) -> np.ndarray:
        """Interval ends -> controls at the collocation points (linear inside each interval), sparse."""
        n, d = self.intervals, self.degree
        matrix = np.zeros((n + 1, n * d))
        for k in range(n):
            matrix[k, k * d:(k + 1) * d] = 1.0 - self.points
            matrix[k + 1, k * d:(k + 1) * d] = self.points
        return matrix

    @cached_property
    def _differentiation(self) -> np.ndarray:
        """[start, collocation points] -> slopes of each interval's interpolating polynomial at its points."""
        n, d = self.intervals, self.degree
        matrix = np.zeros((1 + n * d, n * d))
        for k in range(n):  # column k d of [start, points] is the start of interval k
            matrix[k * d:k * d + d + 1, k * d:(k + 1) * d] = np.asarray(self.C)
        return matrix

    def guess(self, profile, tau_f: float) -> list:
        """Values of every block from ``profile(fractions of t_f) -> scaled augmented states (11, n)``."""
        Y = profile(self.node_fractions())
        ends = profile(np.arange(self.intervals + 1) / self.intervals)
        return [Y[:N_STATES, 1:], ends[N_STATES:, 1:], np.array([tau_f])]

    def node_fractions(self) -> np.ndarray:
        """Fractions of t_f of the initial point and every collocation point."""
        n, d = self.intervals, self.degree
        return np.r_[0.0, [(k + self.points[j]) / n for k in range(n) for j in range(d)]]

    @staticmethod
    def _control_ends(initial_bar, values) -> np.ndarray:
        """Scaled controls at every interval end, the first being the end-of-delay control."""
        return np.c_[initial_bar[N_STATES:], values[1]]

    def controls_at_points(self, initial_bar, values) -> np.ndarray:
        """Scaled controls at the initial point and every collocation point, as the NLP interpolates them."""
        ends = self._control_ends(initial_bar, values)
        return np.c_[ends[:, 0], ends @ self._interpolation]

    def trajectory_bar(self, initial_bar, values) -> tuple[np.ndarray, np.ndarray]:
        """(fractions of t_f, scaled augmented states) at the initial point and every collocation point."""
        states = np.c_[initial_bar[:N_STATES], values[0]]
        return self.node_fractions(), np.r_[states, self.controls_at_points(initial_bar, values)]

    def interval_rates(self, initial_bar, values) -> np.ndarray:
        """Scaled control rates (per tau) of every interval."""
        (tau_f,) = np.ravel(values[-1])
        step = float(tau_f) / self.intervals
        return np.diff(self._control_ends(initial_bar, values), axis=1) / step

    def interval_end_columns(self) -> list:
        """Columns of trajectory_bar that are interval ends (mesh points), the first being the start."""
        return [0] + [1 + k * self.degree + self.degree - 1 for k in range(self.intervals)]


class PaperTranscription:
    name = "paper"

    def __init__(self, intervals: int):
        self.intervals = intervals

    def build(self, initial_bar: ca.MX, P: ca.MX) -> Discretisation:
        ode = takeoff_ode()
        n = self.intervals
        tau_f = ca.MX.sym("tau_f")
        X = ca.MX.sym("X", N_STATES, n)  # nodes 1..n
        U = ca.MX.sym("U", N_CONTROLS, n)  # constant on each interval
        h = tau_f / n
        nodes = ca.horzcat(initial_bar[:N_STATES], X)
        mids = 0.5 * (nodes[:, :-1] + nodes[:, 1:])
        taus = tau_f * ca.DM(((np.arange(n) + 0.5) / n).reshape(1, -1))
        ode_at_mids, dX, _ = ode.evaluation("values", "ode_at_mid_intervals", mids, U, taus, P)
        equalities = ca.vec(nodes[:, 1:] - nodes[:, :-1] - h * dX)
        previous = ca.horzcat(initial_bar[N_STATES:], U[:, :-1])
        rate_constraints = ca.vec((U - previous) / h)  # rows cycle CTbar, sbar, nacelle, power fraction
        ode_at_end, _, dx_dt_end = ode.evaluation("values", "ode_at_final_node", X[:, -1], U[:, -1], tau_f, P)
        final = ca.vertcat(X[:, -1], U[:, -1]) * SCALE
        return Discretisation([(X, "states"), (U, "controls"), (tau_f, "final time")], equalities, rate_constraints,
                              ca.vec(dX[DISTANCE, :]), final, dx_dt_end, tau_f * SECONDS_PER_TAU,
                              [ode_at_mids, ode_at_end])

    def guess(self, profile, tau_f: float) -> list:
        line = profile(np.arange(0, self.intervals + 1) / self.intervals)
        return [line[:N_STATES, 1:], line[N_STATES:, :-1], np.array([tau_f])]

    def trajectory_bar(self, initial_bar, values):
        X, U = values[0], values[1]
        fractions = np.arange(0, self.intervals + 1) / self.intervals
        controls = np.c_[U, U[:, -1]]  # the control of the interval that starts at each node
        return fractions, np.r_[np.c_[initial_bar[:N_STATES], X], controls]

    def interval_end_columns(self) -> list:
        return list(range(self.intervals + 1))


def make_transcription(name: str, intervals: int | None = None):
    if name not in TRANSCRIPTIONS:
        raise ValueError(f"transcription {name!r} is not one of {', '.join(TRANSCRIPTIONS)}")
    intervals = intervals or DEFAULT_INTERVALS[name]
    return (RadauTranscription if name == "radau" else PaperTranscription)(intervals)
