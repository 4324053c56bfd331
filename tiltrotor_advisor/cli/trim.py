"""`tiltrotor trim`."""

from __future__ import annotations

import sys

from ..output import to_json
from .common import BadInput, EXIT_NO_SOLUTION, add_model_options, model_parameters

NAME = "trim"
HELP = "steady or constant-acceleration trim"


def add_arguments(parser) -> None:
    parser.add_argument("--speed", type=float, required=True, metavar="KN")
    parser.add_argument("--flight-path-angle", type=float, default=0.0, metavar="DEG")
    parser.add_argument("--nacelle", type=float, required=True, metavar="DEG", help="90 = helicopter, 0 = airplane")
    parser.add_argument("--acceleration", type=float, default=0.0, metavar="G", help="along the flight path")
    add_model_options(parser)
    parser.add_argument("--json", action="store_true")


def main(args) -> int:
    from ..model.power_breakdown import power_breakdown
    from ..model.trim import TrimError, trim
    params = model_parameters(args)
    try:
        result = trim(args.speed, args.flight_path_angle, args.nacelle, args.acceleration, params,
                      raise_on_failure=False)
    except TrimError as error:
        raise BadInput(str(error)) from None
    data = result.as_dict()
    if result.status == "trimmed":
        parts = power_breakdown(result.state, result.control, params)
        data.update(rotor_power_hp=parts["rotor_power_hp"], surfaces_lb=parts["surfaces_lb"])
    if args.json:
        print(to_json(data))
    elif result.status == "trimmed":
        rotor, surfaces = data["rotor_power_hp"], data["surfaces_lb"]
        print(f"trim at {args.speed:g} kn, gamma {args.flight_path_angle:g} deg, nacelle {args.nacelle:g} deg, "
              f"{args.acceleration:g} g, {params.weight_lb:,.0f} lb:\n"
              f"  thrust {result.thrust_lb:,.0f} lb per rotor (C_T {result.thrust_coefficient:.5f}), stick "
              f"{result.stick_in:+.3f} in, pitch {result.pitch_deg:+.2f} deg\n"
              f"  power required {result.power_required_hp:,.0f} hp, induced velocity "
              f"{result.induced_velocity_ft_s:.1f} ft/s, download {result.download_lb:,.0f} lb, residual "
              f"{result.residual_norm:.1e}\n"
              f"  power: induced {rotor['induced']:,.0f}, climb {rotor['climb']:,.0f}, profile "
              f"{rotor['profile']:,.0f} hp; lift / drag lb: "
              + ", ".join(f"{name} {s['lift']:,.0f} / {s['drag']:,.0f}" for name, s in surfaces.items()))
    if result.status != "trimmed":
        print(f"tiltrotor trim: {result.message}", file=sys.stderr)
        return EXIT_NO_SOLUTION
    return 0
