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


def main() -> dict:
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "tdp", "--runway-available", "1000",
                           "--json"], capture_output=True, text=True, check=True)
    command_wall = time.perf_counter() - started
    result = json.loads(done.stdout)
    from tiltrotor_advisor.decision_point import takeoff_decision
    from tiltrotor_advisor.parameters import Parameters
    takeoff_decision(Parameters())  # builds and warms everything once
    again = takeoff_decision(Parameters().with_values(weight_lb=14100.0), 1000.0)
    figures = {"command_wall_s": command_wall, "points": len(result["curve"]), "solves": result["solves"],
               "curve_s_in_fresh_process": result["wall_time_s"],
               "curve_s_warm_process": again["wall_time_s"], "solves_warm_process": again["solves"],
               "per_solve_s_warm_process": again["wall_time_s"] / max(again["solves"], 1),
               "not_possible": sum(1 for e in again["curve"] for p in ("cto", "rto") if e[f"{p}_status"] != "optimal"),
               "meets_target": again["wall_time_s"] < TARGET_S}
    print(f"tiltrotor tdp: {command_wall:.1f} s wall (curve {result['wall_time_s']:.1f} s), {figures['points']} "
          f"failure points, {figures['solves']} solves; again in the same process (14,100 lb): "
          f"{again['wall_time_s']:.1f} s, {figures['per_solve_s_warm_process']:.2f} s per solve; target "
          f"{TARGET_S:.0f} s: {'met' if figures['meets_target'] else 'not met'}", flush=True)
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
