"""Issue 23: the campaign's runs flown again through the real nodes (lockstep) give the same actions and
runways as the campaign's in-process closed loop, since both run the same advisor objects on simulated time.

The first 20 failure runs of seed 0 (ground-roll and climb failures, aircraft up to 1,500 lb off what the advisor
was told), each flown through `tiltrotor demo --lockstep` and in-process with the same answer cadence.  The
cadence here uses a what-if answer 0.5 s after its state (the campaign's: 0.04 s for a CTO, 0.1 s for an RTO, the
solve times idle), so each run asks about a tenth of the what-ifs; bench/campaign_through_nodes.py flies the
same 20 runs at the campaign's own cadence (make bench).  One run is also flown at the campaign's cadence here.
"""

import pytest

from tiltrotor_advisor.advisory.lockstep import Cadence
from tiltrotor_advisor.advisory.plan import compute_plan
from tiltrotor_advisor.campaign.campaign import draw_runs
from tiltrotor_advisor.campaign.through_nodes import disagreements, in_process, through_nodes
from tiltrotor_advisor.model.parameters import Parameters

RUNS = 20
SPARSE = Cadence(cto_latency_s=0.5, rto_latency_s=0.5, replan_latency_s=0.1)


@pytest.fixture(scope="module")
def plan():
    return compute_plan(Parameters().with_values(weight_lb=14000.0))  # draw_runs' configured aircraft


@pytest.fixture(scope="module")
def failure_runs():
    runs = [run for run in draw_runs(4 * RUNS, seed=0) if run.failure_time_s is not None][:RUNS]
    assert len(runs) == RUNS and all(run.configured_weight_lb == 14000.0 for run in runs)
    return runs


def test_twenty_campaign_runs_through_the_nodes_are_the_same_runs(tmp_path, plan, failure_runs):
    phases, differ = set(), {}
    for run in failure_runs:
        alone = in_process(run, plan, SPARSE)
        nodes = through_nodes(run, tmp_path / run.key, cadence=SPARSE)
        assert nodes["advised_action"] is not None, run
        problems = disagreements(nodes, alone)
        if problems:
            differ[run.key] = problems
        phases.add("ground roll" if alone["failure_on_ground"] else "climb")
    assert not differ, differ
    assert phases == {"ground roll", "climb"}


@pytest.mark.parametrize("index", [4])  # seed 0: a climb-phase failure, 516 lb heavy
def test_a_campaign_run_at_the_campaigns_cadence_through_the_nodes_is_the_same_run(tmp_path, plan, index):
    run = draw_runs(index + 1, seed=0)[index]
    assert run.failure_time_s is not None
    alone = in_process(run, plan)
    nodes = through_nodes(run, tmp_path)
    assert not disagreements(nodes, alone), (run, nodes, alone)
