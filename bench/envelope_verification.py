"""Issue 24: every answer verified across the envelope.

Run: .venv/bin/python bench/envelope_verification.py [--weights 10000 10500 ...] [--jobs 2] [--out FILE]
     .venv/bin/python bench/envelope_verification.py --resolve-unsettled EARLIER.json --out FILE
     (the second: only the cases of an earlier sweep that were unverified or failed, solved again)
     (part of `make bench`; the full grid is 13 weights x 2 governors x 3 lift-off speeds x 4 failure heights x
     3 winds = 936 cases of CTO and RTO, about an hour on two cores)

Each case is solved as `tiltrotor solve` does (every start, the shortest optimum that passes the verification,
re-flown with CVODES: optimal/verification.py) and counted as verified (status optimal), unverified (IPOPT's
optimum does not re-fly), infeasible, or failed (no convergence), or as no case at all when the procedure
has no trim at that point (reported apart).  Target: every case verified or honestly infeasible, none
"optimal" with a re-simulation error over 2 ft.  Prints a table for docs/results.md and writes every case to
--out (JSON).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from doc_tables import envelope_table  # the table docs/results.md shows
from provenance import commit_of_the_tree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

WEIGHTS_LB = tuple(float(w) for w in range(10000, 16001, 500))
GOVERNORS = ("off", "on")
LIFTOFF_SPEEDS_KN = (30.0, 40.0, 50.0)
FAILURE_HEIGHTS_FT = (0.0, 10.0, 20.0, 35.0)
WINDS_KN = (-10.0, 0.0, 20.0)
ERROR_TARGET_FT = 2.0


def solve_one(case: dict) -> dict:
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.trim import TrimError
    from tiltrotor_advisor.optimal.case import solve_case
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

    procedure = TakeoffProcedure(liftoff_speed_kn=case["liftoff_speed_kn"],
                                 failure_height_ft=case["failure_height_ft"])
    params = Parameters().with_values(weight_lb=case["weight_lb"], wind_kn=case["wind_kn"])
    row = dict(case)
    for problem in ("cto", "rto"):
        started = time.perf_counter()
        try:
            result = solve_case(problem, procedure, params, governor=case["governor"])
        except TrimError as error:
            row[problem] = {"status": "no trim", "reason": str(error)}
            continue
        verification = result.verification or {}
        row[problem] = {"status": result.status, "runway_ft": result.runway_ft,
                        "unconverged_runway_ft": result.unconverged_runway_ft,
                        "max_resimulation_error_ft": result.max_resimulation_error_ft,
                        "reasons": verification.get("reasons", []), "mesh_nodes": result.inputs["mesh_nodes"],
                        "seconds": time.perf_counter() - started}
    return row


UNSETTLED = ("unverified", "failed")
CASE_KEYS = ("weight_lb", "governor", "liftoff_speed_kn", "failure_height_ft", "wind_kn")  # what names a case


def summarise(rows: list, wall_s: float) -> dict:
    """Counts per problem, the worst verified error, how many were verified on a refined mesh, the target."""
    summary = {"cases": len(rows), "wall_time_s": wall_s, "problems": {}}
    for problem in ("cto", "rto"):
        counts = Counter(row[problem]["status"] for row in rows)
        errors = [row[problem]["max_resimulation_error_ft"] for row in rows if row[problem]["status"] == "optimal"]
        worst = float(np.max(errors)) if errors else None
        refined = sum(row[problem].get("mesh_nodes", 21) != 21 for row in rows if row[problem]["status"] == "optimal")
        summary["problems"][problem] = {"counts": dict(counts), "worst_verified_error_ft": worst,
                                        "verified_over_target": sum(e > ERROR_TARGET_FT for e in errors),
                                        "verified_on_the_refined_mesh": refined}
    summary["target_met"] = all(p["counts"].get("unverified", 0) == 0 and p["counts"].get("failed", 0) == 0
                                and p["verified_over_target"] == 0 for p in summary["problems"].values())
    return summary


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", type=float, nargs="*", default=WEIGHTS_LB)
    parser.add_argument("--governors", nargs="*", default=GOVERNORS)
    parser.add_argument("--liftoff-speeds", type=float, nargs="*", default=LIFTOFF_SPEEDS_KN)
    parser.add_argument("--heights", type=float, nargs="*", default=FAILURE_HEIGHTS_FT)
    parser.add_argument("--winds", type=float, nargs="*", default=WINDS_KN)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "envelope_verification.json")
    parser.add_argument("--resolve-unsettled", type=Path, metavar="JSON",
                        help="instead of a sweep: solve again, with the code of today, the cases of this earlier "
                             "sweep whose CTO or RTO was unverified or failed, keep every other row as it is, "
                             "and write the whole sweep (its summary's solved_again lists every such pass)")
    args = parser.parse_args(argv)
    earlier = None
    if args.resolve_unsettled:
        earlier = json.loads(args.resolve_unsettled.read_text())
        cases = [{key: row[key] for key in CASE_KEYS}
                 for row in earlier["rows"] if row["cto"]["status"] in UNSETTLED or row["rto"]["status"] in UNSETTLED]
    else:
        cases = [dict(weight_lb=w, governor=g, liftoff_speed_kn=v, failure_height_ft=h, wind_kn=wind)
                 for w, g, v, h, wind in itertools.product(args.weights, args.governors, args.liftoff_speeds,
                                                           args.heights, args.winds)]
    started = time.perf_counter()
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(solve_one, cases))
    wall = time.perf_counter() - started
    if earlier is not None:
        again = {tuple(case[k] for k in CASE_KEYS): row for case, row in zip(cases, rows)}
        rows = [again.get(tuple(row[k] for k in CASE_KEYS), row) for row in earlier["rows"]]
        print(f"{len(cases)} unsettled cases of {args.resolve_unsettled} solved again in {wall / 60:.1f} min")
        wall = earlier["summary"]["wall_time_s"] + wall
    summary = summarise(rows, wall)
    if earlier is not None:
        history = earlier["summary"].get("solved_again", [])  # every earlier pass too, oldest first
        history = [history] if isinstance(history, dict) else history
        summary["solved_again"] = history + [{
            "cases": cases, "at_commit": commit_of_the_tree(),
            "before": {p: earlier["summary"]["problems"][p]["counts"] for p in ("cto", "rto")}}]
    print(f"{len(rows)} cases in {wall / 60:.1f} min, {args.jobs} processes")
    print("\n".join(envelope_table(summary)))
    refined = {problem: summary["problems"][problem]["verified_on_the_refined_mesh"] for problem in ("cto", "rto")}
    print(f"verified on the refined mesh (optimal/case.py): CTO {refined['cto']}, RTO {refined['rto']}")
    met = summary["target_met"]
    print(f"target (every case verified or infeasible, none optimal over {ERROR_TARGET_FT} ft): "
          f"{'met' if met else 'NOT met'}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1, default=str))
    return summary


if __name__ == "__main__":
    main()
