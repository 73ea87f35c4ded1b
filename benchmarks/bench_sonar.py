"""Time one 80-beam ping against fields of 15 and 1000 random convex obstacles.

Targets (issue 2): <= 0.2 ms with 15 obstacles, <= 0.5 ms with 1000. Prints the median
and p99 over poses spread through the field. Run: python benchmarks/bench_sonar.py
"""

from __future__ import annotations

import time

import numpy as np
from shapely.geometry import Polygon

from pgoa_drake.sensing import sonar

from pgoa_drake.world import generation as world_gen
from pgoa_drake.config import SonarConfig
from pgoa_drake.world.obstacles import World


def field(count: int, seed: int = 0) -> World:
    """`count` non-overlapping convex obstacles of radius 15-40 m in the 2000 m world."""
    rng = np.random.default_rng(seed)
    size = (15.0, 40.0) if count > 100 else (60.0, 120.0)
    verts = world_gen.random_convex_field(rng, count, size, (100, 100), (1900, 1900),
                                          (0, 0, 2000, 2000), blocking=min(3, count), min_gap=5.0,
                                          keep_clear=20.0, spread=1400.0, max_attempts=200000)
    return World([Polygon(v) for v in verts])


def time_scans(world: World, n_poses: int = 2000, seed: int = 1) -> np.ndarray:
    cfg = SonarConfig()
    offsets = sonar.beam_offsets(cfg)
    noise = sonar.NoiseTable(seed, cfg.n_beams)
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(100, 1900, n_poses), rng.uniform(100, 1900, n_poses),
                             rng.uniform(-np.pi, np.pi, n_poses)])
    times = np.empty(n_poses)
    hit = np.zeros(n_poses, bool)
    for i, pose in enumerate(poses):
        start = time.perf_counter()
        r = sonar.scan(world, pose, cfg, offsets, noise.row(i))
        times[i] = time.perf_counter() - start
        hit[i] = (r > 0).any()
    return times * 1e3, hit


def main() -> None:
    print(f"{'obstacles':>9} {'edges':>6} {'median ms':>10} {'p99 ms':>8} "
          f"{'median ms (pings with a return)':>32} {'share':>6}")
    for count, target in ((15, 0.2), (1000, 0.5)):
        world = field(count)
        ms, hit = time_scans(world)
        worst = max(np.median(ms), np.median(ms[hit]) if hit.any() else 0.0)
        verdict = "ok" if worst <= target else "OVER"
        print(f"{count:9d} {len(world.edge_start):6d} {np.median(ms):10.4f} {np.percentile(ms, 99):8.4f} "
              f"{np.median(ms[hit]) if hit.any() else float('nan'):32.4f} {hit.mean():6.0%}"
              f"   target <= {target} ms: {verdict}")


if __name__ == "__main__":
    main()
