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
`chunk_size_bytes` of messages. `recovery.recover_bag` then makes the file a complete,
indexed bag again (what `ros2 bag reindex` does for rosbag2). A write that
fails (disk full) cuts the file back to its last finished chunk and stops the
bag with a BagWriteError naming the file and the cause.

No ROS import: the message definitions are read from the installed
`share/<pkg>/msg/<Type>.msg` and `<Type>.json` files (message_definitions.py);
metadata.yaml and the QoS records are metadata.py.
"""

import errno
import os
from pathlib import Path

import mcap
from mcap.writer import CompressionType, Writer

from ..output import fsync_directory, write_atomically
from .errors import BagError, BagWriteError
from .message_definitions import find_message_definition
from .metadata import BagSummary, MessageTally, TopicRecord, bag_information, dump_yaml

try:
    import zstandard
except ImportError:  # then the mcap library writes no zstd either
    zstandard = None

# A killed recorder loses at most the chunk in progress: 128 KiB is about five
# seconds of this package's traffic (rosbag2's default, 768 KiB, would be half a minute).
DEFAULT_CHUNK_SIZE_BYTES = 128 * 1024
COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
LIBRARY = f"tiltrotor_advisor bag_writer (mcap-python {mcap.__version__})"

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
        self._durable = MessageTally()  # messages of finished chunks: on disk and fsync'd
        self._pending = MessageTally()  # messages of the chunk in progress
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
        self.add_topic_definition(name, definition, [qos.to_rosbag2() for qos in offered_qos_profiles])

    def add_topic_definition(self, name, definition, qos_profiles, serialization_format="cdr"):
        if name in self._topics:
            if self._topics[name].type_name != definition.type_name:
                raise BagError(f"topic {name} is recorded as {self._topics[name].type_name}, "
                               f"not {definition.type_name}")
            return
        self._check_writable()
        if definition.type_name not in self._schema_ids:
            self._schema_ids[definition.type_name] = self._apply(
                self._mcap.register_schema, definition.type_name, definition.encoding, definition.text.encode())
        metadata = {"offered_qos_profiles": dump_yaml(qos_profiles).rstrip("\n"),
                    "topic_type_hash": definition.type_hash}
        channel_id = self._apply(self._mcap.register_channel, name, serialization_format,
                                 self._schema_ids[definition.type_name], metadata)
        self._topics[name] = TopicRecord(name, definition.type_name, qos_profiles, definition.type_hash, channel_id,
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
            self._pending = MessageTally()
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

    def bag_information(self):
        return bag_information(self.mcap_path.name, self._topics.values(), self._durable, self.ros_distro)

    def _serialized_metadata(self):
        return dump_yaml(self.bag_information())

    def _metadata_yaml(self):
        return dump_yaml({"rosbag2_bagfile_information": self.bag_information()})
