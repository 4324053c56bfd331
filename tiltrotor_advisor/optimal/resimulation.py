"""Independent check of an optimal trajectory: fly its controls with an adaptive integrator.

The optimal control history (rates piecewise constant for ``radau``, control
values piecewise constant for ``paper``) is integrated by CVODES (BDF,
relative and absolute tolerance 1e-10) from the same initial state, interval
after interval without ever resetting to the optimizer's states, and compared
with the optimizer's states at the mesh points.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from .ode import AUGMENTED, N_STATES, SCALE, TakeoffOde, takeoff_ode


@lru_cache(maxsize=None)
def _interval_integrator(carry_controls: bool):
    """One interval in s in [0, 1]: p = [tau at start, interval length in tau, control input, P]."""
    ode = takeoff_ode()
    f = ode.rates if carry_controls else ode.values
    n_state = AUGMENTED if carry_controls else N_STATES
    n_p = TakeoffOde.N_PROBLEM_PARAMETERS
    y = ca.SX.sym("y", n_state)
    p = ca.SX.sym("p", 2 + 3 + n_p)
    s = ca.SX.sym("s")
    tau_start, length, control, P = p[0], p[1], p[2:5], p[5:]
    dy = f(y, control, tau_start + s * length, P)[0] * length
    return ca.integrator("interval", "cvodes", {"x": y, "p": p, "t": s, "ode": dy}, 0.0, 1.0,
                         {"abstol": 1e-10, "reltol": 1e-10, "max_num_steps": 20000})


def resimulate(transcription, values: list, parameters: np.ndarray) -> dict:
    """Largest deviation of the re-flown trajectory from the optimizer's, at the mesh points."""
    initial_bar = parameters[:AUGMENTED]
    P = parameters[AUGMENTED:]
    fractions, optimized = transcription.trajectory_bar(initial_bar, values)
    columns = transcription.interval_end_columns()
    tau_f = float(np.ravel(values[-1])[0])
    n = transcription.intervals
    length = tau_f / n
    radau = transcription.name == "radau"
    integrator = _interval_integrator(radau)
    y = initial_bar.copy() if radau else initial_bar[:N_STATES].copy()
    flown = [y * (SCALE if radau else SCALE[:N_STATES])]
    controls = transcription.interval_rates(initial_bar, values) if radau else values[1]
    for k in range(n):
        control = controls[:, k]
        y = np.array(integrator(x0=y, p=np.r_[k * length, length, control, P])["xf"]).ravel()
        flown.append(y * (SCALE if radau else SCALE[:N_STATES]))
    flown = np.array(flown).T
    reference = optimized[:, columns] * SCALE[:, None]
    reference = reference[:flown.shape[0]]
    deviation = np.abs(flown - reference)
    return {
        "max_x_error_ft": float(deviation[6].max()),
        "max_h_error_ft": float(deviation[5].max()),
        "max_speed_error_ft_s": float(np.hypot(deviation[0], deviation[1]).max()),
        "max_pitch_error_deg": float(np.degrees(deviation[2].max())),
        "max_rotor_speed_error_rad_s": float(deviation[4].max()),
        "final_x_ft": float(flown[6, -1]),
        "final_h_ft": float(flown[5, -1]),
    }
