"""`tiltrotor params`."""

from __future__ import annotations

from pathlib import Path

from ..output import to_json, write_atomically
from .common import add_model_options, model_parameters

NAME = "params"
HELP = "list every model parameter with value, unit and valid range"


def add_arguments(parser) -> None:
    add_model_options(parser)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--write", metavar="YAML", help="also write the parameters to this YAML file")


def main(args) -> int:
    params = model_parameters(args)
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
