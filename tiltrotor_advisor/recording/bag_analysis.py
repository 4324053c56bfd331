"""Offline analysis of a recorded run: what the advisor decided and when, and how well the plan was flown.

A run is a rosbag2 MCAP recording (a bag folder with metadata.yaml, or the .mcap file alone).  It is
read with ``rosbags``; the message types come from the schemas stored in the bag, so neither a ROS
installation nor the built tiltrotor_msgs package is needed.  ``read_bag`` turns the messages into
columns at the boundary, ``analyze`` reduces them to one JSON-ready summary and ``analysis_figure``
draws the flight path, the controls and the decision timeline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..optimal.optimizer import CTO_CLIMB_RATE_FPM, CTO_HEIGHT_FT, GOVERNOR_BOUNDS
from ..model.parameters import Parameters

STATE_TOPIC = "/tiltrotor/state"
ADVISORY_TOPIC = "/tiltrotor/advisory"
REFERENCE_TOPICS = {"/tiltrotor/reference/cto": "cto", "/tiltrotor/reference/rto": "rto",
                    "/tiltrotor/reference/active": "active"}

MESSAGE_TYPES = {STATE_TOPIC: "tiltrotor_msgs/msg/AircraftState", ADVISORY_TOPIC: "tiltrotor_msgs/msg/Advisory",
                 **{name: "tiltrotor_msgs/msg/ReferenceTrajectory" for name in REFERENCE_TOPICS.values()}}

# The constants of msg_defs/tiltrotor_msgs/msg/*.msg, indexed by their value.
PHASES = ("GROUND_ROLL", "CLIMB", "PILOT_DELAY", "CONTINUED_TAKEOFF", "REJECTED_TAKEOFF", "BRAKING", "CLIMB_OUT",
          "STOPPED")
STATUSES = ("OK", "STALE", "INPUT_INVALID", "INITIALISING")
PLAN_STATUSES = ("NONE", "PRECOMPUTED", "REPLANNING", "REPLANNED", "FALLBACK")
ACTIONS = ("REJECT", "CONTINUE")
KINDS = ("CTO", "RTO")
SOURCES = ("PRECOMPUTED", "REPLANNED", "FALLBACK")
ENGINES = ("left", "right")
ENGINE_FAILED = 1
AIRBORNE_PHASES = {PHASES.index(p) for p in ("CLIMB", "PILOT_DELAY", "CONTINUED_TAKEOFF", "REJECTED_TAKEOFF",
                                             "CLIMB_OUT")}
STATUS_STALE = STATUSES.index("STALE")
PHASE_STOPPED = PHASES.index("STOPPED")
# When no state says STOPPED, on the runway and slower than this counts as stopped: far below any speed
# the RTO brakes from, far above the integrator's residual creep.
STOPPED_SPEED_FT_S = 0.5

STATE_FIELDS = ("time_s", "w_ft_s", "u_ft_s", "pitch_deg", "pitch_rate_deg_s", "rotor_speed_rad_s", "height_ft",
                "distance_ft", "airspeed_kn", "flight_path_angle_deg", "thrust_lb", "stick_in", "nacelle_deg",
                "power_available_hp", "power_required_hp")
ADVISORY_FIELDS = ("state_time_s", "runway_available_ft", "cto_runway_required_ft", "rto_runway_required_ft",
                   "field_length_required_ft", "tdp_distance_ft", "tdp_height_ft", "tdp_speed_kn",
                   "decision_time_ms")
ADVISORY_FLAGS = ("status", "past_tdp", "action", "engine_failed", "takeoff_allowed", "plan_status")
POINT_FIELDS = ("w_ft_s", "u_ft_s", "pitch_deg", "pitch_rate_deg_s", "rotor_speed_rad_s", "height_ft",
                "distance_ft", "thrust_lb", "stick_in", "nacelle_deg", "airspeed_kn", "power_required_hp",
                "power_available_hp")
TRACKED = ("height_ft", "distance_ft", "pitch_deg", "airspeed_kn")
MCAP_MAGIC = b"\x89MCAP0\r\n"


class BagError(ValueError):
    """The bag cannot be analysed; the message names the path and what to do about it."""


@dataclass
class Reference:
    """One ReferenceTrajectory message; ``points["time_s"]`` is time_from_start."""

    topic: str
    stamp_ns: int
    kind: int
    source: int
    active: bool
    solver_status: str
    runway_required_ft: float
    failure_distance_ft: float
    failure_height_ft: float
    failure_speed_kn: float
    start_time_s: float
    points: dict[str, np.ndarray]

    def at(self, time_s: np.ndarray, name: str) -> np.ndarray:
        """The reference's ``name`` at simulated times; NaN outside the trajectory."""
        tau = np.asarray(time_s, dtype=float) - self.start_time_s
        t = self.points["time_s"]
        if len(t) == 0:
            return np.full(tau.shape, np.nan)
        inside = (tau >= t[0]) & (tau <= t[-1])
        return np.where(inside, np.interp(tau, t, self.points[name]), np.nan)

    def describe(self) -> dict:
        return {"kind": KINDS[self.kind] if self.kind < len(KINDS) else str(self.kind),
                "source": SOURCES[self.source] if self.source < len(SOURCES) else str(self.source),
                "solver_status": self.solver_status, "runway_required_ft": self.runway_required_ft,
                "failure_distance_ft": self.failure_distance_ft, "failure_height_ft": self.failure_height_ft,
                "failure_speed_kn": self.failure_speed_kn, "start_time_s": self.start_time_s,
                "duration_s": float(self.points["time_s"][-1]) if len(self.points["time_s"]) else 0.0}


@dataclass
class Recording:
    """The messages of one run as columns: one array per message field, in recorded order."""

    path: Path
    topics: dict[str, int]
    states: dict[str, np.ndarray]
    advisories: dict[str, np.ndarray]
    references: list[Reference] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def references_on(self, name: str) -> list[Reference]:
        return [r for r in self.references if REFERENCE_TOPICS[r.topic] == name]


# --- reading -------------------------------------------------------------------------------------------

def _stamp_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _storage_paths(path: Path) -> tuple[Path, list[str]]:
    """What to hand to rosbags: the bag folder, or its .mcap file when metadata.yaml is missing."""
    if not path.exists():
        raise BagError(f"{path}: no such bag (neither a bag folder nor an .mcap file)")
    if path.is_file():
        if path.suffix != ".mcap":
            raise BagError(f"{path}: not a rosbag2 bag (give the bag folder or its .mcap file)")
        return path, []
    if (path / "metadata.yaml").exists():
        return path, []
    files = sorted(path.glob("*.mcap"))
    if len(files) == 1:
        return files[0], [f"{path}/metadata.yaml is missing (was the recorder stopped before it closed the bag?); "
                          f"read {files[0].name} alone"]
    if not files:
        raise BagError(f"{path}: not a rosbag2 bag (no metadata.yaml and no .mcap file)")
    raise BagError(f"{path}: metadata.yaml is missing and there are {len(files)} .mcap files; give one of them, "
                   "or rebuild metadata.yaml (`ros2 bag reindex`)")


def _unreadable(path: Path, error: Exception) -> BagError:
    """Why rosbags refused the file, with the way out for a bag cut short by a killed recorder."""
    files = [path] if path.is_file() else sorted(path.glob("*.mcap"))
    complete = True
    for file in files:
        with file.open("rb") as stream:
            head = stream.read(8)
            stream.seek(max(0, file.stat().st_size - 8))
            complete = complete and not (head == MCAP_MAGIC and stream.read(8) != MCAP_MAGIC)
    if not complete:
        return BagError(f"{path}: the MCAP file is incomplete ({error}): the recorder was probably killed before "
                        f"it closed the bag. Recover what was written with `tiltrotor recover-bag "
                        f"{files[0].parent}` and analyse the bag again")
    return BagError(f"{path}: not a readable rosbag2 bag ({error})")


def read_bag(path: str | Path) -> Recording:
    """Every state, advisory and reference trajectory of a rosbag2 bag (folder or .mcap file)."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.rosbag2.errors import ReaderError
    path = Path(path)
    source, notes = _storage_paths(path)
    wanted = {STATE_TOPIC, ADVISORY_TOPIC, *REFERENCE_TOPICS}
    messages: dict[str, list] = {topic: [] for topic in wanted}
    try:
        with AnyReader([source]) as reader:
            topics = {name: info.msgcount for name, info in sorted(reader.topics.items())}
            if STATE_TOPIC not in topics:
                raise BagError(f"{path}: no {STATE_TOPIC} topic in the bag (topics: "
                               f"{', '.join(topics) or 'none'})")
            connections = [c for c in reader.connections if c.topic in wanted]
            for connection in connections:
                expected = MESSAGE_TYPES[REFERENCE_TOPICS.get(connection.topic, connection.topic)]
                if connection.msgtype != expected:
                    raise BagError(f"{path}: {connection.topic} holds {connection.msgtype}, not {expected}")
            for connection, _, raw in reader.messages(connections=connections):
                messages[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    except (AnyReaderError, ReaderError, OSError) as error:
        raise _unreadable(path, error) from None
    if not messages[STATE_TOPIC]:
        raise BagError(f"{path}: the {STATE_TOPIC} topic holds no messages")
    return Recording(path=path, topics=topics, states=_state_columns(messages[STATE_TOPIC]),
                     advisories=_advisory_columns(messages[ADVISORY_TOPIC]),
                     references=[_reference(topic, m) for topic in REFERENCE_TOPICS for m in messages[topic]],
                     notes=notes)


def _state_columns(states: list) -> dict[str, np.ndarray]:
    columns = {name: np.array([getattr(s, name) for s in states], dtype=float) for name in STATE_FIELDS}
    columns["stamp_ns"] = np.array([_stamp_ns(s.header.stamp) for s in states], dtype=np.int64)
    columns["phase"] = np.array([s.phase for s in states], dtype=int)
    status = np.array([list(s.engine_status) for s in states], dtype=int).reshape(len(states), len(ENGINES))
    columns["engine_status"] = status
    columns["engine_failed"] = (status == ENGINE_FAILED).any(axis=1)
    return columns


def _advisory_columns(advisories: list) -> dict[str, np.ndarray]:
    columns = {name: np.array([getattr(a, name) for a in advisories], dtype=float) for name in ADVISORY_FIELDS}
    columns.update({name: np.array([int(getattr(a, name)) for a in advisories], dtype=int)
                    for name in ADVISORY_FLAGS})
    columns["stamp_ns"] = np.array([_stamp_ns(a.header.stamp) for a in advisories], dtype=np.int64)
    columns["state_stamp_ns"] = np.array([_stamp_ns(a.state_stamp) for a in advisories], dtype=np.int64)
    return columns


def _reference(topic: str, message) -> Reference:
    points = {name: np.array([getattr(p, name) for p in message.points], dtype=float) for name in POINT_FIELDS}
    points["time_s"] = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in message.points],
                                dtype=float)
    return Reference(topic=topic, stamp_ns=_stamp_ns(message.header.stamp), kind=int(message.kind),
                     source=int(message.source), active=bool(message.active), solver_status=message.solver_status,
                     runway_required_ft=float(message.runway_required_ft),
                     failure_distance_ft=float(message.failure_distance_ft),
                     failure_height_ft=float(message.failure_height_ft),
                     failure_speed_kn=float(message.failure_speed_kn), start_time_s=float(message.start_time_s),
                     points=points)


# --- analysis ------------------------------------------------------------------------------------------

def _first(mask: np.ndarray) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if len(hits) else None


def _name(names: tuple, value: int) -> str:
    return names[value] if 0 <= value < len(names) else f"UNKNOWN({value})"


def _counts(names: tuple, values: np.ndarray) -> dict[str, int]:
    counts = {name: 0 for name in names}
    for value in values:
        counts[_name(names, int(value))] = counts.get(_name(names, int(value)), 0) + 1
    return counts


def _crossing(states: dict, name: str, level: float, start: int) -> dict | None:
    """Every column where states[name] first reaches level at or after index start, linear between samples."""
    y = states[name]
    at = _first(y[start:] >= level)
    if at is None:
        return None
    at += start
    if at == start or y[at] == y[at - 1]:
        return {column: float(states[column][at]) for column in STATE_FIELDS}
    fraction = (level - y[at - 1]) / (y[at] - y[at - 1])
    return {column: float(states[column][at - 1] + fraction * (states[column][at] - states[column][at - 1]))
            for column in STATE_FIELDS}


def _time_at_stamp(states: dict, stamp_ns: int) -> float | None:
    """Simulated time of the last state published at or before a wall-clock stamp."""
    before = int(np.searchsorted(states["stamp_ns"], stamp_ns, side="right"))
    return float(states["time_s"][before - 1]) if before else None


def _in_effect(references: list[Reference], stamps_ns: np.ndarray) -> np.ndarray:
    """Index of the reference last published at or before each stamp (-1: none yet)."""
    published = np.array([r.stamp_ns for r in references], dtype=np.int64)
    return np.searchsorted(published, stamps_ns, side="right") - 1


def _violations(name: str, values: np.ndarray, times: np.ndarray, checked: np.ndarray, low: float | None,
                high: float | None, unit: str) -> dict:
    """Samples outside [low, high] among the checked ones, and the one furthest outside."""
    excess = np.zeros(values.shape)
    if low is not None:
        excess = np.maximum(excess, low - values)
    if high is not None:
        excess = np.maximum(excess, values - high)
    bad = checked & (excess > 0)
    entry = {"limit": [low, high], "unit": unit, "samples": int(checked.sum()), "count": int(bad.sum()),
             "worst": None, "time_s": None}
    if bad.any():
        worst = int(np.flatnonzero(bad)[np.argmax(excess[bad])])
        entry.update(worst=float(values[worst]), time_s=float(times[worst]))
    return {name: entry}


def _state_at(states: dict, index: int) -> dict:
    return {"time_s": float(states["time_s"][index]), "distance_ft": float(states["distance_ft"][index]),
            "height_ft": float(states["height_ft"][index]), "airspeed_kn": float(states["airspeed_kn"][index]),
            "phase": _name(PHASES, int(states["phase"][index]))}


def analyze(recording: Recording, params: Parameters | None = None) -> dict:
    """The decision and its timing, runway planned and used, tracking, constraint violations and latency."""
    params = params or Parameters()
    states, advisories = recording.states, recording.advisories
    t = states["time_s"]
    notes = list(recording.notes)

    failed_at = _first(states["engine_failed"])
    failure = None
    if failed_at is None:
        notes.append("no engine failure in the recording")
    else:
        failure = _state_at(states, failed_at)
        failure["engines"] = [ENGINES[i] for i in np.flatnonzero(states["engine_status"][failed_at] == ENGINE_FAILED)]

    answered = advisories["status"] != STATUS_STALE
    if not advisories["status"].size:
        notes.append(f"no {ADVISORY_TOPIC} messages")
    tdp_index = _first(advisories["past_tdp"].astype(bool))
    past_tdp = None if tdp_index is None else {
        "state_time_s": float(advisories["state_time_s"][tdp_index]),
        "tdp_distance_ft": float(advisories["tdp_distance_ft"][tdp_index]),
        "tdp_height_ft": float(advisories["tdp_height_ft"][tdp_index]),
        "tdp_speed_kn": float(advisories["tdp_speed_kn"][tdp_index])}

    detected_at = _first(advisories["engine_failed"].astype(bool))
    detected = None
    if detected_at is not None:
        detected = {"state_time_s": float(advisories["state_time_s"][detected_at]),
                    "action": _name(ACTIONS, int(advisories["action"][detected_at])),
                    "past_tdp": bool(advisories["past_tdp"][detected_at]),
                    "delay_after_failure_s": None, "latency_after_failure_ms": None}
        if failure is not None:
            detected["delay_after_failure_s"] = detected["state_time_s"] - failure["time_s"]
            detected["latency_after_failure_ms"] = (int(advisories["stamp_ns"][detected_at])
                                                    - int(states["stamp_ns"][failed_at])) / 1e6
    elif failure is not None:
        notes.append("the advisor never reported the engine failure")

    active = sorted((r for r in recording.references_on("active") if r.active), key=lambda r: r.stamp_ns)
    active_summary = None
    if active:
        first, flown = active[0], active[-1]
        active_summary = {**flown.describe(), "published": len(active),
                          "first_source": _name(SOURCES, first.source),
                          "published_at_state_time_s": _time_at_stamp(states, first.stamp_ns),
                          "replan_latency_ms": None}
        if failure is not None:
            active_summary["replan_latency_ms"] = (first.stamp_ns - int(states["stamp_ns"][failed_at])) / 1e6
    elif failure is not None:
        notes.append("no active reference trajectory was published after the failure")

    kind, kind_from = None, None
    if active:
        kind, kind_from = _name(KINDS, active[-1].kind), "active reference"
    elif detected is not None:
        kind, kind_from = ("CTO" if detected["action"] == "CONTINUE" else "RTO"), "advisory action"

    runway = _runway(recording, kind, failed_at, active, notes)
    runway["kind"], runway["kind_from"] = kind, kind_from

    return {
        "bag": str(recording.path),
        "topics": recording.topics,
        "recording": {"states": int(len(t)), "advisories": int(advisories["status"].size),
                      "first_time_s": float(t[0]), "last_time_s": float(t[-1]),
                      "state_rate_hz": float((len(t) - 1) / (t[-1] - t[0])) if t[-1] > t[0] else None},
        "decision": {"past_tdp": past_tdp, "failure": failure, "detected": detected,
                     "active_reference": active_summary},
        "runway": runway,
        "tracking": _tracking(states, active, notes),
        "constraints": _constraints(states, params, kind, failed_at, active, runway),
        "advisory_latency": _latency(advisories, answered, notes),
        "advisory_status": _counts(STATUSES, advisories["status"]),
        "plan_status": _counts(PLAN_STATUSES, advisories["plan_status"]),
        "notes": notes,
    }


def _runway(recording: Recording, kind: str | None, failed_at: int | None, active: list[Reference],
            notes: list[str]) -> dict:
    states, advisories = recording.states, recording.advisories
    runway = {"planned_ft": None, "precomputed_ft": None, "precomputed_failure_distance_ft": None,
              "advisory_required_ft": None, "used_ft": None, "used_at_time_s": None, "used_minus_planned_ft": None,
              "runway_available_ft": None, "margin_ft": None}
    available = advisories["runway_available_ft"][np.isfinite(advisories["runway_available_ft"])]
    if available.size:
        runway["runway_available_ft"] = float(available[-1])
    if kind is None or failed_at is None:
        return runway
    if active:
        runway["planned_ft"] = active[-1].runway_required_ft
    failure_stamp = int(states["stamp_ns"][failed_at])
    plans = [r for r in recording.references_on(kind.lower()) if r.stamp_ns <= failure_stamp]
    if plans:
        plan = max(plans, key=lambda r: r.stamp_ns)
        runway["precomputed_ft"] = plan.runway_required_ft
        runway["precomputed_failure_distance_ft"] = plan.failure_distance_ft
    before = np.flatnonzero((advisories["state_stamp_ns"] <= failure_stamp) & (advisories["status"] != STATUS_STALE)
                            & ~advisories["engine_failed"].astype(bool))
    if before.size:
        runway["advisory_required_ft"] = float(advisories[f"{kind.lower()}_runway_required_ft"][before[-1]])

    if kind == "CTO":
        crossing = _crossing(states, "height_ft", CTO_HEIGHT_FT, failed_at)
        if crossing is None:
            notes.append(f"the CTO never reached {CTO_HEIGHT_FT:g} ft in the recording")
        else:
            runway["used_ft"], runway["used_at_time_s"] = crossing["distance_ft"], crossing["time_s"]
    else:
        stopped = states["phase"] == PHASE_STOPPED
        if not stopped.any():
            stopped = (states["height_ft"] <= 0.0) & (states["u_ft_s"] <= STOPPED_SPEED_FT_S)
        at = _first(stopped[failed_at:])
        if at is None:
            notes.append("the RTO did not come to a stop in the recording")
        else:
            runway["used_ft"] = float(states["distance_ft"][failed_at + at])
            runway["used_at_time_s"] = float(states["time_s"][failed_at + at])
    if runway["used_ft"] is not None:
        if runway["planned_ft"] is not None:
            runway["used_minus_planned_ft"] = runway["used_ft"] - runway["planned_ft"]
        if runway["runway_available_ft"] is not None:
            runway["margin_ft"] = runway["runway_available_ft"] - runway["used_ft"]
    return runway


def _tracking(states: dict, active: list[Reference], notes: list[str]) -> dict | None:
    """Flown minus reference, with the active reference in effect when each state was published."""
    if not active:
        return None
    t = states["time_s"]
    which = _in_effect(active, states["stamp_ns"])
    errors = {name: np.full(t.shape, np.nan) for name in TRACKED}
    for index, reference in enumerate(active):
        mine = which == index
        for name in TRACKED:
            errors[name][mine] = states[name][mine] - reference.at(t[mine], name)
    compared = np.isfinite(errors["distance_ft"])
    if not compared.any():
        notes.append("no state falls inside the active reference trajectory")
        return {"samples": 0, "references": len(active), "from_time_s": None, "to_time_s": None}
    result = {"samples": int(compared.sum()), "references": int(len(set(which[compared]))),
              "from_time_s": float(t[compared][0]), "to_time_s": float(t[compared][-1])}
    for name in TRACKED:
        valid = np.isfinite(errors[name])
        e = errors[name][valid]
        worst = int(np.argmax(np.abs(e)))
        result[name] = {"max_abs": float(abs(e[worst])), "at_time_s": float(t[valid][worst]),
                        "rms": float(np.sqrt(np.mean(e ** 2))), "mean": float(np.mean(e))}
    return result


def _constraints(states: dict, params: Parameters, kind: str | None, failed_at: int | None,
                 active: list[Reference], runway: dict) -> dict:
    t, phase = states["time_s"], states["phase"]
    everywhere = np.ones(t.shape, dtype=bool)
    result = {}
    result.update(_violations("pitch", states["pitch_deg"], t, everywhere, params.pitch_min_deg,
                              params.pitch_max_deg, "deg"))
    # The governor bounds hold for the optimised trajectory: from the end of the pilot delay on, until stopped.
    delay_end = None
    if active:
        delay_end = active[0].start_time_s
    elif failed_at is not None:
        delay_end = float(t[failed_at]) + params.pilot_delay_s
    after_delay = (t >= delay_end) & (phase != PHASE_STOPPED) if delay_end is not None else ~everywhere
    low, high = GOVERNOR_BOUNDS["off"]
    result.update(_violations("rotor_speed", states["rotor_speed_rad_s"], t, after_delay,
                              low * params.rotor_speed_rad_s, high * params.rotor_speed_rad_s, "rad/s"))
    result["rotor_speed"]["from_time_s"] = delay_end
    result.update(_violations("nacelle", states["nacelle_deg"], t, everywhere, params.nacelle_min_deg,
                              params.nacelle_max_deg, "deg"))
    result.update(_violations("height_airborne", states["height_ft"], t, np.isin(phase, list(AIRBORNE_PHASES)),
                              0.0, None, "ft"))
    climb = {"limit": [CTO_CLIMB_RATE_FPM, None], "unit": "ft/min", "samples": 0, "count": 0, "worst": None,
             "time_s": None}
    if kind == "CTO" and runway["used_at_time_s"] is not None and len(t) > 1:
        # From the recorded heights, not the model's kinematics: this checks what was flown.
        # a finished simulation repeats its last time: one sample per time
        times, first = np.unique(t, return_index=True)
        rate_fpm = np.gradient(states["height_ft"][first], times) * 60.0
        at = runway["used_at_time_s"]
        value = float(np.interp(at, times, rate_fpm))
        climb.update(samples=1, count=int(value < CTO_CLIMB_RATE_FPM), worst=value, time_s=at)
    result["cto_climb_rate_at_35ft"] = climb
    return result


def _latency(advisories: dict, answered: np.ndarray, notes: list[str]) -> dict | None:
    """Publish stamp minus the answered state's stamp; STALE advisories answer no new state and are left out."""
    use = answered & (advisories["state_stamp_ns"] > 0)
    if not use.any():
        return None
    latency_ms = (advisories["stamp_ns"][use] - advisories["state_stamp_ns"][use]) / 1e6
    decision_ms = advisories["decision_time_ms"][use]
    decision_ms = decision_ms[np.isfinite(decision_ms)]
    p50, p99 = np.percentile(latency_ms, [50, 99])
    result = {"advisories": int(use.sum()), "excluded_stale": int((~answered).sum()),
              "p50_ms": float(p50), "p99_ms": float(p99), "max_ms": float(latency_ms.max()),
              "decision_time_p50_ms": None, "decision_time_p99_ms": None, "decision_time_max_ms": None}
    if decision_ms.size:
        d50, d99 = np.percentile(decision_ms, [50, 99])
        result.update(decision_time_p50_ms=float(d50), decision_time_p99_ms=float(d99),
                      decision_time_max_ms=float(decision_ms.max()))
    if latency_ms.min() < 0:
        notes.append("some advisories are stamped before the state they answer: the clocks of the nodes differ")
    return result


# --- text ----------------------------------------------------------------------------------------------

def _ft(value, signed=False) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:+,.1f} ft" if signed else f"{value:,.1f} ft"


def summary_text(result: dict) -> str:
    d, r = result["decision"], result["runway"]
    rec = result["recording"]
    lines = [f"{result['bag']}: {rec['states']} states ({rec['first_time_s']:.2f}-{rec['last_time_s']:.2f} s), "
             f"{rec['advisories']} advisories"]
    tdp = d["past_tdp"]
    lines.append("past TDP: " + (f"at {tdp['state_time_s']:.2f} s (TDP {_ft(tdp['tdp_distance_ft'])}, "
                                 f"{_ft(tdp['tdp_height_ft'])} high, {tdp['tdp_speed_kn']:.1f} kn)"
                                 if tdp else "never"))
    f = d["failure"]
    lines.append("engine failure: " + (f"{'+'.join(f['engines'])} at {f['time_s']:.2f} s, {_ft(f['distance_ft'])}, "
                                       f"{_ft(f['height_ft'])} high, {f['airspeed_kn']:.1f} kn ({f['phase']})"
                                       if f else "none"))
    det = d["detected"]
    if det:
        lines.append(f"advisor: engine failed at {det['state_time_s']:.2f} s"
                     + (f" ({det['delay_after_failure_s'] * 1e3:.0f} ms of simulated time, "
                        f"{det['latency_after_failure_ms']:.1f} ms wall after the failure state)"
                        if det["delay_after_failure_s"] is not None else "")
                     + f", action {det['action']}")
    a = d["active_reference"]
    if a:
        latency = f", re-plan latency {a['replan_latency_ms']:.1f} ms" if a["replan_latency_ms"] is not None else ""
        lines.append(f"active reference: {a['kind']} {a['source']} ({a['solver_status']}), {a['published']} "
                     f"published{latency}, start {a['start_time_s']:.2f} s")
    if r["kind"]:
        lines.append(f"runway ({r['kind']}): planned {_ft(r['planned_ft'])}, precomputed {_ft(r['precomputed_ft'])}"
                     f", advisory {_ft(r['advisory_required_ft'])}; used {_ft(r['used_ft'])} "
                     f"(used - planned {_ft(r['used_minus_planned_ft'], True)}); available "
                     f"{_ft(r['runway_available_ft'])}, margin {_ft(r['margin_ft'], True)}")
    tr = result["tracking"]
    if tr and tr["samples"]:
        parts = [f"{name.rsplit('_', 1)[0]} max {tr[name]['max_abs']:.2f} rms {tr[name]['rms']:.2f} "
                 f"{name.rsplit('_', 1)[1]}" for name in TRACKED]
        lines.append(f"tracking ({tr['samples']} states, {tr['from_time_s']:.2f}-{tr['to_time_s']:.2f} s): "
                     + "; ".join(parts))
    for name, c in result["constraints"].items():
        if c["count"]:
            lines.append(f"VIOLATION {name}: {c['count']} of {c['samples']} samples outside {c['limit']} {c['unit']}, "
                         f"worst {c['worst']:.2f} at {c['time_s']:.2f} s")
    if not any(c["count"] for c in result["constraints"].values()):
        lines.append("constraints: no violation")
    climb = result["constraints"]["cto_climb_rate_at_35ft"]
    if climb["samples"]:
        lines.append(f"climb rate at {CTO_HEIGHT_FT:g} ft: {climb['worst']:,.0f} ft/min")
    lat = result["advisory_latency"]
    if lat:
        lines.append(f"advisory latency: p50 {lat['p50_ms']:.2f} ms, p99 {lat['p99_ms']:.2f} ms, max "
                     f"{lat['max_ms']:.2f} ms over {lat['advisories']} advisories"
                     + (f"; decision time p50 {lat['decision_time_p50_ms']:.2f} ms, p99 "
                        f"{lat['decision_time_p99_ms']:.2f} ms" if lat["decision_time_p50_ms"] is not None else ""))
    lines.append("status: " + ", ".join(f"{k} {v}" for k, v in result["advisory_status"].items() if v)
                 + "; plan: " + ", ".join(f"{k} {v}" for k, v in result["plan_status"].items() if v))
    lines += [f"note: {note}" for note in result["notes"]]
    return "\n".join(lines)


# --- figure --------------------------------------------------------------------------------------------

def _plans_for_figure(recording: Recording, failed_at: int | None) -> list[Reference]:
    """The precomputed CTO and RTO current at the failure (or at the end), for the overlay."""
    until = int(recording.states["stamp_ns"][failed_at]) if failed_at is not None else np.iinfo(np.int64).max
    plans = []
    for name in ("cto", "rto"):
        candidates = [r for r in recording.references_on(name) if r.stamp_ns <= until]
        if candidates:
            plans.append(max(candidates, key=lambda r: r.stamp_ns))
    return plans


def analysis_figure(recording: Recording, result: dict, path: str | Path) -> Path:
    """Flight path with the references, the three controls against time, and the decision timeline."""
    from ..analysis.figures import _save, plt
    states, advisories = recording.states, recording.advisories
    t = states["time_s"]
    failed_at = _first(states["engine_failed"])
    active = sorted((r for r in recording.references_on("active") if r.active), key=lambda r: r.stamp_ns)
    plans = _plans_for_figure(recording, failed_at)
    colour = {0: "C0", 1: "C3"}

    fig = plt.figure(figsize=(13, 13))
    grid = fig.add_gridspec(3, 3, height_ratios=[1.2, 1.0, 1.5])
    path_ax = fig.add_subplot(grid[0, :])
    path_ax.plot(states["distance_ft"], states["height_ft"], "k-", lw=1.5, label="flown")
    for plan in plans:
        path_ax.plot(plan.points["distance_ft"], plan.points["height_ft"], "--", color=colour.get(plan.kind, "C7"),
                     lw=1, label=f"{_name(KINDS, plan.kind)} precomputed: {plan.runway_required_ft:,.0f} ft")
    for reference in active:
        path_ax.plot(reference.points["distance_ft"], reference.points["height_ft"], "-",
                     color=colour.get(reference.kind, "C7"), lw=1.2, alpha=0.8,
                     label=f"{_name(KINDS, reference.kind)} {_name(SOURCES, reference.source)}: "
                           f"{reference.runway_required_ft:,.0f} ft")
    if failed_at is not None:
        path_ax.plot(states["distance_ft"][failed_at], states["height_ft"][failed_at], "rx", ms=10, mew=2,
                     label=f"engine failure, {t[failed_at]:.2f} s")
    tdp = result["decision"]["past_tdp"]
    if tdp is not None:
        at = min(int(np.searchsorted(t, tdp["state_time_s"])), len(t) - 1)
        path_ax.plot(states["distance_ft"][at], states["height_ft"][at], "D", color="C4", ms=6,
                     label=f"past TDP, {tdp['state_time_s']:.2f} s")
    path_ax.axhline(CTO_HEIGHT_FT, color="0.6", ls=":", lw=1)
    if result["runway"]["runway_available_ft"]:
        path_ax.axvline(result["runway"]["runway_available_ft"], color="C1", lw=1.2, label="runway available")
    path_ax.set(xlabel="distance from brake release, ft", ylabel="height, ft", title="flight path")
    path_ax.legend(fontsize=7, loc="upper left")

    for column, (name, label) in enumerate([("thrust_lb", "thrust, lb"), ("stick_in", "stick, in"),
                                            ("nacelle_deg", "nacelle, deg")]):
        ax = fig.add_subplot(grid[1, column])
        ax.plot(t, states[name], "k-", lw=1.2, label="flown")
        for plan in plans:
            ax.plot(plan.start_time_s + plan.points["time_s"], plan.points[name], "--",
                    color=colour.get(plan.kind, "C7"), lw=1, label=f"{_name(KINDS, plan.kind)} precomputed")
        for reference in active:
            ax.plot(reference.start_time_s + reference.points["time_s"], reference.points[name], "-",
                    color=colour.get(reference.kind, "C7"), lw=1.2, alpha=0.8,
                    label=f"{_name(KINDS, reference.kind)} {_name(SOURCES, reference.source)}")
        if failed_at is not None:
            ax.axvline(t[failed_at], color="r", lw=0.8)
        ax.set(xlabel="simulated time, s", ylabel=label, title=label.split(",")[0])
        ax.legend(fontsize=6)

    timeline = grid[2, :].subgridspec(5, 1, hspace=0.15)
    fresh = advisories["status"] != STATUS_STALE  # a STALE advisory repeats the time of the last state
    at = advisories["state_time_s"][fresh]
    tracks = [("phase", t, states["phase"], PHASES), ("past TDP", at, advisories["past_tdp"][fresh], ("no", "yes")),
              ("action", at, advisories["action"][fresh], ACTIONS),
              ("engine failed", at, advisories["engine_failed"][fresh], ("no", "yes")),
              ("plan status", at, advisories["plan_status"][fresh], PLAN_STATUSES)]
    first = None
    published = result["decision"]["active_reference"]
    for row, (label, x, y, names) in enumerate(tracks):
        ax = fig.add_subplot(timeline[row], sharex=first)
        first = first or ax
        ax.step(x, y, where="post", color=f"C{row}")
        ax.set_yticks(range(len(names)), names, fontsize=6)
        ax.set_ylim(-0.5, len(names) - 0.5)
        ax.set_ylabel(label, fontsize=8)
        if failed_at is not None:
            ax.axvline(t[failed_at], color="r", lw=0.8)
        if published and published["published_at_state_time_s"] is not None:
            ax.axvline(published["published_at_state_time_s"], color="C2", lw=0.8, ls="--")
        ax.grid(alpha=0.3)
        if row < len(tracks) - 1:
            ax.tick_params(labelbottom=False)
    ax.set_xlabel("simulated time, s (red: engine failure, green dashed: active reference published)")
    for ax in fig.axes[:4]:
        ax.grid(alpha=0.3)
    runway = result["runway"]
    fig.suptitle(f"{Path(result['bag']).name}: "
                 + (f"{runway['kind']}, runway used {_ft(runway['used_ft'])}, planned {_ft(runway['planned_ft'])}"
                    if runway["kind"] else "no engine failure"), fontsize=11)
    return _save(fig, Path(path))
