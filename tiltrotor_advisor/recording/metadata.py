"""What rosbag2 keeps about a bag besides its messages: the offered QoS of each topic and metadata.yaml."""

from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROSBAG2_VERSION = 9  # the metadata version of rosbag2 in Jazzy
STORAGE_IDENTIFIER = "mcap"
INFINITE_NS = 2**63 - 1  # RMW_DURATION_INFINITE
NO_MESSAGE_TIME_NS = 2**63 - 1  # rosbag2's starting time of a bag that has no message


# --- QoS ----------------------------------------------------------------------------------

def rmw_time(ns):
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
            "deadline": rmw_time(self.deadline_ns),
            "lifespan": rmw_time(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": rmw_time(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }


class Rosbag2Dumper(yaml.SafeDumper):
    """Indents lists inside mappings, as yaml-cpp (and so rosbag2) does."""

    def increase_indent(self, flow=False, indentless=False):
        return super().increase_indent(flow, False)


def dump_yaml(data):
    return yaml.dump(data, Dumper=Rosbag2Dumper, sort_keys=False, default_flow_style=False, width=1 << 16)


# --- metadata -----------------------------------------------------------------------------

@dataclass
class TopicRecord:
    name: str
    type_name: str
    qos_profiles: list  # rosbag2 dictionaries
    type_hash: str
    channel_id: int
    serialization_format: str = "cdr"


@dataclass
class MessageTally:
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


def bag_information(file_name, topics, tally, ros_distro):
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
