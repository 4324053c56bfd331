"""Airframe forces and pitching moment, eqs. (A1)-(A22) of MODEL.md section 4.

Each surface sees the local flow (body velocity plus pitch-rate terms).  Its
coefficient is evaluated at the flow angle plus the surface incidence, from
cos and sin of that angle; lift is resolved normal and drag along the local
flow angle itself (without incidence), as MODEL.md asks.  The tail also sees
the wing downwash (scaled by ``downwash_factor``) and carries its own drag
(``tail_drag_factor``); both factors at 0 give the paper's A1-A3.  The
engine pylons and the hub spinners, which the GTRS books apart from its
wing-pylon tables, carry drag of their own (``pylon_drag_factor``,
``spinner_drag_factor``; 0 gives the paper's A1-A3): docs/model.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from .aero_fits import airplane_weight, xv15_coefficients
from .expansion import DIRECT
from .parameters import aircraft_constants
from .smooth import sigmoid, smooth_norm, softplus

SPEED_FLOOR_FT_S = 0.01  # a flow speed of zero has no direction: below this the coefficients fade out with q
DOWNLOAD_NACELLE_CORNER_DEG = 56.0  # between the two zeros (52 and 60 deg) of the A21 bracket
DOWNLOAD_CORNER_WIDTH = 0.01  # softplus width on the bracket and on (u_cr - u)/u_cr


@dataclass
class Flow:
    """Local flow of one surface: dynamic pressure (lb/ft^2) and direction cosines of its angle."""

    dynamic_pressure: object
    cos_angle: object
    sin_angle: object


def local_flow(u, w, rho) -> Flow:
    speed = smooth_norm(u, w, SPEED_FLOOR_FT_S)
    return Flow(0.5 * rho * (u * u + w * w), u / speed, w / speed)


def rotated(flow: Flow, angle) -> Flow:
    """The flow with ``angle`` (rad) added to its angle: a surface's incidence, or the downwash taken off."""
    c, s = ca.cos(angle), ca.sin(angle)
    return Flow(flow.dynamic_pressure, flow.cos_angle * c - flow.sin_angle * s, flow.sin_angle * c + flow.cos_angle * s)


def slipstream_area(u, nacelle, params):
    """Wing area immersed in the rotor slip stream, eq. (A21), with its clamps made smooth.

    As printed: S = S_ss,max [sin(a i_n) + cos(b i_n)] (u_cr - u) / u_cr for
    i_n >= 60 deg and u < u_cr, else 0.  The bracket is zero at 60 deg (and again
    at 52 deg); a softplus replaces max(bracket, 0) and max((u_cr - u)/u_cr, 0),
    and a sigmoid at 56 deg, where the softplus is already ~0, removes the part
    below 52 deg.
    """
    bracket = ca.sin(params.download_shape_a * nacelle) + ca.cos(params.download_shape_b * nacelle)
    above_corner = sigmoid(nacelle - ca.pi / 180 * DOWNLOAD_NACELLE_CORNER_DEG, 0.5 * ca.pi / 180)
    slow = softplus((params.download_critical_speed - u) / params.download_critical_speed, DOWNLOAD_CORNER_WIDTH)
    s_max = 2.0 * params.slipstream_area_efficiency * params.rotor_radius_ft * params.wing_chord_ft
    return s_max * above_corner * softplus(bracket, DOWNLOAD_CORNER_WIDTH) * slow


def slipstream_area_as_printed(u, nacelle, params):
    """Eq. (A21) with its hard clamps, for tests and plots only."""
    bracket = ca.sin(params.download_shape_a * nacelle) + ca.cos(params.download_shape_b * nacelle)
    s_max = 2.0 * params.slipstream_area_efficiency * params.rotor_radius_ft * params.wing_chord_ft
    active = ca.logic_and(nacelle >= ca.pi / 3, u < params.download_critical_speed)
    u_cr = params.download_critical_speed
    return ca.if_else(active, s_max * bracket * (u_cr - u) / u_cr, 0.0)


@dataclass
class Airframe:
    """Aerodynamic force (body axes, lb) and moment (ft lb) with the parts worth reporting."""

    force_z: object  # A_z, eq. (A1), positive down
    force_x: object  # A_x, eq. (A2), positive forward
    moment: object  # M, eq. (A3), positive nose-up
    download: object  # vertical force of the slip-stream wing, lb, positive down
    slipstream_area: object  # S_wss, ft^2
    tail_angle: object  # rad, with downwash and incidence
    wing_angle: object  # rad, free-stream wing, with incidence
    tail_lift: object  # lb, normal to the local flow at the tail
    # each surface's lift (normal to its local flow) and drag (along it), lb: for power_breakdown.py
    fuselage_lift: object
    fuselage_drag: object
    wing_lift: object  # free-stream and slip-stream parts together
    wing_drag: object
    tail_drag: object
    # the engine pylons' and the hub spinners' drag, body x (forward) and z (down) components, lb
    pylon_force_x: object
    pylon_force_z: object
    spinner_force_x: object
    spinner_force_z: object


def lift_drag_components(lift, drag, cos_a, sin_a):
    """Body z (down) and x (forward) components of lift normal and drag along the flow."""
    return -lift * cos_a - drag * sin_a, lift * sin_a - drag * cos_a


def wind_axes_components(force_x, force_z, cos_a, sin_a):
    """Lift (normal to the flow) and drag (along it) of a body-axis force: the inverse of lift_drag_components."""
    return force_x * sin_a - force_z * cos_a, -(force_x * cos_a + force_z * sin_a)


def airframe(u, w, q, cyclic, stick_fraction, nacelle, induced_velocity, params, evaluation=DIRECT) -> Airframe:
    """Forces and moment; the coefficient fits evaluated as ``evaluation`` says (expansion.py)."""
    coefficients = xv15_coefficients()
    rho = params.air_density
    deg = ca.pi / 180.0
    # fuselage (A4)-(A6)
    fus = local_flow(u - q * params.fuselage_ac_above_ft, w + q * params.fuselage_ac_aft_ft, rho)
    lift_f, drag_f, moment_f = (fus.dynamic_pressure * value for value in evaluation.curves(
        (coefficients.fuselage_lift, coefficients.fuselage_drag, coefficients.fuselage_moment),
        fus.cos_angle, fus.sin_angle))
    # wing in free stream and in slip stream (A7)-(A11), (A21), (A22)
    tilt = nacelle - cyclic
    u_w, w_w = u - q * params.wing_ac_above_ft, w + q * params.wing_ac_aft_ft
    wfs = local_flow(u_w, w_w, rho)
    wss = local_flow(u_w + params.slipstream_velocity_factor * induced_velocity * ca.cos(tilt),
                     w_w - params.slipstream_velocity_factor * induced_velocity * ca.sin(tilt), rho)
    area_ss = slipstream_area(u, nacelle, params)
    area_fs = params.wing_area_ft2 - area_ss
    mast_fraction = (ca.pi / 2 - nacelle) / (ca.pi / 2)
    to_airplane = params.wing_blend_factor * airplane_weight(mast_fraction, softplus)

    def wing_coefficients(flow: Flow):
        incident = rotated(flow, params.wing_incidence_deg * deg)
        lift_h, lift_a, drag_h, drag_a = evaluation.curves(
            (coefficients.wing_lift_helicopter, coefficients.wing_lift_airplane,
             coefficients.wing_drag_helicopter, coefficients.wing_drag_airplane),
            incident.cos_angle, incident.sin_angle)
        return ((1 - to_airplane) * lift_h + to_airplane * lift_a,
                (1 - to_airplane) * drag_h + to_airplane * drag_a)

    cl_fs, cd_fs = wing_coefficients(wfs)
    cl_ss, cd_ss = wing_coefficients(wss)
    lift_wfs, drag_wfs = wfs.dynamic_pressure * area_fs * cl_fs, wfs.dynamic_pressure * area_fs * cd_fs
    lift_wss, drag_wss = wss.dynamic_pressure * area_ss * cl_ss, wss.dynamic_pressure * area_ss * cd_ss
    moment_w = (wfs.dynamic_pressure * area_fs + wss.dynamic_pressure * area_ss) * params.wing_chord_ft \
        * coefficients.wing_moment(mast_fraction)
    # horizontal stabilizer (A12), in the wing's downwash
    wing = rotated(wfs, params.wing_incidence_deg * deg)
    downwash = params.downwash_factor * deg * evaluation.surface(coefficients.downwash, wing.cos_angle,
                                                                 wing.sin_angle, mast_fraction)
    tail = rotated(local_flow(u - q * params.tail_ac_above_ft, w + q * params.tail_ac_aft_ft, rho), -downwash)
    incident = rotated(tail, params.tail_incidence_deg * deg)
    q_hs = params.tail_efficiency * tail.dynamic_pressure
    lift_hs = q_hs * params.tail_area_ft2 * evaluation.surface(coefficients.tail_lift, incident.cos_angle,
                                                               incident.sin_angle, stick_fraction)
    (drag_coefficient_hs,) = evaluation.curves((coefficients.tail_drag,), incident.cos_angle, incident.sin_angle)
    drag_hs = q_hs * params.tail_area_ft2 * params.tail_drag_factor * drag_coefficient_hs
    x_pylons, z_pylons, x_spinners, z_spinners = pylon_and_spinner_forces(u, w, q, tilt, nacelle, induced_velocity,
                                                                          mast_fraction, params)

    z_f, x_f = lift_drag_components(lift_f, drag_f, fus.cos_angle, fus.sin_angle)
    z_wfs, x_wfs = lift_drag_components(lift_wfs, drag_wfs, wfs.cos_angle, wfs.sin_angle)
    z_wss, x_wss = lift_drag_components(lift_wss, drag_wss, wss.cos_angle, wss.sin_angle)
    z_hs, x_hs = lift_drag_components(lift_hs, drag_hs, tail.cos_angle, tail.sin_angle)
    force_z = z_f + z_wfs + z_wss + z_hs + z_pylons + z_spinners  # (A1) and the pylons and spinners
    force_x = x_f + x_wfs + x_wss + x_hs + x_pylons + x_spinners  # (A2) and the pylons and spinners
    # (A3): a force (X, Z) at l behind and h above the c.g. gives l Z - h X
    moment = (moment_f + params.fuselage_ac_aft_ft * z_f - params.fuselage_ac_above_ft * x_f
              + moment_w + params.wing_ac_aft_ft * (z_wfs + z_wss) - params.wing_ac_above_ft * (x_wfs + x_wss)
              + params.tail_ac_aft_ft * z_hs - params.tail_ac_above_ft * x_hs
              + params.pivot_aft_ft * z_pylons - params.pivot_above_ft * x_pylons
              + hub_aft(nacelle, params) * z_spinners - hub_above(nacelle, params) * x_spinners)
    return Airframe(force_z, force_x, moment, z_wss, area_ss,
                    ca.atan2(incident.sin_angle, incident.cos_angle), ca.atan2(wing.sin_angle, wing.cos_angle), lift_hs,
                    lift_f, drag_f, lift_wfs + lift_wss, drag_wfs + drag_wss, drag_hs,
                    x_pylons, z_pylons, x_spinners, z_spinners)


def hub_aft(nacelle, params):
    """The rotor hub's distance behind the c.g. (ft): the conversion spindle's, less the mast's forward reach."""
    return params.pivot_aft_ft - params.mast_length_ft * ca.cos(nacelle)


def hub_above(nacelle, params):
    return params.pivot_above_ft + params.mast_length_ft * ca.sin(nacelle)


def pylon_and_spinner_forces(u, w, q, tilt, nacelle, induced_velocity, mast_fraction, params):
    """Body x and z (lb) of the drag of both engine pylons and of both hub spinners (docs/model.md).

    Pylons, CR-166536 eq. A-75: D = D_PYINT(beta_m) q_iw, the interference drag area of Table 4-XV times the
    dynamic pressure of the slip stream the wing tips sit in (the same flow as the slip-stream wing, eq. A22),
    along that flow, at the conversion spindle.  Spinners, CR-166536 B-33: drag areas of 5.5 ft^2 per rotor
    with the flow across the shaft and 1.0 ft^2 along it, blended by sin^2 of the flow's angle to the shaft
    (the cross-flow drag of a body of revolution), in the flow through the disc (free stream plus the induced
    velocity along the thrust), along that flow, at the hub.
    """
    coefficients = xv15_coefficients()
    rho = params.air_density
    eta = params.slipstream_velocity_factor
    u_p, w_p = u - q * params.pivot_above_ft, w + q * params.pivot_aft_ft
    pylons = local_flow(u_p + eta * induced_velocity * ca.cos(tilt), w_p - eta * induced_velocity * ca.sin(tilt), rho)
    drag_pylons = params.pylon_drag_factor * pylons.dynamic_pressure * coefficients.pylon_drag_area(mast_fraction)
    z_pylons, x_pylons = lift_drag_components(0.0, drag_pylons, pylons.cos_angle, pylons.sin_angle)
    u_h, w_h = u - q * hub_above(nacelle, params), w + q * hub_aft(nacelle, params)
    disc = local_flow(u_h + induced_velocity * ca.cos(tilt), w_h - induced_velocity * ca.sin(tilt), rho)
    across_shaft = disc.cos_angle * ca.sin(nacelle) + disc.sin_angle * ca.cos(nacelle)  # sin of the flow's angle
    constants = aircraft_constants()
    axial, cross = constants["SD_q_spinner_axial"], constants["SD_q_spinner"]
    drag_spinners = params.spinner_drag_factor * 2.0 * disc.dynamic_pressure * (
        axial + (cross - axial) * across_shaft * across_shaft)
    z_spinners, x_spinners = lift_drag_components(0.0, drag_spinners, disc.cos_angle, disc.sin_angle)
    return x_pylons, z_pylons, x_spinners, z_spinners
