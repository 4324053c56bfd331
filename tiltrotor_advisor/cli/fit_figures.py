"""`tiltrotor fit-figures`."""

from __future__ import annotations

from .common import output_dir

NAME = "fit-figures"
HELP = "plot every aerodynamic fit over its table points"


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="docs/figures", metavar="DIR")


def main(args) -> int:
    from ..analysis.figures import fit_figures
    for path in fit_figures(output_dir(args.out)):
        print(f"wrote {path}")
    return 0
