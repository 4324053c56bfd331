"""What the advisor's session adds to its /diagnostics: processes down (ERROR), the plan's status, the
performance monitor and the wind estimate (WARN when off-plan or estimated), the worker processes."""

from __future__ import annotations

from ..advisory.wind import ESTIMATED
from . import conversion


def session_health(session, level: str, text: str, values: dict) -> tuple[str, str]:
    """The level and text after the session's own findings; ``values`` gets its key-values."""
    down = session.down() if session.plan is not None else []
    if down:  # a what-if or the re-plan process dead, hung or restarting: nothing hides it
        values["down"] = ", ".join(down)
        if level in ("ok", "warn", "stale"):
            level, text = "error", f"down: {', '.join(down)} (restarting; a failure now gets the fallback)"
    values["plan_status"], values["plan_detail"] = session.status()
    with session.lock:
        core = session.core
        if core is not None:
            estimate = core.performance()
            values.update(conversion.performance_values(estimate))
            wind = core.wind.assumption()
            values["wind"] = wind.describe()
            warnings = ((["performance below plan: " + estimate.describe()] if estimate.level == "below_plan" else [])
                        + ([wind.describe()] if wind.source == ESTIMATED else []))
            if warnings and level == "ok":
                level, text = "warn", "; ".join(warnings)
    values["whatif"] = session.whatif.describe()
    values["processes"] = session.processes()
    values["restarts"] = session.whatif.restarts + session.planner_restarts
    return level, text
