"""The takeoff decision rule: from the CTO and RTO runway against the failure point to the TDP.

Reject a failure at or before the TDP, continue after it.  For a TDP at point k the field length
required is the longest of every RTO up to k and every CTO after it, over failures up to the screen
height (rules.SCREEN_HEIGHT_FT); the TDP minimises it.  The balanced field length is where the CTO and RTO
curves cross.  A point where a CTO or RTO is not possible counts as needing an infinite runway.
"""

from __future__ import annotations

import math

import numpy as np

from ..takeoff.rules import CTO, RTO, SCREEN_HEIGHT_FT, TDP_TIE_FT


def _needed(entry: dict, problem: str) -> float:
    value = entry[f"{problem}_runway_ft"]
    return value if entry[f"{problem}_status"] == "optimal" and value is not None else math.inf


def decide(curve: list[dict], runway_available_ft: float | None = None) -> dict:
    """TDP, field length required, balanced field length and, for a runway available, the verdict.

    Failures up to the 35 ft screen height count, the one at 35 ft included (the CTO runway grows
    towards it, so leaving it out would make the answer depend on the spacing of the points); above
    it the takeoff is complete (those points stay in the curve for information).
    """
    curve = [e for e in curve if e["height_ft"] <= SCREEN_HEIGHT_FT]
    n = len(curve)
    rto = np.array([_needed(e, RTO) for e in curve], dtype=float)
    cto = np.array([_needed(e, CTO) for e in curve], dtype=float)
    # a TDP at point k: reject the failures at points 0..k, continue after them (k = -1: continue after any
    # failure, k = n - 1: reject any); the field length it needs is the longest of those runways
    required = [float(max(np.max(rto[:k + 1], initial=-math.inf), np.max(cto[k + 1:], initial=-math.inf)))
                for k in range(-1, n)]
    best = min(required)
    tdp = None
    if math.isfinite(best):
        # every TDP within TDP_TIE_FT of the least field length does as well: take the most balanced of them
        window = [k for k, r in zip(range(-1, n), required) if r <= best + TDP_TIE_FT and k >= 0]
        if window:
            # balance: the first continued CTO against the last rejected RTO (rejecting all: the last point's)
            best_k = min(window, key=lambda k: abs(cto[min(k + 1, n - 1)] - rto[k]))
            point = curve[best_k]
            tdp = {"distance_ft": point["failure_distance_ft"], "height_ft": point["height_ft"],
                   "speed_kn": point["speed_kn"], "phase": point["phase"],
                   "rule": "reject a failure at or before this point, continue after it",
                   "window": {"from_distance_ft": curve[window[0]]["failure_distance_ft"],
                              "to_distance_ft": curve[window[-1]]["failure_distance_ft"]}}
        else:
            point = curve[0]
            tdp = {"distance_ft": point["failure_distance_ft"], "height_ft": point["height_ft"],
                   "speed_kn": point["speed_kn"], "phase": point["phase"],
                   "rule": "continue after a failure anywhere from the first point on"}
    balanced = None
    with np.errstate(invalid="ignore"):  # inf - inf: neither possible there
        difference = cto - rto
    for j in range(n - 1):
        a, b = difference[j], difference[j + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b <= 0 and a != b:
            s = a / (a - b)
            balanced = float(cto[j] + s * (cto[j + 1] - cto[j]))
            break
    result = {"tdp": tdp, "field_length_required_ft": float(best) if math.isfinite(best) else None,
              "balanced_field_length_ft": balanced, "runway_available_ft": runway_available_ft,
              "allowed": None, "margin_ft": None}
    if runway_available_ft is not None and result["field_length_required_ft"] is not None:
        result["margin_ft"] = float(runway_available_ft - result["field_length_required_ft"])
        result["allowed"] = bool(result["margin_ft"] >= 0.0)
    elif runway_available_ft is not None:
        result["allowed"] = False
    return result
