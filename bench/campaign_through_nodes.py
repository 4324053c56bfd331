"""Issue 23: the first 20 failure runs of the campaign (seed 0) flown again through the real nodes in lockstep
(`tiltrotor demo --lockstep` with each run's actual aircraft and failure), against the campaign's in-process
closed loop: the same actions and runways, since both run advisory/lockstep.py and failure_response.py.

Run: .venv/bin/python bench/campaign_through_nodes.py [--runs N]   (part of `make bench`; about 20 s a run)
Target: no disagreement (actions equal, runways within 0.05 ft).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path


def main(runs: int = 20) -> dict:
    from tiltrotor_advisor.advisory.plan import compute_plan
    from tiltrotor_advisor.campaign.campaign import draw_runs
    from tiltrotor_advisor.campaign.through_nodes import disagreements, in_process, through_nodes
    from tiltrotor_advisor.model.parameters import Parameters
    plan = compute_plan(Parameters().with_values(weight_lb=14000.0))
    chosen = [run for run in draw_runs(4 * runs, seed=0) if run.failure_time_s is not None][:runs]
    rows, started = [], time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        for run in chosen:
            alone = in_process(run, plan)
            nodes = through_nodes(run, Path(folder) / run.key)
            problems = disagreements(nodes, alone)
            rows.append({"key": run.key, "nodes": nodes, "in_process": alone, "disagreements": problems})
            print(f"{run.key}: {run.weight_lb:.0f} lb, {run.acceleration_g:.3f} g, failure at "
                  f"{run.failure_time_s:.2f} s: {nodes['advised_action']} / flown {nodes.get('flown_action')}, used "
                  f"{nodes['runway_used_ft']:.2f} ft (in-process {alone['runway_used_ft']:.2f}): "
                  + ("; ".join(problems) if problems else "the same"), flush=True)
    agree = sum(1 for row in rows if not row["disagreements"])
    print(f"{agree} of {len(rows)} runs the same through the nodes as in-process "
          f"({time.perf_counter() - started:.0f} s)")
    return {"runs": len(rows), "agree": agree, "rows": rows, "met": agree == len(rows)}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, metavar="N")
    sys.exit(0 if main(parser.parse_args().runs)["met"] else 1)
