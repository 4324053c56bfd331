"""Trial, not part of the package: the default Radau NLP in stage order, solved by Fatrop (docs/benchmarks.md).

Fatrop (in the CasADi wheel) solves optimal control problems by an interior point method with a Riccati
recursion, if the NLP comes stage by stage: x_{k+1} = F(x_k, u_k) and constraints of one stage each.  Here the
stage state is [7 states, 3 controls, tau_f] at an interval start, the stage input is [the controls' change over
the interval, the states at the 3 Radau points]; the collocation equations and the rate limits are the stage's
constraints, the terminal conditions the last stage's.  The same NLP as the package's (the same optimum).

CasADi's Fatrop interface takes no custom derivative functions (IPOPT's grad_f / jac_g / hess_lag options) and
no initial multipliers, so this trial differentiates the plain SX model (slow: read the iteration counts and
Fatrop's own search-direction time, not the wall times) and warm-starts from the primal point only.

Run: .venv/bin/python bench/trials/fatrop_trial.py [cto|rto]   (about a minute)
"""

from __future__ import annotations

import sys
import time

import casadi as ca
import numpy as np

from tiltrotor_advisor.optimal.optimizer import FINAL_TIME_RANGE_S, optimizer
from tiltrotor_advisor.optimal.problems import RADIUS_FT, STATEMENTS, EndPoint
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
from tiltrotor_advisor.optimal.ode import N_CONTROLS, N_STATES, SCALE, SECONDS_PER_TAU, TakeoffOde, takeoff_ode

INTERVALS, DEGREE = 20, 3
NX, NU = N_STATES + N_CONTROLS + 1, N_CONTROLS + N_STATES * DEGREE
NEIGHBOURS = {"weight +100 lb": ({"weight_lb": 14100.0}, {}), "weight +500 lb": ({"weight_lb": 14500.0}, {}),
              "failure 1 ft higher": ({}, {"failure_height_ft": 11.0})}


def stage_nlp(kind: str, rate_limits: np.ndarray):
    points = np.array(ca.collocation_points(DEGREE, "radau"))
    slopes = ca.DM(ca.collocation_coeff(list(points))[0])  # [start, points] -> slopes at the points
    initial_bar = ca.MX.sym("initial", N_STATES + N_CONTROLS)
    P = ca.MX.sym("P", TakeoffOde.N_PROBLEM_PARAMETERS)
    xs = [ca.MX.sym(f"x{k}", NX) for k in range(INTERVALS + 1)]
    us = [ca.MX.sym(f"u{k}", NU) for k in range(INTERVALS)]
    w = ca.vertcat(*[v for k in range(INTERVALS) for v in (xs[k], us[k])], xs[INTERVALS])
    ode = takeoff_ode().values  # SX, differentiable by CasADi (the compiled functions are not)
    g, low, high = [], [], []
    for k in range(INTERVALS):
        state, control, tau_f = xs[k][:N_STATES], xs[k][N_STATES:NX - 1], xs[k][NX - 1]
        change, at_points = us[k][:N_CONTROLS], ca.reshape(us[k][N_CONTROLS:], N_STATES, DEGREE)
        h = tau_f / INTERVALS
        controls = ca.horzcat(*[control + points[j] * change for j in range(DEGREE)])
        taus = ca.horzcat(*[(k + points[j]) * h for j in range(DEGREE)])
        rates = ode.map(DEGREE)(at_points, controls, taus, ca.repmat(P, 1, DEGREE))[0]
        g += [xs[k + 1] - ca.vertcat(at_points[:, -1], control + change, tau_f),  # the gap-closing x_{k+1} - F
              ca.vec(ca.mtimes(ca.horzcat(state, at_points), slopes) - h * rates), change / h]
        low += [np.zeros(NX), np.zeros(N_STATES * DEGREE), -rate_limits]
        high += [np.zeros(NX), np.zeros(N_STATES * DEGREE), rate_limits]
    final = xs[INTERVALS]
    end = EndPoint(final[:NX - 1] * SCALE, ode(final[:N_STATES], final[N_STATES:NX - 1], final[NX - 1], P)[1])
    objective, requirements = STATEMENTS[kind](end)
    g.append(ca.vertcat(*[r.expression / r.scale for r in requirements]))
    low.append(np.array([r.low / r.scale for r in requirements]))
    high.append(np.array([r.high / r.scale for r in requirements]))
    nlp = {"x": w, "p": ca.vertcat(initial_bar, P), "f": objective / RADIUS_FT, "g": ca.vertcat(*g)}
    structure = {"N": INTERVALS, "nx": [NX] * (INTERVALS + 1), "nu": [NU] * INTERVALS + [0],
                 "ng": [N_STATES * DEGREE + N_CONTROLS] * INTERVALS + [len(requirements)]}
    return nlp, structure, np.concatenate(low), np.concatenate(high)


def stage_bounds(reference, initial_bar, params):
    low, high = reference._state_bounds(params, "off")
    t_low, t_high = (t / SECONDS_PER_TAU for t in FINAL_TIME_RANGE_S)
    free = np.full(N_STATES, np.inf)
    lows, highs = [np.r_[initial_bar, t_low]], [np.r_[initial_bar, t_high]]  # the start is fixed
    for k in range(INTERVALS):
        lows.append(np.r_[np.full(N_CONTROLS, -np.inf), np.tile(low[:N_STATES], DEGREE)])
        highs.append(np.r_[np.full(N_CONTROLS, np.inf), np.tile(high[:N_STATES], DEGREE)])
        lows.append(np.r_[-free, low[N_STATES:], t_low])
        highs.append(np.r_[free, high[N_STATES:], t_high])
    return np.concatenate(lows), np.concatenate(highs)


def to_stages(w, initial_bar):
    """The package's variables (points, interval-end controls, tau_f) in stage order."""
    n_points = INTERVALS * DEGREE
    X = w[:N_STATES * n_points].reshape(n_points, N_STATES).T
    U = w[N_STATES * n_points:N_STATES * n_points + N_CONTROLS * INTERVALS].reshape(INTERVALS, N_CONTROLS).T
    state, control, parts = initial_bar[:N_STATES], initial_bar[N_STATES:], []
    for k in range(INTERVALS):
        parts += [state, control, [w[-1]], U[:, k] - control, X[:, k * DEGREE:(k + 1) * DEGREE].T.ravel()]
        state, control = X[:, (k + 1) * DEGREE - 1], U[:, k]
    return np.concatenate([np.ravel(part) for part in parts + [state, control, [w[-1]]]])


def main(kind: str) -> None:
    params = Parameters()
    reference = optimizer(kind, "radau", INTERVALS)
    nlp, structure, lbg, ubg = stage_nlp(kind, reference.rate_limits(params, 1.0))
    fatrop = ca.nlpsol("fatrop_trial", "fatrop", nlp, {"structure_detection": "manual", **structure,
                                                       "print_time": False,
                                                       "fatrop": {"print_level": 0, "tol": 1e-7}})

    def inputs(changes, procedure):
        neighbour = params.with_values(**changes)
        initial = initial_condition(TakeoffProcedure(**procedure), neighbour)
        arguments = reference.nlp_inputs(initial, neighbour)
        lbx, ubx = stage_bounds(reference, arguments["p"][:NX - 1], neighbour)
        return neighbour, initial, arguments, {"p": arguments["p"], "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}

    _, initial, arguments, stage_inputs = inputs({}, {})
    started = time.perf_counter()
    cold = fatrop(x0=to_stages(np.asarray(arguments["x0"]), arguments["p"][:NX - 1]), **stage_inputs)
    stats = fatrop.stats()
    nominal, warm = reference.solve(initial, params, check=False)
    print(f"{kind} cold from the profile guess: Fatrop {stats['return_status']} in {stats['iter_count']} "
          f"iterations, {float(cold['f']) * RADIUS_FT:.4f} ft ({time.perf_counter() - started:.1f} s with SX "
          f"derivatives); the package's IPOPT {nominal.iterations} iterations, {nominal.runway_ft:.4f} ft")
    start = to_stages(np.asarray(warm["x"]).ravel(), arguments["p"][:NX - 1])
    for name, (changes, procedure) in NEIGHBOURS.items():
        neighbour, initial, _, stage_inputs = inputs(changes, procedure)
        x0 = start.copy()
        x0[:NX - 1] = stage_inputs["p"][:NX - 1]  # the new fixed start
        result = fatrop(x0=x0, **stage_inputs)
        stats = fatrop.stats()
        ipopt, _ = reference.solve(initial, neighbour, warm=warm, check=False)
        own = stats["fatrop"]
        print(f"  {name}: Fatrop from the primal point {stats['iter_count']} iterations, "
              f"{float(result['f']) * RADIUS_FT:.4f} ft, search directions "
              f"{own['compute_sd_time'] / stats['iter_count'] * 1e3:.2f} ms per iteration; IPOPT from the "
              f"primal-dual point {ipopt.iterations} iterations, {ipopt.solve_time_s * 1e3:.0f} ms, "
              f"{ipopt.runway_ft:.4f} ft")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "cto")
