"""Issue 23's lift-off envelope: engine failures every 0.1 s from 2 s before to 2 s after lift-off, for aircraft
1,500 lb heavier and lighter and 0.1 g slower and faster than the advisor (14,000 lb, 0.2 g) was told, each
flown closed loop in lockstep (campaign/closed_loop.py: the advisor's core, what-if cadence and failure
response as the node runs them) and judged by the oracle (the CTO and RTO solved from the actual failure
state for the actual aircraft).

Run: .venv/bin/python bench/liftoff_envelope.py [--step S] [--jobs J]   (part of `make bench`; a run solves
every what-if in-process, about 35 s of CPU: the 164 runs at --step 0.1 take about 50 minutes on two cores)
Targets: the advised action never one that does not fit when the other does; the advisory's runway for the
advised action within max(5 %, 25 ft) of what is flown (runs whose re-plan changed the action are counted
apart: what is flown is then the other action).
Writes out/liftoff_envelope/ (one JSON record a run) and prints a table per aircraft.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNWAY_FT = 1000.0
AIRCRAFT = {"1,500 lb heavier": {"weight_lb": 15500.0}, "1,500 lb lighter": {"weight_lb": 12500.0},
            "0.1 g slower": {"acceleration_g": 0.1}, "0.1 g faster": {"acceleration_g": 0.3}}
ERROR_TARGET = (0.05, 25.0)  # max(5 %, 25 ft)


def liftoff_time_s(acceleration_g: float) -> float:
    from tiltrotor_advisor.model.units import GRAVITY_FT_S2, KNOT_TO_FT_S
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    return TakeoffProcedure().liftoff_speed_kn * KNOT_TO_FT_S / (acceleration_g * GRAVITY_FT_S2)


def fly_one(job: tuple) -> dict:
    label, overrides, failure_time_s = job
    from tiltrotor_advisor.advisory.plan import compute_plan
    from tiltrotor_advisor.campaign.closed_loop import advised_is_safe, fly, other_is_safe
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.simulation.nominal import FailureTrigger
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    from tiltrotor_advisor.takeoff.rules import PROBLEM_OF
    plan = compute_plan(Parameters())
    params = Parameters().with_values(**{k: v for k, v in overrides.items() if k == "weight_lb"})
    procedure = TakeoffProcedure(**{k: v for k, v in overrides.items() if k == "acceleration_g"})
    started = time.perf_counter()
    outcome = fly(plan, RUNWAY_FT, params, procedure, FailureTrigger(time_s=failure_time_s))
    record = {"aircraft": label, "failure_time_s": failure_time_s, **outcome.as_dict(),
              "wall_time_s": time.perf_counter() - started}
    record["advised_safe"] = advised_is_safe(outcome, RUNWAY_FT)
    record["other_safe"] = other_is_safe(outcome, RUNWAY_FT)
    advised = PROBLEM_OF[outcome.advised_action] if outcome.advised_action else None
    record["advised_runway_ft"] = outcome.advisory_runway_ft.get(advised) if advised else None
    return record


def main(step_s: float = 0.1, jobs: int = 2) -> dict:
    out = ROOT / "out" / "liftoff_envelope"
    out.mkdir(parents=True, exist_ok=True)
    from tiltrotor_advisor.advisory.plan import compute_plan
    from tiltrotor_advisor.model.parameters import Parameters
    compute_plan(Parameters())  # once, into the cache for the workers
    count = int(round(4.0 / step_s)) + 1
    jobs_list = [(label, overrides, liftoff_time_s(overrides.get("acceleration_g", 0.2)) - 2.0 + k * step_s)
                 for label, overrides in AIRCRAFT.items() for k in range(count)]
    started = time.perf_counter()
    records = []
    with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as pool:
        for record in pool.map(fly_one, jobs_list):  # kept as they come: an interrupted run keeps its records
            records.append(record)
            (out / "records.json").write_text(json.dumps(records, indent=1, default=str))
            print(f"{record['aircraft']}, failure at {record['failure_time_s']:.2f} s: {record['advised_action']}"
                  f" ({record['wall_time_s']:.0f} s)", flush=True)
    return summarise(records, time.perf_counter() - started, step_s, jobs)


def summarise(records: list, wall: float, step_s: float, jobs: int) -> dict:
    out = ROOT / "out" / "liftoff_envelope"
    figures = {"runs": len(records), "wall_time_s": wall, "by_aircraft": {}}
    for label in AIRCRAFT:
        mine = [r for r in records if r["aircraft"] == label and r["advised_action"] is not None]
        unsafe = [r["failure_time_s"] for r in mine if not r["advised_safe"] and r["other_safe"]]
        kept = [r for r in mine if r["flown_action"] == r["advised_action"] and r["runway_used_ft"] is not None]
        errors = [abs(r["advised_runway_ft"] - r["runway_used_ft"]) for r in kept
                  if r["advised_runway_ft"] is not None and math.isfinite(r["advised_runway_ft"])]
        outside = [r["failure_time_s"] for r in kept if r["advised_runway_ft"] is not None
                   and math.isfinite(r["advised_runway_ft"]) and abs(r["advised_runway_ft"] - r["runway_used_ft"])
                   > max(ERROR_TARGET[0] * r["runway_used_ft"], ERROR_TARGET[1])]
        unmeasured = [r["failure_time_s"] for r in mine if r["runway_used_ft"] is None]
        figures["by_aircraft"][label] = {
            "failures": len(mine), "no_runway_used": len(unmeasured), "no_runway_used_times_s": unmeasured,
            "unsafe_while_other_safe": len(unsafe), "unsafe_times_s": unsafe,
            "action_changed_by_replan": sum(1 for r in mine if r["flown_action"] != r["advised_action"]),
            "max_error_ft": max(errors) if errors else None, "outside_target": len(outside),
            "outside_times_s": outside, "not_possible_advised": sum(1 for r in kept if r["advised_runway_ft"] is None
                                                                    or not math.isfinite(r["advised_runway_ft"]))}
    total_unsafe = sum(f["unsafe_while_other_safe"] for f in figures["by_aircraft"].values())
    total_outside = sum(f["outside_target"] for f in figures["by_aircraft"].values())
    # a run with no runway used cannot be compared, so it cannot count as within the target
    total_unmeasured = sum(f["no_runway_used"] for f in figures["by_aircraft"].values())
    figures["unsafe_met"], figures["error_met"] = total_unsafe == 0, total_outside == 0 and total_unmeasured == 0
    print(f"lift-off envelope: {len(records)} runs in {wall:.0f} s ({jobs} jobs), failures every {step_s:g} s from "
          "2 s before to 2 s after lift-off")
    print("| aircraft | failures | unsafe while the other fits | re-plan changed the action | max |advised - flown| "
          "ft | outside max(5 %, 25 ft) | no runway used (the flown CTO never climbed out) |")
    print("|---|---|---|---|---|---|---|")
    for label, f in figures["by_aircraft"].items():
        largest = "-" if f["max_error_ft"] is None else f"{f['max_error_ft']:.1f}"
        print(f"| {label} | {f['failures']} | {f['unsafe_while_other_safe']} | {f['action_changed_by_replan']} | "
              f"{largest} | {f['outside_target']} | {f['no_runway_used']} |")
    print(f"targets: unsafe-while-other-fits 0 ({'met' if figures['unsafe_met'] else 'NOT met'}: {total_unsafe}); "
          f"advised within max(5 %, 25 ft) of flown ({'met' if figures['error_met'] else 'NOT met'}: "
          f"{total_outside} outside, {total_unmeasured} with no runway used to compare)")
    (out / "summary.json").write_text(json.dumps(figures, indent=1))
    return figures


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step", type=float, default=0.1, metavar="S")
    parser.add_argument("--jobs", type=int, default=2, metavar="J")
    parser.add_argument("--records", metavar="FILE", help="summarise the records of an earlier run instead")
    arguments = parser.parse_args()
    figures = (summarise(json.loads(Path(arguments.records).read_text()), math.nan, arguments.step, arguments.jobs)
               if arguments.records else main(arguments.step, arguments.jobs))
    sys.exit(0 if figures["unsafe_met"] and figures["error_met"] else 1)
