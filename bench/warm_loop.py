"""Warm re-solves in a loop, for profiling one warm IPOPT iteration (not part of `make bench`).

Run: .venv/bin/python bench/warm_loop.py {cto,rto} [N] [--ipopt NAME=VALUE ...]
     (N re-solves, +10 lb each, from the nominal solution; --ipopt changes the warm solver's IPOPT options)
     perf record -g .venv/bin/python bench/warm_loop.py cto 200 && perf report --no-children --sort dso
Prints the time per re-solve and per IPOPT iteration, the user time and the largest runway change the options
make against the warm solver as it is (docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import resource
import time

import casadi as ca

from tiltrotor_advisor.optimal.optimizer import optimizer
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition


def _value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(kind: str, count: int, ipopt: dict) -> None:
    params = Parameters()
    opt = optimizer(kind, "radau", 20)
    _, start = opt.solve(initial_condition(TakeoffProcedure(), params), params, check=False)
    heavier = [params.with_values(weight_lb=params.weight_lb + 10.0 * i) for i in range(1, count + 1)]
    inputs = [opt.nlp_inputs(initial_condition(TakeoffProcedure(), q), q, with_guess=False) for q in heavier]
    reference = opt.warm_solver
    solver = reference if not ipopt else ca.nlpsol("warm_loop", "ipopt", opt._nlp, {
        **opt._warm_options, **{f"ipopt.{name}": value for name, value in ipopt.items()}})
    before, started, iterations, runways = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter(), 0, []
    for nlp_inputs in inputs:
        result = solver(x0=start["x"], lam_x0=start["lam_x"], lam_g0=start["lam_g"], **nlp_inputs)
        iterations += solver.stats()["iter_count"]
        runways.append(float(opt.report(result["x"], nlp_inputs["p"])[0]))
    elapsed, after = time.perf_counter() - started, resource.getrusage(resource.RUSAGE_SELF)
    change = 0.0
    if ipopt:
        references = [float(opt.report(reference(x0=start["x"], lam_x0=start["lam_x"], lam_g0=start["lam_g"], **a)["x"],
                                        a["p"])[0]) for a in inputs]
        change = max(abs(a - b) for a, b in zip(runways, references))
    print(f"{kind} {ipopt or ''}: {count} warm re-solves, {elapsed / count * 1e3:.1f} ms each, "
          f"{iterations / count:.1f} iterations each, {elapsed / iterations * 1e3:.2f} ms per iteration, user time "
          f"{(after.ru_utime - before.ru_utime) / count * 1e3:.1f} ms per re-solve, runway change {change:.1e} ft")


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("kind", nargs="?", default="cto", choices=("cto", "rto"))
    parser.add_argument("count", nargs="?", type=int, default=40)
    parser.add_argument("--ipopt", nargs="*", default=[], metavar="NAME=VALUE")
    args = parser.parse_args()
    main(args.kind, args.count, {name: _value(value) for name, value in (o.split("=", 1) for o in args.ipopt)})
