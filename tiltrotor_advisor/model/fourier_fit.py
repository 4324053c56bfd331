"""Smooth periodic fits of tabulated coefficients: truncated Fourier series in the flow angle.

A coefficient table over -180..180 deg is first joined by a periodic
shape-preserving (PCHIP) curve, which never overshoots between table points,
and that curve is then approximated in least squares by a Fourier series

    f(alpha) = a_0 + sum_k a_k cos(k alpha) + b_k sin(k alpha),   k = 1..K.

The series is exactly periodic and infinitely differentiable, and it is
evaluated from cos(alpha) and sin(alpha) alone by the angle-addition
recurrence, so the model never needs atan2 of the local velocity (whose
gradient is undefined at zero airspeed): cos(alpha) = u/V and
sin(alpha) = w/V come straight from the velocity components.  Only + and *
are used, so the same code evaluates numpy arrays and CasADi symbols.

A second argument (elevator, mast angle) enters through cubic-spline
interpolation between the tabulated columns, each column its own series.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import casadi as ca
from scipy.interpolate import CubicSpline, PchipInterpolator

DENSE_GRID_DEG = np.linspace(-180.0, 180.0, 1441)[:-1]  # quarter-degree samples of one period


def periodic_pchip(alpha_deg: np.ndarray, value: np.ndarray):
    """Periodic PCHIP through table points covering -180..180 deg (the 180 row duplicates -180)."""
    keep = alpha_deg < 180.0
    alpha, val = alpha_deg[keep], value[keep]
    curve = PchipInterpolator(np.r_[alpha - 360.0, alpha, alpha + 360.0], np.r_[val, val, val])
    return lambda a: curve((np.asarray(a) + 180.0) % 360.0 - 180.0)


def fourier_basis(cos_alpha, sin_alpha, harmonics: int) -> list:
    """[1, cos a, sin a, cos 2a, sin 2a, ...] by the angle-addition recurrence."""
    basis = [cos_alpha * 0.0 + 1.0]
    c_k, s_k = cos_alpha, sin_alpha
    for _ in range(harmonics):
        basis += [c_k, s_k]
        c_k, s_k = c_k * cos_alpha - s_k * sin_alpha, s_k * cos_alpha + c_k * sin_alpha
    return basis


def _design_matrix(alpha_deg: np.ndarray, harmonics: int) -> np.ndarray:
    radians = np.radians(alpha_deg)
    return np.array(fourier_basis(np.cos(radians), np.sin(radians), harmonics)).T


@dataclass(frozen=True)
class FourierFit:
    """f(alpha) = sum_k coefficients[k] * basis_k(alpha)."""

    coefficients: np.ndarray  # (2K+1,)
    label: str = ""

    @property
    def harmonics(self) -> int:
        return (len(self.coefficients) - 1) // 2

    def __call__(self, cos_alpha, sin_alpha, basis=None):
        basis = basis if basis is not None else fourier_basis(cos_alpha, sin_alpha, self.harmonics)
        return _dot(self.coefficients, basis)

    def expansion(self, basis) -> tuple:
        """f and its first and second derivatives in (cos alpha, sin alpha) = (c, s), from ``basis``.

        With z = c + i s the basis is [1, Re z, Im z, Re z^2, ...], so
        f = Re F(z), F(z) = sum_k (a_k - i b_k) z^k, a polynomial: f_c = Re F',
        f_s = -Im F', f_cc = -f_ss = Re F'', f_cs = -Im F''.  Returned:
        (f, Re F', Im F', Re F'', Im F'').
        """
        return tuple(_dot(row, basis) for row in _derivative_rows(self.coefficients))

    def at_degrees(self, alpha_deg):
        """Numeric evaluation at angles in degrees (numpy)."""
        radians = np.radians(np.asarray(alpha_deg, dtype=float))
        return self(np.cos(radians), np.sin(radians))


class CubicSplineBasis:
    """Cardinal not-a-knot cubic splines on nodes: B_j(node_i) = delta_ij, C2 between the nodes.

    Evaluated piece by piece (CasADi if_else for symbols, numpy otherwise), so
    it serves both the optimizer and plots.  Outside the nodes the end cubics
    extend smoothly.
    """

    def __init__(self, nodes: np.ndarray):
        self.nodes = np.asarray(nodes, dtype=float)
        identity = np.eye(len(self.nodes))
        self._pieces = [CubicSpline(self.nodes, identity[j], bc_type="not-a-knot").c for j in range(len(self.nodes))]

    def __call__(self, y) -> list:
        return [self._evaluate(c, y) for c in self._pieces]

    def combined(self, values, y):
        """sum_j values_j B_j(y), as one piecewise cubic: the pieces' coefficients are combined first, so a
        spline through n nodes costs n pieces, not the n x n of summing its basis (the same function)."""
        return self._evaluate(sum(float(v) * c for v, c in zip(values, self._pieces)), y)

    def _evaluate(self, c, y):
        breaks = self.nodes  # c: (4, n_pieces), polynomial in (y - breaks[piece])
        polys = [((float(c[0, i]) * (y - breaks[i]) + float(c[1, i])) * (y - breaks[i]) + float(c[2, i]))
                 * (y - breaks[i]) + float(c[3, i]) for i in range(c.shape[1])]
        return _piecewise(y, breaks[1:-1], polys)


@lru_cache(maxsize=None)
def _derivative_rows_cached(coefficients: tuple) -> tuple:
    c = np.asarray(coefficients)
    harmonics = (len(c) - 1) // 2
    a, b = np.r_[c[0], c[1::2]], np.r_[0.0, c[2::2]]  # a_k, b_k for k = 0..K

    def cos_index(j):  # position of Re z^j in the basis
        return 0 if j == 0 else 2 * j - 1

    rows = np.zeros((5, len(c)))
    rows[0] = c
    for k in range(1, harmonics + 1):
        for order, (re_row, im_row) in ((1, (1, 2)), (2, (3, 4))):
            j = k - order
            if j < 0:
                continue
            factor = k if order == 1 else k * (k - 1)
            # (a - i b)(Re z^j + i Im z^j) = (a Re + b Im) + i (a Im - b Re)
            rows[re_row, cos_index(j)] += factor * a[k]
            rows[im_row, cos_index(j)] -= factor * b[k]
            if j > 0:
                rows[re_row, 2 * j] += factor * b[k]
                rows[im_row, 2 * j] += factor * a[k]
    return tuple(map(tuple, rows))


def _derivative_rows(coefficients: np.ndarray) -> list:
    return [np.array(row) for row in _derivative_rows_cached(tuple(float(v) for v in coefficients))]


def _dot(coefficients, basis):
    return sum(float(c) * b for c, b in zip(coefficients, basis) if c != 0.0)


def _piecewise(y, inner_breaks, polys):
    if isinstance(y, (ca.SX, ca.MX)):
        result = polys[-1]
        for brk, poly in zip(reversed(inner_breaks), reversed(polys[:-1])):
            result = ca.if_else(y < float(brk), poly, result)
        return result
    index = np.searchsorted(inner_breaks, np.asarray(y), side="right")
    return np.choose(index, [np.broadcast_to(p, np.shape(index)) for p in polys])


@dataclass(frozen=True)
class FourierSurface:
    """f(alpha, y) = sum_j B_j(y) f_j(alpha): Fourier in alpha, cubic spline across the tabulated y."""

    columns: tuple  # FourierFit per spline node
    basis: CubicSplineBasis
    label: str = ""

    def __call__(self, cos_alpha, sin_alpha, y):
        shared = fourier_basis(cos_alpha, sin_alpha, self.columns[0].harmonics)
        return self.combine([column(cos_alpha, sin_alpha, shared) for column in self.columns], y)

    def combine(self, column_values, y):
        """The surface at y from the values of its columns (at one alpha)."""
        return sum(w * v for w, v in zip(self.basis(y), column_values))

    def at_degrees(self, alpha_deg, y):
        radians = np.radians(np.asarray(alpha_deg, dtype=float))
        return self(np.cos(radians), np.sin(radians), y)


def fit_series(dense_value: np.ndarray, harmonics: int) -> np.ndarray:
    """Least-squares Fourier coefficients of samples on DENSE_GRID_DEG."""
    matrix = _design_matrix(DENSE_GRID_DEG, harmonics)
    coefficients, *_ = np.linalg.lstsq(matrix, dense_value, rcond=None)
    return coefficients


def fit_curve(alpha_deg: np.ndarray, value: np.ndarray, harmonics: int, label: str = "") -> FourierFit:
    """Fourier fit of a full-range table, through its periodic PCHIP."""
    dense = periodic_pchip(alpha_deg, value)(DENSE_GRID_DEG)
    return FourierFit(fit_series(dense, harmonics), label=label)


def fit_surface(dense_columns: list[np.ndarray], y_values: np.ndarray, harmonics: int, mirror: bool = False,
                label: str = "") -> FourierSurface:
    """One Fourier fit per tabulated y; with ``mirror`` the table is reflected to be even about y = 0."""
    y_values = np.asarray(y_values, dtype=float)
    columns = [FourierFit(fit_series(c, harmonics), label) for c in dense_columns]
    if mirror:
        assert y_values[0] == 0.0, "a mirrored table must start at y = 0"
        y_values = np.r_[-y_values[:0:-1], y_values]
        columns = columns[:0:-1] + columns
    return FourierSurface(tuple(columns), CubicSplineBasis(y_values), label)
