"""The advisor's core per state, in-process: TakeoffAdvisor.on_state (advice, the plan indexed by the state,
the performance monitor, the wind estimate) over the first 600 states of the nominal takeoff.

Run: .venv/bin/python bench/advisor_core_speed.py   (part of `make bench`)
No target of its own: it is most of the state callback that bench/ros_latency.py times over DDS.  Best of
three passes, each with a fresh core (the monitor's windows start empty).
"""

from __future__ import annotations

import json
import sys
import time

STATES, PASSES = 600, 3


def main() -> dict:
    from tiltrotor_advisor.advisory.plan import compute_plan
    from tiltrotor_advisor.advisory.takeoff_advisor import TakeoffAdvisor
    from tiltrotor_advisor.advisory.whatif import FlightState
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.model.units import KNOT_TO_FT_S
    from tiltrotor_advisor.simulation.takeoff_simulation import TakeoffSimulation
    from tiltrotor_advisor.takeoff.rules import ON_THE_GROUND
    plan = compute_plan(Parameters()).without_warm_starts()
    simulation = TakeoffSimulation(Parameters())
    simulated = [simulation.step(0.02) for _ in range(STATES)]
    flights = [FlightState(s.time_s, tuple(s.state), tuple(s.control), s.power_required_hp, s.phase in ON_THE_GROUND,
                           measured_airspeed_ft_s=s.airspeed_kn * KNOT_TO_FT_S) for s in simulated]
    per_state_ms = []
    for _ in range(PASSES):
        core = TakeoffAdvisor(plan, 1000.0)
        started = time.perf_counter()
        for flight in flights:
            core.on_state(flight, False)
        per_state_ms.append((time.perf_counter() - started) / len(flights) * 1e3)
    figures = {"states": STATES, "passes_ms_per_state": per_state_ms, "best_ms_per_state": min(per_state_ms),
               "estimate": core.performance().describe()}
    print(f"advisor core (TakeoffAdvisor.on_state) over {STATES} nominal states: best {min(per_state_ms):.3f} ms a "
          f"state (passes {', '.join(f'{t:.3f}' for t in per_state_ms)} ms); {figures['estimate']}")
    return figures


if __name__ == "__main__":
    print(json.dumps(main(), indent=2), file=sys.stderr)
