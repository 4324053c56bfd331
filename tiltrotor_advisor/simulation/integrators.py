"""The simulator's integrators, built once per process from the core's equations of motion (dynamics.model())
and the pilot-delay DAE (takeoff.pilot_delay): the same physics as the optimiser's, stepped by RK4.

Cost of TakeoffSimulation.step(0.02), measured on the nominal 10 ft failure (2-core development machine):
about 0.1 ms on the procedure, 0.7 ms (largest 1.5 ms) in flight, 0.8 ms in the delay and about 3 ms for
the step with the failure (one trim solve); test_flight_simulation.py prints it again.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

from ..model.dynamics import OUTPUT_NAMES, model
from ..model.rotor import power_available
from ..takeoff.pilot_delay import pilot_delay_dae

FLIGHT_SUBSTEPS = 2  # RK4 substeps per control period (of at most 0.01 s)
DELAY_SUBSTEPS = 2


@lru_cache(maxsize=None)
def flight_step() -> ca.Function:
    """RK4 of the core's equations of motion, governor off, power by (18) times the power fraction (the
    optimiser's fourth control, optimal/ode.py), controls and power fraction linear over the step.

    (x0, u0, u1, time since failure at the start, duration, power before failure hp, parameters, power fraction
    at the start, at the end) -> x1.
    """
    m = model()
    params, parameter_vector = m.parameters, m.parameter_vector
    x, u, t, p_before = ca.SX.sym("x", 7), ca.SX.sym("u", 3), ca.SX.sym("t"), ca.SX.sym("p_before")
    fraction = ca.SX.sym("power_fraction")
    rate = ca.Function("flight_rate", [x, u, t, p_before, parameter_vector, fraction],
                       [m.derivative(x, u, fraction * power_available(t, p_before, params), parameter_vector)])
    X0, U0, U1 = ca.MX.sym("x0", 7), ca.MX.sym("u0", 3), ca.MX.sym("u1", 3)
    T0, H, PB = ca.MX.sym("t0"), ca.MX.sym("duration"), ca.MX.sym("p_before")
    PV = ca.MX.sym("p", parameter_vector.numel())
    K0, K1 = ca.MX.sym("k0"), ca.MX.sym("k1")
    h = H / FLIGHT_SUBSTEPS
    xk = X0
    for k in range(FLIGHT_SUBSTEPS):
        def f(sigma, xs):  # sigma: fraction of the whole step
            return rate(xs, U0 + sigma * (U1 - U0), T0 + sigma * H, PB, PV, K0 + sigma * (K1 - K0))
        s0, s1 = k / FLIGHT_SUBSTEPS, (k + 1) / FLIGHT_SUBSTEPS
        k1 = f(s0, xk)
        k2 = f(0.5 * (s0 + s1), xk + 0.5 * h * k1)
        k3 = f(0.5 * (s0 + s1), xk + 0.5 * h * k2)
        k4 = f(s1, xk + h * k3)
        xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("flight_step", [X0, U0, U1, T0, H, PB, PV, K0, K1], [xk],
                       ["x0", "u0", "u1", "t0", "duration", "p_before", "p", "k0", "k1"], ["xf"])


@lru_cache(maxsize=None)
def delay_step() -> ca.Function:
    """RK4 of pilot_delay.py's pilot-delay DAE (the one its IDAS integrator integrates), thrust by Newton at each stage.

    (x0, z0 guess, time since failure at the start, duration, p = [stick, nacelle, P before hp, parameters])
    -> (x1, z1) with z = thrust / (W/2).
    """
    oracle = pilot_delay_dae()
    n_p = oracle.size1_in(oracle.index_in("p"))
    t, x, z, p = ca.MX.sym("t"), ca.MX.sym("x", 7), ca.MX.sym("z"), ca.MX.sym("p", n_p)
    residual = ca.Function("governor_residual", [z, ca.vertcat(t, x, p)], [oracle(t=t, x=x, z=z, p=p)["alg"]])
    thrust = ca.rootfinder("delay_thrust", "newton", residual, {"abstol": 1e-12, "max_iter": 30})
    X0, Z0, T0, H, P = ca.MX.sym("x0", 7), ca.MX.sym("z0"), ca.MX.sym("t0"), ca.MX.sym("duration"), \
        ca.MX.sym("p", n_p)
    h = H / DELAY_SUBSTEPS
    xk, zk = X0, Z0

    def f(tt, xs, guess):
        zs = thrust(guess, ca.vertcat(tt, xs, P))
        return oracle(t=tt, x=xs, z=zs, p=P)["ode"], zs

    for k in range(DELAY_SUBSTEPS):
        tk = T0 + k * h
        k1, z1 = f(tk, xk, zk)
        k2, z2 = f(tk + h / 2, xk + h / 2 * k1, z1)
        k3, z3 = f(tk + h / 2, xk + h / 2 * k2, z2)
        k4, _ = f(tk + h, xk + h * k3, z3)
        xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        zk = thrust(z3, ca.vertcat(tk + h, xk, P))
    return ca.Function("delay_step", [X0, Z0, T0, H, P], [xk, zk], ["x0", "z0", "t0", "duration", "p"],
                       ["xf", "zf"])


@lru_cache(maxsize=None)
def flight_outputs() -> ca.Function:
    """(state, control, parameters) -> [power required ft lb/s, airspeed ft/s, flight-path angle rad]."""
    m = model()
    x, u = ca.SX.sym("x", 7), ca.SX.sym("u", 3)
    out = m.outputs(x, u, m.parameter_vector)
    picked = [out[OUTPUT_NAMES.index(name)] for name in ("power_required", "airspeed", "flight_path_angle")]
    return ca.Function("flight_outputs", [x, u, m.parameter_vector], [ca.vertcat(*picked)])
