"""Every conversion between ROS messages and the core's types, in one place.

Messages carry the units the crew reads (ft, kn, deg, hp); the core works in ft, ft/s, rad, lb.  A
TrajectoryPoint's fields are the core Trajectory's columns by the same names; the message constants
(PHASE_*, ACTION_*, KIND_*, SOURCE_*) are found by the core's names (rules.PHASES, ...), so neither side
keeps a list of the other's.  nav_msgs/Path is in metres (REP 103): x along the runway from brake
release, z up.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory, TrajectoryPoint

from ..advisory.advice import RUNWAY_SOURCES, Advice
from ..advisory.choice import REASONS
from ..advisory.input_guard import INPUT_ISSUES, StateInput
from ..advisory.performance import PERFORMANCE_LEVELS, PerformanceEstimate
from ..advisory.plan import PlanReference
from ..advisory.whatif import FlightState
from ..advisory.wind import WIND_SOURCES
from ..model.trajectory import (COLUMN_NAMES, CONTROL_COLUMNS, STATE_COLUMNS, Trajectory, columns_from_model,
                                model_from_columns)
from ..model.units import FT_TO_M, KNOT_TO_FT_S
from ..simulation.reference import FlightReference
from ..takeoff.rules import DECISIONS, ON_THE_GROUND, PHASES, PROBLEMS

FRAME_ID = "runway"
SOURCES = ("precomputed", "replanned", "fallback")  # where an active or published reference came from


def _constants(message_type, prefix: str, names) -> dict:
    """{core name: the message's constant}: PHASE_GROUND_ROLL for "ground_roll", and so on."""
    return {name: getattr(message_type, f"{prefix}_{name.upper()}") for name in names}


PHASE_CONSTANTS = _constants(AircraftState, "PHASE", PHASES)
PHASE_NAMES = {value: name for name, value in PHASE_CONSTANTS.items()}
ACTION_CONSTANTS = _constants(Advisory, "ACTION", DECISIONS)
ACTION_NAMES = {value: name for name, value in ACTION_CONSTANTS.items()}
PROBLEM_CONSTANTS = _constants(ReferenceTrajectory, "KIND", PROBLEMS)
PROBLEM_NAMES = {value: name for name, value in PROBLEM_CONSTANTS.items()}
SOURCE_CONSTANTS = _constants(ReferenceTrajectory, "SOURCE", SOURCES)
REASON_CONSTANTS = _constants(Advisory, "REASON", REASONS)
RUNWAY_SOURCE_CONSTANTS = _constants(Advisory, "SOURCE", RUNWAY_SOURCES)
PERFORMANCE_CONSTANTS = _constants(Advisory, "PERFORMANCE", PERFORMANCE_LEVELS)
WIND_SOURCE_CONSTANTS = _constants(Advisory, "WIND", WIND_SOURCES)
INPUT_CONSTANTS = _constants(Advisory, "INPUT", INPUT_ISSUES)
ENGINE_CODES = (AircraftState.ENGINE_RUNNING, AircraftState.ENGINE_FAILED)
POINT_COLUMNS = tuple(name for name in COLUMN_NAMES if name in TrajectoryPoint.get_fields_and_field_types())
STATE_FIELDS, CONTROL_FIELDS = STATE_COLUMNS, CONTROL_COLUMNS  # AircraftState's, by the Trajectory's names


def time_to_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def seconds_to_duration(seconds: float) -> Duration:
    whole = math.floor(seconds)
    return Duration(sec=int(whole), nanosec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)


def duration_to_seconds(duration: Duration) -> float:
    return duration.sec + duration.nanosec * 1e-9


# --- AircraftState ------------------------------------------------------------------------------------------
def state_message(simulated, stamp: Time) -> AircraftState:
    """tiltrotor_msgs/AircraftState from a simulation.takeoff_simulation.SimulatedState."""
    message = AircraftState()
    message.header.stamp = stamp
    message.header.frame_id = FRAME_ID
    message.time_s = float(simulated.time_s)
    for name, value in columns_from_model(simulated.state, simulated.control).items():
        setattr(message, name, value)
    message.airspeed_kn = float(simulated.airspeed_kn)
    message.flight_path_angle_deg = float(simulated.flight_path_angle_deg)
    message.power_available_hp = float(simulated.power_available_hp)
    message.power_required_hp = float(simulated.power_required_hp)
    message.engine_status = [int(s) for s in simulated.engine_status]
    message.phase = PHASE_CONSTANTS[simulated.phase]
    message.ground_speed_kn = float(simulated.ground_speed_kn)
    message.wind_kn = float(simulated.wind_kn)
    return message


def state_values(message: AircraftState) -> dict:
    """The message's numbers by field name (for validation and the core)."""
    names = STATE_FIELDS + CONTROL_FIELDS + ("airspeed_kn", "flight_path_angle_deg", "power_available_hp",
                                            "power_required_hp", "time_s")
    values = {name: float(getattr(message, name)) for name in names}
    values["engine_failed"] = any(int(s) == AircraftState.ENGINE_FAILED for s in message.engine_status)
    values["phase"] = PHASE_NAMES.get(int(message.phase), "unknown")
    values["on_ground"] = values["phase"] in ON_THE_GROUND or values["height_ft"] <= 0.0
    return values


def guard_input(message: AircraftState, values: dict, authentication: str | None, publishers: int) -> StateInput:
    """What the input guard (advisory/input_guard.py) checks of a state."""
    engines = tuple(int(s) for s in message.engine_status)
    return StateInput(values["time_s"], values, int(message.phase), PHASE_NAMES.get(int(message.phase)), engines,
                      all(code in ENGINE_CODES for code in engines), int(message.sequence), authentication,
                      publishers)


def model_state(values: dict) -> tuple[list, list]:
    """(state, control) in model units from state_values()."""
    state, control = model_from_columns(values)
    return state.tolist(), control.tolist()


def flight_state(values: dict) -> FlightState:
    """The core's FlightState from state_values()."""
    state, control = model_from_columns(values)
    return FlightState(values["time_s"], tuple(state.tolist()), tuple(control.tolist()),
                       values["power_required_hp"], values["on_ground"],
                       measured_airspeed_ft_s=values["airspeed_kn"] * KNOT_TO_FT_S)


# --- Advisory -----------------------------------------------------------------------------------------------
# the fields fill_advice sets: an advisory that keeps the last valid advice copies these
ADVICE_FIELDS = ("past_tdp", "action", "procedural_action", "reason", "reason_detail", "cto_runway_required_ft",
                 "rto_runway_required_ft", "cto_margin_ft", "rto_margin_ft", "cto_source", "rto_source",
                 "cto_whatif_status", "rto_whatif_status", "cto_whatif_state_time_s", "rto_whatif_state_time_s",
                 "cto_whatif_age_s", "rto_whatif_age_s", "performance", "performance_confident",
                 "estimated_weight_lb", "estimated_weight_uncertainty_lb", "estimated_air_density",
                 "measured_acceleration_g", "acceleration_shortfall_g", "whatif_uses_estimate", "performance_detail",
                 "wind_assumed_kn", "wind_source", "wind_estimated_kn", "wind_estimate_uncertainty_kn")


def fill_advice(advisory: Advisory, advice: Advice) -> None:
    """The advice's fields of tiltrotor_msgs/Advisory (ADVICE_FIELDS)."""
    advisory.past_tdp = bool(advice.past_tdp)
    advisory.action = ACTION_CONSTANTS[advice.action]
    advisory.procedural_action = ACTION_CONSTANTS[advice.procedural_action]
    advisory.reason = REASON_CONSTANTS[advice.reason]
    advisory.reason_detail = advice.reason_detail
    advisory.cto_runway_required_ft = float(advice.cto_runway_required_ft)
    advisory.rto_runway_required_ft = float(advice.rto_runway_required_ft)
    advisory.cto_margin_ft, advisory.rto_margin_ft = float(advice.cto_margin_ft), float(advice.rto_margin_ft)
    for name, required in (("cto", advice.cto), ("rto", advice.rto)):
        setattr(advisory, f"{name}_source", RUNWAY_SOURCE_CONSTANTS[required.source])
        setattr(advisory, f"{name}_whatif_status", required.status)
        setattr(advisory, f"{name}_whatif_state_time_s", float(required.whatif_state_time_s))
        setattr(advisory, f"{name}_whatif_age_s", float(advisory.state_time_s - required.whatif_state_time_s))
    estimate = advice.performance
    if estimate is not None:
        advisory.performance = PERFORMANCE_CONSTANTS[estimate.level]
        advisory.performance_confident = bool(estimate.confident)
        advisory.estimated_weight_lb = float(estimate.weight_lb)
        advisory.estimated_weight_uncertainty_lb = float(estimate.weight_uncertainty_lb)
        advisory.estimated_air_density = float(estimate.air_density)
        advisory.measured_acceleration_g = float(estimate.acceleration_g)
        advisory.acceleration_shortfall_g = float(estimate.acceleration_shortfall_g)
        advisory.performance_detail = estimate.describe()
    advisory.whatif_uses_estimate = bool(advice.aircraft.uses_estimate)
    wind = advice.wind
    advisory.wind_assumed_kn = float(advice.aircraft.params.wind_kn)
    if wind is not None:
        advisory.wind_source = WIND_SOURCE_CONSTANTS[wind.source]
        advisory.wind_estimated_kn = float(wind.estimated_kn)
        advisory.wind_estimate_uncertainty_kn = float(wind.uncertainty_kn)
    else:
        advisory.wind_estimated_kn = advisory.wind_estimate_uncertainty_kn = math.nan


def performance_values(estimate: PerformanceEstimate) -> dict:
    """The estimate as /diagnostics key-values."""
    return {"performance": estimate.level, "performance_confident": estimate.confident,
            "estimated_weight_lb": f"{estimate.weight_lb:.1f}",
            "estimated_weight_uncertainty_lb": f"{estimate.weight_uncertainty_lb:.1f}",
            "estimated_air_density": f"{estimate.air_density:.7f}",
            "measured_acceleration_g": f"{estimate.acceleration_g:.4f}",
            "acceleration_shortfall_g": f"{estimate.acceleration_shortfall_g:.4f}",
            "performance_samples": estimate.samples}


# --- ReferenceTrajectory ------------------------------------------------------------------------------------
def trajectory_points(trajectory: Trajectory | None) -> list[TrajectoryPoint]:
    if trajectory is None:
        return []
    columns = [(name, trajectory[name]) for name in POINT_COLUMNS if name in trajectory]
    points = []
    for i, t in enumerate(trajectory.time_s):
        point = TrajectoryPoint(**{name: float(values[i]) for name, values in columns})
        point.time_from_start = seconds_to_duration(float(t))
        points.append(point)
    return points


def trajectory_from_points(points) -> Trajectory:
    return Trajectory.from_points([duration_to_seconds(p.time_from_start) for p in points], points)


def reference_message(reference: PlanReference, stamp: Time, source: str, active: bool, start_time_s: float
                      ) -> ReferenceTrajectory:
    """tiltrotor_msgs/ReferenceTrajectory of a reference (``source`` one of SOURCES)."""
    message = ReferenceTrajectory()
    message.header.stamp = stamp
    message.header.frame_id = FRAME_ID
    message.kind = PROBLEM_CONSTANTS[reference.problem]
    message.source = SOURCE_CONSTANTS[source]
    message.active = bool(active)
    message.solver_status = str(reference.status)
    runway = reference.runway_required_ft
    message.runway_required_ft = float(runway) if runway is not None else math.nan
    message.failure_distance_ft = float(reference.failure_distance_ft)
    message.failure_height_ft = float(reference.failure_height_ft)
    message.failure_speed_kn = float(reference.failure_speed_kn)
    message.start_time_s = float(start_time_s)
    message.points = trajectory_points(reference.trajectory)
    return message


def reference_from_message(message: ReferenceTrajectory) -> FlightReference:
    """What the simulator flies, from the message (raises ParameterError for one it cannot fly)."""
    return FlightReference(PROBLEM_NAMES.get(int(message.kind), f"unknown kind {message.kind}"),
                           message.start_time_s, message.runway_required_ft, trajectory_from_points(message.points))


def path_message(reference: PlanReference, stamp: Time) -> Path:
    """nav_msgs/Path of a reference's flight path, for viewers."""
    path = Path()
    path.header.stamp = stamp
    path.header.frame_id = FRAME_ID
    trajectory = reference.trajectory
    poses = []
    if trajectory is not None:
        for x_ft, h_ft, pitch_deg in zip(trajectory["distance_ft"], trajectory["height_ft"], trajectory["pitch_deg"]):
            pose = PoseStamped()
            pose.header = path.header
            pose.pose.position.x = float(x_ft) * FT_TO_M
            pose.pose.position.z = float(h_ft) * FT_TO_M
            half = -math.radians(pitch_deg) / 2  # nose up is a negative rotation about y (x forward, z up)
            pose.pose.orientation.y, pose.pose.orientation.w = math.sin(half), math.cos(half)
            poses.append(pose)
    path.poses = poses
    return path


# --- DiagnosticArray ----------------------------------------------------------------------------------------
def diagnostics_message(stamp: Time, name: str, level: str, text: str, values: dict) -> DiagnosticArray:
    levels = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR,
              "stale": DiagnosticStatus.STALE}
    status = DiagnosticStatus(level=levels[level], name=name, message=text, hardware_id="tiltrotor_advisor")
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status = [status]
    return array
