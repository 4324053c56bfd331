"""Independent re-flight of an optimal trajectory: fly its controls with an integrator of its own.

The optimal control history (rates piecewise constant for ``radau``, control values piecewise constant for
``paper``) is integrated from the same initial state, interval after interval without ever resetting to the
optimizer's states, and compared with the optimizer's states at the mesh points.  Two integrators
(INTEGRATORS): ``cvodes``, CVODES (BDF, relative and absolute tolerance 1e-10), the reference; ``rk4``, the
classical Runge-Kutta scheme with RK4_STEPS fixed steps per interval on the compiled ODE, for the answers that
must come in time (what-ifs, re-plans, plans, sweeps).  On the nominal CTO and RTO the two agree
within 1e-4 ft (test_verification.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from .ode import AUGMENTED, N_CONTROLS, N_STATES, SCALE, SECONDS_PER_TAU, TakeoffOde, takeoff_ode

INTEGRATORS = ("cvodes", "rk4")
RK4_STEPS = 8  # per mesh interval: 0.03-0.3 s steps on the production mesh


@lru_cache(maxsize=None)
def _interval_integrator(carry_controls: bool, method: str = "cvodes"):
    """One interval in s in [0, 1]: p = [tau at start, interval length in tau, control input, P].

    CVODES integrates the ODE's symbolic form (its Newton steps need the ODE's Jacobian); RK4 needs none, so
    it calls the compiled evaluator of the same ODE (ode.evaluator: the ODE's 12,000 instructions as C, not
    CasADi's virtual machine), which makes the re-flight several times faster for the same numbers."""
    if method not in INTEGRATORS:
        raise ValueError(f"integrator {method!r} is not one of {', '.join(INTEGRATORS)}")
    ode = takeoff_ode()
    form = "rates" if carry_controls else "values"
    n_state = AUGMENTED if carry_controls else N_STATES
    n_p = TakeoffOde.N_PROBLEM_PARAMETERS
    symbol = ca.SX.sym if method == "cvodes" else ca.MX.sym
    f = getattr(ode, form) if method == "cvodes" else ode.evaluator(form)
    y = symbol("y", n_state)
    p = symbol("p", 2 + N_CONTROLS + n_p)
    s = symbol("s")
    tau_start, length, control, P = p[0], p[1], p[2:2 + N_CONTROLS], p[2 + N_CONTROLS:]
    dy = f(y, control, tau_start + s * length, P)[0] * length
    options = ({"abstol": 1e-10, "reltol": 1e-10, "max_num_steps": 20000} if method == "cvodes"
               else {"number_of_finite_elements": RK4_STEPS})
    return ca.integrator(f"interval_{method}", "cvodes" if method == "cvodes" else "rk",
                         {"x": y, "p": p, "t": s, "ode": dy}, 0.0, 1.0, options)


@dataclass
class Reflight:
    """The controls flown again: physical states at the mesh points, the optimizer's and the re-flown."""

    times_s: np.ndarray  # the mesh points' times
    flown: np.ndarray  # (AUGMENTED or N_STATES rows, mesh points): the controls carried as states for radau
    optimized: np.ndarray  # the optimizer's, all AUGMENTED rows (for paper the controls of the interval ahead)
    control_rates: np.ndarray | None  # radau: the scaled control rates per tau of every interval, else None

    def deviations(self) -> dict:
        """Largest deviation of the re-flown trajectory from the optimizer's (`resimulation` of solve --json)."""
        deviation = np.abs(self.flown - self.optimized[:self.flown.shape[0]])
        return {
            "max_x_error_ft": float(deviation[6].max()),
            "max_h_error_ft": float(deviation[5].max()),
            "max_speed_error_ft_s": float(np.hypot(deviation[0], deviation[1]).max()),
            "max_pitch_error_deg": float(np.degrees(deviation[2].max())),
            "max_rotor_speed_error_rad_s": float(deviation[4].max()),
            "final_x_ft": float(self.flown[6, -1]),
            "final_h_ft": float(self.flown[5, -1]),
        }


def reflight(transcription, values: list, parameters: np.ndarray, method: str = "cvodes") -> Reflight:
    """Fly the optimal controls of ``values`` (the unpacked NLP variables) again with ``method``."""
    initial_bar = parameters[:AUGMENTED]
    P = parameters[AUGMENTED:]
    _, optimized = transcription.trajectory_bar(initial_bar, values)
    columns = transcription.interval_end_columns()
    tau_f = float(np.ravel(values[-1])[0])
    n = transcription.intervals
    length = tau_f / n
    radau = transcription.name == "radau"
    integrator = _interval_integrator(radau, method)
    scale = SCALE if radau else SCALE[:N_STATES]
    y = initial_bar.copy() if radau else initial_bar[:N_STATES].copy()
    flown = [y * scale]
    controls = transcription.interval_rates(initial_bar, values) if radau else values[1]
    for k in range(n):
        y = np.array(integrator(x0=y, p=np.r_[k * length, length, controls[:, k], P])["xf"]).ravel()
        flown.append(y * scale)
    flown = np.array(flown).T
    reference = optimized[:, columns] * SCALE[:, None]
    times = np.arange(n + 1) * length * SECONDS_PER_TAU
    return Reflight(times, flown, reference, controls if radau else None)


def resimulate(transcription, values: list, parameters: np.ndarray, method: str = "cvodes") -> dict:
    """Largest deviation of the re-flown trajectory from the optimizer's, at the mesh points."""
    return reflight(transcription, values, parameters, method).deviations()
