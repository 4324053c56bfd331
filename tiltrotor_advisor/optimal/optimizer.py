"""Minimum-runway continued (CTO) and rejected (RTO) takeoff after one engine failure.

The problems read as the paper states them (MODEL.md sections 7-10); how
the ODE is discretised lives in transcription.py.  A solver is built once per
(problem, transcription, mesh); the start of the optimisation, the weight and
every model parameter enter as NLP parameters and the governor and rate
limits as bounds, so a sweep or an on-line re-plan never rebuilds it.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from .composite_nlp import CompositeNlp
from ..model.units import GRAVITY_FT_S2, HP_TO_FT_LB_S, KNOT_TO_FT_S
from ..model.parameters import Parameters
from .resimulation import resimulate
from ..takeoff.procedure import InitialCondition
from .transcription import (AUGMENTED, N_STATES, SCALE, SECONDS_PER_TAU, ctbar_per_ct, make_transcription,
                            TakeoffOde, takeoff_ode, thrust_from_ctbar)

KINDS = ("cto", "rto")
GOVERNOR_BOUNDS = {"off": (0.78, 1.10), "on": (0.998, 1.002)}  # Omega / Omega0 after the delay (section 10)
CTO_HEIGHT_FT = 35.0  # (35)
CTO_CLIMB_RATE_FPM = 100.0  # (36)
RTO_TOUCHDOWN_SPEED_FT_S = 100.0  # (44)
RTO_SINK_RATE_FT_S = 10.0  # (45)
RTO_PITCH_DEG = (-5.0, 10.0)  # (46)
RTO_NACELLE_MIN_DEG = 60.0  # (47)
BRAKING_G = 0.2  # (42)
FINAL_TIME_RANGE_S = (0.5, 40.0)
# How far IPOPT moves a warm start off its active bounds.  A neighbour's solution sits on them, and a
# tighter push (1e-9) made the first steps too short to use: 12-16 instead of 10-11 iterations for a
# 100 lb weight change, 33-69 instead of 13-15 for 500 lb (docs/benchmarks.md).
WARM_START_BOUND_PUSH = 1e-2
# IPOPT's tolerance (scaled NLP error) for a warm re-solve; a cold solve uses 1e-9.  From a neighbour the last
# decade costs one or two more iterations and moves the runway by less than 2e-5 ft (docs/benchmarks.md).
WARM_START_TOLERANCE = 1e-7
# MUMPS on these KKT systems (about 1,000 rows and 8,300 nonzeros at 20 Radau intervals; 1,270 and 13,000
# when this was measured, before the controls became values at the interval ends): the QAMD ordering and no
# MUMPS scaling (the variables are scaled already, MODEL.md section 5) factorise in about 60 % of the default's
# time, with the same iterates (docs/benchmarks.md).
MUMPS_OPTIONS = {"ipopt.mumps_pivot_order": 6, "ipopt.mumps_permuting_scaling": 0, "ipopt.mumps_scaling": 0}
VELOCITY_FT_S = SCALE[1]  # scales of the terminal constraints: MODEL.md section 5
RADIUS_FT = SCALE[5]
OMEGA0_NOMINAL = SCALE[4]


class EndPoint:
    """Physical quantities at t_f, named as in the paper."""

    def __init__(self, state, rate):
        self.w, self.u, self.theta, self.q, self.omega, self.h, self.x = (state[i] for i in range(7))
        self.ctbar, self.sbar, self.nacelle = state[7], state[8], state[9]
        self.w_dot, self.u_dot, _, self.q_dot, self.omega_dot, self.h_dot, self.x_dot = (rate[i] for i in range(7))


@dataclass
class Requirement:
    """low <= expression / scale <= high: a terminal constraint with the equation it states."""

    expression: object
    low: float
    high: float
    scale: float
    equation: str
    name: str


def continued_takeoff(end: EndPoint):
    """Eqs. (34)-(41): least distance to a sustainable one-engine climb at 35 ft."""
    objective = end.x  # (34)
    return objective, [
        Requirement(end.h, CTO_HEIGHT_FT, math.inf, RADIUS_FT, "(35)", "height_ft"),
        Requirement(end.h_dot, CTO_CLIMB_RATE_FPM / 60.0, math.inf, VELOCITY_FT_S, "(36)", "climb_rate_ft_s"),
        Requirement(end.w_dot, 0.0, 0.0, GRAVITY_FT_S2, "(37)", "w_dot_ft_s2"),
        Requirement(end.u_dot, 0.0, 0.0, GRAVITY_FT_S2, "(38)", "u_dot_ft_s2"),
        Requirement(end.q, 0.0, 0.0, 1.0, "(39)", "pitch_rate_rad_s"),
        Requirement(end.q_dot, 0.0, 0.0, 1.0, "(40)", "q_dot_rad_s2"),
        Requirement(end.omega_dot, 0.0, math.inf, 1.0, "(41)", "omega_dot_rad_s2"),
    ]


def rejected_takeoff(end: EndPoint):
    """Eqs. (42)-(47): touch down in the least distance including the braking run."""
    objective = end.x + end.x_dot ** 2 / (2 * BRAKING_G * GRAVITY_FT_S2)  # (42)
    return objective, [
        Requirement(end.h, 0.0, 0.0, RADIUS_FT, "(43)", "height_ft"),
        Requirement(end.x_dot, -math.inf, RTO_TOUCHDOWN_SPEED_FT_S, VELOCITY_FT_S, "(44)", "touchdown_speed_ft_s"),
        Requirement(-end.h_dot, -math.inf, RTO_SINK_RATE_FT_S, VELOCITY_FT_S, "(45)", "sink_rate_ft_s"),
        Requirement(end.theta, math.radians(RTO_PITCH_DEG[0]), math.radians(RTO_PITCH_DEG[1]), 1.0, "(46)",
                    "pitch_rad"),
        Requirement(end.nacelle, math.radians(RTO_NACELLE_MIN_DEG), math.inf, 1.0, "(47)", "nacelle_rad"),
    ]


PROBLEMS = {"cto": continued_takeoff, "rto": rejected_takeoff}


@dataclass
class Solution:
    case: str
    status: str  # optimal, infeasible, failed
    solver_status: str
    runway_ft: float
    final_time_s: float
    solve_time_s: float
    iterations: int
    terminal: dict
    trajectory: dict
    max_resimulation_error_ft: float = math.nan
    resimulation: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)


class TakeoffOptimizer:
    """One NLP for one problem on one mesh; solve() takes everything else."""

    def __init__(self, kind: str, transcription: str = "radau", intervals: int | None = None):
        if kind not in KINDS:
            raise ValueError(f"problem {kind!r} is not one of {', '.join(KINDS)}")
        started = time.perf_counter()
        self.kind = kind
        self.transcription = make_transcription(transcription, intervals)
        n_p = TakeoffOde.N_PROBLEM_PARAMETERS
        self.initial_bar = ca.MX.sym("initial", AUGMENTED)
        self.P = ca.MX.sym("P", n_p)
        disc = self.transcription.build(self.initial_bar, self.P)
        end = EndPoint(disc.final_state, disc.final_rate)
        objective, requirements = PROBLEMS[kind](end)
        self.requirements = requirements
        self.blocks = disc.variables
        w = ca.vertcat(*[ca.vec(v) for v, _ in self.blocks])
        terminal = ca.vertcat(*[r.expression / r.scale for r in requirements])
        g = ca.vertcat(disc.equalities, disc.rate_constraints, terminal)
        self.n_equalities = int(disc.equalities.numel())
        self.n_rate_constraints = int(disc.rate_constraints.numel())
        p = ca.vertcat(self.initial_bar, self.P)
        composite = CompositeNlp(w, p, objective / RADIUS_FT, g, disc.evaluations)
        nlp = composite.nlp
        options = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-9,
                   "ipopt.max_iter": 3000, "ipopt.mu_strategy": "adaptive", "calc_lam_p": False,
                   **MUMPS_OPTIONS,
                   "no_nlp_grad": True,  # would differentiate the compiled functions, which have no derivatives
                   **composite.options}
        self.solver = ca.nlpsol(f"{kind}_{transcription}", "ipopt", nlp, options)
        self._nlp, self._options = nlp, options
        self._warm_solver = None
        self._limited_solvers: dict = {}
        self.nlp_function = ca.Function("nlp", [w, p], [nlp["f"], nlp["g"]])  # for baselines and checks
        self.report = ca.Function("report", [w, p], composite.substitute(
            objective, disc.final_time_s, terminal, disc.final_state, disc.final_rate))
        self.build_time_s = time.perf_counter() - started

    @property
    def warm_solver(self):
        """The same NLP with IPOPT told to trust the given primal-dual point (built on first use)."""
        if self._warm_solver is None:
            push = WARM_START_BOUND_PUSH
            options = {**self._options, "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                       "ipopt.tol": WARM_START_TOLERANCE,
                       "ipopt.warm_start_bound_push": push, "ipopt.warm_start_bound_frac": push,
                       "ipopt.warm_start_slack_bound_push": push, "ipopt.warm_start_slack_bound_frac": push,
                       "ipopt.warm_start_mult_bound_push": push}
            self._warm_options = options
            self._warm_solver = ca.nlpsol(f"{self.kind}_{self.transcription.name}_warm", "ipopt", self._nlp,
                                          options)
        return self._warm_solver

    def limited_solver(self, max_iterations: int, warm: bool):
        """The (warm) solver with an iteration cap: for an on-line re-plan that must answer in time."""
        key = (int(max_iterations), bool(warm))
        if key not in self._limited_solvers:
            base = self.warm_solver if warm else self.solver  # makes sure the warm options exist
            options = {**(self._warm_options if warm else self._options), "ipopt.max_iter": int(max_iterations)}
            self._limited_solvers[key] = ca.nlpsol(f"{base.name()}_max{max_iterations}", "ipopt", self._nlp,
                                                   options)
        return self._limited_solvers[key]

    # --- bounds -------------------------------------------------------------
    def _state_bounds(self, params: Parameters, governor: str) -> tuple[np.ndarray, np.ndarray]:
        inf = math.inf
        omega_low, omega_high = GOVERNOR_BOUNDS[governor]
        ct_scale = ctbar_per_ct(params) * params.solidity
        low = np.array([-inf, -inf, math.radians(params.pitch_min_deg), -inf, omega_low * params.rotor_speed_rad_s,
                        0.0, -inf, params.ct_min_over_sigma * ct_scale, -1.0, math.radians(params.nacelle_min_deg)])
        high = np.array([inf, inf, math.radians(params.pitch_max_deg), inf, omega_high * params.rotor_speed_rad_s,
                         inf, inf, params.ct_max_over_sigma * ct_scale, 1.0, math.radians(params.nacelle_max_deg)])
        return low / SCALE, high / SCALE

    @staticmethod
    def rate_limits(params: Parameters, rate_limit_scale: float) -> np.ndarray:
        """Rate limits (33) in scaled units per tau."""
        return rate_limit_scale * np.array([params.thrust_rate_limit, params.stick_rate_limit,
                                            math.radians(params.nacelle_rate_deg_s) * SECONDS_PER_TAU])

    def bounds(self, params: Parameters, governor: str, rate_limit_scale: float):
        state_low, state_high = self._state_bounds(params, governor)
        rates = self.rate_limits(params, rate_limit_scale)
        lows, highs = [], []
        for symbol, kind in self.blocks:
            columns = symbol.shape[1]
            if kind == "state":
                low, high = state_low, state_high
            elif kind == "state7":
                low, high = state_low[:N_STATES], state_high[:N_STATES]
            elif kind == "control":
                low, high = state_low[N_STATES:], state_high[N_STATES:]
            elif kind == "rate":
                low, high = -rates, rates
            else:
                low, high = np.array([FINAL_TIME_RANGE_S[0]]), np.array([FINAL_TIME_RANGE_S[1]])
                low, high = low / SECONDS_PER_TAU, high / SECONDS_PER_TAU
            lows.append(np.tile(low, columns))
            highs.append(np.tile(high, columns))
        g_low = [np.zeros(self.n_equalities)]
        g_high = [np.zeros(self.n_equalities)]
        if self.n_rate_constraints:
            g_low.append(np.tile(-rates, self.n_rate_constraints // 3))
            g_high.append(np.tile(rates, self.n_rate_constraints // 3))
        g_low.append(np.array([r.low / r.scale for r in self.requirements]))
        g_high.append(np.array([r.high / r.scale for r in self.requirements]))
        return np.concatenate(lows), np.concatenate(highs), np.concatenate(g_low), np.concatenate(g_high)

    # --- guess -------------------------------------------------------------
    def default_guess(self, initial_bar: np.ndarray) -> np.ndarray:
        """A pilot's picture of the manoeuvre, as smooth profiles in the fraction s of t_f.

        CTO: accelerate in a shallow climb to 35 ft with the nacelle coming
        down 10 deg.  RTO: a flare, pitching up to about 25 deg half-way to
        bleed the speed, nacelle going aft to 90 deg, touching down slowly; the
        rotor first stores energy (speed up) and then spends it (speed down).
        """
        y0 = initial_bar * SCALE
        kind = self.kind

        t_f, final_speed = (6.0, y0[1] + 15.0) if kind == "cto" else (5.0, 15.0)

        def profile(s):
            s = np.asarray(s, dtype=float)
            y = np.repeat(y0[:, None], len(s), axis=1)
            y[0] = y0[0] * (1 - s)
            y[1] = y0[1] + (final_speed - y0[1]) * s
            y[3] = y0[3] * (1 - s)
            y[6] = y0[6] + t_f * (y0[1] * s + (final_speed - y0[1]) * s ** 2 / 2)  # integral of the speed
            if kind == "cto":
                y[2] = y0[2] * (1 - s) + 0.05 * s
                y[5] = y0[5] + (40.0 - y0[5]) * s ** 2
                y[9] = y0[9] - math.radians(10) * s
            else:
                y[2] = y0[2] * (1 - s) + math.radians(5) * s + math.radians(25) * np.sin(np.pi * s)
                y[4] = y0[4] * (1 + 0.08 * np.sin(np.pi * np.minimum(2 * s, 1.0)) - 0.2 * np.maximum(2 * s - 1, 0))
                y[5] = y0[5] * (1 - s ** 2)
                y[9] = y0[9] + (math.radians(90) - y0[9]) * s
            return y / SCALE[:, None]

        blocks = self.transcription.guess(profile, t_f / SECONDS_PER_TAU)
        return np.concatenate([np.asarray(b).ravel(order="F") for b in blocks])

    def guess_from(self, other: "TakeoffOptimizer", w_other: np.ndarray, initial_bar: np.ndarray) -> np.ndarray:
        """This NLP's variables from ``other``'s solution ``w_other`` (any mesh, any transcription), by
        interpolating its states and controls in the fraction of t_f."""
        fractions, y_bar = other.transcription.trajectory_bar(initial_bar, other.unpack(w_other))
        tau_f = float(np.ravel(other.unpack(w_other)[-1])[0])

        def profile(s):
            return np.array([np.interp(s, fractions, row) for row in y_bar])

        blocks = self.transcription.guess(profile, tau_f)
        return np.concatenate([np.asarray(b).ravel(order="F") for b in blocks])

    def unpack(self, w: np.ndarray) -> list:
        values, offset = [], 0
        for symbol, _ in self.blocks:
            size = symbol.numel()
            values.append(np.asarray(w[offset:offset + size]).reshape(symbol.shape, order="F"))
            offset += size
        return values

    # --- solve -------------------------------------------------------------
    def nlp_inputs(self, initial: InitialCondition, params: Parameters, governor: str = "off",
                   rate_limit_scale: float = 1.0, with_guess: bool = True) -> dict:
        """Parameter vector, bounds and (unless told not to) the profile guess: what any NLP solver needs."""
        initial_bar = augmented_initial(initial, params) / SCALE
        parameters = np.r_[initial_bar, initial.time_since_failure_s, initial.failure.power_before_failure_hp,
                           params.as_vector()]
        lbx, ubx, lbg, ubg = self.bounds(params, governor, rate_limit_scale)
        inputs = {"p": parameters, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        if with_guess:
            inputs["x0"] = np.clip(self.default_guess(initial_bar), lbx, ubx)
        return inputs

    def solve(self, initial: InitialCondition, params: Parameters, governor: str = "off",
              rate_limit_scale: float = 1.0, warm: dict | None = None, check: bool = True,
              guess: np.ndarray | None = None, max_iterations: int | None = None) -> tuple[Solution, dict]:
        """Solve from ``initial``; ``warm`` is the second value of an earlier solve (primal and dual),
        ``guess`` a primal starting point (e.g. ``guess_from`` another mesh) instead of the profile guess.
        ``max_iterations`` caps IPOPT's iterations (a capped solve that stops early reports ``failed``).

        With ``check`` the optimal controls are re-flown by an adaptive integrator (resimulation.py).
        """
        if governor not in GOVERNOR_BOUNDS:
            raise ValueError(f"governor {governor!r} is not one of {', '.join(GOVERNOR_BOUNDS)}")
        arguments = self.nlp_inputs(initial, params, governor, rate_limit_scale,
                                    with_guess=warm is None and guess is None)
        parameters = arguments["p"]
        if guess is not None and warm is None:
            arguments["x0"] = np.clip(guess, arguments["lbx"], arguments["ubx"])
        if warm is not None:
            arguments.update(x0=warm["x"], lam_x0=warm["lam_x"], lam_g0=warm["lam_g"])
        solver = self.solver if warm is None else self.warm_solver
        if max_iterations is not None:
            solver = self.limited_solver(max_iterations, warm is not None)
        started = time.perf_counter()
        out = solver(**arguments)
        solve_time = time.perf_counter() - started
        stats = solver.stats()
        w = np.array(out["x"]).ravel()
        status = {"Solve_Succeeded": "optimal", "Infeasible_Problem_Detected": "infeasible"}.get(
            stats["return_status"], "failed")
        solution = self._solution(w, parameters, params, status, stats, solve_time)
        if check:
            self.check(solution, w, parameters)
        warm_next = {"x": w, "lam_x": np.array(out["lam_x"]).ravel(), "lam_g": np.array(out["lam_g"]).ravel()}
        return solution, warm_next

    def check(self, solution: Solution, w: np.ndarray, parameters: np.ndarray) -> Solution:
        """Re-fly the controls of ``w`` (the solution's variables) with an adaptive integrator
        (resimulation.py) and put the deviations into ``solution``."""
        solution.resimulation = resimulate(self.transcription, self.unpack(w), parameters)
        solution.max_resimulation_error_ft = max(solution.resimulation["max_x_error_ft"],
                                                 solution.resimulation["max_h_error_ft"])
        return solution

    def _solution(self, w, parameters, params, status, stats, solve_time) -> Solution:
        objective, t_f, _, final_state, final_rate = (np.array(v).ravel() for v in self.report(w, parameters))
        end = EndPoint(final_state, final_rate)
        if self.kind == "cto":
            terminal_report = {"height_ft": end.h, "climb_rate_fpm": end.h_dot * 60.0, "w_dot_ft_s2": end.w_dot,
                               "u_dot_ft_s2": end.u_dot, "pitch_rate_deg_s": math.degrees(end.q),
                               "q_dot_deg_s2": math.degrees(end.q_dot), "omega_dot_rad_s2": end.omega_dot,
                               "pitch_deg": math.degrees(end.theta), "nacelle_deg": math.degrees(end.nacelle),
                               "airspeed_kn": math.hypot(end.u, end.w) / KNOT_TO_FT_S}
        else:
            terminal_report = {"height_ft": end.h, "touchdown_speed_ft_s": end.x_dot, "sink_rate_ft_s": -end.h_dot,
                               "pitch_deg": math.degrees(end.theta), "nacelle_deg": math.degrees(end.nacelle),
                               "touchdown_distance_ft": end.x, "braking_distance_ft":
                                   end.x_dot ** 2 / (2 * BRAKING_G * GRAVITY_FT_S2)}
        terminal_report["rotor_speed_ratio"] = end.omega / params.rotor_speed_rad_s
        values = self.unpack(w)
        trajectory = self._trajectory(values, parameters, float(t_f[0]), params)
        return Solution(self.kind, status, stats["return_status"], float(objective[0]), float(t_f[0]), solve_time,
                        int(stats["iter_count"]), terminal_report, trajectory)

    def _trajectory(self, values, parameters, t_f, params) -> dict:
        fractions, y_bar = self.transcription.trajectory_bar(parameters[:AUGMENTED], values)
        y = y_bar * SCALE[:, None]
        taus = fractions * t_f / SECONDS_PER_TAU
        f = takeoff_ode().evaluator("values")
        P = parameters[AUGMENTED:]
        outputs = np.array(f.map(len(taus))(y_bar[:N_STATES], y_bar[N_STATES:], taus,
                                             np.repeat(P[:, None], len(taus), axis=1))[2])
        thrust = thrust_from_ctbar(y[7], y[4], params)
        return {
            "time_s": (fractions * t_f).tolist(),
            "w_ft_s": y[0].tolist(), "u_ft_s": y[1].tolist(), "theta_deg": np.degrees(y[2]).tolist(),
            "q_deg_s": np.degrees(y[3]).tolist(), "omega_rad_s": y[4].tolist(), "h_ft": y[5].tolist(),
            "x_ft": y[6].tolist(),
            "thrust_lb": thrust.tolist(), "thrust_coefficient": outputs[2].tolist(),
            "stick_in": (y[8] * params.stick_max_in).tolist(), "nacelle_deg": np.degrees(y[9]).tolist(),
            "airspeed_kn": (np.hypot(y[0], y[1]) / KNOT_TO_FT_S).tolist(),
            "power_required_hp": (outputs[0] / HP_TO_FT_LB_S).tolist(),
            "power_available_hp": (outputs[1] / HP_TO_FT_LB_S).tolist(),
        }


def augmented_initial(initial: InitialCondition, params: Parameters) -> np.ndarray:
    """Physical augmented state [states, CTbar, sbar, nacelle] at the start of the optimisation."""
    state = np.asarray(initial.state, dtype=float)
    thrust, stick, nacelle = initial.control
    ct = thrust / (params.air_density * params.disc_area_ft2 * (state[4] * params.rotor_radius_ft) ** 2)
    return np.r_[state, ct * ctbar_per_ct(params), stick / params.stick_max_in, nacelle]


@lru_cache(maxsize=None)
def optimizer(kind: str, transcription: str = "radau", intervals: int | None = None) -> TakeoffOptimizer:
    """Process-wide cache: each NLP is built once."""
    return TakeoffOptimizer(kind, transcription, intervals)
