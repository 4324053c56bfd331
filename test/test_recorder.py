"""The recorder node against a publisher in another process, over DDS on loopback (a private domain per test):
SIGINT and SIGTERM close a complete bag, SIGKILL keeps the finished chunks, an unwritable folder exits 2,
a full disk (a file-size limit) exits 1 with the finished chunks readable."""

import os
import random
import resource
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, MessageIndex, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from tiltrotor_advisor.recording.recovery import recover_bag
from tiltrotor_advisor.launch import private_domain_ids, ros_environment

RECORDER = Path(sys.executable).with_name("recorder_node")
PUBLISHER = Path(__file__).with_name("publisher_tiltrotor.py")
DOMAIN_IDS = random.sample(private_domain_ids(), 20)  # one per test, so that lingering processes never cross
LATCHED_TOPICS = [f"/tiltrotor/reference/{name}{suffix}" for name in ("cto", "rto", "active")
                  for suffix in ("", "_path")]


class Process:
    """A child process whose output (stdout and stderr) is read in the background, so that a test can wait
    for a line."""

    def __init__(self, command, env, **popen):
        self.popen = subprocess.Popen([str(c) for c in command], env=env, stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True, **popen)
        self.lines = []
        self._changed = threading.Condition()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.popen.stdout:
            with self._changed:
                self.lines.append(line)
                self._changed.notify_all()
        with self._changed:
            self._changed.notify_all()

    @property
    def output(self):
        return "".join(self.lines)

    def wait_for(self, text, timeout_s):
        deadline = time.monotonic() + timeout_s
        with self._changed:
            while text not in self.output:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or (self.popen.poll() is not None and not self._changed.wait(0.2)):
                    raise AssertionError(f"{self.popen.args[:2]} printed no {text!r} within {timeout_s} s:\n"
                                         f"{self.output}")
                self._changed.wait(remaining)

    def exit_code(self, timeout_s=30):
        """Wait for the process to end by itself; one that does not is aborted, and the test fails with its output
        and, from faulthandler, where each of its threads was."""
        try:
            code = self.popen.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.popen.send_signal(signal.SIGABRT)
            self.popen.wait(10)
            self.reader.join(10)
            raise AssertionError(f"{self.popen.args[:2]} still running after {timeout_s} s:\n{self.output}") from None
        self.reader.join(timeout_s)  # it ends at the end of the output: every line is in
        return code

    def stop(self, signal_number=signal.SIGINT, timeout_s=20):
        if self.popen.poll() is None:
            self.popen.send_signal(signal_number)
        return self.exit_code(timeout_s)


@pytest.fixture
def ros(tmp_path):
    """Starts processes on a private DDS domain confined to loopback; ends those still running."""
    started = []
    env = dict(ros_environment(DOMAIN_IDS.pop()), ROS_LOG_DIR=str(tmp_path / "ros_log"), PYTHONFAULTHANDLER="1")

    def start(*command, **popen):
        process = Process(command, env, **popen)
        started.append(process)
        return process

    yield start
    for process in started:
        if process.popen.poll() is None:
            process.popen.kill()
            process.popen.wait(10)


def recorder(start, bag_folder, bag_name, *parameters, **popen):
    arguments = [f"bag_folder:={bag_folder}", f"bag_name:={bag_name}", *parameters]
    return start(RECORDER, "--ros-args", *[a for p in arguments for a in ("-p", p)], **popen)


def publisher(start, count, *options):
    return start(sys.executable, PUBLISHER, "--count", count, *options)


def stream_read(mcap_path):
    """Decode what a non-seeking reader gets from the file: [(topic, log_time, publish_time, message)], and how
    many messages the finished chunks' message indexes list."""
    schemas, channels, decoded, indexed = {}, {}, [], 0
    factory = DecoderFactory()
    with open(mcap_path, "rb") as stream:
        try:
            for record in StreamReader(stream, emit_chunks=True).records:
                if isinstance(record, MessageIndex):
                    indexed += len(record.records)
                for inner in breakup_chunk(record) if isinstance(record, Chunk) else [record]:
                    if isinstance(inner, Schema):
                        schemas[inner.id] = inner
                    elif isinstance(inner, Channel):
                        channels[inner.id] = inner
                    elif isinstance(inner, Message):
                        channel = channels[inner.channel_id]
                        decode = factory.decoder_for(channel.message_encoding, schemas[channel.schema_id])
                        decoded.append((channel.topic, inner.log_time, inner.publish_time, decode(inner.data)))
        except EndOfFile:  # a bag cut short ends without its summary
            pass
    return decoded, indexed


def wait_until(condition, timeout_s, period_s=0.05):
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"not met within {timeout_s:g} s")
        time.sleep(period_s)


def metadata(bag_dir):
    return yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def state_indices(decoded):
    """Which states were recorded: the publisher's state i has distance_ft = 2 i."""
    return [round(m.distance_ft / 2) for topic, _, _, m in decoded if topic == "/tiltrotor/state"]


def test_sigint_closes_a_complete_bag_with_every_message(ros, tmp_path):
    pub = publisher(ros, 150)
    pub.wait_for("latched", 30)  # the references are published before the recorder exists
    rec = recorder(ros, tmp_path, "run")
    pub.wait_for("done 150", 60)  # every message acknowledged by the recorder's subscriptions
    assert rec.stop(signal.SIGINT) == 0, rec.output
    assert f"recorder: bag {tmp_path / 'run'}: 309 messages on 9 topics" in rec.output

    bag_dir = tmp_path / "run"
    with AnyReader([bag_dir]) as reader:  # complete and indexed: rosbags reads it, type hashes checked
        connections = {c.topic: c for c in reader.connections}
        messages = [(c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in reader.messages()]
    states = [m for topic, _, m in messages if topic == "/tiltrotor/state"]
    advisories = [m for topic, _, m in messages if topic == "/tiltrotor/advisory"]
    assert [round(s.time_s * 50) for s in states] == list(range(150))  # every state, in order
    assert [round(a.state_time_s * 50) for a in advisories] == list(range(150))
    assert [m.status[0].message for topic, _, m in messages if topic == "/diagnostics"] == [
        "state 0", "state 50", "state 100"]
    for topic in LATCHED_TOPICS:  # published before the recorder subscribed, received through TRANSIENT_LOCAL
        assert connections[topic].msgcount == 1
        assert connections[topic].ext.offered_qos_profiles[0].durability.name == "TRANSIENT_LOCAL"
    cto = next(m for topic, _, m in messages if topic == "/tiltrotor/reference/cto")
    assert len(cto.points) == 50 and cto.points[49].distance_ft == 490.0
    assert connections["/tiltrotor/state"].ext.offered_qos_profiles[0].durability.name == "VOLATILE"
    assert connections["/tiltrotor/state"].msgtype == "tiltrotor_msgs/msg/AircraftState"

    info = metadata(bag_dir)
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
    assert counts == {"/tiltrotor/state": 150, "/tiltrotor/advisory": 150, "/diagnostics": 3,
                      **{topic: 1 for topic in LATCHED_TOPICS}}
    assert info["message_count"] == 309 and info["duration"]["nanoseconds"] > 2.9e9

    # publish time = the publisher's send time (its header stamp, taken just before), log time = receive time
    with open(bag_dir / "run_0.mcap", "rb") as stream:
        sent = [(m.publish_time, m.log_time, ros_msg.header.stamp) for _, c, m, ros_msg in
                make_reader(stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                    topics=["/tiltrotor/state"])]
    for publish_time, log_time, stamp in sent:
        assert 0 <= publish_time - (stamp.sec * 10**9 + stamp.nanosec) < 50_000_000
        assert 0 < log_time - publish_time < 500_000_000


def test_sigterm_closes_the_bag_and_exits_0(ros, tmp_path):
    rec = recorder(ros, tmp_path, "quiet", "compression:=lz4")
    rec.wait_for("recording to", 30)
    assert rec.stop(signal.SIGTERM) == 0, rec.output
    assert f"recorder: bag {tmp_path / 'quiet'}: 0 messages" in rec.output
    with open(tmp_path / "quiet" / "quiet_0.mcap", "rb") as stream:
        assert make_reader(stream).get_summary() is not None  # closed: indexed, with its footer
    assert metadata(tmp_path / "quiet")["message_count"] == 0


def test_sigkill_mid_run_keeps_every_message_of_the_finished_chunks(ros, tmp_path):
    pub = publisher(ros, 100_000)
    rec = recorder(ros, tmp_path, "killed", "chunk_size_bytes:=4096")
    pub.wait_for("streaming", 60)
    # until a few chunks are on disk: metadata.yaml counts the messages of every chunk fsync'd
    wait_until(lambda: (tmp_path / "killed" / "metadata.yaml").exists()
               and metadata(tmp_path / "killed")["message_count"] >= 200, timeout_s=60.0)
    killed_ns = time.time_ns()
    rec.popen.kill()
    rec.popen.wait(10)
    pub.stop()

    bag_dir = tmp_path / "killed"
    decoded, indexed = stream_read(bag_dir / "killed_0.mcap")
    # every message of every finished chunk decodes; the last chunk's index may be missing, if the kill fell
    # between the two writes (no message here is under 100 bytes, so a 4 KiB chunk holds at most 41)
    per_chunk = 4096 // 100 + 1
    assert indexed <= len(decoded) <= indexed + per_chunk
    received = state_indices(decoded)
    assert received == list(range(len(received))) and len(received) >= 75  # a gapless prefix of at least 1.5 s
    # what is lost is the chunk in progress: 4 KiB, a fraction of a second at 50 Hz
    assert killed_ns - max(log_time for _, log_time, _, _ in decoded) < 1.5e9
    assert {topic for topic, _, _, _ in decoded} >= set(LATCHED_TOPICS)
    # metadata.yaml, rewritten after each chunk's fsync, is at most one chunk behind the file
    assert 0 <= len(decoded) - metadata(bag_dir)["message_count"] <= per_chunk

    summary = recover_bag(bag_dir)
    assert summary.complete and summary.message_count == len(decoded)
    with AnyReader([bag_dir]) as reader:
        assert sum(1 for _ in reader.messages()) == len(decoded)
    assert metadata(bag_dir)["message_count"] == len(decoded)


def test_unwritable_folder_exits_2_before_subscribing(ros, tmp_path):
    not_a_folder = tmp_path / "a_file"
    not_a_folder.write_text("")
    (tmp_path / "taken").mkdir()
    unwritable = recorder(ros, not_a_folder / "bags", "run")
    existing = recorder(ros, tmp_path, "taken")
    assert unwritable.exit_code() == 2
    assert f"recorder: cannot create the bag {not_a_folder}/bags/run/run_0.mcap: [Errno 20] Not a directory" \
        in unwritable.output
    assert existing.exit_code() == 2
    assert f"recorder: bag directory already exists ({tmp_path / 'taken'})" in existing.output
    assert "recording /" not in unwritable.output + existing.output
    assert list((tmp_path / "taken").iterdir()) == []


def test_full_disk_mid_run_exits_1_and_keeps_the_finished_chunks(ros, tmp_path):
    # A file-size limit is a full disk that needs no privilege: writes past it fail with EFBIG (Python ignores
    # SIGXFSZ). It applies to every file of the process, Fast DDS's 0.5 MB shared-memory segment included.
    limit = 800_000

    def file_size_limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    # about 0.06 MB/s: the 1000-deep queues hold 10 s, so that a recorder starved by a busy machine catches up
    # instead of losing messages before the disk is full (what this test is about)
    pub = publisher(ros, 100_000, "--rate", "100", "--depth", "1000",
                    "--match", "/tiltrotor/state", "/tiltrotor/advisory")
    rec = recorder(ros, tmp_path, "full", "compression:=none", "chunk_size_bytes:=16384",
                   "topics:=['/tiltrotor/state', '/tiltrotor/advisory']", preexec_fn=file_size_limit)
    pub.wait_for("streaming", 60)
    assert rec.exit_code(timeout_s=120) == 1, rec.output  # it stops by itself when the file is full
    pub.stop()

    mcap_path = tmp_path / "full" / "full_0.mcap"
    assert f"recorder: writing the bag file {mcap_path} failed: File too large (EFBIG); recording stopped" \
        in rec.output
    assert os.path.getsize(mcap_path) <= limit
    decoded, indexed = stream_read(mcap_path)
    received = state_indices(decoded)
    assert len(decoded) == indexed == metadata(tmp_path / "full")["message_count"]
    assert {topic for topic, _, _, _ in decoded} == {"/tiltrotor/state", "/tiltrotor/advisory"}  # the `topics` asked
    assert received == list(range(len(received))) and len(received) > 400

    assert recover_bag(tmp_path / "full").message_count == len(decoded)
    with AnyReader([tmp_path / "full"]) as reader:
        assert sum(1 for _ in reader.messages()) == len(decoded)
