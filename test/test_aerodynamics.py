import casadi as ca
import numpy as np
import pytest

from tiltrotor_advisor.model.aerodynamics import (airframe, lift_drag_components, slipstream_area,
                                                  slipstream_area_as_printed, wind_axes_components)
from tiltrotor_advisor.model.parameters import Parameters

U, N = ca.SX.sym("u"), ca.SX.sym("n")
P = Parameters()
AREA = ca.Function("area", [U, N], [slipstream_area(U, N, P), slipstream_area_as_printed(U, N, P)])
S_SS_MAX = 2 * 0.9 * 12.5 * 5.225


def test_smoothed_download_area_matches_eq_a21_away_from_the_corners():
    for nacelle_deg in [65, 70, 80, 90, 95, 30, 45, 55]:
        for u in [0.0, 10.0, 30.0, 38.0, 45.0, 80.0]:
            smooth, printed = (float(v) for v in AREA(u, np.radians(nacelle_deg)))
            assert abs(smooth - printed) < 0.01 * S_SS_MAX, (nacelle_deg, u, smooth, printed)


def test_download_area_is_differentiable_at_the_corners():
    jac = ca.Function("j", [U, N], [ca.jacobian(slipstream_area(U, N, P), ca.vertcat(U, N))])
    for u, n in [(40.0, np.radians(70)), (10.0, np.radians(60)), (40.0, np.radians(60)), (10.0, np.radians(52))]:
        assert np.all(np.isfinite(np.array(jac(u, n))))


def test_tail_lift_flips_with_the_sign_of_the_angle_of_attack():
    w = ca.SX.sym("w")
    no_downwash = P.with_values(downwash_factor=0.0)
    air = airframe(100.0, w, 0.0, 0.0, 0.0, 0.0, 0.0, no_downwash)
    f = ca.Function("tail", [w], [air.tail_lift, air.tail_angle])
    for w_value in [2.0, 8.0, 30.0]:
        lift_up, angle_up = (float(x) for x in f(w_value))
        lift_down, angle_down = (float(x) for x in f(-w_value))
        assert angle_up == -angle_down and angle_up > 0
        assert lift_up > 0 > lift_down
        if w_value < 10:  # the linear range, where Table 5-I is odd (its stall is not, +15 vs -16 deg)
            q_s = 0.9 * 0.5 * P.air_density * (100.0 ** 2 + w_value ** 2) * P.tail_area_ft2
            assert abs(lift_up + lift_down) < 0.02 * q_s  # odd to within the fit error in C_L


def test_forces_vanish_smoothly_at_rest():
    state = ca.SX.sym("s", 3)
    air = airframe(state[0], state[1], state[2], 0.0, 0.0, np.radians(90), 0.0, P)
    f = ca.Function("f", [state], [ca.vertcat(air.force_x, air.force_z, air.moment),
                                   ca.jacobian(ca.vertcat(air.force_x, air.force_z, air.moment), state)])
    value, jac = f([0.0, 0.0, 0.0])
    assert np.all(np.isfinite(np.array(jac)))
    np.testing.assert_allclose(np.array(value).ravel(), 0.0, atol=1e-9)


def _surfaces(params, flow_angle_deg, speed_ft_s=200.0):
    """Airplane mode (no slip stream), no pitch rate: each surface's lift, drag and coefficient angle."""
    alpha = np.radians(flow_angle_deg)
    air = airframe(speed_ft_s * np.cos(alpha), speed_ft_s * np.sin(alpha), 0.0, 0.0, 0.1, 0.0, 0.0, params)
    return {name: float(getattr(air, name)) for name in ("wing_lift", "wing_drag", "wing_angle", "tail_lift",
                                                         "tail_drag", "tail_angle")}


@pytest.mark.parametrize("incidence, surface", [("wing_incidence_deg", "wing"), ("tail_incidence_deg", "tail")])
def test_a_surface_incidence_adds_to_its_flow_angle(incidence, surface):
    """MODEL.md (A7)-(A12): a = atan2(w, u) + alpha_0.  3 deg of incidence at a flow angle of 4 deg gives the
    coefficients, so the lift and drag, of 7 deg without incidence (no downwash, to keep the tail's flow the
    body's)."""
    no_downwash = P.with_values(downwash_factor=0.0)
    inclined = _surfaces(no_downwash.with_values(**{incidence: 3.0}), 4.0)
    steeper = _surfaces(no_downwash, 7.0)
    for part in ("lift", "drag", "angle"):
        name = f"{surface}_{part}"
        assert inclined[name] == pytest.approx(steeper[name], rel=1e-12), name
    level = _surfaces(no_downwash, 4.0)
    assert inclined[f"{surface}_angle"] == pytest.approx(level[f"{surface}_angle"] + np.radians(3.0), rel=1e-12)


def test_the_tail_drag_scales_with_its_factor():
    """tail_drag_factor 1 is GTRS Table 5-III's tail drag, 0 the paper's A1-A3 without it (docs/model.md)."""
    full = _surfaces(P, 5.0)["tail_drag"]
    assert full > 0
    assert _surfaces(P.with_values(tail_drag_factor=0.5), 5.0)["tail_drag"] == pytest.approx(0.5 * full, rel=1e-12)
    assert _surfaces(P.with_values(tail_drag_factor=0.0), 5.0)["tail_drag"] == 0.0


def test_eq_a21_as_printed_is_zero_outside_its_range():
    """(A21): no slipstream download below 60 deg of nacelle or at or above the critical speed, exactly."""
    for u, nacelle_deg in [(10.0, 30.0), (10.0, 59.0), (40.0, 80.0), (45.0, 90.0), (80.0, 70.0)]:
        assert float(AREA(u, np.radians(nacelle_deg))[1]) == 0.0, (u, nacelle_deg)
    assert float(AREA(10.0, np.radians(80.0))[1]) > 0.1 * S_SS_MAX  # and not zero inside it


def _pylons_and_spinners(params, u=100.0, w=-10.0, q=0.0, nacelle_deg=90.0, induced=24.0):
    air = airframe(u, w, q, 0.0, 0.0, np.radians(nacelle_deg), induced, params)
    return [float(v) for v in (air.pylon_force_x, air.pylon_force_z, air.spinner_force_x, air.spinner_force_z,
                               air.force_x, air.force_z, air.moment)]


def test_the_pylons_drag_is_table_4_xv_times_the_slip_stream_dynamic_pressure_along_that_flow():
    """CR-166537 at 60 kt (u 100.8, w -10.04 ft/s, induced 24.03 ft/s, nacelle 90): the slip stream (1.5 times
    the induced velocity, eq. A22) is u 100.8, w -46.09 ft/s, q 14.60 psf; D_PYINT is 13.5 ft^2 at mast 0."""
    x, z, *_ = _pylons_and_spinners(P, 100.8, -10.04, 0.0, 90.0, 24.0344)
    u, w = 100.8, -10.04 - 1.5 * 24.0344
    drag = 13.5 * 0.5 * P.air_density * (u * u + w * w)
    assert np.hypot(x, z) == pytest.approx(drag, rel=0.003)  # the spline is within 0.03 ft^2 of the table
    assert z / x == pytest.approx(w / u, rel=1e-9)  # along the slip-stream flow: aft and down
    assert x < 0 < z


def test_the_spinners_drag_blends_the_axial_and_the_cross_flow_area_by_sin_squared():
    """CR-166536 B-33: 1.0 ft^2 per rotor with the flow along the shaft, 5.5 ft^2 across it."""
    rho = P.air_density
    # hover, no wind: the flow through the disc is along the shaft
    *_, x, z, _, _, _ = _pylons_and_spinners(P, 0.0, 0.0, 0.0, 90.0, 50.0)
    assert np.hypot(x, z) == pytest.approx(2 * 1.0 * 0.5 * rho * 50.0 ** 2, rel=1e-6) and z > 0  # pushed down
    # airplane mode, level: the free stream along the shaft too; nacelle 90 at 100 ft/s with no inflow: across
    *_, x_axial, _, _, _, _ = _pylons_and_spinners(P, 100.0, 0.0, 0.0, 0.0, 0.0)
    *_, x_cross, _, _, _, _ = _pylons_and_spinners(P, 100.0, 0.0, 0.0, 90.0, 0.0)
    q = 0.5 * rho * 100.0 ** 2
    assert -x_axial == pytest.approx(2 * 1.0 * q, rel=1e-6) and -x_cross == pytest.approx(2 * 5.5 * q, rel=1e-6)
    # at 45 deg to the shaft: halfway
    *_, x_45, z_45, _, _, _ = _pylons_and_spinners(P, 100.0, 0.0, 0.0, 45.0, 0.0)
    assert np.hypot(x_45, z_45) == pytest.approx(2 * (1.0 + 4.5 * 0.5) * q, rel=1e-6)


def test_the_pylons_and_spinners_scale_with_their_factors_and_zero_gives_the_papers_airframe():
    full = _pylons_and_spinners(P)
    half = _pylons_and_spinners(P.with_values(pylon_drag_factor=0.5, spinner_drag_factor=0.5))
    none = _pylons_and_spinners(P.with_values(pylon_drag_factor=0.0, spinner_drag_factor=0.0))
    assert half[:4] == pytest.approx([0.5 * v for v in full[:4]], rel=1e-12)
    assert none[:4] == [0.0, 0.0, 0.0, 0.0]
    # and the airframe's totals carry them: force and moment (at the spindle and at the hub, 6.16 ft above)
    assert full[4] - none[4] == pytest.approx(full[0] + full[2], rel=1e-9)
    assert full[5] - none[5] == pytest.approx(full[1] + full[3], rel=1e-9)
    lever = (P.pivot_aft_ft * full[1] - P.pivot_above_ft * full[0]
             + P.pivot_aft_ft * full[3] - (P.pivot_above_ft + P.mast_length_ft) * full[2])
    assert full[6] - none[6] == pytest.approx(lever, rel=1e-9)


def test_the_airframe_drag_is_gtrs_within_10_percent_at_40_to_100_kt():
    """Issue 24: at GTRS's own state, with GTRS's flap-40 wing table, the airframe's drag (fuselage, wing, tail,
    pylons, spinners) against CR-166537's airframe and hub spinners, wind axes.  Measured: -1.8, -1.8, -1.7,
    -0.5 %; the pylons alone within 3 % in X, the spinners 4.5-12 % under."""
    from tiltrotor_advisor.analysis.validation_components import compare_gtrs_components
    rows = [r for r in compare_gtrs_components() if r.quantity == "airframe drag with the flap-40 wing table"]
    assert [r.condition for r in rows] == ["40 kt", "60 kt", "80 kt", "100 kt"]
    for row in rows:
        assert abs(row.model - row.data) < 0.10 * row.data, (row.condition, row.model, row.data)
        assert abs(row.model - row.data) < 0.02 * row.data, (row.condition, row.model, row.data)  # as measured
    pylons = [r for r in compare_gtrs_components() if r.quantity == "engine pylons X (forward)"]
    assert all(abs(r.model - r.data) < 0.03 * abs(r.data) for r in pylons)


@pytest.mark.parametrize("alpha_deg", [-30.0, 0.0, 12.0, 75.0])
def test_wind_axes_components_undo_lift_drag_components(alpha_deg):
    """Lift and drag to body axes (eqs. A1-A2) and back: the power breakdown and the validation read the
    pylons' and spinners' body-axis forces as lift and drag with the inverse."""
    cos_a, sin_a = np.cos(np.radians(alpha_deg)), np.sin(np.radians(alpha_deg))
    force_z, force_x = lift_drag_components(850.0, 120.0, cos_a, sin_a)
    assert np.allclose(wind_axes_components(force_x, force_z, cos_a, sin_a), (850.0, 120.0), atol=1e-9)
