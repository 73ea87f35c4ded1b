"""Wall time of a direct-planner episode in an empty world: (180, 180) -> (1800, 1800).

About 2290 m and 6550 steps of 0.1 s. Target (issue 2): <= 2 s of wall time. Prints the
median of 5 runs (build + simulate + metrics) and the per-step cost.
Run: python benchmarks/bench_episode.py
"""

from __future__ import annotations

import statistics
import time

from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.experiments.scenario import Scenario, StartConfig, Waypoint
from pgoa_drake.experiments.simulation import run_episode


def main(runs: int = 5) -> None:
    scenario = Scenario(name="empty", start=StartConfig(position=[180.0, 180.0], psi_deg=90.0),
                        mission=[Waypoint(position=[1800.0, 1800.0], radius=10.0)],
                        planner=DirectPlannerConfig())
    walls = []
    for _ in range(runs):
        start = time.perf_counter()
        ep = run_episode(scenario)
        walls.append(time.perf_counter() - start)
    steps = len(ep.log["t"])
    wall = statistics.median(walls)
    print(f"outcome {ep.outcome}, path {ep.metrics['path_length_m']:.0f} m, {steps} steps, "
          f"simulated {ep.metrics['time_s']:.1f} s")
    print(f"wall time median {wall:.3f} s over {runs} runs (min {min(walls):.3f}, max {max(walls):.3f}); "
          f"{1e6 * wall / steps:.0f} us per step; {ep.metrics['time_s'] / wall:.0f}x real time")
    print(f"target <= 2 s: {'ok' if wall <= 2.0 else 'OVER'}")


if __name__ == "__main__":
    main()
