"""Every conversion between ROS messages and the core's types, in one place.

Messages carry the units the crew reads (ft, kn, deg, hp); the core works in
ft, ft/s, rad, lb.  nav_msgs/Path is in metres (REP 103): x along the
runway from brake release, z up.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory, TrajectoryPoint

from ..model.units import KNOT_TO_FT_S

FT_TO_M = 0.3048
FRAME_ID = "runway"
PHASES = {"ground_roll": AircraftState.PHASE_GROUND_ROLL, "climb": AircraftState.PHASE_CLIMB,
          "pilot_delay": AircraftState.PHASE_PILOT_DELAY,
          "continued_takeoff": AircraftState.PHASE_CONTINUED_TAKEOFF,
          "rejected_takeoff": AircraftState.PHASE_REJECTED_TAKEOFF, "braking": AircraftState.PHASE_BRAKING,
          "climb_out": AircraftState.PHASE_CLIMB_OUT, "stopped": AircraftState.PHASE_STOPPED}
PHASE_NAMES = {value: name for name, value in PHASES.items()}
KINDS = {"cto": ReferenceTrajectory.KIND_CTO, "rto": ReferenceTrajectory.KIND_RTO}
SOURCES = {"precomputed": ReferenceTrajectory.SOURCE_PRECOMPUTED, "replanned": ReferenceTrajectory.SOURCE_REPLANNED,
           "fallback": ReferenceTrajectory.SOURCE_FALLBACK}
ACTIONS = {"reject": Advisory.ACTION_REJECT, "continue": Advisory.ACTION_CONTINUE}
ACTION_NAMES = {value: name for name, value in ACTIONS.items()}
STATE_FIELDS = ("w_ft_s", "u_ft_s", "pitch_deg", "pitch_rate_deg_s", "rotor_speed_rad_s", "height_ft", "distance_ft")


def time_to_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def seconds_to_duration(seconds: float) -> Duration:
    whole = math.floor(seconds)
    return Duration(sec=int(whole), nanosec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)


def state_message(simulated, stamp: Time) -> AircraftState:
    """tiltrotor_msgs/AircraftState from a flight_simulation.SimulatedState."""
    w, u, theta, q, omega, h, x = (float(v) for v in simulated.state)
    thrust, stick, nacelle = (float(v) for v in simulated.control)
    message = AircraftState()
    message.header.stamp = stamp
    message.header.frame_id = FRAME_ID
    message.time_s = float(simulated.time_s)
    message.w_ft_s, message.u_ft_s = w, u
    message.pitch_deg, message.pitch_rate_deg_s = math.degrees(theta), math.degrees(q)
    message.rotor_speed_rad_s, message.height_ft, message.distance_ft = omega, h, x
    message.airspeed_kn = float(simulated.airspeed_kn)
    message.flight_path_angle_deg = float(simulated.flight_path_angle_deg)
    message.thrust_lb, message.stick_in, message.nacelle_deg = thrust, stick, math.degrees(nacelle)
    message.power_available_hp = float(simulated.power_available_hp)
    message.power_required_hp = float(simulated.power_required_hp)
    message.engine_status = [int(s) for s in simulated.engine_status]
    message.phase = PHASES[simulated.phase]
    return message


def state_values(message: AircraftState) -> dict:
    """The message's numbers by field name (for validation and the core)."""
    names = STATE_FIELDS + ("airspeed_kn", "flight_path_angle_deg", "thrust_lb", "stick_in", "nacelle_deg",
                            "power_available_hp", "power_required_hp", "time_s")
    values = {name: float(getattr(message, name)) for name in names}
    values["engine_failed"] = any(int(s) == AircraftState.ENGINE_FAILED for s in message.engine_status)
    values["phase"] = PHASE_NAMES.get(int(message.phase), "unknown")
    values["on_ground"] = values["phase"] in ("ground_roll", "braking", "stopped") or values["height_ft"] <= 0.0
    return values


def model_state(values: dict) -> tuple[list, list]:
    """(state, control) in model units from state_values()."""
    state = [values["w_ft_s"], values["u_ft_s"], math.radians(values["pitch_deg"]),
             math.radians(values["pitch_rate_deg_s"]), values["rotor_speed_rad_s"], values["height_ft"],
             values["distance_ft"]]
    control = [values["thrust_lb"], values["stick_in"], math.radians(values["nacelle_deg"])]
    return state, control


def reference_message(reference: dict, stamp: Time, source: str, active: bool, start_time_s: float
                      ) -> ReferenceTrajectory:
    """tiltrotor_msgs/ReferenceTrajectory from {kind, status, runway_required_ft, failure_*, trajectory}."""
    message = ReferenceTrajectory()
    message.header.stamp = stamp
    message.header.frame_id = FRAME_ID
    message.kind = KINDS[reference["kind"]]
    message.source = SOURCES[source]
    message.active = bool(active)
    message.solver_status = str(reference["status"])
    runway = reference.get("runway_required_ft")
    message.runway_required_ft = float(runway) if runway is not None else math.nan
    message.failure_distance_ft = float(reference.get("failure_distance_ft", math.nan))
    message.failure_height_ft = float(reference.get("failure_height_ft", math.nan))
    message.failure_speed_kn = float(reference.get("failure_speed_kn", math.nan))
    message.start_time_s = float(start_time_s)
    trajectory = reference.get("trajectory") or {}
    points = []
    for i, t in enumerate(trajectory.get("time_s", [])):
        point = TrajectoryPoint()
        point.time_from_start = seconds_to_duration(t)
        point.w_ft_s, point.u_ft_s = trajectory["w_ft_s"][i], trajectory["u_ft_s"][i]
        point.pitch_deg, point.pitch_rate_deg_s = trajectory["theta_deg"][i], trajectory["q_deg_s"][i]
        point.rotor_speed_rad_s = trajectory["omega_rad_s"][i]
        point.height_ft, point.distance_ft = trajectory["h_ft"][i], trajectory["x_ft"][i]
        point.thrust_lb, point.stick_in = trajectory["thrust_lb"][i], trajectory["stick_in"][i]
        point.nacelle_deg, point.airspeed_kn = trajectory["nacelle_deg"][i], trajectory["airspeed_kn"][i]
        point.power_required_hp = trajectory["power_required_hp"][i]
        point.power_available_hp = trajectory["power_available_hp"][i]
        points.append(point)
    message.points = points
    return message


def reference_from_message(message: ReferenceTrajectory) -> dict:
    """The core's reference dict (flight_simulation.TakeoffSimulation.set_reference) from the message."""
    points = message.points
    trajectory = {"time_s": [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in points]}
    for name, field in (("w_ft_s", "w_ft_s"), ("u_ft_s", "u_ft_s"), ("theta_deg", "pitch_deg"),
                        ("q_deg_s", "pitch_rate_deg_s"), ("omega_rad_s", "rotor_speed_rad_s"), ("h_ft", "height_ft"),
                        ("x_ft", "distance_ft"), ("thrust_lb", "thrust_lb"), ("stick_in", "stick_in"),
                        ("nacelle_deg", "nacelle_deg"), ("airspeed_kn", "airspeed_kn"),
                        ("power_required_hp", "power_required_hp"), ("power_available_hp", "power_available_hp")):
        trajectory[name] = [getattr(p, field) for p in points]
    kind = "cto" if message.kind == ReferenceTrajectory.KIND_CTO else "rto"
    return {"kind": kind, "start_time_s": message.start_time_s, "runway_required_ft": message.runway_required_ft,
            "status": message.solver_status, **trajectory}


def path_message(reference: dict, stamp: Time) -> Path:
    """nav_msgs/Path of a reference's flight path, for viewers."""
    path = Path()
    path.header.stamp = stamp
    path.header.frame_id = FRAME_ID
    trajectory = reference.get("trajectory") or {}
    poses = []
    for x_ft, h_ft, theta_deg in zip(trajectory.get("x_ft", []), trajectory.get("h_ft", []),
                                     trajectory.get("theta_deg", [])):
        pose = PoseStamped()
        pose.header = path.header
        pose.pose.position.x = x_ft * FT_TO_M
        pose.pose.position.z = h_ft * FT_TO_M
        half = -math.radians(theta_deg) / 2  # nose up is a negative rotation about y (x forward, z up)
        pose.pose.orientation.y, pose.pose.orientation.w = math.sin(half), math.cos(half)
        poses.append(pose)
    path.poses = poses
    return path


def diagnostics_message(stamp: Time, name: str, level: str, text: str, values: dict) -> DiagnosticArray:
    levels = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR,
              "stale": DiagnosticStatus.STALE}
    status = DiagnosticStatus(level=levels[level], name=name, message=text, hardware_id="tiltrotor_advisor")
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status = [status]
    return array


def speed_kn(u_ft_s: float, w_ft_s: float) -> float:
    return math.hypot(u_ft_s, w_ft_s) / KNOT_TO_FT_S
