"""`tiltrotor analyze`."""

from __future__ import annotations

from .common import BadInput, add_model_options, auth_key, emit, model_parameters, output_dir

NAME = "analyze"
HELP = ("analyse a recorded run (rosbag2 MCAP): decision, runway, tracking, "
        "constraints, latency")


def add_arguments(parser) -> None:
    parser.add_argument("bag", metavar="BAG", help="the bag folder or its .mcap file")
    add_model_options(parser)
    parser.add_argument("--auth-key-file", metavar="FILE",
                        help="the nodes' key: also check that every recorded message authenticates (docs/security.md)")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--out", metavar="DIR", help="also write DIR/analysis.json and DIR/analysis.png")


def main(args) -> int:
    from ..recording.analysis_figure import analysis_figure
    from ..recording.analysis_text import summary_text
    from ..recording.bag_analysis import analyze
    from ..recording.bag_reader import read_bag
    from ..recording.errors import BagError
    key = auth_key(args.auth_key_file)
    try:
        recording = read_bag(args.bag, key)
    except BagError as error:
        raise BadInput(str(error)) from None
    out = output_dir(args.out) if args.out else None
    emit(analyze(recording, model_parameters(args)), out, "analysis",
          lambda result, path: analysis_figure(recording, result, path), summary_text, args.json)
    return 0
