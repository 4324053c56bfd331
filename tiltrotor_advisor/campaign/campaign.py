"""The safety campaign: Monte Carlo of off-nominal takeoffs flown closed loop (closed_loop.py), each judged
by its oracle.

Each run draws, from its own seed (the campaign seed and the run number), an actual aircraft and takeoff
that the advisor was not told about: weight within WEIGHT_SPREAD_LB of the configured one, acceleration in
ACCELERATION_RANGE_G, air density within DENSITY_SPREAD of the configured one, and a failure anywhere from
FAILURE_FROM_KN on the ground roll to the 35 ft screen height (uniform in time), or none (NO_FAILURE_SHARE).
The advisor is always the configured one.  Runs are a sweep (analysis/sweep.py): local processes or a Dask
cluster, each run saved as it finishes, an interrupted campaign resumed.

A run with a failure is *safe by an action* when the oracle (the CTO and RTO solved from the actual failure
state for the actual aircraft) says that action is possible within the runway available.
"""

from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from ..advisory.plan import compute_plan
from ..model.parameters import Parameters
from ..model.units import KNOT_TO_FT_S
from ..simulation.nominal import FailureTrigger
from ..takeoff.procedure import Kinematics, TakeoffProcedure
from ..takeoff.rules import PROBLEM_OF, SCREEN_HEIGHT_FT
from .closed_loop import fly

WEIGHT_SPREAD_LB = 1500.0
ACCELERATION_RANGE_G = (0.1, 0.3)
DENSITY_SPREAD = 0.10
FAILURE_FROM_KN = 15.0
NO_FAILURE_SHARE = 0.1


@dataclass(frozen=True)
class CampaignRun:
    """One off-nominal takeoff: what the advisor was told, and the actual aircraft, procedure and failure."""

    key: str
    index: int
    seed: int
    configured_weight_lb: float
    runway_available_ft: float
    weight_lb: float
    acceleration_g: float
    density_ratio: float
    failure_time_s: float | None  # None: no failure

    def actual(self) -> tuple[Parameters, TakeoffProcedure, FailureTrigger | None]:
        params = Parameters().with_values(weight_lb=self.weight_lb,
                                          air_density=Parameters().air_density * self.density_ratio)
        procedure = TakeoffProcedure(acceleration_g=self.acceleration_g)
        trigger = FailureTrigger(time_s=self.failure_time_s) if self.failure_time_s is not None else None
        return params, procedure, trigger


def draw_runs(count: int, seed: int = 0, configured_weight_lb: float = 14000.0,
              runway_available_ft: float = 1000.0) -> list[CampaignRun]:
    """The campaign's runs; run i depends only on (seed, i), so a longer campaign extends a shorter one."""
    low_w, high_w = Parameters.info("weight_lb")["range"]
    runs = []
    for index in range(count):
        draw = random.Random(f"{seed}:{index}")
        weight = min(max(configured_weight_lb + draw.uniform(-WEIGHT_SPREAD_LB, WEIGHT_SPREAD_LB), low_w), high_w)
        acceleration = draw.uniform(*ACCELERATION_RANGE_G)
        density = 1.0 + draw.uniform(-DENSITY_SPREAD, DENSITY_SPREAD)
        failure_time = None
        if draw.random() >= NO_FAILURE_SHARE:
            kinematics = Kinematics(TakeoffProcedure(acceleration_g=acceleration))
            earliest = FAILURE_FROM_KN * KNOT_TO_FT_S / kinematics.acceleration
            failure_time = draw.uniform(earliest, kinematics.time_at_height(SCREEN_HEIGHT_FT))
        runs.append(CampaignRun(f"run_{index:05d}", index, seed, configured_weight_lb, runway_available_ft,
                                weight, acceleration, density, failure_time))
    return runs


class CampaignContext:
    """What a worker's runs share: the advisor's decision plan (read from the disk cache)."""

    def __init__(self, configured_weight_lb: float):
        self.configured_weight_lb = configured_weight_lb
        self._plan = None

    @property
    def plan(self):
        if self._plan is None:
            self._plan = compute_plan(Parameters().with_values(weight_lb=self.configured_weight_lb))
        return self._plan

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return None


def fly_run(run: CampaignRun, context: CampaignContext) -> dict:
    """One run as a JSON-ready record."""
    started = time.perf_counter()
    params, procedure, trigger = run.actual()
    try:
        outcome = fly(context.plan, run.runway_available_ft, params, procedure, trigger)
    except Exception as error:  # reported in the record and the report, never dropped
        return {"key": run.key, "run": run.__dict__, "error": f"{type(error).__name__}: {error}",
                "wall_time_s": time.perf_counter() - started}
    record = {"key": run.key, "run": run.__dict__, **outcome.as_dict(), "wall_time_s": time.perf_counter() - started}
    record.update(judge(record, run.runway_available_ft))
    return record


def judge(record: dict, runway_available_ft: float) -> dict:
    """The oracle's verdict on a run with a failure."""
    if record.get("advised_action") is None:
        return {"safe_option_existed": None, "advised_safe": None, "unsafe_while_other_safe": None,
                "runway_error_pct": None, "flown_unsafe_while_other_safe": None}

    def fits(problem):
        runway = record["oracle_runway_ft"].get(problem, math.nan)
        return runway is not None and math.isfinite(runway) and runway <= runway_available_ft

    advised = PROBLEM_OF[record["advised_action"]]
    other = "rto" if advised == "cto" else "cto"
    advisory, oracle = record["advisory_runway_ft"].get(advised), record["oracle_runway_ft"].get(advised)
    error = None
    if advisory is not None and oracle is not None and math.isfinite(advisory) and math.isfinite(oracle):
        error = 100.0 * abs(advisory - oracle) / oracle
    flown = PROBLEM_OF[record["flown_action"]] if record.get("flown_action") else advised
    flown_other = "rto" if flown == "cto" else "cto"
    return {"safe_option_existed": fits("cto") or fits("rto"), "advised_safe": fits(advised),
            "unsafe_while_other_safe": (not fits(advised)) and fits(other), "runway_error_pct": error,
            # the action flown: the re-plan during the pilot delay may have changed it (failure_response.py)
            "flown_unsafe_while_other_safe": (not fits(flown)) and fits(flown_other)}


def _percentiles(values, *levels) -> dict:
    values = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if values.size == 0:
        return {f"p{level:g}": None for level in levels} | {"max": None}
    return {f"p{level:g}": float(np.percentile(values, level)) for level in levels} | {"max": float(values.max())}


def summarise(records: list[dict], command: str, wall_time_s: float) -> dict:
    """The campaign's figures (the JSON of ``tiltrotor campaign --json``)."""
    flown = [r for r in records if "error" not in r]
    failed = [r for r in flown if r.get("advised_action") is not None]
    count = lambda name: sum(1 for r in failed if r.get(name))  # noqa: E731
    ages_ms = [1e3 * age for r in flown for age in r["whatif_ages_s"]]
    errors = [r["runway_error_pct"] for r in failed]
    possibility = [r["key"] for r in failed if r["runway_error_pct"] is None]
    unsafe = [r["key"] for r in failed if r["unsafe_while_other_safe"]]
    return {
        "command": command, "runs": len(records), "errors": [r["key"] for r in records if "error" in r],
        "failure_runs": len(failed), "no_failure_runs": len(flown) - len(failed),
        "safe_option_existed": count("safe_option_existed"), "advised_safe": count("advised_safe"),
        "unsafe_while_other_safe": len(unsafe), "unsafe_while_other_safe_runs": unsafe,
        "neither_safe": sum(1 for r in failed if not r["safe_option_existed"]),
        "runway_error_pct": _percentiles(errors, 50, 95),
        "runway_error_undefined_runs": possibility,
        "whatif_age_ms": _percentiles(ages_ms, 50, 99),
        "advised_differs_from_procedure": sum(1 for r in failed if r["advised_action"] != r["procedural_action"]),
        "action_changed_by_replan": sum(1 for r in failed if r.get("flown_action") not in (None, r["advised_action"])),
        "flown_unsafe_while_other_safe": sum(1 for r in failed if r.get("flown_unsafe_while_other_safe")),
        "reasons": {reason: sum(1 for r in failed if r["reason"] == reason)
                    for reason in sorted({r["reason"] for r in failed})},
        "performance_levels": {level: sum(1 for r in flown if r["performance_level"] == level)
                               for level in sorted({r["performance_level"] for r in flown})},
        "wall_time_s": wall_time_s,
    }


def run_campaign(count: int, seed: int, out: Path, jobs: int = 1, scheduler: str | None = None,
                 configured_weight_lb: float = 14000.0, runway_available_ft: float = 1000.0,
                 command: str = "", stream=None) -> tuple[dict, list[dict]]:
    """Fly the campaign (resuming one in ``out``); the summary and every run's record."""
    from ..analysis.sweep import run_sweep
    started = time.perf_counter()
    compute_plan(Parameters().with_values(weight_lb=configured_weight_lb))  # once, into the cache for the workers
    runs = draw_runs(count, seed, configured_weight_lb, runway_available_ft)

    def describe(record):
        if "error" in record:
            return f"{record['key']}: {record['error']}"
        if record.get("advised_action") is None:
            return f"{record['key']}: no failure ({record['wall_time_s']:.1f} s)"
        verdict = "safe" if record["advised_safe"] else ("UNSAFE, other safe" if record["unsafe_while_other_safe"]
                                                         else "no safe option")
        return (f"{record['key']}: {record['advised_action'].upper()} ({record['reason']}) at "
                f"{record['failure']['speed_kn']:.0f} kn {record['failure']['height_ft']:.0f} ft: {verdict} "
                f"({record['wall_time_s']:.1f} s)")

    records = run_sweep(runs, fly_run, out, jobs=jobs, scheduler=scheduler, describe=describe, stream=stream,
                        worker_context=partial(CampaignContext, configured_weight_lb))
    return summarise(records, command, time.perf_counter() - started), records
