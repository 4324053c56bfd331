"""The four cases of STUDIES.md that have the paper's numbers, CTO and RTO, on both transcriptions.

Run: .venv/bin/python bench/paper_comparison.py [--model validated|paper] [--transcription radau paper]
                                               [--set NAME=VALUE ...] [--out bench/paper_comparison.json]
Prints a markdown table (used in docs/results.md) and writes every number to JSON.  ``--model paper`` flies the
paper's own equations (data/models/paper.yaml; bench/paper_comparison_paper_model.json), the default the validated
model.  ``--set`` changes a model parameter in every case (a sensitivity, e.g. k_ind=1.10).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from doc_tables import sensitivity  # the table docs/results.md shows
from tiltrotor_advisor.model.parameters import MODEL_PRESETS, Parameters
from tiltrotor_advisor.optimal.case import solve_case
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

PAPER = {  # STUDIES.md, runway length in ft
    "governor off (nominal)": ({}, "off", 667, 802),
    "governor on": ({}, "on", 773, 1283),
    "W = 13,000 lb": ({"weight_lb": 13000}, "off", 633, 802),
    "W = 15,000 lb": ({"weight_lb": 15000}, "off", 710, 817),
}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--model", choices=MODEL_PRESETS, default="validated")
    parser.add_argument("--transcription", nargs="+", default=["radau", "paper"])
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE")
    parser.add_argument("--out", default="bench/paper_comparison.json")
    args = parser.parse_args()
    changes = {name: float(value) for name, value in (item.split("=", 1) for item in args.set)}
    rows = []
    for transcription in args.transcription:
        for name, (values, governor, paper_cto, paper_rto) in PAPER.items():
            values = {**values, **changes}
            row = {"case": name, "model": args.model, "transcription": transcription, "governor": governor, **values}
            for kind, paper in (("cto", paper_cto), ("rto", paper_rto)):
                started = time.perf_counter()
                result = solve_case(kind, TakeoffProcedure(), Parameters.preset(args.model).with_values(**values),
                                    governor=governor, transcription=transcription)
                omega_ratio = result.trajectory["rotor_speed_rad_s"] / Parameters().rotor_speed_rad_s
                row[kind] = {"status": result.status, "runway_ft": result.runway_ft, "paper_ft": paper,
                             "difference_percent": None if result.runway_ft is None else
                             100.0 * (result.runway_ft - paper) / paper,
                             "iterations": result.iterations, "start": result.start,
                             "starts": result.starts, "wall_time_s": time.perf_counter() - started,
                             "max_resimulation_error_ft": result.max_resimulation_error_ft,
                             "verification": result.verification, "mesh_nodes": result.inputs["mesh_nodes"],
                             "terminal": result.terminal,
                             "rotor_speed_range": [float(omega_ratio.min()), float(omega_ratio.max())]}
            rows.append(row)
            print(json.dumps({"case": name, "transcription": transcription,
                              "cto": row["cto"]["runway_ft"], "rto": row["rto"]["runway_ft"]}), flush=True)
    Path(args.out).write_text(json.dumps(rows, indent=2))
    print()
    print("\n".join(sensitivity(rows, f"The {args.model} model" + "".join(f", {item}" for item in args.set))))


if __name__ == "__main__":
    main()
