"""Wall time of a direct-planner episode in an empty world: (180, 180) -> (1800, 1800).

About 2290 m and 6550 steps of 0.1 s. Target (issue 2): <= 2 s of wall time. Prints the
median of 5 runs (build + simulate + metrics) and the per-step cost.

With ``--vs-pgoa`` it also runs PGOA on the paper's simple scenario, in turn with the direct
episode, and prints PGOA's cost per step against this floor's. Target (issue 16): the PGOA
paper simple episode costs at most 2x the direct-planner episode for the same number of
steps. The ratio is taken run by run (each PGOA run against the direct run just before it),
so that a change of machine load moves both.

Run: python benchmarks/bench_episode.py [--runs N] [--vs-pgoa]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.experiments.scenario import Scenario, StartConfig, Waypoint, load_scenario
from pgoa_drake.experiments.simulation import run_episode

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _timed(scenario) -> tuple[float, object]:
    start = time.perf_counter()
    ep = run_episode(scenario)
    return time.perf_counter() - start, ep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="runs of each episode (default 5)")
    ap.add_argument("--vs-pgoa", action="store_true", help="also PGOA on the paper simple scenario, in turn")
    args = ap.parse_args()
    if args.runs < 1:
        ap.error("--runs must be at least 1")
    empty = Scenario(name="empty", start=StartConfig(position=[180.0, 180.0], psi_deg=90.0),
                     mission=[Waypoint(position=[1800.0, 1800.0], radius=10.0)],
                     planner=DirectPlannerConfig())
    simple = load_scenario(os.path.join(ROOT, "scenarios", "paper_simple_convex.yaml")) if args.vs_pgoa else None
    walls, per_step, ratios = [], [], []
    for _ in range(args.runs):
        wall, ep = _timed(empty)
        walls.append(wall)
        if simple is not None:
            pgoa_wall, pgoa_ep = _timed(simple)
            pgoa_step = pgoa_wall / len(pgoa_ep.log["t"])
            per_step.append(pgoa_step)
            ratios.append(pgoa_step / (wall / len(ep.log["t"])))
    steps = len(ep.log["t"])
    wall = statistics.median(walls)
    print(f"outcome {ep.outcome}, path {ep.metrics['path_length_m']:.0f} m, {steps} steps, "
          f"simulated {ep.metrics['time_s']:.1f} s")
    print(f"wall time median {wall:.3f} s over {args.runs} runs (min {min(walls):.3f}, max {max(walls):.3f}); "
          f"{1e6 * wall / steps:.0f} us per step; {ep.metrics['time_s'] / wall:.0f}x real time")
    print(f"target <= 2 s: {'ok' if wall <= 2.0 else 'OVER'}")
    if simple is not None:
        ratio = statistics.median(ratios)
        print(f"PGOA paper simple: {pgoa_ep.outcome}, {len(pgoa_ep.log['t'])} steps, "
              f"{1e6 * statistics.median(per_step):.0f} us per step (median of {args.runs})")
        print(f"PGOA per step / direct per step: median {ratio:.3f} (runs: {', '.join(f'{r:.3f}' for r in ratios)})")
        print(f"target <= 2x: {'ok' if ratio <= 2.0 else 'OVER'}")


if __name__ == "__main__":
    main()
