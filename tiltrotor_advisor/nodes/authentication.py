"""Signing and verifying the package's messages with the shared key, on the bytes that travel
(security/authentication.py has the recipe).

The signer serializes the message with ``mac`` zeroed (rclpy.serialization.serialize_message), computes the
HMAC of exactly those bytes, writes it into their last 32 bytes (``mac`` is every signed message's last
field: checked at import) and publishes the bytes as they are.  Receivers check the bytes as received
(security.authentication.Verifier).
Re-serializing a received message is not the same: CDR leaves its alignment padding unwritten, so the
padding bytes hold whatever the serializer's buffer held (measured: two processes serializing one message
differed in 8 padding bytes), and a MAC over re-serialized bytes fails at random.
"""

from __future__ import annotations

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory

from ..security.authentication import MAC_BYTES, SequenceCounter, mac_of
from ..security.keys import load_key

ZEROS = np.zeros(MAC_BYTES, dtype=np.uint8)
SIGNED_TYPES = (AircraftState, Advisory, ReferenceTrajectory)


def _mac_is_the_last_field(message_type) -> None:
    message = message_type()
    message.mac = np.arange(1, MAC_BYTES + 1, dtype=np.uint8)
    if serialize_message(message)[-MAC_BYTES:] != bytes(range(1, MAC_BYTES + 1)):
        raise RuntimeError(f"{message_type.__name__}: mac is not the last {MAC_BYTES} bytes of its CDR form")


for _type in SIGNED_TYPES:
    _mac_is_the_last_field(_type)


def declare_key(node: Node) -> bytes | None:
    """Declare ``auth_key_file`` and return the key it names (None: no key, messages unauthenticated);
    security.keys.KeyFileError for a file that cannot be used."""
    node.declare_parameter("auth_key_file", "", ParameterDescriptor(
        description="file of the 64-hex-character key shared by the nodes (mode 0600; `tiltrotor keygen FILE`): "
                    "every message is signed and every one received verified; empty: unauthenticated",
        read_only=True))
    path = node.get_parameter("auth_key_file").value
    return load_key(path) if path else None


class Signer:
    """Numbers the messages of one publisher and, with a key, signs them: ``sign`` returns the bytes to
    publish (the message object gets the same sequence and mac)."""

    def __init__(self, key: bytes | None):
        self.key = key
        self.sequence = SequenceCounter()

    def sign(self, message) -> bytes:
        message.sequence = self.sequence.next()
        message.mac = ZEROS
        data = serialize_message(message)
        if self.key is None:
            return data
        mac = mac_of(self.key, data)
        message.mac = np.frombuffer(mac, dtype=np.uint8)
        return data[:-MAC_BYTES] + mac


def subscribe(node: Node, message_type, topic: str, callback, qos, undecodable=None, with_info: bool = False):
    """A subscription that hands ``callback(message, data)``: the message and the bytes it came as (and, with
    ``with_info``, the middleware's message info: ``received_timestamp``, system time ns).  Bytes
    that are no such message (a hostile or broken publisher: CDR lengths past the end, ...) go to
    ``undecodable(data, error)``, or are logged and dropped: never an exception out of the executor."""
    def received(data: bytes, info) -> None:
        try:
            message = deserialize_message(data, message_type)
        except Exception as error:  # rclpy raises RMWError (Fast CDR) and others for malformed bytes
            if undecodable is not None:
                undecodable(data, error)
            else:
                node.get_logger().error(f"{topic}: {len(data)} bytes that are no {message_type.__name__}, "
                                        f"dropped ({type(error).__name__})")
            return
        if with_info:
            callback(message, data, info)
        else:
            callback(message, data)

    return node.create_subscription(message_type, topic, received, qos, raw=True)
