"""`tiltrotor recover-bag`."""

from __future__ import annotations

from pathlib import Path

from .common import BadInput

NAME = "recover-bag"
HELP = ("make a bag whose recorder was killed complete again (every finished "
        "chunk kept; the original kept as <file>.truncated)")


def add_arguments(parser) -> None:
    parser.add_argument("bag", metavar="BAG", help="the bag folder")


def main(args) -> int:
    from ..recording.recovery import recover_bag
    from ..recording.errors import BagError
    if not Path(args.bag).is_dir():
        raise BadInput(f"{args.bag}: no such bag folder")
    try:
        summary = recover_bag(args.bag)
    except BagError as error:
        raise BadInput(str(error)) from None
    print(f"recovered {summary}")
    return 0
