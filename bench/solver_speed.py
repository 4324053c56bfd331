"""Solver speed: cold (build + first solve, fresh process), warm re-solve, iterations; SLSQP baseline.

Run: .venv/bin/python bench/solver_speed.py   (part of `make bench`; prints figures, returns them as JSON)
Targets (issue 3): cold under 0.5 s, warm under 50 ms, at least 20 times faster than the paper's method
(the 21-node forward-difference scheme with finite-difference Jacobians, here SciPy's SLSQP).
Cold runs use the compiled per-point functions from the cache (compiled.py); the one-off compile and a
run without compiling are measured too.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

COLD = """
import json, time
started = time.perf_counter()
from tiltrotor_advisor.optimal.optimizer import optimizer
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
imported = time.perf_counter()
p = Parameters(); ic = initial_condition(TakeoffProcedure(), p)
ready = time.perf_counter()
opt = optimizer({kind!r}, {transcription!r}, 20)
solution, _ = opt.solve(ic, p, check=False)
done = time.perf_counter()
print(json.dumps({{"import_s": imported - started, "initial_condition_s": ready - imported,
                  "build_s": opt.build_time_s, "solve_s": solution.solve_time_s, "cold_s": done - ready,
                  "iterations": solution.iterations, "status": solution.status, "runway_ft": solution.runway_ft}}))
"""


def _fresh_process(kind: str, transcription: str, environment: dict | None = None) -> dict:
    out = subprocess.run([sys.executable, "-c", COLD.format(kind=kind, transcription=transcription)],
                         capture_output=True, text=True, check=True, env={**os.environ, **(environment or {})})
    return json.loads(out.stdout.strip().splitlines()[-1])


def first_compile() -> dict:
    """A fresh process with an empty cache: generating and compiling the trim and pilot-delay functions (in
    the initial condition) and the per-point ODE functions (in the build) (compiled.py)."""
    with tempfile.TemporaryDirectory() as cache:
        run = _fresh_process("cto", "radau", {"TILTROTOR_CACHE_DIR": cache})
    return {"build_with_compile_s": run["build_s"], "initial_condition_with_compile_s": run["initial_condition_s"],
            "note": "once per machine and model version (one ODE kind)"}


def cold(kind: str, transcription: str, repeats: int = 3, environment: dict | None = None) -> dict:
    runs = [_fresh_process(kind, transcription, environment) for _ in range(repeats)]
    return {"median_cold_s": statistics.median(r["cold_s"] for r in runs),
            "median_build_s": statistics.median(r["build_s"] for r in runs),
            "median_first_solve_s": statistics.median(r["solve_s"] for r in runs),
            "import_s": statistics.median(r["import_s"] for r in runs),
            "initial_condition_s": statistics.median(r["initial_condition_s"] for r in runs),
            "median_cold_with_initial_condition_s": statistics.median(r["initial_condition_s"] + r["cold_s"]
                                                                      for r in runs),
            "iterations": runs[0]["iterations"], "status": runs[0]["status"], "runway_ft": runs[0]["runway_ft"]}


WARM_CASES = {"weight +100 lb": ({"weight_lb": 14100.0}, {}), "weight +500 lb": ({"weight_lb": 14500.0}, {}),
              "failure 1 ft higher": ({}, {"failure_height_ft": 11.0})}


def warm(kind: str, transcription: str, repeats: int = 5) -> dict:
    """Re-solves from the nominal primal-dual solution: neighbours of a sweep and an on-line re-plan."""
    from tiltrotor_advisor.optimal.optimizer import optimizer
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
    p = Parameters()
    opt = optimizer(kind, transcription, 20)
    nominal, start = opt.solve(initial_condition(TakeoffProcedure(), p), p, check=False)
    figures = {}
    for name, (changes, procedure) in WARM_CASES.items():
        neighbour = p.with_values(**changes)
        ic = initial_condition(TakeoffProcedure(**procedure), neighbour)
        runs = [opt.solve(ic, neighbour, warm=start, check=False)[0] for _ in range(repeats)]
        figures[name] = {"median_s": statistics.median(r.solve_time_s for r in runs),
                         "iterations": runs[0].iterations, "status": runs[0].status, "runway_ft": runs[0].runway_ft}
    first = figures["weight +100 lb"]
    return {"median_warm_s": first["median_s"], "warm_iterations": first["iterations"],
            "warm_case": "14,100 lb from the 14,000 lb solution", "warm_status": first["status"],
            "warm_cases": figures}


def slsqp_baseline(kind: str) -> dict:
    """The paper's method: 21-node forward differences, finite-difference Jacobians, an SQP solver."""
    from scipy.optimize import minimize

    from tiltrotor_advisor.optimal.optimizer import optimizer
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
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
            "slsqp_iterations": int(result.nit), "slsqp_runway_ft": float(objective),
            "slsqp_max_equality_violation": violation,
            "ipopt_paper_s": ipopt.solve_time_s, "ipopt_paper_runway_ft": ipopt.runway_ft,
            "ipopt_iterations": ipopt.iterations, "speed_ratio": elapsed / ipopt.solve_time_s}


TARGETS = {"cold_s": 0.5, "warm_s": 0.05, "baseline_ratio": 20.0}


def main() -> dict:
    figures = {"first_compile": first_compile()}
    print(f"first run with compiling (empty cache): trim and pilot delay "
          f"{figures['first_compile']['initial_condition_with_compile_s']:.1f} s, ODE "
          f"{figures['first_compile']['build_with_compile_s']:.1f} s", flush=True)
    vm = cold("cto", "radau", repeats=1, environment={"TILTROTOR_COMPILE": "0"})
    figures["cto_radau_virtual_machine"] = vm
    print(f"cto_radau without compiling (CasADi virtual machine): cold {vm['median_cold_s']:.2f} s "
          f"(build {vm['median_build_s']:.2f} s)", flush=True)
    for kind in ("cto", "rto"):
        for transcription in ("radau", "paper"):
            key = f"{kind}_{transcription}"
            entry = figures[key] = {**cold(kind, transcription), **warm(kind, transcription)}
            entry["meets_cold_target"] = entry["median_cold_s"] < TARGETS["cold_s"]
            entry["meets_warm_target"] = entry["median_warm_s"] < TARGETS["warm_s"]
            others = ", ".join(f"{name} {c['median_s'] * 1000:.0f} ms / {c['iterations']} it"
                               for name, c in entry["warm_cases"].items())
            print(f"{key}: cold {entry['median_cold_s']:.3f} s (build {entry['median_build_s']:.3f} s; with the "
                  f"initial condition {entry['median_cold_with_initial_condition_s']:.3f} s, after "
                  f"{entry['import_s']:.2f} s of imports), "
                  f"{entry['iterations']} iterations; warm {others}; runway {entry['runway_ft']:.1f} ft", flush=True)
        base = slsqp_baseline(kind)
        base["meets_ratio_target"] = base["speed_ratio"] >= TARGETS["baseline_ratio"]
        figures[f"{kind}_baseline"] = base
        print(f"{kind} baseline SLSQP + finite differences (21 nodes): {base['slsqp_s']:.1f} s, "
              f"{base['slsqp_iterations']} iterations, success {base['slsqp_success']}, runway "
              f"{base['slsqp_runway_ft']:.1f} ft; IPOPT exact derivatives same scheme {base['ipopt_paper_s']:.3f} s "
              f"({base['ipopt_paper_runway_ft']:.1f} ft): ratio {base['speed_ratio']:.0f}x", flush=True)
    figures["targets"] = TARGETS
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2, default=str))
