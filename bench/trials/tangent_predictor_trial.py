"""Trial, not part of the package: a tangent predictor before the warm IPOPT re-solve (docs/benchmarks.md).

From the nominal primal-dual solution, one Newton step of the KKT system at the neighbour's parameters with
the nominal active set held (the active bounds at their new values, the active constraints as equalities),
then IPOPT's warm solver from the predicted point.  Prints, for each neighbour, how far the start is from the
neighbour's solution and how many iterations IPOPT takes from it, against the plain warm start.

Run: .venv/bin/python bench/trials/tangent_predictor_trial.py [cto|rto]
"""

from __future__ import annotations

import sys
import time

import casadi as ca
import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as sparse_linalg

from tiltrotor_advisor.optimal.optimizer import optimizer
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition

ACTIVE_MULTIPLIER = 1e-8
NEIGHBOURS = {"+100 lb": ({"weight_lb": 14100.0}, {}), "+500 lb": ({"weight_lb": 14500.0}, {}),
              "-300 lb": ({"weight_lb": 13700.0}, {}), "failure at 9 ft": ({}, {"failure_height_ft": 9.0}),
              "failure at 11 ft": ({}, {"failure_height_ft": 11.0}), "lift-off 42 kn": ({}, {"liftoff_speed_kn": 42.0})}


def _csc(matrix) -> sparse.csc_matrix:
    matrix = ca.DM(matrix)
    pattern = matrix.sparsity()
    return sparse.csc_matrix((np.array(matrix.nonzeros()), np.array(pattern.row()), np.array(pattern.colind())),
                             shape=matrix.shape)


def predict(opt, start: dict, arguments: dict) -> dict:
    solver = opt.solver
    x, lam_g, lam_x = (np.asarray(start[k]).ravel() for k in ("x", "lam_g", "lam_x"))
    p = arguments["p"]
    lbx, ubx, lbg, ubg = (np.broadcast_to(np.asarray(arguments[k], float).ravel(), n.shape)
                          for k, n in (("lbx", x), ("ubx", x), ("lbg", lam_g), ("ubg", lam_g)))
    gradient = np.asarray(solver.get_function("nlp_grad_f")(x, p)[1]).ravel()
    g, jacobian = solver.get_function("nlp_jac_g")(x, p)
    g, jacobian = np.asarray(g).ravel(), _csc(jacobian)
    upper = _csc(solver.get_function("nlp_hess_l")(x, p, 1.0, lam_g))
    hessian = upper + sparse.triu(upper, 1).T
    stationarity = gradient + jacobian.T @ lam_g + lam_x
    equality = lbg == ubg
    active_g = np.flatnonzero(equality | (np.abs(lam_g) > ACTIVE_MULTIPLIER))
    target_g = np.where(equality, lbg, np.where(lam_g > 0, ubg, lbg))
    fixed = np.abs(lam_x) > ACTIVE_MULTIPLIER
    step = np.zeros_like(x)
    step[fixed] = np.where(lam_x > 0, ubx, lbx)[fixed] - x[fixed]
    free = np.flatnonzero(~fixed)
    J = jacobian[active_g]
    # a tiny negative diagonal keeps the KKT matrix regular where the held constraints are dependent
    kkt = sparse.bmat([[hessian[free][:, free], J[:, free].T], [J[:, free], -1e-12 * sparse.eye(active_g.size)]],
                      format="csc")
    rhs = np.r_[(-stationarity - hessian @ step)[free], -(g[active_g] - target_g[active_g]) - J @ step]
    solution = sparse_linalg.spsolve(kkt, rhs)
    step[free] = solution[:free.size]
    new_lam_g = lam_g.copy()
    new_lam_g[active_g] += solution[free.size:]
    inequality = ~equality
    new_lam_g[inequality & (target_g == ubg)] = np.maximum(new_lam_g[inequality & (target_g == ubg)], 0.0)
    new_lam_g[inequality & (target_g == lbg)] = np.minimum(new_lam_g[inequality & (target_g == lbg)], 0.0)
    new_lam_x = lam_x.copy()
    new_lam_x[fixed] -= (stationarity + hessian @ step + jacobian.T @ (new_lam_g - lam_g))[fixed]
    return {"x": np.clip(x + step, lbx, ubx), "lam_g": new_lam_g, "lam_x": new_lam_x}


def main(kind: str) -> None:
    params = Parameters()
    opt = optimizer(kind, "radau", 20)
    _, start = opt.solve(initial_condition(TakeoffProcedure(), params), params, check=False)
    warm = opt.warm_solver
    exact = ca.nlpsol("exact", "ipopt", opt._nlp, {**opt._warm_options, "ipopt.tol": 1e-10})
    for name, (changes, procedure) in NEIGHBOURS.items():
        neighbour = params.with_values(**changes)
        arguments = opt.nlp_inputs(initial_condition(TakeoffProcedure(**procedure), neighbour), neighbour,
                                   with_guess=False)
        target = np.asarray(exact(x0=start["x"], lam_x0=start["lam_x"], lam_g0=start["lam_g"], **arguments)["x"])
        started = time.perf_counter()
        predicted = predict(opt, start, arguments)
        predictor_ms = (time.perf_counter() - started) * 1e3
        counts = []
        for point in (start, predicted):
            warm(x0=point["x"], lam_x0=point["lam_x"], lam_g0=point["lam_g"], **arguments)
            counts.append(warm.stats()["iter_count"])
        distance = [np.max(np.abs(np.asarray(point["x"]).ravel() - target.ravel())) for point in (start, predicted)]
        print(f"{kind} {name}: start {distance[0]:.2f} from the solution (scaled), predicted {distance[1]:.2f} "
              f"({predictor_ms:.0f} ms); IPOPT {counts[0]} iterations from the old solution, {counts[1]} from the "
              f"prediction")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "cto")
