"""Every planner head-on at cruise speed, a wall or a 100 m block first seen 40 m ahead.

Prints each planner's closest pass and when it first commanded a turn (simulated time,
so the figures do not depend on the machine), and PGOA without the confirmation of
returns over pings and without its emergency reaction. 15 m is the most a full turn at R_turn =
25 m allows; issue 12 asks PGOA for >= 12 m. Run: python benchmarks/bench_head_on.py
"""

from __future__ import annotations

import argparse
import dataclasses as dc

import numpy as np

from pgoa_drake.planners import default_planner_config
from pgoa_drake.planners.pgoa.planner import PgoaPlannerConfig
from pgoa_drake.experiments.families import HEAD_ON, head_on
from pgoa_drake.experiments.simulation import run_episode


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planners", default="pgoa,apf,pso,dwa")
    args = ap.parse_args()
    configs = {name: default_planner_config(name) for name in args.planners.split(",")}
    configs = {name: (config, None) for name, config in configs.items()}
    configs["pgoa (no confirmation over pings)"] = (PgoaPlannerConfig(), 1)
    configs["pgoa (paper: no emergency reaction)"] = (PgoaPlannerConfig(emergency_reaction=False), None)
    print(f"{'planner':38s} {'obstacle':8s} {'closest m':>9s} {'first turn s':>12s}")
    for name, (config, confirm_pings) in configs.items():
        for obstacle in HEAD_ON:
            scenario = dc.replace(head_on(obstacle), planner=config)
            if confirm_pings is not None:
                scenario = dc.replace(scenario, perception=dc.replace(scenario.perception,
                                                                      confirm_pings=confirm_pings))
            ep = run_episode(scenario)
            turning = np.flatnonzero(np.abs(ep.log["heading_rate_cmd"][:, 0]) > 0.02)
            first = f"{ep.log['t'][turning[0]]:.1f}" if len(turning) else "never"
            print(f"{name:38s} {obstacle:8s} {ep.metrics['min_clearance_m']:9.1f} {first:>12s}")


if __name__ == "__main__":
    main()
