"""Closed-loop simulation of one takeoff, step by step: the core of the ROS simulator node (no ROS here).

Phases (``SimulatedState.phase``) and how each is flown:

* ``ground_roll``, ``climb``, ``climb_out`` -- the nominal short takeoff of MODEL.md section 6 (nominal.py): ground
  roll at the procedure's nacelle angle with constant acceleration a to V_L, then the climb at gamma_0 with the same
  acceleration along the path, the augmented trims along it. Without a failure the climb goes on past the screen
  height (``climb_out`` from there) and the run ends (``done``) at NOMINAL_END_HEIGHT_FT = 50 ft.
* ``pilot_delay`` -- the failure: the engine status flips, and for params.pilot_delay_s stick and nacelle are
  frozen, the governor law (48) sets thrust and the power decays by (18) from the power before the failure.  In the
  air the state at the failure is the augmented trim at the failure speed (as pilot_delay.initial_condition) and the
  DAE integrated is the optimiser's own (``pilot_delay.pilot_delay_dae``, thrust the algebraic variable), stepped by
  RK4 with the thrust solved by Newton at every stage (integrators.py).  A failure on the ground roll is handled as
  the decision analysis models it: with the decision "continue" the aircraft lifts off at once at the failure speed
  (state = the gamma_0 climb trim at that speed, h = 0) and the delay is flown in the air; with "reject" it is
  procedure.GroundRejection: the ground roll going on at the procedure's acceleration through the delay, then
  ``braking`` at params.braking_g to a stop. The decision is the one set (``set_decision``) when the engine fails;
  if none was set by then the takeoff is rejected (and so it is if "continue" finds no lift-off trim at that speed:
  ``notes`` says so).
* ``continued_takeoff`` / ``rejected_takeoff`` -- after the delay the
  active reference (``set_reference``, a reference.FlightReference) is
  flown: its controls, linear in time between its points, plus the tracking feedback (tracking.py),
  integrated by RK4 substeps of the core's equations of motion (dynamics.model(), eqs. 1-7) with the
  governor off: rotor speed a free state, the power the reference's power fraction of eq. (18).  A CTO ends
  (``climb_out``, ``done``) at the first instant at the screen height with the climb-out rate (rules.py, less
  CLIMB_OUT_RATE_MARGIN_FPM) -- the runway used is x there -- or REFERENCE_OVERRUN_S after the reference's
  last point, its final controls held meanwhile (the runway used x there if above the screen, else none).
  An RTO is flown to touchdown (h = 0) -- after the
  reference's end with its final controls held and the height target
  extrapolated at the final sink rate -- then ``braking`` (procedure.Braking) from the touchdown ground
  speed to ``stopped``; the runway used is the stop distance.  Until a flyable reference arrives the delay's
  controls are held (governor off) and ``waiting_for_reference`` is set; the phase stays ``pilot_delay``.
* ``braking`` / ``stopped`` -- on the runway: ground speed falling at the braking
  deceleration, attitude, rotor speed and controls held as they were at touchdown.

The wind is the parameters' steady wind_kn plus the ``gusts`` (wind.py), set at every step.
Below 0 ft outside an RTO the runway holds the aircraft up: h is set to 0
and the sinking part of the velocity removed (no bounce, no friction;
``ground_contacts`` counts it).  The ground-roll phases have no such model
at all, only the procedure's kinematics.

Building the model, the trim table and the integrators takes a few seconds once per process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.parameters import ParameterError, Parameters
from ..model.rotor import power_available
from ..model.states import (DISTANCE, HEIGHT, PITCH, PITCH_RATE, ROTOR_SPEED, U, W, airspeed_ft_s, climb_rate_ft_s,
                            ground_speed_ft_s)
from ..model.units import HP_TO_FT_LB_S, KNOT_TO_FT_S
from ..takeoff.procedure import Braking, GroundRejection, TakeoffProcedure
from ..takeoff.rules import (CLIMB_OUT_RATE_FPM, CONTINUE, CTO, DECISIONS, REJECT, RTO, SCREEN_HEIGHT_FT,
                             check_governor)
from ..model.trim import TrimError
from .integrators import delay_step, flight_outputs, flight_step
from .nominal import FailureTrigger, NominalTakeoff
from .reference import FlightReference
from .wind import AirMass, Gusts
from .tracking import TRACKING_ERRORS, TrackingGains, clipped, feedback, record_errors

CONTROL_PERIOD_S = 0.02  # longest interval between feedback updates; a longer step() is split
REFERENCE_OVERRUN_S = 1.0  # a CTO short of the screen at the reference's end may go on this long
# climbed out: at the screen with (36)'s rate less this (1 %): the optimum ends on (36)'s bound, a tracked flight
# meets it to the tracking's precision, not to the digit (99.97 ft/min: docs/advisory.md, lift-off envelope)
CLIMB_OUT_RATE_MARGIN_FPM = 1.0
MAX_STEP_S = 1.0


@dataclass
class SimulatedState:
    time_s: float  # since brake release
    state: list  # states.STATE_NAMES, model units (ft, ft/s, rad, rad/s)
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
    wind_kn: float = 0.0  # the headwind at the aircraft: steady plus gusts (wind.py)
    ground_speed_kn: float = 0.0  # along the runway, x' of eq. (7)
    power_fraction: float = 1.0  # the share of power_available_hp the engines deliver (less in a rejection)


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
                 failure: FailureTrigger | None = None, governor: str = "off", gains: TrackingGains = TrackingGains(),
                 gusts: Gusts | None = None):
        if not isinstance(params, Parameters):
            raise ParameterError(f"params must be a Parameters, got {type(params).__name__}")
        if not isinstance(procedure, TakeoffProcedure):
            raise ParameterError(f"procedure must be a TakeoffProcedure, got {type(procedure).__name__}")
        check_governor(governor)
        if failure is not None and not isinstance(failure, FailureTrigger):
            raise ParameterError(f"failure must be a FailureTrigger or None, got {type(failure).__name__}")
        self.params = params.validate()
        self.procedure = procedure.validate()
        self.governor, self.gains = governor, gains
        self.nominal = NominalTakeoff(procedure, params)
        self.failure = failure.validate(self.nominal.trigger_limits()) if failure is not None else None
        self._failure_time = self.nominal.failure_time(self.failure)
        self._air = AirMass(self.params, gusts)  # the parameter vector, its wind the steady wind plus the gusts
        self._flight, self._delay, self._outputs = flight_step(), delay_step(), flight_outputs()
        self._t = 0.0
        self._x, self._u, self._power_required = self.nominal.at(0.0)
        self._phase = "ground_roll"
        self._on_ground = True
        self._done = False
        self._engines = (0, 0)
        self._decision: str | None = None
        self._latched_decision: str | None = None
        self._reference: FlightReference | None = None
        self._active: FlightReference | None = None
        self._mode = "nominal"  # nominal, air_delay, ground_delay, flight, braking, finished
        self._fail_t = self._p_before = self._z = None
        self._rejection: GroundRejection | None = None
        self._braking: Braking | None = None
        self._brake_start = None
        self.events: dict = {}
        self.runway_used_ft: float | None = None
        self.tracking = dict.fromkeys(TRACKING_ERRORS, 0.0)
        self.waiting_for_reference = False
        self.ground_contacts = 0
        self.notes: list[str] = []
        self.power_fraction = 1.0  # the share of P_a the engines deliver (the active reference's)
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
        """CONTINUE or REJECT (rules.py), for a failure on the ground roll; read when the engine fails."""
        if action not in DECISIONS:
            raise ParameterError(f"decision = {action!r} is not valid: one of {', '.join(DECISIONS)}")
        if self._latched_decision is not None and action != self._latched_decision:
            self.notes.append(f"decision {action!r} at {self._t:.2f} s came after the failure: "
                              f"{self._latched_decision!r} stands")
        self._decision = action

    def set_reference(self, reference: FlightReference) -> None:
        """The reference to fly after the pilot delay (replaces any earlier one); see the module docstring."""
        if not isinstance(reference, FlightReference):
            raise ParameterError(f"reference must be a FlightReference, got {type(reference).__name__}")
        self._reference = reference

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
        self._air.advance(self._t, self._x[HEIGHT], airspeed_ft_s(self._x, self._air.headwind_kn * KNOT_TO_FT_S))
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
        self._fail_t, self._phase = self._t, "pilot_delay"
        fail_x = float(self._x[DISTANCE])
        self._latched_decision = self._decision
        speed = n.speed(self._t)
        if self._on_ground and self._decision == CONTINUE:
            try:  # lift off at once, at the failure speed (the decision analysis' ground CTO)
                state, control, power = n.exact_trim(speed, on_ground=False)
            except TrimError as error:
                self.notes.append(f"no lift-off at {speed / KNOT_TO_FT_S:.1f} kn ({error}): the takeoff is "
                                  "rejected")
            else:
                state[DISTANCE] = fail_x
                self._on_ground = False
                self._start_air_delay(state, control, power)
                self._event("failure", on_ground=True, decision=CONTINUE)
                return
        if self._on_ground:
            if self._decision is None:
                self.notes.append("no decision when the engine failed on the ground roll: the takeoff is rejected")
            self._mode, self._p_before = "ground_delay", self._power_required
            self._rejection = GroundRejection(fail_x, speed, self.procedure.acceleration_g, self.params.pilot_delay_s,
                                              self.params.braking_g)
            self._event("failure", on_ground=True, decision=REJECT)
            return
        state, control, power = n.exact_trim(speed, on_ground=False)  # at exactly this speed, as initial_condition
        state[HEIGHT], state[DISTANCE] = self._x[HEIGHT], self._x[DISTANCE]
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
            frozen = np.r_[self._u[1], self._u[2], self._p_before, self._air.vector]  # stick, nacelle, P
            x, z = self._delay(self._x, self._z, self._t - self._fail_t, duration, frozen)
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
        """procedure.GroundRejection: the ground roll goes on at the procedure's acceleration."""
        t_end = min(until, self._delay_end())
        distance, speed = self._rejection.during_delay(t_end - self._fail_t)
        self._x, self._u, self._power_required = self.nominal.trimmed(speed, on_ground=True)
        self._x[DISTANCE] = distance
        self._t = t_end
        if t_end >= self._delay_end() - 1e-12:
            self._event("delay_end", state=self._x.tolist(), control=self._u.tolist())
            self._start_braking()

    def _choose_reference(self) -> FlightReference | None:
        self._active = self._reference
        self.waiting_for_reference = self._active is None
        if self._active is None:
            self._phase = "pilot_delay"
        else:
            self._phase = "continued_takeoff" if self._active.problem == CTO else "rejected_takeoff"
        return self._active

    def _fly_reference(self, until: float) -> None:
        ref = self._choose_reference()
        t0, duration = self._t, until - self._t
        if ref is not None and ref.problem == CTO and t0 - ref.start_time_s >= ref.end_s + REFERENCE_OVERRUN_S:
            if self._x[HEIGHT] >= SCREEN_HEIGHT_FT:  # above the screen, the climb short of (36): done here
                self.runway_used_ft = float(self._x[DISTANCE])
                self.notes.append(f"CTO above {SCREEN_HEIGHT_FT:g} ft short of the climb-out rate: runway used at its end")
            self._event("end")
            self._finish("climb_out")
            return
        x0 = self._x
        k0 = k1 = 1.0  # the share of P_a the engines deliver: the reference's (a rejection may lower it)
        if ref is None:  # hold the delay's controls
            u0 = u1 = self._u
        else:
            x_ref, u_ref, k0 = ref.at(t0)
            _, u_ref_end, k1 = ref.at(until)
            if 0.0 <= t0 - ref.start_time_s <= ref.end_s:
                record_errors(self.tracking, x0, x_ref)
            correction = feedback(x0, x_ref, self.gains, self.governor)
            u0 = clipped(u_ref + correction, x0[ROTOR_SPEED], self.params)
            u1 = clipped(u_ref_end + correction, x0[ROTOR_SPEED], self.params)
        x1 = np.array(self._flight(x0, u0, u1, t0 - self._fail_t, duration, self._p_before, self._air.vector,
                                   k0, k1)).ravel()
        self._t, self._x, self._u, self.power_fraction = until, x1, u1, k1
        if ref is not None and ref.problem == RTO and x1[HEIGHT] <= 0.0:
            self._touchdown(t0, x0, u0, x1, u1)
            return
        self._hold_up()
        climbing = (CLIMB_OUT_RATE_FPM - CLIMB_OUT_RATE_MARGIN_FPM) / 60.0
        if ref is not None and ref.problem == CTO and x1[HEIGHT] >= SCREEN_HEIGHT_FT \
                and climb_rate_ft_s(x1) >= climbing:
            f = 1.0  # where both hold: at the screen crossing if the climb rate is there by then, else here
            if x0[HEIGHT] < SCREEN_HEIGHT_FT:
                crossing = (SCREEN_HEIGHT_FT - x0[HEIGHT]) / (x1[HEIGHT] - x0[HEIGHT])
                if climb_rate_ft_s(x0 + crossing * (x1 - x0)) >= climbing:
                    f = crossing
            self._t = float(t0 + f * duration)
            self._x, self._u = x0 + f * (x1 - x0), u0 + f * (u1 - u0)
            self.runway_used_ft = float(self._x[DISTANCE])
            self._event("screen")
            self._finish("climb_out")

    def _touchdown(self, t0, x0, u0, x1, u1) -> None:
        f = x0[HEIGHT] / (x0[HEIGHT] - x1[HEIGHT]) if x0[HEIGHT] > 0.0 else 0.0
        self._t = float(t0 + f * (self._t - t0))
        self._x, self._u = x0 + f * (x1 - x0), u0 + f * (u1 - u0)
        self._x[HEIGHT] = 0.0
        self._event("touchdown", sink_rate_ft_s=-climb_rate_ft_s(self._x),
                    ground_speed_ft_s=ground_speed_ft_s(self._x), pitch_deg=math.degrees(self._x[PITCH]))
        self._start_braking()

    def _start_braking(self) -> None:
        self._mode, self._phase, self._on_ground = "braking", "braking", True
        self._brake_start = self._t
        self._braking = Braking(float(self._x[DISTANCE]), max(ground_speed_ft_s(self._x), 0.0), self.params.braking_g)
        self._x[PITCH_RATE] = 0.0
        self._brake(self._t)

    def _brake(self, until: float) -> None:
        """procedure.Braking from the touchdown (or the end of a ground delay) on, attitude held."""
        stop_time = self._brake_start + self._braking.stop_time_s
        t = min(until, stop_time)
        distance, speed = self._braking.at(t - self._brake_start)
        pitch = self._x[PITCH]
        self._x[W], self._x[U], self._x[HEIGHT] = speed * math.sin(pitch), speed * math.cos(pitch), 0.0
        self._x[DISTANCE] = distance
        self._t = t
        if t >= stop_time - 1e-12:
            self.runway_used_ft = float(self._x[DISTANCE])
            self._event("stop")
            self._finish("stopped")

    def _finish(self, phase: str) -> None:
        self._phase, self._done, self._mode = phase, True, "finished"
        self.waiting_for_reference = False

    def _hold_up(self) -> None:
        """Outside an RTO the runway holds the aircraft up: no height below 0, no sinking into it."""
        if self._x[HEIGHT] >= 0.0:
            return
        self.ground_contacts += 1
        self._x[HEIGHT] = 0.0
        if climb_rate_ft_s(self._x) < 0.0:
            speed, pitch = ground_speed_ft_s(self._x), self._x[PITCH]
            self._x[W], self._x[U] = speed * math.sin(pitch), speed * math.cos(pitch)

    # --- reporting -------------------------------------------------------------------------------------------
    def _event(self, name: str, **extra) -> None:
        self.events[name] = {"time_s": float(self._t), "x_ft": float(self._x[DISTANCE]),
                             "h_ft": float(self._x[HEIGHT]),
                             "speed_kn": airspeed_ft_s(self._x, self._air.headwind_kn * KNOT_TO_FT_S) / KNOT_TO_FT_S,
                             **extra}

    def _make_snapshot(self) -> SimulatedState:
        x, u = self._x, self._u
        required, airspeed, gamma = (float(v) for v in
                                     np.array(self._outputs(x, u, self._air.vector)).ravel())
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
            flight_path_angle_deg=math.degrees(gamma), done=self._done, wind_kn=self._air.headwind_kn,
            ground_speed_kn=ground_speed_ft_s(x) / KNOT_TO_FT_S,
            waiting_for_reference=self.waiting_for_reference, time_since_failure_s=since,
            power_fraction=self.power_fraction)
