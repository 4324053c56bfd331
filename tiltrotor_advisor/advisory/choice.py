"""The action for a failure now: the procedure's, checked against the runway each action needs from the
actual state.

The procedure (the TDP, as a flight manual prints it) says continue or reject.  The procedure cannot see
the aircraft as it is; the what-if answers (or, between them, the plan indexed by the state) can.  An action
*fits* when it is possible and its runway required is within the runway available.  The rule, in order:

1. the procedure's action fits: take it (PROCEDURE), unless its figure is uncertain (taken from the plan for
   an aircraft the performance monitor has confidently found to differ from it) while the other action
   fits by a figure that is not: then the other (PROCEDURE_UNCERTAIN);
2. it does not and the other one does: take the other, saying why (PROCEDURE_NOT_POSSIBLE or
   PROCEDURE_OVERRUNS);
3. neither fits: of those that are possible, the one with the smaller overrun (NEITHER_FITS); an action
   that is not possible is never chosen over one that is;
4. neither is possible: the procedure's action, saying so (NONE_POSSIBLE).

Ties in step 3 go to the procedure's action.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..takeoff.rules import CONTINUE, CTO, REJECT, RTO

PROCEDURE, PROCEDURE_NOT_POSSIBLE, PROCEDURE_OVERRUNS, NEITHER_FITS, NONE_POSSIBLE, PROCEDURE_UNCERTAIN = (
    "procedure", "procedure_not_possible", "procedure_overruns", "neither_fits", "none_possible",
    "procedure_uncertain")
REASONS = (PROCEDURE, PROCEDURE_NOT_POSSIBLE, PROCEDURE_OVERRUNS, NEITHER_FITS, NONE_POSSIBLE,
           PROCEDURE_UNCERTAIN)  # Advisory.REASON_*
ACTION_OF = {CTO: CONTINUE, RTO: REJECT}


@dataclass(frozen=True)
class Option:
    """One action's runway required for a failure now: NaN when it is not possible."""

    runway_required_ft: float
    uncertain: bool = False  # from the plan for another aircraft than the one measured

    @property
    def possible(self) -> bool:
        return math.isfinite(self.runway_required_ft)

    def overrun_ft(self, runway_available_ft: float) -> float:
        """How far beyond the runway available it ends (negative: the margin); inf if not possible."""
        return self.runway_required_ft - runway_available_ft if self.possible else math.inf

    def fits(self, runway_available_ft: float) -> bool:
        return self.possible and self.runway_required_ft <= runway_available_ft


@dataclass(frozen=True)
class Choice:
    action: str  # rules.CONTINUE or REJECT
    reason: str  # one of REASONS
    detail: str  # a sentence for the crew


def choose(procedural_action: str, cto: Option, rto: Option, runway_available_ft: float) -> Choice:
    """The action for a failure now (see the module docstring)."""
    options = {CONTINUE: cto, REJECT: rto}
    other = REJECT if procedural_action == CONTINUE else CONTINUE
    own, alternative = options[procedural_action], options[other]

    def said(action):
        option = options[action]
        return (f"{action.upper()} needs {option.runway_required_ft:.0f} ft" if option.possible
                else f"{action.upper()} is not possible")

    if (own.fits(runway_available_ft) and own.uncertain and alternative.fits(runway_available_ft)
            and not alternative.uncertain):
        return Choice(other, PROCEDURE_UNCERTAIN,
                      f"the procedure says {procedural_action.upper()} and the plan says it needs "
                      f"{own.runway_required_ft:.0f} ft, but for another aircraft than the one measured; "
                      f"{said(other)} of {runway_available_ft:.0f} ft for this one")
    if own.fits(runway_available_ft):
        return Choice(procedural_action, PROCEDURE, f"{said(procedural_action)} of {runway_available_ft:.0f} ft, "
                                                    "as the procedure says")
    if alternative.fits(runway_available_ft):
        reason = PROCEDURE_OVERRUNS if own.possible else PROCEDURE_NOT_POSSIBLE
        return Choice(other, reason, f"the procedure says {procedural_action.upper()} but {said(procedural_action)}"
                                     f" of {runway_available_ft:.0f} ft; {said(other)}")
    if not own.possible and not alternative.possible:
        return Choice(procedural_action, NONE_POSSIBLE, f"neither action is possible from this state; "
                                                        f"{procedural_action.upper()} by the procedure")
    best = min((procedural_action, other), key=lambda a: options[a].overrun_ft(runway_available_ft))
    return Choice(best, NEITHER_FITS, f"neither fits {runway_available_ft:.0f} ft: {said(procedural_action)}, "
                                      f"{said(other)}; {best.upper()} overruns least")
