"""How the takeoff ODE is discretised, kept apart from what is optimised (optimal_takeoff.py).

The ODE is the model of dynamics.py in scaled quantities: time is
tau = 0.01 Omega0 t and the variables are scaled as in MODEL.md section 5
(w, u by Omega0 R / 100, q by Omega0 / 100, Omega by Omega0, h and x by R;
the controls as CTbar, sbar and the nacelle angle), with the nominal Omega0
and R as fixed numbers.  The ``rates`` form carries the three controls as
states driven by their rates (the re-simulation flies it); the transcriptions
use the ``values`` form, the controls given.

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

from dataclasses import dataclass, fields
from functools import cached_property

import casadi as ca
import numpy as np

from ..model.dynamics import equations_of_motion, model
from ..model import compiled
from .composite_nlp import Evaluation, Pointwise
from ..model.expansion import DIRECT, Expanded, Recording
from ..model.parameters import Parameters
from ..model.rotor import power_available

N_STATES, N_CONTROLS = 7, 3
AUGMENTED = N_STATES + N_CONTROLS  # w u theta q Omega h x | CTbar sbar nacelle
TRANSCRIPTIONS = ("radau", "paper")
DEFAULT_INTERVALS = {"radau": 20, "paper": 20}

_NOMINAL = Parameters()
OMEGA0 = _NOMINAL.rotor_speed_rad_s
RADIUS = _NOMINAL.rotor_radius_ft
SECONDS_PER_TAU = 100.0 / OMEGA0
SCALE = np.array([OMEGA0 * RADIUS / 100, OMEGA0 * RADIUS / 100, 1.0, OMEGA0 / 100, OMEGA0, RADIUS, RADIUS,
                  1.0, 1.0, 1.0])


def ctbar_per_ct(p) -> object:
    """CTbar / C_T = 1e4 (2 rho pi R^3 / m), MODEL.md section 5."""
    return 1e4 * 2 * p.air_density * np.pi * p.rotor_radius_ft ** 3 / p.mass_slug


def thrust_from_ctbar(ctbar, rotor_speed, p):
    """Thrust of one rotor (lb) for a CTbar at the current rotor speed."""
    return ctbar / ctbar_per_ct(p) * p.air_density * p.disc_area_ft2 * (rotor_speed * p.rotor_radius_ft) ** 2


class TakeoffOde:
    """The augmented ODE as CasADi Functions of scaled quantities.

    ``rates``: (y_bar[10], rates_bar[3], tau, P) -> dy_bar/dtau[10], dx/dt[7], outputs
    ``values``: (x_bar[7], controls[3], tau, P) -> dx_bar/dtau[7], dx/dt[7], outputs
    with P = [time since failure at tau = 0 (s), power before failure (hp), model parameters]
    and outputs = [power required (ft lb/s), power available, C_T, induced velocity].
    ``evaluation`` is what the transcriptions use: the same ODE at many points,
    differentiated point by point (composite_nlp.py, expansion.py).
    """

    N_PROBLEM_PARAMETERS = 2 + len(fields(Parameters))

    def __init__(self):
        self._pointwise = {}

    @cached_property
    def _symbols(self):
        """The model graph and the symbols of its inputs (built on first use: about a second)."""
        m = model()
        P = ca.vertcat(ca.SX.sym("t0"), ca.SX.sym("p_before_hp"), m.parameter_vector)
        inputs = {"rates": (ca.SX.sym("y", AUGMENTED), ca.SX.sym("r", N_CONTROLS)),
                  "values": (ca.SX.sym("x", N_STATES), ca.SX.sym("c", N_CONTROLS))}
        return m.parameters, P, inputs, ca.SX.sym("tau")

    @cached_property
    def rates(self) -> ca.Function:
        return self._function("rates", DIRECT)

    @cached_property
    def values(self) -> ca.Function:
        return self._function("values", DIRECT)

    def _expressions(self, kind: str, evaluation):
        p, P, inputs, tau = self._symbols
        state_bar, second = inputs[kind]
        controls = state_bar[N_STATES:] if kind == "rates" else second
        x = state_bar[:N_STATES] * SCALE[:N_STATES]
        t_since_failure = P[0] + tau * SECONDS_PER_TAU
        p_available = power_available(t_since_failure, P[1], p)
        physical_control = ca.vertcat(thrust_from_ctbar(controls[0], x[4], p), controls[1] * p.stick_max_in,
                                      controls[2])
        motion = equations_of_motion(x, physical_control, p_available, p, evaluation=evaluation)
        dx_dt = motion.derivative
        d_bar = dx_dt * SECONDS_PER_TAU / SCALE[:N_STATES]
        if kind == "rates":
            d_bar = ca.vertcat(d_bar, second)
        outputs = ca.vertcat(motion.outputs["power_required"], p_available, motion.outputs["thrust_coefficient"],
                             motion.outputs["induced_velocity"])
        return [d_bar, dx_dt, outputs]

    def _function(self, kind: str, evaluation, name: str | None = None):
        _, P, inputs, tau = self._symbols
        state_bar, second = inputs[kind]
        return ca.Function(name or f"ode_{kind}", [state_bar, second, tau, P], self._expressions(kind, evaluation),
                           ["y", "c", "tau", "p"], ["dy", "dx_dt", "out"])

    def pointwise(self, kind: str) -> Pointwise:
        """The ODE at one point z = [state, second input, tau] for composite_nlp.py, compiled (compiled.py).

        Its output is [dy (scaled), dx/dt (physical)]; the Jacobian and Hessian
        come from the second pass of expansion.py about the point the first records.
        """
        return self._library(kind)[0]

    def evaluator(self, kind: str) -> ca.Function:
        """``rates`` or ``values`` compiled (no derivatives): for reports, not for integrators."""
        return self._library(kind)[1]

    def _library(self, kind: str) -> tuple:
        if kind not in self._pointwise:
            names = [f"ode_{kind}_{part}" for part in ("value", "first", "jacobian", "hessian")]
            functions = compiled.library(f"ode_{kind}", names + [f"ode_{kind}_evaluator"],
                                         lambda: self._pointwise_sx(kind, names)
                                         + [self._function(kind, DIRECT, f"ode_{kind}_evaluator")],
                                         memoized=(names[1],))  # the first pass: Jacobian, then Hessian
            self._pointwise[kind] = (Pointwise(*functions[:4]), functions[4])
        return self._pointwise[kind]

    def _pointwise_sx(self, kind: str, names: list[str]) -> list[ca.Function]:
        _, P, inputs, tau = self._symbols
        state_bar, second = inputs[kind]
        z = ca.vertcat(state_bar, second, tau)
        recording = Recording()
        first = ca.vertcat(*self._expressions(kind, recording)[:2])
        point = ca.SX.sym("point", recording.point().numel())
        expanded = Expanded(point)
        e = ca.vertcat(*self._expressions(kind, expanded)[:2])
        expanded.check_complete()
        nu = ca.SX.sym("nu", e.numel())
        # in the derivatives common subexpressions are merged (the same operations on the same operands, so the
        # same numbers): 28 % fewer instructions in the Jacobian, 15 % in the Hessian.  The first pass is left as
        # it is: merged it had 15 % fewer instructions but was no faster when timed (docs/benchmarks.md)
        return [ca.Function(names[0], [z, P], [ca.vertcat(*self._expressions(kind, DIRECT)[:2])]),
                ca.Function(names[1], [z, P], [first, recording.point()]),
                ca.Function(names[2], [z, P, point], ca.cse([ca.jacobian(e, z)])),
                ca.Function(names[3], [z, P, point, nu], ca.cse([ca.hessian(ca.dot(nu, e), z)[0]]))]

    def evaluation(self, kind: str, name: str, state, second, tau, P) -> tuple:
        """(Evaluation, dy, dx_dt): the ODE at the columns of (state, second, tau) as composite_nlp sees it."""
        ev = Evaluation(self.pointwise(kind), ca.vertcat(state, second, tau), P, name)
        n_y = int(state.shape[0])
        return ev, ev.outputs[:n_y, :], ev.outputs[n_y:, :]


_ODE: TakeoffOde | None = None


def takeoff_ode() -> TakeoffOde:
    global _ODE
    if _ODE is None:
        _ODE = TakeoffOde()
    return _ODE


@dataclass
class Discretisation:
    """What a transcription hands to the problem."""

    variables: list  # (MX symbol, kind) with kind in "state", "rate", "control", "time"
    equalities: ca.MX  # = 0
    rate_constraints: ca.MX  # bounded by the rate limits (empty for radau: rates are variables)
    final_state: ca.MX  # physical augmented state at t_f (10)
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
    by piecewise-constant rates, with 9 variables and 9 equalities fewer per
    interval.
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
        rate_constraints = ca.vec((ends[:, 1:] - ends[:, :-1]) / h)  # rows cycle CTbar, sbar, nacelle
        # the end point again on its own, so that the terminal rates (and the RTO objective) bring one point's
        # derivatives, not all of them, into the objective gradient
        ode_at_end, _, dx_dt_end = takeoff_ode().evaluation("values", "ode_at_final_point", X[:, -1], U[:, -1],
                                                            tau_f, P)
        final = ca.vertcat(X[:, -1], U[:, -1]) * SCALE
        return Discretisation([(X, "state7"), (U, "control"), (tau_f, "time")], equalities,
                              rate_constraints, final, dx_dt_end, tau_f * SECONDS_PER_TAU,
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
        """Values of every block from ``profile(fractions of t_f) -> scaled augmented states (10, n)``."""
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
        step = float(np.ravel(values[-1])[0]) / self.intervals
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
        rate_constraints = ca.vec((U - previous) / h)  # rows cycle CTbar, sbar, nacelle
        ode_at_end, _, dx_dt_end = ode.evaluation("values", "ode_at_final_node", X[:, -1], U[:, -1], tau_f, P)
        final = ca.vertcat(X[:, -1], U[:, -1]) * SCALE
        return Discretisation([(X, "state7"), (U, "control"), (tau_f, "time")], equalities, rate_constraints,
                              final, dx_dt_end, tau_f * SECONDS_PER_TAU, [ode_at_mids, ode_at_end])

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
