"""The failure response (advisory/failure_response.py), ROS-free on a hand-driven clock: the re-plan when it is
in, the fallback at the deadline or when the planner is lost, the action changed when the re-plan shows it
does not fit and the other does.  And the lockstep advisor (advisory/lockstep.py) that the campaign and the
node run: what it says depends on what is computed, never on when."""

import math
from dataclasses import FrozenInstanceError, replace

import pytest

from tiltrotor_advisor.advisory.failure_response import (FALLBACK, REPLANNED, FailureResponse, ResponseSettings)
from tiltrotor_advisor.advisory.lockstep import Cadence, InProcessPlanners, LockstepAdvisor
from tiltrotor_advisor.advisory.plan import compute_plan
from tiltrotor_advisor.advisory.planner_process import warm_up_request
from tiltrotor_advisor.advisory.replan import ReplanResult
from tiltrotor_advisor.campaign.closed_loop import fly
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.simulation.nominal import FailureTrigger
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure
from tiltrotor_advisor.takeoff.rules import CONTINUE, CTO, REJECT, RTO

RUNWAY_FT = 1000.0
TRAJECTORY = object()  # the response passes a trajectory on, never looks into it


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    return compute_plan(Parameters(), cache_folder=tmp_path_factory.mktemp("plans"))


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def _result(problem, runway_ft, status="optimal", alternative=None):
    return ReplanResult(problem, status, "Solve_Succeeded" if status == "optimal" else "Infeasible",
                        runway_ft if status == "optimal" else None, 7.0, TRAJECTORY if status == "optimal" else None,
                        12, 0.05, 0.06, 3, alternative=alternative)


def _response(plan, clock, settings=ResponseSettings(), sent=None):
    sent = [] if sent is None else sent
    response = FailureResponse(plan, RUNWAY_FT, settings, clock, sent.append)
    request = warm_up_request(TakeoffProcedure(), Parameters(), CONTINUE, 100)
    response.begin(request.flight, CONTINUE, None, request.power_before_failure_hp)
    return response, sent


def test_the_replan_is_flown_when_it_comes_in_before_the_deadline(plan):
    clock = Clock()
    response, sent = _response(plan, clock)
    assert len(sent) == 1 and sent[0].action == CONTINUE and sent[0].runway_available_ft == RUNWAY_FT
    assert response.poll() is None and not response.answered  # nothing in yet, deadline not passed
    clock.now += 0.3
    active = response.on_result(_result(CTO, 690.0))
    assert active.source == REPLANNED and active.action == CONTINUE and not active.changed_action
    assert active.reference.runway_required_ft == 690.0 and active.reference.trajectory is TRAJECTORY
    assert "300 ms after the failure" in active.detail and response.status == REPLANNED
    assert response.on_result(_result(CTO, 650.0)) is None  # settled: a second answer changes nothing


def test_no_answer_by_the_deadline_flies_the_fallback_and_a_late_answer_is_ignored(plan):
    clock = Clock()
    response, _ = _response(plan, clock, ResponseSettings(timeout_s=0.8))
    clock.now += 0.8
    assert response.poll() is None  # at the deadline, not past it
    clock.now += 0.01
    active = response.poll()
    assert active.source == FALLBACK and active.action == CONTINUE and "replan_timeout_s = 0.8 s" in active.detail
    nearest = plan.reference(plan.nearest(response.request.state[6]), CTO)
    assert active.reference.runway_required_ft == nearest.runway_required_ft
    assert response.on_result(_result(CTO, 690.0)) is None and response.active is active


def test_an_injected_delay_past_the_deadline_gives_the_fallback_even_with_an_answer_in(plan):
    clock = Clock()
    response, _ = _response(plan, clock, ResponseSettings(timeout_s=0.8, test_delay_s=2.0))
    clock.now += 0.05
    assert response.on_result(_result(CTO, 690.0)) is None  # held back by the injected delay
    clock.now += 0.76
    assert response.poll().source == FALLBACK


def test_a_lost_planner_gives_the_fallback_at_once_and_a_broken_pipe_is_no_crash(plan):
    clock = Clock()
    response, _ = _response(plan, clock)
    active = response.planner_lost("the re-plan process died (exit code -9)")
    assert active.source == FALLBACK and "exit code -9" in active.detail

    def broken(request):
        raise BrokenPipeError(32, "Broken pipe")

    response = FailureResponse(plan, RUNWAY_FT, ResponseSettings(), clock, broken)
    request = warm_up_request(TakeoffProcedure(), Parameters(), REJECT, 100)
    response.begin(request.flight, REJECT, None, request.power_before_failure_hp)
    assert response.answered and response.active.source == FALLBACK and response.active.action == REJECT
    assert "cannot be reached" in response.active.detail


def test_a_replan_showing_the_advised_action_overruns_while_the_other_fits_changes_the_action(plan):
    clock = Clock()
    response, _ = _response(plan, clock)
    active = response.on_result(_result(CTO, 1315.0, alternative=_result(RTO, 766.0)))
    assert active.source == REPLANNED and active.changed_action and active.action == REJECT
    assert active.reason == "procedure_overruns" and active.reference.problem == RTO
    assert "REJECT instead of CONTINUE" in active.detail and "1315" in active.detail and "766" in active.detail
    # an infeasible re-plan of the advised action, the other fits: the other, not the fallback
    response, _ = _response(plan, Clock())
    active = response.on_result(_result(CTO, None, "infeasible", alternative=_result(RTO, 766.0)))
    assert active.source == REPLANNED and active.action == REJECT and active.reason == "procedure_not_possible"


def test_neither_fits_keeps_the_advised_action_when_it_overruns_least(plan):
    response, _ = _response(plan, Clock())
    active = response.on_result(_result(CTO, 1100.0, alternative=_result(RTO, 1300.0)))
    assert active.source == REPLANNED and active.action == CONTINUE and not active.changed_action
    assert "neither fits" in active.detail


def test_the_lockstep_answer_is_used_at_its_simulated_latency_not_sooner(plan):
    clock = Clock()
    response, _ = _response(plan, clock, ResponseSettings(answer_latency_s=0.1))
    assert not response.waiting_for_answer
    clock.now += 0.06
    assert response.on_result(_result(CTO, 690.0)) is None  # in, but not due yet
    clock.now += 0.04
    assert response.poll().source == REPLANNED


def test_a_lockstep_run_gives_the_same_answers_whatever_the_solve_times(plan):
    """Two campaign runs of one aircraft: the same advice and runway to the last digit, though their solves take
    different times (the second run's solvers are warm)."""
    actual = Parameters().with_values(weight_lb=15000.0)
    runs = [fly(plan, RUNWAY_FT, actual, TakeoffProcedure(), FailureTrigger(height_ft=10.0), oracle=False)
            for _ in range(2)]
    first, second = (run.as_dict() for run in runs)
    assert first["runway_used_ft"] == second["runway_used_ft"] and math.isfinite(first["runway_used_ft"])
    assert first == second
    assert first["flown_source"] == REPLANNED
    # each what-if answer is used no sooner than its cadence's latency after the state it was asked for
    assert first["whatif_ages_s"] and min(first["whatif_ages_s"]) >= Cadence().cto_latency_s - 1e-9


class SlowPlanners(InProcessPlanners):
    """Never answers a re-plan: the lockstep advisor must fly the fallback at the deadline."""

    def replan_answer(self, wait):
        raise LookupError("the re-plan process hung")


def test_a_lockstep_advisor_whose_planner_hangs_flies_the_fallback(plan):
    advisor = LockstepAdvisor(plan, RUNWAY_FT, SlowPlanners(plan), cadence=Cadence(0.04, 0.1, 0.1))
    request = warm_up_request(TakeoffProcedure(), Parameters(), CONTINUE, 100)
    flight = request.flight
    advisor.on_state(flight, False)
    later = replace(flight, time_s=flight.time_s + 0.02, power_required_hp=flight.power_required_hp - 500.0)
    step = advisor.on_state(later, True)
    assert step.active is None  # the re-plan is not due yet
    # the re-plan starts from the power of the last state before the failure, not the failed state's own
    assert advisor.response.request.power_before_failure_hp == flight.power_required_hp
    due = replace(later, time_s=later.time_s + 0.1)
    step = advisor.on_state(due, True)
    assert step.active.source == FALLBACK and "hung" in step.active.detail


def test_the_cadence_gives_each_problem_its_latency_and_refuses_one_out_of_range():
    cadence = Cadence(cto_latency_s=0.04, rto_latency_s=0.1, replan_latency_s=0.2)
    assert cadence.latency_s(CTO) == 0.04 and cadence.latency_s(RTO) == 0.1
    for name in ("cto_latency_s", "rto_latency_s", "replan_latency_s"):
        for bad in (-0.01, 10.5, math.nan):
            with pytest.raises(ValueError, match=f"{name} = .* outside its valid range 0 to 10 s"):
                Cadence(**{name: bad})
        assert getattr(Cadence(**{name: 10.0}), name) == 10.0 and getattr(Cadence(**{name: 0.0}), name) == 0.0
    # the settings a response and a lockstep advisor were made with do not change under them
    with pytest.raises(FrozenInstanceError):
        cadence.cto_latency_s = 1.0
    with pytest.raises(FrozenInstanceError):
        ResponseSettings().timeout_s = 1.0
