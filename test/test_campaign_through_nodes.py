"""Issue 23: the campaign's runs flown again through the real nodes (lockstep) give the same actions and
runways as the campaign's in-process closed loop, since both run the same advisor objects on simulated time.
One run here, the climb-phase failure of a heavier aircraft than configured; bench/campaign_through_nodes.py
flies the first 20 failure runs (make bench), this one and the ground-roll failure before it among them."""

import pytest

from tiltrotor_advisor.advisory.plan import compute_plan
from tiltrotor_advisor.campaign.campaign import draw_runs
from tiltrotor_advisor.campaign.through_nodes import disagreements, in_process, through_nodes
from tiltrotor_advisor.model.parameters import Parameters


@pytest.mark.parametrize("index", [4])  # seed 0: a climb-phase failure, 516 lb heavy
def test_a_campaign_run_through_the_nodes_is_the_same_run(tmp_path, index):
    run = draw_runs(index + 1, seed=0)[index]
    assert run.failure_time_s is not None
    alone = in_process(run, compute_plan(Parameters().with_values(weight_lb=run.configured_weight_lb)))
    nodes = through_nodes(run, tmp_path)
    assert not disagreements(nodes, alone), (run, nodes, alone)
