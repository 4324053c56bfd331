"""Bags written the way rosbag2's MCAP storage writes them, and recovered when the recording was killed.

A bag is a folder `<name>/` holding `<name>_0.mcap` and `metadata.yaml`, as
`ros2 bag record -s mcap` (Jazzy) leaves it, so `ros2 bag`, rosbags, the mcap
tools and Foxglove read it: profile `ros2`; one schema per type, named
`pkg/msg/Type`, encoding `ros2msg`, holding the type's .msg text followed by
every nested type's; one channel per topic with `cdr` messages and the
`offered_qos_profiles` and `topic_type_hash` metadata; log time = receive
time, publish time = send time; a `rosbag2` metadata record with the bag
information, written at open and again at close.

Durability: messages are gathered into chunks (compressed with zstd or lz4).
A finished chunk is written, fsync'd and counted in metadata.yaml before the
next message is taken, so a process killed at any moment leaves a file whose
finished chunks all read back with a streaming (non-seeking) MCAP reader, and
a metadata.yaml that counts them (all but the last, if the kill fell between a
chunk and the metadata update). What is lost is the chunk in progress: at most
`chunk_size_bytes` of messages. `recover_bag` then makes the file a complete,
indexed bag again (what `ros2 bag reindex` does for rosbag2). A write that
fails (disk full) cuts the file back to its last finished chunk and stops the
bag with a BagWriteError naming the file and the cause.

No ROS import: the message definitions are read from the installed
`share/<pkg>/msg/<Type>.msg` and `<Type>.json` files.
"""

import errno
import json
import os
import shutil
import struct
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import mcap
import yaml
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer

from ..output import fsync_directory, write_atomically
from .errors import BagError, BagWriteError

try:
    import zstandard
except ImportError:  # then the mcap library writes no zstd either
    zstandard = None

ROSBAG2_VERSION = 9  # the metadata version of rosbag2 in Jazzy
STORAGE_IDENTIFIER = "mcap"
# A killed recorder loses at most the chunk in progress: 128 KiB is about five
# seconds of this package's traffic (rosbag2's default, 768 KiB, would be half a minute).
DEFAULT_CHUNK_SIZE_BYTES = 128 * 1024
COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
INFINITE_NS = 2**63 - 1  # RMW_DURATION_INFINITE
NO_MESSAGE_TIME_NS = 2**63 - 1  # rosbag2's starting time of a bag that has no message
LIBRARY = f"tiltrotor_advisor bag_writer (mcap-python {mcap.__version__})"

# .msg field types that are not messages (rosbag2 lists the same, with wstring added here)
PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})


# --- message definitions ------------------------------------------------------------------

@dataclass(frozen=True)
class MessageDefinition:
    type_name: str  # pkg/msg/Type
    text: str  # the ros2msg "complete message definition": the type's .msg, then every nested type's
    type_hash: str  # RIHS01_..., "" when the installed package has no type description
    encoding: str = "ros2msg"


def _split_type_name(type_name):
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise BagError(f"not a message type name: {type_name!r} (expected pkg/msg/Type)")


def _share_directories(package):
    """Where `package` may be installed: the ament index first, then this interpreter's prefix."""
    try:
        from ament_index_python.packages import get_package_share_directory

        yield Path(get_package_share_directory(package))
    except (ImportError, LookupError, OSError):  # not indexed, or AMENT_PREFIX_PATH unset (a plain venv)
        pass
    yield Path(sys.prefix) / "share" / package


def _interface_file(package, type_, suffix):
    for share in _share_directories(package):
        path = share / "msg" / f"{type_}{suffix}"
        if path.is_file():
            return path
    raise BagError(f"no definition of {package}/msg/{type_} installed (looked for share/{package}/msg/{type_}{suffix} "
                   f"in the ament index and in this Python's prefix)")


def _field_types(msg_text, package):
    """The message types of a .msg text's fields, named as written (a bare name is in `package`)."""
    types = set()
    for line in msg_text.splitlines():
        words = line.split("#", 1)[0].split()
        if len(words) < 2:
            continue
        base = words[0].split("[", 1)[0].split("<=", 1)[0]
        if base in PRIMITIVE_TYPES:
            continue
        types.add(base if "/" in base else f"{package}/{base}")
    return types


def find_message_definition(type_name):
    """The schema text and type hash of an installed message type, as rosbag2 records them."""
    package, type_ = _split_type_name(type_name)
    seen = set()

    def with_nested_types(package, type_):
        text = _interface_file(package, type_, ".msg").read_bytes().decode()
        for nested in sorted(_field_types(text, package)):  # rosbag2: sorted, depth-first, each once
            if nested not in seen:
                seen.add(nested)
                text += "\n" + "=" * 80 + "\n" + f"MSG: {nested}\n" + with_nested_types(*_split_type_name(nested))
        return text

    full_text = with_nested_types(package, type_)
    description = json.loads(_interface_file(package, type_, ".json").read_text())
    hashes = {entry["type_name"]: entry["hash_string"] for entry in description.get("type_hashes", [])}
    return MessageDefinition(f"{package}/msg/{type_}", full_text, hashes.get(f"{package}/msg/{type_}", ""))


# --- QoS ----------------------------------------------------------------------------------

def _rmw_time(ns):
    return {"sec": ns // 10**9, "nsec": ns % 10**9}


@dataclass(frozen=True)
class OfferedQos:
    """One publisher's offered QoS as rosbag2 records it (policy names as rmw spells them, lower case)."""

    history: str = "keep_last"  # keep_last, keep_all, system_default, unknown (what discovery reports)
    depth: int = 10
    reliability: str = "reliable"  # reliable, best_effort, ...
    durability: str = "volatile"  # volatile, transient_local, ...
    deadline_ns: int = 0  # 0: unspecified; INFINITE_NS: infinite
    lifespan_ns: int = 0
    liveliness: str = "system_default"  # automatic, manual_by_topic, ...
    liveliness_lease_duration_ns: int = 0
    avoid_ros_namespace_conventions: bool = False

    def to_rosbag2(self):
        return {
            "history": self.history,
            "depth": self.depth,
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": _rmw_time(self.deadline_ns),
            "lifespan": _rmw_time(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": _rmw_time(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }


class _Rosbag2Dumper(yaml.SafeDumper):
    """Indents lists inside mappings, as yaml-cpp (and so rosbag2) does."""

    def increase_indent(self, flow=False, indentless=False):
        return super().increase_indent(flow, False)


def _dump_yaml(data):
    return yaml.dump(data, Dumper=_Rosbag2Dumper, sort_keys=False, default_flow_style=False, width=1 << 16)


# --- metadata -----------------------------------------------------------------------------

@dataclass
class _Topic:
    name: str
    type_name: str
    qos_profiles: list  # rosbag2 dictionaries
    type_hash: str
    channel_id: int
    serialization_format: str = "cdr"


@dataclass
class _Tally:
    """Messages counted per topic, and the span of their receive times."""

    counts: dict = field(default_factory=dict)
    start_ns: int = NO_MESSAGE_TIME_NS
    end_ns: int = 0

    @property
    def message_count(self):
        return sum(self.counts.values())

    @property
    def duration_ns(self):
        return max(0, self.end_ns - self.start_ns) if self.message_count else 0

    def add(self, topic, log_time_ns, count=1):
        self.counts[topic] = self.counts.get(topic, 0) + count
        self.start_ns = min(self.start_ns, log_time_ns)
        self.end_ns = max(self.end_ns, log_time_ns)

    def merge(self, other):
        for topic, count in other.counts.items():
            self.counts[topic] = self.counts.get(topic, 0) + count
        if other.message_count:
            self.start_ns = min(self.start_ns, other.start_ns)
            self.end_ns = max(self.end_ns, other.end_ns)


def _bag_information(file_name, topics, tally, ros_distro):
    """rosbag2's BagMetadata (version 9) as a dictionary, in rosbag2's key order."""
    return {
        "version": ROSBAG2_VERSION,
        "storage_identifier": STORAGE_IDENTIFIER,
        "duration": {"nanoseconds": tally.duration_ns},
        "starting_time": {"nanoseconds_since_epoch": tally.start_ns},
        "message_count": tally.message_count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": topic.name,
                    "type": topic.type_name,
                    "serialization_format": topic.serialization_format,
                    "offered_qos_profiles": topic.qos_profiles,
                    "type_description_hash": topic.type_hash,
                },
                "message_count": tally.counts.get(topic.name, 0),
            }
            for topic in topics
        ],
        "compression_format": "",  # rosbag2's own (file or message) compression; MCAP compresses chunks
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [{
            "path": file_name,
            "starting_time": {"nanoseconds_since_epoch": tally.start_ns},
            "duration": {"nanoseconds": tally.duration_ns},
            "message_count": tally.message_count,
        }],
        "custom_data": None,
        "ros_distro": ros_distro,
    }


@dataclass(frozen=True)
class BagSummary:
    bag_dir: Path
    message_count: int
    topic_message_counts: dict
    duration_ns: int
    chunk_count: int
    complete: bool  # closed normally, with the MCAP index and summary

    def __str__(self):
        state = "" if self.complete else " (incomplete: finished chunks only)"
        return (f"{self.bag_dir}: {self.message_count} messages on {len(self.topic_message_counts)} topics, "
                f"{self.duration_ns / 1e9:.1f} s, {self.chunk_count} chunks{state}")


# --- writing ------------------------------------------------------------------------------

class _AppendOnlyFile:
    """The stream the MCAP writer writes to: unbuffered, so what was written is what is on disk."""

    def __init__(self, path):
        self.fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self.position = 0

    def write(self, data):
        view = memoryview(data)
        while view:
            written = os.write(self.fd, view)
            self.position += written
            view = view[written:]
        return len(data)

    def tell(self):
        return self.position

    def flush(self):
        pass


class BagWriter:
    """Writes one bag, `bag_dir/<name>_0.mcap` and `bag_dir/metadata.yaml`, name = `bag_dir`'s last part.

        with BagWriter("bags/run1") as bag:
            bag.add_topic("/tiltrotor/state", "tiltrotor_msgs/msg/AircraftState", [OfferedQos()])
            bag.write("/tiltrotor/state", cdr_bytes, log_time_ns=receive_ns, publish_time_ns=send_ns)

    The bag folder must not exist; it is created, with the file, before any
    message is accepted (BagError naming the path otherwise). A failed write
    raises BagWriteError and stops the bag: the finished chunks stay readable.
    Not thread-safe: call from one thread (an rclpy single-threaded executor).
    """

    def __init__(self, bag_dir, *, chunk_size_bytes=DEFAULT_CHUNK_SIZE_BYTES, compression="zstd", ros_distro=None):
        if compression.lower() not in COMPRESSIONS:
            raise ValueError(f"compression {compression!r}: expected one of {', '.join(COMPRESSIONS)}")
        if chunk_size_bytes <= 0:
            raise ValueError(f"chunk_size_bytes must be positive, not {chunk_size_bytes}")
        self.bag_dir = Path(bag_dir)
        self.mcap_path = self.bag_dir / f"{self.bag_dir.name}_0.mcap"
        self.metadata_path = self.bag_dir / "metadata.yaml"
        self.ros_distro = ros_distro or os.environ.get("ROS_DISTRO", "jazzy")  # the ros-jazzy wheels do not set it
        self._topics = {}
        self._schema_ids = {}
        self._durable = _Tally()  # messages of finished chunks: on disk and fsync'd
        self._pending = _Tally()  # messages of the chunk in progress
        self._chunk_count = 0
        self._committed_position = 0
        self._failure = None
        self._closed = False

        if self.bag_dir.exists():
            raise BagError(f"bag directory already exists ({self.bag_dir}): a bag is never overwritten, "
                           "choose another bag name")
        try:
            self.bag_dir.mkdir(parents=True)
            self._file = _AppendOnlyFile(self.mcap_path)
        except OSError as error:
            raise BagError(f"cannot create the bag {self.mcap_path}: {error}") from error
        self._mcap = Writer(self._file, chunk_size=chunk_size_bytes,
                            compression=COMPRESSIONS[compression.lower()], enable_crcs=True)
        try:
            self._mcap.start(profile="ros2", library=LIBRARY)
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": self._serialized_metadata()})
            self._commit()
            fsync_directory(self.bag_dir)
        except OSError as error:
            os.close(self._file.fd)
            raise BagError(f"cannot write the new bag {self.mcap_path}: {error}") from error

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    @property
    def topics(self):
        return list(self._topics)

    def add_topic(self, name, type_name, offered_qos_profiles=(), *, definition=None):
        """A topic to record: its schema (the installed definition of `type_name`) and its channel.

        `offered_qos_profiles`: the publishers' OfferedQos, recorded for playback to offer the same.
        """
        definition = definition or find_message_definition(type_name)
        self._add_topic(name, definition, [qos.to_rosbag2() for qos in offered_qos_profiles])

    def _add_topic(self, name, definition, qos_profiles, serialization_format="cdr"):
        if name in self._topics:
            if self._topics[name].type_name != definition.type_name:
                raise BagError(f"topic {name} is recorded as {self._topics[name].type_name}, "
                               f"not {definition.type_name}")
            return
        self._check_writable()
        if definition.type_name not in self._schema_ids:
            self._schema_ids[definition.type_name] = self._apply(
                self._mcap.register_schema, definition.type_name, definition.encoding, definition.text.encode())
        metadata = {"offered_qos_profiles": _dump_yaml(qos_profiles).rstrip("\n"),
                    "topic_type_hash": definition.type_hash}
        channel_id = self._apply(self._mcap.register_channel, name, serialization_format,
                                 self._schema_ids[definition.type_name], metadata)
        self._topics[name] = _Topic(name, definition.type_name, qos_profiles, definition.type_hash, channel_id,
                                    serialization_format)

    def write(self, topic, data, log_time_ns, publish_time_ns=None):
        """Record one serialized (CDR) message received at `log_time_ns` and sent at `publish_time_ns`."""
        self._check_writable()
        if topic not in self._topics:
            raise BagError(f"topic {topic} was not added to the bag {self.bag_dir} (add_topic first)")
        self._pending.add(topic, log_time_ns)
        self._apply(self._mcap.add_message, self._topics[topic].channel_id, log_time_ns, bytes(data),
                    log_time_ns if publish_time_ns is None else publish_time_ns)

    def close(self):
        """Write the last chunk, the rosbag2 metadata record, the index and the final metadata.yaml."""
        if self._closed or self._failure is not None:
            return self.summary
        self._apply(self._mcap.flush)  # the last chunk, on its own so that its messages count below
        self._apply(self._mcap.add_metadata, "rosbag2", {"serialized_metadata": self._serialized_metadata()})
        self._apply(self._mcap.finish)
        os.close(self._file.fd)
        self._closed = True
        return self.summary

    @property
    def summary(self):
        tally = self._durable
        return BagSummary(self.bag_dir, tally.message_count, dict(tally.counts), tally.duration_ns,
                          self._chunk_count, self._closed)

    def _check_writable(self):
        if self._failure is not None:
            raise BagWriteError(f"the bag {self.mcap_path} stopped after a failed write ({self._failure})")
        if self._closed:
            raise BagError(f"the bag {self.mcap_path} is closed")

    def _apply(self, operation, *args):
        """Run one MCAP writer operation; when it has written a chunk, make that chunk durable."""
        try:
            result = operation(*args)
            if self._file.position != self._committed_position:
                self._commit()
        except OSError as error:
            self._fail(error)
        return result

    def _commit(self):
        os.fsync(self._file.fd)
        self._committed_position = self._file.position
        if self._pending.message_count:
            self._chunk_count += 1
            self._durable.merge(self._pending)
            self._pending = _Tally()
        write_atomically(self.metadata_path, self._metadata_yaml(), durable=True)

    def _fail(self, error):
        """Cut the file back to its last finished chunk, count what it holds, and stop."""
        self._failure = error
        lost = self._pending.message_count
        try:
            os.ftruncate(self._file.fd, self._committed_position)
            os.fsync(self._file.fd)
        except OSError:
            pass
        finally:
            os.close(self._file.fd)
        try:
            write_atomically(self.metadata_path, self._metadata_yaml(), durable=True)
            metadata_note = f"{self.metadata_path} counts them"
        except OSError as metadata_error:
            metadata_note = f"{self.metadata_path} could not be updated ({metadata_error.strerror})"
        raise BagWriteError(
            f"writing the bag file {self.mcap_path} failed: {error.strerror or error} "
            f"({errno.errorcode.get(error.errno, type(error).__name__)}); recording stopped. "
            f"The {self._durable.message_count} messages of the {self._chunk_count} finished chunks are kept "
            f"(the file is cut back to {self._committed_position} bytes, readable as a stream; "
            f"{metadata_note}); the {lost} messages of the chunk in progress are lost. "
            f"recover_bag('{self.bag_dir}') makes it a complete, indexed bag.") from error

    def _bag_information(self):
        return _bag_information(self.mcap_path.name, self._topics.values(), self._durable, self.ros_distro)

    def _serialized_metadata(self):
        return _dump_yaml(self._bag_information())

    def _metadata_yaml(self):
        return _dump_yaml({"rosbag2_bagfile_information": self._bag_information()})


# --- recovery -----------------------------------------------------------------------------

@dataclass
class _Readable:
    """What a streaming reader gets from an MCAP file before its end or its first damaged record."""

    schemas: dict = field(default_factory=dict)
    channels: dict = field(default_factory=dict)
    messages: list = field(default_factory=list)
    ros_distro: str = ""
    compression: str = "zstd"
    has_header: bool = False
    complete: bool = False  # the file ends with its footer
    damage: str = ""


# what reading a cut or damaged record raises (CRC mismatch: ValueError; lz4: RuntimeError; zstd: ZstdError)
_DAMAGE = (McapError, ValueError, struct.error, RuntimeError, EOFError, *(
    [zstandard.ZstdError] if zstandard is not None else []))


def _read_readable(path):
    readable = _Readable()
    in_data_section = True

    def take(record):
        if isinstance(record, Schema):
            readable.schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            readable.channels.setdefault(record.id, record)
        elif isinstance(record, Message) and in_data_section:
            readable.messages.append(record)
        elif isinstance(record, Metadata) and record.name == "rosbag2":
            information = yaml.safe_load(record.metadata.get("serialized_metadata", "")) or {}
            readable.ros_distro = information.get("ros_distro", readable.ros_distro)

    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, emit_chunks=True, validate_crcs=True).records:
                if isinstance(record, Chunk):
                    inner = breakup_chunk(record, validate_crc=True)  # a damaged chunk is dropped whole
                    readable.compression = record.compression or "none"
                    for chunk_record in inner:
                        take(chunk_record)
                elif isinstance(record, Header):
                    readable.has_header = True
                elif isinstance(record, DataEnd):
                    in_data_section = False
                elif isinstance(record, Footer):
                    readable.complete = True
                else:
                    take(record)
        except _DAMAGE as error:
            readable.damage = f"{type(error).__name__}: {error}" if str(error) else type(error).__name__
    return readable


def recover_bag(bag_dir, *, keep_original=True):
    """Make a bag whose recording was killed or cut short complete and indexed again; returns its summary.

    Every message a streaming reader gets from the start of the file is kept,
    with its times, schema, QoS and type hash; the torn tail (the chunk that was
    being written) is dropped. The file is rewritten (the original is kept as
    `<file>.truncated` unless `keep_original` is false) and metadata.yaml is
    rebuilt from it. A complete file is left as it is; only its metadata.yaml
    is rebuilt.
    """
    bag_dir = Path(bag_dir)
    files = sorted(bag_dir.glob("*.mcap"))
    if len(files) != 1:
        raise BagError(f"{bag_dir} holds {len(files)} .mcap files; recover_bag handles bags of one file")
    path = files[0]
    readable = _read_readable(path)
    if not readable.has_header:
        raise BagError(f"{path} is not an MCAP file, or lost even its header: {readable.damage}")

    topics = []
    for channel in readable.channels.values():
        schema = readable.schemas.get(channel.schema_id)
        type_name = schema.name if schema else ""
        qos_profiles = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "")) or []
        topics.append(_Topic(channel.topic, type_name, qos_profiles, channel.metadata.get("topic_type_hash", ""),
                             channel.id, channel.message_encoding))
    tally = _Tally()
    topic_of_channel = {channel.id: channel.topic for channel in readable.channels.values()}
    for message in readable.messages:
        tally.add(topic_of_channel[message.channel_id], message.log_time)
    ros_distro = readable.ros_distro or os.environ.get("ROS_DISTRO", "jazzy")

    if readable.complete:
        information = _bag_information(path.name, topics, tally, ros_distro)
        write_atomically(bag_dir / "metadata.yaml", _dump_yaml({"rosbag2_bagfile_information": information}), durable=True)
        return BagSummary(bag_dir, tally.message_count, dict(tally.counts), tally.duration_ns, 0, True)

    work = Path(tempfile.mkdtemp(dir=bag_dir.parent, prefix=f".{bag_dir.name}.recover-"))
    try:
        compression = readable.compression if readable.compression in COMPRESSIONS else "zstd"
        rebuilt = BagWriter(work / bag_dir.name, compression=compression, ros_distro=ros_distro)
        if rebuilt.mcap_path.name != path.name:
            raise BagError(f"{path} is not named after its bag folder ({rebuilt.mcap_path.name}); "
                           "recover_bag handles bags written by BagWriter or rosbag2")
        for topic, channel in zip(topics, readable.channels.values()):
            schema = readable.schemas.get(channel.schema_id)
            definition = MessageDefinition(topic.type_name, schema.data.decode() if schema else "", topic.type_hash,
                                           schema.encoding if schema else "")
            rebuilt._add_topic(topic.name, definition, topic.qos_profiles, topic.serialization_format)
        for message in readable.messages:
            rebuilt.write(topic_of_channel[message.channel_id], message.data, message.log_time, message.publish_time)
        summary = rebuilt.close()
        if keep_original:
            os.replace(path, path.with_name(path.name + ".truncated"))
        os.replace(rebuilt.mcap_path, path)
        os.replace(rebuilt.metadata_path, bag_dir / "metadata.yaml")
        fsync_directory(bag_dir)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return BagSummary(bag_dir, summary.message_count, summary.topic_message_counts, summary.duration_ns,
                      summary.chunk_count, True)
