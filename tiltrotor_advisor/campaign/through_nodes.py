"""A campaign run flown again through the real nodes: `tiltrotor demo --lockstep` with the run's actual
aircraft and failure, its advice and runways set beside the in-process run's (closed_loop.fly).  Both run
the same advisor objects (advisory/lockstep.py, failure_response.py) on simulated time, so they must agree:
the action advised at the failure, the action flown and the runways, to the state conversion's rounding.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

from ..advisory.lockstep import Cadence
from ..launch import ros_environment
from .campaign import CampaignRun
from .closed_loop import fly


def demo_command(run: CampaignRun, folder: Path, cadence: Cadence = Cadence()) -> list[str]:
    params, _, _ = run.actual()
    command = [sys.executable, "-m", "tiltrotor_advisor.cli", "demo", "--lockstep", "--real-time-factor", "100",
               "--json", "--weight", repr(run.configured_weight_lb), "--runway-available",
               repr(run.runway_available_ft), "--bag-folder", str(folder / "bags"), "--out", str(folder / "out"),
               "--actual", f"weight_lb={run.weight_lb!r}", "--actual", f"acceleration_g={run.acceleration_g!r}",
               "--actual", f"air_density={params.air_density!r}",
               "--lockstep-latencies", repr(cadence.cto_latency_s), repr(cadence.rto_latency_s),
               repr(cadence.replan_latency_s)]
    return command + (["--failure-time", repr(run.failure_time_s)] if run.failure_time_s is not None
                      else ["--failure-height", "none"])


def through_nodes(run: CampaignRun, folder: Path, timeout_s: float = 600.0, cadence: Cadence = Cadence()) -> dict:
    """The run through the nodes: what the advisory said at the failure, what was flown, what it used, with the
    advisor using its answers at ``cadence``'s simulated latencies."""
    done = subprocess.run(demo_command(run, folder, cadence), capture_output=True, text=True, timeout=timeout_s,
                          env=ros_environment())
    if done.returncode != 0:
        raise RuntimeError(f"tiltrotor demo for {run.key} failed:\n{done.stderr[-3000:]}")
    result = json.loads(done.stdout)
    stood, active, runway = (result["decision"].get("at_failure"), result["decision"].get("active_reference"),
                             result["runway"])
    if run.failure_time_s is None or not stood:
        return {"advised_action": None, "runway_used_ft": None}
    nan = lambda value: math.nan if value is None else float(value)  # noqa: E731
    return {"advised_action": stood["advised_action"].lower(),
            "advisory_runway_ft": {"cto": nan(stood["cto_runway_required_ft"]),
                                   "rto": nan(stood["rto_runway_required_ft"])},
            "flown_action": {"CTO": "continue", "RTO": "reject"}[active["kind"]] if active else None,
            "flown_source": active["source"].lower() if active else None,
            "runway_used_ft": runway["used_ft"]}


def in_process(run: CampaignRun, plan, cadence: Cadence = Cadence()) -> dict:
    """The same run in-process, in the same terms."""
    params, procedure, trigger = run.actual()
    outcome = fly(plan, run.runway_available_ft, params, procedure, trigger, cadence=cadence, oracle=False)
    if outcome.advised_action is None:
        return {"advised_action": None, "runway_used_ft": None}
    return {"advised_action": outcome.advised_action, "advisory_runway_ft": dict(outcome.advisory_runway_ft),
            "flown_action": outcome.flown_action, "flown_source": outcome.flown_source,
            "runway_used_ft": outcome.runway_used_ft, "failure_on_ground": outcome.failure["on_ground"]}


def disagreements(nodes: dict, alone: dict, tolerance_ft: float = 0.05) -> list[str]:
    """Where the two differ (empty: they agree): the actions exactly, the runways to ``tolerance_ft``."""
    problems = []
    for name in ("advised_action", "flown_action", "flown_source"):
        if nodes.get(name) != alone.get(name):
            problems.append(f"{name}: nodes {nodes.get(name)}, in-process {alone.get(name)}")

    def differ(a, b):
        if a is None or b is None:
            return a is not b
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) != math.isnan(b)
        return abs(a - b) > tolerance_ft

    for problem in ("cto", "rto"):
        a, b = nodes.get("advisory_runway_ft", {}).get(problem), alone.get("advisory_runway_ft", {}).get(problem)
        if differ(a, b):
            problems.append(f"advisory {problem} runway: nodes {a}, in-process {b}")
    if differ(nodes.get("runway_used_ft"), alone.get("runway_used_ft")):
        problems.append(f"runway used: nodes {nodes.get('runway_used_ft')}, in-process {alone.get('runway_used_ft')}")
    return problems
