"""One case from inputs to a reported answer: takeoff procedure, optimisation, check, report."""

from __future__ import annotations

import math
from dataclasses import asdict

from .dynamics import STATE_NAMES
from .optimal_takeoff import optimizer
from .parameters import Parameters
from .takeoff import InitialCondition, TakeoffProcedure, initial_condition


def solve_case(problem: str, procedure: TakeoffProcedure, params: Parameters, governor: str = "off",
               rate_limit_scale: float = 1.0, nodes: int = 31, transcription: str = "radau", warm=None,
               initial: InitialCondition | None = None, with_warm: bool = False):
    """Solve one CTO or RTO case and return the report (a JSON-ready dict); optionally the warm start too."""
    initial = initial or initial_condition(procedure, params)
    opt = optimizer(problem, transcription, nodes - 1)
    solution, warm_next = opt.solve(initial, params, governor, rate_limit_scale, warm=warm)
    optimal = solution.status == "optimal"
    report = {
        "case": problem,
        "status": solution.status,
        "solver_status": solution.solver_status,
        "runway_ft": solution.runway_ft if optimal else None,
        "final_time_s": solution.final_time_s if optimal else None,
        "solve_time_s": solution.solve_time_s,
        "build_time_s": opt.build_time_s,
        "iterations": solution.iterations,
        "inputs": {"weight_lb": params.weight_lb, "governor": governor, "rate_limit_scale": rate_limit_scale,
                   "transcription": transcription, "nodes": nodes, **asdict(procedure),
                   "pilot_delay_s": params.pilot_delay_s,
                   "parameters": {name: value for name, value in params}},
        "initial_state": {**dict(zip(STATE_NAMES, initial.state)), "thrust_lb": initial.control[0],
                          "stick_in": initial.control[1], "nacelle_deg": math.degrees(initial.control[2]),
                          "time_since_failure_s": initial.time_since_failure_s},
        "failure_point": asdict(initial.failure),
        "terminal": solution.terminal,
        "max_resimulation_error_ft": solution.max_resimulation_error_ft,
        "resimulation": solution.resimulation,
        "trajectory": solution.trajectory,
        "unconverged_runway_ft": None if optimal else solution.runway_ft,
    }
    return (report, warm_next) if with_warm else report
