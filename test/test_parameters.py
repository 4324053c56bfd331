import json
import subprocess
import sys

import pytest

from tiltrotor_advisor.model.parameters import ParameterError, Parameters, aircraft_constants

VARIED_BY_LATER_STUDIES = ["weight_lb", "k_ind", "blade_cd", "eta_p", "rotor_inertia", "p_oei_hp", "pilot_delay_s"]


# MODEL.md section 12 (the paper's Appendix B) and STUDIES.md, as written there
APPENDIX_B = {
    "weight_lb": 14000.0, "rotor_radius_ft": 12.5, "rotor_speed_rad_s": 61.68, "solidity": 0.089,
    "nacelle_min_deg": 0.0, "nacelle_max_deg": 95.0, "p_oei_hp": 1250.0, "power_decay_time_s": 0.2,
    "pilot_delay_s": 1.0, "pitch_min_deg": -40.0, "pitch_max_deg": 40.0, "ct_min_over_sigma": 0.0001,
    "ct_max_over_sigma": 0.17, "ground_effect_factor": 1.0, "slipstream_area_efficiency": 0.9,
    "slipstream_velocity_factor": 1.5, "eta_p": 0.95, "tail_efficiency": 0.9, "cyclic_max_deg": 12.0,
    "elevator_max_deg": 20.0, "governor_gain": 12.0, "nacelle_rate_deg_s": 7.5, "flap_deg": 20.0,
    "air_density": 0.0023769, "thrust_rate_limit": 5.0, "stick_rate_limit": 0.5,  # (33)
    "download_critical_speed": 40.0, "download_shape_a": 1.386, "download_shape_b": 3.114,  # (A21)
    # MODEL.md now says 1.10 (the value the paper's runs used; its parameter list says 1.15): issue 17
    "k_ind": 1.10,
}
# Where the model departs from App. B on purpose, with the data behind it (issue 17, docs/model.md
# "Validation"): the blade profile drag of eq. (20) fitted to the TM-86833 full-scale rotor hover test
# (bench/profile_drag_fit.py) in place of App. B's constant c_d = 0.015
FROM_VALIDATION = {"blade_cd": 0.00975, "blade_cd_stall_rise": 0.0104, "blade_stall_width": 0.0235}


def test_nominal_values_are_valid_and_match_the_spec():
    p = Parameters().validate()
    for name, value in {**APPENDIX_B, **FROM_VALIDATION}.items():
        assert getattr(p, name) == value, name
    for name in VARIED_BY_LATER_STUDIES:
        assert name in Parameters.names()


def test_geometry_comes_from_the_shipped_constants():
    c = aircraft_constants()
    p = Parameters()
    pairs = {"pivot_aft_ft": "l_R", "pivot_above_ft": "h_R", "wing_ac_aft_ft": "l_W", "wing_ac_above_ft": "h_W",
             "fuselage_ac_aft_ft": "l_F", "fuselage_ac_above_ft": "h_F", "tail_ac_aft_ft": "l_HS",
             "tail_ac_above_ft": "h_HS", "mast_length_ft": "l_m", "wing_area_ft2": "S_W", "wing_chord_ft": "c_W",
             "tail_area_ft2": "S_H", "pitch_inertia": "Iyy"}
    for field, row in pairs.items():
        assert getattr(p, field) == c[row], field


def test_every_parameter_has_unit_source_and_a_range_holding_its_default():
    for row in Parameters().table():
        assert row["unit"] and row["source"], row["name"]
        assert row["min"] <= row["value"] <= row["max"], row["name"]


def test_yaml_round_trip(tmp_path):
    changed = Parameters().with_values(k_ind=1.2, weight_lb=13000)
    path = tmp_path / "p.yaml"
    changed.to_yaml(path)
    assert Parameters.from_yaml(path) == changed


@pytest.mark.parametrize("assignment, fragment", [
    ("k_ind=3", "k_ind = 3 - is outside its valid range 1 to 1.5"),
    ("nope=1", "unknown parameter 'nope'"),
    ("blade_cd=abc", "blade_cd = 'abc' is not a number (valid range 0.005 to 0.03)"),
    ("weight_lb", "not of the form NAME=VALUE"),
])
def test_bad_assignments_name_the_value_and_range(assignment, fragment):
    with pytest.raises(ParameterError) as error:
        Parameters().with_assignments([assignment])
    assert fragment in str(error.value)


def test_params_cli_lists_every_name_value_unit_and_range():
    out = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "params", "--json", "--set", "eta_p=0.9"],
                         capture_output=True, text=True, check=True).stdout
    rows = json.loads(out)
    assert [r["name"] for r in rows] == Parameters.names()
    by_name = {r["name"]: r for r in rows}
    assert by_name["eta_p"]["value"] == 0.9
    assert {"name", "value", "unit", "min", "max"} <= set(by_name["weight_lb"])


def test_the_papers_model_is_a_named_preset_that_differs_only_where_the_paper_does():
    """Issue 24: `--model paper` is the paper's equations (K_ind 1.15, the constant c_d 0.015, no tail drag,
    downwash, pylons or spinners, the engines always delivering P_a); every other parameter keeps the validated
    default."""
    from tiltrotor_advisor.model.parameters import MODEL_PRESETS, ParameterError
    assert MODEL_PRESETS == ("validated", "paper")
    assert Parameters.preset("validated") == Parameters()
    paper = Parameters.preset("paper")
    changed = {name: value for (name, value), (_, default) in zip(paper, Parameters()) if value != default}
    assert changed == {"k_ind": 1.15, "blade_cd": 0.015, "blade_cd_stall_rise": 0.0, "tail_drag_factor": 0.0,
                       "downwash_factor": 0.0, "pylon_drag_factor": 0.0, "spinner_drag_factor": 0.0,
                       "power_fraction_min": 1.0}
    with pytest.raises(ParameterError, match="model 'gtrs' is not a preset; known: validated, paper"):
        Parameters.preset("gtrs")


def test_a_parameter_file_applies_on_top_of_the_preset_and_set_on_top_of_both(tmp_path):
    import argparse
    from tiltrotor_advisor.cli.common import add_model_options, model_parameters
    parser = argparse.ArgumentParser()
    add_model_options(parser)
    (tmp_path / "p.yaml").write_text("k_ind: 1.12\nweight_lb: 13000\n")
    args = parser.parse_args(["--model", "paper", "--params", str(tmp_path / "p.yaml"), "--set", "weight_lb=12500"])
    params = model_parameters(args)
    assert params.k_ind == 1.12 and params.weight_lb == 12500.0  # the file over the preset, --set over the file
    assert params.blade_cd == 0.015 and params.pylon_drag_factor == 0.0  # the rest of the preset stays
    assert model_parameters(parser.parse_args([])) == Parameters()
