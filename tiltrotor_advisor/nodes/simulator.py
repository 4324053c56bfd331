"""The simulator node: flies the short takeoff with the core's model and publishes the state at 50 Hz.

Before brake release it waits (``wait_for_plan_s``) until the advisor has
published its CTO and RTO references and ``wait_for_subscribers``
subscriptions match its state topic, so that the whole takeoff is advised
and recorded.
It injects the engine failure given by parameter, takes the advisor's
decision (needed for a failure on the ground roll) and, after the pilot
delay, flies the active reference it receives (simulation/ holds
the feedback law).  When the takeoff is over (climb-out or stopped) it
publishes for ``hold_after_done_s`` more and, with ``exit_when_done``, exits.

With ``lockstep`` it runs on simulated time: it publishes ``/clock`` (rosgraph_msgs/Clock, the state time)
and stamps the states with it, and after each state waits for the advisory that answers it (and, once the
advisor says it has a trajectory for the failure, for that trajectory) before the next step, at most
``lockstep_wait_s`` of wall clock: a wait that runs out is logged and counted (``lockstep_timeouts``).  The
advisor then takes ``use_sim_time`` and ``lockstep`` (advisor_node): what the two compute, not how busy the
machine is, decides the flight.  ``real_time_factor`` still caps how fast it runs.
"""

from __future__ import annotations

import time

from builtin_interfaces.msg import Time
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMessage
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory

from ..model.parameters import ParameterError
from ..model.states import DISTANCE
from ..simulation.nominal import FailureTrigger
from ..simulation.takeoff_simulation import TakeoffSimulation
from ..simulation.wind import Gusts
from ..takeoff.rules import PROBLEMS
from ..security.authentication import ACCEPTED, Verifier
from . import conversion
from .authentication import Signer, declare_key, subscribe
from .declared import declare_model, float_range, integer_range, run_node
from .qos import LATCHED, STREAM


class SimulatorNode(Node):

    def __init__(self):
        super().__init__("tiltrotor_simulator")
        declare = self.declare_parameter
        params, procedure, governor = declare_model(self)
        declare("failure_time_s", -1.0, ParameterDescriptor(
            description="engine failure this long after brake release (s); negative: not by time"))
        declare("failure_height_ft", -1.0, ParameterDescriptor(
            description="engine failure when the climb reaches this height (ft, 0 = at lift-off); negative: not by "
                        "height"))
        declare("failure_distance_ft", -1.0, ParameterDescriptor(
            description="engine failure at this distance from brake release (ft); negative: not by distance"))
        declare("failed_engine", 1, ParameterDescriptor(
            description="which engine fails: 0 left, 1 right", **integer_range(0, 1)))
        for name, description in (
                ("gust_kn", "peak of a 1-cosine gust along the runway (kn, + headwind; 0: none), MIL-HDBK-1797"),
                ("gust_start_s", "when the gust begins (s after brake release)"),
                ("gust_ramp_s", "the gust's rise time to its peak (s); it lasts twice that"),
                ("turbulence_w20_kn", "Dryden turbulence (MIL-HDBK-1797, low altitude) of this wind at 20 ft (kn; "
                                      "0: none)")):
            low, high, _ = Gusts.RANGES[name]
            declare(name, float(getattr(Gusts(), name)), ParameterDescriptor(description=description,
                                                                            **float_range(low, high)))
        declare("wind_seed", 0, ParameterDescriptor(description="seed of the turbulence: the same seed, the same wind",
                                                    **integer_range(0, 2 ** 31 - 1)))
        declare("rate_hz", 50.0, ParameterDescriptor(description="state publishing rate in simulated time (Hz)",
                                                     **float_range(1.0, 1000.0)))
        declare("real_time_factor", 1.0, ParameterDescriptor(
            description="simulated seconds per wall-clock second (>1: faster than real time)",
            **float_range(0.01, 100.0)))
        declare("wait_for_plan_s", 120.0, ParameterDescriptor(
            description="wait up to this long for the advisor's CTO and RTO references before brake release "
                        "(0: do not wait)", **float_range(0.0, 3600.0)))
        declare("wait_for_subscribers", 1, ParameterDescriptor(
            description="before brake release, also wait (within wait_for_plan_s) until this many subscriptions "
                        "match the state topic (the advisor, and a recorder), so no state is lost to discovery",
            **integer_range(0, 100)))
        declare("hold_after_done_s", 0.5, ParameterDescriptor(
            description="keep publishing this long (simulated) after the takeoff is over", **float_range(0.0, 60.0)))
        declare("exit_when_done", True, ParameterDescriptor(description="exit once the takeoff is over"))
        declare("lockstep", False, ParameterDescriptor(
            description="simulated time: publish /clock, stamp states with it and wait for the advisory of each "
                        "state before the next step (the advisor with use_sim_time and lockstep)"))
        declare("lockstep_wait_s", 30.0, ParameterDescriptor(
            description="lockstep: the longest (wall clock) to wait for the advisory of a state; then it steps on "
                        "and says so", **float_range(0.01, 3600.0)))
        declare("state_topic", "/tiltrotor/state", ParameterDescriptor(description="AircraftState output"))
        declare("advisory_topic", "/tiltrotor/advisory", ParameterDescriptor(description="Advisory input"))
        declare("reference_prefix", "/tiltrotor/reference",
                ParameterDescriptor(description="prefix of the reference topics (cto, rto, active)"))
        key = declare_key(self)
        value = lambda name: self.get_parameter(name).value  # noqa: E731
        triggers = {name: value(f"failure_{name}") for name in ("time_s", "height_ft", "distance_ft")}
        chosen = {name: v for name, v in triggers.items() if v >= 0.0}
        if len(chosen) > 1:
            raise ParameterError(f"give at most one failure trigger, got {chosen}")
        failure = FailureTrigger(**chosen, engine=value("failed_engine")) if chosen else None
        gusts = Gusts(**{name: value(name) for name in Gusts.RANGES}, seed=value("wind_seed"))
        self.simulation = TakeoffSimulation(params, procedure, failure, governor, gusts=gusts)
        self.dt_s = 1.0 / value("rate_hz")
        self.hold_after_done_s = value("hold_after_done_s")
        self.exit_when_done = value("exit_when_done")
        self.wait_until = time.monotonic() + value("wait_for_plan_s")
        self.wait_for_subscribers = value("wait_for_subscribers")
        self.references_seen = set()
        self.ticks_after_done = None
        self.released = False  # brakes released: the advisor has answered a state
        self.finished = False
        prefix = value("reference_prefix").rstrip("/")
        self.signer = Signer(key)
        # with a key, what the advisor sends is verified per topic; forged or replayed messages are not used
        self.verifiers = {topic: Verifier(key) for topic in ("advisory", "active", *PROBLEMS)} if key else None
        self.forged = 0
        self.lockstep, self.lockstep_wait_s = value("lockstep"), value("lockstep_wait_s")
        self.awaited = None  # lockstep: (sequence of the state published, wall-clock deadline) until answered
        self.lockstep_timeouts = 0
        self.trajectory_announced = False  # an advisory said the failure's trajectory is out (REPLANNED, FALLBACK)
        self.trajectory_received = False
        self.trajectory_deadline = float("inf")
        self.clock_publisher = self.create_publisher(ClockMessage, "/clock", 10) if self.lockstep else None
        self.publisher = self.create_publisher(AircraftState, value("state_topic"), STREAM)
        subscribe(self, Advisory, value("advisory_topic"), self.on_advisory, STREAM)
        subscribe(self, ReferenceTrajectory, f"{prefix}/active", self.on_active, LATCHED)
        for problem in PROBLEMS:
            subscribe(self, ReferenceTrajectory, f"{prefix}/{problem}",
                      lambda message, data, problem=problem: self.on_reference(problem, message, data), LATCHED)
        # the steady clock drives the simulation (its own clock, with use_sim_time, would wait for /clock)
        self.timer = self.create_timer(self.dt_s / value("real_time_factor"), self.tick,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"simulator: {params.weight_lb:g} lb, failure {failure or 'none'}, "
                               f"{'authenticated' if key else 'unauthenticated'}")

    def _genuine(self, topic: str, message, data: bytes) -> bool:
        """Without a key every message; with one, those that verify and are new on their topic."""
        if self.verifiers is None:
            return True
        verdict = self.verifiers[topic].check_and_accept(data, message.sequence)
        if verdict != ACCEPTED:
            self.forged += 1
            self.get_logger().error(f"{topic} message ignored: {verdict} (sequence {message.sequence}); "
                                    f"{self.forged} ignored so far")
        return verdict == ACCEPTED

    def on_reference(self, problem: str, message: ReferenceTrajectory, data: bytes) -> None:
        if self._genuine(problem, message, data):
            self.references_seen.add(problem)

    def on_advisory(self, message: Advisory, data: bytes) -> None:
        if not self._genuine("advisory", message, data):
            return
        if self.awaited is not None and message.state_sequence == self.awaited[0]:
            self.awaited = None
        if message.plan_status in (Advisory.PLAN_REPLANNED, Advisory.PLAN_FALLBACK):
            self.trajectory_announced = True
        if message.status == Advisory.STATUS_OK and message.state_time_s == 0.0:
            self.released = True
        # the advice "if an engine fails now" is what the pilot acts on at the failure (on the ground roll)
        if message.status == Advisory.STATUS_OK:
            self.simulation.set_decision(conversion.ACTION_NAMES[message.action])

    def on_active(self, message: ReferenceTrajectory, data: bytes) -> None:
        if not self._genuine("active", message, data):
            return
        self.trajectory_received = True
        try:
            self.simulation.set_reference(conversion.reference_from_message(message))
        except ParameterError as error:  # nothing flyable in it: the delay's controls stay held, and it is said
            self.get_logger().error(f"active reference not flown: {error}")

    def _stamp(self, time_s: float):
        """The state's stamp: the node's clock, or in lockstep the simulated time (also published on /clock)."""
        if not self.lockstep:
            return self.get_clock().now().to_msg()
        nanoseconds = int(round(time_s * 1e9))
        stamp = Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)
        self.clock_publisher.publish(ClockMessage(clock=stamp))
        return stamp

    def _waiting_for_the_advisor(self) -> bool:
        """Lockstep: the last state's advisory (and the failure's trajectory once announced) not in yet."""
        if self.awaited is None and not (self.trajectory_announced and not self.trajectory_received):
            return False
        deadline = self.awaited[1] if self.awaited is not None else self.trajectory_deadline
        if time.monotonic() < deadline:
            return True
        self.lockstep_timeouts += 1
        what = (f"the advisory of state {self.awaited[0]}" if self.awaited is not None
                else "the active reference the advisor announced")
        self.get_logger().warning(f"lockstep: {what} not in after lockstep_wait_s = {self.lockstep_wait_s:g} s; "
                                  f"stepping on ({self.lockstep_timeouts} such waits)")
        self.awaited = None
        self.trajectory_received = True  # waited for once
        return False

    def _publish_state(self, state) -> None:
        message = conversion.state_message(state, self._stamp(state.time_s))
        data = self.signer.sign(message)
        if self.lockstep and self.released:
            self.awaited = (message.sequence, time.monotonic() + self.lockstep_wait_s)
            self.trajectory_deadline = time.monotonic() + self.lockstep_wait_s
        self.publisher.publish(data)

    def tick(self) -> None:
        if self.finished:
            return
        if self.lockstep and self._waiting_for_the_advisor():
            return
        ready = (len(self.references_seen) == 2 and
                 self.publisher.get_subscription_count() >= self.wait_for_subscribers)
        if not ready and time.monotonic() < self.wait_until:
            return  # holding the brakes until the advisor has its plan and every listener is matched
        if not self.released and time.monotonic() < self.wait_until:
            # standing at brake release until the advisor answers a state: its subscription is live both ways
            self._publish_state(self.simulation.state)
            return
        self.released = True
        state = self.simulation.step(self.dt_s)
        self._publish_state(state)
        if state.done and self.ticks_after_done is None:
            self.ticks_after_done = 0
            self.get_logger().info(f"takeoff over: {state.phase} at {state.state[DISTANCE]:.0f} ft, "
                                   f"t = {state.time_s:.2f} s")
        elif self.ticks_after_done is not None:  # a finished simulation stands still: count the ticks
            self.ticks_after_done += 1
            self.finished = self.ticks_after_done * self.dt_s >= self.hold_after_done_s


def main(args=None) -> None:
    run_node(SimulatorNode, "simulator_node", args, done=lambda node: node.finished and node.exit_when_done)


if __name__ == "__main__":
    main()
