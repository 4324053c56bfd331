"""Flight-manual charts: the standard atmosphere, the maximum-weight root, `tiltrotor charts` end to end."""

import json
import os
import subprocess
import sys

import pytest

from tiltrotor_advisor.model.atmosphere import at_ambient, density_ratio
from tiltrotor_advisor.analysis.charts import MaxWeightQuery, maximum_weight
from tiltrotor_advisor.cli import main
from tiltrotor_advisor.model.parameters import ParameterError, Parameters

ENV = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def test_standard_atmosphere_density_ratio():
    assert density_ratio(0.0) == pytest.approx(1.0)
    assert density_ratio(5000.0) == pytest.approx(0.8617, abs=2e-4)  # ICAO table
    assert density_ratio(10000.0) == pytest.approx(0.7385, abs=2e-4)
    assert density_ratio(0.0, 35.0) == pytest.approx(288.15 / 308.15)
    hot = at_ambient(Parameters(), 0.0, 35.0)
    sigma = 288.15 / 308.15
    assert hot.p_oei_hp == pytest.approx(1250.0 * sigma) and hot.air_density == pytest.approx(0.0023769 * sigma)
    with pytest.raises(ParameterError, match="20000 ft is outside the valid range -1000 to 15000 ft"):
        density_ratio(20000.0)


def _query(runway, known=()):
    return MaxWeightQuery(runway, 0.0, None, tuple(known))


def test_maximum_weight_is_the_root_of_field_length_minus_runway():
    line = lambda w: 700.0 + (w - 14000.0) * 0.1  # noqa: E731
    result = maximum_weight(_query(750.0, [(14000.0, 700.0)]), evaluate=line)
    assert result["status"] == "solved" and result["maximum_weight_lb"] == pytest.approx(14500.0, abs=25.0)
    assert line(result["maximum_weight_lb"]) <= 750.0 < line(result["first_weight_not_fitting_lb"])
    # a field length that jumps over the runway: the weight below the jump, not Brent's estimate of it
    jump = lambda w: 700.0 if w < 14321.0 else 800.0  # noqa: E731
    result = maximum_weight(_query(750.0, [(14000.0, 700.0), (15000.0, 800.0)]), evaluate=jump)
    assert result["maximum_weight_lb"] < 14321.0 <= result["first_weight_not_fitting_lb"]
    assert result["first_weight_not_fitting_lb"] - result["maximum_weight_lb"] <= 2 * 25.0
    assert maximum_weight(_query(200.0), evaluate=line)["maximum_weight_lb"] is None  # not even 10,000 lb fits
    assert maximum_weight(_query(2000.0), evaluate=line)["maximum_weight_lb"] == 16000.0  # the weight limit fits
    impossible_above = lambda w: None if w > 15000.0 else line(w)  # noqa: E731
    result = maximum_weight(_query(900.0), evaluate=impossible_above)
    assert result["maximum_weight_lb"] <= 15000.0 + 25.0


@pytest.mark.parametrize("argv, message", [
    (["charts", "--weights", "9000"], "--weights 9000 lb is outside the valid range"),
    (["charts", "--runways", "0"], "--runways 0 ft is outside the valid range"),
    (["charts", "--ambient", "20000:isa"], "20000 ft is outside the valid range"),
    (["charts", "--ambient", "high"], "give PRESSURE_ALTITUDE_FT:TEMPERATURE_C"),
])
def test_charts_bad_input_is_refused_before_any_solve(argv, message, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_the_regulatory_wind_factoring_is_25_105_d_1():
    from tiltrotor_advisor.takeoff.rules import factored_wind_kn
    assert factored_wind_kn(10.0) == 5.0 and factored_wind_kn(-10.0) == -15.0 and factored_wind_kn(0.0) == 0.0


@pytest.mark.parametrize("argv, message", [
    (["--winds", "40"], "--winds 40 kn is outside the valid range of wind_kn, -15 to 30 kn"),
    (["--winds", "-12", "--wind-factoring"], "--winds -12 kn (factored: -18 kn) is outside the valid range"),
])
def test_charts_bad_winds_are_refused_before_any_solve(argv, message, capsys, tmp_path):
    assert main(["charts"] + argv + ["--out", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_charts_end_to_end_a_point_and_a_runway_no_weight_fits(tmp_path):
    """One weight, one ambient, calm, on processes: the chart's point solved, its table and figure, and the
    maximum weight for a 300 ft runway, which no weight from 10,000 lb fits (two decision analyses: 14,000 and
    10,000 lb).  The maximum-weight root itself is tested above on known field lengths; the root found from
    real analyses, with the same checks (charts_speed.check_maximum_weight), and the wind-corrected chart are
    `make bench`'s (bench/charts_speed.py: the default charts against docs/charts.md), for time."""
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "charts", "--weights", "14000",
                           "--ambient", "0:isa", "--runways", "300", "--jobs", "2", "--out", str(tmp_path)],
                          capture_output=True, text=True, env=ENV, timeout=1200)
    assert done.returncode == 0, done.stderr
    data = json.loads((tmp_path / "charts.json").read_text())
    point, limit = data["points"][0], data["maximum_weight"][0]
    assert point["status"] == "solved" and 600.0 < point["field_length_required_ft"] < 1000.0
    assert point["weight_lb"] == 14000.0 and point["tdp"]["speed_kn"] > 0.0
    assert limit["maximum_weight_lb"] is None and limit["status"] == "no weight from 10,000 lb fits"
    text = (tmp_path / "charts.md").read_text()
    assert f"| {point['ambient']} | 14,000 | {point['field_length_required_ft']:,.0f} |" in text
    assert f"| {limit['ambient']} | 300 | - | no weight from 10,000 lb fits |" in text
    assert "## Wind correction" not in text and "wind_correction" not in data
    assert (tmp_path / "charts.png").stat().st_size > 20_000
