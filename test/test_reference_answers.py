"""The reference answers (test/reference_answers.json) still come out, each within its tolerance.

A failure here means a change moved an answer of the model, the optimiser or the decision analysis.  If that
change is meant, regenerate the file with `test/reference_answers.py --update` (it prints every difference)
and say so in the commit; if not, the change is wrong.  The demo's answers are checked by test_demo.py on its
own runs.
"""

import pytest

import reference_answers

STORED = reference_answers.stored()["groups"]
GROUPS = [group for group in reference_answers.GROUPS if group != "demo"]


def test_every_group_is_stored_with_its_tolerance_and_reason():
    assert set(STORED) == set(reference_answers.GROUPS)
    for group, data in STORED.items():
        tolerance = data["tolerance"]
        assert tolerance["why"] and tolerance["absolute"] >= 0 and tolerance["relative"] >= 0, group
        assert data["answers"], group


@pytest.mark.parametrize("group", GROUPS)
def test_the_answers_are_unchanged(group):
    actual = reference_answers.GROUPS[group]()
    problems = reference_answers.differences(group, STORED[group]["answers"], actual)
    assert not problems, "\n".join(problems)


def test_the_nominal_takeoffs_are_unchanged():
    """The first and cheapest check of the optimiser: the nominal CTO and RTO (two solves from the profile guess)."""
    actual = reference_answers.optimal(labels=("nominal",))
    expected = {key: STORED["optimal"]["answers"][key] for key in actual}
    problems = reference_answers.differences("optimal", expected, actual)
    assert not problems, "\n".join(problems)


def test_the_decision_rule_gives_the_reference_decision_from_the_reference_curve():
    """The decision rule alone, on the stored CTO and RTO curve: the stored TDP, field lengths and verdict."""
    expected = {"nominal": STORED["decision"]["answers"]["nominal"]}
    problems = reference_answers.differences("decision", expected,
                                             reference_answers.decision_from_the_reference_curve())
    assert not problems, "\n".join(problems)


def test_the_comparison_catches_a_moved_answer():
    """The check itself: a value just outside the tolerance, a changed status and a lost answer are all seen."""
    expected = {"case": {"runway_ft": 700.0, "status": "optimal"}, "other": {"runway_ft": 1.0}}
    inside = {"case": {"runway_ft": 700.009, "status": "optimal"}, "other": {"runway_ft": 1.0}}
    assert reference_answers.differences("optimal", expected, inside) == []
    outside = {"case": {"runway_ft": 700.011, "status": "failed"}}
    problems = reference_answers.differences("optimal", expected, outside)
    assert len(problems) == 3 and any("runway_ft" in p for p in problems)
    assert any("'optimal' -> 'failed'" in p for p in problems) and any("other: missing now" in p for p in problems)
