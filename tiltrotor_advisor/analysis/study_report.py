"""What a study run leaves behind: DIR/NAME.json, DIR/NAME.png per study and DIR/report.md."""

from __future__ import annotations

from pathlib import Path

from ..output import to_json, write_atomically
from .figures import study_figure


def _runway(part: dict) -> str:
    if part.get("status") == "optimal":
        return f"{part['runway_ft']:,.0f}"
    return f"**{part.get('status', 'failed')}**"


def _paper(paper: dict, problem: str) -> str:
    return f"{paper[problem]:,.0f}" if problem in paper else ""


def _difference(part: dict, paper: float | None) -> str:
    if paper is None or part.get("status") != "optimal":
        return ""
    return f"{(part['runway_ft'] - paper) / paper * 100:+.1f} %"


def study_table(name: str, records: list[dict]) -> list[str]:
    lines = [f"## {name}", "",
             "| case | CTO ft | paper | diff | RTO ft | paper | diff | iterations CTO / RTO | re-sim error ft |",
             "|---|---|---|---|---|---|---|---|---|"]
    for record in records:
        paper = record.get("paper_ft") or {}
        cto, rto = record["cto"], record["rto"]
        errors = [p.get("max_resimulation_error_ft") for p in (cto, rto) if p.get("max_resimulation_error_ft")
                  is not None]
        error = f"{max(errors):.2g}" if errors else "-"
        lines.append(
            f"| {record['label']} | {_runway(cto)} | {_paper(paper, 'cto')} | "
            f"{_difference(cto, paper.get('cto'))} | {_runway(rto)} | {_paper(paper, 'rto')} | "
            f"{_difference(rto, paper.get('rto'))} | {cto.get('iterations', '-')} / {rto.get('iterations', '-')} | "
            f"{error} |")
    return lines + [""]


def write_study_outputs(records: list[dict], out_dir: Path, command: str) -> list[Path]:
    out_dir = Path(out_dir)
    by_study: dict[str, list[dict]] = {}
    for record in records:
        by_study.setdefault(record["study"], []).append(record)
    written = []
    lines = ["# Study results", "", f"Command: `{command}`. Runway lengths from brake release; paper values "
             "from STUDIES.md (forward differences, 21 nodes, NPSOL); difference = (ours - paper) / paper. "
             "A failed or infeasible case is shown as such.", ""]
    for name, group in by_study.items():
        written.append(write_atomically(out_dir / f"{name}.json", to_json({"study": name, "cases": group})))
        written.append(study_figure(name, group, out_dir / f"{name}.png"))
        lines += study_table(name, group)
    total = [part for record in records for part in (record["cto"], record["rto"])]
    optimal = sum(1 for part in total if part.get("status") == "optimal")
    lines += [f"{optimal} of {len(total)} solves optimal.", ""]
    written.append(write_atomically(out_dir / "report.md", "\n".join(lines)))
    return written
