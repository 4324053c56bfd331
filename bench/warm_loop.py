"""Warm re-solves in a loop, for profiling one warm IPOPT iteration (not part of `make bench`).

Run: .venv/bin/python bench/warm_loop.py {cto,rto} [N]   (N re-solves, +10 lb each, from the nominal solution)
     perf record -g .venv/bin/python bench/warm_loop.py cto 200 && perf report --no-children --sort dso
Prints the time per re-solve and per IPOPT iteration, and the user time.
"""

from __future__ import annotations

import resource
import sys
import time

from tiltrotor_advisor.optimal_takeoff import optimizer
from tiltrotor_advisor.parameters import Parameters
from tiltrotor_advisor.takeoff import TakeoffProcedure, initial_condition


def main(kind: str, count: int) -> None:
    params = Parameters()
    opt = optimizer(kind, "radau", 20)
    _, start = opt.solve(initial_condition(TakeoffProcedure(), params), params, check=False)
    heavier = [params.with_values(weight_lb=params.weight_lb + 10.0 * i) for i in range(1, count + 1)]
    inputs = [opt.nlp_inputs(initial_condition(TakeoffProcedure(), q), q, with_guess=False) for q in heavier]
    solver = opt.warm_solver
    before, started, iterations = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter(), 0
    for nlp_inputs in inputs:
        solver(x0=start["x"], lam_x0=start["lam_x"], lam_g0=start["lam_g"], **nlp_inputs)
        iterations += solver.stats()["iter_count"]
    elapsed, after = time.perf_counter() - started, resource.getrusage(resource.RUSAGE_SELF)
    print(f"{kind}: {count} warm re-solves, {elapsed / count * 1e3:.1f} ms each, {iterations / count:.1f} "
          f"iterations each, {elapsed / iterations * 1e3:.2f} ms per iteration, user time "
          f"{(after.ru_utime - before.ru_utime) / count * 1e3:.1f} ms per re-solve")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "cto", int(sys.argv[2]) if len(sys.argv) > 2 else 40)
