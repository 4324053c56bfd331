"""Wall time of the default `tiltrotor charts --jobs 2`, from nothing (a fresh output folder): decision
analyses, maximum-weight evaluations, and whether the tables are the ones in docs/charts.md.  Then the
wind correction end to end (moved here from the tests for time): one weight, one runway, a reported 10 kn
headwind factored to 5 kn; a headwind shortens the field length and raises the maximum weight.

Run: .venv/bin/python bench/charts_speed.py   (about 10 min; part of `make bench`)
Target (issue 15): the default charts under 5 minutes with 2 jobs on this 2-core machine.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 300.0
DOCS = Path(__file__).resolve().parents[1] / "docs" / "charts.md"


def _base_tables(markdown: str) -> list[str]:
    """The table rows of the base (calm) chart: everything before any wind correction."""
    return [line for line in markdown.split("## Wind correction")[0].splitlines() if line.startswith("|")]


def check_maximum_weight(limit: dict) -> list[str]:
    """What is wrong with a solved maximum weight (nothing: []): it fits the runway and 25 lb more does not (to
    the tolerance of the search), and it is one of the weights that fit, never a root estimate beyond the
    runway.  (Moved here from test/test_charts.py with the real searches, for time.)"""
    runway, problems = limit["runway_ft"], []
    evaluations = {float(w): v for w, v in limit["evaluations"].items()}
    fitting = [w for w, v in evaluations.items() if v is not None and v <= runway]
    failing = [w for w, v in evaluations.items() if v is None or v > runway]
    if not (max(fitting) <= limit["maximum_weight_lb"] + 25.0 and min(failing) >= limit["maximum_weight_lb"] - 25.0):
        problems.append("the weights evaluated that fit and that do not overlap the answer")
    if round(limit["maximum_weight_lb"]) not in fitting or round(limit["first_weight_not_fitting_lb"]) not in failing:
        problems.append("the answer is not a weight evaluated to fit, or the next one not to")
    if not 0.0 < limit["first_weight_not_fitting_lb"] - limit["maximum_weight_lb"] <= 2 * 25.0:
        problems.append("the bracket is wider than twice the 25 lb tolerance")
    return [f"{limit['ambient']}, {runway:,.0f} ft: {problem}" for problem in problems]


def main() -> dict:
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "charts", "--jobs", "2", "--out", out],
                              capture_output=True, text=True)
        wall = time.perf_counter() - started
        data = json.loads(Path(out, "charts.json").read_text()) if done.returncode == 0 else {}
        tables = _base_tables(Path(out, "charts.md").read_text()) if done.returncode == 0 else []
    evaluations = sum(len(m.get("evaluations", {})) for m in data.get("maximum_weight", []))
    wrong = [problem for m in data.get("maximum_weight", []) if m["status"] == "solved"
             for problem in check_maximum_weight(m)]
    figures = {"wall_s": wall, "exit_code": done.returncode, "analyses": len(data.get("points", [])),
               "maximum_weight_evaluations": evaluations, "target_s": TARGET_S, "ratio_to_target": wall / TARGET_S,
               "meets_target": done.returncode == 0 and wall < TARGET_S,
               "tables_as_in_docs": tables == _base_tables(DOCS.read_text()),
               "solved_maximum_weights": sum(m["status"] == "solved" for m in data.get("maximum_weight", [])),
               "maximum_weight_problems": wrong}
    print(f"charts --jobs 2 (defaults): {wall:.1f} s wall ({wall / 60:.1f} min), exit {done.returncode}, "
          f"{figures['analyses']} chart points, {evaluations} weights known to the maximum-weight searches; "
          f"{figures['ratio_to_target']:.2f} of the {TARGET_S:.0f} s target: "
          f"{'met' if figures['meets_target'] else 'not met'}; tables as in docs/charts.md: "
          f"{figures['tables_as_in_docs']}; {figures['solved_maximum_weights']} maximum weights solved, "
          f"{'each consistent' if not wrong else 'NOT consistent: ' + '; '.join(wrong)}", flush=True)
    figures["wind_correction"] = wind_correction()
    return figures


def wind_correction() -> dict:
    """`charts --weights 14000 --ambient 0:isa --runways 800 --winds 10 --wind-factoring`: the factored
    wind used, and the field length and maximum weight of the calm chart against the headwind's."""
    with tempfile.TemporaryDirectory() as out:
        done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "charts", "--weights", "14000",
                               "--ambient", "0:isa", "--runways", "800", "--winds", "10", "--wind-factoring",
                               "--jobs", "2", "--out", out], capture_output=True, text=True)
        if done.returncode != 0:
            print(f"charts with the wind correction: exit {done.returncode}: {done.stderr[-500:]}", flush=True)
            return {"exit_code": done.returncode, "as_expected": False}
        data = json.loads(Path(out, "charts.json").read_text())
        text = Path(out, "charts.md").read_text()
    wind = data["wind_correction"]
    by_wind = {p["wind_kn"]: p for p in wind["points"]}
    limits = {m["wind_kn"]: m["maximum_weight_lb"] for m in wind["maximum_weight"]}
    checks = {"factored_to_5_kn": wind["winds_used_kn"] == [0.0, 5.0] and wind["factoring"]
              and by_wind[5.0]["reported_wind_kn"] == 10.0,
              "base_chart_is_calm": data["points"] == [by_wind[0.0]],
              "headwind_shortens_the_field_length": by_wind[5.0]["field_length_required_ft"]
              < by_wind[0.0]["field_length_required_ft"],
              "headwind_raises_the_maximum_weight": limits[5.0] > limits[0.0],
              "each_maximum_weight_consistent": not any(check_maximum_weight(m) for m in wind["maximum_weight"]
                                                        if m["status"] == "solved"),
              "table_says_so": "| calm | +10 kn (+5 used) |" in text and "25.105(d)(1)" in text}
    figures = {"exit_code": 0, "field_length_required_ft": {str(k): v["field_length_required_ft"]
                                                            for k, v in by_wind.items()},
               "maximum_weight_lb": {str(k): v for k, v in limits.items()}, "checks": checks,
               "as_expected": all(checks.values())}
    print(f"charts with a reported 10 kn headwind (5 kn used): field length {figures['field_length_required_ft']} "
          f"ft, maximum weight {figures['maximum_weight_lb']} lb; "
          f"{'as expected' if figures['as_expected'] else 'NOT as expected: ' + str(checks)}", flush=True)
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
