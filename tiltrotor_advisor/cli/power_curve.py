"""`tiltrotor power-curve`."""

from __future__ import annotations

from ..output import to_json, write_atomically
from .common import BadInput, add_model_options, model_parameters, output_dir

NAME = "power-curve"
HELP = "power required in level flight, 0-140 kn"


def add_arguments(parser) -> None:
    parser.add_argument("--nacelle", type=float, nargs="+", metavar="DEG", help="nacelle angles (default 90 75 60)")
    add_model_options(parser)
    parser.add_argument("--out", required=True, metavar="DIR")
    parser.add_argument("--json", action="store_true")


def main(args) -> int:
    from ..analysis.figures import power_curve_figure
    from ..model.power_curve import DEFAULT_NACELLES_DEG, power_curve
    from ..model.trim import TrimError
    params = model_parameters(args)
    out = output_dir(args.out)
    try:
        curve = power_curve(args.nacelle or DEFAULT_NACELLES_DEG, params=params)
    except TrimError as error:
        raise BadInput(str(error)) from None
    write_atomically(out / "power_curve.json", to_json(curve))
    figure = power_curve_figure(curve, out / "power_curve.png")
    if args.json:
        print(to_json(curve))
    else:
        print(f"power required in level flight, {params.weight_lb:,.0f} lb (P_OEI {params.p_oei_hp:g} hp):")
        for entry in curve["curves"]:
            trimmed = [p for p in entry["points"] if p["status"] == "trimmed"]
            hover = next((p for p in trimmed if p["speed_kn"] == 0.0), None)
            low = entry["minimum_power"]
            print(f"  nacelle {entry['nacelle_deg']:>4g} deg: {len(trimmed)}/{len(entry['points'])} speeds trimmed"
                  + (f", hover {hover['power_required_hp']:,.0f} hp" if hover else "")
                  + (f", minimum {low['power_required_hp']:,.0f} hp at {low['speed_kn']:g} kn" if low else ""))
        print(f"wrote {out / 'power_curve.json'} and {figure}")
    return 0
