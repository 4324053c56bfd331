"""Property-based tests (Hypothesis) of the advisor's input guard (advisory/input_guard.py): whatever arrives,
the guard answers without raising, never lets a broken, forged or disordered state through, and keeps
the stream it lets through in order.  The physical limits are written here, not imported."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tiltrotor_advisor.advisory.input_guard import InputGuard, StateInput

# a usable state at rest on the runway, in the message's units (ft, ft/s, deg, rad/s, lb, in, kn, hp)
NOMINAL = {"w_ft_s": 0.0, "u_ft_s": 40.0, "pitch_deg": 0.0, "pitch_rate_deg_s": 0.0, "rotor_speed_rad_s": 61.0,
           "height_ft": 0.0, "distance_ft": 200.0, "airspeed_kn": 23.7, "thrust_lb": 13000.0, "stick_in": 0.0,
           "nacelle_deg": 70.0, "power_available_hp": 3000.0, "power_required_hp": 2000.0}
# beyond any XV-15 takeoff (MODEL.md: rotor speed 0.78-1.05 of 61 rad/s, nacelle 0-95 deg, wheels on or
# above the runway, one 15,000 lb aircraft): a value past these is never a real state
IMPOSSIBLE = {"rotor_speed_rad_s": (-1e6, 0.0), "height_ft": (-1e6, -100.0), "nacelle_deg": (200.0, 1e6),
              "airspeed_kn": (-1e6, -1.0), "thrust_lb": (-1e9, -1.0), "pitch_deg": (91.0, 1e6),
              "distance_ft": (-1e9, -1000.0), "power_available_hp": (-1e9, -1.0)}
PHASES = range(8)  # AircraftState.PHASE_GROUND_ROLL .. PHASE_STOPPED
ENGINE_CODES = (0, 1)  # ENGINE_RUNNING, ENGINE_FAILED


def state(time_s, sequence=0, values=None, phase=0, engines=(0, 0), authentication=None, publishers=1):
    return StateInput(time_s, {**NOMINAL, **(values or {})}, phase, "ground_roll" if phase in PHASES else None,
                      tuple(engines), all(e in ENGINE_CODES for e in engines), sequence, authentication, publishers)


non_finite = st.sampled_from([math.nan, math.inf, -math.inf])
anything = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30).map(float))


@given(name=st.sampled_from(sorted(NOMINAL)), bad=non_finite, time_s=st.floats(0.0, 1000.0))
def test_a_state_with_a_number_not_finite_is_never_used(name, bad, time_s):
    verdict = InputGuard(keyed=False).check(state(time_s, values={name: bad}))
    assert not verdict.usable and verdict.status == "invalid" and name in verdict.detail


@given(data=st.data(), name=st.sampled_from(sorted(IMPOSSIBLE)))
def test_a_physically_impossible_state_is_never_used(data, name):
    value = data.draw(st.floats(*IMPOSSIBLE[name]))
    verdict = InputGuard(keyed=False).check(state(1.0, values={name: value}))
    assert not verdict.usable and name in verdict.detail


@given(phase=st.integers(0, 255), engines=st.tuples(st.integers(0, 255), st.integers(0, 255)))
def test_an_enum_outside_its_constants_is_never_used(phase, engines):
    verdict = InputGuard(keyed=False).check(state(1.0, phase=phase, engines=engines))
    bad = phase not in PHASES or any(e not in ENGINE_CODES for e in engines)
    assert verdict.usable == (not bad)
    if bad:
        assert verdict.issue == "bad_enum" and ("phase" in verdict.detail or "engine_status" in verdict.detail)


@given(verdict=st.sampled_from(["bad_mac", "replayed", "out_of_sequence"]), time_s=st.floats(0.0, 1000.0))
def test_with_a_key_a_state_that_fails_authentication_is_rejected_and_changes_nothing(verdict, time_s):
    guard = InputGuard(keyed=True)
    assert guard.check(state(1.0, 1, authentication="accepted")).usable
    answer = guard.check(state(time_s, 2, authentication=verdict))
    assert not answer.usable and answer.status == "rejected" and answer.issue == verdict
    assert guard.check(state(1.02, 3, authentication="accepted")).usable  # the forged time was not taken


def test_a_keyed_guard_refuses_a_state_without_a_verdict():
    with pytest.raises(ValueError, match="authentication"):
        InputGuard(keyed=True).check(state(1.0))


stream = st.lists(st.tuples(st.floats(-10.0, 2000.0) | non_finite | st.sampled_from([1.0, 1.002, 1.02, 2.5]),
                            st.integers(0, 5)), min_size=1, max_size=80)


@settings(max_examples=300)
@given(received=stream, min_step=st.sampled_from([0.0, 0.005, 0.05]), max_step=st.sampled_from([0.1, 1.0, 30.0]))
def test_the_states_used_are_in_order_never_too_close_nor_far_apart(received, min_step, max_step):
    guard = InputGuard(keyed=False, min_step_s=min_step, max_step_s=max_step)
    used, previous = [], None
    for time_s, sequence in received:
        verdict = guard.check(state(time_s, sequence))
        if verdict.usable:
            assert math.isfinite(time_s) and time_s >= 0.0
            if used:
                step = time_s - used[-1]
                # standing still, or at most 1/min_step Hz, or holding at the time of the state received before
                assert step == 0.0 or step >= min_step or (previous is not None and time_s == previous[0])
                assert step >= 0.0
            if previous is not None:
                assert 0.0 <= time_s - previous[0] <= max_step
                assert (time_s, sequence) != previous  # no duplicate
            used.append(time_s)
        if math.isfinite(time_s) and 0.0 <= time_s <= 86400.0:
            previous = (time_s, sequence)
    assert sum(guard.counts.values()) == len(received)
    assert guard.rejected == len(received) - len(used)


@settings(max_examples=300)
@given(values=st.dictionaries(st.sampled_from(sorted(NOMINAL)), anything), time_s=anything,
       phase=st.integers(0, 255), engines=st.lists(st.integers(0, 255), max_size=4), sequence=st.integers(0, 2**64 - 1),
       publishers=st.integers(0, 50), keyed=st.booleans(),
       authentication=st.sampled_from(["accepted", "bad_mac", "replayed", "out_of_sequence"]))
def test_whatever_arrives_the_guard_answers_and_usable_means_sound(values, time_s, phase, engines, sequence,
                                                                   publishers, keyed, authentication):
    guard = InputGuard(keyed=keyed)
    verdict = guard.check(state(time_s, sequence, values, phase, engines, authentication if keyed else None,
                                publishers))
    assert verdict.issue and (verdict.detail or verdict.issue == "none")
    if verdict.usable:
        assert all(math.isfinite(v) for v in {**NOMINAL, **values}.values()) and math.isfinite(time_s)
        assert phase in PHASES and all(e in ENGINE_CODES for e in engines)
        assert not keyed or authentication == "accepted"
        assert (verdict.status == "suspect") == (not keyed and publishers > 1)


def test_one_stray_state_far_ahead_costs_it_and_the_next_never_the_stream():
    guard = InputGuard(keyed=False)
    answers = [guard.check(state(t, i)).issue for i, t in enumerate([1.0, 1.02, 500.0, 1.04, 1.06, 1.08])]
    assert answers == ["none", "none", "time_jump", "time_backwards", "none", "none"]


def test_a_source_at_ten_times_the_rate_is_used_at_most_at_the_guard_rate():
    guard = InputGuard(keyed=False, min_step_s=0.005)
    used = [i for i in range(100) if guard.check(state(1.0 + 0.002 * i, i)).usable]
    assert used[:4] == [0, 3, 6, 9] and len(used) == 34  # every third: 6 ms apart
    assert guard.counts["too_frequent"] == 66


def test_a_duplicate_and_a_source_standing_still():
    guard = InputGuard(keyed=False)
    assert guard.check(state(0.0, 7)).usable
    assert guard.check(state(0.0, 7)).issue == "duplicate"
    assert guard.check(state(0.0, 8)).usable  # the same time, a new message: standing at brake release


def test_a_state_that_brings_news_is_never_too_frequent_nor_the_hold_after_it():
    """The simulator ends a takeoff at the event inside a 20 ms step: the stop 1 ms after the last tick, then that
    state again while it holds.  `tiltrotor demo --failure-height none --actual acceleration_g=0.1815` had the
    stop refused as TOO_FREQUENT and then every hold state with it (issue 23)."""
    guard = InputGuard(keyed=False, min_step_s=0.005)

    def at(time_s, sequence, phase, engines=(0, 0)):
        return StateInput(time_s, dict(NOMINAL), 0, phase, engines, True, sequence)

    assert guard.check(at(10.00, 1, "climb")).usable
    assert guard.check(at(10.001, 2, "climb")).issue == "too_frequent"  # nothing new, too soon
    assert guard.check(at(10.001, 3, "climb")).usable  # then held there: the hold is used (issue 23: 26 refused)
    assert guard.check(at(10.0015, 4, "climb")).issue == "too_frequent"  # moving on too soon again
    assert guard.check(at(10.002, 5, "climb_out")).usable  # the event: a new phase
    assert [guard.check(at(10.002, 6 + i, "climb_out")).issue for i in range(3)] == ["none"] * 3  # the hold
    assert guard.check(at(10.003, 10, "climb_out", (0, 1))).usable  # an engine's status changed: news too


def test_the_guards_limits_at_their_edges():
    """The published limits hold exactly at their edges (docs: min_state_step_s, max_state_step_s, TIME_RANGE_S):
    a step of exactly min_step_s is used, one of exactly max_step_s too, time_s 86,400 s is in range."""
    from tiltrotor_advisor.advisory.input_guard import MAX_STEP_S, MIN_STEP_S, TIME_RANGE_S
    assert (MIN_STEP_S, MAX_STEP_S, TIME_RANGE_S) == (0.005, 1.0, (0.0, 86400.0))
    with pytest.raises(ValueError, match="below max_step_s"):
        InputGuard(keyed=False, min_step_s=0.5, max_step_s=0.5)
    with pytest.raises(ValueError, match="at least 0"):
        InputGuard(keyed=False, min_step_s=-0.5)
    assert InputGuard(keyed=False, min_step_s=0.0).min_step_s == 0.0
    guard = InputGuard(keyed=False, min_step_s=0.25)  # steps exact in binary
    assert guard.check(state(10.0, 1)).usable
    assert guard.check(state(10.25, 2)).issue == "none"  # exactly min_step_s after: used
    assert guard.check(state(11.25, 3)).issue == "none"  # exactly max_step_s (1 s, the default) after: used
    assert guard.check(state(12.75, 4)).issue == "time_jump"  # 1.5 s
    for edge in (0.0, 86400.0):
        assert InputGuard(keyed=False).check(state(edge, 1)).usable, edge
    beyond = InputGuard(keyed=False).check(state(86400.5, 1))
    assert beyond.issue == "out_of_range" and beyond.detail.startswith("time_s = 86400.5 is outside 0 to 86400")
    infinite = InputGuard(keyed=False).check(state(math.inf, 1, values={"height_ft": math.nan}))
    assert infinite.detail.startswith("time_s = inf is not finite") and "height_ft" in infinite.detail
    # a state at 86,400 s is remembered: the next one earlier is TIME_BACKWARDS against it
    guard = InputGuard(keyed=False)
    assert guard.check(state(86400.0, 1)).usable and guard.check(state(86399.0, 2)).issue == "time_backwards"


def test_time_backwards_names_the_latest_time_it_is_judged_against():
    guard = InputGuard(keyed=False)
    assert guard.check(state(5.0, 1)).usable
    assert guard.check(state(4.0, 2)).detail == "time_s = 4 is before the previous state's 5"
    fresh = InputGuard(keyed=False)
    fresh.previous = (3.0, 7)  # a state received but never used (e.g. refused for its values)
    assert fresh.check(state(2.0, 8)).detail == "time_s = 2 is before the previous state's 3"


def test_what_the_guard_counts_and_two_publishers_without_a_key():
    guard = InputGuard(keyed=False)
    assert guard.undecodable(7, "RMWError").issue == "undecodable"
    assert guard.counts["undecodable"] == 1 and guard.rejected == 1
    assert guard.undecodable(9, "RMWError").detail == "9 bytes that are no AircraftState (RMWError)"
    assert guard.counts["undecodable"] == 2
    assert guard.check(state(1.0, 1, publishers=2)).issue == "multiple_publishers"
    assert guard.check(state(1.02, 2, publishers=1)).issue == "none"


def test_verdicts_and_inputs_cannot_be_changed_after_the_fact():
    import dataclasses
    verdict = InputGuard(keyed=False).check(state(1.0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        verdict.issue = "none"
    with pytest.raises(dataclasses.FrozenInstanceError):
        state(1.0).time_s = 2.0


def test_a_bad_time_is_named_first_whatever_else_is_wrong():
    values = {"height_ft": math.nan, "airspeed_kn": math.inf}  # two other problems
    for time_s, start in ((math.inf, "time_s = inf is not finite"), (90000.0, "time_s = 90000 is outside 0 to 86400")):
        parts = InputGuard(keyed=False).check(state(time_s, 1, values=values)).detail.split("; ")
        assert parts[0] == start and len(parts) == 3, parts
