"""Issue 23's honest timing: the real nodes in real time (`tiltrotor demo`, real-time factor 1, failure at
30 ft), idle and beside two CPU-bound processes at normal priority.

Run: .venv/bin/python bench/real_time_load.py [--runs N]   (part of `make bench`; about 40 s a run)
For each condition it reports, from the bag: advisories by status and why (STALE says whether no state came
or the advisor was behind), states never answered, what-if answer age p50 / p99 by phase (ground roll,
climb) among the advisories that used one, the re-plan latency and source (a FALLBACK for lateness is a
deadline miss), and the advisory latency.
Targets beside two CPU-bound processes: no genuine state refused; the re-plan within the 1 s pilot delay;
what-if age p99 at most 500 ms; no what-if figure shown older than its validity (advice.WHATIF_MAX_AGE_S).
The re-plan over 50 failures: bench/replan_under_load.py.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

AGE_P99_TARGET_MS, REPLAN_TARGET_MS = 500.0, 1000.0
FAILURE_HEIGHT_FT = 30.0


def one_run(folder: Path) -> dict:
    from tiltrotor_advisor.advisory.advice import WHATIF_MAX_AGE_S
    from tiltrotor_advisor.launch import run_demo
    from tiltrotor_advisor.recording.bag_analysis import analyze
    from tiltrotor_advisor.recording.bag_reader import read_bag
    run = run_demo(FAILURE_HEIGHT_FT, bag_folder=folder / "bags", log_folder=folder / "logs", progress=lambda _: None)
    recording = read_bag(run["bag"])
    result = analyze(recording)
    advisories, codes, states = recording.advisories, recording.codes, recording.states
    statuses = Counter(codes.statuses[int(s)] for s in advisories["status"])
    details = Counter(str(d).split(":")[0].split(" (")[0][:60] for s, d in zip(advisories["status"],
                                                                            advisories["status_detail"])
                      if codes.statuses[int(s)] != "OK" and d)
    answered = set(np.round(advisories["state_time_s"], 6))
    unanswered = sum(1 for t in np.round(states["time_s"], 6) if t not in answered)
    ok = (advisories["status"] == codes.value(codes.statuses, "OK")) & ~advisories["engine_failed"].astype(bool)
    whatif = codes.value(codes.runway_sources, "WHATIF")
    ages, too_old = {}, 0
    liftoff = _liftoff_time(states, codes)
    for problem in ("cto", "rto"):
        used = ok & (advisories[f"{problem}_source"] == whatif)
        age_ms = 1e3 * np.asarray(advisories[f"{problem}_whatif_age_s"])
        too_old += int(np.sum(used & (age_ms > 1e3 * WHATIF_MAX_AGE_S)))
        for phase, mask in (("ground", np.asarray(advisories["state_time_s"]) < liftoff),
                            ("climb", np.asarray(advisories["state_time_s"]) >= liftoff)):
            values = age_ms[used & mask]
            ages[f"{problem}_{phase}"] = ({"p50_ms": float(np.percentile(values, 50)),
                                          "p99_ms": float(np.percentile(values, 99)), "advisories": int(values.size)}
                                         if values.size else None)
    active = result["decision"]["active_reference"]
    plan_detail = [str(d) for d in advisories["plan_detail"] if "took longer" in str(d)]
    return {"statuses": dict(statuses), "not_ok_why": dict(details), "states": int(len(states["time_s"])),
            "states_unanswered": unanswered,
            "states_refused": int(advisories["states_rejected"].max()) if len(advisories["status"]) else 0,
            "whatif_age": ages, "whatif_shown_older_than_validity": too_old,
            "replan_latency_ms": active["replan_latency_ms"], "replan_source": active["source"],
            "deadline_missed": bool(plan_detail) or active["source"] == "FALLBACK",
            "advisory_latency_ms": result["advisory_latency"], "runway_used_ft": result["runway"]["used_ft"]}


def _liftoff_time(states, codes) -> float:
    ground = codes.value(codes.phases, "GROUND_ROLL")
    airborne = np.nonzero(np.asarray(states["phase"]) != ground)[0]
    return float(states["time_s"][airborne[0]]) if airborne.size else float("inf")


CONDITIONS = {"idle": 0, "beside two CPU-bound processes": 2}


def main(runs: int = 1, loaded_only: bool = False) -> dict:
    figures = {}
    for condition, burners in CONDITIONS.items():
        if loaded_only and not burners:
            continue
        rows = []
        for _ in range(runs):
            load = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(burners)]
            try:
                with tempfile.TemporaryDirectory() as folder:
                    rows.append(one_run(Path(folder)))
            finally:
                for process in load:
                    process.kill()
                    process.wait()
        figures[condition] = rows
        for row in rows:
            print(f"{condition}: {json.dumps(row)}", flush=True)
    loaded = figures["beside two CPU-bound processes"]
    ages = [v["p99_ms"] for row in loaded for v in row["whatif_age"].values() if v]
    figures["targets_under_load"] = {
        "no_state_refused": all(row["states_refused"] == 0 for row in loaded),
        "replan_within_pilot_delay": all(row["replan_latency_ms"] is not None and row["replan_latency_ms"] <
                                         REPLAN_TARGET_MS and not row["deadline_missed"] for row in loaded),
        "whatif_age_p99_met": bool(ages) and max(ages) <= AGE_P99_TARGET_MS,
        "no_whatif_shown_older_than_validity": all(row["whatif_shown_older_than_validity"] == 0 for row in loaded)}
    print(json.dumps(figures["targets_under_load"]))
    return figures


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, metavar="N")
    parser.add_argument("--loaded-only", action="store_true", help="only beside the two CPU-bound processes")
    arguments = parser.parse_args()
    main(arguments.runs, arguments.loaded_only)
