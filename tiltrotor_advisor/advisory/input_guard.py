"""Which aircraft states the advisor may use: authentic, new, well formed, in order and at a sane rate.

Every state gets a Verdict with one ``issue`` (INPUT_ISSUES, the Advisory's INPUT_* constants by these names)
and a one-line ``detail`` that names the value and what was expected.  A state with an issue other than
MULTIPLE_PUBLISHERS is not used: the advisor answers it with its last valid advice and says why.  The
checks, in order (the first that fails is the answer):

1. with a key: the mac verifies (BAD_MAC), the sequence is above the last accepted (REPLAYED if equal,
   OUT_OF_SEQUENCE if below); a state that fails here is not looked at further and changes nothing;
2. ``phase`` and each ``engine_status`` one of the message's constants (BAD_ENUM);
3. every number finite and inside advice.VALID_RANGES, ``time_s`` inside TIME_RANGE_S (OUT_OF_RANGE);
4. time: the same time and sequence as the previous state received is a DUPLICATE; earlier than it (or
   than the last state used) TIME_BACKWARDS; later than the previous by more than ``max_step_s`` TIME_JUMP;
   later than the last state used by less than ``min_step_s`` TOO_FREQUENT (a source at 10x the 50 Hz rate
   is used at 200 Hz at most, the states between answered without advice), unless its phase or an engine's
   status differs from that state's (news is never too frequent), or it stands still at the time of the
   state received before it: the simulator ends a takeoff at the event inside a step (the screen height, the
   stop), possibly 1 ms after the last tick, and then holds that state; the event state may be refused, the
   hold is used (`tiltrotor demo --failure-height none --actual acceleration_g=0.1815` had all 26 refused).
   The same time with a new sequence is a source standing still (the simulator at brake release) and is used.  Backwards and jumps
   are judged against the previous state *received* (with a time in range), not the last *used*: one stray
   state (a time far ahead) costs it and the next state, never a lock-out of the genuine stream;
5. without a key, more than one publisher on the state topic: the state is used but the source is not
   certain (MULTIPLE_PUBLISHERS, status SUSPECT).

Counts of every issue are kept for /diagnostics.  Nothing here grows with the number of states.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from ..security.authentication import ACCEPTED, BAD_MAC, OUT_OF_SEQUENCE, REPLAYED
from .advice import invalid_fields

NONE, OUT_OF_RANGE, BAD_ENUM, TIME_BACKWARDS, DUPLICATE, TIME_JUMP, TOO_FREQUENT = (
    "none", "out_of_range", "bad_enum", "time_backwards", "duplicate", "time_jump", "too_frequent")
MULTIPLE_PUBLISHERS, UNDECODABLE = "multiple_publishers", "undecodable"
INPUT_ISSUES = (NONE, OUT_OF_RANGE, BAD_ENUM, TIME_BACKWARDS, DUPLICATE, TIME_JUMP, TOO_FREQUENT, BAD_MAC, REPLAYED,
                OUT_OF_SEQUENCE, MULTIPLE_PUBLISHERS, UNDECODABLE)  # Advisory.INPUT_* in this order
AUTHENTICATION_ISSUES = (BAD_MAC, REPLAYED, OUT_OF_SEQUENCE)  # status INPUT_REJECTED; the others INPUT_INVALID
TIME_RANGE_S = (0.0, 86400.0)
MIN_STEP_S = 0.005  # 200 Hz: four times the simulator's 50 Hz; 10x (2 ms) is refused
MAX_STEP_S = 1.0  # a state this much later than the one before is a jump (a clock error, a forged state)
OK, SUSPECT, INVALID, REJECTED = "ok", "suspect", "invalid", "rejected"


@dataclass(frozen=True)
class StateInput:
    """One received state as the guard sees it (nodes/conversion.py builds it from the message)."""

    time_s: float
    values: dict  # the numbers by field name (advice.VALID_RANGES)
    phase_code: int
    phase: str | None  # the name of phase_code, None if it is no constant
    engine_codes: tuple  # engine_status as received
    engines_known: bool  # every engine_status one of the message's constants
    sequence: int = 0
    authentication: str | None = None  # None without a key; else the verifier's verdict (ACCEPTED, BAD_MAC, ...)
    publishers: int = 1  # matched on the state topic


@dataclass(frozen=True)
class Verdict:
    issue: str
    detail: str = ""

    @property
    def usable(self) -> bool:
        return self.issue in (NONE, MULTIPLE_PUBLISHERS)

    @property
    def status(self) -> str:
        """ok, suspect (used, the source uncertain), invalid (not used) or rejected (not authentic or new)."""
        return (OK if self.issue == NONE else SUSPECT if self.issue == MULTIPLE_PUBLISHERS
                else REJECTED if self.issue in AUTHENTICATION_ISSUES else INVALID)


class InputGuard:
    """The checks of this module, with the memory they need (the previous state's time and sequence)."""

    def __init__(self, keyed: bool, min_step_s: float = MIN_STEP_S, max_step_s: float = MAX_STEP_S):
        if not 0.0 <= min_step_s < max_step_s:
            raise ValueError(f"min_step_s = {min_step_s:g} must be at least 0 and below max_step_s = {max_step_s:g}")
        self.keyed = keyed
        self.min_step_s, self.max_step_s = min_step_s, max_step_s
        self.counts = Counter()
        self.previous: tuple[float, int] | None = None  # (time_s, sequence) of the previous state received
        self.last_used_time_s: float | None = None
        self.last_used_status: tuple | None = None  # (phase, engine codes) of the last state used

    def undecodable(self, size: int, error: str) -> Verdict:
        """Bytes on the state topic that are no AircraftState: counted, never used."""
        self.counts[UNDECODABLE] += 1
        return Verdict(UNDECODABLE, f"{size} bytes that are no AircraftState ({error})")

    @property
    def rejected(self) -> int:
        """States not used since the start."""
        return sum(count for issue, count in self.counts.items() if issue not in (NONE, MULTIPLE_PUBLISHERS))

    def check(self, state: StateInput) -> Verdict:
        verdict = self._verdict(state)
        self.counts[verdict.issue] += 1
        if verdict.usable:
            self.last_used_time_s = state.time_s
            self.last_used_status = (state.phase, tuple(state.engine_codes))
        return verdict

    def _verdict(self, state: StateInput) -> Verdict:
        if self.keyed:
            if state.authentication is None:
                raise ValueError("a keyed guard needs each state's authentication verdict")
            if state.authentication != ACCEPTED:
                return Verdict(state.authentication, {
                    BAD_MAC: "the mac does not verify with the key (unsigned, signed with another key, or altered)",
                    REPLAYED: f"sequence {state.sequence} was already used",
                    OUT_OF_SEQUENCE: f"sequence {state.sequence} is before the last one accepted"}
                    .get(state.authentication, f"authentication {state.authentication}"))
        previous, time_s = self.previous, state.time_s
        if TIME_RANGE_S[0] <= time_s <= TIME_RANGE_S[1]:  # (NaN is not)
            self.previous = (time_s, state.sequence)
        if state.phase is None:
            return Verdict(BAD_ENUM, f"phase = {state.phase_code} is not one of the PHASE_* constants")
        if not state.engines_known:
            return Verdict(BAD_ENUM, f"engine_status = {list(state.engine_codes)}: each must be ENGINE_RUNNING (0) "
                                     "or ENGINE_FAILED (1)")
        problems = invalid_fields(state.values)
        low, high = TIME_RANGE_S
        if not math.isfinite(time_s):
            problems.insert(0, f"time_s = {time_s} is not finite")
        elif not low <= time_s <= high:
            problems.insert(0, f"time_s = {time_s:g} is outside {low:g} to {high:g}")
        if problems:
            return Verdict(OUT_OF_RANGE, "; ".join(problems))
        if previous is not None:
            before, sequence = previous
            step = time_s - before
            if step == 0.0 and sequence == state.sequence:
                return Verdict(DUPLICATE, f"time_s = {time_s:g} and sequence {sequence} repeat the previous state")
            if step < 0.0 or (self.last_used_time_s is not None and time_s < self.last_used_time_s):
                latest = before if self.last_used_time_s is None else max(before, self.last_used_time_s)
                return Verdict(TIME_BACKWARDS, f"time_s = {time_s:g} is before the previous state's {latest:g}")
            used_step = time_s - self.last_used_time_s if self.last_used_time_s is not None else math.inf
            news = self.last_used_status != (state.phase, tuple(state.engine_codes))
            standing_still = step == 0.0  # at the time of the state before it: the source holds (a new sequence)
            if 0.0 < used_step < self.min_step_s and not news and not standing_still:
                return Verdict(TOO_FREQUENT, f"time_s is {used_step:.4g} s after the last state used, less than "
                                             f"min_state_step_s = {self.min_step_s:g} s")
            if step > self.max_step_s:
                return Verdict(TIME_JUMP, f"time_s jumped {step:.4g} s since the previous state (at most "
                                          f"{self.max_step_s:g} s)")
        if not self.keyed and state.publishers > 1:
            return Verdict(MULTIPLE_PUBLISHERS, f"{state.publishers} publishers on the state topic and no key to "
                                                "tell which is genuine")
        return Verdict(NONE)
