"""Smooth replacements for max, clamps and norms, so the optimizer never meets a kink.

All take CasADi symbols or floats (CasADi's own operators accept both).
"""

from __future__ import annotations

import casadi as ca


def softplus(x, width=1.0):
    """width * log(1 + exp(x / width)): a smooth max(x, 0), exact to within width*log(2) at 0."""
    z = x / width
    # log1p(exp(z)) = max(z, 0) + log1p(exp(-|z|)), written without a kink:
    return width * (ca.log1p(ca.exp(-ca.sqrt(z * z + 1e-12))) + 0.5 * (z + ca.sqrt(z * z + 1e-12)))


def sigmoid(x, width=1.0):
    """Smooth step from 0 to 1 around x = 0."""
    return 0.5 * (1.0 + ca.tanh(0.5 * x / width))


def smooth_norm(a, b, floor):
    """sqrt(a^2 + b^2 + floor^2): a speed that stays differentiable at rest."""
    return ca.sqrt(a * a + b * b + floor * floor)
