"""Recovery of a bag whose recorder was killed: every finished chunk kept, the file complete and indexed
again (what `ros2 bag reindex` does for rosbag2)."""

import os
import shutil
import struct
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from ..output import fsync_directory, write_atomically
from .bag_writer import COMPRESSIONS, BagWriter
from .errors import BagError
from .message_definitions import MessageDefinition
from .metadata import BagSummary, MessageTally, TopicRecord, bag_information, dump_yaml

try:
    import zstandard
except ImportError:  # then the mcap library reads no zstd either
    zstandard = None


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
        topics.append(TopicRecord(channel.topic, type_name, qos_profiles, channel.metadata.get("topic_type_hash", ""),
                             channel.id, channel.message_encoding))
    tally = MessageTally()
    topic_of_channel = {channel.id: channel.topic for channel in readable.channels.values()}
    for message in readable.messages:
        tally.add(topic_of_channel[message.channel_id], message.log_time)
    ros_distro = readable.ros_distro or os.environ.get("ROS_DISTRO", "jazzy")

    if readable.complete:
        information = bag_information(path.name, topics, tally, ros_distro)
        write_atomically(bag_dir / "metadata.yaml", dump_yaml({"rosbag2_bagfile_information": information}),
                         durable=True)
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
            rebuilt.add_topic_definition(topic.name, definition, topic.qos_profiles, topic.serialization_format)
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
