"""An NLP whose costly part is one function evaluated point by point, differentiated by the chain rule.

Direct collocation evaluates the same ODE at many points; the rest of the
NLP (collocation sums, rate constraints, terminal conditions) is cheap.
Left to itself, CasADi differentiates such an MX problem as a whole: it
colours the full Jacobian and Hessian and pushes every colour through every
point.  Here each point's Jacobian and Hessian come instead from an SX
Function of that point alone (pointwise sparsity, no colours to share), and
only the cheap outer part is differentiated symbolically:

    g = G(w, E),   E_j = phi(z_j),   z = Z w + (terms in p)
    dg/dw  = G_w + G_E D Z,                      D = blockdiag(dphi/dz at z_j)
    d2L/dw2 = L_ww + (L_wE D Z + its transpose) + (D Z)' L_EE (D Z) + Z' blockdiag(H_j) Z,
    H_j = d2(nu_j' phi)/dz2 at z_j,              nu = dL/dE,  L = lam_f f + lam_g' g.

The values are exactly those of the composed problem; only the way the
derivatives are computed differs.  ``Pointwise`` may compute its Jacobian and
Hessian from a point recorded by ``first`` (expansion.py), since they are
only ever evaluated, never differentiated again.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Pointwise:
    """phi at one point z (with parameters P):

    value(z, P) -> phi;  first(z, P) -> (phi, point);
    jacobian(z, P, point) -> dphi/dz;  hessian(z, P, point, nu) -> d2(nu' phi)/dz2.
    """

    value: ca.Function
    first: ca.Function
    jacobian: ca.Function
    hessian: ca.Function

    @property
    def n_in(self) -> int:
        return self.value.size1_in(0)

    @property
    def n_out(self) -> int:
        return self.value.size1_out(0)


class Evaluation:
    """phi at the columns of ``inputs`` (MX, linear in the decision variables); ``outputs`` stands for them."""

    def __init__(self, pointwise: Pointwise, inputs: ca.MX, parameters: ca.MX, name: str):
        self.pointwise, self.inputs, self.parameters = pointwise, inputs, parameters
        self.n = int(inputs.shape[1])
        self.symbol = ca.MX.sym(name, pointwise.n_out * self.n)
        self.outputs = ca.reshape(self.symbol, pointwise.n_out, self.n)

    def _mapped(self, function: ca.Function, *extra):
        return function.map(self.n)(self.inputs, ca.repmat(self.parameters, 1, self.n), *extra)

    def value(self):
        return self._mapped(self.pointwise.value)

    def first(self):
        """(phi, the point the derivative Functions expand about) at every column."""
        return self._mapped(self.pointwise.first)

    def block_jacobian(self, point):
        return ca.diagcat(*ca.horzsplit(self._mapped(self.pointwise.jacobian, point), self.pointwise.n_in))

    def block_hessian(self, point, nu):
        return ca.diagcat(*ca.horzsplit(self._mapped(self.pointwise.hessian, point, nu), self.pointwise.n_in))


class CompositeNlp:
    """{x: w, p: p, f, g} with ``evaluations`` standing in f and g, and its derivative Functions for nlpsol."""

    def __init__(self, w: ca.MX, p: ca.MX, f: ca.MX, g: ca.MX, evaluations: list[Evaluation]):
        self.w, self.p, self.evaluations = w, p, evaluations
        self._symbols = [ev.symbol for ev in evaluations]
        E = ca.vertcat(*self._symbols)
        self._values = [ca.vec(ev.value()) for ev in evaluations]
        first = [ev.first() for ev in evaluations]
        points = [point for _, point in first]
        # d E_i / d w = D_i Z_i, one block per evaluation, so a derivative computes only the blocks it needs
        Zs = [self._constant_jacobian(ca.vec(ev.inputs)) for ev in evaluations]
        DZ = [ca.mtimes(ev.block_jacobian(point), Z_i) for ev, point, Z_i in zip(evaluations, points, Zs)]

        # f and g take their values from the first pass too: it costs more than the value alone, but IPOPT asks
        # for the Jacobian and the Hessian at the point whose g it has just accepted, and a memoized first pass
        # (compiled.py) then serves all three
        from_first = [ca.vec(value) for value, _ in first]
        self.f, self.g = self.substitute(f, g, values=from_first)
        self.nlp = {"x": w, "p": p, "f": self.f, "g": self.g}

        f_w, g_w = self.substitute(ca.jacobian(f, w), ca.jacobian(g, w), values=from_first)
        grad_f, jac_g = f_w, g_w
        for symbol, dz in zip(self._symbols, DZ):
            if ca.depends_on(f, symbol):
                grad_f = grad_f + ca.mtimes(self.substitute(ca.jacobian(f, symbol), values=from_first)[0], dz)
            if ca.depends_on(g, symbol):
                jac_g = jac_g + ca.mtimes(self.substitute(ca.jacobian(g, symbol), values=from_first)[0], dz)

        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
        lagrangian = lam_f * f + ca.dot(lam_g, g)
        grad_w, nu = ca.gradient(lagrangian, w), ca.gradient(lagrangian, E)
        L_ww, L_wE, L_EE, nu = self.substitute(ca.jacobian(grad_w, w), ca.jacobian(grad_w, E),
                                               ca.jacobian(nu, E), nu, free=(lam_f, lam_g), values=from_first)
        point_hessians, offset = [], 0
        for ev, point in zip(evaluations, points):
            size = ev.symbol.numel()
            nu_ev = ca.reshape(nu[offset:offset + size], ev.pointwise.n_out, ev.n)
            point_hessians.append(ev.block_hessian(point, nu_ev))
            offset += size
        DZ_all = ca.vertcat(*DZ)
        Z = ca.vertcat(*Zs)
        cross = ca.mtimes(L_wE, DZ_all)
        hessian = (L_ww + cross + cross.T + ca.mtimes([DZ_all.T, L_EE, DZ_all])
                   + ca.mtimes([Z.T, ca.diagcat(*point_hessians), Z]))
        self.options = {
            "grad_f": ca.Function("nlp_grad_f", [w, p], [self.f, ca.densify(grad_f)], ["x", "p"],
                                  ["f", "grad_f_x"]),  # IPOPT reads a dense gradient
            "jac_g": ca.Function("nlp_jac_g", [w, p], [self.g, jac_g], ["x", "p"], ["g", "jac_g_x"]),
            "hess_lag": ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [ca.triu(hessian)],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]),
        }

    def substitute(self, *expressions, free=(), values=None):
        """``expressions`` of (w, p, ``free`` symbols, evaluation outputs) as expressions without the outputs,
        which are ``values`` (default: the value Functions).

        Only the evaluations the expressions depend on are computed.
        """
        results = []
        for expression in expressions:
            outer = ca.Function("outer", [self.w, self.p, *free, *self._symbols], [expression])
            values_used = [value if ca.depends_on(expression, symbol) else ca.DM.zeros(value.shape)
                           for value, symbol in zip(values or self._values, self._symbols)]
            results.append(outer(self.w, self.p, *free, *values_used))
        return results

    def _constant_jacobian(self, inputs: ca.MX) -> ca.DM:
        """d inputs / d w, which must not depend on w or p (inputs linear in w)."""
        jacobian = ca.jacobian(inputs, self.w)
        if ca.depends_on(jacobian, ca.vertcat(self.w, self.p)):
            raise ValueError("evaluation inputs must be linear in the decision variables")
        value = ca.Function("dz_dw", [self.w, self.p], [jacobian])(np.zeros(self.w.shape), np.zeros(self.p.shape))
        return ca.DM(value)
