"""The takeoff-decision advisor node, a managed (lifecycle) node.

Subscribes to the aircraft state; for every state publishes the advisory (past the TDP? continue or reject if
an engine fails now and why; runway required by each action from the actual state, and margins; the
aircraft's performance against the plan); publishes the CTO and RTO trajectories for a failure now (latched)
and, after a failure, the trajectory to fly on ``<reference_prefix>/active`` (advisor_session.py: the plan,
the what-if and re-plan processes, the references).

Lifecycle (rclpy.lifecycle, the standard services and transition events): configure = plan (or read the
cache) and start the what-if processes; activate = advise (the references are announced); deactivate = stop
advising (a last advisory, STATUS_INACTIVE, says so); cleanup and shutdown stop the processes.  With
``autostart`` (default) the node configures and activates itself.

Every state passes the input guard first (advisory/input_guard.py: with ``auth_key_file`` its mac and
sequence, then enums, ranges and time); a state it refuses is answered with the last valid advice and why.
With a key every message published is signed (authentication.py).  Parameters of the model, procedure,
runway and session change at runtime on the ground before the takeoff roll (a new plan is computed in the
background, status INITIALISING and PLAN_RECONFIGURING until it is up) and are refused once it has begun.
"""

from __future__ import annotations

import math
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Path
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from tiltrotor_msgs.msg import Advisory, AircraftState, ReferenceTrajectory

from ..advisory.input_guard import REJECTED, SUSPECT, InputGuard
from ..model.parameters import ParameterError
from ..model.units import KNOT_TO_FT_S
from ..security.authentication import Verifier
from ..takeoff.rules import PROBLEMS
from . import conversion
from .advisor_parameters import RECONFIGURABLE, declare_advisor_parameters, read_config
from .advisor_health import session_health
from .advisor_session import AdvisorSession
from .authentication import Signer, declare_key, subscribe
from .declared import run_node
from .qos import DIAGNOSTICS_DEPTH, LATCHED, STREAM

ROLL_BEGUN_SPEED_KN = 1.0  # a state faster than this, farther than ROLL_BEGUN_FT or not in the ground roll
ROLL_BEGUN_FT = 1.0
HEALTH_ON_BAD_INPUT_S = 0.5  # refused states of one issue report to /diagnostics at most this often (+ the 1 Hz one)


class AdvisorNode(LifecycleNode):

    def __init__(self):
        super().__init__("tiltrotor_advisor")
        declare_advisor_parameters(self)
        self.key = declare_key(self)
        value = lambda name: self.get_parameter(name).value  # noqa: E731
        self.config = read_config(value)  # checked now: a bad parameter at start is exit code 2
        self.stale_timeout_s = value("stale_timeout_s")
        self.state_topic = value("state_topic")
        self.min_state_step_s, self.max_state_step_s = value("min_state_step_s"), value("max_state_step_s")
        prefix = value("reference_prefix").rstrip("/")
        self.advisory_publisher = self.create_publisher(Advisory, value("advisory_topic"), STREAM)
        self.reference_publishers = {name: self.create_publisher(ReferenceTrajectory, f"{prefix}/{name}", LATCHED)
                                     for name in (*PROBLEMS, "active")}
        self.path_publishers = {name: self.create_publisher(Path, f"{prefix}/{name}_path", LATCHED)
                                for name in (*PROBLEMS, "active")}
        self.diagnostics_publisher = self.create_publisher(DiagnosticArray, value("diagnostics_topic"),
                                                           DIAGNOSTICS_DEPTH)
        self.signers = {name: Signer(self.key) for name in ("advisory", *self.reference_publishers)}
        subscribe(self, AircraftState, self.state_topic, self.on_state, STREAM,  # the bytes are verified
                  undecodable=self.on_undecodable, with_info=True)
        self.session: AdvisorSession | None = None
        self.active = False
        self.stop_requested = lambda: False  # run_node sets it: a signal ends a configure that waits for its plan
        self._reset_input()
        self.state_publishers: list[str] = []
        self.last_bad_input_report = (-math.inf, "")  # (when, issue) of the last refused state reported
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        # on the steady clock: with use_sim_time the node's clock stands still until the simulator's /clock
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.05, self.check_stale, clock=steady)
        self.create_timer(0.2, self._count_state_publishers, clock=steady)
        self.create_timer(1.0, self.publish_health, clock=steady)
        if value("autostart"):
            self._autostart_timer = self.create_timer(0.0, self._autostart, clock=steady)
        self.get_logger().info(f"advisor for {self.config.describe()}, "
                               f"{'authenticated' if self.key else 'unauthenticated (no auth_key_file)'}")

    def _reset_input(self) -> None:
        self.guard = InputGuard(self.key is not None, self.min_state_step_s, self.max_state_step_s)
        self.verifier = Verifier(self.key) if self.key is not None else None
        self.last_advisory = Advisory()
        self.last_state_time = None  # monotonic time of the last state received
        self.last_power_required_hp = math.nan
        self.roll_begun = ""  # where the takeoff roll was seen to begin ("" before it)

    # --- lifecycle -----------------------------------------------------------------------------
    def _autostart(self) -> None:
        self.destroy_timer(self._autostart_timer)
        if self.trigger_configure() == TransitionCallbackReturn.SUCCESS:
            self.trigger_activate()

    def lifecycle_state(self) -> str:
        return self._state_machine.current_state[1]

    def on_configure(self, state) -> TransitionCallbackReturn:
        try:
            self.config = read_config(lambda name: self.get_parameter(name).value)
        except ParameterError as error:
            self.get_logger().error(f"configure refused: {error}")
            return TransitionCallbackReturn.FAILURE
        self._reset_input()
        session = self.session = AdvisorSession(self, self.config)
        self.get_logger().info(f"configuring: planning for {self.config.describe()}")
        while not session.ready.wait(0.05):
            if self.stop_requested():
                self._end_session()
                return TransitionCallbackReturn.FAILURE
        if session.error:
            self.get_logger().error(f"configure failed: {session.error}")
            self.publish_health(level="error", text=session.error)
            self._end_session()
            return TransitionCallbackReturn.FAILURE
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.session.announce = True
        self.active = True
        self.get_logger().info("active: advising")
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        advisory = self._copy_of_last()
        advisory.status = Advisory.STATUS_INACTIVE
        advisory.status_detail = "advisor deactivated (lifecycle): no advice until it is activated again"
        self._publish_advisory(advisory)
        self.active = False
        self.get_logger().info(advisory.status_detail)
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self._end_session()
        self._reset_input()
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        if self.active:
            self.on_deactivate(state)
        self._end_session()
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state) -> TransitionCallbackReturn:
        self.active = False
        self._end_session()
        return TransitionCallbackReturn.SUCCESS

    def _end_session(self, session: AdvisorSession | None = None) -> None:
        session = session or self.session
        if session is self.session:
            self.session = None
        if session is not None:
            session.close()

    @property
    def finalized(self) -> bool:
        return self.lifecycle_state() == "finalized"

    # --- runtime parameters -----------------------------------------------------------------
    def _check_parameters(self, parameters) -> SetParametersResult:
        names = [p.name for p in parameters]
        fixed = [name for name in names if name not in RECONFIGURABLE]
        if fixed:
            return SetParametersResult(successful=False, reason=f"{', '.join(fixed)}: read at start only (the "
                                                                "node must be restarted to change it)")
        if self.roll_begun:
            return SetParametersResult(successful=False, reason=(
                f"{', '.join(names)} refused: the takeoff roll has begun ({self.roll_begun}); the advice keeps "
                f"{self.config.describe()} (a lifecycle cleanup and configure on the ground resets it)"))
        given = {p.name: p.value for p in parameters}
        try:
            read_config(lambda name: given[name] if name in given else self.get_parameter(name).value)
        except ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters) -> None:
        names = {p.name for p in parameters}
        if "stale_timeout_s" in names:
            self.stale_timeout_s = self.get_parameter("stale_timeout_s").value
        config = read_config(lambda name: self.get_parameter(name).value)
        before, session = self.config, self.session
        self.config = config
        if session is None or config == before:
            return  # not configured: configure reads them
        if not before.shapes_the_plan_differently(config):
            session.set_runway_available(config.runway_available_ft)
            self.get_logger().info(f"runway available now {config.runway_available_ft:g} ft")
            return
        changed = ", ".join(sorted(names))
        self.get_logger().info(f"{changed} changed on the ground: re-planning for {config.describe()}")
        replacement = AdvisorSession(self, config, f"re-planning for {changed} changed ({config.describe()})")
        replacement.plan_status = Advisory.PLAN_RECONFIGURING
        replacement.announce = self.active
        self.session = replacement
        self.last_advisory = Advisory()  # the old plan's advice is not the new configuration's
        threading.Thread(target=session.close, name="old_session_close", daemon=True).start()

    # --- state -> advisory -------------------------------------------------------------------
    def on_state(self, message: AircraftState, data: bytes, info: dict | None = None) -> None:
        started = time.perf_counter()
        session = self.session
        if not self.active or session is None:
            return  # not advising (the last advisory said so)
        behind = self._behind_s(info)
        self.last_state_time = time.monotonic() - behind  # when it arrived, not when its turn came
        advisory = Advisory()
        advisory.state_stamp = message.header.stamp
        advisory.state_time_s = float(message.time_s)
        advisory.state_sequence = int(message.sequence)
        # a genuine, new sequence number is taken even when the state turns out unusable: it was the key holder's
        authentication = (self.verifier.check_and_accept(data, message.sequence) if self.verifier is not None
                          else None)
        values = conversion.state_values(message)
        verdict = self.guard.check(conversion.guard_input(message, values, authentication,
                                                          len(self.state_publishers)))
        advisory.input_issue = conversion.INPUT_CONSTANTS[verdict.issue]
        advisory.authenticated = self.key is not None and verdict.status != REJECTED
        if verdict.usable and not self.roll_begun:
            self._note_roll(values)
        plan = session.plan
        if plan is None:
            advisory.status = Advisory.STATUS_INITIALISING
            advisory.status_detail = session.error or session.plan_detail
        elif not verdict.usable:
            self._copy_decision(self.last_advisory, advisory)  # the last valid advice stands
            advisory.status = Advisory.STATUS_INPUT_REJECTED if verdict.status == REJECTED \
                else Advisory.STATUS_INPUT_INVALID
            advisory.status_detail = "state ignored: " + verdict.detail
            if (verdict.issue != self.last_bad_input_report[1]
                    or time.monotonic() - self.last_bad_input_report[0] > HEALTH_ON_BAD_INPUT_S):
                self.last_bad_input_report = (time.monotonic(), verdict.issue)
                self.publish_health(level="error", text=advisory.status_detail)
        else:
            advisory.status = Advisory.STATUS_INPUT_SUSPECT if verdict.status == SUSPECT else Advisory.STATUS_OK
            advisory.status_detail = verdict.detail
            self._advise(session, plan, values, advisory)
            if behind > self.stale_timeout_s and advisory.status == Advisory.STATUS_OK:
                advisory.status = Advisory.STATUS_STALE  # the advice is computed, but for a state this old
                advisory.status_detail = (f"advised {behind:.2f} s after the state arrived (stale_timeout_s = "
                                          f"{self.stale_timeout_s:g} s): the advisor is behind")
        if plan is not None and verdict.usable:
            self.last_advisory = advisory
        advisory.decision_time_ms = (time.perf_counter() - started) * 1e3
        self._publish_advisory(advisory, session)

    def on_undecodable(self, data: bytes, error: Exception) -> None:
        """Bytes that are no AircraftState: answered (INPUT_UNDECODABLE, the last valid advice kept)."""
        started = time.perf_counter()
        if not self.active or self.session is None:
            return
        verdict = self.guard.undecodable(len(data), type(error).__name__)
        advisory = Advisory()
        self._copy_decision(self.last_advisory, advisory)
        advisory.status, advisory.status_detail = Advisory.STATUS_INPUT_INVALID, "state ignored: " + verdict.detail
        advisory.input_issue = conversion.INPUT_CONSTANTS[verdict.issue]
        advisory.decision_time_ms = (time.perf_counter() - started) * 1e3
        self._publish_advisory(advisory)

    def _advise(self, session: AdvisorSession, plan, values: dict, advisory: Advisory) -> None:
        flight = conversion.flight_state(values)
        advice = session.advise(flight, values["engine_failed"], self.last_power_required_hp,
                                lambda: f"state at {values['time_s']:.2f} s")
        conversion.fill_advice(advisory, advice)
        self._fill(advisory, plan, session.config.runway_available_ft)
        if not values["engine_failed"]:
            self.last_power_required_hp = values["power_required_hp"]
            session.publish_nearest(advice.nearest_index)
        advisory.engine_failed = session.failure is not None

    def _note_roll(self, values: dict) -> None:
        if (values["phase"] != "ground_roll" or values["distance_ft"] > ROLL_BEGUN_FT
                or abs(values["u_ft_s"]) > ROLL_BEGUN_SPEED_KN * KNOT_TO_FT_S):
            self.roll_begun = (f"state at {values['time_s']:.2f} s: {values['distance_ft']:.0f} ft, "
                               f"{values['airspeed_kn']:.0f} kn, {values['phase']}")

    @staticmethod
    def _fill(advisory: Advisory, plan, runway_available_ft: float) -> None:
        """What the plan says whatever the state: field lengths and the TDP."""
        tdp = plan.tdp or {}
        required = plan.field_length_required_ft
        advisory.field_length_required_ft = float(required) if required is not None else math.nan
        advisory.takeoff_allowed = required is not None and required <= runway_available_ft
        balanced = plan.balanced_field_length_ft
        advisory.balanced_field_length_ft = float(balanced) if balanced is not None else math.nan
        advisory.tdp_distance_ft = float(tdp.get("distance_ft", math.nan))
        advisory.tdp_height_ft = float(tdp.get("height_ft", math.nan))
        advisory.tdp_speed_kn = float(tdp.get("speed_kn", math.nan))

    @staticmethod
    def _copy_decision(source: Advisory, target: Advisory) -> None:
        for name in ("engine_failed", "takeoff_allowed", "field_length_required_ft", "balanced_field_length_ft",
                     "tdp_distance_ft", "tdp_height_ft", "tdp_speed_kn", *conversion.ADVICE_FIELDS):
            setattr(target, name, getattr(source, name))

    def _copy_of_last(self) -> Advisory:
        advisory = Advisory()
        self._copy_decision(self.last_advisory, advisory)
        advisory.state_stamp = self.last_advisory.state_stamp
        advisory.state_time_s = self.last_advisory.state_time_s
        advisory.state_sequence = self.last_advisory.state_sequence
        return advisory

    # --- publishing ------------------------------------------------------------------------------
    def _publish_advisory(self, advisory: Advisory, session: AdvisorSession | None = None) -> None:
        session = session or self.session
        config = session.config if session is not None else self.config
        advisory.runway_available_ft = float(config.runway_available_ft)
        advisory.weight_lb = float(config.params.weight_lb)
        advisory.states_rejected = self.guard.rejected
        advisory.state_publishers = min(len(self.state_publishers), 255)
        if session is not None:
            advisory.plan_status, advisory.plan_detail = session.status()
        advisory.header.stamp = self.get_clock().now().to_msg()
        self.advisory_publisher.publish(self.signers["advisory"].sign(advisory))

    def publish_reference(self, name: str, message: ReferenceTrajectory, path: Path) -> None:
        self.reference_publishers[name].publish(self.signers[name].sign(message))
        self.path_publishers[name].publish(path)

    def _count_state_publishers(self) -> None:
        self.state_publishers = [f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                                 for info in self.get_publishers_info_by_topic(self.state_topic)]

    def _behind_s(self, info: dict | None) -> float:
        """Real time: how long ago the middleware received the state (a backlog under load); 0 in lockstep,
        where the simulator waits for each advisory, or without the time of receipt."""
        received_ns = (info or {}).get("received_timestamp") or 0
        if self.config.lockstep or received_ns <= 0:
            return 0.0
        return max(0.0, (time.time_ns() - received_ns) / 1e9)

    @property
    def stale_after_s(self) -> float:
        """No state for this long (wall clock) is STALE: stale_timeout_s, or in lockstep, where a state comes
        when the simulator has stepped (however busy the machine), lockstep_wait_s as the simulator's own bound."""
        return max(self.stale_timeout_s, self.config.lockstep_wait_s) if self.config.lockstep else self.stale_timeout_s

    def check_stale(self) -> None:
        if (not self.active or self.last_state_time is None
                or time.monotonic() - self.last_state_time <= self.stale_after_s):
            return
        advisory = self._copy_of_last()
        advisory.status = Advisory.STATUS_STALE
        age = time.monotonic() - self.last_state_time
        advisory.status_detail = f"no state for {age:.2f} s (stale after {self.stale_after_s:g} s)"
        self._publish_advisory(advisory)

    def publish_health(self, level: str | None = None, text: str | None = None) -> None:
        session = self.session
        if level is None:
            stale = self.last_state_time is not None and time.monotonic() - self.last_state_time > self.stale_after_s
            level, text = (("stale", "no aircraft state") if stale and self.active else
                           ("ok", "advising") if self.active and session is not None and session.plan is not None
                           else ("warn", f"{self.lifecycle_state()}: not advising") if not self.active
                           else ("warn", "planning"))
        values = {"lifecycle": self.lifecycle_state(), "authenticated": self.key is not None,
                  "weight_lb": self.config.params.weight_lb, "runway_available_ft": self.config.runway_available_ft,
                  "states_rejected": self.guard.rejected,
                  **{f"input_{issue}": count for issue, count in sorted(self.guard.counts.items())},
                  "state_publishers": ", ".join(self.state_publishers) or "none"}
        if self.verifier is not None:
            values["sequence_numbers_missed"] = self.verifier.sequence.missed
        if len(self.state_publishers) > 1 and level == "ok":
            level, text = "warn", f"{len(self.state_publishers)} publishers on {self.state_topic}"
        if self.guard.rejected and level == "ok":
            level, text = "warn", f"{self.guard.rejected} states rejected"
        if session is not None:
            level, text = session_health(session, level, text, values)
        self.diagnostics_publisher.publish(conversion.diagnostics_message(
            self.get_clock().now().to_msg(), "tiltrotor_advisor: advisor", level, text, values))

    def destroy_node(self):
        self.active = False
        self._end_session()
        return super().destroy_node()


def main(args=None) -> None:
    sys.setswitchinterval(0.001)  # the planner listener thread never holds the state callback up for long
    run_node(AdvisorNode, "advisor_node", args, done=lambda node: node.finalized)


if __name__ == "__main__":
    main()
