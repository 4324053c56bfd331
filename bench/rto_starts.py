"""Which local optimum the RTO finds, by start, for a set of model parameters (issue 17, docs/model.md).

Run: .venv/bin/python bench/rto_starts.py [--set NAME=VALUE ...]
e.g. --set blade_cd=0.015 blade_cd_stall_rise=0 (the paper's constant profile drag, the default before issue 17).

For 13,000, 14,000 and 15,000 lb, governor off and on, the RTO is solved three ways: from the (gentle-flare)
profile guess alone; by the case runner (both flares and a continuation from the nominal case, the shortest
wins, as `tiltrotor solve` and the studies do); and by a continuation in weight from the 15,000 lb answer in
250 lb steps.  A runway that differs by hundreds of feet between the starts is another local optimum (a
flare that bleeds the speed and lands slowly, or a dive that lands fast and brakes long); the touchdown
speed tells which.
"""

from __future__ import annotations

import argparse

from tiltrotor_advisor.model.parameters import Parameters
from tiltrotor_advisor.optimal.case import solve_case
from tiltrotor_advisor.takeoff.procedure import TakeoffProcedure

WEIGHTS_LB = (15000.0, 14000.0, 13000.0)
WEIGHT_STEP_LB = 250.0


def _cell(result) -> str:
    if result.status != "optimal":
        return result.status
    return f"{result.runway_ft:,.0f} ft ({result.terminal['touchdown_speed_ft_s']:.0f} ft/s)"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE")
    args = parser.parse_args()
    params = Parameters().with_assignments(args.set)
    print(f"parameters changed: {', '.join(args.set) or 'none'}")
    print("| governor | weight lb | profile guess | case runner | continuation in weight from 15,000 lb |")
    print("|---|---|---|---|---|")
    for governor in ("off", "on"):
        chain = None
        weight = WEIGHTS_LB[0]
        for target in WEIGHTS_LB:
            while chain is not None and weight > target:
                weight -= WEIGHT_STEP_LB
                step = solve_case("rto", TakeoffProcedure(), params.with_values(weight_lb=weight), governor=governor,
                                  warm=chain.warm)
                chain = step if step.status == "optimal" else chain
            at = params.with_values(weight_lb=target)
            profile = solve_case("rto", TakeoffProcedure(), at, governor=governor, starts="profile")
            runner = solve_case("rto", TakeoffProcedure(), at, governor=governor)
            if chain is None:
                chain = runner
            print(f"| {governor} | {target:,.0f} | {_cell(profile)} | {_cell(runner)} | {_cell(chain)} |", flush=True)


if __name__ == "__main__":
    main()
