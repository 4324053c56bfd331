"""Running nodes as separate processes over real DDS on loopback, and watching their topics: for the tests,
the benchmarks and anyone probing a running system from Python."""

from __future__ import annotations

import os
import subprocess
import threading
import time
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor

from ..launch import node_command, ros_environment, stop
from .authentication import Signer


def private_environment() -> dict:
    """demo.ros_environment (localhost-only discovery, a private domain), also made this process's own
    so that rclpy.init here joins the same domain."""
    environment = ros_environment()
    for name in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID"):
        os.environ[name] = environment[name]
    return environment


def start_node(node: str, parameters: dict, log: Path, environment: dict, params_file=None) -> subprocess.Popen:
    stream = Path(log).open("w")
    return subprocess.Popen(node_command(node, parameters, params_file), stdout=stream, stderr=subprocess.STDOUT,
                            env=environment)


class Collector:
    """An in-process rclpy node that records what arrives on the given topics, spun in a thread.

    What it publishes it numbers (``sequence``) and, with ``key``, signs, as the package's nodes do
    (authentication.Signer, one per topic), and returns the bytes sent; ``publish(..., sign=False)`` sends a
    message (or bytes) exactly as given."""

    def __init__(self, name: str, subscriptions: dict, publishers: dict | None = None, key: bytes | None = None):
        self.node = rclpy.create_node(name)
        self.signers = {topic: Signer(key) for topic in (publishers or {})}
        self.messages = {topic: [] for topic in subscriptions}
        self.lock = threading.Lock()
        for topic, (message_type, qos) in subscriptions.items():
            self.node.create_subscription(message_type, topic, lambda m, t=topic: self._store(t, m), qos)
        self.publishers = {topic: self.node.create_publisher(message_type, topic, qos)
                           for topic, (message_type, qos) in (publishers or {}).items()}
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _store(self, topic, message):
        with self.lock:
            self.messages[topic].append((time.monotonic(), time.time_ns(), message))

    def received(self, topic) -> list:
        with self.lock:
            return [m for _, _, m in self.messages[topic]]

    def received_with_times(self, topic) -> list:
        """(monotonic s, wall-clock ns, message) of each message on ``topic`` as it arrived."""
        with self.lock:
            return list(self.messages[topic])

    def wait_for(self, topic, condition=lambda m: True, timeout_s: float = 30.0, after: int = 0):
        """The first message on ``topic`` (from index ``after``) meeting ``condition``; AssertionError on timeout."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for message in self.received(topic)[after:]:
                if condition(message):
                    return message
            time.sleep(0.01)
        raise AssertionError(f"nothing on {topic} met the condition within {timeout_s:g} s "
                             f"({len(self.received(topic))} messages)")

    def publish(self, topic, message, sign: bool = True):
        if sign and hasattr(message, "mac"):
            message = self.signers[topic].sign(message)
        self.publishers[topic].publish(message)
        return message

    def publish_until(self, topic, message, answer_topic, condition, timeout_s: float = 10.0, period_s: float = 0.02):
        """Publish ``message`` on ``topic`` every ``period_s`` until a message on ``answer_topic`` (one that
        arrived after the first publication) meets ``condition``; that message, or AssertionError on timeout."""
        after = len(self.received(answer_topic))
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.publish(topic, message)
            for answer in self.received(answer_topic)[after:]:
                if condition(answer):
                    return answer
            time.sleep(period_s)
        raise AssertionError(f"no answer on {answer_topic} met the condition within {timeout_s:g} s of publishing "
                             f"on {topic}")

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


def repeats_the_last(advisory) -> bool:
    """A STALE advisory that repeats the last one while no state comes (it names that state again), not the
    answer to a state: an answer the advisor gave late (under load) is STALE too but says it is behind."""
    return advisory.status == advisory.STATUS_STALE and "behind" not in advisory.status_detail


def advised(advisory) -> bool:
    """Advice given for the state answered: OK, or STALE because the advisor was behind when it answered."""
    return advisory.status == advisory.STATUS_OK or (advisory.status == advisory.STATUS_STALE
                                                     and not repeats_the_last(advisory))


def stop_process(process: subprocess.Popen, timeout_s: float = 15.0) -> int:
    return stop(process, timeout_s)
