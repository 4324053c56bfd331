"""Test helper: publishes this package's topics, as the simulator and advisor will, for the recorder tests.

    python test/publisher_tiltrotor.py --count N [--rate HZ] [--depth D] [--points P] [--match TOPIC ...]

First the latched (TRANSIENT_LOCAL) reference trajectories and their paths,
before any recorder exists; then, once /tiltrotor/state, /tiltrotor/advisory and
/diagnostics (or the --match topics) have a subscriber, N states and N advisories
at HZ (state i has time_s = i / HZ, advisory i answers it) and one
DiagnosticArray every 50 states. Prints `latched`, `streaming` once the first
state and advisory are acknowledged by every subscriber (the match holds both
ways), then `done N` once every message is acknowledged (or, stopped by
SIGINT/SIGTERM, `published N`), and keeps its publishers alive until stopped.
"""

import argparse
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory, TrajectoryPoint

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def reference(kind, points, stamp):
    trajectory = ReferenceTrajectory(kind=kind, source=ReferenceTrajectory.SOURCE_PRECOMPUTED,
                                     solver_status="optimal", runway_required_ft=700.0 + 100 * kind)
    trajectory.header.stamp = stamp
    trajectory.header.frame_id = "runway"
    for i in range(points):
        point = TrajectoryPoint(distance_ft=10.0 * i, height_ft=0.5 * i, u_ft_s=70.0 + i)
        point.time_from_start.sec, point.time_from_start.nanosec = divmod(i * 50_000_000, 1_000_000_000)
        trajectory.points.append(point)
    path = Path()
    path.header = trajectory.header
    for point in trajectory.points:
        pose = PoseStamped()
        pose.header.frame_id = "runway"
        pose.pose.position.x, pose.pose.position.z = point.distance_ft, point.height_ft
        path.poses.append(pose)
    return trajectory, path


class TiltrotorPublisher(Node):

    def __init__(self, points, depth):
        super().__init__("tiltrotor_test_publisher")
        # reliable, volatile; the depth is how long a stalled subscriber may lag before samples are overwritten
        stream = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
        self.state = self.create_publisher(AircraftState, "/tiltrotor/state", stream)
        self.advisory = self.create_publisher(Advisory, "/tiltrotor/advisory", stream)
        self.diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", stream)
        self.latched = []
        stamp = self.get_clock().now().to_msg()
        for name, kind in (("cto", ReferenceTrajectory.KIND_CTO), ("rto", ReferenceTrajectory.KIND_RTO),
                           ("active", ReferenceTrajectory.KIND_CTO)):
            trajectory, path = reference(kind, points, stamp)
            trajectory.active = name == "active"
            for topic, message_type, message in ((f"/tiltrotor/reference/{name}", ReferenceTrajectory, trajectory),
                                                 (f"/tiltrotor/reference/{name}_path", Path, path)):
                publisher = self.create_publisher(message_type, topic, LATCHED)
                publisher.publish(message)
                self.latched.append(publisher)
        self.published = 0

    def subscribed(self, topics):
        streamed = (self.state, self.advisory, self.diagnostics)
        return all(p.get_subscription_count() > 0 for p in streamed if p.topic_name in topics)

    def wait_for_acknowledgements(self, timeout_s=30.0):
        """Until every reliable subscriber has acknowledged every streamed message (raises if not in time)."""
        for publisher in (self.state, self.advisory, self.diagnostics):
            if publisher.get_subscription_count() and not publisher.wait_for_all_acked(Duration(seconds=timeout_s)):
                raise RuntimeError(f"{publisher.topic_name}: not acknowledged within {timeout_s:g} s")

    def publish_step(self, i, rate_hz):
        now = self.get_clock().now().to_msg()
        state = AircraftState(time_s=i / rate_hz, distance_ft=2.0 * i, u_ft_s=60.0, phase=AircraftState.PHASE_GROUND_ROLL)
        state.header.stamp, state.header.frame_id = now, "runway"
        advisory = Advisory(state_stamp=now, state_time_s=state.time_s, status=Advisory.STATUS_OK,
                            status_detail="ok", runway_available_ft=1500.0)
        advisory.header.stamp = now
        self.state.publish(state)
        self.advisory.publish(advisory)
        if i % 50 == 0:
            status = DiagnosticStatus(level=DiagnosticStatus.OK, name="test_publisher", message=f"state {i}",
                                      values=[KeyValue(key="published", value=str(i))])
            self.diagnostics.publish(DiagnosticArray(header=state.header, status=[status]))
        self.published = i + 1


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, required=True)
    parser.add_argument("--rate", type=float, default=50.0)
    parser.add_argument("--depth", type=int, default=100, help="history depth of the streamed topics")
    parser.add_argument("--points", type=int, default=50, help="points per reference trajectory")
    parser.add_argument("--match", nargs="+", default=["/tiltrotor/state", "/tiltrotor/advisory", "/diagnostics"],
                        help="streamed topics that must have a subscriber before streaming starts")
    parser.add_argument("--match-timeout", type=float, default=30.0)
    args = parser.parse_args()

    rclpy.init()
    node = TiltrotorPublisher(args.points, args.depth)
    print("latched", flush=True)
    try:
        deadline = time.monotonic() + args.match_timeout
        while not node.subscribed(args.match):
            if time.monotonic() > deadline:
                print("no subscriber", flush=True)
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        node.publish_step(0, args.rate)
        node.wait_for_acknowledgements()
        print("streaming", flush=True)
        start = time.monotonic() - 1.0 / args.rate  # the schedule from the acknowledgement on: no burst
        for i in range(1, args.count):
            while (wait_s := start + i / args.rate - time.monotonic()) > 0:
                rclpy.spin_once(node, timeout_sec=wait_s)  # raises ExternalShutdownException on SIGTERM
            node.publish_step(i, args.rate)
        node.wait_for_acknowledgements()
        print(f"done {node.published}", flush=True)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        print(f"published {node.published}", flush=True)
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
