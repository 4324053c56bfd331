"""The takeoff ODE in the scaled quantities of MODEL.md section 5, as the transcriptions and the
re-simulation evaluate it.

The ODE is the model of dynamics.py: time is tau = 0.01 Omega0 t and the variables are scaled (w, u by
Omega0 R / 100, q by Omega0 / 100, Omega by Omega0, h and x by R; the controls as CTbar, sbar and the
nacelle angle, and the share of the power available the engines deliver), with the nominal Omega0 and R as
fixed numbers.  Two forms: ``rates`` carries the four controls as states driven by their rates (the
re-simulation flies it); ``values`` takes the controls as given (the transcriptions use it).

The fourth control, the power fraction, is the one the paper does not have (MODEL.md section 3 names it): eq.
(5) with the engines delivering power_fraction x P_a instead of exactly P_a.  The CTO keeps it at 1; the RTO
may lower it to Parameters.power_fraction_min at Parameters.power_lever_rate_per_s (optimizer.py), as a pilot
lowering the collective makes the engine's governor cut fuel (docs/model.md, the power in a rejection).
"""

from __future__ import annotations

from dataclasses import fields
from functools import cached_property, lru_cache

import casadi as ca
import numpy as np

from ..model import compiled
from ..model.dynamics import equations_of_motion, model
from ..model.expansion import DIRECT, Expanded, Recording
from ..model.parameters import Parameters
from ..model.rotor import power_available, thrust_coefficient, thrust_for_coefficient
from ..model.states import ROTOR_SPEED
from .composite_nlp import Evaluation, Pointwise

N_STATES, N_CONTROLS = 7, 4
AUGMENTED = N_STATES + N_CONTROLS  # w u theta q Omega h x | CTbar sbar nacelle power_fraction
POWER_FRACTION = AUGMENTED - 1  # the share of P_a the engines deliver, last of the augmented state
_NOMINAL = Parameters()
OMEGA0 = _NOMINAL.rotor_speed_rad_s
RADIUS = _NOMINAL.rotor_radius_ft
SECONDS_PER_TAU = 100.0 / OMEGA0
VELOCITY_SCALE_FT_S = OMEGA0 * RADIUS / 100  # MODEL.md section 5: the unit of w_bar and u_bar
SCALE = np.array([VELOCITY_SCALE_FT_S, VELOCITY_SCALE_FT_S, 1.0, OMEGA0 / 100, OMEGA0, RADIUS, RADIUS,
                  1.0, 1.0, 1.0, 1.0])
REPORT_NAMES = ("power_required", "power_available", "thrust_coefficient", "induced_velocity")  # "out", physical


def ctbar_per_ct(params) -> object:
    """CTbar / C_T = 1e4 (2 rho pi R^3 / m), MODEL.md section 5."""
    return 1e4 * 2 * params.air_density * np.pi * params.rotor_radius_ft ** 3 / params.mass_slug


def thrust_from_ctbar(ctbar, rotor_speed, params):
    """Thrust of one rotor (lb) for a CTbar at the current rotor speed."""
    return thrust_for_coefficient(ctbar / ctbar_per_ct(params), rotor_speed, params)


def ctbar_from_thrust(thrust, rotor_speed, params):
    """CTbar of one rotor's thrust (lb) at the current rotor speed."""
    return thrust_coefficient(thrust, rotor_speed, params) * ctbar_per_ct(params)


class TakeoffOde:
    """The augmented ODE as CasADi Functions of scaled quantities.

    ``rates``: (y_bar[11], rates_bar[4], tau, P) -> dy_bar/dtau[11], dx/dt[7], outputs
    ``values``: (x_bar[7], controls[4], tau, P) -> dx_bar/dtau[7], dx/dt[7], outputs
    with P = [time since failure at tau = 0 (s), power before failure (hp), model parameters]
    and outputs = [power required (ft lb/s), power available P_a (before the power fraction), C_T, induced
    velocity].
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

    def _expressions(self, form: str, evaluation):
        params, P, inputs, tau = self._symbols
        state_bar, second = inputs[form]
        controls = state_bar[N_STATES:] if form == "rates" else second
        x = state_bar[:N_STATES] * SCALE[:N_STATES]
        t_since_failure = P[0] + tau * SECONDS_PER_TAU
        p_available = power_available(t_since_failure, P[1], params)
        physical_control = ca.vertcat(thrust_from_ctbar(controls[0], x[ROTOR_SPEED], params),
                                      controls[1] * params.stick_max_in,
                                      controls[2])
        delivered = controls[3] * p_available  # eq. (5) with the power fraction (the module docstring)
        motion = equations_of_motion(x, physical_control, delivered, params, evaluation=evaluation)
        dx_dt = motion.derivative
        d_bar = dx_dt * SECONDS_PER_TAU / SCALE[:N_STATES]
        if form == "rates":
            d_bar = ca.vertcat(d_bar, second)
        reported = {**motion.outputs, "power_available": p_available}
        outputs = ca.vertcat(*(reported[name] for name in REPORT_NAMES))
        return [d_bar, dx_dt, outputs]

    def _function(self, form: str, evaluation, name: str | None = None):
        _, P, inputs, tau = self._symbols
        state_bar, second = inputs[form]
        return ca.Function(name or f"ode_{form}", [state_bar, second, tau, P], self._expressions(form, evaluation),
                           ["y", "c", "tau", "p"], ["dy", "dx_dt", "out"])

    def pointwise(self, form: str) -> Pointwise:
        """The ODE at one point z = [state, second input, tau] for composite_nlp.py, compiled (compiled.py).

        Its output is [dy (scaled), dx/dt (physical)]; the Jacobian and Hessian
        come from the second pass of expansion.py about the point the first records.
        """
        return self._library(form)[0]

    def evaluator(self, form: str) -> ca.Function:
        """``rates`` or ``values`` compiled (no derivatives): for reports, not for integrators."""
        return self._library(form)[1]

    def _library(self, form: str) -> tuple:
        if form not in self._pointwise:
            names = [f"ode_{form}_{part}" for part in ("value", "first", "jacobian", "hessian")]
            functions = compiled.library(f"ode_{form}", names + [f"ode_{form}_evaluator"],
                                         lambda: self._pointwise_sx(form, names)
                                         + [self._function(form, DIRECT, f"ode_{form}_evaluator")],
                                         memoized=(names[1],))  # the first pass: Jacobian, then Hessian
            self._pointwise[form] = (Pointwise(*functions[:4]), functions[4])
        return self._pointwise[form]

    def _pointwise_sx(self, form: str, names: list[str]) -> list[ca.Function]:
        _, P, inputs, tau = self._symbols
        state_bar, second = inputs[form]
        z = ca.vertcat(state_bar, second, tau)
        recording = Recording()
        first = ca.vertcat(*self._expressions(form, recording)[:2])
        point = ca.SX.sym("point", recording.point().numel())
        expanded = Expanded(point)
        e = ca.vertcat(*self._expressions(form, expanded)[:2])
        expanded.check_complete()
        nu = ca.SX.sym("nu", e.numel())
        # in the derivatives common subexpressions are merged (the same operations on the same operands, so the
        # same numbers): 28 % fewer instructions in the Jacobian, 15 % in the Hessian.  The first pass is left as
        # it is: merged it had 15 % fewer instructions but was no faster when timed (docs/benchmarks.md)
        return [ca.Function(names[0], [z, P], [ca.vertcat(*self._expressions(form, DIRECT)[:2])]),
                ca.Function(names[1], [z, P], [first, recording.point()]),
                ca.Function(names[2], [z, P, point], ca.cse([ca.jacobian(e, z)])),
                ca.Function(names[3], [z, P, point, nu], ca.cse([ca.hessian(ca.dot(nu, e), z)[0]]))]

    def evaluation(self, form: str, name: str, state, second, tau, P) -> tuple:
        """(Evaluation, dy, dx_dt): the ODE at the columns of (state, second, tau) as composite_nlp sees it."""
        ev = Evaluation(self.pointwise(form), ca.vertcat(state, second, tau), P, name)
        n_y = int(state.shape[0])
        return ev, ev.outputs[:n_y, :], ev.outputs[n_y:, :]


@lru_cache(maxsize=None)
def takeoff_ode() -> TakeoffOde:
    """The process-wide TakeoffOde (its model graph and compiled libraries are built once)."""
    return TakeoffOde()
