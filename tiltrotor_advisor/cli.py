"""The ``tiltrotor`` command: offline work with the model.  Every result can be printed as JSON.

Exit codes: 0 done, 1 no solution (e.g. no trim within the limits), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

from .parameters import ParameterError, Parameters

EXIT_NO_SOLUTION = 1
EXIT_BAD_INPUT = 2


class BadInput(ValueError):
    pass


def _json_default(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def to_json(data) -> str:
    return json.dumps(_finite(data), indent=2, default=_json_default)


def _finite(data):
    """NaN and infinity become null: JSON has no such numbers."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: _finite(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_finite(v) for v in data]
    return data


def write_atomically(path: Path, text: str) -> Path:
    """Write beside the target and rename, so an interrupted write never spoils an older file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(handle, "w") as stream:
        stream.write(text)
    os.replace(temporary, path)
    return path


def _output_dir(text: str) -> Path:
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise BadInput(f"--out {text}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise BadInput(f"--out {text}: cannot create the folder ({error.strerror})") from None
    if not os.access(path, os.W_OK):
        raise BadInput(f"--out {text}: the folder is not writable")
    return path


def _parameters(args) -> Parameters:
    params = Parameters.from_yaml(Path(args.params)) if getattr(args, "params", None) else Parameters()
    if getattr(args, "weight", None) is not None:
        params = params.with_values(weight_lb=args.weight)
    return params.with_assignments(getattr(args, "set", None) or [])


def _add_model_options(parser):
    parser.add_argument("--weight", type=float, metavar="LB", help="gross weight (default 14,000 lb)")
    parser.add_argument("--set", action="append", metavar="NAME=VALUE", default=[],
                        help="any parameter of `tiltrotor params` (repeatable)")
    parser.add_argument("--params", metavar="YAML", help="parameter file (name: value); --set applies on top")


def cmd_params(args) -> int:
    params = _parameters(args)
    if args.write:
        write_atomically(Path(args.write), params.to_yaml())
    rows = params.table()
    if args.json:
        print(to_json(rows))
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            print(f"{r['name']:<{width}}  {r['value']:>12.6g} {r['unit']:<10} [{r['min']:g}, {r['max']:g}]  "
                  f"{r['description']}")
    return 0


def cmd_trim(args) -> int:
    from .power_breakdown import power_breakdown
    from .trim import TrimError, trim
    params = _parameters(args)
    try:
        result = trim(args.speed, args.flight_path_angle, args.nacelle, args.acceleration, params,
                      raise_on_failure=False)
    except TrimError as error:
        raise BadInput(str(error)) from None
    data = result.as_dict()
    if result.status == "trimmed":
        parts = power_breakdown(result.state, result.control, params)
        data.update(rotor_power_hp=parts["rotor_power_hp"], surfaces_lb=parts["surfaces_lb"])
    if args.json:
        print(to_json(data))
    elif result.status == "trimmed":
        rotor, surfaces = data["rotor_power_hp"], data["surfaces_lb"]
        print(f"trim at {args.speed:g} kn, gamma {args.flight_path_angle:g} deg, nacelle {args.nacelle:g} deg, "
              f"{args.acceleration:g} g, {params.weight_lb:,.0f} lb:\n"
              f"  thrust {result.thrust_lb:,.0f} lb per rotor (C_T {result.thrust_coefficient:.5f}), stick "
              f"{result.stick_in:+.3f} in, pitch {result.pitch_deg:+.2f} deg\n"
              f"  power required {result.power_required_hp:,.0f} hp, induced velocity "
              f"{result.induced_velocity_ft_s:.1f} ft/s, download {result.download_lb:,.0f} lb, residual "
              f"{result.residual_norm:.1e}\n"
              f"  power: induced {rotor['induced']:,.0f}, climb {rotor['climb']:,.0f}, profile "
              f"{rotor['profile']:,.0f} hp; lift / drag lb: "
              + ", ".join(f"{name} {s['lift']:,.0f} / {s['drag']:,.0f}" for name, s in surfaces.items()))
    if result.status != "trimmed":
        print(f"tiltrotor trim: {result.message}", file=sys.stderr)
        return EXIT_NO_SOLUTION
    return 0


def cmd_power_curve(args) -> int:
    from .figures import power_curve_figure
    from .power_curve import DEFAULT_NACELLES_DEG, power_curve
    from .trim import TrimError
    params = _parameters(args)
    out = _output_dir(args.out)
    try:
        curve = power_curve(args.nacelle or DEFAULT_NACELLES_DEG, params=params)
    except TrimError as error:
        raise BadInput(str(error)) from None
    write_atomically(out / "power_curve.json", to_json(curve))
    figure = power_curve_figure(curve, out / "power_curve.png")
    if args.json:
        print(to_json(curve))
    else:
        print(f"power required in level flight, {params.weight_lb:,.0f} lb (P_OEI {params.p_oei_hp:g} hp):")
        for entry in curve["curves"]:
            trimmed = [p for p in entry["points"] if p["status"] == "trimmed"]
            hover = next((p for p in trimmed if p["speed_kn"] == 0.0), None)
            low = entry["minimum_power"]
            print(f"  nacelle {entry['nacelle_deg']:>4g} deg: {len(trimmed)}/{len(entry['points'])} speeds trimmed"
                  + (f", hover {hover['power_required_hp']:,.0f} hp" if hover else "")
                  + (f", minimum {low['power_required_hp']:,.0f} hp at {low['speed_kn']:g} kn" if low else ""))
        print(f"wrote {out / 'power_curve.json'} and {figure}")
    return 0


def _procedure(args):
    from .takeoff import TakeoffProcedure
    return TakeoffProcedure(liftoff_speed_kn=args.liftoff_speed, failure_height_ft=args.failure_height,
                            climb_angle_deg=args.climb_angle, acceleration_g=args.acceleration).validate()


def cmd_solve(args) -> int:
    from .solve import solve_case
    from .trim import TrimError
    params = _parameters(args)
    if args.pilot_delay is not None:
        params = params.with_values(pilot_delay_s=args.pilot_delay)
    procedure = _procedure(args)
    if not 0.1 <= args.rate_limit_scale <= 10.0:
        raise BadInput(f"--rate-limit-scale {args.rate_limit_scale:g} is outside the valid range 0.1 to 10")
    if not 5 <= args.nodes <= 401:
        raise BadInput(f"--nodes {args.nodes} is outside the valid range 5 to 401")
    out = _output_dir(args.out) if args.out else None
    try:
        result = solve_case(args.problem, procedure, params, governor=args.governor,
                            rate_limit_scale=args.rate_limit_scale, nodes=args.nodes,
                            transcription=args.transcription)
    except TrimError as error:
        raise BadInput(str(error)) from None
    from .figures import takeoff_figure
    _emit(result, out, args.problem, takeoff_figure, summary_line, args.json)
    return 0 if result["status"] == "optimal" else EXIT_NO_SOLUTION


def _emit(result: dict, out: Path | None, stem: str, figure, summary, as_json: bool) -> None:
    """DIR/<stem>.json and DIR/<stem>.png when there is a DIR; the JSON or the summary on stdout."""
    if out is not None:
        write_atomically(out / f"{stem}.json", to_json(result))
        figure(result, out / f"{stem}.png")
    if as_json:
        print(to_json(result))
    else:
        print(summary(result))
        if out is not None:
            print(f"wrote {out / (stem + '.json')} and {out / (stem + '.png')}")


def summary_line(result: dict) -> str:
    inputs = result["inputs"]
    head = (f"{result['case'].upper()} {inputs['weight_lb']:,.0f} lb, governor {inputs['governor']}, failure at "
            f"{result['failure_point']['height_ft']:g} ft: {result['status']}")
    if result["status"] != "optimal":
        return head + f" ({result['solver_status']}, {result['iterations']} iterations): no runway length"
    return (head + f", runway {result['runway_ft']:,.1f} ft, t_f {result['final_time_s']:.2f} s, "
            f"{result['iterations']} iterations, {result['solve_time_s']:.2f} s, re-simulation error "
            f"{result['max_resimulation_error_ft']:.2g} ft")


def cmd_study(args) -> int:
    from .studies import cases, run_case
    from .study_report import write_study_outputs
    from .sweep import run_sweep
    try:
        selected = cases(args.name, args.governor)
    except KeyError as error:
        raise BadInput(error.args[0]) from None
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    if jobs < 1:
        raise BadInput(f"--jobs {jobs} is outside the valid range 1 or more")
    out = _output_dir(args.out)

    def describe(record):
        parts = [f"{p.upper()} " + (f"{record[p]['runway_ft']:,.0f} ft" if record[p]["status"] == "optimal"
                                     else record[p]["status"]) for p in ("cto", "rto")]
        return f"{record['study']} {record['label']}: " + ", ".join(parts) + f" ({record['wall_time_s']:.1f} s)"

    started = time.perf_counter()
    from .transcription import takeoff_ode
    takeoff_ode().pointwise("values")  # compile once here, before the workers would each do it
    records = run_sweep(selected, run_case, out, jobs=jobs, scheduler=args.scheduler, describe=describe,
                        cost=lambda case: case.nodes * (3 if case.transcription == "radau" else 1))
    command = ("tiltrotor study " + args.name + (f" --jobs {args.jobs}" if args.jobs else "")
               + (f" --governor {args.governor}" if args.governor else ""))
    written = write_study_outputs(records, out, command)
    solves = [records[i][p] for i in range(len(records)) for p in ("cto", "rto")]
    optimal = sum(1 for s in solves if s["status"] == "optimal")
    print(f"{optimal} of {len(solves)} solves optimal in {time.perf_counter() - started:.1f} s; wrote "
          f"{out / 'report.md'} and {len(written) - 1} study files")
    return 0 if optimal == len(solves) else EXIT_NO_SOLUTION


def cmd_tdp(args) -> int:
    from .decision_point import takeoff_decision
    params = _parameters(args)
    if args.runway_available is not None and not (math.isfinite(args.runway_available)
                                                  and args.runway_available > 0):
        raise BadInput(f"--runway-available {args.runway_available:g} ft is outside the valid range: "
                       "more than 0 ft")
    out = _output_dir(args.out) if args.out else None
    if args.jobs not in (1, 2):
        raise BadInput(f"--jobs {args.jobs}: the analysis has two independent chains, so 1 or 2")
    result = takeoff_decision(params, args.runway_available, governor=args.governor, check=args.check,
                              jobs=args.jobs)
    from .figures import decision_figure
    _emit(result, out, "tdp", decision_figure, decision_summary, args.json)
    return 0 if result["field_length_required_ft"] is not None else EXIT_NO_SOLUTION


def decision_summary(result: dict) -> str:
    lines = [f"takeoff decision, {result['weight_lb']:,.0f} lb, governor {result['governor']}: "
             f"{len(result['curve'])} failure points, {result['solves']} solves, {result['wall_time_s']:.1f} s"]
    for e in result["curve"]:
        def text(problem):
            return (f"{e[problem + '_runway_ft']:7,.0f} ft" if e[problem + "_status"] == "optimal"
                    else f"{e[problem + '_status']:>10}")
        lines.append(f"  {e['phase']:6} {e['failure_distance_ft']:6.0f} ft {e['height_ft']:5.1f} ft high "
                     f"{e['speed_kn']:5.1f} kn: CTO {text('cto')}  RTO {text('rto')}")
    tdp = result["tdp"]
    if tdp is None:
        lines.append("no takeoff decision point: no failure point allows either a CTO or an RTO")
        return "\n".join(lines)
    lines.append(f"TDP: {tdp['distance_ft']:,.0f} ft from brake release, {tdp['height_ft']:.1f} ft high, "
                 f"{tdp['speed_kn']:.1f} kn ({tdp['rule']})")
    lines.append(f"field length required {result['field_length_required_ft']:,.0f} ft; balanced field length "
                 + (f"{result['balanced_field_length_ft']:,.0f} ft" if result["balanced_field_length_ft"]
                    else "none (the CTO and RTO curves do not cross)"))
    if result["runway_available_ft"] is not None:
        verdict = "allowed" if result["allowed"] else "NOT allowed"
        lines.append(f"runway available {result['runway_available_ft']:,.0f} ft: takeoff {verdict}, margin "
                     f"{result['margin_ft']:+,.0f} ft")
    return "\n".join(lines)


def _ambient(text: str) -> tuple:
    try:
        altitude, temperature = text.split(":")
        return float(altitude), None if temperature.lower() == "isa" else float(temperature)
    except ValueError:
        raise BadInput(f"--ambient {text!r}: give PRESSURE_ALTITUDE_FT:TEMPERATURE_C or ALT:isa, "
                       "e.g. 4000:isa or 0:35") from None


def cmd_charts(args) -> int:
    from .atmosphere import density_ratio
    from .charts import (DEFAULT_AMBIENTS, DEFAULT_RUNWAYS_FT, DEFAULT_WEIGHTS_LB, WEIGHT_LIMITS_LB, ChartPoint,
                         MaxWeightQuery, chart_point, charts_markdown, maximum_weight)
    from .figures import charts_figure
    from .sweep import run_sweep
    weights = args.weights or list(DEFAULT_WEIGHTS_LB)
    ambients = [_ambient(a) for a in args.ambient] if args.ambient else list(DEFAULT_AMBIENTS)
    runways = args.runways or list(DEFAULT_RUNWAYS_FT)
    low, high = WEIGHT_LIMITS_LB
    for w in weights:
        if not low <= w <= high:
            raise BadInput(f"--weights {w:g} lb is outside the valid range {low:,.0f} to {high:,.0f} lb")
    for r in runways:
        if not (math.isfinite(r) and r > 0):
            raise BadInput(f"--runways {r:g} ft is outside the valid range: more than 0 ft")
    for altitude, temperature in ambients:
        density_ratio(altitude, temperature)  # ParameterError names the bad value and the range
    jobs = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    if jobs < 1:
        raise BadInput(f"--jobs {jobs} is outside the valid range 1 or more")
    out = _output_dir(args.out)
    from .decision_point import DecisionAnalysis
    points = run_sweep([ChartPoint(w, a, t) for a, t in ambients for w in weights], chart_point, out, jobs=jobs,
                       worker_context=DecisionAnalysis)
    queries = []
    for a, t in ambients:
        known = tuple((p["weight_lb"], p["field_length_required_ft"]) for p in points
                      if p["altitude_ft"] == a and p["temperature_c"] == t)
        queries += [MaxWeightQuery(r, a, t, known) for r in runways]
    limits = run_sweep(queries, maximum_weight, out, jobs=jobs, worker_context=DecisionAnalysis)
    command = "tiltrotor charts" + "".join(f" --ambient {a:g}:{'isa' if t is None else f'{t:g}'}"
                                           for a, t in ambients)
    write_atomically(out / "charts.json", to_json({"points": points, "maximum_weight": limits}))
    write_atomically(out / "charts.md", charts_markdown(points, limits, command))
    charts_figure(points, limits, out / "charts.png")
    print(charts_markdown(points, limits, command))
    print(f"wrote {out / 'charts.json'}, {out / 'charts.md'} and {out / 'charts.png'}")
    return 0


def cmd_fit_figures(args) -> int:
    from .figures import fit_figures
    for path in fit_figures(_output_dir(args.out)):
        print(f"wrote {path}")
    return 0


def cmd_analyze(args) -> int:
    from .bag_analysis import BagError, analysis_figure, analyze, read_bag, summary_text
    try:
        recording = read_bag(args.bag)
    except BagError as error:
        raise BadInput(str(error)) from None
    out = _output_dir(args.out) if args.out else None
    _emit(analyze(recording, _parameters(args)), out, "analysis",
          lambda result, path: analysis_figure(recording, result, path), summary_text, args.json)
    return 0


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


def cmd_demo(args) -> int:
    from .bag_analysis import BagError, analysis_figure, analyze, read_bag, summary_text
    from .demo import run_demo
    params = _parameters(args)
    weight = params.weight_lb
    assignments = [f"{name}={value!r}" for (name, value), (_, default) in zip(params, Parameters())
                   if value != default and name != "weight_lb"]
    if not (math.isfinite(args.runway_available) and args.runway_available > 0):
        raise BadInput(f"--runway-available {args.runway_available:g} ft: must be a length above 0 ft")
    if args.failure_distance is not None and not (math.isfinite(args.failure_distance) and
                                                  0.0 <= args.failure_distance <= 5000.0):
        raise BadInput(f"--failure-distance {args.failure_distance:g} ft is outside its valid range 0 to 5000 ft")
    if not (math.isfinite(args.real_time_factor) and 0.01 <= args.real_time_factor <= 100.0):
        raise BadInput(f"--real-time-factor {args.real_time_factor:g} is outside its valid range 0.01 to 100")
    out = _output_dir(args.out)
    bags = _output_dir(args.bag_folder)
    try:
        run = run_demo(args.failure_height, weight, args.runway_available, bags, log_folder=out / "logs",
                       model_parameters=assignments, failure_distance_ft=args.failure_distance,
                       real_time_factor=args.real_time_factor,
                       progress=lambda line: print(line, file=sys.stderr, flush=True))
    except RuntimeError as error:
        print(f"tiltrotor demo: {error}", file=sys.stderr)
        return 1
    try:
        recording = read_bag(run["bag"])
    except BagError as error:
        print(f"tiltrotor demo: the recorded bag does not read back: {error}", file=sys.stderr)
        return 1
    result = {"run": run, **analyze(recording, _parameters(args))}
    _emit(result, out, "demo", lambda r, path: analysis_figure(recording, r, path),
          lambda r: summary_text(r) + f"\nbag: {run['bag']}", args.json)
    return 0


def cmd_recover_bag(args) -> int:
    from .bag_writer import BagError, recover_bag
    if not Path(args.bag).is_dir():
        raise BadInput(f"{args.bag}: no such bag folder")
    try:
        summary = recover_bag(args.bag)
    except BagError as error:
        raise BadInput(str(error)) from None
    print(f"recovered {summary}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tiltrotor", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("params", help="list every model parameter with value, unit and valid range")
    _add_model_options(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--write", metavar="YAML", help="also write the parameters to this YAML file")
    p.set_defaults(func=cmd_params)

    p = sub.add_parser("trim", help="steady or constant-acceleration trim")
    p.add_argument("--speed", type=float, required=True, metavar="KN")
    p.add_argument("--flight-path-angle", type=float, default=0.0, metavar="DEG")
    p.add_argument("--nacelle", type=float, required=True, metavar="DEG", help="90 = helicopter, 0 = airplane")
    p.add_argument("--acceleration", type=float, default=0.0, metavar="G", help="along the flight path")
    _add_model_options(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_trim)

    p = sub.add_parser("power-curve", help="power required in level flight, 0-140 kn")
    p.add_argument("--nacelle", type=float, nargs="+", metavar="DEG", help="nacelle angles (default 90 75 60)")
    _add_model_options(p)
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_power_curve)

    p = sub.add_parser("solve", help="optimal continued (cto) or rejected (rto) takeoff after an engine failure")
    p.add_argument("problem", choices=["cto", "rto"])
    p.add_argument("--liftoff-speed", type=float, default=40.0, metavar="KN")
    p.add_argument("--failure-height", type=float, default=10.0, metavar="FT", help="0 = at lift-off")
    p.add_argument("--climb-angle", type=float, default=8.0, metavar="DEG")
    p.add_argument("--acceleration", type=float, default=0.2, metavar="G")
    p.add_argument("--pilot-delay", type=float, metavar="S", help="default 1 s (parameter pilot_delay_s)")
    p.add_argument("--governor", choices=["on", "off"], default="off", help="rotor governor after the delay")
    p.add_argument("--rate-limit-scale", type=float, default=1.0, metavar="F", help="scale on all rate limits")
    p.add_argument("--nodes", type=int, default=21, metavar="N",
                   help="mesh nodes = intervals + 1 (default 21)")
    p.add_argument("--transcription", choices=["radau", "paper"], default="radau")
    _add_model_options(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", metavar="DIR", help="also write DIR/<problem>.json and a figure")
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("study", help="the parameter studies of STUDIES.md (and a sensitivity), in parallel")
    p.add_argument("name", help="a study name (governor, weight, liftoff_speed, failure_height, climb_angle, "
                                "acceleration, pilot_delay, uncertainty, rate_limits, mesh, sensitivity) or all")
    p.add_argument("--jobs", type=int, metavar="N", help="local worker processes (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask distributed scheduler instead")
    p.add_argument("--governor", choices=["on", "off"], help="rotor governor after the delay in every case "
                                                             "(default: as each study says: off but in 'governor')")
    p.add_argument("--out", default="out/studies", metavar="DIR")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("tdp", help="takeoff decision point: CTO and RTO runway against the failure point")
    p.add_argument("--runway-available", type=float, metavar="FT", help="say whether the takeoff is allowed")
    p.add_argument("--governor", choices=["on", "off"], default="off", help="rotor governor after the delay")
    p.add_argument("--check", action="store_true", help="re-fly every solution with CVODES (slower)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1), metavar="N",
                   help="1: one process; 2 (default on 2 or more cores): the RTO chain in a second process")
    _add_model_options(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", metavar="DIR", help="also write DIR/tdp.json and DIR/tdp.png")
    p.set_defaults(func=cmd_tdp)

    p = sub.add_parser("charts", help="flight-manual charts: field length and TDP vs weight and ambient, "
                                      "maximum weight for a runway")
    p.add_argument("--weights", type=float, nargs="+", metavar="LB", help="default 13000 14000 15000")
    p.add_argument("--ambient", action="append", metavar="ALT:TEMP",
                   help="pressure altitude ft : temperature C or isa (repeatable; default 0:isa 4000:isa 0:35)")
    p.add_argument("--runways", type=float, nargs="+", metavar="FT", help="runways available (default 750 850 950)")
    p.add_argument("--jobs", type=int, metavar="N", help="local worker processes (default: the cores)")
    p.add_argument("--out", default="out/charts", metavar="DIR")
    p.set_defaults(func=cmd_charts)

    p = sub.add_parser("fit-figures", help="plot every aerodynamic fit over its table points")
    p.add_argument("--out", default="docs/figures", metavar="DIR")
    p.set_defaults(func=cmd_fit_figures)

    p = sub.add_parser("demo", help="the whole scenario: simulator, advisor and recorder nodes over ROS 2, an "
                                    "engine failure, the advisory timeline and the bag")
    p.add_argument("--failure-height", type=_failure_height, default=10.0, metavar="FT|none",
                   help="engine failure when the climb reaches this height (default 10 ft; none: no failure)")
    p.add_argument("--failure-distance", type=float, metavar="FT",
                   help="instead: engine failure at this distance from brake release (the ground roll too)")
    p.add_argument("--runway-available", type=float, default=1000.0, metavar="FT")
    p.add_argument("--real-time-factor", type=float, default=1.0, metavar="F",
                   help="simulated seconds per wall-clock second (default 1: real time)")
    p.add_argument("--bag-folder", default="bags", metavar="DIR", help="bags/<name>/ is written here")
    _add_model_options(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", default="out/demo", metavar="DIR",
                   help="node logs, demo.json and demo.png (default out/demo)")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("recover-bag", help="make a bag whose recorder was killed complete again (every finished "
                                           "chunk kept; the original kept as <file>.truncated)")
    p.add_argument("bag", metavar="BAG", help="the bag folder")
    p.set_defaults(func=cmd_recover_bag)

    p = sub.add_parser("analyze", help="analyse a recorded run (rosbag2 MCAP): decision, runway, tracking, "
                                       "constraints, latency")
    p.add_argument("bag", metavar="BAG", help="the bag folder or its .mcap file")
    _add_model_options(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", metavar="DIR", help="also write DIR/analysis.json and DIR/analysis.png")
    p.set_defaults(func=cmd_analyze)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (BadInput, ParameterError) as error:
        print(f"tiltrotor {args.command}: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
