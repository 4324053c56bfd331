"""Offline analysis of a recorded run: what the advisor decided and when, and how well the plan was flown.

``analyze`` reduces a RecordedRun (bag_reader.py) to one JSON-ready summary: the decision and its timing,
runway planned against used, tracking error against the active reference, constraint violations (the
limits of takeoff/rules.py and the parameter set), advisory latency and status counts; ``summary_text``
prints it; analysis_figure.py draws it.
"""

from __future__ import annotations


import numpy as np

from ..model.parameters import Parameters
from ..takeoff.rules import (CLIMB_OUT_RATE_FPM, CTO, ENGINES, ON_THE_GROUND, PHASES, PROBLEM_OF, ROTOR_SPEED_RATIO,
                             SCREEN_HEIGHT_FT)
from .bag_reader import ADVISORY_TOPIC, STATE_FIELDS, Codes, RecordedReference, RecordedRun

TRACKED = ("height_ft", "distance_ft", "pitch_deg", "airspeed_kn")
# When no state says STOPPED, on the runway and slower than this counts as stopped: far below any speed
# the RTO brakes from, far above the integrator's residual creep.
STOPPED_SPEED_FT_S = 0.5


def _first(mask: np.ndarray) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if len(hits) else None


def _counts(names: tuple, values: np.ndarray) -> dict[str, int]:
    counts = {name: 0 for name in names}
    for value in values:
        name = Codes.name(names, int(value))
        counts[name] = counts.get(name, 0) + 1
    return counts


def _crossing(states: dict, name: str, level: float, start: int) -> dict | None:
    """Every column where states[name] first reaches level at or after index start, linear between samples."""
    y = states[name]
    at = _first(y[start:] >= level)
    if at is None:
        return None
    at += start
    if at == start or y[at] == y[at - 1]:
        return {column: float(states[column][at]) for column in STATE_FIELDS}
    fraction = (level - y[at - 1]) / (y[at] - y[at - 1])
    return {column: float(states[column][at - 1] + fraction * (states[column][at] - states[column][at - 1]))
            for column in STATE_FIELDS}


def _time_at_stamp(states: dict, stamp_ns: int) -> float | None:
    """Simulated time of the last state published at or before a wall-clock stamp."""
    before = int(np.searchsorted(states["stamp_ns"], stamp_ns, side="right"))
    return float(states["time_s"][before - 1]) if before else None


def _in_effect(references: list[RecordedReference], stamps_ns: np.ndarray) -> np.ndarray:
    """Index of the reference last published at or before each stamp (-1: none yet)."""
    published = np.array([r.stamp_ns for r in references], dtype=np.int64)
    return np.searchsorted(published, stamps_ns, side="right") - 1


def _violations(name: str, values: np.ndarray, times: np.ndarray, checked: np.ndarray, low: float | None,
                high: float | None, unit: str) -> dict:
    """Samples outside [low, high] among the checked ones, and the one furthest outside."""
    excess = np.zeros(values.shape)
    if low is not None:
        excess = np.maximum(excess, low - values)
    if high is not None:
        excess = np.maximum(excess, values - high)
    bad = checked & (excess > 0)
    entry = {"limit": [low, high], "unit": unit, "samples": int(checked.sum()), "count": int(bad.sum()),
             "worst": None, "time_s": None}
    if bad.any():
        worst = int(np.flatnonzero(bad)[np.argmax(excess[bad])])
        entry.update(worst=float(values[worst]), time_s=float(times[worst]))
    return {name: entry}


def _state_at(states: dict, index: int, codes: Codes) -> dict:
    return {"time_s": float(states["time_s"][index]), "distance_ft": float(states["distance_ft"][index]),
            "height_ft": float(states["height_ft"][index]), "airspeed_kn": float(states["airspeed_kn"][index]),
            "phase": codes.name(codes.phases, int(states["phase"][index]))}


def analyze(recording: RecordedRun, params: Parameters | None = None) -> dict:
    """The decision and its timing, runway planned and used, tracking, constraint violations and latency."""
    params = params or Parameters()
    states, advisories, codes = recording.states, recording.advisories, recording.codes
    t = states["time_s"]
    notes = list(recording.notes)

    failed_at = _first(states["engine_failed"])
    failure = None
    if failed_at is None:
        notes.append("no engine failure in the recording")
    else:
        failure = _state_at(states, failed_at, codes)
        failure["engines"] = [ENGINES[i] for i in
                              np.flatnonzero(states["engine_status"][failed_at] == codes.engine_failed)]

    answered = advisories["status"] != codes.value(codes.statuses, "STALE")
    if not advisories["status"].size:
        notes.append(f"no {ADVISORY_TOPIC} messages")
    tdp_index = _first(advisories["past_tdp"].astype(bool))
    past_tdp = None if tdp_index is None else {
        "state_time_s": float(advisories["state_time_s"][tdp_index]),
        "tdp_distance_ft": float(advisories["tdp_distance_ft"][tdp_index]),
        "tdp_height_ft": float(advisories["tdp_height_ft"][tdp_index]),
        "tdp_speed_kn": float(advisories["tdp_speed_kn"][tdp_index])}

    detected_at = _first(advisories["engine_failed"].astype(bool))
    detected = None
    if detected_at is not None:
        detected = {"state_time_s": float(advisories["state_time_s"][detected_at]),
                    "action": codes.name(codes.actions, int(advisories["action"][detected_at])),
                    "past_tdp": bool(advisories["past_tdp"][detected_at]),
                    "delay_after_failure_s": None, "latency_after_failure_ms": None}
        if failure is not None:
            detected["delay_after_failure_s"] = detected["state_time_s"] - failure["time_s"]
            detected["latency_after_failure_ms"] = (int(advisories["stamp_ns"][detected_at])
                                                    - int(states["stamp_ns"][failed_at])) / 1e6
    elif failure is not None:
        notes.append("the advisor never reported the engine failure")

    active = sorted((r for r in recording.references_on("active") if r.active), key=lambda r: r.stamp_ns)
    active_summary = None
    if active:
        first, flown = active[0], active[-1]
        active_summary = {**flown.describe(codes), "published": len(active),
                          "first_source": codes.name(codes.sources, first.source),
                          "published_at_state_time_s": _time_at_stamp(states, first.stamp_ns),
                          "replan_latency_ms": None}
        if failure is not None:
            active_summary["replan_latency_ms"] = (first.stamp_ns - int(states["stamp_ns"][failed_at])) / 1e6
    elif failure is not None:
        notes.append("no active reference trajectory was published after the failure")

    problem, problem_from = None, None  # CTO or RTO, as the messages name them
    if active:
        problem, problem_from = codes.name(codes.problems, active[-1].problem), "active reference"
    elif detected is not None:
        problem, problem_from = PROBLEM_OF[detected["action"].lower()].upper(), "advisory action"

    runway = _runway(recording, problem, failed_at, active, notes)
    runway["kind"], runway["kind_from"] = problem, problem_from
    at_failure = _at_failure(recording, failed_at, runway)

    return {
        "bag": str(recording.path),
        "topics": recording.topics,
        "recording": {"states": int(len(t)), "advisories": int(advisories["status"].size),
                      "first_time_s": float(t[0]), "last_time_s": float(t[-1]),
                      "state_rate_hz": float((len(t) - 1) / (t[-1] - t[0])) if t[-1] > t[0] else None},
        "decision": {"past_tdp": past_tdp, "failure": failure, "detected": detected,
                     "active_reference": active_summary, "at_failure": at_failure},
        "runway": runway,
        "tracking": _tracking(states, active, notes),
        "constraints": _constraints(states, codes, params, problem, failed_at, active, runway),
        "advisory_latency": _latency(advisories, answered, notes),
        "advisory_status": _counts(codes.statuses, advisories["status"]),
        "plan_status": _counts(codes.plan_statuses, advisories["plan_status"]),
        "authentication": recording.authentication,  # None: no key given to check the messages with
        "notes": notes,
    }


def _last_advisory_before(recording: RecordedRun, failed_at: int) -> int | None:
    """The last valid advisory for a state before the failure: the advice that stood."""
    states, advisories, codes = recording.states, recording.advisories, recording.codes
    stale = codes.value(codes.statuses, "STALE")
    before = np.flatnonzero((advisories["state_stamp_ns"] <= int(states["stamp_ns"][failed_at]))
                            & (advisories["status"] != stale) & ~advisories["engine_failed"].astype(bool))
    return int(before[-1]) if before.size else None


def _at_failure(recording: RecordedRun, failed_at: int | None, runway: dict) -> dict | None:
    """The advice that stood when the engine failed (advised action, reason, CTO and RTO runway required and
    where they came from, the performance estimate) and the runway the takeoff then used."""
    if failed_at is None:
        return None
    index = _last_advisory_before(recording, failed_at)
    if index is None:
        return {"advised_action": None, "runway_used_ft": runway["used_ft"]}
    advisories, codes = recording.advisories, recording.codes
    name = lambda names, field: (codes.name(names, int(advisories[field][index]))  # noqa: E731
                                 if int(advisories[field][index]) >= 0 else None)
    number = lambda field: (float(advisories[field][index])  # noqa: E731
                            if np.isfinite(advisories[field][index]) else None)
    return {"state_time_s": float(advisories["state_time_s"][index]),
            "advised_action": name(codes.actions, "action"),
            "procedural_action": name(codes.actions, "procedural_action"),
            "reason": name(codes.reasons, "reason"), "reason_detail": str(advisories["reason_detail"][index]),
            "cto_runway_required_ft": number("cto_runway_required_ft"),
            "rto_runway_required_ft": number("rto_runway_required_ft"),
            "cto_source": name(codes.runway_sources, "cto_source"),
            "rto_source": name(codes.runway_sources, "rto_source"),
            "performance": name(codes.performance, "performance"),
            "estimated_weight_lb": number("estimated_weight_lb"),
            "measured_acceleration_g": number("measured_acceleration_g"),
            "whatif_uses_estimate": (bool(advisories["whatif_uses_estimate"][index])
                                     if advisories["whatif_uses_estimate"][index] >= 0 else None),
            "runway_used_ft": runway["used_ft"]}


def _runway(recording: RecordedRun, problem: str | None, failed_at: int | None, active: list[RecordedReference],
            notes: list[str]) -> dict:
    states, advisories, codes = recording.states, recording.advisories, recording.codes
    runway = {"planned_ft": None, "precomputed_ft": None, "precomputed_failure_distance_ft": None,
              "advisory_required_ft": None, "used_ft": None, "used_at_time_s": None, "used_minus_planned_ft": None,
              "runway_available_ft": None, "margin_ft": None}
    available = advisories["runway_available_ft"][np.isfinite(advisories["runway_available_ft"])]
    if available.size:
        runway["runway_available_ft"] = float(available[-1])
    if problem is None or failed_at is None:
        return runway
    if active:
        runway["planned_ft"] = active[-1].runway_required_ft
    failure_stamp = int(states["stamp_ns"][failed_at])
    plans = [r for r in recording.references_on(problem.lower()) if r.stamp_ns <= failure_stamp]
    if plans:
        plan = max(plans, key=lambda r: r.stamp_ns)
        runway["precomputed_ft"] = plan.runway_required_ft
        runway["precomputed_failure_distance_ft"] = plan.failure_distance_ft
    stood = _last_advisory_before(recording, failed_at)
    if stood is not None:
        runway["advisory_required_ft"] = float(advisories[f"{problem.lower()}_runway_required_ft"][stood])

    if problem == CTO.upper():
        # the simulator's own end of the takeoff (TakeoffSimulation.runway_used_ft, the rule of the campaign and
        # the tests): the first state of CLIMB_OUT, where the screen height and the climb-out rate both hold on
        # the CTO; a crossing of the screen height in the pilot delay, before the aircraft settles into its
        # climb, is not the end of the takeoff
        climbed_out = _first((states["phase"][failed_at:] == codes.value(codes.phases, "CLIMB_OUT"))
                             & (states["height_ft"][failed_at:] >= SCREEN_HEIGHT_FT - 1e-6))  # not below it
        crossing = None if climbed_out is not None else _crossing(states, "height_ft", SCREEN_HEIGHT_FT, failed_at)
        if climbed_out is not None:
            runway["used_ft"] = float(states["distance_ft"][failed_at + climbed_out])
            runway["used_at_time_s"] = float(states["time_s"][failed_at + climbed_out])
        elif crossing is None:
            notes.append(f"the CTO never reached {SCREEN_HEIGHT_FT:g} ft in the recording")
        else:
            runway["used_ft"], runway["used_at_time_s"] = crossing["distance_ft"], crossing["time_s"]
            notes.append(f"the CTO never reached its climb-out in the recording: the runway used is where it first "
                         f"reached {SCREEN_HEIGHT_FT:g} ft")
    else:
        stopped = states["phase"] == codes.value(codes.phases, "STOPPED")
        if not stopped.any():
            stopped = (states["height_ft"] <= 0.0) & (states["u_ft_s"] <= STOPPED_SPEED_FT_S)
        at = _first(stopped[failed_at:])
        if at is None:
            notes.append("the RTO did not come to a stop in the recording")
        else:
            runway["used_ft"] = float(states["distance_ft"][failed_at + at])
            runway["used_at_time_s"] = float(states["time_s"][failed_at + at])
    if runway["used_ft"] is not None:
        if runway["planned_ft"] is not None:
            runway["used_minus_planned_ft"] = runway["used_ft"] - runway["planned_ft"]
        if runway["runway_available_ft"] is not None:
            runway["margin_ft"] = runway["runway_available_ft"] - runway["used_ft"]
    return runway


def _tracking(states: dict, active: list[RecordedReference], notes: list[str]) -> dict | None:
    """Flown minus reference, with the active reference in effect when each state was published."""
    if not active:
        return None
    t = states["time_s"]
    which = _in_effect(active, states["stamp_ns"])
    errors = {name: np.full(t.shape, np.nan) for name in TRACKED}
    for index, reference in enumerate(active):
        mine = which == index
        for name in TRACKED:
            errors[name][mine] = states[name][mine] - reference.at(t[mine], name)
    compared = np.isfinite(errors["distance_ft"])
    if not compared.any():
        notes.append("no state falls inside the active reference trajectory")
        return {"samples": 0, "references": len(active), "from_time_s": None, "to_time_s": None}
    result = {"samples": int(compared.sum()), "references": int(len(set(which[compared]))),
              "from_time_s": float(t[compared][0]), "to_time_s": float(t[compared][-1])}
    for name in TRACKED:
        valid = np.isfinite(errors[name])
        e = errors[name][valid]
        worst = int(np.argmax(np.abs(e)))
        result[name] = {"max_abs": float(abs(e[worst])), "at_time_s": float(t[valid][worst]),
                        "rms": float(np.sqrt(np.mean(e ** 2))), "mean": float(np.mean(e))}
    return result


def _constraints(states: dict, codes: Codes, params: Parameters, problem: str | None, failed_at: int | None,
                 active: list[RecordedReference], runway: dict) -> dict:
    t, phase = states["time_s"], states["phase"]
    everywhere = np.ones(t.shape, dtype=bool)
    result = {}
    result.update(_violations("pitch", states["pitch_deg"], t, everywhere, params.pitch_min_deg,
                              params.pitch_max_deg, "deg"))
    # The governor bounds hold for the optimised trajectory: from the end of the pilot delay on, until stopped.
    delay_end = None
    if active:
        delay_end = active[0].start_time_s
    elif failed_at is not None:
        delay_end = float(t[failed_at]) + params.pilot_delay_s
    stopped = codes.value(codes.phases, "STOPPED")
    after_delay = (t >= delay_end) & (phase != stopped) if delay_end is not None else ~everywhere
    low, high = ROTOR_SPEED_RATIO["off"]
    result.update(_violations("rotor_speed", states["rotor_speed_rad_s"], t, after_delay,
                              low * params.rotor_speed_rad_s, high * params.rotor_speed_rad_s, "rad/s"))
    result["rotor_speed"]["from_time_s"] = delay_end
    result.update(_violations("nacelle", states["nacelle_deg"], t, everywhere, params.nacelle_min_deg,
                              params.nacelle_max_deg, "deg"))
    airborne = [codes.value(codes.phases, name.upper()) for name in PHASES if name not in ON_THE_GROUND]
    result.update(_violations("height_airborne", states["height_ft"], t, np.isin(phase, airborne),
                              0.0, None, "ft"))
    climb = {"limit": [CLIMB_OUT_RATE_FPM, None], "unit": "ft/min", "samples": 0, "count": 0, "worst": None,
             "time_s": None}
    if problem == CTO.upper() and runway["used_at_time_s"] is not None and len(t) > 1:
        # From the recorded heights, not the model's kinematics: this checks what was flown.
        # a finished simulation repeats its last time: one sample per time
        times, first = np.unique(t, return_index=True)
        rate_fpm = np.gradient(states["height_ft"][first], times) * 60.0
        at = runway["used_at_time_s"]
        value = float(np.interp(at, times, rate_fpm))
        climb.update(samples=1, count=int(value < CLIMB_OUT_RATE_FPM), worst=value, time_s=at)
    result["cto_climb_rate_at_35ft"] = climb
    return result


def _latency(advisories: dict, answered: np.ndarray, notes: list[str]) -> dict | None:
    """Publish stamp minus the answered state's stamp; STALE advisories answer no new state and are left out."""
    use = answered & (advisories["state_stamp_ns"] > 0)
    if not use.any():
        return None
    latency_ms = (advisories["stamp_ns"][use] - advisories["state_stamp_ns"][use]) / 1e6
    decision_ms = advisories["decision_time_ms"][use]
    decision_ms = decision_ms[np.isfinite(decision_ms)]
    p50, p99 = np.percentile(latency_ms, [50, 99])
    result = {"advisories": int(use.sum()), "excluded_stale": int((~answered).sum()),
              "p50_ms": float(p50), "p99_ms": float(p99), "max_ms": float(latency_ms.max()),
              "decision_time_p50_ms": None, "decision_time_p99_ms": None, "decision_time_max_ms": None}
    if decision_ms.size:
        d50, d99 = np.percentile(decision_ms, [50, 99])
        result.update(decision_time_p50_ms=float(d50), decision_time_p99_ms=float(d99),
                      decision_time_max_ms=float(decision_ms.max()))
    if latency_ms.min() < 0:
        notes.append("some advisories are stamped before the state they answer: the clocks of the nodes differ")
    return result
