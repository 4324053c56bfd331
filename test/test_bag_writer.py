"""BagWriter and recover_bag without DDS: bags read back with rosbags and mcap_ros2, metadata as rosbag2
writes it, every finished chunk surviving a SIGKILL or a full disk."""

import json
import os
import resource
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Twist
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Chunk, Message, MessageIndex
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Path as PathMessage
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as RosbagsWriter
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from std_msgs.msg import String
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory, TrajectoryPoint

from tiltrotor_advisor.recording.bag_writer import BagWriter
from tiltrotor_advisor.recording.message_definitions import find_message_definition
from tiltrotor_advisor.recording.metadata import NO_MESSAGE_TIME_NS, OfferedQos
from tiltrotor_advisor.recording.recovery import recover_bag
from tiltrotor_advisor.recording.errors import BagError

T0 = 1_700_000_000_000_000_000
LATCHED = OfferedQos(depth=1, durability="transient_local")

# rosbag2's BagMetadata keys in the order its YAML encoder writes them (rosbag2_storage/yaml.hpp, Jazzy)
ROSBAG2_KEYS = ["version", "storage_identifier", "duration", "starting_time", "message_count",
                "topics_with_message_count", "compression_format", "compression_mode", "relative_file_paths",
                "files", "custom_data", "ros_distro"]
QOS_KEYS = ["history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
            "liveliness_lease_duration", "avoid_ros_namespace_conventions"]


def trajectory():
    points = []
    for i in range(3):
        point = TrajectoryPoint(distance_ft=100.0 * i, height_ft=5.0 * i)
        point.time_from_start.sec = i
        points.append(point)
    return ReferenceTrajectory(kind=ReferenceTrajectory.KIND_RTO, solver_status="optimal", runway_required_ft=812.5,
                               points=points)


def sample_messages():
    """(topic, type, message, offered QoS) of every type the nodes publish, ours and common_interfaces'."""
    path = PathMessage(poses=[PoseStamped(), PoseStamped()])
    path.poses[1].pose.position.x = 42.0
    diagnostics = DiagnosticArray(status=[DiagnosticStatus(name="advisor", message="ok",
                                                           values=[KeyValue(key="plan", value="precomputed")])])
    messages = [
        ("/tiltrotor/reference/rto", "tiltrotor_msgs/msg/ReferenceTrajectory", trajectory(), LATCHED),
        ("/tiltrotor/reference/rto_path", "nav_msgs/msg/Path", path, LATCHED),
        ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", diagnostics, OfferedQos()),
        ("/twist", "geometry_msgs/msg/Twist", Twist(), OfferedQos(reliability="best_effort")),
        ("/time", "builtin_interfaces/msg/Time", Time(sec=12, nanosec=34), OfferedQos()),
        ("/chatter", "std_msgs/msg/String", String(data="hello"), OfferedQos()),
    ]
    for i in range(20):
        state = AircraftState(time_s=0.02 * i, distance_ft=3.0 * i, engine_status=[0, i % 2])
        state.header.frame_id = "runway"
        messages.append(("/tiltrotor/state", "tiltrotor_msgs/msg/AircraftState", state, OfferedQos()))
        messages.append(("/tiltrotor/advisory", "tiltrotor_msgs/msg/Advisory",
                         Advisory(state_time_s=state.time_s, status_detail="ok", rto_margin_ft=100.0 - i),
                         OfferedQos()))
    return messages


def write_sample_bag(bag_dir, **options):
    messages = sample_messages()
    with BagWriter(bag_dir, **options) as bag:
        for topic, type_name, _, qos in messages:
            bag.add_topic(topic, type_name, [qos])
        for i, (topic, _, message, _) in enumerate(messages):
            bag.write(topic, serialize_message(message), log_time_ns=T0 + 10_000_000 * i,
                      publish_time_ns=T0 + 10_000_000 * i - 1_000)
    return messages


def key_fields(message):
    """A few fields that identify a message, whichever library decoded it."""
    for name in ("time_s", "runway_required_ft", "data", "sec", "state_time_s"):
        if hasattr(message, name):
            return getattr(message, name)
    if hasattr(message, "poses"):
        return message.poses[1].pose.position.x
    if hasattr(message, "status"):
        return message.status[0].values[0].value
    return message.linear.x


def stream_messages(mcap_path):
    """Every message a non-seeking reader gets from the start of the file, until it ends or is cut."""
    messages, chunks, indexed = [], 0, 0
    with open(mcap_path, "rb") as stream:
        try:
            for record in StreamReader(stream, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    chunks += 1
                    messages += [r for r in breakup_chunk(record) if isinstance(r, Message)]
                elif isinstance(record, MessageIndex):
                    indexed += len(record.records)
        except EndOfFile:
            pass
    return messages, chunks, indexed


def metadata(bag_dir):
    return yaml.safe_load((Path(bag_dir) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_bag_reads_back_with_rosbags_and_mcap_ros2(tmp_path, compression):
    bag_dir = tmp_path / "sample"
    messages = write_sample_bag(bag_dir, compression=compression, chunk_size_bytes=2048)
    expected = [(topic, T0 + 10_000_000 * i, key_fields(message)) for i, (topic, _, message, _) in enumerate(messages)]

    # rosbags builds its types from the bag's schemas and checks each against the recorded RIHS01 hash
    with AnyReader([bag_dir]) as reader:
        assert {c.topic: c.digest for c in reader.connections} == {
            topic: find_message_definition(type_name).type_hash for topic, type_name, _, _ in messages}
        for connection in reader.connections:
            assert reader.typestore.hash_rihs01(connection.msgtype) == connection.digest
        got = [(c.topic, t, key_fields(reader.deserialize(raw, c.msgtype))) for c, t, raw in reader.messages()]
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
    assert got == expected
    assert qos["/tiltrotor/reference/rto"].durability.name == "TRANSIENT_LOCAL"
    assert qos["/tiltrotor/reference/rto"].depth == 1
    assert qos["/twist"].reliability.name == "BEST_EFFORT"

    with open(bag_dir / "sample_0.mcap", "rb") as stream:
        decoded = list(make_reader(stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    assert [(c.topic, m.log_time, key_fields(ros)) for _, c, m, ros in decoded] == expected
    assert all(m.publish_time == m.log_time - 1_000 for _, _, m, _ in decoded)

    with open(bag_dir / "sample_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    assert {s.name: s.encoding for s in summary.schemas.values()} == {
        type_name: "ros2msg" for _, type_name, _, _ in messages}
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
    for channel in summary.channels.values():
        assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        assert list(yaml.safe_load(channel.metadata["offered_qos_profiles"])[0]) == QOS_KEYS
    assert {i.compression for i in summary.chunk_indexes} == {"" if compression == "none" else compression}
    assert len(summary.chunk_indexes) > 1
    assert yaml.safe_load(records["rosbag2"]["serialized_metadata"])["message_count"] == len(messages)


def test_schema_is_the_complete_ros2msg_definition():
    definition = find_message_definition("tiltrotor_msgs/msg/ReferenceTrajectory")
    share = Path(sys.prefix) / "share"
    sections = definition.text.split("\n" + "=" * 80 + "\n")
    assert sections[0] == (share / "tiltrotor_msgs/msg/ReferenceTrajectory.msg").read_text()
    # nested types depth-first in sorted order, each once, named as the .msg files write them
    assert [s.splitlines()[0] for s in sections[1:]] == [
        "MSG: std_msgs/Header", "MSG: builtin_interfaces/Time",
        "MSG: tiltrotor_msgs/TrajectoryPoint", "MSG: builtin_interfaces/Duration"]
    assert sections[3].split("\n", 1)[1] == (share / "tiltrotor_msgs/msg/TrajectoryPoint.msg").read_text()
    # the hash is the one rosidl generated, and rosbags computes the same from the text alone
    typestore = get_typestore(Stores.EMPTY)
    typestore.register(get_types_from_msg(definition.text, definition.type_name))
    assert definition.type_hash == typestore.hash_rihs01("tiltrotor_msgs/msg/ReferenceTrajectory")
    with pytest.raises(BagError, match="no definition of tiltrotor_msgs/msg/NoSuchType"):
        find_message_definition("tiltrotor_msgs/msg/NoSuchType")


def test_metadata_yaml_is_what_rosbag2_writes(tmp_path):
    bag = BagWriter(tmp_path / "run", chunk_size_bytes=1024)
    at_open = metadata(tmp_path / "run")  # written before any message: a killed bag has one
    assert list(at_open) == ROSBAG2_KEYS
    assert (at_open["message_count"], at_open["topics_with_message_count"]) == (0, [])
    assert at_open["starting_time"]["nanoseconds_since_epoch"] == NO_MESSAGE_TIME_NS
    bag.add_topic("/tiltrotor/state", "tiltrotor_msgs/msg/AircraftState", [OfferedQos()])
    bag.add_topic("/tiltrotor/reference/cto", "tiltrotor_msgs/msg/ReferenceTrajectory", [LATCHED])
    for i in range(30):
        bag.write("/tiltrotor/state", serialize_message(AircraftState(time_s=0.02 * i)), T0 + 20_000_000 * i)
    bag.write("/tiltrotor/reference/cto", serialize_message(trajectory()), T0 + 5)
    summary = bag.close()
    assert (summary.message_count, summary.complete) == (31, True)

    info = metadata(tmp_path / "run")
    assert list(info) == ROSBAG2_KEYS
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["message_count"] == 31
    assert info["starting_time"] == {"nanoseconds_since_epoch": T0}
    assert info["duration"] == {"nanoseconds": 29 * 20_000_000}
    assert info["relative_file_paths"] == ["run_0.mcap"]
    assert info["files"] == [{"path": "run_0.mcap", "starting_time": {"nanoseconds_since_epoch": T0},
                              "duration": {"nanoseconds": 29 * 20_000_000}, "message_count": 31}]
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
    assert counts == {"/tiltrotor/state": 30, "/tiltrotor/reference/cto": 1}
    cto = info["topics_with_message_count"][1]["topic_metadata"]
    assert cto["type"] == "tiltrotor_msgs/msg/ReferenceTrajectory" and cto["serialization_format"] == "cdr"
    assert cto["offered_qos_profiles"] == [LATCHED.to_rosbag2()]
    assert cto["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert cto["type_description_hash"] == find_message_definition(cto["type"]).type_hash

    # rosbags writes rosbag2 version 9 independently: the same keys at every level, the same QoS
    rosbags_qos = Qos(QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE, QosTime(0, 0),
                      QosTime(0, 0), QosLiveliness.SYSTEM_DEFAULT, QosTime(0, 0), False)
    with RosbagsWriter(tmp_path / "reference", version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection("/tiltrotor/state", "tiltrotor_msgs/msg/AircraftState",
                                           msgdef="", rihs01="RIHS01_0", offered_qos_profiles=[rosbags_qos])
        writer.write(connection, T0, serialize_message(AircraftState()))
    reference = metadata(tmp_path / "reference")

    def keys(tree):
        if isinstance(tree, dict):
            return {k: keys(v) for k, v in tree.items()}
        return [keys(v) for v in tree[:1]] if isinstance(tree, list) else None

    assert keys(info) == keys(reference)
    assert info["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"] == \
        reference["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"]


def test_unwritable_folder_or_existing_bag_is_refused_before_writing(tmp_path):
    not_a_folder = tmp_path / "a_file"
    not_a_folder.write_text("")
    with pytest.raises(BagError, match=f"cannot create the bag {not_a_folder}/run/run_0.mcap"):
        BagWriter(not_a_folder / "run")
    existing = tmp_path / "existing"
    existing.mkdir()
    (existing / "keep.txt").write_text("recorded earlier")
    with pytest.raises(BagError, match=f"bag directory already exists \\({existing}\\)"):
        BagWriter(existing)
    assert [p.name for p in existing.iterdir()] == ["keep.txt"]


def run_child(code, *args, **popen):
    """Run `code` with `args` in a fresh interpreter with the venv's Python."""
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code), *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **popen)


# a writer process: String messages "message <i>", 1 KiB chunks
WRITER_CHILD = """
    import sys
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    from tiltrotor_advisor.recording.bag_writer import BagWriter
    from tiltrotor_advisor.recording.metadata import OfferedQos
    bag = BagWriter(sys.argv[1], chunk_size_bytes=1024, compression=sys.argv[2])
    bag.add_topic("/chatter", "std_msgs/msg/String", [OfferedQos()])
    """


def test_sigkill_keeps_every_finished_chunk_and_recover_bag_completes_it(tmp_path):
    bag_dir = tmp_path / "killed"
    child = run_child(WRITER_CHILD + """
    i = 0
    while True:  # writing when killed
        bag.write("/chatter", serialize_message(String(data=f"message {i}")), 1_000 + i)
        i += 1
        if i == 300:
            print("300 written", flush=True)
    """, bag_dir, "zstd")
    line = child.stdout.readline()
    assert line == "300 written\n", child.stderr.read()
    child.send_signal(signal.SIGKILL)
    child.wait(timeout=10)

    read, chunks, indexed = stream_messages(bag_dir / "killed_0.mcap")
    per_chunk = 1024 // 40 + 1  # a String record here is over 40 bytes
    # every message of every finished chunk decodes; the last chunk's message index may be missing, if the
    # kill fell between the chunk's write and its index's
    assert indexed <= len(read) <= indexed + per_chunk
    assert [m.log_time for m in read] == [1_000 + i for i in range(len(read))]  # a prefix, no gap
    assert len(read) >= 300 - per_chunk and chunks >= 10
    # metadata.yaml, rewritten after each chunk's fsync, is at most one chunk behind
    assert 0 <= len(read) - metadata(bag_dir)["message_count"] <= per_chunk
    kept = len(read)

    summary = recover_bag(bag_dir)
    assert summary.message_count == kept and summary.complete
    assert (bag_dir / "killed_0.mcap.truncated").exists()
    with AnyReader([bag_dir]) as reader:
        got = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert got == [f"message {i}" for i in range(kept)]
    assert metadata(bag_dir)["message_count"] == kept


def test_recover_bag_drops_a_torn_last_chunk(tmp_path):
    bag_dir = tmp_path / "torn"
    write_sample_bag(bag_dir, chunk_size_bytes=1024)
    mcap_path = bag_dir / "torn_0.mcap"
    written, _, _ = stream_messages(mcap_path)
    with open(mcap_path, "rb") as stream:
        last = make_reader(stream).get_summary().chunk_indexes[-1]
    os.truncate(mcap_path, last.chunk_start_offset + last.chunk_length // 2)  # power lost mid-write

    read, _, _ = stream_messages(mcap_path)
    in_last_chunk = [m for m in written if last.message_start_time <= m.log_time <= last.message_end_time]
    assert read == written[:len(written) - len(in_last_chunk)] and in_last_chunk
    summary = recover_bag(bag_dir, keep_original=False)
    assert summary.message_count == len(read)
    assert not (bag_dir / "torn_0.mcap.truncated").exists()
    with AnyReader([bag_dir]) as reader:
        assert [t for _, t, _ in reader.messages()] == [m.log_time for m in read]
    assert recover_bag(bag_dir).message_count == len(read)  # a complete bag: only metadata.yaml rebuilt


def test_full_disk_stops_the_bag_and_keeps_the_finished_chunks(tmp_path):
    bag_dir = tmp_path / "full"
    limit = 20_000

    def file_size_limit():  # the honest unprivileged disk-full: writes past the limit fail with EFBIG
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    child = run_child(WRITER_CHILD + """
    import json
    from tiltrotor_advisor.recording.errors import BagWriteError
    try:
        for i in range(100_000):
            bag.write("/chatter", serialize_message(String(data=f"message {i}" + "x" * 100)), 1_000 + i)
    except BagWriteError as error:
        first = str(error)
    try:
        bag.write("/chatter", serialize_message(String(data="after")), 0)
    except BagWriteError as error:
        again = str(error)
    print(json.dumps({"error": first, "again": again, "attempted": i + 1, "kept": bag.close().message_count}))
    """, bag_dir, "none", preexec_fn=file_size_limit)
    out, err = child.communicate(timeout=30)
    assert child.returncode == 0, err
    result = json.loads(out)
    mcap_path = bag_dir / "full_0.mcap"
    assert f"writing the bag file {mcap_path} failed: File too large (EFBIG)" in result["error"]
    assert "stopped after a failed write" in result["again"]

    read, _, _ = stream_messages(mcap_path)
    assert os.path.getsize(mcap_path) <= limit
    assert result["kept"] == len(read) == metadata(bag_dir)["message_count"] > 50
    assert result["attempted"] - result["kept"] <= 1024 // 100 + 1  # only the chunk in progress is lost
    assert [m.log_time for m in read] == [1_000 + i for i in range(len(read))]

    assert recover_bag(bag_dir).message_count == len(read)
    with AnyReader([bag_dir]) as reader:
        assert sum(1 for _ in reader.messages()) == len(read)
