import numpy as np

from spec import HP_FT_LB_S as HP_TO_FT_LB_S

STATES = [
    ([2.0, 60.0, 0.05, 0.01, 61.0, 10.0, 400.0], [7000.0, 0.5, np.radians(70)]),  # climb-out
    ([0.0, 0.0, 0.0, 0.0, 61.68, 0.0, 0.0], [7300.0, 0.0, np.radians(90)]),  # hover, zero airspeed
    ([8.0, 30.0, -0.1, -0.05, 50.0, 5.0, 700.0], [5000.0, -2.0, np.radians(95)]),  # flare, slip stream on
    ([1.0, 200.0, 0.02, 0.0, 55.0, 100.0, 0.0], [2000.0, 1.0, np.radians(10)]),
]


def test_casadi_derivatives_agree_with_finite_differences(xv15, params):
    p = params.as_vector()
    for state, control in STATES:
        jac_x, jac_u = (np.array(j) for j in xv15.jacobians(state, control, 1500 * HP_TO_FT_LB_S, p))
        f = lambda s, c: np.array(xv15.derivative(s, c, 1500 * HP_TO_FT_LB_S, p)).ravel()
        for jac, vector, other, is_state in [(jac_x, state, control, True), (jac_u, control, state, False)]:
            for i in range(len(vector)):
                step = 1e-6 * max(1.0, abs(vector[i]))
                plus, minus = np.array(vector, float), np.array(vector, float)
                plus[i] += step
                minus[i] -= step
                fd = ((f(plus, other) - f(minus, other)) if is_state else (f(other, plus) - f(other, minus))) \
                    / (2 * step)
                np.testing.assert_allclose(jac[:, i], fd, rtol=2e-5, atol=2e-6 * (1 + np.abs(fd).max()))


def test_derivatives_are_finite_at_brake_release(xv15, params):
    jac_x, jac_u = xv15.jacobians([0, 0, 0, 0, 61.68, 0, 0], [7000.0, 0.0, np.radians(70)], 2000 * 550,
                                  params.as_vector())
    assert np.all(np.isfinite(np.array(jac_x))) and np.all(np.isfinite(np.array(jac_u)))


def test_kinematics_and_rotor_speed_equation(xv15, params):
    state = [3.0, 70.0, 0.1, 0.0, 61.68, 20.0, 0.0]
    control = [6000.0, 0.0, np.radians(80)]
    d = xv15.evaluate(state, control, 1250.0, params)
    out = xv15.evaluate_outputs(state, control, params)
    assert np.isclose(d[5], 70 * np.sin(0.1) - 3 * np.cos(0.1))  # (6)
    assert np.isclose(d[6], 70 * np.cos(0.1) + 3 * np.sin(0.1))  # (7)
    expected = (1250 * 550 - out["power_required"]) / (params.rotor_inertia * 61.68)  # (5)
    assert np.isclose(d[4], expected)
    assert np.isclose(out["flight_path_angle"], np.arctan2(d[5], d[6]))  # (9) corrected
