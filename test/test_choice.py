"""The choice of the action (advisory/choice.py): every branch, and the safety property over all inputs."""

import math

import pytest

from hypothesis import given, strategies as st

from tiltrotor_advisor.advisory.choice import Option, choose

RUNWAY = 1000.0
NOT_POSSIBLE = Option(math.nan)


def test_the_procedures_action_when_it_fits():
    choice = choose("continue", Option(900.0), Option(700.0), RUNWAY)
    assert (choice.action, choice.reason) == ("continue", "procedure")
    assert choose("reject", Option(700.0), Option(1000.0), RUNWAY).action == "reject"  # exactly the runway fits


def test_the_other_action_when_the_procedures_overruns():
    choice = choose("continue", Option(1100.0), Option(700.0), RUNWAY)
    assert (choice.action, choice.reason) == ("reject", "procedure_overruns")
    assert "1100" in choice.detail and "700" in choice.detail


def test_the_other_action_when_the_procedures_is_not_possible():
    choice = choose("continue", NOT_POSSIBLE, Option(700.0), RUNWAY)
    assert (choice.action, choice.reason) == ("reject", "procedure_not_possible")
    assert "not possible" in choice.detail


def test_neither_fits_the_smaller_overrun():
    assert choose("continue", Option(1300.0), Option(1100.0), RUNWAY).action == "reject"
    assert choose("reject", Option(1050.0), Option(1100.0), RUNWAY).action == "continue"
    tie = choose("reject", Option(1100.0), Option(1100.0), RUNWAY)
    assert (tie.action, tie.reason) == ("reject", "neither_fits")  # a tie goes to the procedure


def test_neither_fits_never_the_impossible_one():
    choice = choose("reject", Option(1500.0), NOT_POSSIBLE, RUNWAY)
    assert (choice.action, choice.reason) == ("continue", "neither_fits")


def test_none_possible_keeps_the_procedure_and_says_so():
    choice = choose("reject", NOT_POSSIBLE, NOT_POSSIBLE, RUNWAY)
    assert (choice.action, choice.reason) == ("reject", "none_possible")
    assert "neither" in choice.detail


runways = st.one_of(st.just(math.nan), st.floats(100.0, 3000.0))


@given(st.sampled_from(["continue", "reject"]), runways, runways, st.floats(100.0, 3000.0))
def test_never_an_action_that_does_not_fit_when_the_other_does(procedural, cto, rto, available):
    options = {"continue": Option(cto), "reject": Option(rto)}
    choice = choose(procedural, options["continue"], options["reject"], available)
    other = "reject" if choice.action == "continue" else "continue"
    if options[other].fits(available):
        assert options[choice.action].fits(available)
    if options[other].possible:
        assert options[choice.action].possible
    if options[procedural].fits(available):
        assert choice.action == procedural


def test_a_fit_by_the_plans_figure_for_another_aircraft_gives_way_to_a_certain_one():
    """Issue 23: 1,500 lb heavier, a failure just after lift-off, the CTO from the nominal plan (687 ft, the
    aircraft needs 1,655) and the RTO from the actual aircraft (725 ft): REJECT, saying why."""
    choice = choose("continue", Option(687.0, uncertain=True), Option(725.0), RUNWAY)
    assert (choice.action, choice.reason) == ("reject", "procedure_uncertain")
    assert "another aircraft" in choice.detail and "725" in choice.detail
    # the other uncertain too, or not fitting: the procedure's action stands
    assert choose("continue", Option(687.0, uncertain=True), Option(725.0, uncertain=True), RUNWAY).reason == \
        "procedure"
    assert choose("continue", Option(687.0, uncertain=True), Option(1200.0), RUNWAY).action == "continue"
    assert choose("continue", Option(687.0), Option(725.0), RUNWAY).reason == "procedure"  # certain: as before


def test_an_overrun_is_the_runway_required_less_the_runway_available():
    import dataclasses
    assert Option(1100.0).overrun_ft(RUNWAY) == 100.0 and Option(900.0).overrun_ft(RUNWAY) == -100.0
    assert NOT_POSSIBLE.overrun_ft(RUNWAY) == math.inf
    choice = choose("continue", Option(900.0), Option(700.0), RUNWAY)
    for frozen in (Option(900.0), choice):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(frozen, "runway_required_ft" if isinstance(frozen, Option) else "action", "reject")
