"""One case from inputs to a reported answer: takeoff procedure, optimisation, check, report (CaseResult,
whose to_json() is what `tiltrotor solve --json` prints)."""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, fields, replace
from functools import lru_cache

from ..model.states import STATE_NAMES
from .optimizer import optimizer
from .ode import AUGMENTED
from ..model.parameters import Parameters
from ..takeoff.procedure import TakeoffProcedure
from ..model.trajectory import Trajectory
from ..takeoff.pilot_delay import InitialCondition, initial_condition


CONTINUATION_STEPS = (0.5, 1.0)
DEFAULT_NODES = 21
# on the default mesh an optimum that does not re-fly, or a solve that does not converge, is solved again on
# twice the intervals from itself interpolated, and then on four times (solve_case): the long light-weight RTOs
# (10-15 s on 20 intervals) re-fly 2-60 ft off on the default mesh and within 1 ft on 40 or 80 intervals, and a
# heavy CTO that IPOPT does not converge on 20 intervals is proven infeasible on 40 (docs/results.md).  Other
# meshes are what they are asked to be (the mesh study compares them).
REFINED_MESHES = tuple(factor * (DEFAULT_NODES - 1) + 1 for factor in (2, 4))  # 41 and 81 nodes


def blend(start, target, fraction: float):
    """A dataclass whose numeric fields lie ``fraction`` of the way from ``start`` to ``target``."""
    values = {}
    for name in (f.name for f in fields(target)):
        a, b = getattr(start, name), getattr(target, name)
        values[name] = a + (b - a) * fraction
    return replace(target, **values)


def _profile_starts(opt, problem, initial, params, governor, rate_limit_scale) -> list:
    """(start, solution, warm) from the profile guess, and for the RTO also from the hard flare's picture
    (optimizer.RTO_FLARES): the RTO's local optimum depends on its start."""
    solution, warm = opt.solve(initial, params, governor, rate_limit_scale, check=False)
    attempts = [("profile guess", solution, warm)]
    if problem == "rto":
        solution, warm = opt.solve(initial, params, governor, rate_limit_scale, check=False, flare="hard")
        attempts.append(("profile guess, hard flare", solution, warm))
    return attempts


def _shortest(attempts):
    """The optimal attempt with the shortest runway, else the first."""
    optimal = [a for a in attempts if a[1].status == "optimal"]
    return min(optimal, key=lambda a: a[1].runway_ft) if optimal else attempts[0]


@lru_cache(maxsize=None)
def _reference(problem: str, governor: str, nodes: int, transcription: str):
    """The nominal case solved from the profile guesses: the neighbour every other case can start from."""
    procedure, params = TakeoffProcedure(), Parameters()
    opt = optimizer(problem, transcription, nodes - 1)
    _, solution, warm = _shortest(_profile_starts(opt, problem, initial_condition(procedure, params), params,
                                                  governor, 1.0))
    return solution.status, warm


def _solve_multistart(opt, problem, procedure, params, governor, rate_limit_scale, nodes, transcription, initial,
                      check, integrator="cvodes"):
    """Starts: the profile guess (the RTO: a gentle and a hard flare; on other than the default mesh: the
    default mesh's solution interpolated, the profile guesses only if that fails) and a continuation from the
    nominal case; the shortest optimum wins; with ``check``, the shortest optimum that passes the verification
    (verification.py: the optima are verified shortest first), else the shortest, ``unverified``.

    The RTO has several local optima (a flare that bleeds the speed, or a
    dive that lands fast and brakes long); starting from the profile alone
    can end in the worse one.
    """
    attempts = []
    if nodes != DEFAULT_NODES:  # the same case on the default mesh, interpolated onto this one
        coarse = optimizer(problem, transcription, DEFAULT_NODES - 1)
        _, coarse_solution, coarse_warm = _shortest(_profile_starts(coarse, problem, initial, params, governor,
                                                                    rate_limit_scale))
        if coarse_solution.status == "optimal":
            initial_bar = coarse.nlp_inputs(initial, params, governor, rate_limit_scale, with_guess=False)["p"]
            guess = opt.guess_from(coarse, coarse_warm["x"], initial_bar[:AUGMENTED])
            fine, fine_warm = opt.solve(initial, params, governor, rate_limit_scale, guess=guess, check=False)
            attempts.append((f"the {DEFAULT_NODES}-node solution interpolated", fine, fine_warm))
    if not attempts or attempts[0][1].status != "optimal":  # the profile guesses, unless the mesh start worked
        attempts += _profile_starts(opt, problem, initial, params, governor, rate_limit_scale)
    is_nominal = procedure == TakeoffProcedure() and params == Parameters() and rate_limit_scale == 1.0
    status, reference_warm = ("nominal", None) if is_nominal else _reference(problem, governor, nodes,
                                                                             transcription)
    if status == "optimal":
        warm_step, nominal_procedure, nominal_params = reference_warm, TakeoffProcedure(), Parameters()
        for fraction in CONTINUATION_STEPS:
            step_procedure = blend(nominal_procedure, procedure, fraction)
            step_params = blend(nominal_params, params, fraction)
            step_scale = 1.0 + (rate_limit_scale - 1.0) * fraction
            step_initial = initial if fraction == 1.0 else initial_condition(step_procedure, step_params)
            step, warm_step = opt.solve(step_initial, step_params, governor, step_scale, warm=warm_step,
                                        check=False)
            if step.status != "optimal":
                break
        if step.status == "optimal":
            attempts.append(("continuation from the nominal case", step, warm_step))
    if not check:
        return _shortest(attempts), attempts
    parameters = opt.nlp_inputs(initial, params, governor, rate_limit_scale, with_guess=False)["p"]
    for attempt in sorted((a for a in attempts if a[1].status == "optimal"), key=lambda a: a[1].runway_ft):
        opt.check(attempt[1], attempt[2]["x"], parameters, params, governor, rate_limit_scale, integrator)
        if attempt[1].status == "optimal":  # the shortest optimum that re-flies
            return attempt, attempts
    unverified = [a for a in attempts if a[1].status == "unverified"]
    chosen = min(unverified, key=lambda a: a[1].runway_ft) if unverified else attempts[0]
    if chosen[1].verification is None:  # not an optimum: its re-flight for diagnosis
        opt.check(chosen[1], chosen[2]["x"], parameters, params, governor, rate_limit_scale, integrator)
    return chosen, attempts


def _refined(opt, problem, initial, params, governor, rate_limit_scale, nodes, transcription, warm, integrator,
             status):
    """(start, solution, warm, mesh nodes) of the default mesh's unverified optimum or unconverged last point
    ``warm`` (``status``: unverified or failed) solved again on each of REFINED_MESHES, each from the one before:
    the first answer that is optimal and verified, or, for a solve that did not converge, the first that IPOPT
    proves infeasible; None when neither comes (the default mesh's answer stands)."""
    what = "optimum, which does not re-fly," if status == "unverified" else "last point (no convergence)"
    coarse, coarse_warm = opt, warm
    for mesh in REFINED_MESHES:
        fine = optimizer(problem, transcription, mesh - 1)
        initial_bar = coarse.nlp_inputs(initial, params, governor, rate_limit_scale, with_guess=False)["p"][:AUGMENTED]
        guess = fine.guess_from(coarse, coarse_warm["x"], initial_bar)
        solution, fine_warm = fine.solve(initial, params, governor, rate_limit_scale, guess=guess,
                                         integrator=integrator)
        if solution.status == "optimal" or (status == "failed" and solution.status == "infeasible"):
            return f"the {nodes}-node {what} refined to {mesh} nodes", solution, fine_warm, mesh
        if solution.status != "unverified":  # no optimum to refine further from
            return None
        coarse, coarse_warm = fine, fine_warm
    return None


@dataclass
class CaseResult:
    """One CTO or RTO case solved: the answer, how it was found, and where to start a neighbour from."""

    problem: str  # cto or rto
    status: str  # optimal, unverified (IPOPT's optimum does not re-fly: verification.py), infeasible, failed
    solver_status: str
    runway_ft: float | None  # None unless optimal: never a number from an unconverged or unverified solve
    final_time_s: float | None
    solve_time_s: float
    total_time_s: float
    build_time_s: float
    iterations: int
    start: str  # the start the answer came from
    starts: list  # every start tried: {start, status, runway_ft, iterations}
    inputs: dict
    initial: InitialCondition
    terminal: dict
    max_resimulation_error_ft: float
    resimulation: dict
    trajectory: Trajectory  # also when not optimal: IPOPT's last point, for diagnosis
    unconverged_runway_ft: float | None  # the objective at that point when not optimal
    warm: dict  # the primal-dual point, to warm-start a neighbouring case
    verification: dict | None = None  # Verification.to_json() when checked

    @property
    def optimal(self) -> bool:
        return self.status == "optimal"

    def to_json(self) -> dict:
        """The `tiltrotor solve --json` object (issue 3's fields)."""
        initial = self.initial
        return {
            "case": self.problem, "status": self.status, "solver_status": self.solver_status,
            "runway_ft": self.runway_ft, "final_time_s": self.final_time_s, "solve_time_s": self.solve_time_s,
            "total_time_s": self.total_time_s, "build_time_s": self.build_time_s, "iterations": self.iterations,
            "start": self.start, "starts": self.starts, "inputs": self.inputs,
            "initial_state": {**dict(zip(STATE_NAMES, initial.state)), "thrust_lb": initial.control[0],
                              "stick_in": initial.control[1], "nacelle_deg": math.degrees(initial.control[2]),
                              "time_since_failure_s": initial.time_since_failure_s},
            "failure_point": asdict(initial.failure), "terminal": self.terminal,
            "max_resimulation_error_ft": self.max_resimulation_error_ft, "resimulation": self.resimulation,
            "trajectory": self.trajectory.to_json(), "unconverged_runway_ft": self.unconverged_runway_ft,
            "verification": self.verification,
        }


def solve_case(problem: str, procedure: TakeoffProcedure, params: Parameters, governor: str = "off",
               rate_limit_scale: float = 1.0, nodes: int = 21, transcription: str = "radau", warm=None,
               initial: InitialCondition | None = None, check: bool = True, starts: str = "all",
               max_iterations: int | None = None, integrator: str = "cvodes") -> CaseResult:
    """Solve one CTO or RTO case.

    With ``warm`` (a neighbouring solution's CaseResult.warm) only that start is used, as sweeps
    and on-line re-planning do; without it, two starts (see _solve_multistart),
    or with ``starts="profile"`` the profile guess alone.  ``check`` verifies the
    answer (verification.py, re-flown with ``integrator``): one that does not re-fly is ``unverified``.
    ``max_iterations`` caps IPOPT (warm or profile start only): a solve that reaches it is reported ``failed``.
    Uncapped, cold and on the default mesh, an optimum that does not re-fly, or a solve that does not converge,
    is solved again on REFINED_MESHES from itself (``_refined``); the first verified optimum there is the answer,
    or, for one that did not converge, the first proof of infeasibility (``inputs["mesh_nodes"]`` says which
    mesh; the warm start stays the default mesh's, for neighbours on it).  A cold, uncapped solve that converged
    on no mesh is tried last with IPOPT expecting an infeasible problem (optimizer.EXPECT_INFEASIBLE_OPTIONS):
    a verified optimum or a proof of infeasibility from it is the answer, else the case is ``failed``.
    """
    initial = initial or initial_condition(procedure, params)
    opt = optimizer(problem, transcription, nodes - 1)
    started = time.perf_counter()
    if warm is not None or starts == "profile":
        solution, warm_next = opt.solve(initial, params, governor, rate_limit_scale, warm=warm, check=check,
                                        max_iterations=max_iterations, integrator=integrator)
        start = "warm start" if warm is not None else "profile guess"
        attempts = [(start, solution, warm_next)]
    else:
        (start, solution, warm_next), attempts = _solve_multistart(opt, problem, procedure, params, governor,
                                                                   rate_limit_scale, nodes, transcription,
                                                                   initial, check, integrator)
    mesh_nodes = nodes
    if solution.status in ("unverified", "failed") and check and warm is None and max_iterations is None \
            and nodes == DEFAULT_NODES:
        refined = _refined(opt, problem, initial, params, governor, rate_limit_scale, nodes, transcription,
                           warm_next, integrator, solution.status)
        if refined is not None:  # the warm start stays the requested mesh's, for the neighbours on it
            start, solution, _, mesh_nodes = refined
            attempts = attempts + [refined[:3]]
    if solution.status == "failed" and check and warm is None and max_iterations is None:
        # the last try of a solve that converged on no mesh: IPOPT told to expect an infeasible problem
        # (optimizer.EXPECT_INFEASIBLE_OPTIONS), from the profile guess on the requested mesh; it stands if it
        # ends in a verified optimum or a proof of infeasibility, else the failure stands
        last, last_warm = opt.solve(initial, params, governor, rate_limit_scale, integrator=integrator,
                                    expect_infeasible=True)
        attempts = attempts + [("profile guess, IPOPT expecting infeasibility", last, last_warm)]
        if last.status in ("optimal", "infeasible"):
            (start, solution, warm_next), mesh_nodes = attempts[-1], nodes
    optimal = solution.status == "optimal"
    return CaseResult(
        problem=problem, status=solution.status, solver_status=solution.solver_status,
        runway_ft=solution.runway_ft if optimal else None, final_time_s=solution.final_time_s if optimal else None,
        solve_time_s=solution.solve_time_s, total_time_s=time.perf_counter() - started,
        build_time_s=opt.build_time_s, iterations=solution.iterations, start=start,
        starts=[{"start": name, "status": s.status, "runway_ft": s.runway_ft if s.status == "optimal" else None,
                 "iterations": s.iterations} for name, s, _ in attempts],
        inputs={"weight_lb": params.weight_lb, "governor": governor, "rate_limit_scale": rate_limit_scale,
                "transcription": transcription, "nodes": nodes, "mesh_nodes": mesh_nodes, **asdict(procedure),
                "pilot_delay_s": params.pilot_delay_s, "parameters": {name: value for name, value in params}},
        initial=initial, terminal=solution.terminal, max_resimulation_error_ft=solution.max_resimulation_error_ft,
        resimulation=solution.resimulation, trajectory=solution.trajectory,
        unconverged_runway_ft=None if optimal else solution.runway_ft, warm=warm_next,
        verification=solution.verification.to_json() if solution.verification is not None else None)
