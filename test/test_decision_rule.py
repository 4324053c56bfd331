"""The takeoff decision rule on curves whose answers are worked out by hand, and its properties on any curve."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tiltrotor_advisor.optimal.decision_rule import decide

TIE_FT = 0.5  # MODEL.md leaves it open; the README documents 0.5 ft: field lengths this close count as equal
SCREEN_FT = 35.0  # (35)


def _curve(cto, rto, heights=None, statuses=None):
    """Points 100 ft apart; a CTO of None is not possible there."""
    heights = heights or [0.0] * len(cto)
    statuses = statuses or ["optimal" if c is not None else "infeasible" for c in cto]
    return [{"phase": "climb", "failure_distance_ft": 100.0 * i, "height_ft": h, "speed_kn": 40.0 + i,
             "cto_runway_ft": c, "rto_runway_ft": r, "cto_status": s, "rto_status": "optimal"}
            for i, (c, r, h, s) in enumerate(zip(cto, rto, heights, statuses))]


def test_of_tied_tdps_the_most_balanced_is_chosen_and_the_window_spans_them():
    # a TDP at k needs max(RTO up to k, CTO after k): k=-1 1000, k=0 900, k=1 800, k=2 700, k=3 700, k=4 1000
    cto = [1000, 900, 800, 700, 500]
    rto = [400, 500, 700, 700, 1000]
    result = decide(_curve(cto, rto))
    assert result["field_length_required_ft"] == 700.0
    # balance |CTO after k - RTO at k|: k=2 |700 - 700| = 0, k=3 |500 - 700| = 200
    assert result["tdp"]["distance_ft"] == 200.0
    assert result["tdp"]["window"] == {"from_distance_ft": 200.0, "to_distance_ft": 300.0}


def test_rejecting_every_failure_ties_and_its_balance_is_the_last_points():
    # k=1: max(500, 600) = 600; k=2 (reject all): 600; balance k=1 |600 - 500| = 100, k=2 |600 - 600| = 0
    result = decide(_curve([900, 800, 600], [400, 500, 600]))
    assert result["field_length_required_ft"] == 600.0 and result["tdp"]["distance_ft"] == 200.0
    assert result["tdp"]["window"] == {"from_distance_ft": 100.0, "to_distance_ft": 200.0}


def test_a_field_length_exactly_one_tie_longer_still_ties_and_a_hair_more_does_not():
    # k=0 800, k=1 700 (the least), k=2 700.5 = 700 + TIE_FT exactly, k=3 900; balance k=1 200, k=2 100.5
    tied = decide(_curve([900, 800, 700, 600], [400, 500, 700.5, 900]))
    assert tied["field_length_required_ft"] == 700.0 and tied["tdp"]["distance_ft"] == 200.0
    assert tied["tdp"]["window"] == {"from_distance_ft": 100.0, "to_distance_ft": 200.0}
    apart = decide(_curve([900, 800, 700, 600], [400, 500, 700.5001, 900]))
    assert apart["tdp"]["distance_ft"] == 100.0 and apart["tdp"]["window"]["to_distance_ft"] == 100.0


def test_a_tdp_needing_much_more_is_not_a_tie_however_balanced():
    # k=-1 480, k=0 480 (the least; balance |300 - 200| = 100), k=1 500 (balance |480 - 500| = 20), k=2 900
    result = decide(_curve([400, 300, 480], [200, 500, 900]))
    assert result["field_length_required_ft"] == 480.0 and result["tdp"]["distance_ft"] == 0.0


def test_when_continuing_from_the_first_point_on_is_best_the_tdp_says_so():
    result = decide(_curve([500, 450, 400], [800, 900, 1000]))
    assert result["field_length_required_ft"] == 500.0
    assert result["tdp"]["distance_ft"] == 0.0 and "continue after a failure anywhere" in result["tdp"]["rule"]
    assert "window" not in result["tdp"]


def test_rejecting_everything_when_no_continuation_is_possible():
    result = decide(_curve([None, None, None], [300, 400, 500]))
    assert result["field_length_required_ft"] == 500.0 and result["tdp"]["distance_ft"] == 200.0
    assert result["balanced_field_length_ft"] is None


@pytest.mark.parametrize("cto, rto, balanced", [
    ([900, 800, 700], [500, 600, 760], 800.0 - 100.0 * 200.0 / 260.0),  # a sign change in the last interval
    ([600, 700, 800], [900, 800, 650], 740.0),  # CTO below RTO, then above: a crossing from below
    ([900, 800, 700], [500, 600, 700], 700.0),  # equal exactly at the last point
    ([900, 800, 700], [500, 800, 900], 800.0),  # equal exactly at a middle point
    ([700.5, 700.8, 600], [700, 700, 800], 700.8 - 0.8 / 200.8 * 100.8),  # within a foot, one side, then across
])
def test_the_balanced_field_length_is_where_the_curves_cross(cto, rto, balanced):
    assert decide(_curve(cto, rto))["balanced_field_length_ft"] == pytest.approx(balanced)


@pytest.mark.parametrize("runway, allowed, margin", [(700.0, True, 0.0), (700.4, True, 0.4), (699.6, False, -0.4)])
def test_the_takeoff_is_allowed_when_the_field_length_fits_exactly_or_with_room(runway, allowed, margin):
    result = decide(_curve([900, 800, 700, 650], [500, 600, 700, 800]), runway_available_ft=runway)
    assert result["field_length_required_ft"] == 700.0
    assert result["allowed"] is allowed and result["margin_ft"] == pytest.approx(margin)


def test_a_runway_from_a_solve_that_did_not_converge_is_never_used():
    failed = decide(_curve([900, 300, 250], [400, 500, 600], statuses=["optimal", "failed", "optimal"]))
    # not possible at the second point: k=0 and k=-1 need an infinite runway, k=1 500, k=2 600 (with the failed
    # solve's 300 ft believed, k=0 would need 400)
    assert failed["field_length_required_ft"] == 500.0
    infeasible = decide(_curve([900, 300, 250], [400, 500, 600], statuses=["optimal", "infeasible", "optimal"]))
    assert infeasible["field_length_required_ft"] == 500.0


def test_failures_above_the_screen_height_do_not_count_the_one_at_it_does():
    at_screen = decide(_curve([800, 700, 900], [600, 650, 3000], heights=[0.0, 20.0, SCREEN_FT]))
    assert at_screen["field_length_required_ft"] == 900.0
    above = decide(_curve([800, 700, 900], [600, 650, 3000], heights=[0.0, 20.0, SCREEN_FT + 0.1]))
    assert above["field_length_required_ft"] == 650.0  # k=1, rejecting both that count


def test_no_point_no_decision():
    result = decide([], runway_available_ft=1000.0)
    assert result["tdp"] is None and result["field_length_required_ft"] is None and result["allowed"] is False


runways = st.one_of(st.none(), st.sampled_from([300.0, 400.0, 400.4, 500.0, 600.0, 700.0, 800.0]),
                    st.floats(min_value=50.0, max_value=3000.0))
rejections = st.one_of(st.sampled_from([300.0, 400.0, 400.4, 500.0, 600.0, 700.0, 800.0]),
                       st.floats(min_value=50.0, max_value=3000.0))


@settings(max_examples=400, deadline=None)
@given(st.lists(st.tuples(runways, rejections), min_size=1, max_size=8), st.floats(min_value=100.0, max_value=3000.0))
def test_the_decision_is_the_least_of_the_field_lengths_of_every_tdp(points, runway):
    """Against a brute-force reading of the rule (values from a small set, so that ties happen)."""
    cto, rto = [c for c, _ in points], [r for _, r in points]
    result = decide(_curve(cto, rto), runway_available_ft=runway)
    need = [math.inf if c is None else c for c in cto]
    n = len(points)
    by_tdp = {k: max(rto[:k + 1] + need[k + 1:]) for k in range(-1, n)}
    least = min(by_tdp.values())
    if least == math.inf:
        assert result["tdp"] is None and result["field_length_required_ft"] is None and result["allowed"] is False
        return
    assert result["field_length_required_ft"] == pytest.approx(least)
    ties = [k for k in range(n) if by_tdp[k] <= least + TIE_FT]
    if ties:
        balance = {k: abs(need[min(k + 1, n - 1)] - rto[k]) for k in ties}
        chosen = min(ties, key=lambda k: (balance[k], k))
        assert result["tdp"]["distance_ft"] == 100.0 * chosen
        assert result["tdp"]["window"] == {"from_distance_ft": 100.0 * ties[0], "to_distance_ft": 100.0 * ties[-1]}
    else:  # only continuing after any failure is the least
        assert result["tdp"]["distance_ft"] == 0.0 and "window" not in result["tdp"]
    assert result["allowed"] == (runway >= least) and result["margin_ft"] == pytest.approx(runway - least)
    crossings = [j for j in range(n - 1) if need[j] < math.inf and need[j + 1] < math.inf
                 and (need[j] - rto[j]) * (need[j + 1] - rto[j + 1]) <= 0 and need[j] - rto[j] != need[j + 1] - rto[j + 1]]
    if not crossings:
        assert result["balanced_field_length_ft"] is None
    else:  # at the first crossing, where CTO = RTO on the lines between the two points
        j = crossings[0]
        a, b = need[j] - rto[j], need[j + 1] - rto[j + 1]
        assert result["balanced_field_length_ft"] == pytest.approx(need[j] + a / (a - b) * (need[j + 1] - need[j]))
