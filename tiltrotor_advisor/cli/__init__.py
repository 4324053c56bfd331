"""The ``tiltrotor`` command: offline work with the model.  Every result can be printed as JSON.

One module per command (as ros2cli keeps one verb per file), each with ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``main(args) -> exit code``.
Exit codes: 0 done, 1 no solution (e.g. no trim within the limits), 2 bad input.
"""

from __future__ import annotations

import argparse
import sys

from ..model.parameters import ParameterError
from . import (analyze, campaign, charts, demo, fit_figures, keygen, params, power_curve, recover_bag, solve, study,
               tdp, trim, validate)
from .common import EXIT_BAD_INPUT, BadInput

COMMANDS = (params, trim, power_curve, solve, study, tdp, charts, fit_figures, demo, campaign, recover_bag, analyze,
            keygen, validate)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tiltrotor", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_arguments(sub.add_parser(command.NAME, help=command.HELP))
        sub.choices[command.NAME].set_defaults(func=command.main)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (BadInput, ParameterError) as error:
        print(f"tiltrotor {args.command}: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT

