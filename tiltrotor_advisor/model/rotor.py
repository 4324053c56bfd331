"""Rotor inflow and power (MODEL.md sections 2-3), written once with CasADi operations.

Inflow: momentum theory, eq. (16), v^2 [(Uc + v)^2 + Ut^2] = 1, solved by a
fixed number of Newton steps from an upper bound of the root, so the result is
an explicit smooth expression (exact derivatives follow by the chain rule).
Inside the vortex-ring state, (2 Uc + 3)^2 + Ut^2 < 1, Johnson's fit (17)
takes over through a smooth blend (a sigmoid of the boundary function), so
there is no switch for the optimizer to trip on.  The two branches meet on the
axial boundary Uc = -1, where both give v = (1 + sqrt 5) / 2.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .expansion import DIRECT
from .units import HP_TO_FT_LB_S
from .smooth import sigmoid

NEWTON_STEPS = 12
NEWTON_SLOPE_FLOOR = 0.05
POLISH_STEPS = 3  # from a converged root (expansion.py): gradient to 2e-10, Hessian to 7e-7 of their size (test_rotor)
VORTEX_RING_BLEND_WIDTH = 0.02  # in the boundary function (2 Uc + 3)^2 + Ut^2 - 1
THRUST_FLOOR_LB = 1.0  # keeps v_h real while a solver tries a non-positive thrust
ADVANCE_RATIO_COEFFICIENT = 4.7  # eq. (20)
STALL_REFERENCE_LOADING = 0.15  # C_T/sigma at which blade_cd_stall_rise is added (blade_drag_coefficient)


def momentum_residual(v, climb_ratio, tangential_ratio):
    """Eq. (16): v^4 + 2 Uc v^3 + (Uc^2 + Ut^2) v^2 - 1."""
    return v * v * ((climb_ratio + v) ** 2 + tangential_ratio ** 2) - 1.0


def momentum_inflow(climb_ratio, tangential_ratio, steps: int = NEWTON_STEPS):
    """Root of eq. (16) by safeguarded Newton steps.

    Start: the exact axial root of the normal working state (an upper bound
    for Ut > 0), or, in fast descent (Uc below -1.5), 1 / sqrt(Uc^2 + Ut^2),
    which leads to the windmill-brake root.  The start switches smoothly deep
    inside the vortex-ring state, where the blend gives the momentum root no
    weight; elsewhere the root there is unique and the start does not matter.
    The step r s / (s^2 + delta^2) is Newton's away from stationary points
    and stays bounded near them.
    """
    uc, ut = climb_ratio, tangential_ratio
    normal = -0.5 * uc + ca.sqrt(0.25 * uc * uc + 1.0)
    windmill = 1.0 / ca.sqrt(uc * uc + ut * ut + 1e-6)
    fast_descent = sigmoid(-1.5 - uc, 0.05)
    return newton_steps((1.0 - fast_descent) * normal + fast_descent * windmill, uc, ut, steps)


def newton_steps(v, climb_ratio, tangential_ratio, steps: int):
    """``steps`` safeguarded Newton steps on eq. (16) from ``v``."""
    uc, ut = climb_ratio, tangential_ratio
    for _ in range(steps):
        residual = momentum_residual(v, uc, ut)
        slope = 2.0 * v * ((uc + v) ** 2 + ut * ut) + 2.0 * v * v * (uc + v)
        v = v - residual * slope / (slope * slope + NEWTON_SLOPE_FLOOR ** 2)
    return v


def vortex_ring_inflow(climb_ratio, tangential_ratio):
    """Johnson's fit inside the vortex-ring state, eq. (17)."""
    return climb_ratio * (0.373 * climb_ratio ** 2 + 0.598 * tangential_ratio ** 2 - 1.991)


def vortex_ring_weight(climb_ratio, tangential_ratio):
    """About 1 inside the vortex-ring state, 0 outside."""
    inside = 1.0 - ((2.0 * climb_ratio + 3.0) ** 2 + tangential_ratio ** 2)
    return sigmoid(inside, VORTEX_RING_BLEND_WIDTH)


def induced_velocity_ratio(climb_ratio, tangential_ratio, evaluation=DIRECT):
    """v = v_i / v_h, eqs. (16)-(17) blended (the momentum root as ``evaluation`` says)."""
    weight = vortex_ring_weight(climb_ratio, tangential_ratio)
    return ((1.0 - weight) * _momentum_root(climb_ratio, tangential_ratio, evaluation)
            + weight * vortex_ring_inflow(climb_ratio, tangential_ratio))


def _momentum_root(climb_ratio, tangential_ratio, evaluation):
    return evaluation.root(lambda: momentum_inflow(climb_ratio, tangential_ratio),
                           lambda start: newton_steps(start, climb_ratio, tangential_ratio, POLISH_STEPS))


@dataclass
class RotorState:
    """What one rotor sees and needs; every field a CasADi expression (or float)."""

    climb_velocity: object  # U_c, ft/s, eq. (12)
    tangential_velocity: object  # U_t, ft/s, eq. (13)
    hover_induced_velocity: object  # v_h, ft/s, eq. (14)
    induced_velocity_ratio: object  # v, eqs. (16)-(17)
    induced_velocity: object  # v_i = v v_h, ft/s
    thrust_coefficient: object  # C_T, eq. (21)
    advance_ratio: object  # mu, eq. (22)
    power_coefficient: object  # C_P, eq. (20)
    power_required: object  # P_r, ft lb/s, both rotors, eq. (19)
    induced_power: object  # the K_ind f_G v term of (20), ft lb/s, both rotors
    climb_power: object  # the Uc term: thrust times the flow through the disc (propulsion and climb)
    profile_power: object  # the blade-drag term


def blade_drag_coefficient(thrust_coefficient, params):
    """The blade profile drag coefficient c_d of eq. (20) at a blade loading C_T/sigma.

    The paper's c_d is a constant; the full-scale XV-15 rotor in hover (TM-86833) needs more power at high
    blade loading than a constant c_d gives (stall spreading over the blade): c_d = c_d0 + c_d,s exp((C_T/sigma -
    0.15) / w_s), fitted to that test with K_ind = 1.10 (docs/model.md).  blade_cd_stall_rise = 0 gives the paper's.
    """
    loading = thrust_coefficient / params.solidity
    return params.blade_cd + params.blade_cd_stall_rise * ca.exp((loading - STALL_REFERENCE_LOADING)
                                                                 / params.blade_stall_width)


def thrust_coefficient(thrust, rotor_speed, params):
    """C_T of one rotor, eq. (21): at the current rotor speed, so its limits (32) are limits on T / Omega^2."""
    return thrust / (params.air_density * params.disc_area_ft2 * (rotor_speed * params.rotor_radius_ft) ** 2)


def thrust_for_coefficient(coefficient, rotor_speed, params):
    """The thrust of one rotor (lb) at a thrust coefficient, eq. (21) solved for T."""
    return coefficient * params.air_density * params.disc_area_ft2 * (rotor_speed * params.rotor_radius_ft) ** 2


def rotor_state(u, w, q, thrust, cyclic, nacelle, rotor_speed, params, induced_ratio=None,
                evaluation=DIRECT) -> RotorState:
    """Inflow and power of each rotor (both alike) at body velocities u, w (ft/s), pitch rate q.

    ``thrust`` is of one rotor (lb), ``cyclic`` beta and ``nacelle`` i_n in rad.
    ``induced_ratio`` may be given (an optimizer's algebraic variable), else it
    is solved here, directly or as ``evaluation`` (expansion.py) says.
    """
    tilt = nacelle - cyclic
    lever = params.mast_length_ft
    u_pivot, w_pivot = u - q * params.pivot_above_ft, w + q * params.pivot_aft_ft
    climb = u_pivot * ca.cos(tilt) - w_pivot * ca.sin(tilt) - q * lever * ca.sin(cyclic)  # (12)
    tangential = u_pivot * ca.sin(tilt) + w_pivot * ca.cos(tilt) - q * lever * ca.cos(cyclic)  # (13)
    rho, area = params.air_density, params.disc_area_ft2
    positive_thrust = ca.sqrt(thrust * thrust + THRUST_FLOOR_LB ** 2)
    v_h = ca.sqrt(positive_thrust / (2.0 * rho * area))  # (14)
    uc, ut = climb / v_h, tangential / v_h  # (15)
    v = induced_velocity_ratio(uc, ut, evaluation) if induced_ratio is None else induced_ratio
    tip_speed = rotor_speed * params.rotor_radius_ft
    ct = thrust_coefficient(thrust, rotor_speed, params)  # (21)
    mu = tangential / tip_speed  # (22)
    momentum = ct * ca.sqrt(positive_thrust / (rho * area * tip_speed ** 2) / 2.0)
    profile = params.solidity * blade_drag_coefficient(ct, params) * (1.0 + ADVANCE_RATIO_COEFFICIENT * mu * mu) / 8.0
    induced = params.k_ind * params.ground_effect_factor * v
    cp = momentum * (induced + uc) + profile  # (20)
    scale = (2.0 / params.eta_p) * rho * area * tip_speed ** 3
    power = scale * cp  # (19), both rotors
    # the terms of (20) as powers, for reports only (an optimizer's Functions leave them out)
    parts = (scale * momentum * induced, scale * momentum * uc, scale * profile)
    return RotorState(climb, tangential, v_h, v, v * v_h, ct, mu, cp, power, *parts)


def power_available(time_since_failure, power_before_failure_hp, params):
    """Eq. (18): total engine power decaying from the all-engine value to P_OEI (ft lb/s)."""
    p_oei = params.p_oei_hp * HP_TO_FT_LB_S
    return (power_before_failure_hp * HP_TO_FT_LB_S - p_oei) * ca.exp(-time_since_failure / params.power_decay_time_s) \
        + p_oei
