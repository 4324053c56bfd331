"""The NLP of a continued (CTO) or rejected (RTO) takeoff, and IPOPT on it.

What is optimised is problems.py (MODEL.md sections 8-9); how the ODE is
discretised is transcription.py; here the two meet, with the path constraints
(31)-(33) and the governor band (section 10) as bounds.  A solver is built once
per (problem, transcription, mesh); the start of the optimisation, the weight and
every model parameter enter as NLP parameters and the governor and rate
limits as bounds, so a sweep or an on-line re-plan never rebuilds it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from ..model.parameters import Parameters
from ..model.states import ROTOR_SPEED, airspeed_ft_s
from ..model.trajectory import Trajectory
from ..model.units import HP_TO_FT_LB_S, KNOT_TO_FT_S
from ..takeoff.pilot_delay import InitialCondition
from ..takeoff.rules import PROBLEMS, ROTOR_SPEED_RATIO, RTO, check_governor
from .composite_nlp import CompositeNlp
from .ode import (AUGMENTED, N_CONTROLS, N_STATES, POWER_FRACTION, REPORT_NAMES, SCALE, SECONDS_PER_TAU, TakeoffOde,
                  ctbar_from_thrust, ctbar_per_ct, takeoff_ode, thrust_from_ctbar)
from .problems import FORWARD_ONLY, RADIUS_FT, STATEMENTS, EndPoint, terminal_report
from .transcription import make_transcription
from .verification import Verification, verify

FINAL_TIME_RANGE_S = (0.5, 40.0)
# the RTO's profile guesses: (final time s, pitch-up amplitude deg) of a gentle and a hard flare; the case
# runner starts from both (case.py), because which local optimum the RTO ends in depends on the start
RTO_FLARES = {"gentle": (5.0, 25.0), "hard": (6.0, 35.0)}
# How far IPOPT moves a warm start off its active bounds.  A neighbour's solution sits on them, and a
# tighter push (1e-9) made the first steps too short to use: 12-16 instead of 10-11 iterations for a
# 100 lb weight change, 33-69 instead of 13-15 for 500 lb (docs/benchmarks.md).
WARM_START_BOUND_PUSH = 1e-2
# IPOPT's tolerance (scaled NLP error) for a warm re-solve; a cold solve uses 1e-9.  From a neighbour the last
# decade costs one or two more iterations and moves the runway by less than 2e-5 ft (docs/benchmarks.md).
WARM_START_TOLERANCE = 1e-7
# IPOPT told to expect an infeasible problem: it enters its restoration phase as soon as the constraint violation
# stops falling, and so ends a solve at the edge of the envelope with a proof of (local) infeasibility or an
# optimum, where the default options ran out of 3,000 iterations: the two heavy CTOs of the envelope sweep that
# no mesh converged, proven infeasible in 56 and 152 iterations, while the same options solve their feasible
# neighbours up to 25 lb away to the same optima (docs/results.md, envelope verification).  Used only as the
# last try of a solve that did not converge (case.py), never on a solve that did.
EXPECT_INFEASIBLE_OPTIONS = {"ipopt.expect_infeasible_problem": "yes"}
# MUMPS on these KKT systems (about 1,000 rows and 8,300 nonzeros at 20 Radau intervals; 1,270 and 13,000
# when this was measured, before the controls became values at the interval ends): the QAMD ordering and no
# MUMPS scaling (the variables are scaled already, MODEL.md section 5) factorise in about 60 % of the default's
# time, with the same iterates (docs/benchmarks.md).
MUMPS_OPTIONS = {"ipopt.mumps_pivot_order": 6, "ipopt.mumps_permuting_scaling": 0, "ipopt.mumps_scaling": 0}
@dataclass
class Solution:
    problem: str  # cto or rto
    status: str  # optimal, unverified (optimal but does not re-fly: verification.py), infeasible, failed
    solver_status: str
    runway_ft: float  # the objective at IPOPT's last point, or the farthest distance the trajectory reaches if
    # that is farther (in a headwind a flight path can turn back over the runway): an answer only when optimal
    final_time_s: float
    solve_time_s: float
    iterations: int
    terminal: dict
    trajectory: Trajectory
    max_resimulation_error_ft: float = math.nan
    resimulation: dict = field(default_factory=dict)
    verification: Verification | None = None  # with check: whether the answer re-flies (verification.py)


class TakeoffOptimizer:
    """One NLP for one problem on one mesh; solve() takes everything else."""

    def __init__(self, problem: str, transcription: str = "radau", intervals: int | None = None):
        if problem not in PROBLEMS:
            raise ValueError(f"problem {problem!r} is not one of {', '.join(PROBLEMS)}")
        started = time.perf_counter()
        self.problem = problem
        self.transcription = make_transcription(transcription, intervals)
        n_p = TakeoffOde.N_PROBLEM_PARAMETERS
        self.initial_bar = ca.MX.sym("initial", AUGMENTED)
        self.P = ca.MX.sym("P", n_p)
        disc = self.transcription.build(self.initial_bar, self.P)
        end = EndPoint(disc.final_state, disc.final_rate)
        objective, requirements = STATEMENTS[problem](end, Parameters.on_vector(self.P[2:]))  # P = [t, P_AEO, params]
        self.requirements = requirements
        self.blocks = disc.variables
        w = ca.vertcat(*[ca.vec(v) for v, _ in self.blocks])
        terminal = ca.vertcat(*[r.expression / r.scale for r in requirements])
        ground_speeds = disc.ground_speeds if problem in FORWARD_ONLY else ca.MX(0, 1)
        g = ca.vertcat(disc.equalities, disc.rate_constraints, ground_speeds, terminal)
        self.n_equalities = int(disc.equalities.numel())
        self.n_rate_constraints = int(disc.rate_constraints.numel())
        self.n_ground_speeds = int(ground_speeds.numel())
        p = ca.vertcat(self.initial_bar, self.P)
        composite = CompositeNlp(w, p, objective / RADIUS_FT, g, disc.evaluations)
        nlp = composite.nlp
        options = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-9,
                   "ipopt.max_iter": 3000, "ipopt.mu_strategy": "adaptive", "calc_lam_p": False,
                   **MUMPS_OPTIONS,
                   "no_nlp_grad": True,  # would differentiate the compiled functions, which have no derivatives
                   **composite.options}
        self.solver = ca.nlpsol(f"{problem}_{transcription}", "ipopt", nlp, options)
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
            self._warm_solver = ca.nlpsol(f"{self.problem}_{self.transcription.name}_warm", "ipopt", self._nlp,
                                          options)
        return self._warm_solver

    def limited_solver(self, max_iterations: int | None, warm: bool, expect_infeasible: bool = False):
        """The (warm) solver with an iteration cap (for an on-line re-plan that must answer in time) and/or
        IPOPT told to expect an infeasible problem (EXPECT_INFEASIBLE_OPTIONS: the last try of a case that did
        not converge, case.py)."""
        key = (None if max_iterations is None else int(max_iterations), bool(warm), bool(expect_infeasible))
        if key not in self._limited_solvers:
            base = self.warm_solver if warm else self.solver  # makes sure the warm options exist
            options = {**(self._warm_options if warm else self._options)}
            name = base.name()
            if max_iterations is not None:
                options["ipopt.max_iter"] = int(max_iterations)
                name += f"_max{max_iterations}"
            if expect_infeasible:
                options.update(EXPECT_INFEASIBLE_OPTIONS)
                name += "_expect_infeasible"
            self._limited_solvers[key] = ca.nlpsol(name, "ipopt", self._nlp, options)
        return self._limited_solvers[key]

    # --- bounds -------------------------------------------------------------
    def _state_bounds(self, params: Parameters, governor: str) -> tuple[np.ndarray, np.ndarray]:
        """Path constraints as bounds: (31) pitch, rotor speed (the governor band of section 10), h >= 0;
        (32) C_T (as CTbar), stick, nacelle; the power fraction (ode.py) 1 in the CTO, from
        params.power_fraction_min to 1 in the RTO."""
        inf = math.inf
        omega_low, omega_high = ROTOR_SPEED_RATIO[governor]
        ct_scale = ctbar_per_ct(params) * params.solidity
        power_low = params.power_fraction_min if self.problem == RTO else 1.0
        low = np.array([-inf, -inf, math.radians(params.pitch_min_deg), -inf, omega_low * params.rotor_speed_rad_s,
                        0.0, -inf, params.ct_min_over_sigma * ct_scale, -1.0, math.radians(params.nacelle_min_deg),
                        power_low])
        high = np.array([inf, inf, math.radians(params.pitch_max_deg), inf, omega_high * params.rotor_speed_rad_s,
                         inf, inf, params.ct_max_over_sigma * ct_scale, 1.0, math.radians(params.nacelle_max_deg),
                         1.0])
        return low / SCALE, high / SCALE

    @staticmethod
    def rate_limits(params: Parameters, rate_limit_scale: float) -> np.ndarray:
        """Rate limits (33) in scaled units per tau, and the power fraction's (ode.py)."""
        return rate_limit_scale * np.array([params.thrust_rate_limit, params.stick_rate_limit,
                                            math.radians(params.nacelle_rate_deg_s) * SECONDS_PER_TAU,
                                            params.power_lever_rate_per_s * SECONDS_PER_TAU])

    def bounds(self, params: Parameters, governor: str, rate_limit_scale: float):
        state_low, state_high = self._state_bounds(params, governor)
        rates = self.rate_limits(params, rate_limit_scale)
        lows, highs = [], []
        for symbol, role in self.blocks:
            columns = symbol.shape[1]
            if role == "states":
                low, high = state_low[:N_STATES], state_high[:N_STATES]
            elif role == "controls":
                low, high = state_low[N_STATES:], state_high[N_STATES:]
            else:  # the final time
                low, high = np.array([FINAL_TIME_RANGE_S[0]]), np.array([FINAL_TIME_RANGE_S[1]])
                low, high = low / SECONDS_PER_TAU, high / SECONDS_PER_TAU
            lows.append(np.tile(low, columns))
            highs.append(np.tile(high, columns))
        g_low = [np.zeros(self.n_equalities)]
        g_high = [np.zeros(self.n_equalities)]
        if self.n_rate_constraints:
            g_low.append(np.tile(-rates, self.n_rate_constraints // N_CONTROLS))
            g_high.append(np.tile(rates, self.n_rate_constraints // N_CONTROLS))
        g_low.append(np.zeros(self.n_ground_speeds))  # never flying backwards over the runway (FORWARD_ONLY)
        g_high.append(np.full(self.n_ground_speeds, math.inf))
        g_low.append(np.array([r.low / r.scale for r in self.requirements]))
        g_high.append(np.array([r.high / r.scale for r in self.requirements]))
        return np.concatenate(lows), np.concatenate(highs), np.concatenate(g_low), np.concatenate(g_high)

    # --- guess -------------------------------------------------------------
    def default_guess(self, initial_bar: np.ndarray, flare: str = "gentle") -> np.ndarray:
        """A pilot's picture of the manoeuvre, as smooth profiles in the fraction s of t_f.

        CTO: accelerate in a shallow climb to 35 ft with the nacelle coming
        down 10 deg.  RTO: a flare, pitching up half-way to bleed the speed,
        nacelle going aft to 90 deg, touching down slowly; the rotor first
        stores energy (speed up) and then spends it (speed down).  ``flare``
        (RTO only, RTO_FLARES): "gentle", 25 deg of pitch-up in 5 s, or "hard",
        35 deg in 6 s (to about the 40 deg limit).
        """
        y0 = initial_bar * SCALE
        continued = self.problem == "cto"
        flare_time_s, flare_pitch_deg = RTO_FLARES[flare]
        t_f, final_speed = (6.0, y0[1] + 15.0) if continued else (flare_time_s, 15.0)

        def profile(s):
            s = np.asarray(s, dtype=float)
            y = np.repeat(y0[:, None], len(s), axis=1)
            y[0] = y0[0] * (1 - s)
            y[1] = y0[1] + (final_speed - y0[1]) * s
            y[3] = y0[3] * (1 - s)
            y[6] = y0[6] + t_f * (y0[1] * s + (final_speed - y0[1]) * s ** 2 / 2)  # integral of the speed
            if continued:
                y[2] = y0[2] * (1 - s) + 0.05 * s
                y[5] = y0[5] + (40.0 - y0[5]) * s ** 2
                y[9] = y0[9] - math.radians(10) * s
            else:
                y[2] = y0[2] * (1 - s) + math.radians(5) * s + math.radians(flare_pitch_deg) * np.sin(np.pi * s)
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
                   rate_limit_scale: float = 1.0, with_guess: bool = True, flare: str = "gentle") -> dict:
        """Parameter vector, bounds and (unless told not to) the profile guess, of the RTO's ``flare``
        (RTO_FLARES): what any NLP solver needs."""
        initial_bar = augmented_initial(initial, params) / SCALE
        parameters = np.r_[initial_bar, initial.time_since_failure_s, initial.failure.power_before_failure_hp,
                           params.as_vector()]
        lbx, ubx, lbg, ubg = self.bounds(params, governor, rate_limit_scale)
        inputs = {"p": parameters, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        if with_guess:
            inputs["x0"] = np.clip(self.default_guess(initial_bar, flare), lbx, ubx)
        return inputs

    def solve(self, initial: InitialCondition, params: Parameters, governor: str = "off",
              rate_limit_scale: float = 1.0, warm: dict | None = None, check: bool = True,
              guess: np.ndarray | None = None, max_iterations: int | None = None,
              flare: str = "gentle", integrator: str = "cvodes",
              expect_infeasible: bool = False) -> tuple[Solution, dict]:
        """Solve from ``initial``; ``warm`` is the second value of an earlier solve (primal and dual),
        ``guess`` a primal starting point (e.g. ``guess_from`` another mesh) instead of the profile guess,
        ``flare`` which of the RTO's profile guesses (RTO_FLARES) starts it otherwise.
        ``max_iterations`` caps IPOPT's iterations (a capped solve that stops early reports ``failed``);
        ``expect_infeasible`` turns on IPOPT's early restoration phase (EXPECT_INFEASIBLE_OPTIONS).

        With ``check`` the answer is verified (verification.py: re-flown with ``integrator``, resimulation.py);
        an optimum that fails it is ``unverified``.
        """
        check_governor(governor)
        arguments = self.nlp_inputs(initial, params, governor, rate_limit_scale,
                                    with_guess=warm is None and guess is None, flare=flare)
        parameters = arguments["p"]
        if guess is not None and warm is None:
            arguments["x0"] = np.clip(guess, arguments["lbx"], arguments["ubx"])
        if warm is not None:
            arguments.update(x0=warm["x"], lam_x0=warm["lam_x"], lam_g0=warm["lam_g"])
        solver = self.solver if warm is None else self.warm_solver
        if max_iterations is not None or expect_infeasible:
            solver = self.limited_solver(max_iterations, warm is not None, expect_infeasible)
        started = time.perf_counter()
        out = solver(**arguments)
        solve_time = time.perf_counter() - started
        stats = solver.stats()
        w = np.array(out["x"]).ravel()
        status = {"Solve_Succeeded": "optimal", "Infeasible_Problem_Detected": "infeasible"}.get(
            stats["return_status"], "failed")
        solution = self._solution(w, parameters, params, status, stats, solve_time)
        if check:
            self.check(solution, w, parameters, params, governor, rate_limit_scale, integrator)
        warm_next = {"x": w, "lam_x": np.array(out["lam_x"]).ravel(), "lam_g": np.array(out["lam_g"]).ravel()}
        return solution, warm_next

    def check(self, solution: Solution, w: np.ndarray, parameters: np.ndarray, params: Parameters,
              governor: str = "off", rate_limit_scale: float = 1.0, integrator: str = "cvodes") -> Solution:
        """Verify ``solution`` (``w`` its variables, verification.py): the deviations of the re-flown path go
        into it, and an optimum that fails the verification becomes ``unverified``."""
        verification = verify(self, self.unpack(w), parameters, params, governor, rate_limit_scale, integrator)
        solution.verification = verification
        solution.resimulation = verification.resimulation
        solution.max_resimulation_error_ft = verification.max_resimulation_error_ft
        if solution.status == "optimal" and not verification.verified:
            solution.status = "unverified"
        return solution

    def _solution(self, w, parameters, params, status, stats, solve_time) -> Solution:
        objective, t_f, _, final_state, final_rate = (np.array(v).ravel() for v in self.report(w, parameters))
        end = EndPoint(final_state, final_rate)
        trajectory = self._trajectory(self.unpack(w), parameters, float(t_f[0]), params)
        runway = max(float(objective[0]), float(np.max(trajectory["distance_ft"])))
        return Solution(self.problem, status, stats["return_status"], runway, float(t_f[0]),
                        solve_time, int(stats["iter_count"]), terminal_report(self.problem, end, params),
                        trajectory)

    def _trajectory(self, values, parameters, t_f, params) -> Trajectory:
        fractions, y_bar = self.transcription.trajectory_bar(parameters[:AUGMENTED], values)
        y = y_bar * SCALE[:, None]
        taus = fractions * t_f / SECONDS_PER_TAU
        f = takeoff_ode().evaluator("values")
        P = parameters[AUGMENTED:]
        report = dict(zip(REPORT_NAMES, np.array(f.map(len(taus))(y_bar[:N_STATES], y_bar[N_STATES:], taus,
                                                                  np.repeat(P[:, None], len(taus), axis=1))[2])))
        thrust = thrust_from_ctbar(y[N_STATES], y[ROTOR_SPEED], params)
        controls = np.array([thrust, y[N_STATES + 1] * params.stick_max_in, y[N_STATES + 2]])
        return Trajectory.from_model(fractions * t_f, y[:N_STATES], controls,
                                     thrust_coefficient=report["thrust_coefficient"],
                                     airspeed_kn=airspeed_ft_s(y, params.headwind_ft_s) / KNOT_TO_FT_S,
                                     power_required_hp=report["power_required"] / HP_TO_FT_LB_S,
                                     power_available_hp=report["power_available"] / HP_TO_FT_LB_S,
                                     power_fraction=y[POWER_FRACTION])


def augmented_initial(initial: InitialCondition, params: Parameters) -> np.ndarray:
    """Physical augmented state [states, CTbar, sbar, nacelle, power fraction] at the start of the optimisation:
    the engines deliver all the power available through the pilot delay."""
    state = np.asarray(initial.state, dtype=float)
    thrust, stick, nacelle = initial.control
    return np.r_[state, ctbar_from_thrust(thrust, state[ROTOR_SPEED], params), stick / params.stick_max_in, nacelle,
                 1.0]


@lru_cache(maxsize=None)
def optimizer(problem: str, transcription: str = "radau", intervals: int | None = None) -> TakeoffOptimizer:
    """Process-wide cache: each NLP is built once."""
    return TakeoffOptimizer(problem, transcription, intervals)
