"""`tiltrotor demo`."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..model.parameters import Parameters
from .common import BadInput, add_model_options, auth_key, emit, model_parameters, output_dir

NAME = "demo"
HELP = ("the whole scenario: simulator, advisor and recorder nodes over ROS 2, an "
        "engine failure, the advisory timeline and the bag")


def add_arguments(parser) -> None:
    parser.add_argument("--failure-height", type=_failure_height, default=10.0, metavar="FT|none",
                        help="engine failure when the climb reaches this height (default 10 ft; none: no failure)")
    parser.add_argument("--failure-distance", type=float, metavar="FT",
                        help="instead: engine failure at this distance from brake release (the ground roll too)")
    parser.add_argument("--failure-time", type=float, metavar="S",
                        help="instead: engine failure this long after brake release")
    parser.add_argument("--actual", action="append", default=[], metavar="NAME=VALUE",
                        help="the simulated aircraft or procedure differs from what the advisor is told: any "
                             "parameter of `tiltrotor params` (weight_lb, air_density, ...) or acceleration_g, "
                             "liftoff_speed_kn, climb_angle_deg (repeatable)")
    parser.add_argument("--runway-available", type=float, default=1000.0, metavar="FT")
    parser.add_argument("--real-time-factor", type=float, default=1.0, metavar="F",
                        help="simulated seconds per wall-clock second (default 1: real time)")
    parser.add_argument("--lockstep", action="store_true",
                        help="simulated time: the simulator publishes /clock and waits for the advisory of each "
                             "state, the advisor uses each answer at a fixed simulated latency; the same flight "
                             "however busy the machine (the tests' mode; default: real time)")
    parser.add_argument("--lockstep-latencies", type=float, nargs=3, metavar=("CTO_S", "RTO_S", "REPLAN_S"),
                        help="with --lockstep: the simulated seconds after its state at which a CTO and an RTO "
                             "what-if answer and a re-plan are used (default 0.04 0.1 0.1: their solve times "
                             "idle, advisory/lockstep.py); larger ones ask fewer what-ifs")
    parser.add_argument("--bag-folder", default="bags", metavar="DIR", help="bags/<name>/ is written here")
    add_model_options(parser, wind=True)
    parser.add_argument("--auth-key-file", metavar="FILE",
                        help="run the nodes with this key (`tiltrotor keygen FILE`): every message signed and "
                             "verified, and the bag checked (docs/security.md)")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--out", default="out/demo", metavar="DIR",
                        help="node logs, demo.json and demo.png (default out/demo)")


def main(args) -> int:
    from ..recording.analysis_figure import analysis_figure
    from ..recording.analysis_text import summary_text
    from ..recording.bag_analysis import analyze
    from ..recording.bag_reader import read_bag
    from ..recording.errors import BagError
    from ..launch import run_demo
    params = model_parameters(args)
    weight = params.weight_lb
    assignments = [f"{name}={value!r}" for (name, value), (_, default) in zip(params, Parameters())
                   if value != default and name != "weight_lb"]
    if not (math.isfinite(args.runway_available) and args.runway_available > 0):
        raise BadInput(f"--runway-available {args.runway_available:g} ft: must be a length above 0 ft")
    if args.failure_distance is not None and not (math.isfinite(args.failure_distance) and
                                                  0.0 <= args.failure_distance <= 5000.0):
        raise BadInput(f"--failure-distance {args.failure_distance:g} ft is outside its valid range 0 to 5000 ft")
    if args.failure_time is not None and not (math.isfinite(args.failure_time) and 0.0 <= args.failure_time <= 120.0):
        raise BadInput(f"--failure-time {args.failure_time:g} s is outside its valid range 0 to 120 s")
    if sum(x is not None for x in (args.failure_distance, args.failure_time)) > 1:
        raise BadInput("--failure-distance and --failure-time: give at most one")
    actual = actual_overrides(args.actual, params)
    cadence = lockstep_cadence(args.lockstep_latencies, args.lockstep)
    if not (math.isfinite(args.real_time_factor) and 0.01 <= args.real_time_factor <= 100.0):
        raise BadInput(f"--real-time-factor {args.real_time_factor:g} is outside its valid range 0.01 to 100")
    key = auth_key(args.auth_key_file)
    out = output_dir(args.out)
    bags = output_dir(args.bag_folder)
    try:
        run = run_demo(args.failure_height, weight, args.runway_available, bags, log_folder=out / "logs",
                       model_parameters=assignments, failure_distance_ft=args.failure_distance,
                       failure_time_s=args.failure_time, simulator_overrides=actual,
                       real_time_factor=args.real_time_factor, lockstep=args.lockstep, cadence=cadence,
                       auth_key_file=str(Path(args.auth_key_file).resolve()) if key else None,
                       progress=lambda line: print(line, file=sys.stderr, flush=True))
    except RuntimeError as error:
        print(f"tiltrotor demo: {error}", file=sys.stderr)
        return 1
    try:
        recording = read_bag(run["bag"], key)
    except BagError as error:
        print(f"tiltrotor demo: the recorded bag does not read back: {error}", file=sys.stderr)
        return 1
    run["actual"] = actual
    result = {"run": run, **analyze(recording, model_parameters(args))}
    emit(result, out, "demo", lambda r, path: analysis_figure(recording, r, path),
          lambda r: summary_text(r) + f"\nbag: {run['bag']}", args.json)
    return 0


def lockstep_cadence(latencies: list[float] | None, lockstep: bool):
    """The lockstep Cadence of ``--lockstep-latencies`` (None: the advisor's default), checked."""
    from ..advisory.lockstep import Cadence
    if latencies is None:
        return None
    if not lockstep:
        raise BadInput("--lockstep-latencies: only with --lockstep (in real time the answers come when they come)")
    try:
        return Cadence(*latencies)
    except ValueError as error:
        raise BadInput(f"--lockstep-latencies: {error}") from None


def actual_overrides(assignments: list[str], params: Parameters) -> dict:
    """The simulator node's parameters for ``--actual NAME=VALUE ...``: weight_lb, the procedure's and
    model_parameters (the advisor's assignments, then these), each checked against its valid range."""
    from ..takeoff.procedure import TakeoffProcedure
    procedure_names = ("acceleration_g", "liftoff_speed_kn", "climb_angle_deg")
    overrides, model = {}, []
    for assignment in assignments:
        name, _, text = assignment.partition("=")
        name = name.strip()
        try:
            value = float(text)
        except ValueError:
            raise BadInput(f"--actual {assignment!r}: NAME=VALUE with a number") from None
        if name in procedure_names:
            low, high, unit = TakeoffProcedure.RANGES[name]
            if not (math.isfinite(value) and low <= value <= high):
                raise BadInput(f"--actual {name} = {value:g} {unit} is outside its valid range {low:g} to {high:g} "
                               f"{unit}")
            overrides[name] = value
        elif name in Parameters.names():
            params.with_values(**{name: value}).validate()  # names the value and the range if it is bad
            if name == "weight_lb":
                overrides["weight_lb"] = value
            else:
                model.append(f"{name}={value!r}")
        else:
            raise BadInput(f"--actual {name}: not a parameter of `tiltrotor params` nor one of "
                           f"{', '.join(procedure_names)}")
    if model:
        configured = [f"{n}={v!r}" for (n, v), (_, default) in zip(params, Parameters())
                      if v != default and n != "weight_lb"]
        overrides["model_parameters"] = configured + model
    return overrides


def _failure_height(text: str) -> float | None:
    if text.lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is neither a height in ft nor 'none'") from None
    if not (math.isfinite(value) and 0.0 <= value <= 100.0):
        raise argparse.ArgumentTypeError(f"failure height {text} ft is outside its valid range 0 to 100 ft")
    return value
