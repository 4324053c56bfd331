"""The analysis of a recorded run (bag_analysis.py) as text: the summary `tiltrotor analyze` and `tiltrotor
demo` print."""

from __future__ import annotations

import math

from ..takeoff.rules import SCREEN_HEIGHT_FT
from .bag_analysis import TRACKED


def format_ft(value, signed=False) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:+,.1f} ft" if signed else f"{value:,.1f} ft"


def summary_text(result: dict) -> str:
    d, r = result["decision"], result["runway"]
    rec = result["recording"]
    lines = [f"{result['bag']}: {rec['states']} states ({rec['first_time_s']:.2f}-{rec['last_time_s']:.2f} s), "
             f"{rec['advisories']} advisories"]
    tdp = d["past_tdp"]
    lines.append("past TDP: " + (f"at {tdp['state_time_s']:.2f} s (TDP {format_ft(tdp['tdp_distance_ft'])}, "
                                 f"{format_ft(tdp['tdp_height_ft'])} high, {tdp['tdp_speed_kn']:.1f} kn)"
                                 if tdp else "never"))
    f = d["failure"]
    lines.append("engine failure: " + (f"{'+'.join(f['engines'])} at {f['time_s']:.2f} s, "
                                       f"{format_ft(f['distance_ft'])}, "
                                       f"{format_ft(f['height_ft'])} high, {f['airspeed_kn']:.1f} kn ({f['phase']})"
                                       if f else "none"))
    det = d["detected"]
    if det:
        lines.append(f"advisor: engine failed at {det['state_time_s']:.2f} s"
                     + (f" ({det['delay_after_failure_s'] * 1e3:.0f} ms of simulated time, "
                        f"{det['latency_after_failure_ms']:.1f} ms wall after the failure state)"
                        if det["delay_after_failure_s"] is not None else "")
                     + f", action {det['action']}")
    at = d.get("at_failure")
    if at and at.get("advised_action"):
        lines.append(f"advice at the failure: {at['advised_action']} ({at['reason']}: {at['reason_detail']}); "
                     f"CTO {format_ft(at['cto_runway_required_ft'])} ({at['cto_source']}), "
                     f"RTO {format_ft(at['rto_runway_required_ft'])} ({at['rto_source']}); performance "
                     f"{at['performance']}" + (", what-if on the estimated aircraft" if at["whatif_uses_estimate"]
                                               else "") + f"; runway used {format_ft(at['runway_used_ft'])}")
    a = d["active_reference"]
    if a:
        latency = f", re-plan latency {a['replan_latency_ms']:.1f} ms" if a["replan_latency_ms"] is not None else ""
        lines.append(f"active reference: {a['kind']} {a['source']} ({a['solver_status']}), {a['published']} "
                     f"published{latency}, start {a['start_time_s']:.2f} s")
    if r["kind"]:
        lines.append(f"runway ({r['kind']}): planned {format_ft(r['planned_ft'])}, "
                     f"precomputed {format_ft(r['precomputed_ft'])}"
                     f", advisory {format_ft(r['advisory_required_ft'])}; used {format_ft(r['used_ft'])} "
                     f"(used - planned {format_ft(r['used_minus_planned_ft'], True)}); available "
                     f"{format_ft(r['runway_available_ft'])}, margin {format_ft(r['margin_ft'], True)}")
    tr = result["tracking"]
    if tr and tr["samples"]:
        parts = [f"{name.rsplit('_', 1)[0]} max {tr[name]['max_abs']:.2f} rms {tr[name]['rms']:.2f} "
                 f"{name.rsplit('_', 1)[1]}" for name in TRACKED]
        lines.append(f"tracking ({tr['samples']} states, {tr['from_time_s']:.2f}-{tr['to_time_s']:.2f} s): "
                     + "; ".join(parts))
    for name, c in result["constraints"].items():
        if c["count"]:
            lines.append(f"VIOLATION {name}: {c['count']} of {c['samples']} samples outside {c['limit']} {c['unit']}, "
                         f"worst {c['worst']:.2f} at {c['time_s']:.2f} s")
    if not any(c["count"] for c in result["constraints"].values()):
        lines.append("constraints: no violation")
    climb = result["constraints"]["cto_climb_rate_at_35ft"]
    if climb["samples"]:
        lines.append(f"climb rate at {SCREEN_HEIGHT_FT:g} ft: {climb['worst']:,.0f} ft/min")
    lat = result["advisory_latency"]
    if lat:
        lines.append(f"advisory latency: p50 {lat['p50_ms']:.2f} ms, p99 {lat['p99_ms']:.2f} ms, max "
                     f"{lat['max_ms']:.2f} ms over {lat['advisories']} advisories"
                     + (f"; decision time p50 {lat['decision_time_p50_ms']:.2f} ms, p99 "
                        f"{lat['decision_time_p99_ms']:.2f} ms" if lat["decision_time_p50_ms"] is not None else ""))
    lines.append("status: " + ", ".join(f"{k} {v}" for k, v in result["advisory_status"].items() if v)
                 + "; plan: " + ", ".join(f"{k} {v}" for k, v in result["plan_status"].items() if v))
    auth = result.get("authentication")
    if auth is not None:
        lines.append(("authentication: every message authentic and in sequence; " if auth["all_authentic"] else
                      "authentication: NOT every message authentic and in sequence; ")
                     + ", ".join(f"{topic} {c['authentic']}/{c['messages']}"
                                 + (f" ({c['replayed_or_out_of_sequence']} replayed or out of sequence)"
                                    if c["replayed_or_out_of_sequence"] else "")
                                 for topic, c in sorted(auth["topics"].items())))
    lines += [f"note: {note}" for note in result["notes"]]
    return "\n".join(lines)
