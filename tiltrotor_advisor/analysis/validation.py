"""The model against independent XV-15 data (issue 17), at each dataset's own conditions.

The data are the package's copy of ``data/xv15/validation/`` (its README: sources, conditions, what is
unknown).  Each comparison is a list of Rows: a quantity at a condition, the model's value, the data's,
their difference and the data's uncertainty; ``within`` says whether the difference is inside the target
(or the uncertainty where the issue sets no target).  So far (first part of issue 17):

* ``gtrs_trim``: level helicopter-mode trim (nacelle 90) at 13,000 lb, sea-level density, 589 rpm, against
  the GTRS rows of Kleinhesselink's Table C-1 at 20-100 kt: pitch attitude (target 1 deg), thrust per rotor
  (target 3 %) and longitudinal stick (GTRS stick minus its 4.8 in neutral; no target: the two stick
  gearings are not known to be the same).  GTRS flies flap 40; this model has the flap-20 wing tables
  only, so its wing is the flap-20 wing: said in every report.
* ``gtrs_loads``: the same trims against the CR-166537 printouts at 40-100 kt: wing lift and drag and the
  airframe drag (fuselage + wing + tail here; GTRS also counts the pylons and engine thrust), printed
  precision only, so the "uncertainty" is that precision and the differences are judged against 10 %.
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
from pathlib import Path

from ..model.parameters import Parameters

DATA = Path(__file__).resolve().parents[1] / "data" / "xv15" / "validation"
GTRS_WEIGHT_LB = 13000.0
GTRS_DENSITY = 0.002377  # slug/ft^3, printed in CR-166537
GTRS_ROTOR_SPEED_RAD_S = 589.0 * 2.0 * math.pi / 60.0
GTRS_STICK_NEUTRAL_IN = 4.8  # Table C-1's stick: 9.6 in of travel, neutral at mid-travel
TRIM_SPEEDS_KT = (20.0, 40.0, 60.0, 80.0, 100.0)
PITCH_TARGET_DEG = 1.0
THRUST_TARGET = 0.03  # of the data's thrust
LOAD_TARGET = 0.10
FLAP_NOTE = ("GTRS trims at flap 40 / flaperon 25; this model has the GTRS wing tables of flap 20 / 12.5 only "
             "(docs/model.md), so its wing is the flap-20 wing")


@dataclass(frozen=True)
class Row:
    comparison: str
    quantity: str
    condition: str  # e.g. "40 kt"
    unit: str
    model: float
    data: float
    uncertainty: float  # the data's, in the same unit (printed precision where that is all there is)
    tolerance: float  # what the difference is judged against (the target, or the uncertainty)

    @property
    def difference(self) -> float:
        return self.model - self.data

    @property
    def within(self) -> bool:
        return math.isfinite(self.difference) and abs(self.difference) <= self.tolerance

    def as_dict(self) -> dict:
        return {**asdict(self), "difference": self.difference, "within": self.within}


def read_csv(name: str) -> list[dict]:
    with (DATA / name).open(newline="") as stream:
        return list(csv.DictReader(stream))


def gtrs_conditions(params: Parameters | None = None) -> Parameters:
    """The model's parameters at the GTRS check cases' weight, density and rotor speed."""
    return (params or Parameters()).with_values(weight_lb=GTRS_WEIGHT_LB, air_density=GTRS_DENSITY,
                                                rotor_speed_rad_s=GTRS_ROTOR_SPEED_RAD_S)


def model_trims(params: Parameters, speeds_kt=TRIM_SPEEDS_KT) -> dict:
    """{speed: (TrimResult, power breakdown)} of level helicopter-mode trims."""
    from ..model.power_breakdown import power_breakdown
    from ..model.trim import trim
    trims = {}
    for speed in speeds_kt:
        result = trim(speed, 0.0, 90.0, 0.0, params)
        trims[speed] = (result, power_breakdown(result.state, result.control, params))
    return trims


def compare_gtrs_trim(trims: dict) -> list[Row]:
    """Model trims against the GTRS rows of Table C-1 (printed to 0.01: that is their uncertainty)."""
    rows = []
    for entry in read_csv("kleinhesselink2007_tableC1_heli_trim.csv"):
        speed = float(entry["airspeed_kt"])
        if entry["source_column"] != "GTRS" or speed not in trims:
            continue
        result, _ = trims[speed]
        at = f"{speed:g} kt"
        thrust = float(entry["thrust_per_rotor_lb"])
        rows += [Row("gtrs_trim", "pitch attitude", at, "deg", result.pitch_deg, float(entry["pitch_attitude_deg"]),
                     0.005, PITCH_TARGET_DEG),
                 Row("gtrs_trim", "thrust per rotor", at, "lb", result.thrust_lb, thrust, 0.005,
                     THRUST_TARGET * thrust),
                 Row("gtrs_trim", "longitudinal stick from neutral", at, "in", result.stick_in,
                     float(entry["long_stick_in"]) - GTRS_STICK_NEUTRAL_IN, 0.005, 0.005)]
    return rows


def compare_gtrs_loads(trims: dict) -> list[Row]:
    """Model airframe loads against the CR-166537 printouts, in wind axes (the README's section 3)."""
    rows = []
    for entry in read_csv("cr166537_heli_trim_wind_axes_derived.csv"):
        speed = float(entry["airspeed_kt"])
        if speed not in trims:
            continue
        _, parts = trims[speed]
        surfaces = parts["surfaces_lb"]
        at = f"{speed:g} kt"
        airframe_drag = sum(s["drag"] for s in surfaces.values())
        for quantity, model, data in (("wing lift", surfaces["wing"]["lift"], float(entry["wing_lift_lbf"])),
                                      ("wing drag", surfaces["wing"]["drag"], float(entry["wing_drag_lbf"])),
                                      ("airframe drag", airframe_drag, float(entry["airframe_drag_lbf"]))):
            rows.append(Row("gtrs_loads", quantity, at, "lb", model, data, 0.05, LOAD_TARGET * abs(data)))
    return rows


def validate(params: Parameters | None = None) -> dict:
    """Every comparison implemented so far, JSON-ready: rows, notes and a summary per comparison."""
    conditions = gtrs_conditions(params)
    trims = model_trims(conditions)
    rows = compare_gtrs_trim(trims) + compare_gtrs_loads(trims)
    comparisons = {}
    for row in rows:
        entry = comparisons.setdefault(row.comparison, {"rows": [], "within": 0, "count": 0})
        entry["rows"].append(row.as_dict())
        entry["count"] += 1
        entry["within"] += int(row.within)
    return {"conditions": {"weight_lb": GTRS_WEIGHT_LB, "air_density": GTRS_DENSITY,
                           "rotor_speed_rad_s": GTRS_ROTOR_SPEED_RAD_S, "nacelle_deg": 90.0,
                           "flight_path_angle_deg": 0.0},
            "comparisons": comparisons, "notes": [FLAP_NOTE,
                                                  "not yet compared (issue 17 continues): TM-84222 power against "
                                                  "airspeed, Yan 2023 trim, TM-86833 hover power, TM X-62407 hover "
                                                  "weight"]}


def report_markdown(result: dict) -> str:
    """docs/validation.md: one table per comparison (model, data, difference, the data's uncertainty)."""
    lines = ["# The model against independent XV-15 data", "",
             "Generated by `tiltrotor validate --out docs` (analysis/validation.py); the data and their sources: "
             "`tiltrotor_advisor/data/xv15/validation/README.md`. Conditions of the GTRS cases: "
             f"{result['conditions']['weight_lb']:,.0f} lb, {result['conditions']['air_density']} slug/ft^3, "
             f"{result['conditions']['rotor_speed_rad_s']:.2f} rad/s (589 rpm), nacelle 90, level.", ""]
    lines += [f"- {note}" for note in result["notes"]] + [""]
    for name, entry in result["comparisons"].items():
        lines += [f"## {name}: {entry['within']} of {entry['count']} within their tolerance", "",
                  "| quantity | condition | model | data | difference | data uncertainty | tolerance | within |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for row in entry["rows"]:
            lines.append(f"| {row['quantity']} | {row['condition']} | {row['model']:.2f} {row['unit']} | "
                         f"{row['data']:.2f} | {row['difference']:+.2f} | {row['uncertainty']:g} | "
                         f"{row['tolerance']:.2f} | {'yes' if row['within'] else 'no'} |")
        lines.append("")
    lines.append("![model over the GTRS points](figures/validation.png)")
    return "\n".join(lines) + "\n"


def figure(result: dict, path: Path) -> Path:
    """Model curves over the data points, one panel per quantity."""
    from ..plotting import plt, save_figure
    quantities = [(name, q) for name, entry in result["comparisons"].items()
                  for q in dict.fromkeys(r["quantity"] for r in entry["rows"])]
    fig, axes = plt.subplots(2, math.ceil(len(quantities) / 2), figsize=(4 * math.ceil(len(quantities) / 2), 6.5))
    for axis, (name, quantity) in zip(axes.ravel(), quantities):
        rows = [r for r in result["comparisons"][name]["rows"] if r["quantity"] == quantity]
        speeds = [float(r["condition"].split()[0]) for r in rows]
        axis.plot(speeds, [r["model"] for r in rows], "-", label="model")
        axis.errorbar(speeds, [r["data"] for r in rows], yerr=[r["tolerance"] for r in rows], fmt="o",
                      label="GTRS (bar: tolerance)")
        axis.set_title(quantity, fontsize=9)
        axis.set_xlabel("airspeed (kt)")
        axis.set_ylabel(rows[0]["unit"])
        axis.legend(fontsize=7)
    for axis in axes.ravel()[len(quantities):]:
        axis.axis("off")
    fig.tight_layout()
    return save_figure(fig, path)
