"""Issue 24 item 6: the tables of docs/ that come from measured JSON, written by a command so they cannot go stale.

Run: .venv/bin/python bench/doc_tables.py [--check]        (`make docs`)

A document holds a generated block between the two lines

    <!-- generated: NAME (bench/doc_tables.py) -->
    <!-- end generated: NAME -->

and this script rewrites what is between them from the JSON files that block names (BLOCKS): the paper
comparison of both models (bench/paper_comparison*.json, written by bench/paper_comparison.py) and the envelope
sweep (bench/envelope_verification.json, bench/envelope_verification.py).  Nothing outside a block is touched.
``--check`` writes nothing and exits 1 naming every block that differs from its JSON (test/test_doc_tables.py),
so a regenerated JSON with an old table, or a table edited by hand, fails the tests.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections import Counter
from pathlib import Path

from tiltrotor_advisor.takeoff.rules import SCREEN_HEIGHT_FT

ROOT = Path(__file__).resolve().parents[1]
WITHIN_PERCENT = 10.0  # "within 10 % of the paper" (the brief)
PROBLEMS = ("cto", "rto")
ENVELOPE_STATUSES = ("optimal", "unverified", "infeasible", "failed", "no trim")
DEFAULT_MESH_NODES = 21


def load(name: str):
    """A JSON file of the repository (a path from its root)."""
    return json.loads((ROOT / name).read_text())


def _runway(entry: dict) -> str:
    """A runway and its difference from the paper; * when it is the refined mesh's (optimal/case.py)."""
    if entry["runway_ft"] is None:
        return entry["status"]
    refined = " *" if entry.get("mesh_nodes", DEFAULT_MESH_NODES) != DEFAULT_MESH_NODES else ""
    return f"{entry['runway_ft']:,.0f} ({entry['difference_percent']:+.1f} %){refined}"


def _within(rows: list) -> tuple:
    """(how many answers are within WITHIN_PERCENT of the paper, how many there are)."""
    entries = [row[problem] for row in rows for problem in PROBLEMS]
    near = sum(entry["runway_ft"] is not None and abs(entry["difference_percent"]) <= WITHIN_PERCENT
               for entry in entries)
    return near, len(entries)


def _verified(rows: list) -> tuple:
    entries = [row[problem] for row in rows for problem in PROBLEMS]
    verified = sum(entry["status"] == "optimal" and (entry.get("verification") or {}).get("verified", False)
                   for entry in entries)
    return verified, len(entries)


def paper_comparison(validated: list, paper_model: list) -> list:
    """The two models side by side, one row per case and transcription, and how many are within 10 %."""
    paper_rows = {(row["case"], row["transcription"]): row for row in paper_model}
    lines = ["| case | transcription | CTO validated | CTO paper's model | paper | RTO validated | "
             "RTO paper's model | paper |", "|---|---|---|---|---|---|---|---|"]
    for row in validated:
        other = paper_rows[(row["case"], row["transcription"])]
        cells = []
        for problem in PROBLEMS:
            cells += [_runway(row[problem]), _runway(other[problem]), f"{row[problem]['paper_ft']:,}"]
        lines.append(f"| {row['case']} | {row['transcription']} | " + " | ".join(cells) + " |")
    lines.append("")
    for label, rows in (("the validated model", validated), ("the paper's model", paper_model)):
        near, total = _within(rows)
        verified, _ = _verified(rows)
        lines.append(f"- Within {WITHIN_PERCENT:.0f} % of the paper, {label}: **{near} of {total}**; "
                     f"`optimal` and verified: {verified} of {total}.")
    return lines


def sensitivity(rows: list, label: str) -> list:
    """One model with one parameter changed: CTO and RTO per case and transcription."""
    lines = [f"{label}:", "", "| case | transcription | CTO | paper | RTO | paper |", "|---|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row['case']} | {row['transcription']} | {_runway(row['cto'])} | "
                     f"{row['cto']['paper_ft']:,} | {_runway(row['rto'])} | {row['rto']['paper_ft']:,} |")
    near, total = _within(rows)
    verified, _ = _verified(rows)
    return lines + ["", f"- Within {WITHIN_PERCENT:.0f} % of the paper: **{near} of {total}**; `optimal` and "
                        f"verified: {verified} of {total}."]


def _grid(rows: list, key: str) -> str:
    values = sorted({row[key] for row in rows}, key=str)
    return ", ".join(f"{value:g}" if isinstance(value, float) else str(value) for value in values)


def envelope_table(summary: dict) -> list:
    """The sweep's counts per problem (also printed by bench/envelope_verification.py)."""
    lines = ["| problem | verified | unverified | infeasible | failed | no trim | worst error among verified (ft) |",
             "|---|---|---|---|---|---|---|"]
    for problem in PROBLEMS:
        figures = summary["problems"][problem]
        counts = Counter(figures["counts"])
        worst = figures["worst_verified_error_ft"]
        lines.append(f"| {problem.upper()} | " + " | ".join(str(counts[status]) for status in ENVELOPE_STATUSES)
                     + f" | {'-' if worst is None else f'{worst:.3g}'} |")
    return lines


def envelope(sweep: dict) -> list:
    """The envelope sweep: its grid, the counts, where the infeasible cases are and whether the target is met."""
    rows, summary = sweep["rows"], sweep["summary"]
    lines = [f"{summary['cases']} cases ({summary['wall_time_s'] / 60:.1f} min): weights {_grid(rows, 'weight_lb')} "
             f"lb; governor {_grid(rows, 'governor')}; lift-off speeds {_grid(rows, 'liftoff_speed_kn')} kn; "
             f"failure heights {_grid(rows, 'failure_height_ft')} ft; winds {_grid(rows, 'wind_kn')} kn.", ""]
    lines += envelope_table(summary)
    lines.append("")
    for problem in PROBLEMS:
        refined = sum(row[problem].get("mesh_nodes", DEFAULT_MESH_NODES) != DEFAULT_MESH_NODES
                      for row in rows if row[problem]["status"] == "optimal")
        by_weight = Counter(row["weight_lb"] for row in rows if row[problem]["status"] == "infeasible")
        where = ", ".join(f"{count} at {weight:,.0f} lb" for weight, count in sorted(by_weight.items())) or "none"
        lines.append(f"- {problem.upper()}: verified on the refined mesh (optimal/case.py) {refined}; "
                     f"infeasible {where}.")
    met = "**met**" if summary["target_met"] else "**NOT met**"
    lines.append(f"- The target (every case verified or infeasible, none `optimal` with a re-simulation error over "
                 f"2 ft): {met}.")
    return lines


def _decision(reference: dict) -> tuple:
    """(the nominal decision, its curve's points) from test/reference_answers.json."""
    answers = reference["groups"]["decision"]["answers"]
    return answers["nominal"], [point for name, point in answers.items() if name != "nominal"]


def _tdp_sentence(nominal: dict) -> str:
    where = "on the ground roll" if nominal["tdp_phase"] == "ground" else f"at {nominal['tdp_height_ft']:.1f} ft"
    allowed = (f"allowed with a {nominal['margin_ft']:,.0f} ft margin" if nominal["allowed"]
               else f"not allowed ({-nominal['margin_ft']:,.0f} ft short)")
    return (f"TDP {where} at {nominal['tdp_speed_kn']:.0f} kn, {nominal['tdp_distance_ft']:,.0f} ft from brake "
            f"release; field length required {nominal['field_length_required_ft']:,.0f} ft; balanced field length "
            f"{nominal['balanced_field_length_ft']:,.0f} ft; with 1,000 ft available, {allowed}")


REFERENCE_SOURCE = ("test/reference_answers.json's `decision` (`tiltrotor tdp --runway-available 1000`; "
                    "test/test_reference_answers.py computes it again and compares to its tolerance)")


def decision_summary(reference: dict) -> list:
    """The nominal decision and its curve, point by point summarised: which solves failed, how each runway runs."""
    nominal, points = _decision(reference)
    ground = [p for p in points if p["phase"] == "ground"]
    climb = [p for p in points if p["phase"] == "climb" and p["height_ft"] <= SCREEN_HEIGHT_FT + 1e-6]

    def not_solved(problem: str) -> str:
        speeds = [f"{p['speed_kn']:.0f}" for p in points if p[f"{problem}_status"] != "optimal"]
        return ", ".join(speeds) + " kn" if speeds else "none"

    cto = [p["cto_runway_ft"] for p in climb if p["cto_runway_ft"] is not None]
    shortest = min(climb, key=lambda p: p["cto_runway_ft"] if p["cto_runway_ft"] is not None else math.inf)
    return [
        f"- {len(points)} failure points, {len(ground)} on the ground roll ({ground[0]['speed_kn']:.0f}-"
        f"{ground[-1]['speed_kn']:.0f} kn) and the rest along the climb to {points[-1]['height_ft']:.1f} ft; "
        f"not `optimal` (so not possible): the CTO at {not_solved('cto')}; the RTO at {not_solved('rto')}.",
        f"- On the ground the RTO (delay, then braking) grows from {ground[0]['rto_runway_ft']:,.0f} ft at "
        f"{ground[0]['speed_kn']:.0f} kn to {ground[-1]['rto_runway_ft']:,.0f} ft at {ground[-1]['speed_kn']:.0f} kn.",
        f"- From lift-off to the {SCREEN_HEIGHT_FT:.0f} ft screen height the CTO needs {min(cto):,.0f}-"
        f"{max(cto):,.0f} ft (shortest after a failure at {shortest['height_ft']:.1f} ft), the RTO from "
        f"{climb[0]['rto_runway_ft']:,.0f} ft at lift-off to {climb[-1]['rto_runway_ft']:,.0f} ft at "
        f"{climb[-1]['height_ft']:.0f} ft.",
        f"- {_tdp_sentence(nominal)}.",
        f"- From {REFERENCE_SOURCE}.",
    ]


def decision_line(reference: dict) -> list:
    nominal, _ = _decision(reference)
    return [f"Nominal, from {REFERENCE_SOURCE}: {_tdp_sentence(nominal)}."]


def solver_speed(results: dict) -> list:
    """bench/solver_speed.py's figures in bench/results.json: cold and warm solves, and the paper's method."""
    figures, when = results["solver_speed"], results.get("measured", {}).get("solver_speed", {})
    lines = [f"Measured {when.get('date', 'at an unrecorded date')} (commit {when.get('commit', 'unknown')}), "
             f"`cd bench && ../.venv/bin/python run_all.py --only solver_speed`:", "",
             "| problem | transcription | cold | of which build | iterations | warm +100 lb | warm +500 lb | "
             "warm, failure 1 ft higher | runway |", "|---|---|---|---|---|---|---|---|---|"]
    for problem in PROBLEMS:
        for transcription in ("radau", "paper"):
            entry = figures[f"{problem}_{transcription}"]
            warm = [f"{case['median_s'] * 1e3:.0f} ms, {case['iterations']} it"
                    for case in entry["warm_cases"].values()]
            lines.append(f"| {problem.upper()} | {transcription} | {entry['median_cold_s']:.3f} s | "
                         f"{entry['median_build_s']:.3f} s | {entry['iterations']} | " + " | ".join(warm)
                         + f" | {entry['runway_ft']:.1f} ft |")
    lines += ["", "| problem | SLSQP + finite differences | IPOPT + exact derivatives | ratio | same answer |",
              "|---|---|---|---|---|"]
    for problem in PROBLEMS:
        base = figures[f"{problem}_baseline"]
        same = (f"{base['ipopt_paper_runway_ft']:.1f} ft both"
                if abs(base["slsqp_runway_ft"] - base["ipopt_paper_runway_ft"]) < 0.05
                else f"{base['slsqp_runway_ft']:.1f} / {base['ipopt_paper_runway_ft']:.1f} ft")
        lines.append(f"| {problem.upper()} | {base['slsqp_s']:.1f} s, {base['slsqp_iterations']} iterations | "
                     f"{base['ipopt_paper_s']:.3f} s | {base['speed_ratio']:.0f}x | {same} |")
    first, vm = figures["first_compile"], figures["cto_radau_virtual_machine"]
    lines += ["", f"- One-off, the first run on a machine (empty cache): the trim and pilot-delay functions "
                  f"{first['initial_condition_with_compile_s']:.1f} s, the per-point functions of one ODE kind "
                  f"{first['build_with_compile_s']:.1f} s; without compiling (`TILTROTOR_COMPILE=0`) the cold "
                  f"CTO takes {vm['median_cold_s']:.1f} s."]
    return lines


BLOCKS = {  # name: (document, JSON files from the repository's root, renderer)
    "paper-comparison": ("docs/results.md",
                         ("bench/paper_comparison.json", "bench/paper_comparison_paper_model.json"), paper_comparison),
    "paper-model-k-ind-1.10": ("docs/results.md", ("bench/paper_comparison_paper_model_k_ind_1.10.json",),
                               lambda rows: sensitivity(rows, "The paper's model with K_ind 1.10 "
                                                              "(`--model paper --set k_ind=1.10`)")),
    "envelope-verification": ("docs/results.md", ("bench/envelope_verification.json",), envelope),
    "decision-nominal": ("docs/results.md", ("test/reference_answers.json",), decision_summary),
    "decision-nominal-readme": ("README.md", ("test/reference_answers.json",), decision_line),
    "solver-speed": ("docs/benchmarks.md", ("bench/results.json",), solver_speed),
}


def rendered(name: str) -> str:
    _, sources, render = BLOCKS[name]
    return "\n".join(render(*(load(source) for source in sources)))


def _pattern(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- generated: {re.escape(name)} \(bench/doc_tables.py\) -->\n)(.*?)"
                      rf"(<!-- end generated: {re.escape(name)} -->)", re.S)


def present(name: str) -> str | None:
    """The block as the document has it now, or None when the document has no such block."""
    match = _pattern(name).search((ROOT / BLOCKS[name][0]).read_text())
    return None if match is None else match.group(2).rstrip("\n")


def write(name: str) -> None:
    path = ROOT / BLOCKS[name][0]
    text = path.read_text()
    if _pattern(name).search(text) is None:
        raise SystemExit(f"{path.relative_to(ROOT)} has no block `{name}`: add the two marker lines "
                         f"(see bench/doc_tables.py)")
    path.write_text(_pattern(name).sub(lambda m: m.group(1) + rendered(name) + "\n" + m.group(3), text))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a block is stale")
    args = parser.parse_args(argv)
    stale = [name for name in BLOCKS if present(name) != rendered(name)]
    if args.check:
        for name in stale:
            print(f"{BLOCKS[name][0]}: block `{name}` differs from {', '.join(BLOCKS[name][1])}: run `make docs`")
        return 1 if stale else 0
    for name in stale:
        write(name)
        print(f"rewrote {BLOCKS[name][0]}: {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
