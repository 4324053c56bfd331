"""What every comparison of ``validation`` is made of: the data's folder, the GTRS conditions and a Row."""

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
DATA_NAMES = {"gtrs_trim": "GTRS", "gtrs_loads": "GTRS", "gtrs_components": "GTRS", "hover_rotor": "TM-86833",
              "flight_power": "TM-84222", "flight_trim": "Yan 2023", "hover_weight": "TM X-62407"}
FLAP_NOTE = ("GTRS trims at flap 40 / flaperon 25; this model's wing fits are of the GTRS flap-20 / 12.5 tables "
             "only (the paper's configuration, docs/model.md), so its wing is the flap-20 wing; gtrs_components "
             "also reads the shipped flap-40 table at GTRS's own state")

NOT_COMPARED = ("not compared: Yan 2023's stick, collective and power (their 0-100 % stick reference, the radius of "
                "their collective and whether their power is shaft or engine power are unknown); airplane mode "
                "with flaps up (TM-84222, Yan 2023: flap-20 wing only here)")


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
    x: float = math.nan  # the condition as a number, for the figure (airspeed, thrust coefficient)
    x_label: str = "airspeed (kt)"

    @property
    def difference(self) -> float:
        return self.model - self.data

    @property
    def within(self) -> bool:
        return math.isfinite(self.difference) and abs(self.difference) <= self.tolerance

    def as_dict(self) -> dict:
        return {**asdict(self), "difference": self.difference, "within": self.within}


def number(value: float, signed: bool = False) -> str:
    """Two decimals, or five for the small coefficients."""
    digits = 5 if 0.0 < abs(value) < 0.1 else 2
    return f"{value:+.{digits}f}" if signed else f"{value:.{digits}f}"


def read_csv(name: str) -> list[dict]:
    with (DATA / name).open(newline="") as stream:
        return list(csv.DictReader(stream))


def gtrs_conditions(params: Parameters | None = None) -> Parameters:
    """The model's parameters at the GTRS check cases' weight, density and rotor speed."""
    return (params or Parameters()).with_values(weight_lb=GTRS_WEIGHT_LB, air_density=GTRS_DENSITY,
                                                rotor_speed_rad_s=GTRS_ROTOR_SPEED_RAD_S)
