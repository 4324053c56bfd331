"""The smooth fits against the GTRS table points, their smoothness and symmetry."""

import casadi as ca
import numpy as np
import pytest

from tiltrotor_advisor.model import aero_tables
from tiltrotor_advisor.model.aero_fits import xv15_coefficients

C = xv15_coefficients()


def _error(fit, curve, *y):
    return np.abs(fit.at_degrees(curve.alpha_deg, *y) - curve.value)


# bound on the largest error at a table point, in the table's own units (docs/model.md lists the measured values)
@pytest.mark.parametrize("fit, curve, bound", [
    (C.fuselage_lift, aero_tables.fuselage("lift_per_q_ft2"), 0.2),  # ft^2, of a 90 ft^2 range
    (C.fuselage_drag, aero_tables.fuselage("drag_per_q_ft2"), 0.3),
    (C.fuselage_moment, aero_tables.fuselage("moment_per_q_ft3"), 6.0),  # ft^3, of 1,110
    (C.wing_lift_helicopter, aero_tables.wing("CL", 0.0), 0.02),
    (C.wing_drag_helicopter, aero_tables.wing("CD", 0.0), 0.005),
    (C.wing_lift_airplane, aero_tables.wing("CL", 90.0), 0.06),  # largest at 40 deg where the post-stall blend starts
    (C.wing_drag_airplane, aero_tables.wing("CD", 90.0), 0.03),
    (C.tail_drag, aero_tables.tail_drag(), 0.003),
])
def test_one_dimensional_fits_stay_close_to_the_table(fit, curve, bound):
    assert _error(fit, curve).max() < bound


def test_airplane_wing_fit_is_close_inside_the_unstalled_range():
    curve = aero_tables.wing("CL", 90.0)
    inside = (curve.alpha_deg > -60) & (curve.alpha_deg < 36)
    assert _error(C.wing_lift_airplane, curve)[inside].max() < 0.02


def test_tail_lift_fit_at_every_elevator_column():
    elevators, curves = aero_tables.tail_lift()
    for elevator, curve in zip(elevators, curves):
        error = _error(C.tail_lift, curve, elevator / 20.0)
        assert error.max() < 0.09, elevator  # the one-degree spike of the table near -16 deg
        assert np.sqrt(np.mean(error ** 2)) < 0.03, elevator


def test_downwash_fit_at_every_mast_column():
    masts, curves = aero_tables.downwash()
    for mast, curve in zip(masts, curves):
        assert _error(C.downwash, curve, mast / 90.0).max() < 0.3, mast  # deg, of about 9 deg


def test_wing_moment_passes_through_the_table_and_is_even_about_helicopter_mode():
    mast, cm = aero_tables.wing_moment()
    np.testing.assert_allclose(C.wing_moment(mast / 90.0), cm, atol=1e-12)
    m = np.linspace(0.0, 0.06, 7)
    np.testing.assert_allclose(C.wing_moment(m), C.wing_moment(-m), atol=1e-12)


def test_fits_are_periodic_and_smooth_across_180_deg():
    a = ca.SX.sym("a")
    fits = [C.fuselage_lift, C.fuselage_moment, C.wing_lift_helicopter, C.wing_drag_airplane, C.tail_drag]
    values = ca.vertcat(*[f(ca.cos(a), ca.sin(a)) for f in fits])
    f = ca.Function("f", [a], [values, ca.jacobian(values, a)])
    plus, minus = f(np.pi - 1e-9), f(-np.pi + 1e-9)
    np.testing.assert_allclose(np.array(plus[0]), np.array(minus[0]), atol=1e-6)
    np.testing.assert_allclose(np.array(plus[1]), np.array(minus[1]), atol=1e-5)


def test_fits_have_continuous_slope_everywhere():
    alpha = np.radians(np.linspace(-180, 180, 36001))
    for fit in [C.wing_lift_helicopter, C.wing_lift_airplane, C.fuselage_moment]:
        value = fit(np.cos(alpha), np.sin(alpha))
        slope = np.diff(value) / np.diff(alpha)
        # a jump in slope would show as a jump between neighbouring difference quotients
        assert np.abs(np.diff(slope)).max() < 0.05 * np.abs(slope).max()


def test_tail_lift_is_odd_where_the_table_is():
    # Table 5-I at zero elevator is odd up to its printed stall asymmetries; the fit keeps exactly that much
    _, curves = aero_tables.tail_lift()
    table = curves[3]
    assert "elevator 0" in table.label
    lookup = dict(zip(table.alpha_deg, table.value))
    for alpha, value in lookup.items():
        if alpha > 0 and -alpha in lookup:
            table_asymmetry = abs(value + lookup[-alpha])
            fit_asymmetry = abs(C.tail_lift.at_degrees(alpha, 0.0) + C.tail_lift.at_degrees(-alpha, 0.0))
            assert fit_asymmetry <= table_asymmetry + 0.12, alpha
    small = np.linspace(0.5, 10, 20)  # the linear range: odd to within the fit error
    np.testing.assert_allclose(C.tail_lift.at_degrees(small, 0.0), -C.tail_lift.at_degrees(-small, 0.0), atol=0.02)
    assert np.all(C.tail_lift.at_degrees(small, 0.0) > 0)
