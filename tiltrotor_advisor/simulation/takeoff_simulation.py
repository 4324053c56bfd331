"""Closed-loop simulation of one takeoff, step by step: the core of the ROS simulator node (no ROS here).

Phases (``SimulatedState.phase``) and how each is flown:

* ``ground_roll``, ``climb``, ``climb_out`` -- the nominal short takeoff of
  MODEL.md section 6 (takeoff.py): ground roll at the procedure's nacelle
  angle with constant acceleration a to V_L, then the climb at gamma_0 with
  the same acceleration along the path.  This is the procedure's definition,
  so distance, height and speed are its kinematics and the attitude and
  controls are the augmented trim (trim.py) at the current speed: level
  (gamma = 0, h = 0) on the ground, gamma_0 in the air.  The trims are
  solved once at start-up on a 1 kn grid and interpolated by cubic splines.
  Without a failure the climb goes on past the 35 ft screen height
  (``climb_out`` from there) and the run ends (``done``) at
  NOMINAL_END_HEIGHT_FT = 50 ft.
* ``pilot_delay`` -- the failure: the engine status flips, and for
  params.pilot_delay_s stick and nacelle are frozen, the governor law (48)
  sets thrust and the power decays by (18) from the power before the
  failure.  In the air the state at the failure is the augmented trim at the
  failure speed (as takeoff.initial_condition) and the DAE integrated is
  takeoff.py's own (``takeoff.pilot_delay_dae``, thrust the algebraic
  variable), stepped by RK4 with the thrust solved by Newton at every stage.
  A failure on the ground roll is handled as decision_point.py models it:
  with the decision "continue" the aircraft lifts off at once at the failure
  speed (state = the gamma_0 climb trim at that speed, h = 0) and the delay
  is flown in the air; with "reject" the delay is the ground roll going on
  at the procedure's acceleration, then ``braking`` at BRAKING_G = 0.2 g to
  a stop.  The decision is the one set (``set_decision``) when the engine
  fails; if none was set by then the takeoff is rejected (and so it is if
  "continue" finds no lift-off trim at that speed: ``notes`` says so).
* ``continued_takeoff`` / ``rejected_takeoff`` -- after the delay the
  active reference (``set_reference``, e.g. from ``reference_from_report``)
  is flown: its controls, linear in time between its points, plus the
  tracking feedback below, integrated by RK4 substeps of the core's
  equations of motion (dynamics.model(), eqs. 1-7) with the governor off:
  rotor speed a free state, power available by eq. (18).  A CTO ends
  (``climb_out``, ``done``) at the first instant with h >= 35 ft and a climb
  rate >= 100 ft/min -- the runway used is x there -- or
  REFERENCE_OVERRUN_S after the reference's last point (its final controls
  held meanwhile).  An RTO is flown to touchdown (h = 0) -- after the
  reference's end with its final controls held and the height target
  extrapolated at the final sink rate -- then ``braking`` at 0.2 g from the
  touchdown ground speed to ``stopped``; the runway used is the stop
  distance.  Until a flyable reference arrives the delay's controls are held
  (governor off) and ``waiting_for_reference`` is set; the phase stays
  ``pilot_delay``.
* ``braking`` / ``stopped`` -- on the runway: ground speed falling at 0.2 g,
  attitude, rotor speed and controls held as they were at touchdown.

Below 0 ft outside an RTO the runway holds the aircraft up: h is set to 0
and the sinking part of the velocity removed (no bounce, no friction;
``ground_contacts`` counts it).  The ground-roll phases have no such model
at all, only the procedure's kinematics.

Tracking feedback (a 50 Hz sampled-data law, held over each control
period of at most CONTROL_PERIOD_S; errors are simulated minus reference,
with hdot = u sin(theta) - w cos(theta), eq. 6)::

    stick  = s_ref + K_theta (theta - theta_ref) + K_q (q - q_ref)
    thrust = T_ref - K_h (h - h_ref) - K_hdot (hdot - hdot_ref)
             [+ K_Omega (Omega - Omega_ref)  with governor "on" only]
    nacelle = nacelle_ref (open loop)

with the gains of TrackingGains: K_theta = 0.25 in/deg, K_q = 0.20 in/(deg/s),
K_h = 150 lb/ft, K_hdot = 300 lb/(ft/s), K_Omega = 1400 lb/(rad/s).
Positive stick pitches the nose down (dq'/ds = -0.16 rad/s^2 per in. at
the nominal delay end), so these place the pitch error near 1.5 rad/s with
damping 0.7 and the height error near 0.8 rad/s with damping 0.8
(d h''/dT = 0.0045 ft/s^2 per lb).  Each control is clipped to its range
(C_T limits at the current rotor speed, +-s_max, the nacelle range); rate
limits are not imposed.  With governor "on" (a reference solved with the
governor holding rotor speed within +-0.2 %) thrust also trades against
rotor-speed error as a governor's collective would.

Cost of step(0.02), measured on the nominal 10 ft failure (2-core
development machine): about 0.1 ms on the procedure, 0.7 ms (largest
1.5 ms) in flight, 0.8 ms in the delay and about 3 ms for the step with the
failure (one trim solve); test_flight_simulation.py measures it again.
Building the model, the trim table and the integrators takes a few seconds
once per process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.interpolate import CubicSpline

from ..optimal.decision import BRAKING_G, SCREEN_HEIGHT_FT
from ..model.dynamics import model
from ..optimal.optimizer import CTO_CLIMB_RATE_FPM, GOVERNOR_BOUNDS, KINDS
from ..model.units import GRAVITY_FT_S2, HP_TO_FT_LB_S, KNOT_TO_FT_S
from ..model.parameters import ParameterError, Parameters
from ..model.rotor import power_available
from ..takeoff.procedure import TakeoffProcedure, pilot_delay_dae
from ..model.trim import TrimError, trim, trim_unknowns

PHASES = ("ground_roll", "climb", "pilot_delay", "continued_takeoff", "rejected_takeoff", "braking", "climb_out",
          "stopped")
NOMINAL_END_HEIGHT_FT = 50.0  # without a failure the run ends here
CONTROL_PERIOD_S = 0.02  # longest interval between feedback updates; a longer step() is split
FLIGHT_SUBSTEPS = 2  # RK4 substeps per control period (of at most 0.01 s)
DELAY_SUBSTEPS = 2
REFERENCE_OVERRUN_S = 1.0  # a CTO short of the screen at the reference's end may go on this long
TRIM_SPACING_KN = 1.0
MAX_STEP_S = 1.0
TRAJECTORY_KEYS = ("time_s", "w_ft_s", "u_ft_s", "theta_deg", "q_deg_s", "omega_rad_s", "h_ft", "x_ft",
                   "thrust_lb", "stick_in", "nacelle_deg")
DECISIONS = ("continue", "reject")


@dataclass(frozen=True)
class TrackingGains:
    """The tracking feedback of the module docstring."""

    pitch_in_per_deg: float = 0.25  # K_theta
    pitch_rate_in_per_deg_s: float = 0.20  # K_q
    height_lb_per_ft: float = 150.0  # K_h
    climb_rate_lb_per_ft_s: float = 300.0  # K_hdot
    rotor_speed_lb_per_rad_s: float = 1400.0  # K_Omega, governor "on" only


@dataclass
class FailureTrigger:
    """Where the engine fails; at most one of time, height, distance set (none: never fails)."""

    time_s: float | None = None  # since brake release
    height_ft: float | None = None  # first time the wheels reach this height in the climb (0 = at lift-off)
    distance_ft: float | None = None  # from brake release (ground roll or climb)
    engine: int = 1  # 0 left, 1 right

    def validate(self, limits: dict | None = None) -> "FailureTrigger":
        """``limits``: name -> (low, high) of the nominal run (TakeoffSimulation supplies them)."""
        if self.engine not in (0, 1) or isinstance(self.engine, bool):
            raise ParameterError(f"failure engine = {self.engine!r} is not valid: 0 (left) or 1 (right)")
        given = [name for name in ("time_s", "height_ft", "distance_ft") if getattr(self, name) is not None]
        if len(given) > 1:
            raise ParameterError(f"failure trigger sets {' and '.join(given)}: set at most one of time_s, "
                                 "height_ft, distance_ft")
        for name in given:
            value = getattr(self, name)
            low, high = (limits or {}).get(name, (0.0, math.inf))
            unit = "s" if name == "time_s" else "ft"
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) \
                    or not low <= value < high:
                raise ParameterError(f"failure {name} = {value!r} {unit} is outside its valid range {low:g} to "
                                     f"{high:.4g} {unit} (the run without a failure ends there, at "
                                     f"{NOMINAL_END_HEIGHT_FT:g} ft)")
        return self

    @property
    def is_set(self) -> bool:
        return any(v is not None for v in (self.time_s, self.height_ft, self.distance_ft))


@dataclass
class SimulatedState:
    time_s: float  # since brake release
    state: list  # STATE_NAMES, model units (ft, ft/s, rad, rad/s)
    control: list  # thrust lb, stick in, nacelle rad
    power_available_hp: float
    power_required_hp: float
    engine_status: tuple  # (left, right): 0 running, 1 failed
    phase: str  # one of PHASES
    airspeed_kn: float
    flight_path_angle_deg: float
    done: bool
    waiting_for_reference: bool = False  # past the delay with no flyable reference: delay controls held
    time_since_failure_s: float | None = None


# --- integrators: built once per process -----------------------------------------------------------------
@lru_cache(maxsize=None)
def _flight_step() -> ca.Function:
    """RK4 of the core's equations of motion, governor off, power by (18), controls linear over the step.

    (x0, u0, u1, time since failure at the start, duration, power before failure hp, parameters) -> x1.
    """
    m = model()
    p, p_vector = m.parameters, m.parameter_vector
    x, u, t, p_before = ca.SX.sym("x", 7), ca.SX.sym("u", 3), ca.SX.sym("t"), ca.SX.sym("p_before")
    rate = ca.Function("flight_rate", [x, u, t, p_before, p_vector],
                       [m.derivative(x, u, power_available(t, p_before, p), p_vector)])
    X0, U0, U1 = ca.MX.sym("x0", 7), ca.MX.sym("u0", 3), ca.MX.sym("u1", 3)
    T0, H, PB, PV = ca.MX.sym("t0"), ca.MX.sym("duration"), ca.MX.sym("p_before"), ca.MX.sym("p", p_vector.numel())
    h = H / FLIGHT_SUBSTEPS
    xk = X0
    for k in range(FLIGHT_SUBSTEPS):
        def f(sigma, xs):  # sigma: fraction of the whole step
            return rate(xs, U0 + sigma * (U1 - U0), T0 + sigma * H, PB, PV)
        s0, s1 = k / FLIGHT_SUBSTEPS, (k + 1) / FLIGHT_SUBSTEPS
        k1 = f(s0, xk)
        k2 = f(0.5 * (s0 + s1), xk + 0.5 * h * k1)
        k3 = f(0.5 * (s0 + s1), xk + 0.5 * h * k2)
        k4 = f(s1, xk + h * k3)
        xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("flight_step", [X0, U0, U1, T0, H, PB, PV], [xk],
                       ["x0", "u0", "u1", "t0", "duration", "p_before", "p"], ["xf"])


@lru_cache(maxsize=None)
def _delay_step() -> ca.Function:
    """RK4 of takeoff.py's pilot-delay DAE (the one its IDAS integrator integrates), thrust by Newton at each stage.

    (x0, z0 guess, time since failure at the start, duration, p = [stick, nacelle, P before hp, parameters])
    -> (x1, z1) with z = thrust / (W/2).
    """
    oracle = pilot_delay_dae()
    n_p = oracle.size1_in(oracle.index_in("p"))
    t, x, z, p = ca.MX.sym("t"), ca.MX.sym("x", 7), ca.MX.sym("z"), ca.MX.sym("p", n_p)
    residual = ca.Function("governor_residual", [z, ca.vertcat(t, x, p)], [oracle(t=t, x=x, z=z, p=p)["alg"]])
    thrust = ca.rootfinder("delay_thrust", "newton", residual, {"abstol": 1e-12, "max_iter": 30})
    X0, Z0, T0, H, P = ca.MX.sym("x0", 7), ca.MX.sym("z0"), ca.MX.sym("t0"), ca.MX.sym("duration"), \
        ca.MX.sym("p", n_p)
    h = H / DELAY_SUBSTEPS
    xk, zk = X0, Z0

    def f(tt, xs, guess):
        zs = thrust(guess, ca.vertcat(tt, xs, P))
        return oracle(t=tt, x=xs, z=zs, p=P)["ode"], zs

    for k in range(DELAY_SUBSTEPS):
        tk = T0 + k * h
        k1, z1 = f(tk, xk, zk)
        k2, z2 = f(tk + h / 2, xk + h / 2 * k1, z1)
        k3, z3 = f(tk + h / 2, xk + h / 2 * k2, z2)
        k4, _ = f(tk + h, xk + h * k3, z3)
        xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        zk = thrust(z3, ca.vertcat(tk + h, xk, P))
    return ca.Function("delay_step", [X0, Z0, T0, H, P], [xk, zk], ["x0", "z0", "t0", "duration", "p"],
                       ["xf", "zf"])


@lru_cache(maxsize=None)
def _outputs() -> ca.Function:
    """(state, control, parameters) -> [power required ft lb/s, airspeed ft/s, flight-path angle rad]."""
    m = model()
    x, u = ca.SX.sym("x", 7), ca.SX.sym("u", 3)
    out = m.outputs(x, u, 0.0, m.parameter_vector)
    return ca.Function("flight_outputs", [x, u, m.parameter_vector], [ca.vertcat(out[0], out[3], out[4])])


def _climb_rate(state) -> float:
    return float(state[1] * math.sin(state[2]) - state[0] * math.cos(state[2]))  # (6)


def _ground_speed(state) -> float:
    return float(state[1] * math.cos(state[2]) + state[0] * math.sin(state[2]))  # (7)


# --- the nominal procedure ---------------------------------------------------------------------------------
class NominalTakeoff:
    """Kinematics of MODEL.md section 6 and the trims along it, as functions of time since brake release."""

    def __init__(self, procedure: TakeoffProcedure, params: Parameters):
        self.procedure, self.params = procedure, params
        self.acceleration = procedure.acceleration_g * GRAVITY_FT_S2
        self.gamma = math.radians(procedure.climb_angle_deg)
        self.liftoff_speed = procedure.liftoff_speed_kn * KNOT_TO_FT_S
        self.liftoff_time_s = self.liftoff_speed / self.acceleration
        self.ground_run_ft = self.liftoff_speed ** 2 / (2 * self.acceleration)
        self.screen_time_s = self.time_at_height(SCREEN_HEIGHT_FT)
        self.end_time_s = self.time_at_height(NOMINAL_END_HEIGHT_FT)
        # a rejected ground-roll failure accelerates on through the delay, past V_L at the latest
        ground_top_kn = procedure.liftoff_speed_kn + self.acceleration * params.pilot_delay_s / KNOT_TO_FT_S + 1
        self.ground = self._table(0.0, ground_top_kn, 0.0)
        self.climb = self._table(procedure.liftoff_speed_kn, self.speed(self.end_time_s) / KNOT_TO_FT_S + 1,
                                 procedure.climb_angle_deg)

    def _table(self, low_kn, high_kn, gamma_deg) -> CubicSpline:
        """Trims on a grid of speeds: columns thrust lb, stick in, pitch rad, power hp."""
        speeds = np.linspace(low_kn, high_kn, max(4, int(math.ceil((high_kn - low_kn) / TRIM_SPACING_KN)) + 1))
        rows, guess = [], None
        p = self.procedure
        for speed in speeds:
            result = trim(float(speed), gamma_deg, p.nacelle_deg, p.acceleration_g, self.params, guess=guess)
            if result.power_required_hp > self.params.p_aeo_rating_hp:
                raise TrimError(f"the takeoff procedure at {speed:.1f} kn needs {result.power_required_hp:.0f} hp, "
                                f"more than the all-engine rating p_aeo_rating_hp = {self.params.p_aeo_rating_hp:g} hp")
            guess = trim_unknowns(result, self.params)
            rows.append([result.thrust_lb, result.stick_in, math.radians(result.pitch_deg), result.power_required_hp])
        return CubicSpline(speeds * KNOT_TO_FT_S, np.array(rows), axis=0)

    # kinematics
    def _climb_path(self, t: float) -> float:
        tau = t - self.liftoff_time_s
        return self.liftoff_speed * tau + 0.5 * self.acceleration * tau * tau

    def speed(self, t: float) -> float:
        return self.acceleration * t

    def height(self, t: float) -> float:
        return 0.0 if t < self.liftoff_time_s else self._climb_path(t) * math.sin(self.gamma)

    def distance(self, t: float) -> float:
        if t < self.liftoff_time_s:
            return 0.5 * self.acceleration * t * t
        return self.ground_run_ft + self._climb_path(t) * math.cos(self.gamma)

    def _time_along_climb(self, path_ft: float) -> float:
        v, a = self.liftoff_speed, self.acceleration
        return self.liftoff_time_s + (math.sqrt(v * v + 2 * a * path_ft) - v) / a

    def time_at_height(self, height_ft: float) -> float:
        return self._time_along_climb(height_ft / math.sin(self.gamma))

    def time_at_distance(self, distance_ft: float) -> float:
        if distance_ft < self.ground_run_ft:
            return math.sqrt(2 * distance_ft / self.acceleration)
        return self._time_along_climb((distance_ft - self.ground_run_ft) / math.cos(self.gamma))

    def phase(self, t: float) -> str:
        if t < self.liftoff_time_s:
            return "ground_roll"
        return "climb" if t < self.screen_time_s else "climb_out"

    # trims along it
    def trimmed(self, speed_ft_s: float, on_ground: bool) -> tuple[np.ndarray, np.ndarray, float]:
        """Body state (x = h = 0), controls and power (hp) of the procedure's trim at this speed."""
        row = (self.ground if on_ground else self.climb)(speed_ft_s)
        gamma = 0.0 if on_ground else self.gamma
        alpha = row[2] - gamma
        state = np.array([speed_ft_s * math.sin(alpha), speed_ft_s * math.cos(alpha), row[2], 0.0,
                          self.params.rotor_speed_rad_s, 0.0, 0.0])
        return state, np.array([row[0], row[1], math.radians(self.procedure.nacelle_deg)]), float(row[3])

    def exact_trim(self, speed_ft_s: float, on_ground: bool) -> tuple[np.ndarray, np.ndarray, float]:
        """The same, solved by trim.py at exactly this speed (raises TrimError if there is none)."""
        p = self.procedure
        gamma_deg = 0.0 if on_ground else p.climb_angle_deg
        table = self.ground if on_ground else self.climb
        low, high = table.x[0], table.x[-1]
        guess = None
        if low <= speed_ft_s <= high:
            row = table(speed_ft_s)
            guess = [2 * row[0] / self.params.weight_lb, row[1] / self.params.stick_max_in, row[2]]
        result = trim(speed_ft_s / KNOT_TO_FT_S, gamma_deg, p.nacelle_deg, p.acceleration_g, self.params,
                      guess=guess)
        return np.array(result.state), np.array(result.control), result.power_required_hp

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, float]:
        state, control, power = self.trimmed(self.speed(t), t < self.liftoff_time_s)
        state[5], state[6] = self.height(t), self.distance(t)
        return state, control, power

    def trigger_limits(self) -> dict:
        return {"time_s": (0.0, self.end_time_s), "height_ft": (0.0, NOMINAL_END_HEIGHT_FT),
                "distance_ft": (0.0, self.distance(self.end_time_s))}

    def failure_time(self, trigger: FailureTrigger | None) -> float | None:
        if trigger is None or not trigger.is_set:
            return None
        if trigger.time_s is not None:
            return float(trigger.time_s)
        if trigger.height_ft is not None:
            return self.time_at_height(float(trigger.height_ft))
        return self.time_at_distance(float(trigger.distance_ft))


# --- references ----------------------------------------------------------------------------------------------
class Reference:
    """A validated reference: states and controls in model units against time since its start."""

    def __init__(self, reference: dict):
        if not isinstance(reference, dict):
            raise ParameterError(f"reference must be a dict, got {type(reference).__name__}")
        kind = reference.get("kind")
        if kind not in KINDS:
            raise ParameterError(f"reference kind = {kind!r} is not valid: one of {', '.join(KINDS)}")
        self.kind = kind
        self.start_time_s = _finite(reference, "start_time_s")
        self.runway_required_ft = _finite(reference, "runway_required_ft")
        self.braking = bool(reference.get("braking", False))
        missing = [key for key in TRAJECTORY_KEYS if key not in reference]
        if missing:
            raise ParameterError(f"reference lacks {', '.join(missing)} (needs {', '.join(TRAJECTORY_KEYS)})")
        try:
            columns = {key: np.asarray(reference[key], dtype=float).ravel() for key in TRAJECTORY_KEYS}
        except (TypeError, ValueError) as error:
            raise ParameterError(f"reference arrays must be numbers: {error}") from None
        n = len(columns["time_s"])
        wrong = [key for key, value in columns.items() if len(value) != n]
        if n < 2 or wrong:
            raise ParameterError(f"reference arrays must all have the same length >= 2: time_s has {n}"
                                 + (f", {', '.join(wrong)} differ" if wrong else ""))
        bad = [key for key, value in columns.items() if not np.all(np.isfinite(value))]
        if bad:
            raise ParameterError(f"reference {', '.join(bad)} hold non-finite values")
        times = columns["time_s"]
        if times[0] != 0.0 or np.any(np.diff(times) <= 0.0):
            raise ParameterError(f"reference time_s must start at 0 and increase strictly (from "
                                 f"{times[0]:g} to {times[-1]:g} s)")
        self.times = times
        self.end_s = float(times[-1])
        deg = math.pi / 180.0
        self.states = np.column_stack([columns["w_ft_s"], columns["u_ft_s"], columns["theta_deg"] * deg,
                                       columns["q_deg_s"] * deg, columns["omega_rad_s"], columns["h_ft"],
                                       columns["x_ft"]])
        self.controls = np.column_stack([columns["thrust_lb"], columns["stick_in"], columns["nacelle_deg"] * deg])
        end = self.states[-1]
        self.final_climb_rate = _climb_rate(end)
        self.final_ground_speed = _ground_speed(end)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference state and control at simulated time ``t``; past the end the final values, with h and x
        going on at their final rates (the height target of a late touchdown keeps sinking)."""
        tau = t - self.start_time_s
        if tau >= self.end_s:
            state = self.states[-1].copy()
            state[5] += self.final_climb_rate * (tau - self.end_s)
            state[6] += self.final_ground_speed * (tau - self.end_s)
            return state, self.controls[-1].copy()
        tau = max(tau, 0.0)
        i = min(int(np.searchsorted(self.times, tau, side="right")) - 1, len(self.times) - 2)
        f = (tau - self.times[i]) / (self.times[i + 1] - self.times[i])
        return (self.states[i] + f * (self.states[i + 1] - self.states[i]),
                self.controls[i] + f * (self.controls[i + 1] - self.controls[i]))


def _finite(reference: dict, key: str) -> float:
    value = reference.get(key)
    if not isinstance(value, (int, float, np.floating)) or isinstance(value, bool) or not math.isfinite(value):
        raise ParameterError(f"reference {key} = {value!r} must be a finite number")
    return float(value)


def reference_from_report(report, start_time_s: float) -> dict:
    """The reference dict for a solve.solve_case report or an optimal_takeoff.Solution whose t = 0 is
    ``start_time_s`` of the simulation (the end of the pilot delay)."""
    if not isinstance(report, dict):  # a Solution
        report = {"case": report.case, "status": report.status, "trajectory": report.trajectory,
                  "runway_ft": report.runway_ft if report.status == "optimal" else None}
    if report.get("runway_ft") is None:
        raise ParameterError(f"the {report.get('case')} report has no solution (status {report.get('status')!r})")
    return {"kind": report["case"], "start_time_s": float(start_time_s), "runway_required_ft": report["runway_ft"],
            **report["trajectory"]}


# --- the simulation --------------------------------------------------------------------------------------------
class TakeoffSimulation:
    """One takeoff from brake release, advanced by ``step``; see the module docstring for what it flies.

    Raises ParameterError for bad parameters, procedure, trigger or governor and TrimError if the procedure
    has no trim.  After ``done`` further steps return the final state unchanged.
    Attributes for checks and displays: ``events`` (name -> time, x, h, speed; "liftoff", "failure",
    "delay_end" with the state, "screen", "touchdown", "stop", "end"), ``runway_used_ft`` (CTO: x at the
    screen; RTO: stop distance), ``tracking`` (largest errors against the active reference within its
    time span), ``waiting_for_reference``, ``ground_contacts``, ``notes``.
    """

    def __init__(self, params: Parameters, procedure: TakeoffProcedure = TakeoffProcedure(),
                 failure: FailureTrigger | None = None, governor: str = "off", gains: TrackingGains = TrackingGains()):
        if not isinstance(params, Parameters):
            raise ParameterError(f"params must be a Parameters, got {type(params).__name__}")
        if not isinstance(procedure, TakeoffProcedure):
            raise ParameterError(f"procedure must be a TakeoffProcedure, got {type(procedure).__name__}")
        if governor not in GOVERNOR_BOUNDS:
            raise ParameterError(f"governor = {governor!r} is not valid: one of {', '.join(GOVERNOR_BOUNDS)}")
        if failure is not None and not isinstance(failure, FailureTrigger):
            raise ParameterError(f"failure must be a FailureTrigger or None, got {type(failure).__name__}")
        self.params = params.validate()
        self.procedure = procedure.validate()
        self.governor, self.gains = governor, gains
        self.nominal = NominalTakeoff(procedure, params)
        self.failure = failure.validate(self.nominal.trigger_limits()) if failure is not None else None
        self._failure_time = self.nominal.failure_time(self.failure)
        self._p_vector = np.array(self.params.as_vector())
        self._flight, self._delay, self._outputs = _flight_step(), _delay_step(), _outputs()
        self._t = 0.0
        self._x, self._u, self._power_required = self.nominal.at(0.0)
        self._phase = "ground_roll"
        self._on_ground = True
        self._done = False
        self._engines = (0, 0)
        self._decision: str | None = None
        self._latched_decision: str | None = None
        self._reference: Reference | None = None
        self._active: Reference | None = None
        self._mode = "nominal"  # nominal, air_delay, ground_delay, flight, braking, finished
        self._fail_t = self._fail_x = self._p_before = self._z = None
        self._brake_speed = self._brake_start = self._brake_x = None
        self.events: dict = {}
        self.runway_used_ft: float | None = None
        self.tracking = {"max_height_error_ft": 0.0, "max_distance_error_ft": 0.0, "max_speed_error_ft_s": 0.0,
                         "max_pitch_error_deg": 0.0, "max_rotor_speed_error_rad_s": 0.0}
        self.waiting_for_reference = False
        self.ground_contacts = 0
        self.notes: list[str] = []
        self._snapshot = self._make_snapshot()

    # --- the interface -------------------------------------------------------------------------------------
    @property
    def state(self) -> SimulatedState:
        return self._snapshot

    @property
    def power_before_failure_hp(self) -> float | None:
        """P_AEO of eq. (18): what the engines delivered when one failed (None before the failure)."""
        return self._p_before

    def set_decision(self, action: str) -> None:
        """"continue" or "reject", for a failure on the ground roll; read when the engine fails."""
        if action not in DECISIONS:
            raise ParameterError(f"decision = {action!r} is not valid: one of {', '.join(DECISIONS)}")
        if self._latched_decision is not None and action != self._latched_decision:
            self.notes.append(f"decision {action!r} at {self._t:.2f} s came after the failure: "
                              f"{self._latched_decision!r} stands")
        self._decision = action

    def set_reference(self, reference: dict) -> None:
        """The reference to fly after the pilot delay (replaces any earlier one); see the module docstring."""
        self._reference = Reference(reference)

    def step(self, dt_s: float) -> SimulatedState:
        if not isinstance(dt_s, (int, float)) or isinstance(dt_s, bool) or not math.isfinite(dt_s) \
                or not 0.0 < dt_s <= MAX_STEP_S:
            raise ParameterError(f"step dt_s = {dt_s!r} s is outside its valid range (0, {MAX_STEP_S:g}] s")
        end = self._t + float(dt_s)
        while not self._done and end - self._t > 1e-12:
            self._advance(min(end, self._t + CONTROL_PERIOD_S))
        self._snapshot = self._make_snapshot()
        return self._snapshot

    # --- phases ---------------------------------------------------------------------------------------------
    def _advance(self, until: float) -> None:
        """Move on by at most one control period, stopping at the next event."""
        {"nominal": self._fly_nominal, "air_delay": self._fly_air_delay, "ground_delay": self._fly_ground_delay,
         "flight": self._fly_reference, "braking": self._brake}[self._mode](until)

    def _fly_nominal(self, until: float) -> None:
        n = self.nominal
        if self._failure_time is not None and self._t >= self._failure_time:  # a failure at brake release
            self._fail()
            return
        events = [n.liftoff_time_s, n.end_time_s] + ([self._failure_time] if self._failure_time is not None else [])
        t = min([until] + [e for e in events if self._t < e <= until])
        self._t = t
        self._x, self._u, self._power_required = n.at(t)
        self._phase = n.phase(t)
        self._on_ground = t < n.liftoff_time_s
        if not self._on_ground and "liftoff" not in self.events:
            self._event("liftoff")
        if self._failure_time is not None and t >= self._failure_time - 1e-12:
            self._fail()
        elif t >= n.end_time_s - 1e-12:
            self._event("end")
            self._finish("climb_out")

    def _fail(self) -> None:
        n = self.nominal
        self._engines = (1, 0) if self.failure.engine == 0 else (0, 1)
        self._fail_t, self._fail_x, self._phase = self._t, float(self._x[6]), "pilot_delay"
        self._latched_decision = self._decision
        speed = n.speed(self._t)
        if self._on_ground and self._decision == "continue":
            try:  # lift off at once, at the failure speed (decision_point.py)
                state, control, power = n.exact_trim(speed, on_ground=False)
            except TrimError as error:
                self.notes.append(f"no lift-off at {speed / KNOT_TO_FT_S:.1f} kn ({error}): the takeoff is "
                                  "rejected")
            else:
                state[6] = self._fail_x
                self._on_ground = False
                self._start_air_delay(state, control, power)
                self._event("failure", on_ground=True, decision="continue")
                return
        if self._on_ground:
            if self._decision is None:
                self.notes.append("no decision when the engine failed on the ground roll: the takeoff is rejected")
            self._mode, self._p_before = "ground_delay", self._power_required
            self._event("failure", on_ground=True, decision="reject")
            return
        state, control, power = n.exact_trim(speed, on_ground=False)  # at exactly this speed, as initial_condition
        state[5], state[6] = self._x[5], self._x[6]
        self._start_air_delay(state, control, power)
        self._event("failure", on_ground=False)

    def _start_air_delay(self, state, control, power_hp) -> None:
        self._x, self._u, self._p_before = state, control, power_hp
        self._power_required = power_hp
        self._z = 2 * control[0] / self.params.weight_lb
        self._mode = "air_delay"

    def _delay_end(self) -> float:
        return self._fail_t + self.params.pilot_delay_s

    def _fly_air_delay(self, until: float) -> None:
        t_end = min(until, self._delay_end())
        duration = t_end - self._t
        if duration > 0.0:
            p = np.r_[self._u[1], self._u[2], self._p_before, self._p_vector]
            x, z = self._delay(self._x, self._z, self._t - self._fail_t, duration, p)
            self._x, self._z = np.array(x).ravel(), float(z)
            self._u = np.array([self._z * self.params.weight_lb / 2, self._u[1], self._u[2]])
            self._t = t_end
            self._hold_up()
        if self._t >= self._delay_end() - 1e-12:
            self._t = max(self._t, self._delay_end())
            self._event("delay_end", state=self._x.tolist(), control=self._u.tolist())
            self._mode = "flight"
            self._choose_reference()

    def _fly_ground_delay(self, until: float) -> None:
        """The RTO model of decision_point.py: the ground roll goes on at the procedure's acceleration."""
        t_end = min(until, self._delay_end())
        n = self.nominal
        tau = t_end - self._fail_t
        v_fail = n.speed(self._fail_t)
        self._x, self._u, self._power_required = n.trimmed(v_fail + n.acceleration * tau, on_ground=True)
        self._x[6] = self._fail_x + v_fail * tau + 0.5 * n.acceleration * tau * tau
        self._t = t_end
        if t_end >= self._delay_end() - 1e-12:
            self._event("delay_end", state=self._x.tolist(), control=self._u.tolist())
            self._start_braking()

    def _choose_reference(self) -> Reference | None:
        ref = self._reference
        self._active = ref if ref is not None and not ref.braking else None
        self.waiting_for_reference = self._active is None
        if self._active is None:
            self._phase = "pilot_delay"
        else:
            self._phase = "continued_takeoff" if self._active.kind == "cto" else "rejected_takeoff"
        return self._active

    def _fly_reference(self, until: float) -> None:
        ref = self._choose_reference()
        t0, duration = self._t, until - self._t
        if ref is not None and ref.kind == "cto" and t0 - ref.start_time_s >= ref.end_s + REFERENCE_OVERRUN_S:
            self._event("end")
            self._finish("climb_out")
            return
        x0 = self._x
        if ref is None:  # hold the delay's controls
            u0 = u1 = self._u
        else:
            x_ref, u_ref = ref.at(t0)
            self._track(x0, x_ref, ref)
            correction = self._feedback(x0, x_ref)
            u0 = self._clip(u_ref + correction, x0[4])
            u1 = self._clip(ref.at(until)[1] + correction, x0[4])
        x1 = np.array(self._flight(x0, u0, u1, t0 - self._fail_t, duration, self._p_before, self._p_vector)).ravel()
        self._t, self._x, self._u = until, x1, u1
        if ref is not None and ref.kind == "rto" and x1[5] <= 0.0:
            self._touchdown(t0, x0, u0, x1, u1)
            return
        self._hold_up()
        climbing = CTO_CLIMB_RATE_FPM / 60.0
        if ref is not None and ref.kind == "cto" and x1[5] >= SCREEN_HEIGHT_FT and _climb_rate(x1) >= climbing:
            f = 1.0  # where both hold: at the 35 ft crossing if the climb rate is there by then, else here
            if x0[5] < SCREEN_HEIGHT_FT:
                crossing = (SCREEN_HEIGHT_FT - x0[5]) / (x1[5] - x0[5])
                if _climb_rate(x0 + crossing * (x1 - x0)) >= climbing:
                    f = crossing
            self._t = float(t0 + f * duration)
            self._x, self._u = x0 + f * (x1 - x0), u0 + f * (u1 - u0)
            self.runway_used_ft = float(self._x[6])
            self._event("screen")
            self._finish("climb_out")

    def _touchdown(self, t0, x0, u0, x1, u1) -> None:
        f = x0[5] / (x0[5] - x1[5]) if x0[5] > 0.0 else 0.0
        self._t = float(t0 + f * (self._t - t0))
        self._x, self._u = x0 + f * (x1 - x0), u0 + f * (u1 - u0)
        self._x[5] = 0.0
        self._event("touchdown", sink_rate_ft_s=-_climb_rate(self._x), ground_speed_ft_s=_ground_speed(self._x),
                    pitch_deg=math.degrees(self._x[2]))
        self._start_braking()

    def _start_braking(self) -> None:
        self._mode, self._phase, self._on_ground = "braking", "braking", True
        self._brake_start, self._brake_speed, self._brake_x = self._t, max(_ground_speed(self._x), 0.0), self._x[6]
        self._x[3] = 0.0
        self._brake(self._t)

    def _brake(self, until: float) -> None:
        decel = BRAKING_G * GRAVITY_FT_S2
        stop_time = self._brake_start + self._brake_speed / decel
        t = min(until, stop_time)
        tau = t - self._brake_start
        speed = max(self._brake_speed - decel * tau, 0.0)
        theta = self._x[2]
        self._x[0], self._x[1], self._x[5] = speed * math.sin(theta), speed * math.cos(theta), 0.0
        self._x[6] = self._brake_x + self._brake_speed * tau - 0.5 * decel * tau * tau
        self._t = t
        if t >= stop_time - 1e-12:
            self.runway_used_ft = float(self._x[6])
            self._event("stop")
            self._finish("stopped")

    def _finish(self, phase: str) -> None:
        self._phase, self._done, self._mode = phase, True, "finished"
        self.waiting_for_reference = False

    # --- feedback ---------------------------------------------------------------------------------------------
    def _feedback(self, x, x_ref) -> np.ndarray:
        g = self.gains
        deg = 180.0 / math.pi
        stick = g.pitch_in_per_deg * (x[2] - x_ref[2]) * deg + g.pitch_rate_in_per_deg_s * (x[3] - x_ref[3]) * deg
        thrust = -g.height_lb_per_ft * (x[5] - x_ref[5]) - g.climb_rate_lb_per_ft_s * (_climb_rate(x)
                                                                                         - _climb_rate(x_ref))
        if self.governor == "on":  # a slow rotor sheds thrust, as a governor's collective would
            thrust += g.rotor_speed_lb_per_rad_s * (x[4] - x_ref[4])
        return np.array([thrust, stick, 0.0])

    def _clip(self, control, rotor_speed) -> np.ndarray:
        p = self.params
        per_ct = p.air_density * p.disc_area_ft2 * (rotor_speed * p.rotor_radius_ft) ** 2 * p.solidity
        return np.array([min(max(control[0], p.ct_min_over_sigma * per_ct), p.ct_max_over_sigma * per_ct),
                         min(max(control[1], -p.stick_max_in), p.stick_max_in),
                         min(max(control[2], math.radians(p.nacelle_min_deg)), math.radians(p.nacelle_max_deg))])

    def _track(self, x, x_ref, ref: Reference) -> None:
        if not 0.0 <= self._t - ref.start_time_s <= ref.end_s:
            return
        errors = {"max_height_error_ft": abs(x[5] - x_ref[5]), "max_distance_error_ft": abs(x[6] - x_ref[6]),
                  "max_speed_error_ft_s": math.hypot(x[0] - x_ref[0], x[1] - x_ref[1]),
                  "max_pitch_error_deg": abs(math.degrees(x[2] - x_ref[2])),
                  "max_rotor_speed_error_rad_s": abs(x[4] - x_ref[4])}
        for key, value in errors.items():
            self.tracking[key] = max(self.tracking[key], float(value))

    def _hold_up(self) -> None:
        """Outside an RTO the runway holds the aircraft up: no height below 0, no sinking into it."""
        if self._x[5] >= 0.0:
            return
        self.ground_contacts += 1
        self._x[5] = 0.0
        if _climb_rate(self._x) < 0.0:
            speed, theta = _ground_speed(self._x), self._x[2]
            self._x[0], self._x[1] = speed * math.sin(theta), speed * math.cos(theta)

    # --- reporting -------------------------------------------------------------------------------------------
    def _event(self, name: str, **extra) -> None:
        self.events[name] = {"time_s": float(self._t), "x_ft": float(self._x[6]), "h_ft": float(self._x[5]),
                             "speed_kn": math.hypot(self._x[0], self._x[1]) / KNOT_TO_FT_S, **extra}

    def _make_snapshot(self) -> SimulatedState:
        x, u = self._x, self._u
        required, airspeed, gamma = (float(v) for v in np.array(self._outputs(x, u, self._p_vector)).ravel())
        if self._fail_t is None:  # the trim's power, and the engines deliver just that
            required_hp = available_hp = self._power_required
            since = None
        else:
            required_hp = required / HP_TO_FT_LB_S
            since = self._t - self._fail_t
            available_hp = float(power_available(since, self._p_before, self.params)) / HP_TO_FT_LB_S
        if self._on_ground:
            gamma = 0.0
        return SimulatedState(
            time_s=self._t, state=[float(v) for v in x], control=[float(v) for v in u],
            power_available_hp=float(available_hp), power_required_hp=float(required_hp),
            engine_status=self._engines, phase=self._phase, airspeed_kn=airspeed / KNOT_TO_FT_S,
            flight_path_angle_deg=math.degrees(gamma), done=self._done,
            waiting_for_reference=self.waiting_for_reference, time_since_failure_s=since)
