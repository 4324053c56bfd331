"""Inflow: momentum theory (eq. 16), the vortex-ring branch (eq. 17), and power (eqs. 19-21)."""

import casadi as ca
import numpy as np
import pytest

from tiltrotor_advisor.model import rotor

UC, UT = ca.SX.sym("uc"), ca.SX.sym("ut")
INFLOW = ca.Function("v", [UC, UT], [rotor.induced_velocity_ratio(UC, UT), rotor.momentum_inflow(UC, UT),
                                      rotor.vortex_ring_weight(UC, UT)])


def _v(uc, ut):
    return [float(x) for x in INFLOW(uc, ut)]


def test_hover_inflow_is_one():
    assert abs(_v(0.0, 0.0)[0] - 1.0) < 1e-14


def test_axial_climb_matches_the_closed_form():
    for uc in [0.1, 0.5, 1.0, 3.0]:
        assert abs(_v(uc, 0.0)[0] - (-uc / 2 + np.sqrt(uc * uc / 4 + 1))) < 1e-12


def test_momentum_inflow_satisfies_eq_16_over_the_flight_envelope():
    uc, ut = np.meshgrid(np.linspace(-0.95, 6, 60), np.linspace(0, 12, 50))
    v = np.array([_v(a, b)[1] for a, b in zip(uc.ravel(), ut.ravel())])
    residual = v ** 2 * ((uc.ravel() + v) ** 2 + ut.ravel() ** 2) - 1
    assert np.abs(residual).max() < 1e-10
    assert np.all(v > 0)


def test_vortex_ring_branch_is_used_inside_the_vortex_ring_state():
    v, _, weight = _v(-1.5, 0.0)
    assert weight > 0.999
    assert abs(v - (-1.5) * (0.373 * 2.25 - 1.991)) < 1e-6  # Johnson's eq. (17)
    v_out, _, weight_out = _v(-0.5, 0.0)
    assert weight_out < 1e-6
    assert abs(v_out - (0.25 + np.sqrt(0.0625 + 1))) < 1e-6


def test_inflow_is_continuous_through_the_vortex_ring_boundary():
    # from the flight side (Uc = -1 boundary) at every in-plane flow, and across the whole state for Ut >= 0.3
    for ut, low in [(0.0, -1.9), (0.3, -3.0), (0.6, -3.0), (1.2, -3.0)]:
        uc = np.linspace(low, -0.5, 4001)
        v = np.array([_v(a, ut)[0] for a in uc])
        assert np.all(np.isfinite(v))
        assert np.abs(np.diff(v)).max() < 0.005, ut  # steps of 0.0006 in Uc: no jump
    # both branches meet at Uc = -1 with v = (1 + sqrt 5) / 2
    assert abs(_v(-1.0, 0.0)[0] - (1 + 5 ** 0.5) / 2) < 5e-5  # Johnson's rounded coefficients give 1.618


def test_hover_power_at_13000_lb_is_near_the_xv15_anchor():
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.trim import trim
    result = trim(0.0, 0.0, 90.0, params=Parameters(weight_lb=13000))
    assert 1900 < result.power_required_hp < 2300  # XV15_DATA.md: about 2,100 rotor shp


def test_fast_descent_finds_the_windmill_brake_root():
    """Axial descent faster than 2 v_h: the root with Uc + v < 0, v = (-Uc - sqrt(Uc^2 - 4)) / 2."""
    for uc in [-2.5, -3.0, -5.0]:
        v = _v(uc, 0.0)[1]
        assert abs(v - (-uc - np.sqrt(uc * uc - 4)) / 2) < 1e-12, uc


def _implicit_derivatives():
    """dv/d(Uc, Ut) and d2v/d(Uc, Ut)^2 of the root of eq. (16) by the implicit-function theorem."""
    v, p = ca.SX.sym("v"), ca.SX.sym("p", 2)
    residual = rotor.momentum_residual(v, p[0], p[1])
    slope = ca.jacobian(residual, v)
    gradient = -ca.jacobian(residual, p) / slope
    along_root = ca.vertcat(gradient, ca.SX.eye(2))  # d(v, Uc, Ut)/d(Uc, Ut) on the root
    hessian = -ca.mtimes([along_root.T, ca.hessian(residual, ca.vertcat(v, p))[0], along_root]) / slope
    return ca.Function("implicit", [v, p], [gradient, hessian])


def test_polishing_a_converged_root_gives_its_derivatives():
    """The fast evaluation (expansion.py) differentiates POLISH_STEPS Newton steps from the recorded root:
    their gradient and Hessian are the root's own (implicit-function theorem) to 2e-10 and 7e-7 of their
    size over the envelope (measured 1.8e-10 and 6.1e-7, the worst at Uc = -0.95, Ut = 1)."""
    start, p = ca.SX.sym("start"), ca.SX.sym("p", 2)
    polished = rotor.newton_steps(start, p[0], p[1], rotor.POLISH_STEPS)
    derivatives = ca.Function("polished", [start, p], [ca.jacobian(polished, p), ca.hessian(polished, p)[0]])
    implicit = _implicit_derivatives()
    for uc in np.linspace(-0.95, 6, 15):
        for ut in np.linspace(0, 12, 13):
            root = _v(uc, ut)[1]
            (gradient, hessian), (exact_gradient, exact_hessian) = (
                [np.array(x) for x in f(root, [uc, ut])] for f in (derivatives, implicit))
            assert np.abs(gradient - exact_gradient.reshape(gradient.shape)).max() <= 2e-10 * np.abs(
                exact_gradient).max(), (uc, ut)
            assert np.abs(hessian - exact_hessian).max() <= 7e-7 * np.abs(exact_hessian).max(), (uc, ut)


def test_the_vortex_ring_blend_is_half_way_on_the_boundary_of_eq_17():
    """MODEL.md eq. (17): the vortex-ring state is (2 Uc + 3)^2 + Ut^2 < 1.  The blend weight is 1/2 on that
    boundary, about 1 inside it and about 0 outside, also with a tangential flow (Ut = 0.6 here)."""
    tangential = 0.6
    on_boundary = (-3.0 + np.sqrt(1.0 - tangential ** 2)) / 2.0  # (2 Uc + 3)^2 = 1 - Ut^2
    weight = lambda uc, ut: float(rotor.vortex_ring_weight(uc, ut))  # noqa: E731
    assert weight(on_boundary, tangential) == pytest.approx(0.5, abs=1e-9)
    assert weight(on_boundary - 0.05, tangential) > 0.99  # nearer Uc = -1.5, the middle of the state
    assert weight(on_boundary - 0.3, tangential) > 0.99
    assert weight(on_boundary + 0.05, tangential) < 0.01  # outside: a slower descent
    assert weight(on_boundary, tangential + 0.2) < 0.01  # outside: more tangential flow


def test_the_profile_term_of_eq_20_uses_the_blade_loading_drag_of_docs_model_md():
    """Eq. (20)'s sigma c_d (1 + 4.7 mu^2) / 8 with c_d = 0.00975 + 0.0104 exp((C_T/sigma - 0.15) / 0.0235)
    (issue 17: fitted to TM-86833; the numbers written here, not read from the code under test)."""
    import math
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.rotor import rotor_state
    params = Parameters()
    rho, radius, omega, sigma = 0.0023769, 12.5, 61.68, 0.089
    area, tip = math.pi * radius ** 2, omega * radius
    for loading, forward_ft_s in ((0.08, 0.0), (0.15, 0.0), (0.17, 0.0), (0.10, 100.0)):
        thrust = loading * sigma * rho * area * tip ** 2
        state = rotor_state(forward_ft_s, 0.0, 0.0, thrust, 0.0, math.pi / 2, omega, params)
        mu = forward_ft_s / tip
        c_d = 0.00975 + 0.0104 * math.exp((loading - 0.15) / 0.0235)
        expected = (2.0 / 0.95) * rho * area * tip ** 3 * sigma * c_d * (1.0 + 4.7 * mu * mu) / 8.0  # (19), (20)
        assert float(state.profile_power) == pytest.approx(expected, rel=1e-12), loading
