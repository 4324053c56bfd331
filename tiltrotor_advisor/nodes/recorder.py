"""The recorder node: this package's topics into an MCAP bag, as `ros2 bag record -s mcap` would record them.

    recorder_node [--ros-args -p bag_name:=NAME -p bag_folder:=DIR -p topics:="['/tiltrotor/state']"
                   -p chunk_size_bytes:=N -p compression:=zstd|lz4|none]

Topics are found as their publishers appear (every 0.1 s) and subscribed raw,
so the CDR bytes go into the bag untouched, with the QoS their publishers
offer, adapted as rosbag2 adapts it: reliable and transient-local when every
publisher is, so the latched reference trajectories published before the
recorder started are recorded too. SIGINT or SIGTERM closes the bag and exits
0, after writing every message the middleware has already received; an
unwritable bag folder exits 2 before anything is subscribed; a failed write
(disk full) exits 1, keeping the chunks already finished.
"""

import importlib
import sys
import time
from datetime import datetime, timezone
from functools import partial
from pathlib import Path

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from ..recording.bag_writer import DEFAULT_CHUNK_SIZE_BYTES, BagWriter
from ..recording.errors import BagError, BagWriteError
from ..recording.metadata import OfferedQos
from rclpy.serialization import deserialize_message

from ..security.authentication import ACCEPTED, Verifier
from .authentication import declare_key
from .declared import SPIN_PERIOD_S, init_stopped_by_signals, make_node

PACKAGE_TOPIC_PREFIX = "/tiltrotor/"
PACKAGE_TOPICS = ("/diagnostics",)
DISCOVERY_PERIOD_S = 0.1  # rosbag2's topic polling interval
QUEUE_DEPTH = 1000  # 20 s of the 50 Hz state: a recorder stalled by a slow disk catches up instead of dropping
DRAIN_QUIET_S = 0.05  # at the end, the recording stops once no message has come for this long
DRAIN_LIMIT_S = 5.0  # and after this long at most, should messages keep coming
EXIT_WRITE_FAILED = 1
EXIT_BAG_UNWRITABLE = 2


def offered_qos(profile):
    """An rclpy QoSProfile (from publisher discovery) as the bag records it."""
    return OfferedQos(
        history=profile.history.name.lower(),
        depth=profile.depth,
        reliability=profile.reliability.name.lower(),
        durability=profile.durability.name.lower(),
        deadline_ns=profile.deadline.nanoseconds,
        lifespan_ns=profile.lifespan.nanoseconds,
        liveliness=profile.liveliness.name.lower(),
        liveliness_lease_duration_ns=profile.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


def requested_qos(offers):
    """rosbag2's request: reliable if every publisher offers it, transient-local likewise."""
    reliable = all(offer.reliability == ReliabilityPolicy.RELIABLE for offer in offers)
    latched = all(offer.durability == DurabilityPolicy.TRANSIENT_LOCAL for offer in offers)
    return QoSProfile(
        depth=QUEUE_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def message_class(type_name):
    package, interface, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{interface}"), name)


class Recorder(Node):

    def __init__(self):
        super().__init__("recorder")
        utc_now = datetime.now(timezone.utc).strftime("%Y_%m_%d-%H_%M_%S")
        bag_name = self.declare_parameter("bag_name", "", ParameterDescriptor(
            description="bag folder name (default tiltrotor_<UTC date-time>)")).value or f"tiltrotor_{utc_now}"
        bag_folder = self.declare_parameter("bag_folder", "bags", ParameterDescriptor(
            description="where bags are created: <bag_folder>/<bag_name>/<bag_name>_0.mcap")).value
        self.topic_names = self.declare_parameter("topics", Parameter.Type.STRING_ARRAY, ParameterDescriptor(
            description="topics to record (default: every /tiltrotor/ topic and /diagnostics)")).value or []
        chunk_size_bytes = self.declare_parameter("chunk_size_bytes", DEFAULT_CHUNK_SIZE_BYTES, ParameterDescriptor(
            description="MCAP chunk size before compression; a killed recorder loses at most one chunk")).value
        compression = self.declare_parameter("compression", "zstd", ParameterDescriptor(
            description="chunk compression: zstd, lz4 or none")).value
        # with a key, each message that carries a mac is also verified (and recorded as it came, whatever the
        # verdict): the counts per topic go to the log, the first failure of a topic at once
        self.key = declare_key(self)
        self.verified: dict[str, list] = {}  # topic -> [verified, failed]

        self.ignored = set()
        self.written = 0  # messages taken from the middleware and written
        self._new_bag = partial(BagWriter, Path(bag_folder) / bag_name, chunk_size_bytes=chunk_size_bytes,
                                compression=compression)
        self.bag = None

    def open_bag(self):
        """Create the bag (BagError or ValueError if it cannot be), then start looking for topics: once the bag
        exists only the spin loop remains, whose end closes it."""
        self.bag = self._new_bag()
        self.create_timer(DISCOVERY_PERIOD_S, self.discover_topics)
        self.get_logger().info(f"recording to {self.bag.mcap_path}")

    def wanted(self, topic):
        if self.topic_names:
            return topic in self.topic_names
        return topic.startswith(PACKAGE_TOPIC_PREFIX) or topic in PACKAGE_TOPICS

    def discover_topics(self):
        for topic, type_names in self.get_topic_names_and_types():
            if topic in self.bag.topics or topic in self.ignored or not self.wanted(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if publishers:
                self.record(topic, type_names[0], [publisher.qos_profile for publisher in publishers])

    def record(self, topic, type_name, offers):
        try:
            message_type = message_class(type_name)
            self.bag.add_topic(topic, type_name, [offered_qos(offer) for offer in offers])
        except BagWriteError:
            raise
        except (BagError, ImportError, AttributeError, ValueError) as error:
            self.get_logger().error(f"not recording {topic} ({type_name}): {error}")
            self.ignored.add(topic)
            return
        qos = requested_qos(offers)

        verifier = Verifier(self.key) if self.key is not None and "mac" in message_type.get_fields_and_field_types() \
            else None

        def write(cdr, info):
            self.bag.write(topic, cdr, self.get_clock().now().nanoseconds, info["source_timestamp"])
            self.written += 1
            if verifier is not None:
                self.verify(topic, verifier, cdr, message_type)

        self.create_subscription(message_type, topic, write, qos, raw=True)
        self.get_logger().info(f"recording {topic} ({type_name}, {qos.reliability.name.lower()}, "
                               f"{qos.durability.name.lower()})")


    def verify(self, topic, verifier, cdr, message_type):
        counts = self.verified.setdefault(topic, [0, 0])
        try:
            message = deserialize_message(cdr, message_type)
        except Exception:  # bytes that are no such message (a hostile publisher): recorded, counted, not decoded
            counts[1] += 1
            return
        verdict = verifier.check_and_accept(cdr, message.sequence)
        counts[verdict != ACCEPTED] += 1
        if verdict != ACCEPTED and counts[1] == 1:
            self.get_logger().error(f"{topic}: a message does not authenticate ({verdict}, sequence "
                                    f"{message.sequence}); recorded as it came, counted")

    def verification_summary(self) -> str:
        return "; ".join(f"{topic} {good} authenticated, {bad} not" for topic, (good, bad) in sorted(self.verified.items()))


def drain(recorder, executor):
    """Write what the middleware has received but not yet handed over: spin until a quiet spell of DRAIN_QUIET_S."""
    deadline = time.monotonic() + DRAIN_LIMIT_S
    while time.monotonic() < deadline:
        before = recorder.written
        executor.spin_once(timeout_sec=DRAIN_QUIET_S)
        if recorder.written == before:
            return


def close_bag(recorder):
    """Close the bag whatever ended the recording; EXIT_WRITE_FAILED if its last writes failed."""
    exit_code = 0
    try:
        summary = recorder.bag.close()
    except BagWriteError as error:
        print(f"recorder: {error}", file=sys.stderr)
        summary, exit_code = recorder.bag.summary, EXIT_WRITE_FAILED
    print(f"recorder: bag {summary}", flush=True)
    if recorder.key is not None:
        print(f"recorder: authentication: {recorder.verification_summary() or 'no signed message'}", flush=True)
    recorder.destroy_node()
    rclpy.try_shutdown()
    return exit_code


def main(args=None):
    stop = init_stopped_by_signals(args)  # a signal only ends the spin loop: the bag is always closed
    executor = SingleThreadedExecutor()
    recorder = make_node(Recorder, "recorder")
    try:
        recorder.open_bag()
    except (BagError, ValueError) as error:  # the bag cannot be created, or a parameter is wrong
        print(f"recorder: {error}", file=sys.stderr, flush=True)
        recorder.destroy_node()  # while the context lives (see make_node)
        rclpy.try_shutdown()
        return EXIT_BAG_UNWRITABLE

    exit_code = 0
    try:
        executor.add_node(recorder)
        while not stop.is_set():
            executor.spin_once(timeout_sec=SPIN_PERIOD_S)
        drain(recorder, executor)
    except BagWriteError as error:
        print(f"recorder: {error}", file=sys.stderr)
        exit_code = EXIT_WRITE_FAILED
    finally:
        executor.shutdown()
        exit_code = close_bag(recorder) or exit_code
    return exit_code


if __name__ == "__main__":
    sys.exit(main())
