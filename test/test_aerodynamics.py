import casadi as ca
import numpy as np

from tiltrotor_advisor.model.aerodynamics import airframe, slipstream_area, slipstream_area_as_printed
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
