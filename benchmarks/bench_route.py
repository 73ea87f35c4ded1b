"""The route-over-memory step of PGOA's route strategy, timed inside real episodes.

Per replan of the route strategy the step is: the scan's returns stamped into the
occupancy grid (RouteMap.updated), and, with the way blocked, the A* route from the AUV to
the target and its farthest visible point (PgoaPlanner._route_point). Both are timed in
place (the methods are wrapped for this script only) over whole episodes on 2000 m x
2000 m worlds: the paper vortex and generated cluttered, spiral and U maps.

Target (issue 11): <= 2 ms p99. Run one at a time on a quiet machine:
python benchmarks/bench_route.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pgoa_drake.planners.pgoa.planner import PgoaPlanner
from pgoa_drake.planners.route_over_memory import RouteMap
from pgoa_drake.experiments.scenario import load_scenario, with_overrides
from pgoa_drake.experiments.families import generate
from pgoa_drake.experiments.simulation import run_episode

CASES = (("paper_vortex", None), ("cluttered", 1), ("spiral", 1), ("u_trap", 3))


def timed(records: list, fn):
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            records.append(1e3 * (time.perf_counter() - start))
    return wrapper


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.parse_args()
    updates, routes = [], []
    RouteMap.updated = timed(updates, RouteMap.updated)
    PgoaPlanner._route_point = timed(routes, PgoaPlanner._route_point)
    print(f"{'map':14s} {'cells':>9s} {'replans':>7s} {'routes':>6s} {'update p50/p99 ms':>18s} "
          f"{'route p50/p99 ms':>17s} {'step p99 ms':>11s} {'outcome':8s}")
    for name, seed in CASES:
        if seed is None:
            s = load_scenario(f"scenarios/{name}.yaml", planner="pgoa_route")
        else:
            s = with_overrides(generate(name, seed), planner="pgoa_route")
        updates.clear()
        routes.clear()
        ep = run_episode(s)
        u, r = np.asarray(updates), np.asarray(routes)
        # A replan's step: its update, plus a route when the way was blocked (bound above by
        # the sum of the two p99s).
        step99 = np.percentile(u, 99) + (np.percentile(r, 99) if len(r) else 0.0)
        label = name if seed is None else f"{name} {seed}"
        cells = RouteMap.empty(s.world.bounds, s.planner.route_cell, s.auv.safety_distance).shape
        print(f"{label:14s} {cells[0]:>4d}x{cells[1]:<4d} {len(u):7d} {len(r):6d} "
              f"{np.percentile(u, 50):8.3f} / {np.percentile(u, 99):6.3f} "
              f"{np.percentile(r, 50) if len(r) else 0:7.3f} / {np.percentile(r, 99) if len(r) else 0:6.3f} "
              f"{step99:11.3f} {ep.outcome:8s}")


if __name__ == "__main__":
    main()
