"""The blade profile drag of eq. (20) fitted to the TM-86833 full-scale XV-15 rotor hover test (issue 17).

Run: .venv/bin/python bench/profile_drag_fit.py

Reads the test's curve fit (C_P/sigma against C_T/sigma, data/xv15/validation/), takes eq. (20) in hover with
K_ind = 1.10 (MODEL.md section 12; v = 1 in hover, f_G = 1), and prints, per test point, the c_d the test
implies; then fits a few forms of c_d(C_T/sigma) by least squares over C_T/sigma 0.03-0.18 (below 0.03 the
test's fit has an artefact, its README says) and prints their parameters, the largest and rms departure in
C_P/sigma and how many points fall within the test's +-0.0001.  The model's defaults (blade_cd,
blade_cd_stall_rise, blade_stall_width; docs/model.md) are the "exponential" row, rounded.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from tiltrotor_advisor.analysis.validation import read_csv
from tiltrotor_advisor.model.parameters import Parameters

K_IND = 1.10
FIT_FROM = 0.03
TOLERANCE = 1e-4  # the test fit's stated uncertainty in C_P/sigma
REFERENCE_LOADING = 0.15  # rotor.STALL_REFERENCE_LOADING


def softplus(z, width=0.01):
    return width * np.logaddexp(0.0, z / width)


FORMS = {
    "exponential": (lambda th, x: th[0] + th[1] * np.exp((x - REFERENCE_LOADING) / th[2]), [0.01, 0.01, 0.02]),
    "softplus squared": (lambda th, x: th[0] + th[1] * softplus(x - th[2], 0.02) ** 2, [0.01, 5.0, 0.1]),
    "softplus cubed": (lambda th, x: th[0] + th[1] * softplus(x - th[2]) ** 3, [0.01, 50.0, 0.1]),
    "quartic": (lambda th, x: np.polyval(th, x), [0.0, 0.0, 0.0, 0.0, 0.01]),
}


def main():
    sigma = Parameters().solidity
    points = [(float(e["ct_over_sigma"]), float(e["cp_over_sigma"]))
              for e in read_csv("tm86833_fig14c_rotor_hover_cp_vs_ct.csv")]
    print(f"sigma {sigma}, K_ind {K_IND}: the c_d each test point implies")
    for loading, cp in points:
        if loading > 0.0:
            induced = K_IND * (loading * sigma) ** 1.5 / math.sqrt(2.0)
            print(f"  C_T/sigma {loading:.2f}  C_P/sigma {cp:.5f}  c_d {8.0 * (cp * sigma - induced) / sigma:.4f}")
    x = np.array([p[0] for p in points if p[0] >= FIT_FROM])
    y = np.array([p[1] for p in points if p[0] >= FIT_FROM])
    print(f"\nfits over C_T/sigma {x.min():.2f}-{x.max():.2f} ({len(x)} points), departures in C_P/sigma")
    for name, (form, start) in FORMS.items():
        def cp_over_sigma(theta, form=form):
            return (K_IND * (x * sigma) ** 1.5 / math.sqrt(2.0) + sigma * form(theta, x) / 8.0) / sigma
        fit = least_squares(lambda theta: (cp_over_sigma(theta) - y) / TOLERANCE, start)
        departure = fit.fun * TOLERANCE
        print(f"  {name:17s} parameters {np.array2string(fit.x, precision=5)}  largest {np.abs(departure).max():.5f}"
              f"  rms {np.sqrt(np.mean(departure ** 2)):.5f}  within {int((np.abs(departure) <= TOLERANCE).sum())}"
              f" of {len(x)}")


if __name__ == "__main__":
    main()
