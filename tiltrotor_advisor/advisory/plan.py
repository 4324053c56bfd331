"""The advisor's decision plan: the takeoff-decision analysis with every solution kept, read through one API.

At start-up the analysis of optimal/decision.py is run once for the weight, model parameters and
procedure (or read back from the disk cache, keyed by all of them and by the source of everything that
shapes a plan; a file of arrays and JSON that cannot execute, advisory/plan_store.py): CTO and RTO runway,
optimal trajectories and warm starts for a failure at each analysed point along the takeoff, and the TDP.
The advisor node asks the plan, never its insides: ``advise`` for a state, ``nearest`` and ``reference`` for
the trajectories to publish; advisory/replan.py re-plans from it.
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from dataclasses import asdict, dataclass, replace
from functools import cached_property
from pathlib import Path

import numpy as np

from ..model.compiled import digest_of, plan_cache_dir, source_files
from ..model.parameters import Parameters
from ..model.trajectory import Trajectory
from ..optimal.decision import decision_curve
from ..optimal.decision_rule import decide
from ..takeoff.procedure import GroundRejection, Kinematics, TakeoffProcedure
from ..takeoff.rules import CTO, PROBLEMS, RTO
from .plan_store import PlanFileError, read_plan_file, write_plan_file

PLAN_FORMAT = 3  # bump when the cached plan's layout changes (3: plan_store's .npz, before it a pickle)
# everything that shapes a plan: the model, the procedure, the optimiser and decision analysis, this package
SHAPED_BY = ("model", "takeoff", "optimal", "advisory")
LOG = logging.getLogger("tiltrotor_advisor.plan")


@dataclass(frozen=True)
class PlannedSolution:
    """The CTO or RTO for a failure at one analysed point: ``runway_ft`` only when ``status`` is optimal."""

    problem: str
    status: str  # optimal, infeasible, failed
    runway_ft: float | None
    trajectory: Trajectory | None
    solver_status: str = ""
    warm: dict | None = None  # IPOPT's primal-dual point, for a warm-started re-plan

    @property
    def possible(self) -> bool:
        return self.status == "optimal" and self.runway_ft is not None


@dataclass(frozen=True)
class PlannedFailure:
    """One analysed failure point along the takeoff and the CTO and RTO for a failure there."""

    phase: str  # ground or climb
    distance_ft: float
    height_ft: float
    speed_kn: float
    time_s: float  # from brake release, by the procedure's kinematics
    cto: PlannedSolution
    rto: PlannedSolution

    def solution(self, problem: str) -> PlannedSolution:
        return self.cto if problem == CTO else self.rto


@dataclass(frozen=True)
class PlanReference:
    """A trajectory to fly for a failure at one analysed point, with that point."""

    problem: str
    status: str
    runway_required_ft: float | None
    failure_distance_ft: float
    failure_height_ft: float
    failure_speed_kn: float
    trajectory: Trajectory | None


@dataclass
class DecisionPlan:
    """The start-up analysis: one PlannedFailure per failure point, in order along the takeoff, and the TDP."""

    params: Parameters
    procedure: TakeoffProcedure
    governor: str
    failures: list  # PlannedFailure, by distance from brake release
    decision: dict  # optimal.decision.decide() without a runway: tdp, field_length_required_ft, ...
    key: str
    compute_time_s: float
    from_cache: bool = False

    @property
    def distances_ft(self) -> np.ndarray:
        return np.array([f.distance_ft for f in self.failures])

    @property
    def tdp(self) -> dict | None:
        return self.decision["tdp"]

    @property
    def field_length_required_ft(self) -> float | None:
        return self.decision["field_length_required_ft"]

    @property
    def balanced_field_length_ft(self) -> float | None:
        return self.decision["balanced_field_length_ft"]

    @cached_property
    def state_index(self) -> dict:
        """The plan indexed by the state (advice.plan_runway_now): for the ground roll (its points and the
        lift-off point, by speed) and the climb (by height), the key and each problem's runway still to go after
        a failure there (NaN where it is not possible)."""
        climb = [f for f in self.failures if f.phase == "climb"]
        index = {}
        for phase, points, key in (("ground", [f for f in self.failures if f.phase == "ground"] + climb[:1],
                                    "speed_kn"), ("climb", climb, "height_ft")):
            index[phase] = {"key": np.array([getattr(f, key) for f in points]),
                            **{problem: np.array([f.solution(problem).runway_ft - f.distance_ft
                                                  if f.solution(problem).possible else np.nan for f in points])
                               for problem in PROBLEMS}}
        return index

    def nearest(self, distance_ft: float) -> int:
        """The analysed failure point nearest to ``distance_ft`` from brake release."""
        return int(np.argmin(np.abs(self.distances_ft - distance_ft)))

    def runway_required_ft(self, problem: str) -> np.ndarray:
        """The problem's runway at every analysed point; NaN where it is not possible."""
        return np.array([f.solution(problem).runway_ft if f.solution(problem).possible else np.nan
                         for f in self.failures])

    def reference(self, index: int, problem: str) -> PlanReference:
        failure = self.failures[index]
        solution = failure.solution(problem)
        return PlanReference(problem, solution.status, solution.runway_ft, failure.distance_ft, failure.height_ft,
                             failure.speed_kn, solution.trajectory)

    def nearest_warm_start(self, problem: str, distance_ft: float) -> tuple[int, dict] | tuple[None, None]:
        """(index, warm start) of the solved point nearest to ``distance_ft`` that kept one."""
        for index in np.argsort(np.abs(self.distances_ft - distance_ft)):
            solution = self.failures[int(index)].solution(problem)
            if solution.warm is not None and solution.status == "optimal":
                return int(index), solution.warm
        return None, None

    def without_warm_starts(self) -> "DecisionPlan":
        """The same plan without IPOPT's warm starts: what the node needs, less than half the size."""
        failures = [replace(f, cto=replace(f.cto, warm=None), rto=replace(f.rto, warm=None)) for f in self.failures]
        return replace(self, failures=failures)

    def summary(self) -> dict:
        """JSON-ready: the decision and, per failure point, the runways and statuses."""
        return {"key": self.key, "governor": self.governor, "weight_lb": self.params.weight_lb,
                "procedure": asdict(self.procedure), "decision": self.decision,
                "compute_time_s": self.compute_time_s, "from_cache": self.from_cache,
                "failures": [{"phase": f.phase, "distance_ft": f.distance_ft, "height_ft": f.height_ft,
                              "speed_kn": f.speed_kn, "time_s": f.time_s,
                              **{f"{problem}_{name}": getattr(f.solution(problem), name)
                                 for problem in PROBLEMS for name in ("status", "runway_ft")}}
                             for f in self.failures]}


def plan_key(params: Parameters, procedure: TakeoffProcedure, governor: str) -> str:
    description = json.dumps({"format": PLAN_FORMAT, "source": digest_of(source_files(SHAPED_BY)),
                              "parameters": dict(params), "procedure": asdict(procedure), "governor": governor},
                             sort_keys=True)
    return hashlib.sha256(description.encode()).hexdigest()[:20]


def _planned(entry: dict, problem: str) -> PlannedSolution:
    solved = entry[problem]
    return PlannedSolution(problem, solved["status"], solved["runway_ft"], solved.get("trajectory"),
                           solved.get("solver_status", ""), solved.get("warm"))


def plan_path(folder: Path, key: str) -> Path:
    return Path(folder) / f"plan_{key}.npz"


def _plan_from(content: dict) -> DecisionPlan:
    """The DecisionPlan of a plan file's content (its dataclasses stored as dicts of their fields)."""
    failures = [PlannedFailure(**{**failure, "cto": PlannedSolution(**failure["cto"]),
                                  "rto": PlannedSolution(**failure["rto"])}) for failure in content["failures"]]
    return DecisionPlan(**{**content, "params": Parameters().with_values(**content["params"]),
                           "procedure": TakeoffProcedure(**content["procedure"]), "failures": failures,
                           "from_cache": True})


def load_plan(path: Path, key: str) -> DecisionPlan | None:
    """The cached plan of ``key`` at ``path``, or None: no file there, or one that is damaged, foreign, stale
    or tampered with; then one warning says which file and why, and the caller computes the plan again."""
    if not path.exists():
        return None
    try:
        return _plan_from(read_plan_file(path, key, PLAN_FORMAT))
    except PlanFileError as error:
        reason = str(error)
    except Exception as error:  # fields that match their digest but make no plan: written so by hand
        reason = f"damaged: its fields do not make a plan ({type(error).__name__}: {error})"
    LOG.warning("decision plan cache %s ignored (%s): the plan is computed again", path, " ".join(reason.split()))
    return None


def save_plan(plan: DecisionPlan, path: Path) -> None:
    """Write the plan to ``path`` (atomically: advisory/plan_store.py), for load_plan."""
    write_plan_file(path, plan, PLAN_FORMAT)


def compute_plan(params: Parameters, procedure: TakeoffProcedure = TakeoffProcedure(), governor: str = "off",
                 use_cache: bool = True, cache_folder: Path | None = None) -> DecisionPlan:
    """The decision analysis with every solution kept; read from / written to the disk cache in
    ``cache_folder`` (default compiled.plan_cache_dir())."""
    params.validate()
    procedure.validate()
    key = plan_key(params, procedure, governor)
    path = plan_path(cache_folder or plan_cache_dir(), key)
    if use_cache:
        plan = load_plan(path, key)
        if plan is not None:
            return plan
    started = time.perf_counter()
    curve = decision_curve(params, procedure, governor, keep=True)
    failures, kinematics = [], Kinematics(procedure, params.wind_kn)
    for entry in curve:
        rto = _planned(entry, RTO)
        if entry["phase"] == "ground":  # the rejection brakes on the runway: its trajectory is the braking run
            rejection = GroundRejection.at_airspeed(entry["failure_distance_ft"], entry["speed_kn"], params.wind_kn,
                                                    procedure.acceleration_g, params)
            rto = replace(rto, trajectory=rejection.trajectory(params))
        failures.append(PlannedFailure(entry["phase"], entry["failure_distance_ft"], entry["height_ft"],
                                       entry["speed_kn"], kinematics.time_at_distance(entry["failure_distance_ft"]),
                                       _planned(entry, CTO), rto))
    plan = DecisionPlan(params, procedure, governor, failures, decide(curve), key, time.perf_counter() - started)
    if use_cache:
        save_plan(plan, path)
    return plan
