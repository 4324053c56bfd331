"""Solver speed: cold (build + first solve, fresh process), warm re-solve, iterations; SLSQP baseline.

Run: .venv/bin/python bench/solver_speed.py   (part of `make bench`; prints figures, returns them as JSON)
Targets (issue 3): cold under 0.5 s, warm under 50 ms, at least 20 times faster than the paper's method
(the 21-node forward-difference scheme with finite-difference Jacobians, here SciPy's SLSQP).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time

import numpy as np

COLD = """
import json, time
started = time.perf_counter()
from tiltrotor_advisor.optimal_takeoff import optimizer
from tiltrotor_advisor.parameters import Parameters
from tiltrotor_advisor.takeoff import TakeoffProcedure, initial_condition
p = Parameters(); ic = initial_condition(TakeoffProcedure(), p)
ready = time.perf_counter()
opt = optimizer({kind!r}, {transcription!r}, 20)
solution, _ = opt.solve(ic, p, check=False)
done = time.perf_counter()
print(json.dumps({{"model_s": ready - started, "build_s": opt.build_time_s, "solve_s": solution.solve_time_s,
                  "cold_s": done - ready, "iterations": solution.iterations, "status": solution.status,
                  "runway_ft": solution.runway_ft}}))
"""


def cold(kind: str, transcription: str, repeats: int = 3) -> dict:
    runs = []
    for _ in range(repeats):
        out = subprocess.run([sys.executable, "-c", COLD.format(kind=kind, transcription=transcription)],
                             capture_output=True, text=True, check=True).stdout
        runs.append(json.loads(out.strip().splitlines()[-1]))
    return {"median_cold_s": statistics.median(r["cold_s"] for r in runs),
            "median_build_s": statistics.median(r["build_s"] for r in runs),
            "median_first_solve_s": statistics.median(r["solve_s"] for r in runs),
            "model_and_initial_condition_s": statistics.median(r["model_s"] for r in runs),
            "iterations": runs[0]["iterations"], "status": runs[0]["status"], "runway_ft": runs[0]["runway_ft"]}


def warm(kind: str, transcription: str, repeats: int = 5) -> dict:
    from tiltrotor_advisor.optimal_takeoff import optimizer
    from tiltrotor_advisor.parameters import Parameters
    from tiltrotor_advisor.takeoff import TakeoffProcedure, initial_condition
    p = Parameters()
    opt = optimizer(kind, transcription, 20)
    nominal, start = opt.solve(initial_condition(TakeoffProcedure(), p), p, check=False)
    neighbour = p.with_values(weight_lb=14100.0)
    ic = initial_condition(TakeoffProcedure(), neighbour)
    times, iterations = [], []
    for _ in range(repeats):
        solution, _ = opt.solve(ic, neighbour, warm=start, check=False)
        times.append(solution.solve_time_s)
        iterations.append(solution.iterations)
    return {"median_warm_s": statistics.median(times), "warm_iterations": iterations[0],
            "warm_case": "14,100 lb from the 14,000 lb solution", "warm_status": solution.status}


def slsqp_baseline(kind: str) -> dict:
    """The paper's method: 21-node forward differences, finite-difference Jacobians, an SQP solver."""
    from scipy.optimize import minimize

    from tiltrotor_advisor.optimal_takeoff import optimizer
    from tiltrotor_advisor.parameters import Parameters
    from tiltrotor_advisor.takeoff import TakeoffProcedure, initial_condition
    p = Parameters()
    opt = optimizer(kind, "paper", 20)
    ic = initial_condition(TakeoffProcedure(), p)
    inputs = opt.nlp_inputs(ic, p)
    f_and_g = opt.nlp_function
    param = inputs["p"]
    lbg, ubg = inputs["lbg"], inputs["ubg"]
    equal = lbg == ubg
    lower, upper = np.isfinite(lbg) & ~equal, np.isfinite(ubg) & ~equal

    def g(x):
        return np.array(f_and_g(x, param)[1]).ravel()

    constraints = [{"type": "eq", "fun": lambda x: g(x)[equal] - lbg[equal]},
                   {"type": "ineq", "fun": lambda x: np.r_[g(x)[lower] - lbg[lower], ubg[upper] - g(x)[upper]]}]
    bounds = [(lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None)
              for lo, hi in zip(inputs["lbx"], inputs["ubx"])]
    started = time.perf_counter()
    result = minimize(lambda x: float(f_and_g(x, param)[0]), inputs["x0"], method="SLSQP", bounds=bounds,
                      constraints=constraints, options={"maxiter": 1000, "ftol": 1e-10})
    elapsed = time.perf_counter() - started
    ipopt, _ = opt.solve(ic, p, check=False)
    objective, *_ = opt.report(result.x, param)
    violation = float(np.max(np.r_[np.abs(g(result.x)[equal] - lbg[equal]), 0.0]))
    return {"slsqp_s": elapsed, "slsqp_success": bool(result.success), "slsqp_message": result.message,
            "slsqp_iterations": int(result.nit), "slsqp_runway_ft": float(np.ravel(objective)[0]),
            "slsqp_max_equality_violation": violation,
            "ipopt_paper_s": ipopt.solve_time_s, "ipopt_paper_runway_ft": ipopt.runway_ft,
            "ipopt_iterations": ipopt.iterations, "speed_ratio": elapsed / ipopt.solve_time_s}


def main() -> dict:
    figures = {}
    for kind in ("cto", "rto"):
        for transcription in ("radau", "paper"):
            key = f"{kind}_{transcription}"
            figures[key] = {**cold(kind, transcription), **warm(kind, transcription)}
            print(f"{key}: cold {figures[key]['median_cold_s']:.2f} s (build {figures[key]['median_build_s']:.2f} s), "
                  f"{figures[key]['iterations']} iterations; warm {figures[key]['median_warm_s'] * 1000:.0f} ms, "
                  f"{figures[key]['warm_iterations']} iterations; runway {figures[key]['runway_ft']:.1f} ft",
                  flush=True)
        base = slsqp_baseline(kind)
        figures[f"{kind}_baseline"] = base
        print(f"{kind} baseline SLSQP + finite differences (21 nodes): {base['slsqp_s']:.1f} s, "
              f"{base['slsqp_iterations']} iterations, success {base['slsqp_success']}, runway "
              f"{base['slsqp_runway_ft']:.1f} ft; IPOPT exact derivatives same scheme {base['ipopt_paper_s']:.2f} s "
              f"({base['ipopt_paper_runway_ft']:.1f} ft): ratio {base['speed_ratio']:.1f}x", flush=True)
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2, default=str))
