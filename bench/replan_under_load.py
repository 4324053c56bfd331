"""Issue 23's re-plan target: within the 1 s pilot delay in all of 50 failures, beside two CPU-bound processes.

Run: .venv/bin/python bench/replan_under_load.py [--failures N] [--seed S]   (part of `make bench`; ~10 min)

The failures are the campaign's (draw_runs of seed S, the runs with a failure): each run is flown in-process
(campaign/closed_loop.fly) and the re-plan request its failure response made is kept -- the failure state, the
advised action, the aircraft as the performance monitor believed it, the runway available.  Each request is then
sent to the advisor node's own re-plan process (advisory/planner_process.PlannerProcess, nice 0) while both
what-if workers (WhatIfProcess, nice 10) solve from the same state, as they are at the moment of a failure in
the node, and the time from the send to the answer is measured as the node's session measures it.  Idle, then
beside two `while True` processes at normal priority.  Not measured here: the DDS hop of the failure state to
the advisor (bench/ros_latency.py: about 1 ms idle) and the node's own callback; bench/real_time_load.py
flies the whole node.

Reported per condition: the re-plan latency p50 / p95 / max, how many were within replan_timeout_s (0.8 s,
the advisor's deadline before the fallback) and within the 1 s pilot delay, the statuses, how many also
solved the other action (the chosen one did not fit), and the same by kind (CTO or RTO, on the ground or in the
air).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np

PILOT_DELAY_S, REPLAN_TIMEOUT_S = 1.0, 0.8


def failure_requests(count: int, seed: int) -> list:
    """The re-plan requests of the first ``count`` campaign runs of ``seed`` that have a failure."""
    from tiltrotor_advisor.advisory.lockstep import InProcessPlanners
    from tiltrotor_advisor.campaign.campaign import CampaignContext, draw_runs
    from tiltrotor_advisor.campaign.closed_loop import fly

    class Keeping(InProcessPlanners):
        def submit_replan(self, request):
            self.request = request
            super().submit_replan(request)

    runs = [run for run in draw_runs(4 * count, seed) if run.failure_time_s is not None][:count]
    plan, requests = CampaignContext(runs[0].configured_weight_lb).plan, []
    for run in runs:
        params, procedure, trigger = run.actual()
        planners = Keeping(plan)
        fly(plan, run.runway_available_ft, params, procedure, trigger, oracle=False, planners=planners)
        requests.append(planners.request)
    return plan, requests


def measure(plan, requests: list) -> dict:
    from tiltrotor_advisor.advisory.planner_process import PlannerProcess
    from tiltrotor_advisor.advisory.whatif_process import WhatIfProcess
    from tiltrotor_advisor.takeoff.rules import PROBLEMS

    planner = PlannerProcess(plan.params, plan.procedure, plan.governor)
    whatifs = [WhatIfProcess(problem, plan.params, plan.procedure, plan.governor) for problem in PROBLEMS]
    try:
        assert _wait(planner, "plan", 600.0)[0] == "plan", "the planner process did not send its plan"
        for worker in whatifs:
            worker.load()
        for worker in whatifs:
            assert _wait(worker, "ready", 600.0)[0] == "ready", f"the what-if {worker.problem} worker is not ready"
        rows = []
        for request in requests:
            for worker in whatifs:
                worker.send(request.flight, request.aircraft, 60)
            started = time.monotonic()
            planner.send(request)
            what, result = _wait(planner, "replanned", 60.0)
            latency_s = time.monotonic() - started
            for worker in whatifs:
                _wait(worker, "answer", 60.0)
            rows.append({"latency_s": latency_s, "what": what, "problem": getattr(result, "problem", "?"),
                         "status": getattr(result, "status", str(result)),
                         "solved_both": getattr(result, "alternative", None) is not None,
                         "distance_ft": request.flight.distance_ft, "on_ground": request.on_ground})
        return rows
    finally:
        planner.close()
        for worker in whatifs:
            worker.close()


def _wait(worker, what: str, timeout_s: float):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        message = worker.receive(0.002)
        if message is not None and (message[0] == what or message[0] in ("error", "replan_error", "exited",
                                                                         "whatif_error")):
            return message
    return ("timeout", None)


def summary(rows: list, by_kind: bool = True) -> dict:
    """The latencies and counts of ``rows``, and the same for each kind of re-plan (the problem solved, on the
    ground or in the air: a ground RTO is analytic, about 2 ms; the others are solves)."""
    latencies = np.array([row["latency_s"] for row in rows])
    statuses: dict = {}
    for row in rows:
        statuses[row["status"]] = statuses.get(row["status"], 0) + 1
    return {"failures": len(rows), "latency_p50_ms": 1e3 * float(np.percentile(latencies, 50)),
            "latency_p95_ms": 1e3 * float(np.percentile(latencies, 95)),
            "latency_max_ms": 1e3 * float(latencies.max()),
            "within_replan_timeout": int(np.sum(latencies < REPLAN_TIMEOUT_S)),
            "within_pilot_delay": int(np.sum(latencies < PILOT_DELAY_S)),
            "statuses": statuses, "solved_both_actions": int(sum(row["solved_both"] for row in rows)),
            **({"by_kind": {kind: summary([r for r in rows if _kind(r) == kind], False)
                            for kind in sorted({_kind(r) for r in rows})}} if by_kind else {})}


def _kind(row: dict) -> str:
    return f"{row['problem']} {'on the ground' if row['on_ground'] else 'in the air'}"


def main(failures: int = 50, seed: int = 1) -> dict:
    started = time.perf_counter()
    plan, requests = failure_requests(failures, seed)
    print(f"{len(requests)} failure states of campaign seed {seed} "
          f"({time.perf_counter() - started:.0f} s to fly them)", flush=True)
    figures = {}
    for condition, burners in (("idle", 0), ("beside two CPU-bound processes", 2)):
        load = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(burners)]
        try:
            figures[condition] = summary(measure(plan, requests))
        finally:
            for process in load:
                process.kill()
                process.wait()
        print(f"{condition}: {json.dumps(figures[condition])}", flush=True)
    loaded = figures["beside two CPU-bound processes"]
    figures["target_met"] = loaded["within_pilot_delay"] == loaded["failures"]
    print(json.dumps({"replan_within_pilot_delay_in_all": figures["target_met"]}))
    return figures


if __name__ == "__main__":  # the workers are spawned, which imports this module again
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--failures", type=int, default=50, metavar="N")
    parser.add_argument("--seed", type=int, default=1, metavar="S")
    arguments = parser.parse_args()
    main(arguments.failures, arguments.seed)
