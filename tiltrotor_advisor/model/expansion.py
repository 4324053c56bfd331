"""How the model's two costly inner parts are evaluated: the coefficient fits and the inflow root.

``DIRECT`` evaluates them as written: every fit by its 48-harmonic series,
the momentum inflow by 12 Newton steps.  Trim, simulation and plots use it.

An optimizer needs the Hessian, and differentiating through those series
and Newton steps is most of its cost.  So the optimizer runs the same
equations twice per point:

1. ``Recording``: as DIRECT, and it records, in call order, each fit's value
   with its first and second derivatives in the direction cosines (c, s) of
   its flow angle, with c and s themselves, and each inflow root v_0.  This
   pass is never differentiated (composite_nlp.py only evaluates it).
2. ``Expanded(point)``: the pass that is differentiated.  Each fit becomes its
   second-order Taylor polynomial about the recorded (c_0, s_0), and each
   inflow three Newton steps from v_0.

At the point itself the Taylor polynomials carry the fit's value, gradient
and Hessian exactly (the series is a polynomial in c and s, fourier_fit.py),
and Newton steps from the converged root reproduce the root's value, its
gradient to 2e-10 and its Hessian to 7e-7 of their size (test_rotor.py; the
safeguard of the steps keeps them from being Newton's exactly).  The
optimizer therefore sees the value, gradient and Hessian of DIRECT to those
digits, at a fraction of the cost: no
derivative runs through the 48-harmonic recurrences or the 12 Newton steps.
"""

from __future__ import annotations

import casadi as ca

from .fourier_fit import fourier_basis


class Direct:
    def curves(self, fits, cos_alpha, sin_alpha) -> list:
        """Several fits of one flow angle, sharing one Fourier basis."""
        basis = fourier_basis(cos_alpha, sin_alpha, fits[0].harmonics)
        return [fit(cos_alpha, sin_alpha, basis) for fit in fits]

    def surface(self, surface, cos_alpha, sin_alpha, y):
        return surface.combine(self.curves(surface.columns, cos_alpha, sin_alpha), y)

    def root(self, solve, polish):
        """A root found by ``solve()``; ``polish(start)`` refines a start by Newton steps."""
        return solve()


DIRECT = Direct()


class Recording(Direct):
    def __init__(self):
        self.record = []

    def curves(self, fits, cos_alpha, sin_alpha) -> list:
        basis = fourier_basis(cos_alpha, sin_alpha, fits[0].harmonics)
        self.record += [cos_alpha, sin_alpha]
        values = []
        for fit in fits:
            expansion = fit.expansion(basis)
            self.record += list(expansion)
            values.append(expansion[0])
        return values

    def root(self, solve, polish):
        value = solve()
        self.record.append(value)
        return value

    def point(self):
        return ca.vertcat(*self.record)


class Expanded(Direct):
    def __init__(self, point):
        self.point = point
        self.used = 0

    def _take(self, n: int) -> list:
        if self.used + n > self.point.numel():
            raise ValueError("the expansion point is shorter than the recording: the two passes differ")
        taken = [self.point[self.used + i] for i in range(n)]
        self.used += n
        return taken

    def curves(self, fits, cos_alpha, sin_alpha) -> list:
        cos_0, sin_0 = self._take(2)
        dc, ds = cos_alpha - cos_0, sin_alpha - sin_0
        values = []
        for _ in fits:
            value, re_1, im_1, re_2, im_2 = self._take(5)
            values.append(value + re_1 * dc - im_1 * ds + 0.5 * re_2 * (dc * dc - ds * ds) - im_2 * dc * ds)
        return values

    def root(self, solve, polish):
        return polish(self._take(1)[0])

    def check_complete(self):
        if self.used != self.point.numel():
            raise ValueError("the expansion point is longer than the recording: the two passes differ")
