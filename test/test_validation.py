"""`tiltrotor validate` (issue 17, first part): the comparison code on known input gives the known table,
the model's validated figures are pinned (they move with the model: say so in the commit), and
docs/validation.md is what the command writes.  Data values below are read from the dataset files' rows
(the README's tables), not from the code under test."""

import json
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from tiltrotor_advisor.analysis.validation import (compare_gtrs_loads, compare_gtrs_trim, report_markdown,
                                                   validate)

ROOT = Path(__file__).resolve().parents[1]


def _fake_trims(pitch_deg, thrust_lb, stick_in, surfaces):
    result = SimpleNamespace(pitch_deg=pitch_deg, thrust_lb=thrust_lb, stick_in=stick_in)
    return {40.0: (result, {"surfaces_lb": surfaces})}


def test_a_known_trim_gives_the_known_table():
    trims = _fake_trims(-2.0, 6300.0, 0.5, {})
    rows = {row.quantity: row for row in compare_gtrs_trim(trims)}
    assert set(rows) == {"pitch attitude", "thrust per rotor", "longitudinal stick from neutral"}
    pitch, thrust, stick = (rows[q] for q in ("pitch attitude", "thrust per rotor",
                                              "longitudinal stick from neutral"))
    # Table C-1, GTRS, 40 kt: pitch -2.52 deg, thrust 6,097.19 lb, stick 5.07 in (neutral 4.8 in)
    assert pitch.data == -2.52 and pitch.difference == pytest.approx(0.52) and pitch.within  # target 1 deg
    assert thrust.data == 6097.19 and thrust.difference == pytest.approx(202.81)
    assert thrust.tolerance == pytest.approx(0.03 * 6097.19) and not thrust.within  # 202.8 > 182.9 lb
    assert stick.data == pytest.approx(0.27) and stick.difference == pytest.approx(0.23) and not stick.within
    assert pitch.condition == "40 kt" and pitch.unit == "deg"


def test_known_loads_give_the_known_table():
    surfaces = {"fuselage": {"lift": 0.0, "drag": 10.0}, "wing": {"lift": 700.0, "drag": 320.0},
                "tail": {"lift": 0.0, "drag": 5.0}}
    rows = {row.quantity: row for row in compare_gtrs_loads(_fake_trims(0.0, 0.0, 0.0, surfaces))}
    # CR-166537 at 40 kt, wind axes: wing lift 734.0, wing drag 318.1, airframe drag 427.8 lbf
    assert rows["wing lift"].difference == pytest.approx(-34.0) and rows["wing lift"].within  # 10 %: 73.4 lb
    assert rows["wing drag"].difference == pytest.approx(1.9) and rows["wing drag"].within
    assert rows["airframe drag"].model == pytest.approx(335.0)
    assert rows["airframe drag"].difference == pytest.approx(-92.8) and not rows["airframe drag"].within


@pytest.fixture(scope="module")
def result():
    return validate()


def _row(result, comparison, quantity, condition):
    return next(r for r in result["comparisons"][comparison]["rows"]
                if r["quantity"] == quantity and r["condition"] == condition)


def test_the_validated_figures_of_this_model(result):
    """The model as it stands (issue 17 will change it, and these with it).  Measured 2026-12-18: the thrust
    per rotor matches GTRS at 40 kt, the pitch is 3-8 deg less nose-down at 40-100 kt, the wing lifts far more
    (flap 20 here, flap 40 in GTRS) and the airframe drag is lower."""
    assert result["conditions"]["weight_lb"] == 13000.0 and result["conditions"]["nacelle_deg"] == 90.0
    assert _row(result, "gtrs_trim", "thrust per rotor", "40 kt")["model"] == pytest.approx(6095.1, abs=5.0)
    assert _row(result, "gtrs_trim", "pitch attitude", "40 kt")["model"] == pytest.approx(0.57, abs=0.05)
    assert _row(result, "gtrs_trim", "pitch attitude", "100 kt")["difference"] == pytest.approx(8.19, abs=0.05)
    assert _row(result, "gtrs_loads", "wing lift", "100 kt")["model"] == pytest.approx(2906.7, abs=10.0)
    assert _row(result, "gtrs_loads", "wing drag", "40 kt")["model"] == pytest.approx(294.9, abs=3.0)
    assert result["comparisons"]["gtrs_trim"]["within"] == 2 and result["comparisons"]["gtrs_loads"]["within"] == 4
    # the isolated rotor in hover: about 9 % more power than the TM-86833 test fit at C_T/sigma 0.10 (0.00865)
    hover = _row(result, "hover_rotor", "C_P/sigma", "C_T/sigma 0.10")
    assert hover["data"] == 0.00865 and hover["model"] == pytest.approx(0.00955, abs=0.00002)
    assert result["comparisons"]["hover_rotor"]["count"] == 17
    # level flight over hover power, nacelle 90: the data's bucket near 45 KCAS matches, above it the model's
    # power rises far less (94.3 KCAS: 1,892 / 1,855 hp in flight)
    low = _row(result, "flight_power", "power / hover power, nacelle 90", "44.7 kcas")
    assert low["data"] == pytest.approx(1048 / 1855) and low["within"]
    fast = _row(result, "flight_power", "power / hover power, nacelle 90", "94.3 kcas")
    assert fast["data"] == pytest.approx(1892 / 1855) and fast["model"] == pytest.approx(0.55, abs=0.01)
    assert result["comparisons"]["flight_power"]["count"] == 23
    # trim pitch against Yan 2023's flight markers: less nose-down here also at nacelle 60, where both are flap 20
    n60 = _row(result, "flight_trim", "pitch attitude, nacelle 60 (flap 20)", "101.1 kt")
    assert n60["data"] == 3.0 and n60["model"] == pytest.approx(6.95, abs=0.05) and not n60["within"]
    assert result["comparisons"]["flight_trim"]["count"] == 14
    # the heaviest OGE hover at take-off power (TM X-62407 fig. 5.1.1): this model hovers heavier, at sea level
    # its C_T/sigma limit comes first
    at_6183 = _row(result, "hover_weight", "OGE hover weight at take-off power", "6183 ft")
    assert at_6183["data"] == 13554.0 and at_6183["model"] == pytest.approx(14357.8, abs=5.0)
    assert math.isnan(_row(result, "hover_weight", "OGE hover weight at take-off power", "229 ft")["model"])
    assert any("flap 40" in note for note in result["notes"])  # said plainly
    for name, entry in result["comparisons"].items():
        assert all(math.isfinite(r["data"]) for r in entry["rows"])
        missing = [r["condition"] for r in entry["rows"] if not math.isfinite(r["model"])]
        assert missing == (["229 ft"] if name == "hover_weight" else []), (name, missing)
        assert not any(r["within"] for r in entry["rows"] if not math.isfinite(r["model"]))


def test_docs_validation_is_what_the_command_writes(result):
    assert (ROOT / "docs" / "validation.md").read_text() == report_markdown(result), \
        "docs/validation.md is out of date: tiltrotor validate --out docs"


def test_the_command_prints_json_and_writes_its_files(tmp_path):
    done = subprocess.run([sys.executable, "-m", "tiltrotor_advisor.cli", "validate", "--json", "--out",
                           str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    assert printed["comparisons"]["gtrs_trim"]["count"] == 15 and printed["comparisons"]["gtrs_loads"]["count"] == 12
    assert [r["x"] for r in printed["comparisons"]["hover_rotor"]["rows"]][:2] == [0.01, 0.02]
    assert (tmp_path / "validation.md").read_text().startswith("# The model against independent XV-15 data")
    assert (tmp_path / "figures" / "validation.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "validation.json").read_text())["comparisons"] == printed["comparisons"]
