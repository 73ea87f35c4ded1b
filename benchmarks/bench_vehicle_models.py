"""Episode wall time on each vehicle model, in still water and in a current field.

Issue 13's target: the 3-DOF (REMUS-class) plant with a current field costs at most 1.5x the
kinematic episode. Two episodes are timed per model: the direct planner in an empty world
(180, 180) -> (1800, 1800), where the plant is the largest share of the cost, and PGOA on
the paper's simple scenario. The current is a random field of peak 0.5 m/s (uniform, eddies
and a tide: world.currents.random_field, seed 1). The configurations are timed in turn,
round after round, so that a load on the machine falls on all of them alike; the median of
the rounds is printed, with its ratio to the kinematic episode in still water.
Run: python benchmarks/bench_vehicle_models.py [rounds]
"""

from __future__ import annotations

import dataclasses as dc
import statistics
import sys
import time

import numpy as np

from pgoa_drake.config import KinematicModel, NomotoModel, RemusModel
from pgoa_drake.experiments.scenario import Scenario, StartConfig, Waypoint, load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.world import currents

MODELS = {"kinematic": KinematicModel, "nomoto": NomotoModel, "remus": RemusModel}


def _variants(base: Scenario) -> dict[str, Scenario]:
    field = currents.random_field(np.random.default_rng(1), base.world.bounds, 0.5)
    out = {}
    for name, model in MODELS.items():
        auv = dc.replace(base.auv, model=model())
        out[name] = dc.replace(base, auv=auv)
        out[f"{name} + current"] = dc.replace(base, auv=auv, current=field)
    return out


def main(rounds: int = 3) -> None:
    empty = Scenario(name="empty", start=StartConfig(position=[180.0, 180.0], psi_deg=90.0),
                     mission=[Waypoint(position=[1800.0, 1800.0], radius=10.0)], planner=DirectPlannerConfig())
    for label, base in (("direct, empty world", empty),
                        ("pgoa, paper_simple_convex", load_scenario("scenarios/paper_simple_convex.yaml"))):
        variants = _variants(base)
        walls = {name: [] for name in variants}
        episodes = {}
        for _ in range(rounds):
            for name, scenario in variants.items():
                start = time.perf_counter()
                episodes[name] = run_episode(scenario)
                walls[name].append(time.perf_counter() - start)
        reference = statistics.median(walls["kinematic"])
        print(f"{label} ({rounds} rounds, medians):")
        for name, times in walls.items():
            ep = episodes[name]
            wall = statistics.median(times)
            print(f"  {name:20s} {ep.outcome:8s} {len(ep.log['t']):6d} steps  {wall:6.2f} s  "
                  f"{1e6 * wall / len(ep.log['t']):5.0f} us/step  {wall / reference:4.2f}x kinematic")
        ratio = statistics.median(walls["remus + current"]) / reference
        print(f"  target: remus + current <= 1.5x kinematic: {ratio:.2f}x {'ok' if ratio <= 1.5 else 'OVER'}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
