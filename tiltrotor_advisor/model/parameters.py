"""The model parameters: one typed source of truth.

Every number the XV-15 model uses lives here with its unit, source and valid
range.  Geometry (lever arms, areas, chords) is read from the shipped copy of
``constants.csv`` so that every part of the code agrees on it.  Angles are
stored in degrees and powers in hp because that is how the sources and users
state them; the model converts to rad and ft lb/s at the point of use.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass, field, fields
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Iterator

import yaml

from .units import GRAVITY_FT_S2, KNOT_TO_FT_S


class ParameterError(ValueError):
    """A parameter name or value that the model cannot use."""


@lru_cache(maxsize=None)
def aircraft_constants() -> dict[str, float]:
    """The numeric rows of the shipped constants.csv (GTRS, TM X-62407)."""
    path = resources.files("tiltrotor_advisor") / "data" / "xv15" / "constants.csv"
    with path.open() as stream:
        return {row["name"]: float(row["value"]) for row in csv.DictReader(stream)}


def _constant(name: str) -> float:
    return aircraft_constants()[name]


def _p(default, unit: str, low: float, high: float, source: str, symbol: str = "", description: str = ""):
    return field(default=default, metadata={
        "unit": unit, "range": (low, high), "source": source, "symbol": symbol, "description": description})


_CSV = "data/xv15/constants.csv"
MODEL_PRESETS = ("validated", "paper")  # Parameters.preset; the non-default ones in data/models/<name>.yaml


@dataclass
class Parameters:
    """Nominal XV-15 short-takeoff model (MODEL.md section 12, XV15_DATA.md)."""

    # --- mass and inertia -------------------------------------------------
    weight_lb: float = _p(14000.0, "lb", 10000.0, 16000.0, "STUDIES.md nominal (design 13,000, max 15,000)", "W",
                          "gross weight")
    pitch_inertia: float = _p(_constant("Iyy"), "slug ft^2", 10000.0, 30000.0, "CR-166537 via " + _CSV, "I_y",
                              "pitch moment of inertia")
    rotor_inertia: float = _p(700.0, "slug ft^2", 200.0, 1500.0,
                              "estimate: 3 blades x 102.5 slug ft^2 + ~14% hub, x 2 rotors (XV15_DATA.md)", "I_R",
                              "polar inertia of both rotors and drive train, referred to rotor speed")
    # --- rotor ------------------------------------------------------------
    rotor_radius_ft: float = _p(_constant("R"), "ft", 10.0, 15.0, "CR-166536 via " + _CSV, "R", "rotor radius")
    rotor_speed_rad_s: float = _p(61.68, "rad/s", 50.0, 70.0, "paper App. B (589 rpm)", "Omega0",
                                  "governed rotor speed")
    solidity: float = _p(_constant("sigma"), "-", 0.05, 0.15, "TM X-62407 via " + _CSV, "sigma", "rotor solidity")
    k_ind: float = _p(1.10, "-", 1.0, 1.5, "paper's sensitivity table (nominal 1.10; its App. B list says 1.15: "
                      "docs/model.md)", "K_ind", "induced power factor")
    ground_effect_factor: float = _p(1.0, "-", 0.5, 1.0, "paper App. B", "f_G", "ground-effect factor on induced power")
    blade_cd: float = _p(0.00975, "-", 0.005, 0.03, "TM-86833 full-scale rotor hover test (the paper's App. B: "
                         "0.015, no stall rise; docs/model.md)", "c_d", "blade profile drag coefficient below stall")
    blade_cd_stall_rise: float = _p(0.0104, "-", 0.0, 0.05, "TM-86833 full-scale rotor hover test (0: the paper's "
                                    "constant c_d; docs/model.md)", "c_d,s", "profile drag added at C_T/sigma 0.15")
    blade_stall_width: float = _p(0.0235, "-", 0.005, 0.1, "TM-86833 full-scale rotor hover test (docs/model.md)",
                                  "w_s", "C_T/sigma over which the added profile drag grows e-fold")
    eta_p: float = _p(0.95, "-", 0.8, 1.0, "paper App. B", "eta_p", "power (transmission) efficiency")
    ct_min_over_sigma: float = _p(0.0001, "-", 0.0, 0.05, "paper App. B", "C_Tmin/sigma", "lowest thrust coefficient")
    ct_max_over_sigma: float = _p(0.17, "-", 0.1, 0.2, "paper App. B", "C_Tmax/sigma", "highest thrust coefficient")
    # --- controls ---------------------------------------------------------
    stick_max_in: float = _p(5.0, "in", 1.0, 10.0, "estimate: only s/s_max enters the model", "s_max",
                             "longitudinal stick travel")
    cyclic_max_deg: float = _p(12.0, "deg", 0.0, 20.0, "paper App. B", "beta_max", "rotor cyclic at full stick")
    elevator_max_deg: float = _p(20.0, "deg", 0.0, 20.0, "paper App. B; TM X-62407", "delta_e_max",
                                 "elevator at full stick")
    nacelle_min_deg: float = _p(0.0, "deg", 0.0, 95.0, "paper App. B", "i_n,min", "lowest nacelle angle")
    nacelle_max_deg: float = _p(95.0, "deg", 0.0, 95.0, "paper App. B", "i_n,max", "highest nacelle angle")
    nacelle_rate_deg_s: float = _p(7.5, "deg/s", 0.5, 30.0, "paper App. B", "di_n/dt max", "nacelle rate limit")
    thrust_rate_limit: float = _p(5.0, "-", 0.1, 50.0, "paper eq. 33", "|dCTbar/dtau|", "normalised thrust rate limit")
    stick_rate_limit: float = _p(0.5, "-", 0.01, 5.0, "paper eq. 33", "|dsbar/dtau|", "normalised stick rate limit")
    pitch_min_deg: float = _p(-40.0, "deg", -90.0, 0.0, "paper App. B", "theta_min", "lowest pitch attitude")
    pitch_max_deg: float = _p(40.0, "deg", 0.0, 90.0, "paper App. B", "theta_max", "highest pitch attitude")
    # --- power ------------------------------------------------------------
    p_oei_hp: float = _p(1250.0, "hp", 500.0, 2000.0, "paper App. B (normal rating of one engine)", "P_OEI",
                         "power available to both rotors after the failure")
    p_aeo_rating_hp: float = _p(3100.0, "hp", 1000.0, 4000.0, "TM X-62407: 2 x 1,550 shp takeoff rating",
                                "P_AEO,max", "all-engine rating a pre-failure trim may not exceed")
    power_decay_time_s: float = _p(0.2, "s", 0.01, 5.0, "paper App. B", "t_p", "time constant of the power decay")
    pilot_delay_s: float = _p(1.0, "s", 0.0, 5.0, "paper App. B", "t_d", "pilot reaction delay after the failure")
    governor_gain: float = _p(12.0, "1/s", 0.1, 100.0, "paper App. B", "K_Omega", "rotor speed governor gain")
    power_fraction_min: float = _p(0.0, "-", 0.0, 1.0, "estimate: the governor may cut fuel to flight idle, whose "
                                   "small power is neglected; 1 = the paper's engines, always exactly P_a "
                                   "(docs/model.md, the power in a rejection)", "k_P,min",
                                   "least share of the power available the engines deliver in a rejected takeoff")
    power_lever_rate_per_s: float = _p(0.5, "1/s", 0.05, 10.0, "estimate: full one-engine power to none in 2 s "
                                       "(docs/model.md, the power in a rejection)", "|dk_P/dt| max",
                                       "fastest change of the share of the power available the engines deliver")
    # --- the runway -------------------------------------------------------
    braking_g: float = _p(0.2, "g", 0.05, 1.0, "paper eq. (42): a dry runway", "a_b",
                          "deceleration of the braking run on the runway (rejected takeoff)")
    wind_kn: float = _p(0.0, "kn", -15.0, 30.0, "choice: still air; the range holds the charts' and the wind "
                        "study's winds (docs/model.md, wind)", "V_w",
                        "steady wind along the runway, positive = headwind, negative = tailwind")
    # --- air and aerodynamic surfaces -------------------------------------
    air_density: float = _p(0.0023769, "slug/ft^3", 0.0015, 0.0030, "sea-level standard", "rho", "air density")
    wing_area_ft2: float = _p(_constant("S_W"), "ft^2", 150.0, 200.0, "CR-166536 B-31 via " + _CSV, "S_w",
                              "wing reference area")
    wing_chord_ft: float = _p(_constant("c_W"), "ft", 4.0, 6.5, "CR-166536 B-31 via " + _CSV, "c_w", "wing chord")
    wing_incidence_deg: float = _p(0.0, "deg", -5.0, 5.0, "GTRS tables are fuselage-referenced (XV15_DATA.md)",
                                   "alpha_w0", "added to the wing flow angle before the table")
    flap_deg: float = _p(20.0, "deg", 20.0, 20.0, "paper (flap 20/12.5 tables)", "delta_f", "flap setting")
    tail_area_ft2: float = _p(_constant("S_H"), "ft^2", 30.0, 70.0, "CR-166536 B-56 via " + _CSV, "S_hs",
                              "horizontal stabilizer area")
    tail_incidence_deg: float = _p(_constant("i_H"), "deg", -5.0, 6.0, "CR-166536 B-56 via " + _CSV, "alpha_hs0",
                                   "tail incidence")
    tail_efficiency: float = _p(0.9, "-", 0.5, 1.0, "paper App. B", "eta_h", "tail dynamic-pressure ratio")
    tail_drag_factor: float = _p(1.0, "-", 0.0, 1.0, "choice (docs/model.md): 1 = GTRS Table 5-III tail drag, "
                                 "0 = the paper's A1-A3", "", "scale on the tail drag")
    pylon_drag_factor: float = _p(1.0, "-", 0.0, 2.0, "CR-166536 Table 4-XV via data/xv15/pylon_drag.csv "
                                  "(docs/model.md): 1 = the GTRS pylons' drag, 0 = the paper's A1-A3", "",
                                  "scale on the engine pylons' drag, in the slip stream at the conversion spindle")
    spinner_drag_factor: float = _p(1.0, "-", 0.0, 2.0, "CR-166536 B-33 via " + _CSV + " (docs/model.md): 1 = the "
                                    "GTRS hub spinners' drag, 0 = the paper's A1-A3", "",
                                    "scale on the hub spinners' drag, in the flow through the disc at the hub")
    downwash_factor: float = _p(1.0, "-", 0.0, 1.0, "choice (docs/model.md): 1 = GTRS Tables 4-V downwash, "
                                "0 = the paper's A1-A3", "", "scale on the wing downwash at the tail")
    wing_blend_factor: float = _p(1.0, "-", 0.0, 1.0, "choice (docs/model.md): 1 = airplane-table share linear "
                                  "in mast angle as the GTRS interpolates, 0 = helicopter table at every nacelle "
                                  "angle", "", "scale on the airplane-mode share of the wing tables")
    slipstream_area_efficiency: float = _p(0.9, "-", 0.0, 1.0, "paper App. B", "eta_ss",
                                           "S_ss,max = 2 eta_ss R c_w")
    slipstream_velocity_factor: float = _p(1.5, "-", 1.0, 2.0, "paper App. B", "eta_i",
                                           "slip-stream velocity over induced velocity")
    download_critical_speed: float = _p(40.0, "ft/s", 10.0, 100.0, "paper eq. A21", "u_cr",
                                        "speed above which the wing leaves the slip stream")
    download_shape_a: float = _p(1.386, "-", 0.5, 3.0, "paper eq. A21", "a", "slip-stream area shape")
    download_shape_b: float = _p(3.114, "-", 1.0, 5.0, "paper eq. A21", "b", "slip-stream area shape")
    # --- geometry: l behind, h above the c.g. (constants.csv) -------------
    pivot_aft_ft: float = _p(_constant("l_R"), "ft", -5.0, 5.0, "derived in " + _CSV, "l_R",
                             "nacelle pivot behind c.g.")
    pivot_above_ft: float = _p(_constant("h_R"), "ft", -5.0, 5.0, "derived in " + _CSV, "h_R",
                               "nacelle pivot above c.g.")
    mast_length_ft: float = _p(_constant("l_m"), "ft", 0.0, 8.0, "CR-166536 via " + _CSV, "d", "pivot to hub")
    wing_ac_aft_ft: float = _p(_constant("l_W"), "ft", -5.0, 5.0, "derived in " + _CSV, "l_W", "wing a.c. behind c.g.")
    wing_ac_above_ft: float = _p(_constant("h_W"), "ft", -5.0, 5.0, "derived in " + _CSV, "h_W",
                                 "wing a.c. above c.g.")
    fuselage_ac_aft_ft: float = _p(_constant("l_F"), "ft", -5.0, 5.0, "derived in " + _CSV, "l_F",
                                   "fuselage reference behind c.g.")
    fuselage_ac_above_ft: float = _p(_constant("h_F"), "ft", -5.0, 5.0, "derived in " + _CSV, "h_F",
                                     "fuselage reference above c.g.")
    tail_ac_aft_ft: float = _p(_constant("l_HS"), "ft", 15.0, 30.0, "derived in " + _CSV, "l_HS",
                               "tail a.c. behind c.g.")
    tail_ac_above_ft: float = _p(_constant("h_HS"), "ft", -5.0, 5.0, "derived in " + _CSV, "h_HS",
                                 "tail a.c. above c.g.")

    # --- derived quantities (not parameters) -------------------------------
    @property
    def mass_slug(self):
        return self.weight_lb / GRAVITY_FT_S2

    @property
    def disc_area_ft2(self):
        return math.pi * self.rotor_radius_ft ** 2

    @property
    def tip_speed_ft_s(self):
        return self.rotor_speed_rad_s * self.rotor_radius_ft

    @property
    def headwind_ft_s(self):
        """The wind along the runway in ft/s, positive against the takeoff (a CasADi expression on symbols)."""
        return self.wind_kn * KNOT_TO_FT_S

    # --- introspection, validation, I/O ------------------------------------
    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in fields(cls)]

    @classmethod
    def info(cls, name: str) -> dict[str, Any]:
        for f in fields(cls):
            if f.name == name:
                return dict(f.metadata)
        raise ParameterError(f"unknown parameter {name!r}; known: {', '.join(cls.names())}")

    def __iter__(self) -> Iterator[tuple[str, float]]:
        for f in fields(self):
            yield f.name, getattr(self, f.name)

    def validate(self) -> "Parameters":
        for f in fields(self):
            value = getattr(self, f.name)
            low, high = f.metadata["range"]
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise ParameterError(f"{f.name} = {value!r} is not a finite number (valid range {low:g} to {high:g} "
                                     f"{f.metadata['unit']})")
            if not low <= value <= high:
                raise ParameterError(f"{f.name} = {value:g} {f.metadata['unit']} is outside its valid range "
                                     f"{low:g} to {high:g}")
        if self.nacelle_min_deg > self.nacelle_max_deg:
            raise ParameterError(f"nacelle_min_deg = {self.nacelle_min_deg:g} exceeds nacelle_max_deg = "
                                 f"{self.nacelle_max_deg:g}")
        return self

    def with_values(self, **values: float) -> "Parameters":
        """A validated copy with some values replaced; unknown names are an error."""
        numbers = {}
        for name, value in values.items():
            low, high = self.info(name)["range"]
            try:
                numbers[name] = float(value)
            except (TypeError, ValueError):
                raise ParameterError(f"{name} = {value!r} is not a number (valid range {low:g} to {high:g})") from None
        return dataclasses.replace(self, **numbers).validate()

    def with_assignments(self, assignments: list[str]) -> "Parameters":
        """Apply ``NAME=VALUE`` strings (the CLI's ``--set``)."""
        values = {}
        for text in assignments:
            name, sep, value = text.partition("=")
            if not sep:
                raise ParameterError(f"--set {text!r} is not of the form NAME=VALUE")
            values[name.strip()] = value.strip()
        return self.with_values(**values)

    def as_vector(self) -> list[float]:
        return [float(getattr(self, name)) for name in self.names()]

    @classmethod
    def on_vector(cls, vector) -> "Parameters":
        """A Parameters whose fields are the entries of a CasADi vector laid out as ``as_vector`` (e.g. the
        parameter slice of an NLP's parameters)."""
        on = cls.__new__(cls)
        for index, name in enumerate(cls.names()):
            object.__setattr__(on, name, vector[index])
        return on

    @classmethod
    def symbolic(cls, casadi_type=None) -> tuple["Parameters", Any]:
        """A Parameters whose fields are CasADi symbols, and the stacked symbol vector."""
        import casadi as ca
        casadi_type = casadi_type or ca.SX
        vector = casadi_type.sym("parameters", len(fields(cls)))
        symbolic = cls.__new__(cls)
        for index, name in enumerate(cls.names()):
            object.__setattr__(symbolic, name, vector[index])
        return symbolic, vector

    def table(self) -> list[dict[str, Any]]:
        rows = []
        for f in fields(self):
            low, high = f.metadata["range"]
            rows.append({"name": f.name, "value": getattr(self, f.name), "unit": f.metadata["unit"],
                         "min": low, "max": high, "symbol": f.metadata["symbol"],
                         "description": f.metadata["description"], "source": f.metadata["source"]})
        return rows

    def to_yaml(self, path: str | Path | None = None) -> str:
        text = yaml.safe_dump({name: float(value) for name, value in self}, sort_keys=False)
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def preset(cls, name: str) -> "Parameters":
        """A named model: ``validated`` (the defaults, docs/model.md) or ``paper`` (the paper's equations,
        data/models/paper.yaml)."""
        if name not in MODEL_PRESETS:
            raise ParameterError(f"model {name!r} is not a preset; known: {', '.join(MODEL_PRESETS)}")
        if name == "validated":
            return cls()
        return cls.from_yaml((resources.files("tiltrotor_advisor") / "data" / "models" / f"{name}.yaml").read_text())

    @classmethod
    def from_yaml(cls, source: str | Path, base: "Parameters | None" = None) -> "Parameters":
        """Read a YAML mapping of names to values (a path, or YAML text); missing names keep ``base``'s values
        (the nominal ones without it)."""
        text = Path(source).read_text() if isinstance(source, Path) or (
            isinstance(source, str) and "\n" not in source and Path(source).exists()) else str(source)
        data = yaml.safe_load(text) or {}
        if not isinstance(data, dict):
            raise ParameterError(f"parameter file must hold a mapping of name: value, got {type(data).__name__}")
        return (base if base is not None else cls()).with_values(**data)
