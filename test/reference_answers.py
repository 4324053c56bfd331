"""Reference answers with provenance: the golden values that test_reference_answers.py checks.

Each group of answers is computed here by the package's public functions, compared with
test/reference_answers.json within the group's tolerance, and the tolerance says why it is that
size.  The file is regenerated only by this command, for a change of the model that is meant
(the commit then says so):

    .venv/bin/python test/reference_answers.py [GROUP ...]            # compute, print every difference
    .venv/bin/python test/reference_answers.py --update [GROUP ...]   # and write the new values

(`make reference-answers` runs the first; groups: equations_of_motion, trim, power_curve, procedure,
optimal, decision, demo.)  Nothing here is fitted to anything: these are this code's own answers at one
commit, so that a change that moves any of them is seen.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

PATH = Path(__file__).with_name("reference_answers.json")

# --- tolerances, and why ---------------------------------------------------------------------------------------
TOLERANCES = {
    "equations_of_motion": (1e-10, 1e-10, "closed-form expressions evaluated once in double precision: compiled "
                                          "and interpreted evaluations of the same graph agree to about 1e-14"),
    "trim": (1e-8, 1e-8, "Newton with the exact Jacobian to |residual| < 1e-13 of the normalised equations "
                         "(trim.RESIDUAL_TOLERANCE accepts 1e-10): the unknowns to about 1e-10"),
    "power_curve": (1e-8, 1e-8, "level-flight trims, as for trim"),
    "procedure": (1e-8, 1e-7, "kinematics in closed form; the pilot delay by IDAS at rtol = atol = 1e-10"),
    "optimal": (0.0, 0.01, "IPOPT to tol 1e-9 of the scaled NLP (runway / R, R = 12.5 ft): the runway to about "
                           "1e-6 ft on the 21-node Radau mesh; 0.01 ft leaves room for the order of floating-point "
                           "operations, while another local optimum moves it by a foot or more"),
    "decision": (0.0, 0.01, "each point as for optimal (warm re-solves to IPOPT tol 1e-7: the runway to about "
                            "2e-5 ft); the TDP is an analysed point, so its distance is exact to the kinematics"),
    "demo": (0.0, 0.01, "the closed loop over DDS in lockstep (simulated time, --lockstep): each what-if and the "
                        "re-plan is used at its fixed simulated latency, so the flight is what is computed, not "
                        "when; the re-plan and what-ifs to IPOPT tol 1e-7, the flown runway the RK4 simulation at "
                        "50 Hz: the same to the last digits idle and beside two CPU-bound processes (issue 23)"),
}

# the states (w, u, theta, q, Omega, h, x) and controls (T per rotor lb, s in, i_n rad) where the equations
# of motion are pinned: each reaches another part of the model
DERIVATIVE_POINTS = {
    "brake_release": ([0.0, 0.0, 0.0, 0.0, 61.68, 0.0, 0.0], [7000.0, 0.0, 70.0], 2100.0),
    "hover_at_rest": ([0.0, 0.0, 0.0, 0.0, 61.68, 0.0, 0.0], [7300.0, 0.0, 90.0], 2100.0),
    "ground_roll_30kn_slip_stream": ([0.5, 50.0, 0.02, 0.0, 61.68, 0.0, 150.0], [7200.0, 0.3, 70.0], 2000.0),
    "climb_out": ([2.0, 60.0, 0.05, 0.01, 61.0, 10.0, 400.0], [7000.0, 0.5, 70.0], 1500.0),
    "flare_slip_stream": ([8.0, 30.0, -0.1, -0.05, 50.0, 5.0, 700.0], [5000.0, -2.0, 95.0], 1250.0),
    "vortex_ring_descent": ([70.0, 10.0, 0.05, 0.02, 58.0, 40.0, 600.0], [7000.0, 1.0, 88.0], 1250.0),
    "airplane_mode": ([1.0, 200.0, 0.02, 0.0, 55.0, 100.0, 0.0], [2000.0, 1.0, 10.0], 1250.0),
    "pitching_fast_nose_down": ([-5.0, 80.0, 0.3, -0.4, 64.0, 20.0, 900.0], [6500.0, 4.0, 60.0], 1250.0),
}
TRIM_POINTS = {  # speed kn, flight-path angle deg, nacelle deg, acceleration g, weight lb
    "hover_13000lb": (0.0, 0.0, 90.0, 0.0, 13000.0),
    "hover_14000lb": (0.0, 0.0, 90.0, 0.0, 14000.0),
    "20kn_level_nacelle_90": (20.0, 0.0, 90.0, 0.0, 14000.0),
    "liftoff_40kn_climb_8deg_0.2g": (40.0, 8.0, 70.0, 0.2, 14000.0),
    "failure_44kn_climb_8deg_0.2g": (43.9, 8.0, 70.0, 0.2, 14000.0),
    "60kn_level_nacelle_75": (60.0, 0.0, 75.0, 0.0, 14000.0),
    "60kn_level_nacelle_90": (60.0, 0.0, 90.0, 0.0, 14000.0),
    "80kn_descent_3deg_nacelle_60_decelerating": (80.0, -3.0, 60.0, -0.1, 14000.0),
    "100kn_level_nacelle_60_15000lb": (100.0, 0.0, 60.0, 0.0, 15000.0),
    "120kn_level_airplane": (120.0, 0.0, 0.0, 0.0, 14000.0),
}
POWER_CURVE = {"nacelles_deg": (90.0, 60.0), "speeds_kn": (0.0, 30.0, 60.0, 90.0, 120.0), "weight_lb": 13000.0}
OPTIMAL_CASES = {  # STUDIES.md's four cases with the paper's numbers, and the nominal on the paper's own scheme
    "nominal": ({}, "off", "radau"), "governor_on": ({}, "on", "radau"),
    "13000lb": ({"weight_lb": 13000.0}, "off", "radau"), "15000lb": ({"weight_lb": 15000.0}, "off", "radau"),
    "nominal_paper_transcription": ({}, "off", "paper"),
}


def equations_of_motion() -> dict:
    from tiltrotor_advisor.model.dynamics import OUTPUT_NAMES, model
    from tiltrotor_advisor.model.states import CONTROL_NAMES, STATE_NAMES
    from tiltrotor_advisor.model.parameters import Parameters
    xv15, params = model(), Parameters()
    answers = {}
    for name, (state, control, power_hp) in DERIVATIVE_POINTS.items():
        control = [control[0], control[1], math.radians(control[2])]
        derivative = xv15.evaluate(state, control, power_hp, params)
        outputs = xv15.evaluate_outputs(state, control, params)
        values = {f"d_{state_name}_dt": float(v) for state_name, v in zip(STATE_NAMES, derivative)}
        values.update({output: outputs[output] for output in OUTPUT_NAMES})
        answers[name] = values
    assert CONTROL_NAMES == ("thrust", "stick", "nacelle")
    return answers


def trim() -> dict:
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.power_breakdown import power_breakdown
    from tiltrotor_advisor.model.trim import trim as solve_trim
    answers = {}
    for name, (speed, gamma, nacelle, accel, weight) in TRIM_POINTS.items():
        params = Parameters(weight_lb=weight)
        result = solve_trim(speed, gamma, nacelle, accel, params)
        parts = power_breakdown(result.state, result.control, params)
        answers[name] = {"status": result.status, "pitch_deg": result.pitch_deg, "thrust_lb": result.thrust_lb,
                         "stick_in": result.stick_in, "power_required_hp": result.power_required_hp,
                         "thrust_coefficient": result.thrust_coefficient,
                         "induced_velocity_ft_s": result.induced_velocity_ft_s, "download_lb": result.download_lb,
                         **{f"{part}_power_hp": value for part, value in parts["rotor_power_hp"].items()},
                         **{f"{surface}_{force}_lb": value for surface, forces in parts["surfaces_lb"].items()
                            for force, value in forces.items()},
                         "wing_angle_of_attack_deg": parts["wing_angle_of_attack_deg"],
                         "cyclic_deg": parts["cyclic_deg"]}
    return answers


def power_curve() -> dict:
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.power_curve import power_curve as curve
    result = curve(POWER_CURVE["nacelles_deg"], POWER_CURVE["speeds_kn"],
                   Parameters(weight_lb=POWER_CURVE["weight_lb"]))
    answers = {}
    for entry in result["curves"]:
        for point in entry["points"]:
            answers[f"nacelle_{entry['nacelle_deg']:g}_{point['speed_kn']:g}kn"] = {
                "status": point["status"], "power_required_hp": point["power_required_hp"],
                "pitch_deg": point["pitch_deg"], "thrust_lb": point["thrust_lb"], "stick_in": point["stick_in"]}
        answers[f"nacelle_{entry['nacelle_deg']:g}_minimum"] = dict(entry["minimum_power"])
    return answers


def procedure() -> dict:
    from tiltrotor_advisor.model.states import STATE_NAMES
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure, failure_point
    from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
    answers = {}
    for height in (0.0, 10.0, 35.0):
        distance, speed, time_s, ground_run = failure_point(TakeoffProcedure(failure_height_ft=height))
        answers[f"failure_point_{height:g}ft"] = {"distance_ft": distance, "speed_ft_s": speed, "time_s": time_s,
                                                  "ground_run_ft": ground_run}
    for label, params in (("nominal", Parameters()), ("15000lb", Parameters(weight_lb=15000.0))):
        initial = initial_condition(TakeoffProcedure(), params)
        answers[f"after_pilot_delay_{label}"] = {
            **dict(zip(STATE_NAMES, initial.state)), "thrust_lb": initial.control[0], "stick_in": initial.control[1],
            "nacelle_rad": initial.control[2], "power_before_failure_hp": initial.failure.power_before_failure_hp}
    return answers


def optimal(labels=tuple(OPTIMAL_CASES)) -> dict:
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.optimal.case import solve_case
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
    answers = {}
    for label in labels:
        values, governor, transcription = OPTIMAL_CASES[label]
        for problem in ("cto", "rto"):
            result = solve_case(problem, TakeoffProcedure(), Parameters().with_values(**values), governor=governor,
                                transcription=transcription, check=False)
            rotor_speed = result.trajectory["rotor_speed_rad_s"]
            answers[f"{label}_{problem}"] = {
                "status": result.status, "runway_ft": result.runway_ft, "final_time_s": result.final_time_s,
                "lowest_rotor_speed_rad_s": float(rotor_speed.min()),
                "highest_rotor_speed_rad_s": float(rotor_speed.max()),
                "final_height_ft": result.terminal["height_ft"],
                "final_pitch_deg": result.terminal["pitch_deg"],
                "final_nacelle_deg": result.terminal["nacelle_deg"]}
    return answers


def decision() -> dict:
    from tiltrotor_advisor.optimal.decision import takeoff_decision
    from tiltrotor_advisor.model.parameters import Parameters
    result = takeoff_decision(Parameters(), runway_available_ft=1000.0, jobs=1)
    answers = {"nominal": {"tdp_distance_ft": result["tdp"]["distance_ft"], "tdp_height_ft": result["tdp"]["height_ft"],
                           "tdp_speed_kn": result["tdp"]["speed_kn"], "tdp_phase": result["tdp"]["phase"],
                           "field_length_required_ft": result["field_length_required_ft"],
                           "balanced_field_length_ft": result["balanced_field_length_ft"],
                           "allowed": result["allowed"], "margin_ft": result["margin_ft"]}}
    for entry in result["curve"]:
        answers[f"{entry['phase']}_{entry['failure_distance_ft']:.1f}ft"] = {
            "phase": entry["phase"], "failure_distance_ft": entry["failure_distance_ft"],
            "height_ft": entry["height_ft"], "speed_kn": entry["speed_kn"], "cto_status": entry["cto_status"],
            "cto_runway_ft": entry["cto_runway_ft"], "rto_status": entry["rto_status"],
            "rto_runway_ft": entry["rto_runway_ft"]}
    return answers


def decision_from_the_reference_curve(runway_available_ft: float = 1000.0) -> dict:
    """The decision rule (optimal/decision_rule.py) applied to the stored curve: the stored decision again."""
    from tiltrotor_advisor.optimal.decision_rule import decide
    stored_answers = stored()["groups"]["decision"]["answers"]
    curve = [{"phase": e["phase"], "failure_distance_ft": e["failure_distance_ft"], "height_ft": e["height_ft"],
              "speed_kn": e["speed_kn"], "cto_runway_ft": e["cto_runway_ft"], "rto_runway_ft": e["rto_runway_ft"],
              "cto_status": e["cto_status"], "rto_status": e["rto_status"]}
             for key, e in stored_answers.items() if key != "nominal"]
    curve.sort(key=lambda e: e["failure_distance_ft"])
    result = decide(curve, runway_available_ft)
    return {"nominal": {"tdp_distance_ft": result["tdp"]["distance_ft"], "tdp_height_ft": result["tdp"]["height_ft"],
                        "tdp_speed_kn": result["tdp"]["speed_kn"], "tdp_phase": result["tdp"]["phase"],
                        "field_length_required_ft": result["field_length_required_ft"],
                        "balanced_field_length_ft": result["balanced_field_length_ft"],
                        "allowed": result["allowed"], "margin_ft": result["margin_ft"]}}


def demo_answers(result: dict) -> dict:
    """What a `tiltrotor demo --json` run is pinned by (the demo test checks its own run against these)."""
    decision, runway = result["decision"], result["runway"]
    past = decision["past_tdp"]  # None: never past the TDP (a failure before it, rejected)
    return {"action": decision["detected"]["action"], "active_source": decision["active_reference"]["source"],
            "past_tdp_at_state_time_s": past["state_time_s"] if past else None,
            "tdp_distance_ft": past["tdp_distance_ft"] if past else None, "kind": runway["kind"],
            "planned_ft": runway["planned_ft"], "used_ft": runway["used_ft"]}


def demo_command(bag_folder: Path, out: Path, *options: str) -> list[str]:
    return [sys.executable, "-m", "tiltrotor_advisor.cli", "demo", "--bag-folder", str(bag_folder), "--out",
            str(out), "--lockstep", "--real-time-factor", "10", "--json", *options]


DEMO_RUNS = {"failure_at_10ft": (), "failure_on_the_ground_roll_at_150ft": ("--failure-distance", "150"),
             # the aircraft differs from what the advisor was told (test_off_nominal_demo.py)
             "heavier_15000lb_failure_at_10ft": ("--actual", "weight_lb=15000"),
             "slower_0.15g_failure_on_the_ground_at_320ft": ("--actual", "acceleration_g=0.15",
                                                              "--failure-distance", "320")}


def demo() -> dict:
    from tiltrotor_advisor.launch import ros_environment
    answers = {}
    with tempfile.TemporaryDirectory() as folder:
        for label, options in DEMO_RUNS.items():
            done = subprocess.run(demo_command(Path(folder) / "bags", Path(folder) / label, *options),
                                  capture_output=True, text=True, timeout=600, env=ros_environment())
            if done.returncode != 0:
                raise RuntimeError(f"tiltrotor demo {' '.join(options)} failed:\n{done.stderr[-3000:]}")
            answers[label] = demo_answers(json.loads(done.stdout))
    return answers


GROUPS = {"equations_of_motion": equations_of_motion, "trim": trim, "power_curve": power_curve,
          "procedure": procedure, "optimal": optimal, "decision": decision, "demo": demo}


# --- comparison ------------------------------------------------------------------------------------------------
def stored() -> dict:
    return json.loads(PATH.read_text())


def differences(group: str, expected: dict, actual: dict) -> list[str]:
    """One line per value outside the group's tolerance (or missing, or of another kind); empty: all agree."""
    relative, absolute, _ = TOLERANCES[group]
    problems = []
    for key in sorted(set(expected) | set(actual)):
        if key not in actual or key not in expected:
            problems.append(f"{group}/{key}: {'missing now' if key not in actual else 'new'}")
            continue
        for name in sorted(set(expected[key]) | set(actual[key])):
            old, new = expected[key].get(name, "<absent>"), actual[key].get(name, "<absent>")
            if isinstance(old, (int, float)) and not isinstance(old, bool) and \
                    isinstance(new, (int, float)) and not isinstance(new, bool):
                if not math.isclose(new, old, rel_tol=relative, abs_tol=absolute):
                    problems.append(f"{group}/{key}/{name}: {old!r} -> {new!r} (difference {new - old:+.3g}, "
                                    f"tolerance {absolute:g} + {relative:g} relative)")
            elif old != new:
                problems.append(f"{group}/{key}/{name}: {old!r} -> {new!r}")
    return problems


def largest_difference(group: str, expected: dict, actual: dict) -> float:
    """The largest absolute difference over the group's numbers (for reports)."""
    worst = 0.0
    for key in set(expected) & set(actual):
        for name in set(expected[key]) & set(actual[key]):
            old, new = expected[key][name], actual[key][name]
            if isinstance(old, float) and isinstance(new, float):
                worst = max(worst, abs(new - old))
    return worst


def _plain(values):
    """JSON-ready: numpy scalars to floats, NaN kept out (a reference answer is never NaN)."""
    if isinstance(values, dict):
        return {k: _plain(v) for k, v in values.items()}
    if isinstance(values, (np.floating, np.integer)):
        values = values.item()
    if isinstance(values, float) and not math.isfinite(values):
        raise ValueError(f"a reference answer must be finite, got {values}")
    return values


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("groups", nargs="*", metavar="GROUP", help=", ".join(GROUPS) + " (default: all)")
    parser.add_argument("--update", action="store_true", help="write the new values into the file")
    parser.add_argument("--reason", default="", help="with --update: the meant change of the model, recorded in "
                        "the provenance (the commit message says it too)")
    args = parser.parse_args(argv)
    unknown = [g for g in args.groups if g not in GROUPS]
    if unknown:
        parser.error(f"unknown group {', '.join(unknown)}: choose from {', '.join(GROUPS)}")
    data = stored() if PATH.exists() else {"groups": {}}
    changed = 0
    for group in args.groups or GROUPS:
        actual = _plain(GROUPS[group]())
        expected = data["groups"].get(group, {}).get("answers", {})
        problems = differences(group, expected, actual)
        changed += len(problems)
        print(f"{group}: {len(actual)} answers, " + (f"{len(problems)} differ:" if problems else
                                                       f"all within tolerance (largest difference "
                                                       f"{largest_difference(group, expected, actual):.3g})"))
        for line in problems:
            print("  " + line)
        relative, absolute, why = TOLERANCES[group]
        data["groups"][group] = {"tolerance": {"relative": relative, "absolute": absolute, "why": why},
                                 "answers": actual}
    if args.update:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=PATH.parent).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, cwd=PATH.parent).stdout.strip()
        data["provenance"] = {"command": "test/reference_answers.py --update", "commit": commit,
                              "date": datetime.date.today().isoformat(),
                              "note": "this code's own answers at that commit" + (
                                  " with the working tree's changes of the commit that follows it" if dirty else "")
                              + "; see the module docstring"}
        if args.reason:
            data["provenance"]["reason"] = args.reason
        PATH.write_text(json.dumps(data, indent=1, sort_keys=False) + "\n")
        print(f"wrote {PATH}")
    return 1 if changed and not args.update else 0


if __name__ == "__main__":
    sys.exit(main())
