"""The QoS profiles of the package's topics, shared by every node (README's topic table)."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

# state and advisory: every message matters, none is kept for late joiners
STREAM = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# the reference trajectories: the latest one, also for a subscriber that joins later
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
DIAGNOSTICS_DEPTH = 10
