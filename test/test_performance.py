"""Performance monitoring (advisory/performance.py): the effective weight, air density and acceleration from
the state stream of a clean simulated takeoff whose aircraft differs from the one the advisor was told."""

import math

import numpy as np
import pytest

import spec
from tiltrotor_advisor.advisory.performance import PerformanceMonitor
from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.simulation.takeoff_simulation import TakeoffSimulation
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

GROUND = ("ground_roll", "braking", "stopped")


def monitored(actual: Parameters, acceleration_g: float, until_height_ft: float = 35.0):
    """The monitor told the nominal aircraft, fed a clean simulated takeoff of ``actual`` to the screen height;
    the estimate at the end of the ground roll and at the end."""
    planned = Parameters()
    simulation = TakeoffSimulation(actual, TakeoffProcedure(acceleration_g=acceleration_g))
    monitor = PerformanceMonitor(planned, spec.ACCELERATION_G)
    levels, at_liftoff = set(), None
    while True:
        simulated = simulation.step(0.02)
        if simulated.done or simulated.state[5] > until_height_ft:
            break
        on_ground = simulated.phase in GROUND
        if not on_ground and at_liftoff is None:
            at_liftoff = monitor.estimate()
        monitor.update(simulated.time_s, simulated.state, simulated.control, simulated.power_required_hp, on_ground)
        estimate = monitor.estimate()
        if estimate.confident:
            levels.add(estimate.level)
    return at_liftoff, monitor.estimate(), levels


def test_no_flag_on_the_nominal_takeoff():
    at_liftoff, end, levels = monitored(Parameters(), spec.ACCELERATION_G)
    assert levels == {"nominal"}  # confident from early on, never flagged
    for estimate in (at_liftoff, end):
        assert estimate.confident
        assert estimate.weight_lb == pytest.approx(spec.NOMINAL_WEIGHT_LB, rel=0.01)
        assert estimate.acceleration_g == pytest.approx(spec.ACCELERATION_G, abs=0.002)
        assert estimate.air_density == pytest.approx(spec.AIR_DENSITY_SLUG_FT3, rel=0.01)


@pytest.mark.parametrize("weight_lb", [15000.0, 13000.0])
def test_the_weight_estimate_converges_to_the_true_weight(weight_lb):
    """Within 3 % on the ground roll and through the climb (measured: 0.2 %); flagged below / above plan."""
    at_liftoff, end, levels = monitored(Parameters().with_values(weight_lb=weight_lb), spec.ACCELERATION_G)
    for estimate in (at_liftoff, end):
        assert estimate.confident
        assert estimate.weight_lb == pytest.approx(weight_lb, rel=0.03)
        assert estimate.weight_uncertainty_lb < 0.01 * weight_lb
    assert levels == {"below_plan" if weight_lb > spec.NOMINAL_WEIGHT_LB else "above_plan"}


def test_a_slow_acceleration_is_measured_and_flagged_while_the_weight_stays_right():
    at_liftoff, end, levels = monitored(Parameters(), 0.15)
    assert at_liftoff.acceleration_g == pytest.approx(0.15, abs=0.002)
    assert at_liftoff.acceleration_shortfall_g == pytest.approx(0.05, abs=0.002)
    assert at_liftoff.weight_lb == pytest.approx(spec.NOMINAL_WEIGHT_LB, rel=0.01)
    assert levels == {"below_plan"}


def test_thinner_air_shows_as_a_lower_effective_density():
    """Air 10 % thinner than planned: the power the rotors need at the measured thrust says so."""
    thin = Parameters().with_values(air_density=0.9 * spec.AIR_DENSITY_SLUG_FT3)
    at_liftoff, end, levels = monitored(thin, spec.ACCELERATION_G)
    assert at_liftoff.air_density == pytest.approx(0.9 * spec.AIR_DENSITY_SLUG_FT3, rel=0.02)
    assert at_liftoff.weight_lb == pytest.approx(spec.NOMINAL_WEIGHT_LB, rel=0.01)
    assert "below_plan" in levels


def test_before_any_state_the_estimate_says_it_knows_nothing():
    estimate = PerformanceMonitor(Parameters(), spec.ACCELERATION_G).estimate()
    assert not estimate.confident and estimate.level == "unknown" and math.isnan(estimate.weight_lb)
    assert "no performance estimate" in estimate.describe()


# --- the estimator's pieces, exactly (issue 23's mutation testing of advisory/performance.py) ---------------

from tiltrotor_advisor.advisory import performance  # noqa: E402
from tiltrotor_advisor.advisory.performance import PerformanceEstimate, _slope  # noqa: E402


def _estimate(**changes) -> PerformanceEstimate:
    values = dict(weight_lb=14350.0, weight_uncertainty_lb=21.0, air_density=0.0021392,
                  planned_air_density=0.0023769, acceleration_g=0.18, planned_weight_lb=14000.0,
                  planned_acceleration_g=0.2, samples=40, confident=True, level="below_plan")
    return PerformanceEstimate(**{**values, **changes})


def test_the_estimate_reads_its_excess_shortfall_and_sentence_exactly():
    estimate = _estimate()
    assert estimate.weight_excess == pytest.approx(0.025)
    assert estimate.acceleration_shortfall_g == pytest.approx(0.02)
    assert estimate.describe() == ("effective weight 14350 +- 21 lb (planned 14000), air density 0.900 of planned, "
                                   "acceleration 0.180 g (planned 0.200), 40 samples: below plan")
    assert _estimate(confident=False, level="unknown").describe().endswith(
        "40 samples, not yet confident: unknown")


def test_the_rate_is_the_least_squares_slope():
    times = [0.0, 0.02, 0.04, 0.06, 0.08]
    assert _slope(np.array(times), np.array([3.0 + 2.5 * t for t in times])) == pytest.approx(2.5)
    assert _slope(np.array(times), np.array([1.0, 1.1, 0.9, 1.0, 1.0])) == pytest.approx(-0.5)


def _states(count: int, start_s: float = 2.0):
    """``count`` consecutive states (every 20 ms) of a clean nominal ground roll, from ``start_s``."""
    simulation = TakeoffSimulation(Parameters(), TakeoffProcedure(acceleration_g=spec.ACCELERATION_G))
    states = []
    while len(states) < count:
        simulated = simulation.step(0.02)
        if simulated.time_s >= start_s:
            states.append(simulated)
    return states


def test_a_sample_per_state_from_the_fifth_and_none_for_a_repeated_or_older_state():
    monitor, states = PerformanceMonitor(Parameters(), spec.ACCELERATION_G), _states(30)
    feed = lambda s: monitor.update(s.time_s, s.state, s.control, s.power_required_hp, True)  # noqa: E731
    for simulated in states[:4]:
        feed(simulated)
    assert monitor.samples == 0 and not monitor.estimate().confident  # four states fit no rate
    feed(states[4])
    assert monitor.samples == 1
    feed(states[4])  # the same state again
    feed(states[3])  # an older one
    assert monitor.samples == 1
    for simulated in states[5:]:
        feed(simulated)
    assert monitor.samples == 26
    estimate = monitor.estimate()
    assert estimate.samples == 26 and estimate.confident  # 26 >= MIN_SAMPLES (25)
    assert estimate.weight_lb == pytest.approx(spec.NOMINAL_WEIGHT_LB, rel=0.005)
    assert estimate.acceleration_g == pytest.approx(spec.ACCELERATION_G, abs=0.001)
    assert estimate.air_density == pytest.approx(spec.AIR_DENSITY_SLUG_FT3, rel=0.005)
    assert estimate.weight_uncertainty_lb < performance.CONFIDENT_UNCERTAINTY * estimate.weight_lb


def test_the_window_starts_again_at_lift_off():
    monitor, states = PerformanceMonitor(Parameters(), spec.ACCELERATION_G), _states(10)
    for simulated in states[:6]:
        monitor.update(simulated.time_s, simulated.state, simulated.control, simulated.power_required_hp, True)
    assert monitor.samples == 2
    for simulated in states[6:10]:  # taken as the first airborne states: a window of their own, four states
        monitor.update(simulated.time_s, simulated.state, simulated.control, simulated.power_required_hp, False)
    assert monitor.samples == 2


def _monitor_with(weights, accelerations, densities) -> PerformanceMonitor:
    monitor = PerformanceMonitor(Parameters(), 0.2)
    monitor._weights.extend(weights)
    monitor._accelerations.extend(accelerations)
    monitor._densities.extend(densities)
    monitor.samples = len(weights)
    return monitor


@pytest.mark.parametrize("weight_lb, acceleration_g, density_factor, level", [
    (14000.0, 0.2, 1.0, "nominal"),
    (14350.0, 0.2, 1.0, "nominal"), (14351.0, 0.2, 1.0, "below_plan"),  # WEIGHT_THRESHOLD 2.5 %: 350/14000 exactly
    (13650.0, 0.2, 1.0, "nominal"), (13649.0, 0.2, 1.0, "above_plan"),
    (14000.0, 0.19, 1.0, "nominal"), (14000.0, 0.17, 1.0, "below_plan"),  # ACCELERATION_THRESHOLD_G 0.02
    (14000.0, 0.21, 1.0, "nominal"), (14000.0, 0.23, 1.0, "above_plan"),
    (14000.0, 0.2, 0.96, "nominal"), (14000.0, 0.2, 0.94, "below_plan"),  # DENSITY_THRESHOLD 5 %
    (14000.0, 0.2, 1.04, "nominal"), (14000.0, 0.2, 1.06, "above_plan"),
])
def test_the_flag_is_raised_beyond_each_threshold(weight_lb, acceleration_g, density_factor, level):
    density = Parameters().air_density * density_factor
    estimate = _monitor_with([weight_lb] * 30, [acceleration_g] * 30, [density] * 30).estimate()
    assert estimate.confident and estimate.level == level
    assert estimate.weight_lb == weight_lb and estimate.weight_uncertainty_lb == 0.0
    assert estimate.acceleration_g == acceleration_g and estimate.air_density == density


def test_confidence_needs_min_samples_and_a_small_spread():
    planned = Parameters().weight_lb
    assert not _monitor_with([planned] * 24, [0.2] * 24, [0.0023769] * 24).estimate().confident  # 24 < 25
    assert _monitor_with([planned] * 25, [0.2] * 25, [0.0023769] * 25).estimate().confident
    spread = [planned * (1.0 + (0.02 if i % 2 else -0.02)) for i in range(30)]  # MAD 2 %: uncertainty 0.68 %
    wide = _monitor_with(spread, [0.2] * 30, [0.0023769] * 30).estimate()
    assert not wide.confident and wide.level == "unknown"
    assert wide.weight_uncertainty_lb == pytest.approx(1.2533 * 1.4826 * 0.02 * planned / math.sqrt(30), rel=1e-6)
