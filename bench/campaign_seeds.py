"""Issue 23: the safety campaign on several seeds (one seed is not evidence): `tiltrotor campaign --runs 200
--seed S --jobs 2` for each seed, a table per seed in docs/campaign/seeds.md.

Run: .venv/bin/python bench/campaign_seeds.py [--seeds 1 2 3 4 5] [--runs 200] [--jobs 2]   (part of
`make bench`; about 10 minutes a seed on two cores)
Targets, on every seed: 0 runs where the advised action was unsafe while the other was safe; the advisory's
runway required for the advised action within 5 % of the oracle's at p95.  The campaign runs on simulated
time (advisory/lockstep.py): the same seed gives the same verdicts on an idle or a busy machine.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ERROR_P95_TARGET_PCT = 5.0


def _number(value, digits=2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def main(seeds=(1, 2, 3, 4, 5), runs: int = 200, jobs: int = 2) -> dict:
    rows = []
    for seed in seeds:
        out = ROOT / "out" / f"campaign_seed_{seed}_{runs}"
        command = [sys.executable, "-m", "tiltrotor_advisor.cli", "campaign", "--runs", str(runs), "--seed",
                   str(seed), "--jobs", str(jobs), "--out", str(out), "--json"]
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=ROOT).stdout.strip()  # the code the campaign's processes import now
        done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
        if not done.stdout.strip():
            raise RuntimeError(f"the campaign of seed {seed} failed:\n{done.stderr[-3000:]}")
        summary = json.loads(done.stdout)
        p95 = summary["runway_error_pct"]["p95"]
        row = {"seed": seed, "commit": commit, **summary, "unsafe_met": summary["unsafe_while_other_safe"] == 0,
               "error_met": p95 is not None and p95 <= ERROR_P95_TARGET_PCT}
        rows.append(row)
        print(f"seed {seed}: {summary['failure_runs']} failures, unsafe while the other safe "
              f"{summary['unsafe_while_other_safe']} {summary['unsafe_while_other_safe_runs']}, runway error p50 "
              f"{_number(summary['runway_error_pct']['p50'])} / p95 {_number(p95)} / max "
              f"{_number(summary['runway_error_pct']['max'])} %, {summary['wall_time_s'] / 60:.1f} min", flush=True)
    docs = ROOT / "docs" / "campaign"
    rows = _merged(docs / "seeds.json", rows, runs)
    lines = ["# The safety campaign on several seeds (issue 23)", "",
             f"`.venv/bin/python bench/campaign_seeds.py --seeds S... --runs {runs} --jobs "
             f"{jobs}` (each seed's row kept until that seed is flown again): for each seed `tiltrotor campaign --runs {runs} --seed S --jobs {jobs}` (docs/advisory.md, "
             "'The safety campaign'), on simulated time: CTO what-if answers used 0.04 s and RTO ones 0.1 s after "
             "their state, the re-plan 0.1 s after the failure, the failure response of failure_response.py.", "",
             "| seed | runs with a failure | a safe option existed | advised safe | unsafe while the other safe | "
             "neither safe | runway error p50 / p95 / max % | advised differs from the procedure | what-if age "
             "p50 / p99 ms | wall time min | commit |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        error, age = row["runway_error_pct"], row["whatif_age_ms"]
        lines.append(f"| {row['seed']} | {row['failure_runs']} | {row['safe_option_existed']} | {row['advised_safe']}"
                     f" | {row['unsafe_while_other_safe']} | {row['neither_safe']} | {_number(error['p50'])} / "
                     f"{_number(error['p95'])} / {_number(error['max'])} | {row['advised_differs_from_procedure']} |"
                     f" {_number(age['p50'], 0)} / {_number(age['p99'], 0)} | {row['wall_time_s'] / 60:.1f} |"
                     f" {row.get('commit', '-')} |")
    met = all(r["unsafe_met"] and r["error_met"] for r in rows)
    lines += ["", f"Targets on every seed (0 unsafe while the other safe; p95 <= {ERROR_P95_TARGET_PCT:g} %): "
              + ("met" if met else "NOT met: " + ", ".join(
                  f"seed {r['seed']}" for r in rows if not (r["unsafe_met"] and r["error_met"]))) + "."]
    unsafe = [(r["seed"], r["unsafe_while_other_safe_runs"]) for r in rows if r["unsafe_while_other_safe_runs"]]
    if unsafe:
        lines.append("Unsafe runs: " + "; ".join(f"seed {s}: {', '.join(keys)}" for s, keys in unsafe) + ".")
    docs.mkdir(parents=True, exist_ok=True)
    (docs / "seeds.md").write_text("\n".join(lines) + "\n")
    (docs / "seeds.json").write_text(json.dumps(rows, indent=1) + "\n")
    print(f"wrote {docs / 'seeds.md'}")
    return {"rows": rows, "met": met}


def _merged(path: Path, rows: list, runs: int) -> list:
    """The rows of the seeds flown now, beside the rows kept in ``path`` for other seeds of as many runs."""
    kept = json.loads(path.read_text()) if path.exists() else []
    flown = {row["seed"] for row in rows}
    kept = [row for row in kept if row["seed"] not in flown and row.get("runs") == runs]
    return sorted(kept + rows, key=lambda row: row["seed"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=2)
    arguments = parser.parse_args()
    sys.exit(0 if main(arguments.seeds, arguments.runs, arguments.jobs)["met"] else 1)
