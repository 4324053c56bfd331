import math

import pytest

from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.model.power_breakdown import power_breakdown
from tiltrotor_advisor.model.trim import trim


@pytest.mark.parametrize("speed, nacelle", [(0.0, 90.0), (46.0, 70.0), (100.0, 60.0)])
def test_the_terms_of_eq_20_add_up_to_the_power_required(params, speed, nacelle):
    result = trim(speed, 0.0, nacelle, 0.0, params)
    parts = power_breakdown(result.state, result.control, params)
    assert math.isclose(parts["power_required_hp"], result.power_required_hp, rel_tol=1e-12)
    assert math.isclose(sum(parts["rotor_power_hp"].values()), result.power_required_hp, rel_tol=1e-9)
    assert parts["rotor_power_hp"]["induced"] > 0 and parts["rotor_power_hp"]["profile"] > 0


def test_in_level_flight_the_rotors_balance_the_surfaces_lift_and_drag():
    # without downwash every surface sees the free stream, so lift is vertical and drag horizontal
    params = Parameters().with_values(downwash_factor=0.0)
    result = trim(60.0, 0.0, 70.0, 0.0, params)
    parts = power_breakdown(result.state, result.control, params)
    rotor_angle = math.radians(result.pitch_deg) + math.radians(70.0) - math.radians(parts["cyclic_deg"])
    surfaces = parts["surfaces_lb"].values()
    forward = 2 * result.thrust_lb * math.cos(rotor_angle) - sum(s["drag"] for s in surfaces)
    upward = 2 * result.thrust_lb * math.sin(rotor_angle) + sum(s["lift"] for s in surfaces) - params.weight_lb
    assert abs(forward) < 1e-3 and abs(upward) < 1e-3
    assert parts["surfaces_lb"]["wing"]["lift"] > 1000  # at 60 kn the wing carries a real share
    assert math.isclose(parts["wing_angle_of_attack_deg"], result.pitch_deg, abs_tol=1e-6)  # level, q = 0


def test_ground_effect_scales_the_induced_term_alone():
    """Eq. (20): f_G multiplies K_ind v only; at one state and control the other terms stay."""
    result = trim(20.0, 0.0, 85.0, 0.0, Parameters())
    free_air = power_breakdown(result.state, result.control, Parameters())["rotor_power_hp"]
    in_effect = power_breakdown(result.state, result.control,
                                Parameters().with_values(ground_effect_factor=0.8))["rotor_power_hp"]
    assert in_effect["induced"] == pytest.approx(0.8 * free_air["induced"], rel=1e-12)
    for term in free_air.keys() - {"induced"}:
        assert in_effect[term] == pytest.approx(free_air[term], rel=1e-12), term
