"""Flight-manual charts: field length and TDP against weight and ambient, and the maximum weight for a runway.

Every number is solved: a point of the chart is a full takeoff-decision
analysis (optimal/decision.py) at that weight and ambient (model/atmosphere.py); the
maximum gross weight for a runway available is the root of
field_length_required(W) = runway (Brent's method, 25 lb), bracketed by the
chart's own weights and the 10,000-16,000 lb limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from ..model.atmosphere import at_ambient, isa_temperature_c
from ..model.parameters import Parameters

WEIGHT_LIMITS_LB = (10000.0, 16000.0)
WEIGHT_TOLERANCE_LB = 25.0
DEFAULT_WEIGHTS_LB = (13000.0, 14000.0, 15000.0)
DEFAULT_AMBIENTS = ((0.0, None), (4000.0, None), (0.0, 35.0))  # (pressure altitude ft, OAT C; None = ISA)
DEFAULT_RUNWAYS_FT = (750.0, 850.0, 950.0)


def _ambient_label(altitude_ft: float, temperature_c: float | None) -> str:
    t = isa_temperature_c(altitude_ft) if temperature_c is None else temperature_c
    return f"{altitude_ft:,.0f} ft, {t:.0f} C" + (" (ISA)" if temperature_c is None else "")


def field_length(weight_lb: float, altitude_ft: float = 0.0, temperature_c: float | None = None,
                 base: Parameters = Parameters(), analysis=None) -> dict:
    """The decision at one weight and ambient (without the per-point curve); ``analysis`` a DecisionAnalysis
    whose chains start from its previous analysis (default: one of its own)."""
    from ..optimal.decision import DecisionAnalysis
    from ..model.trim import TrimError
    params = at_ambient(base.with_values(weight_lb=weight_lb), altitude_ft, temperature_c)
    try:
        if analysis is None:
            with DecisionAnalysis() as analysis:
                result = analysis.decision(params)
        else:
            result = analysis.decision(params)
    except TrimError as error:
        return {"weight_lb": weight_lb, "field_length_required_ft": None, "status": "procedure not possible",
                "reason": str(error)}
    return {"weight_lb": weight_lb, "status": "solved" if result["field_length_required_ft"] else "no decision",
            **{k: result[k] for k in ("field_length_required_ft", "balanced_field_length_ft", "tdp", "solves")}}


@dataclass(frozen=True)
class ChartPoint:
    weight_lb: float
    altitude_ft: float
    temperature_c: float | None

    @property
    def key(self) -> str:
        t = "isa" if self.temperature_c is None else f"{self.temperature_c:g}C"
        return f"point_{self.weight_lb:.0f}lb_{self.altitude_ft:.0f}ft_{t}"


@dataclass(frozen=True)
class MaxWeightQuery:
    runway_ft: float
    altitude_ft: float
    temperature_c: float | None
    bracket: tuple  # ((W, FLR), ...) already known for this ambient

    @property
    def key(self) -> str:
        t = "isa" if self.temperature_c is None else f"{self.temperature_c:g}C"
        return f"max_weight_{self.runway_ft:.0f}ft_{self.altitude_ft:.0f}ft_{t}"


def chart_point(point: ChartPoint, analysis=None) -> dict:
    return {"key": point.key, "altitude_ft": point.altitude_ft, "temperature_c": point.temperature_c,
            "ambient": _ambient_label(point.altitude_ft, point.temperature_c),
            **field_length(point.weight_lb, point.altitude_ft, point.temperature_c, analysis=analysis)}


def maximum_weight(query: MaxWeightQuery, analysis=None, evaluate=None) -> dict:
    """Largest weight whose field length required fits the runway (``evaluate(W) -> FLR or None``; default:
    field_length with ``analysis``)."""
    evaluate = evaluate or (lambda w: field_length(w, query.altitude_ft, query.temperature_c, analysis=analysis)
                            ["field_length_required_ft"])
    known = dict(query.bracket)

    def excess(weight: float) -> float:
        if weight not in known:
            known[weight] = evaluate(weight)
        value = known[weight]
        return math.inf if value is None else value - query.runway_ft

    record = {"key": query.key, "runway_ft": query.runway_ft, "altitude_ft": query.altitude_ft,
              "temperature_c": query.temperature_c, "ambient": _ambient_label(query.altitude_ft, query.temperature_c)}
    low, high = WEIGHT_LIMITS_LB
    candidates = sorted(set(list(known) + [low, high]))
    fits = [w for w in candidates if w in known and excess(w) <= 0]
    if not fits and excess(low) > 0:
        return {**record, "maximum_weight_lb": None, "status": f"no weight from {low:,.0f} lb fits"}
    lower = max(w for w in candidates if w in known and excess(w) <= 0)
    above = [w for w in candidates if w > lower]
    upper = next((w for w in above if excess(w) > 0), None)
    if upper is None:
        return {**record, "maximum_weight_lb": high, "status": f"the {high:,.0f} lb limit fits"}
    # where no decision is possible (infinite excess) counts as too heavy
    weight = brentq(lambda w: min(excess(w), 1e6), lower, upper, xtol=WEIGHT_TOLERANCE_LB)
    return {**record, "maximum_weight_lb": float(weight), "status": "solved",
            "evaluations": {f"{w:.0f}": v for w, v in sorted(known.items())}}


def charts_markdown(points: list[dict], limits: list[dict], command: str) -> str:
    lines = ["# Flight-manual charts", "", f"Command: `{command}`. Power available scales with the density ratio "
             "(model/atmosphere.py); every value is solved (optimal/decision.py).", "",
             "## Field length required and TDP", "",
             "| ambient | weight lb | field length required ft | balanced field length ft | TDP | status |",
             "|---|---|---|---|---|---|"]
    for p in points:
        tdp = p.get("tdp")
        where = (f"{tdp['distance_ft']:,.0f} ft, {tdp['speed_kn']:.0f} kn, {tdp['height_ft']:.0f} ft high"
                 if tdp else "-")
        flr = f"{p['field_length_required_ft']:,.0f}" if p.get("field_length_required_ft") else "-"
        bfl = f"{p['balanced_field_length_ft']:,.0f}" if p.get("balanced_field_length_ft") else "-"
        lines.append(f"| {p['ambient']} | {p['weight_lb']:,.0f} | {flr} | {bfl} | {where} | {p['status']} |")
    lines += ["", "## Maximum gross weight for a runway available", "",
              "| ambient | runway available ft | maximum weight lb | status |", "|---|---|---|---|"]
    for m in limits:
        weight = f"{m['maximum_weight_lb']:,.0f}" if m.get("maximum_weight_lb") else "-"
        lines.append(f"| {m['ambient']} | {m['runway_ft']:,.0f} | {weight} | {m['status']} |")
    return "\n".join(lines + [""])
