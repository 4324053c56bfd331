"""What the simulator and the advisor share: the parameters they declare (aircraft, model, procedure) and
how they start and stop (a bad parameter is a clear error, a signal a clean end)."""

from __future__ import annotations

import signal
import sys
import threading

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterUninitializedException)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..model.parameters import ParameterError, Parameters
from ..security.keys import KeyFileError
from ..takeoff.procedure import TakeoffProcedure
from ..takeoff.rules import GOVERNORS, check_governor


def float_range(low: float, high: float) -> dict:
    return {"floating_point_range": [FloatingPointRange(from_value=low, to_value=high)]}


def integer_range(low: int, high: int) -> dict:
    return {"integer_range": [IntegerRange(from_value=low, to_value=high, step=1)]}


def declare_model(node: Node) -> tuple[Parameters, TakeoffProcedure, str]:
    """Declare weight, braking, wind, governor, model parameters and procedure; return them validated
    (ParameterError if not); model_parameters apply last."""
    declare = node.declare_parameter
    nominal, procedure = Parameters(), TakeoffProcedure()
    declare("weight_lb", nominal.weight_lb, ParameterDescriptor(description="gross weight (lb)",
                                                                **float_range(*Parameters.info("weight_lb")["range"])))
    declare("governor", "off", ParameterDescriptor(description="rotor governor after the pilot delay: "
                                                               + " or ".join(GOVERNORS)))
    declare("braking_g", nominal.braking_g, ParameterDescriptor(
        description="deceleration of the braking run on the runway (g): 0.2 the dry runway, less on a wet one",
        **float_range(*Parameters.info("braking_g")["range"])))
    declare("wind_kn", nominal.wind_kn, ParameterDescriptor(
        description="steady wind along the runway (kn): positive a headwind, negative a tailwind",
        **float_range(*Parameters.info("wind_kn")["range"])))
    declare("model_parameters", [""], ParameterDescriptor(
        description="model parameters as NAME=VALUE (any name of `tiltrotor params`), e.g. k_ind=1.2"))
    for name, description in (("liftoff_speed_kn", "procedure lift-off speed V_L (kn)"),
                              ("climb_angle_deg", "procedure climb angle (deg)"),
                              ("acceleration_g", "procedure acceleration (g)")):
        low, high, _ = TakeoffProcedure.RANGES[name]
        declare(name, getattr(procedure, name), ParameterDescriptor(description=description,
                                                                    **float_range(low, high)))
    return model_from(lambda name: node.get_parameter(name).value)


MODEL_PARAMETERS = ("weight_lb", "governor", "braking_g", "wind_kn", "model_parameters", "liftoff_speed_kn",
                    "climb_angle_deg", "acceleration_g")  # what declare_model declares


def model_from(value) -> tuple[Parameters, TakeoffProcedure, str]:
    """The model, procedure and governor from ``value(name)`` of MODEL_PARAMETERS (ParameterError if bad)."""
    assignments = [a for a in value("model_parameters") if a]
    params = Parameters().with_values(**{name: value(name) for name in ("weight_lb", "braking_g", "wind_kn")}) \
        .with_assignments(assignments).validate()
    procedure = TakeoffProcedure(liftoff_speed_kn=value("liftoff_speed_kn"), climb_angle_deg=value("climb_angle_deg"),
                                 acceleration_g=value("acceleration_g")).validate()
    return params, procedure, check_governor(value("governor"))


BAD_PARAMETER = (ParameterError, KeyFileError, InvalidParameterValueException, InvalidParameterTypeException,
                 ParameterUninitializedException)
EXIT_BAD_PARAMETER = 2
SPIN_PERIOD_S = 0.05  # longest wait for work; after a signal the node stops within it


def make_node(node_class, program: str):
    """``node_class()`` after rclpy.init; a bad parameter is a one-line message and exit code 2, not a traceback.

    The node a bad parameter leaves half built is destroyed before the shutdown, as a finished one is
    (rclpy destroys a node's entities before the node, and the node before the context): left to the
    interpreter's exit, its entities would be torn down after the context, the order in which DDS has been
    seen to hang on exit (ros2/rclpy#456). Its __init__ must read every parameter before starting anything
    that Node.destroy_node does not stop (a thread, a process).
    """
    node = node_class.__new__(node_class)
    try:
        node.__init__()
        return node
    except BAD_PARAMETER as error:
        hint = " (floating-point parameters need a decimal point: 15000.0)" \
            if isinstance(error, InvalidParameterTypeException) and "expecting type 'DOUBLE'" in str(error) else ""
        print(f"{program}: {error}{hint}", file=sys.stderr, flush=True)
        Node.destroy_node(node)
        rclpy.try_shutdown()
        raise SystemExit(EXIT_BAD_PARAMETER)


def init_stopped_by_signals(args=None) -> threading.Event:
    """rclpy.init without rclpy's signal handlers; SIGINT and SIGTERM set the returned event instead.

    rclpy's own SIGINT handler raises KeyboardInterrupt wherever the main thread happens to be, also inside
    the C conversion of an incoming message, where it surfaces as a RuntimeError and the node dies with a
    traceback (seen when a SIGINT met a state being taken).  With this, a signal only asks the spin loop to end.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, lambda *_: stop.set())
    return stop


def run_node(factory, program: str, args=None, done=lambda node: False) -> None:
    """rclpy.init, the node (make_node), spin until SIGINT or SIGTERM (within SPIN_PERIOD_S) or ``done(node)``,
    then a clean shutdown."""
    stop = init_stopped_by_signals(args)
    node = make_node(factory, program)
    node.stop_requested = stop.is_set  # for a node that waits inside a callback (the advisor's configure)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop.is_set() and rclpy.ok() and not done(node):
            executor.spin_once(timeout_sec=SPIN_PERIOD_S)
    except ExternalShutdownException:
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
