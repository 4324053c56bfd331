"""Smooth full-range fits of the XV-15 GTRS coefficient tables (flap 20 deg).

What is fitted, and how (docs/model.md says why):

* fuselage L/q, D/q, M/q, tail C_D and the helicopter-mode (mast 0) wing
  C_L, C_D: full-range tables, periodic PCHIP then a Fourier series;
* airplane-mode (mast 90) wing C_L, C_D: the table is only -100..40 deg
  (C_D -70..40), so outside it the curve blends (5 deg sigmoid) to the
  flat-plate post-stall form C_L = A sin 2a, C_D = C_D0 + C_D90 sin^2 a,
  odd about 0 and 180 deg, before the Fourier fit;
* wing C_L, C_D at a nacelle angle: the two tables blended linearly in mast
  angle as the GTRS interpolates its columns (the weight smoothly clamped at
  the helicopter end, see ``airplane_weight``);
* wing C_m against nacelle angle (Table 4-VIII) and the pylons' interference
  drag area (Table 4-XV): not-a-knot cubic splines in mast fraction, reflected so
  they are even about the helicopter mode;
* tail C_L against alpha and elevator (Table 5-I) and the downwash at the tail
  against wing alpha and mast angle (Tables 4-V): Fourier in alpha with each
  column its own series, joined by a cubic spline across the columns.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import PchipInterpolator

from . import aero_tables
from .fourier_fit import (DENSE_GRID_DEG, CubicSplineBasis, FourierFit, FourierSurface, fit_curve, fit_series,
                          fit_surface, periodic_pchip)

HARMONICS = 48

# Post-stall flat-plate form for the airplane-mode wing outside its table (XV15_DATA.md ranges).
POST_STALL_LIFT_AMPLITUDE = 1.05
POST_STALL_DRAG_90 = 1.15
TABLE_EDGE_BLEND_DEG = 5.0  # width of the sigmoid that hands the table over to the post-stall form
TAIL_GAP_STEP_DEG = 2.0  # Table 5-I has no alpha between -12 and +8: the source means a straight line


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


def post_stall_wing(alpha_deg: np.ndarray, drag_at_zero_lift: float) -> tuple[np.ndarray, np.ndarray]:
    a = np.radians(alpha_deg)
    return (POST_STALL_LIFT_AMPLITUDE * np.sin(2.0 * a),
            drag_at_zero_lift + POST_STALL_DRAG_90 * np.sin(a) ** 2)


def _blend_to_post_stall(curve: aero_tables.Curve, post_stall: np.ndarray) -> np.ndarray:
    """Table inside its span, post-stall form outside, joined by sigmoids centred 3 deg past each end."""
    low, high = curve.span
    width = TABLE_EDGE_BLEND_DEG / 4.0  # 10-90 % in about 5 deg
    inside = (_sigmoid((high + 3.0 - DENSE_GRID_DEG) / width) * _sigmoid((DENSE_GRID_DEG - low + 3.0) / width))
    # held flat past its ends, where its weight is already ~0
    table = PchipInterpolator(curve.alpha_deg, curve.value)(np.clip(DENSE_GRID_DEG, low, high))
    return inside * table + (1.0 - inside) * post_stall


@dataclass(frozen=True)
class EvenSpline:
    """Cubic spline through values tabulated at mast fractions 0..1, reflected to be even about 0."""

    basis: CubicSplineBasis
    values: np.ndarray

    @classmethod
    def through(cls, y: np.ndarray, values: np.ndarray) -> "EvenSpline":
        return cls(CubicSplineBasis(np.r_[-y[:0:-1], y]), np.r_[values[:0:-1], values])

    def __call__(self, m):
        return self.basis.combined(self.values, m)


@dataclass(frozen=True)
class AeroCoefficients:
    fuselage_lift: FourierFit  # ft^2
    fuselage_drag: FourierFit  # ft^2
    fuselage_moment: FourierFit  # ft^3
    wing_lift_helicopter: FourierFit
    wing_drag_helicopter: FourierFit
    wing_lift_airplane: FourierFit
    wing_drag_airplane: FourierFit
    wing_moment: EvenSpline  # of mast fraction (90 - nacelle) / 90
    pylon_drag_area: EvenSpline  # ft^2, both pylons, of mast fraction
    tail_lift: FourierSurface  # second variable: elevator / 20 deg
    tail_drag: FourierFit
    downwash: FourierSurface  # deg; second variable: mast fraction, even


def airplane_weight(mast_fraction, softplus, width: float = 1.0 / 90.0):
    """Weight of the airplane-mode wing table: the mast fraction, smoothly clamped at 0 (1 deg wide).

    Between the tabulated mast angles the GTRS interpolates linearly; past the
    helicopter end (nacelle above 90 deg) the weight stays at about zero instead
    of extrapolating to a negative airplane share.
    """
    return width * softplus(mast_fraction / width)


def _tail_lift_dense(curve: aero_tables.Curve) -> np.ndarray:
    alpha, value = curve.alpha_deg, curve.value
    gap = (alpha > -12.0) & (alpha < 8.0)
    if not gap.any():
        fill = np.arange(-12.0 + TAIL_GAP_STEP_DEG, 8.0, TAIL_GAP_STEP_DEG)
        fill_values = np.interp(fill, alpha, value)
        order = np.argsort(np.r_[alpha, fill])
        alpha, value = np.r_[alpha, fill][order], np.r_[value, fill_values][order]
    return periodic_pchip(alpha, value)(DENSE_GRID_DEG)


def _downwash_dense(curve: aero_tables.Curve) -> np.ndarray:
    alpha = np.r_[-180.0, curve.alpha_deg, 180.0]
    value = np.r_[0.0, curve.value, 0.0]
    return periodic_pchip(alpha, value)(DENSE_GRID_DEG)


@lru_cache(maxsize=None)
def xv15_coefficients(harmonics: int = HARMONICS) -> AeroCoefficients:
    fus = {c: fit_curve(*_xy(aero_tables.fuselage(c)), harmonics, f"fuselage {c}")
           for c in ("lift_per_q_ft2", "drag_per_q_ft2", "moment_per_q_ft3")}
    heli_cl, heli_cd = aero_tables.wing("CL", 0.0), aero_tables.wing("CD", 0.0)
    air_cl, air_cd = aero_tables.wing("CL", 90.0), aero_tables.wing("CD", 90.0)
    post_cl, post_cd = post_stall_wing(DENSE_GRID_DEG, float(air_cd.value.min()))
    mast, cm = aero_tables.wing_moment()
    pylon_mast, pylon_area = aero_tables.pylon_drag()
    on_helicopter_side = pylon_mast >= 0.0  # the -5 deg row repeats the 0 deg row, which the reflection gives
    elevators, tail_curves = aero_tables.tail_lift()
    masts, downwash_curves = aero_tables.downwash()
    return AeroCoefficients(
        fuselage_lift=fus["lift_per_q_ft2"],
        fuselage_drag=fus["drag_per_q_ft2"],
        fuselage_moment=fus["moment_per_q_ft3"],
        wing_lift_helicopter=fit_curve(*_xy(heli_cl), harmonics, "wing CL helicopter"),
        wing_drag_helicopter=fit_curve(*_xy(heli_cd), harmonics, "wing CD helicopter"),
        wing_lift_airplane=FourierFit(fit_series(_blend_to_post_stall(air_cl, post_cl), harmonics),
                                      label="wing CL airplane"),
        wing_drag_airplane=FourierFit(fit_series(_blend_to_post_stall(air_cd, post_cd), harmonics),
                                      label="wing CD airplane"),
        wing_moment=EvenSpline.through(mast / 90.0, cm),
        pylon_drag_area=EvenSpline.through(pylon_mast[on_helicopter_side] / 90.0, pylon_area[on_helicopter_side]),
        tail_lift=fit_surface([_tail_lift_dense(c) for c in tail_curves], elevators / 20.0, harmonics,
                              label="tail CL"),
        tail_drag=fit_curve(*_xy(aero_tables.tail_drag()), harmonics, "tail CD"),
        downwash=fit_surface([_downwash_dense(c) for c in downwash_curves], masts / 90.0, harmonics,
                             mirror=True, label="downwash"),
    )


def _xy(curve: aero_tables.Curve):
    return curve.alpha_deg, curve.value
