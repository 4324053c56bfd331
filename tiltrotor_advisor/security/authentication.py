"""HMAC-SHA256 over a message's bytes, and the sequence rule that refuses a replay.

The recipe, for a program in any language (docs/security.md).  Every signed message (AircraftState,
Advisory, ReferenceTrajectory) ends with ``uint64 sequence`` and ``uint8[32] mac``, so in its CDR form
(what ROS 2 sends, 4-byte encapsulation header included) the mac is the last 32 bytes.

* To sign: set ``mac`` to 32 zero bytes and ``sequence`` to the publisher's next number; serialize
  (``rclpy.serialization.serialize_message``; ``rclcpp::Serialization<T>``); HMAC-SHA256 of those bytes under
  the key goes into their last 32 bytes; publish those bytes as they are (rclpy: ``publish(bytes)``).
* To verify: take the bytes as received (rclpy ``raw=True`` subscription, rclcpp a SerializedMessage
  subscription, or a bag's record); HMAC-SHA256(key, the bytes with their last 32 set to zero) must equal
  their last 32 (compare in constant time); then the message is new when its ``sequence`` is above the last
  one accepted on that topic.  Do not re-serialize a received message to verify it: CDR leaves alignment
  padding unwritten, and the padding bytes differ from one serialization to the next.
* A publisher's first sequence number is its start time in microseconds since 1970, and each message adds
  one, so a restarted publisher goes on above its earlier messages.

Everything cryptographic is Python's ``hmac`` and ``hashlib``.
"""

from __future__ import annotations

import hashlib
import hmac
import time
from dataclasses import dataclass, field

MAC_BYTES = 32
ZERO_MAC = bytes(MAC_BYTES)

ACCEPTED, BAD_MAC, REPLAYED, OUT_OF_SEQUENCE = "accepted", "bad_mac", "replayed", "out_of_sequence"


def mac_of(key: bytes, data: bytes) -> bytes:
    """HMAC-SHA256 of ``data`` under ``key``."""
    return hmac.new(key, data, hashlib.sha256).digest()


def verifies(key: bytes, data: bytes, mac: bytes) -> bool:
    """``mac`` is HMAC-SHA256(key, data), compared in constant time."""
    return len(mac) == MAC_BYTES and hmac.compare_digest(mac_of(key, data), bytes(mac))


def authentic(key: bytes, data: bytes) -> bool:
    """A signed message's bytes as received: their last 32 are HMAC-SHA256(key, the bytes with those zeroed)."""
    return len(data) > MAC_BYTES and verifies(key, bytes(data[:-MAC_BYTES]) + ZERO_MAC, bytes(data[-MAC_BYTES:]))


def first_sequence() -> int:
    """A publisher's first sequence number: its start time in microseconds since 1970 (above any number it
    can have used before a restart, at under a million messages per second)."""
    return time.time_ns() // 1000


@dataclass
class SequenceCounter:
    """The sequence numbers of one publisher: ``next()`` gives the first, then each one more."""

    value: int = field(default_factory=first_sequence)

    def next(self) -> int:
        current, self.value = self.value, self.value + 1
        return current


@dataclass
class SequenceCheck:
    """The sequence numbers accepted from one topic: a number at or below the last one accepted is refused
    (REPLAYED if equal, OUT_OF_SEQUENCE if below); a number above it is accepted, and the numbers skipped
    are counted as ``missed`` (lost or not yet seen: DDS may drop under load)."""

    last: int | None = None
    missed: int = 0

    def check(self, sequence: int) -> str:
        if self.last is not None:
            if sequence == self.last:
                return REPLAYED
            if sequence < self.last:
                return OUT_OF_SEQUENCE
        return ACCEPTED

    def accept(self, sequence: int) -> None:
        """Record ``sequence`` (after ``check`` said ACCEPTED and every other check passed)."""
        if self.last is not None:
            self.missed += max(0, sequence - self.last - 1)
        self.last = sequence


class Verifier:
    """The messages of one topic as a receiver checks them: the mac of the bytes as received (``authentic``),
    then the sequence (SequenceCheck).  ``check`` gives ACCEPTED, BAD_MAC, REPLAYED or OUT_OF_SEQUENCE;
    ``accept`` records an accepted sequence number."""

    def __init__(self, key: bytes):
        self.key = key
        self.sequence = SequenceCheck()

    def check(self, data: bytes, sequence: int) -> str:
        return self.sequence.check(int(sequence)) if authentic(self.key, data) else BAD_MAC

    def accept(self, sequence: int) -> None:
        self.sequence.accept(int(sequence))

    def check_and_accept(self, data: bytes, sequence: int) -> str:
        verdict = self.check(data, sequence)
        if verdict == ACCEPTED:
            self.accept(sequence)
        return verdict
