"""The advisor node's parameters: their declaration, which may change at runtime, and the configuration
they make (advisor_session.AdvisorConfig)."""

from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

from ..advisory.failure_response import REPLAN_TIMEOUT_S
from ..advisory.input_guard import MAX_STEP_S, MIN_STEP_S
from ..advisory.lockstep import CTO_LATENCY_S, REPLAN_LATENCY_S, RTO_LATENCY_S, Cadence
from ..advisory.replan import REPLAN_MAX_ITERATIONS
from ..advisory.whatif import WHATIF_MAX_ITERATIONS
from ..advisory.whatif_process import HANG_S
from ..advisory.worker_process import RUNAWAY_CPU_S
from .advisor_session import LOCKSTEP_WAIT_S, SUBSCRIBER_WAIT_S, AdvisorConfig
from .declared import MODEL_PARAMETERS, declare_model, float_range, integer_range, model_from

# set at runtime through the parameter services: on the ground before the takeoff roll a new session (a new
# plan) is built, the runway alone is taken at once; once the roll has begun a change is refused
SESSION_PARAMETERS = ("runway_available_ft", "replan_timeout_s", "replan_max_iterations", "test_replan_delay_s",
                      "whatif", "whatif_max_iterations", "wait_for_subscribers")
RECONFIGURABLE = MODEL_PARAMETERS + SESSION_PARAMETERS + ("stale_timeout_s",)


def declare_advisor_parameters(node) -> None:
    """Every parameter of the advisor but auth_key_file (authentication.declare_key)."""
    declare_model(node)  # validated here, so that a bad one at start is exit code 2
    declare = node.declare_parameter
    fixed = {"read_only": True}  # read when the node starts
    declare("runway_available_ft", 1000.0,
            ParameterDescriptor(description="runway available (ft)", **float_range(1.0, 100000.0)))
    declare("state_topic", "/tiltrotor/state", ParameterDescriptor(description="AircraftState input", **fixed))
    declare("advisory_topic", "/tiltrotor/advisory", ParameterDescriptor(description="Advisory output", **fixed))
    declare("reference_prefix", "/tiltrotor/reference", ParameterDescriptor(
        description="prefix of the cto, rto, active (and *_path) reference topics", **fixed))
    declare("diagnostics_topic", "/diagnostics", ParameterDescriptor(description="DiagnosticArray output", **fixed))
    declare("stale_timeout_s", 0.2, ParameterDescriptor(description="no state for this long: status STALE",
                                                        **float_range(0.01, 10.0)))
    declare("replan_timeout_s", REPLAN_TIMEOUT_S, ParameterDescriptor(
        description="a re-plan not back in this time is replaced by the precomputed plan (keep it under the "
                    "pilot delay)", **float_range(0.0001, 10.0)))
    declare("replan_max_iterations", REPLAN_MAX_ITERATIONS, ParameterDescriptor(description="IPOPT iteration cap of the re-plan",
                                                              **integer_range(1, 3000)))
    declare("whatif", True, ParameterDescriptor(
        description="keep solving the CTO and RTO from the latest state (two processes); false: the runways "
                    "required come from the plan indexed by the state alone"))
    declare("whatif_max_iterations", WHATIF_MAX_ITERATIONS, ParameterDescriptor(
        description="IPOPT iteration cap of a what-if solve (an answer that reaches it says failed)",
        **integer_range(1, 3000)))
    declare("test_replan_delay_s", 0.0, ParameterDescriptor(
        description="extra seconds added to each re-plan: only for testing the too-late fallback",
        **float_range(0.0, 60.0)))
    declare("wait_for_subscribers", 0, ParameterDescriptor(
        description="before announcing the plan (its references release a simulator waiting for them), wait "
                    f"up to {SUBSCRIBER_WAIT_S:g} s until the advisory topic has this many subscriptions, e.g. "
                    "a recorder that must not miss the first advisories", **integer_range(0, 100)))
    declare("min_state_step_s", MIN_STEP_S, ParameterDescriptor(
        description="a state whose time_s is less than this after the last state used is refused (TOO_FREQUENT)",
        **float_range(0.0, 0.5), **fixed))
    declare("max_state_step_s", MAX_STEP_S, ParameterDescriptor(
        description="a state whose time_s is more than this after the previous one is refused (TIME_JUMP)",
        **float_range(0.01, 60.0), **fixed))
    declare("lockstep", False, ParameterDescriptor(
        description="simulated time (with use_sim_time and a simulator in lockstep): each what-if and re-plan "
                    "answer is used a fixed simulated latency after the state it was asked for, waited for if "
                    "late, so that the advice is what is computed whatever the load (advisory/lockstep.py); "
                    "false: real time, answers used when they arrive", **fixed))
    declare("lockstep_cto_latency_s", CTO_LATENCY_S, ParameterDescriptor(
        description="lockstep: simulated time after its state when a CTO what-if answer is used",
        **float_range(0.0, 10.0), **fixed))
    declare("lockstep_rto_latency_s", RTO_LATENCY_S, ParameterDescriptor(
        description="lockstep: simulated time after its state when an RTO what-if answer is used",
        **float_range(0.0, 10.0), **fixed))
    declare("lockstep_replan_latency_s", REPLAN_LATENCY_S, ParameterDescriptor(
        description="lockstep: simulated time after the failure state when the re-plan answer is used",
        **float_range(0.0, 10.0), **fixed))
    declare("lockstep_wait_s", LOCKSTEP_WAIT_S, ParameterDescriptor(
        description="lockstep: STALE only after this long (wall clock) without a state (the simulator's own bound "
                    "on its wait); an answer that is due is waited for until it comes or its process hangs "
                    "(worker_hang_s)",
        **float_range(0.1, 3600.0), **fixed))
    declare("worker_hang_s", HANG_S, ParameterDescriptor(
        description="a what-if or re-plan process with a request outstanding that has used no CPU and not been "
                    "runnable for this long (wall clock: stopped, deadlocked) is taken as hung, as is one request "
                    f"using {RUNAWAY_CPU_S:g} s of CPU: killed and started anew (waiting for a core on a busy "
                    "machine is not hanging)", **float_range(0.5, 600.0), **fixed))
    declare("autostart", True, ParameterDescriptor(
        description="configure and activate at start (false: wait for the lifecycle services)", **fixed))


def read_config(value) -> AdvisorConfig:
    """The configuration from ``value(name)`` (ParameterError for a bad model parameter)."""
    params, procedure, governor = model_from(value)
    return AdvisorConfig(params, procedure, governor, float(value("runway_available_ft")),
                         float(value("replan_timeout_s")), int(value("replan_max_iterations")),
                         float(value("test_replan_delay_s")), bool(value("whatif")),
                         int(value("whatif_max_iterations")), int(value("wait_for_subscribers")),
                         bool(value("lockstep")),
                         Cadence(float(value("lockstep_cto_latency_s")), float(value("lockstep_rto_latency_s")),
                                 float(value("lockstep_replan_latency_s"))),
                         float(value("lockstep_wait_s")), float(value("worker_hang_s")))
