"""A recorded run read back: the states, advisories and reference trajectories of a rosbag2 MCAP bag.

A run is a bag folder with metadata.yaml, or the .mcap file alone.  It is read with ``rosbags``; the
message types, and the names of their constants (PHASE_*, STATUS_*, ACTION_*, KIND_*, SOURCE_*), come from
the schemas stored in the bag, so neither a ROS installation nor the built tiltrotor_msgs package is
needed, and a bag written by another version of the messages is read by its own definitions.
``read_bag`` turns the messages into columns at the boundary (bag_analysis.py reduces them).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.trajectory import Trajectory, TrajectoryError
from ..security.authentication import ACCEPTED, BAD_MAC, Verifier
from ..takeoff.rules import ENGINES
from .errors import BagError

STATE_TOPIC = "/tiltrotor/state"
ADVISORY_TOPIC = "/tiltrotor/advisory"
REFERENCE_TOPICS = {"/tiltrotor/reference/cto": "cto", "/tiltrotor/reference/rto": "rto",
                    "/tiltrotor/reference/active": "active"}
MESSAGE_TYPES = {STATE_TOPIC: "tiltrotor_msgs/msg/AircraftState", ADVISORY_TOPIC: "tiltrotor_msgs/msg/Advisory",
                 **{name: "tiltrotor_msgs/msg/ReferenceTrajectory" for name in REFERENCE_TOPICS.values()}}
STATE_FIELDS = ("time_s", "w_ft_s", "u_ft_s", "pitch_deg", "pitch_rate_deg_s", "rotor_speed_rad_s", "height_ft",
                "distance_ft", "airspeed_kn", "flight_path_angle_deg", "thrust_lb", "stick_in", "nacelle_deg",
                "power_available_hp", "power_required_hp")
ADVISORY_FIELDS = ("state_time_s", "runway_available_ft", "cto_runway_required_ft", "rto_runway_required_ft",
                   "field_length_required_ft", "tdp_distance_ft", "tdp_height_ft", "tdp_speed_kn",
                   "decision_time_ms")
ADVISORY_FLAGS = ("status", "past_tdp", "action", "engine_failed", "takeoff_allowed", "plan_status")
# fields of the advice from the actual aircraft (issue 14): a bag recorded before them reads them as NaN / -1
ADVISORY_LATER_FIELDS = ("cto_whatif_age_s", "rto_whatif_age_s", "estimated_weight_lb", "measured_acceleration_g",
                         "estimated_air_density")
ADVISORY_LATER_FLAGS = ("procedural_action", "reason", "cto_source", "rto_source", "performance",
                        "whatif_uses_estimate", "performance_confident")
MCAP_MAGIC = b"\x89MCAP0\r\n"


def constant_names(message_type, prefix: str) -> tuple:
    """The names of a message type's ``PREFIX_*`` constants, at the index of their values (PHASE_CLIMB = 1 gives
    "CLIMB" at 1); a value without a constant is "UNKNOWN(value)"."""
    if message_type is None:
        return ()
    values = {getattr(message_type, name): name[len(prefix) + 1:] for name in dir(message_type)
              if name.startswith(prefix + "_") and isinstance(getattr(message_type, name), int)}
    return tuple(values.get(i, f"UNKNOWN({i})") for i in range(max(values) + 1)) if values else ()


@dataclass(frozen=True)
class Codes:
    """The constants of the recorded messages, by name (from the bag's own schemas)."""

    phases: tuple = ()
    statuses: tuple = ()
    plan_statuses: tuple = ()
    actions: tuple = ()
    problems: tuple = ()  # ReferenceTrajectory.KIND_*: CTO, RTO
    sources: tuple = ()
    engine_failed: int = -1
    reasons: tuple = ()  # Advisory.REASON_*
    runway_sources: tuple = ()  # Advisory.SOURCE_*: where a runway required came from
    performance: tuple = ()  # Advisory.PERFORMANCE_*

    @staticmethod
    def value(names: tuple, name: str) -> int:
        """The value of a constant by name, -1 (matches nothing) if the messages do not have it."""
        return names.index(name) if name in names else -1

    @staticmethod
    def name(names: tuple, value: int) -> str:
        return names[value] if 0 <= value < len(names) else f"UNKNOWN({value})"


@dataclass
class RecordedReference:
    """One ReferenceTrajectory message as recorded; ``trajectory`` None if its points are not a trajectory."""

    topic: str
    stamp_ns: int
    problem: int  # its KIND_* value
    source: int
    active: bool
    solver_status: str
    runway_required_ft: float
    failure_distance_ft: float
    failure_height_ft: float
    failure_speed_kn: float
    start_time_s: float
    trajectory: Trajectory | None

    def at(self, time_s: np.ndarray, name: str) -> np.ndarray:
        """The reference's ``name`` at simulated times; NaN outside the trajectory."""
        tau = np.asarray(time_s, dtype=float) - self.start_time_s
        if self.trajectory is None:
            return np.full(tau.shape, np.nan)
        t = self.trajectory.time_s
        inside = (tau >= t[0]) & (tau <= t[-1])
        return np.where(inside, np.interp(tau, t, self.trajectory[name]), np.nan)

    def describe(self, codes: Codes) -> dict:
        return {"kind": codes.name(codes.problems, self.problem), "source": codes.name(codes.sources, self.source),
                "solver_status": self.solver_status, "runway_required_ft": self.runway_required_ft,
                "failure_distance_ft": self.failure_distance_ft, "failure_height_ft": self.failure_height_ft,
                "failure_speed_kn": self.failure_speed_kn, "start_time_s": self.start_time_s,
                "duration_s": self.trajectory.duration_s if self.trajectory is not None else 0.0}


@dataclass
class RecordedRun:
    """The messages of one run as columns: one array per message field, in recorded order."""

    path: Path
    topics: dict[str, int]
    states: dict[str, np.ndarray]
    advisories: dict[str, np.ndarray]
    codes: Codes
    references: list[RecordedReference] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    authentication: dict | None = None  # with a key: per topic, messages, authentic and new (read_bag)

    def references_on(self, name: str) -> list[RecordedReference]:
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


class BagAuthentication:
    """The recorded messages checked as a receiver checks them (security.authentication.Verifier, one per
    topic): each record as it was written (the recorder keeps the bytes)."""

    def __init__(self, key: bytes):
        self.key = key
        self.topics: dict[str, dict] = {}
        self._verifiers: dict[str, Verifier] = {}

    def add(self, topic: str, raw: bytes, sequence: int | None) -> None:
        """One record; ``sequence`` None for one that decodes to no message (so authenticates as none)."""
        counts = self.topics.setdefault(topic, {"messages": 0, "authentic": 0, "replayed_or_out_of_sequence": 0})
        counts["messages"] += 1
        if sequence is None:
            return
        verdict = self._verifiers.setdefault(topic, Verifier(self.key)).check_and_accept(raw, sequence)
        counts["authentic"] += verdict != BAD_MAC
        counts["replayed_or_out_of_sequence"] += verdict not in (BAD_MAC, ACCEPTED)

    def summary(self) -> dict:
        every = all(c["authentic"] == c["messages"] and not c["replayed_or_out_of_sequence"]
                    for c in self.topics.values())
        return {"topics": self.topics, "all_authentic": bool(self.topics) and every}


def read_bag(path: str | Path, key: bytes | None = None) -> RecordedRun:
    """Every state, advisory and reference trajectory of a rosbag2 bag (folder or .mcap file); with ``key``
    also whether each of them authenticates (``RecordedRun.authentication``)."""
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
            checked = BagAuthentication(key) if key is not None else None
            undecodable: dict[str, int] = {}
            for connection, _, raw in reader.messages(connections=connections):
                try:
                    message = reader.deserialize(raw, connection.msgtype)
                except Exception:  # a record that is no such message (a hostile publisher): skipped, said so
                    undecodable[connection.topic] = undecodable.get(connection.topic, 0) + 1
                    if checked is not None:
                        checked.add(connection.topic, raw, None)
                    continue
                messages[connection.topic].append(message)
                if checked is not None:
                    checked.add(connection.topic, raw, int(getattr(message, "sequence", 0)))
            notes += [f"{topic}: {count} records that are no {MESSAGE_TYPES[REFERENCE_TOPICS.get(topic, topic)]} "
                      "skipped" for topic, count in sorted(undecodable.items())]
            types = reader.typestore.types
    except (AnyReaderError, ReaderError, OSError) as error:
        raise _unreadable(path, error) from None
    if not messages[STATE_TOPIC]:
        raise BagError(f"{path}: the {STATE_TOPIC} topic holds no messages")
    state_type, advisory_type, reference_type = (types.get(MESSAGE_TYPES[key]) for key in
                                                 (STATE_TOPIC, ADVISORY_TOPIC, "active"))
    codes = Codes(phases=constant_names(state_type, "PHASE"), statuses=constant_names(advisory_type, "STATUS"),
                  plan_statuses=constant_names(advisory_type, "PLAN"), actions=constant_names(advisory_type, "ACTION"),
                  problems=constant_names(reference_type, "KIND"), sources=constant_names(reference_type, "SOURCE"),
                  engine_failed=getattr(state_type, "ENGINE_FAILED", -1),
                  reasons=constant_names(advisory_type, "REASON"),
                  runway_sources=constant_names(advisory_type, "SOURCE"),
                  performance=constant_names(advisory_type, "PERFORMANCE"))
    references = [_reference(topic, m, notes) for topic in REFERENCE_TOPICS for m in messages[topic]]
    return RecordedRun(path=path, topics=topics, states=_state_columns(messages[STATE_TOPIC], codes),
                       advisories=_advisory_columns(messages[ADVISORY_TOPIC]), codes=codes, references=references,
                       notes=notes, authentication=checked.summary() if checked is not None else None)


def _state_columns(states: list, codes: Codes) -> dict[str, np.ndarray]:
    columns = {name: np.array([getattr(s, name) for s in states], dtype=float) for name in STATE_FIELDS}
    columns["stamp_ns"] = np.array([_stamp_ns(s.header.stamp) for s in states], dtype=np.int64)
    columns["phase"] = np.array([s.phase for s in states], dtype=int)
    status = np.array([list(s.engine_status) for s in states], dtype=int).reshape(len(states), len(ENGINES))
    columns["engine_status"] = status
    columns["engine_failed"] = (status == codes.engine_failed).any(axis=1)
    return columns


def _advisory_columns(advisories: list) -> dict[str, np.ndarray]:
    columns = {name: np.array([getattr(a, name) for a in advisories], dtype=float) for name in ADVISORY_FIELDS}
    columns.update({name: np.array([int(getattr(a, name)) for a in advisories], dtype=int)
                    for name in ADVISORY_FLAGS})
    columns.update({name: np.array([getattr(a, name, np.nan) for a in advisories], dtype=float)
                    for name in ADVISORY_LATER_FIELDS})
    columns.update({name: np.array([int(getattr(a, name, -1)) for a in advisories], dtype=int)
                    for name in ADVISORY_LATER_FLAGS})
    for name in ("reason_detail", "status_detail", "plan_detail"):
        columns[name] = np.array([str(getattr(a, name, "")) for a in advisories], dtype=object)
    columns["states_rejected"] = np.array([int(getattr(a, "states_rejected", 0)) for a in advisories], dtype=int)
    columns["stamp_ns"] = np.array([_stamp_ns(a.header.stamp) for a in advisories], dtype=np.int64)
    columns["state_stamp_ns"] = np.array([_stamp_ns(a.state_stamp) for a in advisories], dtype=np.int64)
    return columns


def _reference(topic: str, message, notes: list) -> RecordedReference:
    times = [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in message.points]
    trajectory = None
    if message.points:
        try:
            trajectory = Trajectory.from_points(times, message.points)
        except TrajectoryError as error:
            notes.append(f"a reference on {topic} is not a trajectory ({error}): left out of the comparisons")
    return RecordedReference(topic=topic, stamp_ns=_stamp_ns(message.header.stamp), problem=int(message.kind),
                             source=int(message.source), active=bool(message.active),
                             solver_status=message.solver_status,
                             runway_required_ft=float(message.runway_required_ft),
                             failure_distance_ft=float(message.failure_distance_ft),
                             failure_height_ft=float(message.failure_height_ft),
                             failure_speed_kn=float(message.failure_speed_kn),
                             start_time_s=float(message.start_time_s), trajectory=trajectory)
