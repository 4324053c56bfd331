"""The takeoff-decision advisory: what the advisor node computes, without ROS.

At start-up the decision analysis of decision_point.py is run once for the
weight, model parameters and procedure (or read back from the disk cache,
keyed by all of them and the model's source): CTO and RTO runway, optimal
trajectories and warm starts for a failure at each analysed point along the
takeoff, and the TDP.  Then, for each aircraft state:

* is the state usable (finite, inside the ranges of VALID_RANGES)?
* past the TDP?  The TDP rule is "reject a failure at or before it, continue
  after it", applied to the distance from brake release.
* CTO and RTO runway required for a failure now: linear in distance between
  the analysed points either side (clamped at the ends; a CTO that is not
  possible at either neighbour is not possible now: NaN), and their margins.
* the CTO and RTO trajectories for a failure now: those of the nearest
  analysed point.

When an engine has failed, ``replan`` solves the chosen problem again from
the actual state (the pilot delay flown from it, then a warm-started solve
from the nearest analysed point's solution); on the ground a rejection is
the delay and braking of decision_point.py (no optimisation), a continuation
lifts off at once at the current speed as decision_point.py models it.
"""

from __future__ import annotations

import hashlib
import json
import math
import pickle
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from ..model.compiled import plan_cache_dir, source_key
from ..optimal.decision import BRAKING_G, decide, decision_curve
from ..optimal.optimizer import optimizer
from ..model.units import GRAVITY_FT_S2, KNOT_TO_FT_S
from ..model.parameters import Parameters
from ..optimal.case import DEFAULT_NODES
from ..takeoff.procedure import TakeoffProcedure, initial_condition, pilot_delay
from ..model.trim import TrimError

PLAN_FORMAT = 1  # bump when the cached plan's layout changes
REJECT, CONTINUE = "reject", "continue"

# A state outside these is not used (the advisor keeps its last valid plan).
VALID_RANGES = {
    "w_ft_s": (-100.0, 100.0), "u_ft_s": (-20.0, 400.0), "pitch_deg": (-45.0, 45.0),
    "pitch_rate_deg_s": (-90.0, 90.0), "rotor_speed_rad_s": (20.0, 100.0), "height_ft": (-5.0, 5000.0),
    "distance_ft": (-50.0, 50000.0), "airspeed_kn": (0.0, 250.0), "thrust_lb": (0.0, 60000.0),
    "stick_in": (-20.0, 20.0), "nacelle_deg": (0.0, 120.0), "power_available_hp": (0.0, 10000.0),
    "power_required_hp": (-10000.0, 10000.0),
}


def invalid_fields(values: dict) -> list[str]:
    """Why a state cannot be used: one line per bad value with its valid range (empty: usable)."""
    problems = []
    for name, (low, high) in VALID_RANGES.items():
        value = values.get(name)
        if value is None:
            problems.append(f"{name} missing")
        elif not math.isfinite(value):
            problems.append(f"{name} = {value} is not finite")
        elif not low <= value <= high:
            problems.append(f"{name} = {value:g} is outside {low:g} to {high:g}")
    return problems


def braking_trajectory(distance_ft: float, speed_ft_s: float, params: Parameters, acceleration_g: float,
                       delay_s: float) -> dict:
    """The ground rejection: the pilot delay at the takeoff acceleration, then braking at a_b to a stop.

    Returned in the optimal trajectories' format, time from the end of the delay.
    """
    a, a_b = acceleration_g * GRAVITY_FT_S2, BRAKING_G * GRAVITY_FT_S2
    v_end = speed_ft_s + a * delay_s
    x_end = distance_ft + speed_ft_s * delay_s + 0.5 * a * delay_s ** 2
    t_stop = v_end / a_b
    t = np.linspace(0.0, t_stop, 21)
    v = v_end - a_b * t
    n = len(t)
    return {"time_s": t.tolist(), "w_ft_s": [0.0] * n, "u_ft_s": v.tolist(), "theta_deg": [0.0] * n,
            "q_deg_s": [0.0] * n, "omega_rad_s": [params.rotor_speed_rad_s] * n, "h_ft": [0.0] * n,
            "x_ft": (x_end + v_end * t - 0.5 * a_b * t ** 2).tolist(), "thrust_lb": [0.0] * n,
            "stick_in": [0.0] * n, "nacelle_deg": [90.0] * n, "airspeed_kn": (v / KNOT_TO_FT_S).tolist(),
            "power_required_hp": [0.0] * n, "power_available_hp": [params.p_oei_hp] * n,
            "runway_ft": float(x_end + v_end ** 2 / (2 * a_b))}


@dataclass
class DecisionPlan:
    """The start-up analysis: one entry per failure point (decision_point.decision_curve with solutions)."""

    params: Parameters
    procedure: TakeoffProcedure
    governor: str
    curve: list  # entries of decision_curve(keep=True), braking trajectories added for ground RTOs
    decision: dict  # decide(curve) without a runway
    key: str
    compute_time_s: float
    from_cache: bool = False

    @property
    def distances_ft(self) -> np.ndarray:
        return np.array([e["failure_distance_ft"] for e in self.curve])

    def nearest(self, distance_ft: float) -> int:
        return nearest_index(self.curve, distance_ft)

    def reference(self, index: int, problem: str) -> dict:
        """The trajectory for a failure at analysed point ``index`` (status, runway, arrays)."""
        return {**reference_of(self.curve[index], problem), "index": index}

    def summary(self) -> dict:
        """What the node needs (no warm starts): picklable and JSON-ready."""
        curve = [{**{k: v for k, v in e.items() if k not in ("cto", "rto")},
                  "cto": {k: v for k, v in e["cto"].items() if k != "warm"},
                  "rto": {k: v for k, v in e["rto"].items() if k != "warm"}} for e in self.curve]
        return {"key": self.key, "governor": self.governor, "weight_lb": self.params.weight_lb,
                "procedure": asdict(self.procedure), "decision": self.decision, "curve": curve,
                "compute_time_s": self.compute_time_s, "from_cache": self.from_cache}


def nearest_index(curve: list, distance_ft: float) -> int:
    """The analysed failure point nearest to ``distance_ft`` from brake release."""
    return int(np.argmin([abs(e["failure_distance_ft"] - distance_ft) for e in curve]))


def reference_of(entry: dict, problem: str) -> dict:
    """The CTO or RTO of one entry of the plan's curve as a reference: status, runway, the failure, arrays."""
    solved = entry[problem]
    return {"kind": problem, "status": solved["status"], "runway_required_ft": solved["runway_ft"],
            "failure_distance_ft": entry["failure_distance_ft"], "failure_height_ft": entry["height_ft"],
            "failure_speed_kn": entry["speed_kn"], "trajectory": solved.get("trajectory")}


def plan_key(params: Parameters, procedure: TakeoffProcedure, governor: str) -> str:
    description = json.dumps({"format": PLAN_FORMAT, "model": source_key(), "parameters": dict(params),
                              "procedure": asdict(procedure), "governor": governor}, sort_keys=True)
    return hashlib.sha256(description.encode()).hexdigest()[:20]


def compute_plan(params: Parameters, procedure: TakeoffProcedure = TakeoffProcedure(), governor: str = "off",
                 use_cache: bool = True, cache_folder: Path | None = None) -> DecisionPlan:
    """The decision analysis with every solution kept; read from / written to the disk cache in
    ``cache_folder`` (default compiled.plan_cache_dir())."""
    params.validate()
    procedure.validate()
    key = plan_key(params, procedure, governor)
    path = Path(cache_folder or plan_cache_dir()) / f"plan_{key}.pkl"
    if use_cache and path.exists():
        try:
            with path.open("rb") as stream:
                plan = pickle.load(stream)
            if isinstance(plan, DecisionPlan) and plan.key == key:
                plan.from_cache = True
                return plan
        except Exception:  # a damaged or foreign file: compute again and overwrite it
            pass
    started = time.perf_counter()
    curve = decision_curve(params, procedure, governor, keep=True)
    for entry in curve:
        if entry["phase"] == "ground":
            speed = entry["speed_kn"] * KNOT_TO_FT_S
            braking = braking_trajectory(entry["failure_distance_ft"], speed, params, procedure.acceleration_g,
                                         params.pilot_delay_s)
            entry["rto"]["trajectory"] = braking
    plan = DecisionPlan(params, procedure, governor, curve, decide(curve), key, time.perf_counter() - started)
    if use_cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_suffix(".tmp")
        with temporary.open("wb") as stream:
            pickle.dump(plan, stream)
        temporary.replace(path)
    return plan


@dataclass
class Advice:
    """The advisory for one state (the node converts it to tiltrotor_msgs/Advisory)."""

    past_tdp: bool
    action: str
    cto_runway_required_ft: float
    rto_runway_required_ft: float
    cto_margin_ft: float
    rto_margin_ft: float
    nearest_index: int


def advise(plan_summary: dict, distance_ft: float, runway_available_ft: float) -> Advice:
    """Past the TDP, the action for a failure now, and the runway it needs (from plan.summary())."""
    curve = plan_summary["curve"]
    tdp = plan_summary["decision"]["tdp"]
    past = tdp is not None and distance_ft > tdp["distance_ft"] + 1e-6
    d = np.array([e["failure_distance_ft"] for e in curve])
    required = {}
    for problem in ("cto", "rto"):
        needed = np.array([e[f"{problem}_runway_ft"] if e[f"{problem}_status"] == "optimal" and
                           e[f"{problem}_runway_ft"] is not None else math.nan for e in curve])
        required[problem] = float(np.interp(distance_ft, d, needed))  # NaN where a neighbour is NaN
    return Advice(past, CONTINUE if past else REJECT, required["cto"], required["rto"],
                  runway_available_ft - required["cto"], runway_available_ft - required["rto"],
                  nearest_index(curve, distance_ft))


@dataclass
class ReplanRequest:
    """The first state that shows the failure, and what the advisor decided."""

    time_s: float  # simulated time of that state
    state: list  # STATE_NAMES, model units
    control: list  # thrust lb, stick in, nacelle rad
    power_before_failure_hp: float
    action: str
    on_ground: bool
    max_iterations: int = 100
    test_delay_s: float = 0.0  # added to the solve (tests of the too-late fallback only)


@dataclass
class ReplanResult:
    kind: str
    status: str  # optimal, infeasible, failed
    solver_status: str
    runway_required_ft: float | None
    start_time_s: float  # simulated time of the trajectory's t = 0: the end of the pilot delay
    trajectory: dict | None
    iterations: int
    solve_time_s: float
    total_time_s: float
    index: int  # the analysed point it started from
    detail: str = ""
    warm_from: str = ""


def replan(plan: DecisionPlan, request: ReplanRequest) -> ReplanResult:
    """Solve the chosen problem from the actual state after a failure (see the module docstring)."""
    started = time.perf_counter()
    params, procedure = plan.params, plan.procedure
    kind = "cto" if request.action == CONTINUE else "rto"
    state = np.asarray(request.state, dtype=float)
    index = plan.nearest(float(state[6]))
    delay = params.pilot_delay_s
    speed_ft_s = math.hypot(state[0], state[1])
    if request.on_ground and kind == "rto":
        braking = braking_trajectory(float(state[6]), speed_ft_s, params, procedure.acceleration_g, delay)
        return ReplanResult("rto", "optimal", "analytic: delay then braking at 0.2 g", braking["runway_ft"],
                            request.time_s + delay, braking, 0, 0.0, time.perf_counter() - started, index,
                            "ground rejection: no optimisation needed")
    if request.on_ground:  # lift off at once at the current speed (decision_point.py's ground CTO)
        speed_kn = speed_ft_s / KNOT_TO_FT_S
        at = replace(procedure, liftoff_speed_kn=speed_kn, failure_height_ft=0.0)
        try:
            initial = initial_condition(at, params)
        except TrimError as error:
            return ReplanResult(kind, "infeasible", str(error), None, request.time_s + delay, None, 0, 0.0,
                                time.perf_counter() - started, index, f"no lift-off at {speed_kn:.1f} kn")
        shift = float(state[6]) - initial.failure.distance_ft  # to the actual distance
        initial.state[6] += shift
        initial.failure.distance_ft += shift
    else:
        initial = pilot_delay(state, request.control, request.power_before_failure_hp, params)
    opt = optimizer(kind, "radau", DEFAULT_NODES - 1)
    candidates = [i for i in np.argsort(np.abs(plan.distances_ft - state[6]))
                  if plan.curve[i][kind].get("warm") and plan.curve[i][kind]["status"] == "optimal"]
    warm = plan.curve[candidates[0]][kind]["warm"] if candidates else None
    if request.test_delay_s:
        time.sleep(request.test_delay_s)
    solution, _ = opt.solve(initial, params, plan.governor, warm=warm, check=False,
                            max_iterations=request.max_iterations)
    optimal = solution.status == "optimal"
    return ReplanResult(kind, solution.status, solution.solver_status, solution.runway_ft if optimal else None,
                        request.time_s + delay, solution.trajectory if optimal else None, solution.iterations,
                        solution.solve_time_s, time.perf_counter() - started, index,
                        warm_from=f"analysed point {candidates[0]}" if candidates else "profile guess")


def fallback(plan: DecisionPlan, request: ReplanRequest, reason: str) -> ReplanResult:
    """The precomputed trajectory of the nearest analysed point, labelled as a fallback."""
    kind = "cto" if request.action == CONTINUE else "rto"
    index = plan.nearest(float(request.state[6]))
    reference = plan.reference(index, kind)
    return ReplanResult(kind, reference["status"], "precomputed", reference["runway_required_ft"],
                        request.time_s + plan.params.pilot_delay_s, reference["trajectory"], 0, 0.0, 0.0, index,
                        f"fallback to the precomputed plan: {reason}")
