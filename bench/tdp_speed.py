"""Wall time of `tiltrotor tdp` (fresh process) and of the TDP curve in a process that has solved before.

Run: .venv/bin/python bench/tdp_speed.py   (part of `make bench`)
Target (issue 4): the TDP curve (at least 20 failure points, CTO and RTO) under 5 s.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

TARGET_S = 5.0


def _command(jobs: int) -> tuple[float, dict]:
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "tdp", "--runway-available", "1000",
                           "--jobs", str(jobs), "--json"], capture_output=True, text=True, check=True)
    return time.perf_counter() - started, json.loads(done.stdout)


def main() -> dict:
    command_wall, result = _command(2)  # the command's default on this 2-core machine
    command_wall_1, result_1 = _command(1)
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.optimal.decision import DecisionAnalysis
    # the same neighbour (14,000 -> 14,100 lb) both ways: one DecisionAnalysis each, its chains warmed at 14,000 lb
    with DecisionAnalysis(jobs=1) as analysis:
        analysis.decision(Parameters())
        again_1 = analysis.decision(Parameters().with_values(weight_lb=14100.0), 1000.0)
    with DecisionAnalysis(jobs=2) as analysis:
        analysis.decision(Parameters())
        again = analysis.decision(Parameters().with_values(weight_lb=14100.0), 1000.0)
    figures = {"command_wall_s": command_wall, "command_wall_s_jobs_1": command_wall_1,
               "points": len(result["curve"]), "solves": result["solves"],
               "curve_s_in_fresh_process": result["wall_time_s"],
               "curve_s_in_fresh_process_jobs_1": result_1["wall_time_s"],
               "curve_s_warm_process": again["wall_time_s"], "curve_s_warm_process_jobs_1": again_1["wall_time_s"],
               "solves_warm_process": again["solves"],
               "per_solve_s_warm_process_jobs_1": again_1["wall_time_s"] / max(again_1["solves"], 1),
               "not_possible": sum(1 for e in again["curve"] for p in ("cto", "rto") if e[f"{p}_status"] != "optimal"),
               "meets_target_fresh_process": result["wall_time_s"] < TARGET_S,
               "meets_target_warm_process": again["wall_time_s"] < TARGET_S}
    print(f"tiltrotor tdp (--jobs 2): {command_wall:.1f} s wall (curve {result['wall_time_s']:.1f} s), "
          f"{figures['points']} failure points, {figures['solves']} solves; --jobs 1: {command_wall_1:.1f} s "
          f"(curve {result_1['wall_time_s']:.1f} s); again in the same process: {again['wall_time_s']:.1f} s with 2 "
          f"jobs, {again_1['wall_time_s']:.1f} s with 1 (14,100 lb after 14,000; "
          f"{figures['per_solve_s_warm_process_jobs_1']:.2f} s per solve); target {TARGET_S:.0f} s for the curve: "
          f"{'met' if figures['meets_target_fresh_process'] else 'not met'} in a fresh process, "
          f"{'met' if figures['meets_target_warm_process'] else 'not met'} in a warm one", flush=True)
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
