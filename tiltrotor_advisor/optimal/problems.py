"""The continued (CTO) and rejected (RTO) takeoff as the paper states them: MODEL.md sections 8 and 9.

What is optimised, kept apart from how the ODE is discretised (transcription.py) and how the NLP is
solved (optimizer.py).  Each problem is its objective and its terminal requirements on the end point,
every limit from takeoff/rules.py; the path constraints (31)-(33) and the governor band (section 10)
are bounds, set in optimizer.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..model.states import airspeed_ft_s
from ..model.units import GRAVITY_FT_S2, KNOT_TO_FT_S
from ..takeoff.rules import (CLIMB_OUT_RATE_FPM, CTO, RTO, SCREEN_HEIGHT_FT, TOUCHDOWN_NACELLE_MIN_DEG,
                             TOUCHDOWN_PITCH_RANGE_DEG, TOUCHDOWN_SINK_RATE_MAX_FT_S, TOUCHDOWN_SPEED_MAX_FT_S,
                             braking_distance_ft)
from .ode import RADIUS, VELOCITY_SCALE_FT_S

VELOCITY_FT_S = VELOCITY_SCALE_FT_S  # the terminal constraints are scaled as their variables: MODEL.md section 5
RADIUS_FT = RADIUS


class EndPoint:
    """What the terminal conditions read at t_f, named as in the paper: the seven states, the nacelle angle
    (entry 9 of the augmented state, after CTbar and sbar) and the state rates."""

    def __init__(self, state, rate):
        self.w, self.u, self.theta, self.q, self.omega, self.h, self.x = (state[i] for i in range(7))
        self.nacelle = state[9]
        self.w_dot, self.u_dot, _, self.q_dot, self.omega_dot, self.h_dot, self.x_dot = (rate[i] for i in range(7))


@dataclass
class Requirement:
    """low <= expression / scale <= high: a terminal constraint with the equation it states, and how far
    outside [low, high] the re-flown end point may be (``reflown_tolerance``, in the expression's units:
    verification.py)."""

    expression: object
    low: float
    high: float
    scale: float
    equation: str
    name: str
    reflown_tolerance: float


# how far the re-flown end point may lie outside a terminal requirement (verification.py): the re-flight's
# distance tolerance for heights, and what a re-flight within it moves a rate or an angle by
HEIGHT_TOLERANCE_FT = 2.0
SPEED_TOLERANCE_FT_S = 1.0
ACCELERATION_TOLERANCE_FT_S2 = 1.0
ANGLE_TOLERANCE_RAD = math.radians(1.0)
ANGULAR_RATE_TOLERANCE_RAD_S = math.radians(1.0)
ANGULAR_ACCELERATION_TOLERANCE_RAD_S2 = math.radians(2.0)
ROTOR_ACCELERATION_TOLERANCE_RAD_S2 = 0.2


def continued_takeoff(end: EndPoint, params=None):
    """Eqs. (34)-(41): least distance to a sustainable one-engine climb at the screen height (``params`` is not
    read: the CTO never touches the runway again).  In a steady wind nothing changes: x and h are over the
    ground, a climb rate is the same over the ground and through the air, and zero inertial accelerations are a
    steady flight through the air too (docs/model.md, wind)."""
    objective = end.x  # (34)
    return objective, [
        Requirement(end.h, SCREEN_HEIGHT_FT, math.inf, RADIUS_FT, "(35)", "height_ft", HEIGHT_TOLERANCE_FT),
        Requirement(end.h_dot, CLIMB_OUT_RATE_FPM / 60.0, math.inf, VELOCITY_FT_S, "(36)", "climb_rate_ft_s",
                    SPEED_TOLERANCE_FT_S),
        Requirement(end.w_dot, 0.0, 0.0, GRAVITY_FT_S2, "(37)", "w_dot_ft_s2", ACCELERATION_TOLERANCE_FT_S2),
        Requirement(end.u_dot, 0.0, 0.0, GRAVITY_FT_S2, "(38)", "u_dot_ft_s2", ACCELERATION_TOLERANCE_FT_S2),
        Requirement(end.q, 0.0, 0.0, 1.0, "(39)", "pitch_rate_rad_s", ANGULAR_RATE_TOLERANCE_RAD_S),
        Requirement(end.q_dot, 0.0, 0.0, 1.0, "(40)", "q_dot_rad_s2", ANGULAR_ACCELERATION_TOLERANCE_RAD_S2),
        Requirement(end.omega_dot, 0.0, math.inf, 1.0, "(41)", "omega_dot_rad_s2",
                    ROTOR_ACCELERATION_TOLERANCE_RAD_S2),
    ]


def rejected_takeoff(end: EndPoint, params):
    """Eqs. (42)-(47): touch down in the least distance including the braking run at params.braking_g; the
    touchdown speed (44) and the braking run are over the ground, x' of eq. (7), in any wind.  (44) also asks
    x' >= 0, which the paper never needed: in a headwind the aircraft can fly backwards over the runway, and a
    touchdown rolling backwards is outside the forward braking run that (42) adds (docs/model.md, wind)."""
    objective = end.x + braking_distance_ft(end.x_dot, params.braking_g)  # (42)
    pitch_low, pitch_high = TOUCHDOWN_PITCH_RANGE_DEG
    return objective, [
        Requirement(end.h, 0.0, 0.0, RADIUS_FT, "(43)", "height_ft", HEIGHT_TOLERANCE_FT),
        Requirement(end.x_dot, 0.0, TOUCHDOWN_SPEED_MAX_FT_S, VELOCITY_FT_S, "(44)", "touchdown_speed_ft_s",
                    SPEED_TOLERANCE_FT_S),
        Requirement(-end.h_dot, -math.inf, TOUCHDOWN_SINK_RATE_MAX_FT_S, VELOCITY_FT_S, "(45)", "sink_rate_ft_s",
                    SPEED_TOLERANCE_FT_S),
        Requirement(end.theta, math.radians(pitch_low), math.radians(pitch_high), 1.0, "(46)", "pitch_rad",
                    ANGLE_TOLERANCE_RAD),
        Requirement(end.nacelle, math.radians(TOUCHDOWN_NACELLE_MIN_DEG), math.inf, 1.0, "(47)", "nacelle_rad",
                    ANGLE_TOLERANCE_RAD),
    ]


STATEMENTS = {CTO: continued_takeoff, RTO: rejected_takeoff}
# the problems whose path keeps x' >= 0 wherever the ODE is imposed (issue 24; Discretisation.ground_speeds): the
# RTO, whose objective (42) rewards a small x(t_f) and which flew back over the runway without it (the 12,000 lb
# RTO touched down 1,580 ft behind brake release on a path that did not re-fly); the CTO's never turns back
FORWARD_ONLY = (RTO,)


def terminal_report(problem: str, end: EndPoint, params) -> dict:
    """The values the problem's terminal constraints bind (the `terminal` of `tiltrotor solve --json`)."""
    if problem == CTO:
        report = {"height_ft": end.h, "climb_rate_fpm": end.h_dot * 60.0, "w_dot_ft_s2": end.w_dot,
                  "u_dot_ft_s2": end.u_dot, "pitch_rate_deg_s": math.degrees(end.q),
                  "q_dot_deg_s2": math.degrees(end.q_dot), "omega_dot_rad_s2": end.omega_dot,
                  "pitch_deg": math.degrees(end.theta), "nacelle_deg": math.degrees(end.nacelle),
                  "airspeed_kn": airspeed_ft_s([end.w, end.u, end.theta], params.headwind_ft_s) / KNOT_TO_FT_S,
                  "ground_speed_kn": end.x_dot / KNOT_TO_FT_S}
    else:
        report = {"height_ft": end.h, "touchdown_speed_ft_s": end.x_dot, "sink_rate_ft_s": -end.h_dot,
                  "pitch_deg": math.degrees(end.theta), "nacelle_deg": math.degrees(end.nacelle),
                  "touchdown_distance_ft": end.x,
                  "braking_distance_ft": braking_distance_ft(end.x_dot, params.braking_g)}
    report["rotor_speed_ratio"] = end.omega / params.rotor_speed_rad_s
    return report
