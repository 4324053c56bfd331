"""`make bench`: every benchmark of the project, figures printed and written to bench/results.json.

Run: .venv/bin/python bench/run_all.py [--only NAME ...]
     (from bench/; ``--only`` runs those benchmarks and merges their figures into bench/results.json, keeping
     the others'; each benchmark's figures carry the date and commit they were measured at)
"""

import argparse
import json
import platform
import time
from pathlib import Path

import solver_speed
import study_speed
import tdp_speed
import ros_latency
import advisor_core_speed
import whatif_speed
import campaign_safety
import liftoff_envelope
import campaign_through_nodes
import campaign_seeds
import real_time_load
import replan_under_load
import charts_speed
import envelope_verification
import envelope_edge
from provenance import commit_of_the_tree

BENCHMARKS = {  # in the order they run
    "solver_speed": solver_speed.main, "study_speed": study_speed.main, "tdp_speed": tdp_speed.main,
    "advisor_core_speed": advisor_core_speed.main, "ros_latency": ros_latency.main,
    "whatif_speed": whatif_speed.main, "campaign_safety": campaign_safety.main,
    "liftoff_envelope": liftoff_envelope.main, "campaign_through_nodes": campaign_through_nodes.main,
    "campaign_seeds": campaign_seeds.main, "real_time_load": real_time_load.main,
    "replan_under_load": replan_under_load.main, "charts_speed": charts_speed.main,
    "envelope_verification": lambda: envelope_verification.main([]), "envelope_edge": envelope_edge.main,
}
RESULTS = Path(__file__).with_name("results.json")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=BENCHMARKS, metavar="NAME",
                        help=f"these benchmarks only (of {', '.join(BENCHMARKS)})")
    args = parser.parse_args(argv)
    names = args.only or list(BENCHMARKS)
    commit = commit_of_the_tree()  # before anything is written
    results = json.loads(RESULTS.read_text()) if args.only and RESULTS.exists() else {}
    measured = results.setdefault("measured", {})
    for name in BENCHMARKS:  # figures of a whole run before each benchmark carried its own date
        if name in results and name not in measured and "date" in results.get("machine", {}):
            measured[name] = {"date": results["machine"]["date"], "commit": "unknown"}
    results["machine"] = {"python": platform.python_version(), "processor": platform.processor()}
    for name in names:
        started = time.strftime("%Y-%m-%d %H:%M")
        results[name] = BENCHMARKS[name]()
        measured[name] = {"date": started, "commit": commit}
    RESULTS.write_text(json.dumps(results, indent=2, default=str))
    print(f"wrote bench/results.json ({', '.join(names)})")


if __name__ == "__main__":  # the benchmarks start processes by spawning, which imports this module again
    main()
