import math

import numpy as np
import pytest

from tiltrotor_advisor.model.parameters import ParameterError, Parameters
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure, failure_point
from tiltrotor_advisor.takeoff.pilot_delay import initial_condition


def test_nominal_failure_point_matches_the_spec_numbers():
    distance, speed, time_s, ground_run = failure_point(TakeoffProcedure())
    assert abs(ground_run - 354) < 1 and abs(distance - 425) < 1  # MODEL.md section 6
    assert abs(speed / 1.6878 - 43.9) < 0.1 and abs(time_s - 11.5) < 0.05


def test_failure_at_liftoff_is_at_the_end_of_the_ground_run():
    distance, speed, _, ground_run = failure_point(TakeoffProcedure(failure_height_ft=0.0))
    assert distance == ground_run and math.isclose(speed, 40 * 1.6878098571)


@pytest.fixture(scope="module")
def nominal():
    return initial_condition(TakeoffProcedure(), Parameters())


def test_pilot_delay_keeps_rotor_speed_by_the_governor(nominal):
    omega = np.array(nominal.delay_history["states"])[:, 4]
    assert np.abs(omega - 61.68).max() < 1e-6  # eq. (48) from Omega = Omega0 keeps it there
    thrust = np.array(nominal.delay_history["thrust_lb"])
    # thrust follows the decaying power, eq. (18): from the all-engine power to nearly P_OEI = 1,250 hp in 1 s
    # (t_p = 0.2 s).  Momentum theory's P ~ T^1.5 in hover (P ~ T at constant inflow, P ~ T^2 with a constant
    # v_i/T): the thrust falls by less than the power and by more than its square root
    power_ratio = 1250.0 / nominal.failure.power_before_failure_hp
    assert power_ratio < thrust[-1] / thrust[0] < power_ratio ** 0.5


def test_pilot_delay_adds_about_75_ft(nominal):
    assert 70 < nominal.state[6] - nominal.failure.distance_ft < 80  # MODEL.md: ~75 ft
    assert nominal.time_since_failure_s == 1.0
    assert nominal.failure.power_before_failure_hp < 3100.0  # TM X-62407: 2 x 1,550 shp takeoff rating


def test_power_required_equals_power_available_through_the_delay(nominal, xv15):
    from tiltrotor_advisor.model.rotor import power_available
    p = Parameters()
    times = nominal.delay_history["time_s"]
    for t, state, thrust in list(zip(times, nominal.delay_history["states"], nominal.delay_history["thrust_lb"]))[::5]:
        control = [thrust, nominal.control[1], nominal.control[2]]
        required = xv15.evaluate_outputs(state, control, p)["power_required"]
        available = float(power_available(t, nominal.failure.power_before_failure_hp, p))
        assert abs(required - available) < 1e-6 * available


@pytest.mark.parametrize("field, value, fragment", [
    ("failure_height_ft", -1.0, "failure_height_ft = -1.0 ft is outside its valid range 0 to 100 ft"),
    ("liftoff_speed_kn", 5.0, "liftoff_speed_kn = 5.0 kn is outside its valid range 20 to 80 kn"),
])
def test_bad_procedure_is_rejected(field, value, fragment):
    with pytest.raises(ParameterError) as error:
        TakeoffProcedure(**{field: value}).validate()
    assert fragment in str(error.value)
