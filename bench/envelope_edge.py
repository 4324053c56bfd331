"""Issue 24: the envelope sweep's two CTOs at the edge, approached by a continuation in weight.

Run: .venv/bin/python bench/envelope_edge.py   (about 1 min; the table of docs/results.md, "the two at the edge")

From the nearest verified lighter neighbour the weight rises by 25 lb a step, each solve warm-started from the
one before (as the sweeps do), until a step does not converge: the CTO's runway and final time on the way, then
the case itself solved cold with IPOPT's default options and with IPOPT expecting an infeasible problem
(optimizer.EXPECT_INFEASIBLE_OPTIONS, case.py's last try), and the last feasible weight both ways.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

# (governor, lift-off speed kn, failure height ft, wind kn, verified neighbour lb, the case lb)
EDGE_CASES = (("on", 40.0, 0.0, -10.0, 14500.0, 15000.0), ("off", 30.0, 10.0, 20.0, 15000.0, 15500.0))
STEP_LB = 25.0


def approach(governor, liftoff_speed_kn, failure_height_ft, wind_kn, neighbour_lb, case_lb) -> dict:
    from tiltrotor_advisor.model.parameters import Parameters
    from tiltrotor_advisor.optimal.case import solve_case
    from tiltrotor_advisor.optimal.optimizer import optimizer
    from tiltrotor_advisor.takeoff.pilot_delay import initial_condition
    from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

    procedure = TakeoffProcedure(liftoff_speed_kn=liftoff_speed_kn, failure_height_ft=failure_height_ft)
    at = lambda weight: Parameters().with_values(weight_lb=weight, wind_kn=wind_kn)  # noqa: E731
    result = solve_case("cto", procedure, at(neighbour_lb), governor=governor)
    steps = [(neighbour_lb, result.status, result.runway_ft, result.final_time_s)]
    for weight in np.arange(neighbour_lb + STEP_LB, case_lb + STEP_LB / 2, STEP_LB):
        result = solve_case("cto", procedure, at(weight), governor=governor, warm=result.warm)
        steps.append((float(weight), result.status, result.runway_ft, result.final_time_s))
        if result.status != "optimal":
            break
    opt = optimizer("cto", "radau", 20)
    params = at(case_lb)
    cold = {expecting: opt.solve(initial_condition(procedure, params), params, governor, check=False,
                                 expect_infeasible=expecting)[0] for expecting in (False, True)}
    return {"case": (case_lb, governor, liftoff_speed_kn, failure_height_ft, wind_kn), "steps": steps,
            "at_the_case": {("expecting infeasibility" if k else "default"): (s.status, s.iterations)
                            for k, s in cold.items()}}


def main() -> list:
    rows = [approach(*case) for case in EDGE_CASES]
    for row in rows:
        weight, governor, speed, height, wind = row["case"]
        print(f"CTO {weight:.0f} lb, governor {governor}, {speed:.0f} kn, failure at {height:.0f} ft, "
              f"wind {wind:+.0f} kn:")
        for step_lb, status, runway, final_time in row["steps"]:
            figures = f"{runway:,.0f} ft, t_f {final_time:.1f} s" if status == "optimal" else ""
            print(f"  {step_lb:8,.0f} lb  {status:10s} {figures}")
        for options, (status, iterations) in row["at_the_case"].items():
            print(f"  at {weight:,.0f} lb, cold, IPOPT {options}: {status} after {iterations} iterations")
    return rows


if __name__ == "__main__":
    main()
