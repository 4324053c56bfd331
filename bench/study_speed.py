"""Wall time of `tiltrotor study all` with 1 and 2 local jobs: solves, time per solve, parallel speed-up.

Run: .venv/bin/python bench/study_speed.py   (part of `make bench`)
Target (issue 4): all studies under 60 s on this 2-core machine.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 60.0


def run(jobs: int) -> dict:
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "study", "all", "--jobs", str(jobs),
                               "--out", out], capture_output=True, text=True)
        wall = time.perf_counter() - started
        records = [json.loads(p.read_text()) for p in Path(out, "cases").glob("*.json")]
    solves = [r[p] for r in records for p in ("cto", "rto")]
    optimal = sum(1 for s in solves if s["status"] == "optimal")
    solve_time = sum(s.get("total_time_s") or 0.0 for s in solves)
    return {"jobs": jobs, "wall_s": wall, "exit_code": done.returncode, "solves": len(solves), "optimal": optimal,
            "wall_per_solve_s": wall / max(len(solves), 1), "mean_solve_s": solve_time / max(len(solves), 1)}


def main() -> dict:
    figures = {f"jobs_{j}": run(j) for j in (1, 2)}
    figures["speedup_1_to_2"] = figures["jobs_1"]["wall_s"] / figures["jobs_2"]["wall_s"]
    figures["meets_target"] = figures["jobs_2"]["wall_s"] < TARGET_S
    for j in (1, 2):
        f = figures[f"jobs_{j}"]
        print(f"study all --jobs {j}: {f['wall_s']:.1f} s wall, {f['optimal']}/{f['solves']} solves optimal, "
              f"{f['wall_per_solve_s']:.2f} s wall per solve, {f['mean_solve_s']:.2f} s mean per solve "
              f"(multi-start)", flush=True)
    print(f"speed-up 1 -> 2 jobs: {figures['speedup_1_to_2']:.2f}x; target under {TARGET_S:.0f} s with 2 jobs: "
          f"{'met' if figures['meets_target'] else 'not met'}", flush=True)
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
