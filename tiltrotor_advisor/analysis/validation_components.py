"""The airframe's parts at the GTRS check cases' own flight state (issue 17): the tables apart from the trim.

``gtrs_trim`` and ``gtrs_loads`` compare trims, so a departure there mixes two things: what each surface
gives at a flight state, and which state the trim lands on.  Here the model's fuselage, wing and horizontal
tail are evaluated at the state CR-166537 prints for each case (body velocities u, w, no pitch rate, its
elevator, its rotor induced velocity, nacelle 90) and compared, in body axes (x forward, z down, gravity
excluded), with the printed load of the same part: the engine pylons and the hub spinners too (GTRS books
the spinners with the rotors).  GTRS's airframe also has a vertical tail and engine jet thrust, which this
model does not have; the pitching moment compared is the airframe's total and the spinners' less those
parts' printed moments.
The wing is the flap-20 wing here and flap 40 in GTRS; so the wing's lift and drag (wind axes) are also
given from the shipped flap-40 GTRS table itself (linear in alpha, as the GTRS reads its tables), the
model's fits being of the flap-20 table only.
"""

from __future__ import annotations

import math

from ..model.aerodynamics import wind_axes_components
from ..model.parameters import Parameters
from .validation_rows import LOAD_TARGET, Row, gtrs_conditions, read_csv

PARTS_NOT_MODELLED = ("VERTICAL_TAIL_TOTAL", "JET_THRUST_TOTAL")
PARTS = (("FUSELAGE", "fuselage"), ("WING_TOTAL", "wing"), ("HORIZONTAL_TAIL", "horizontal tail"),
         ("ENGINE_PYLONS", "engine pylons"), ("HUB_SPINNER", "hub spinners"))


def _body_axes(lift, drag, flow_angle):
    """Body x (forward) and z (down) of a lift normal to and a drag along a flow at ``flow_angle`` (rad)."""
    from ..model.aerodynamics import lift_drag_components
    z, x = lift_drag_components(lift, drag, math.cos(flow_angle), math.sin(flow_angle))
    return float(x), float(z)


def part_loads(state: dict, params: Parameters) -> dict:
    """{part: (X, Z)} in lb and the airframe moment (ft lb) of this model at one GTRS state row."""
    from ..model.aerodynamics import airframe
    u, w = float(state["u_ft_s"]), float(state["w_ft_s"])
    stick_fraction = float(state["elevator_deg"]) / params.elevator_max_deg
    parts = airframe(u, w, 0.0, 0.0, stick_fraction, math.pi / 2, float(state["rotor_induced_velocity_ft_s"]), params)
    alpha = math.atan2(w, u)
    tail_flow = float(parts.tail_angle) - math.radians(params.tail_incidence_deg)
    return {"FUSELAGE": _body_axes(parts.fuselage_lift, parts.fuselage_drag, alpha),
            "WING_TOTAL": _body_axes(parts.wing_lift, parts.wing_drag, alpha),
            "HORIZONTAL_TAIL": _body_axes(parts.tail_lift, parts.tail_drag, tail_flow),
            "ENGINE_PYLONS": (float(parts.pylon_force_x), float(parts.pylon_force_z)),
            "HUB_SPINNER": (float(parts.spinner_force_x), float(parts.spinner_force_z)),
            "moment": float(parts.moment)}


def _wind_drag(x: float, z: float, alpha_deg: float) -> float:
    """Drag (lb, along the free stream) of a body-axis force (x forward, z down) at angle of attack alpha."""
    alpha = math.radians(alpha_deg)
    return float(wind_axes_components(x, z, math.cos(alpha), math.sin(alpha))[1])


def spinner_drag(speed_kt: float) -> float:
    """CR-166537's hub-spinner drag (lb, wind axes) at one check case."""
    state = next(r for r in read_csv("cr166537_heli_trim_state.csv") if float(r["airspeed_kt"]) == speed_kt)
    load = next(r for r in read_csv("cr166537_heli_trim_loads_body_axes.csv")
                if float(r["airspeed_kt"]) == speed_kt and r["component"] == "HUB_SPINNER")
    return _wind_drag(float(load["X_lbf"]), float(load["Z_lbf"]), float(state["alpha_deg"]))


def flap_40_wing(alpha_deg: float, dynamic_pressure: float, params: Parameters) -> tuple[float, float]:
    """Lift and drag (lb) of the helicopter-mode (mast 0) wing at flap 40 from the GTRS table, in free stream."""
    import numpy as np
    from ..model.aero_tables import wing
    lift, drag = wing("CL", 0.0, 40.0), wing("CD", 0.0, 40.0)
    area = dynamic_pressure * params.wing_area_ft2
    return (area * float(np.interp(alpha_deg, lift.alpha_deg, lift.value)),
            area * float(np.interp(alpha_deg, drag.alpha_deg, drag.value)))


def compare_gtrs_components(params: Parameters | None = None) -> list[Row]:
    """Each part's body-axis force and the airframe moment against CR-166537 at its own state (10 % of the
    printed value; printed to 0.001 lbf)."""
    params = gtrs_conditions(params)
    loads = {(float(r["airspeed_kt"]), r["component"]): r for r in read_csv("cr166537_heli_trim_loads_body_axes.csv")}
    wind = {float(r["airspeed_kt"]): r for r in read_csv("cr166537_heli_trim_wind_axes_derived.csv")}
    rows = []
    for state in read_csv("cr166537_heli_trim_state.csv"):
        speed = float(state["airspeed_kt"])
        model = part_loads(state, params)
        at = f"{speed:g} kt"
        for part, name in PARTS:
            printed = loads[(speed, part)]
            for axis, index, column in (("X (forward)", 0, "X_lbf"), ("Z (down)", 1, "Z_lbf")):
                data = float(printed[column])
                rows.append(Row("gtrs_components", f"{name} {axis}", at, "lb", model[part][index], data, 0.0005,
                                LOAD_TARGET * abs(data), speed))
        wing = flap_40_wing(float(state["alpha_deg"]), float(state["dynamic_pressure_psf"]), params)
        for quantity, column, index in (("wing lift, flap-40 table", "wing_lift_lbf", 0),
                                        ("wing drag, flap-40 table", "wing_drag_lbf", 1)):
            data = float(wind[speed][column])
            rows.append(Row("gtrs_components", quantity, at, "lb", wing[index], data, 0.05, LOAD_TARGET * abs(data),
                            speed))
        alpha_deg = float(state["alpha_deg"])
        drag = sum(_wind_drag(*model[part], alpha_deg) for part in ("FUSELAGE", "HORIZONTAL_TAIL", "ENGINE_PYLONS",
                                                                   "HUB_SPINNER")) + wing[1]
        data = sum(_wind_drag(float(loads[(speed, part)]["X_lbf"]), float(loads[(speed, part)]["Z_lbf"]), alpha_deg)
                   for part in ("AIRFRAME_TOTAL", "HUB_SPINNER"))
        rows.append(Row("gtrs_components", "airframe drag with the flap-40 wing table", at, "lb", drag, data, 0.005,
                        LOAD_TARGET * abs(data), speed))
        moment = sum(float(loads[(speed, part)]["M_lbf_ft"]) for part in ("AIRFRAME_TOTAL", "HUB_SPINNER")) - sum(
            float(loads[(speed, part)]["M_lbf_ft"]) for part in PARTS_NOT_MODELLED)
        rows.append(Row("gtrs_components", "airframe pitching moment (nose-up)", at, "ft lb", model["moment"], moment,
                        0.0005, LOAD_TARGET * abs(moment), speed))
    return rows
