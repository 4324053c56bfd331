"""Where the power goes at a flight condition: the terms of eq. (20) and each surface's lift and drag.

The same rotor and airframe expressions as the equations of motion
(rotor.py, aerodynamics.py), evaluated at a state and control, for example
a level-flight trim (power_curve.py).  In steady level flight above the
slip-stream speed the parts balance: the rotors' forward force equals the
drags, their vertical force plus the lifts equals the weight (test_power_breakdown.py).
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca
import numpy as np

from .aerodynamics import airframe, wind_axes_components
from .dynamics import air_velocity, stick_mixing
from .units import HP_TO_FT_LB_S
from .parameters import Parameters
from .rotor import rotor_state

POWER_PARTS = ("induced", "climb", "profile")
SURFACES = ("fuselage", "wing", "tail", "pylons", "spinners")


@lru_cache(maxsize=None)
def _breakdown() -> ca.Function:
    state, control = ca.SX.sym("state", 7), ca.SX.sym("control", 3)
    params, parameters = Parameters.symbolic()
    w_ground, u_ground, theta, q, omega = (state[i] for i in range(5))
    u, w = air_velocity(u_ground, w_ground, theta, params)
    thrust, stick, nacelle = (control[i] for i in range(3))
    cyclic, _ = stick_mixing(stick, nacelle, params)
    rotor = rotor_state(u, w, q, thrust, cyclic, nacelle, omega, params)
    air = airframe(u, w, q, cyclic, stick / params.stick_max_in, nacelle, rotor.induced_velocity, params)
    # the pylons' and spinners' forces act along their own flows (slip stream, disc): given here as lift and drag
    # in the free stream's axes
    flow = ca.atan2(w, u)
    pylons = wind_axes_components(air.pylon_force_x, air.pylon_force_z, ca.cos(flow), ca.sin(flow))
    spinners = wind_axes_components(air.spinner_force_x, air.spinner_force_z, ca.cos(flow), ca.sin(flow))
    values = ca.vertcat(rotor.power_required, rotor.induced_power, rotor.climb_power, rotor.profile_power,
                        air.fuselage_lift, air.fuselage_drag, air.wing_lift, air.wing_drag, air.tail_lift,
                        air.tail_drag, *pylons, *spinners, air.wing_angle, cyclic)
    return ca.Function("power_breakdown", [state, control, parameters], [values])


def power_breakdown(state, control, params: Parameters) -> dict:
    """Rotor power by term of eq. (20) (hp, both rotors, at the engines) and lift and drag of each surface (lb)."""
    values = np.array(_breakdown()(state, control, params.as_vector())).ravel()
    total, *power_parts = values[:4] / HP_TO_FT_LB_S
    forces = values[4:4 + 2 * len(SURFACES)]
    return {
        "power_required_hp": float(total),
        "rotor_power_hp": dict(zip(POWER_PARTS, (float(v) for v in power_parts))),
        "surfaces_lb": {name: {"lift": float(forces[2 * i]), "drag": float(forces[2 * i + 1])}
                        for i, name in enumerate(SURFACES)},
        "wing_angle_of_attack_deg": math.degrees(values[-2]),
        "cyclic_deg": math.degrees(values[-1]),
    }
