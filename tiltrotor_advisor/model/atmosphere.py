"""The ICAO standard atmosphere below the tropopause, and what an ambient condition does to the model.

Density from pressure altitude and outside air temperature:
  p = p0 (1 - L h / T0)^(g / (R L)),  rho = p / (R T),  sigma = rho / rho0.
Power available: each engine's rating scales with the density ratio,
P = P_sea-level-standard * sigma (a first-order turboshaft lapse, which
lowers the power on hot days and at altitude alike); both the all-engine
rating and P_OEI scale so.  The rotor's tip speed is unchanged.
"""

from __future__ import annotations

from .parameters import ParameterError, Parameters

T0_K = 288.15
P0_PA = 101325.0
LAPSE_K_PER_M = 0.0065
R_AIR = 287.053
G0 = 9.80665
FT = 0.3048
RHO0_SLUG_FT3 = 0.0023769
ALTITUDE_RANGE_FT = (-1000.0, 15000.0)
TEMPERATURE_RANGE_C = (-40.0, 50.0)


def isa_temperature_c(pressure_altitude_ft: float) -> float:
    return T0_K - LAPSE_K_PER_M * pressure_altitude_ft * FT - 273.15


def density_ratio(pressure_altitude_ft: float, temperature_c: float | None = None) -> float:
    """sigma at a pressure altitude and outside air temperature (default: the standard day's)."""
    low, high = ALTITUDE_RANGE_FT
    if not low <= pressure_altitude_ft <= high:
        raise ParameterError(f"pressure altitude {pressure_altitude_ft:g} ft is outside the valid range "
                             f"{low:g} to {high:g} ft")
    temperature_c = isa_temperature_c(pressure_altitude_ft) if temperature_c is None else temperature_c
    low, high = TEMPERATURE_RANGE_C
    if not low <= temperature_c <= high:
        raise ParameterError(f"temperature {temperature_c:g} C is outside the valid range {low:g} to {high:g} C")
    h = pressure_altitude_ft * FT
    pressure = P0_PA * (1.0 - LAPSE_K_PER_M * h / T0_K) ** (G0 / (R_AIR * LAPSE_K_PER_M))
    rho = pressure / (R_AIR * (temperature_c + 273.15))
    return rho / (P0_PA / (R_AIR * T0_K))


def at_ambient(params: Parameters, pressure_altitude_ft: float, temperature_c: float | None = None) -> Parameters:
    """The parameters with the ambient density and the lapsed engine ratings (sea-level values in ``params``)."""
    sigma = density_ratio(pressure_altitude_ft, temperature_c)
    return params.with_values(air_density=RHO0_SLUG_FT3 * sigma, p_oei_hp=params.p_oei_hp * sigma,
                              p_aeo_rating_hp=params.p_aeo_rating_hp * sigma)
