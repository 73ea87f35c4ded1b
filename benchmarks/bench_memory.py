"""A process's resident memory over many episodes run one after another, never recycled.

Runs PGOA on the bench's simple, dense and vortex maps in turn (seeds 1, 2, ...) in this one
process, as a bench worker would without recycling, and prints the growth of the resident
set since the warm-up episodes, and how many of the episodes' Python systems are still
alive (pydrake would keep them all without ``pgoa_drake.systems.lifetime``). Target
(issue 16): <= 50 MB over 300 episodes.

Run: python benchmarks/bench_memory.py [--episodes 300] [--duration S] [--warmup 6]
(--duration cuts every episode at S simulated seconds, for a quicker look.)
"""

from __future__ import annotations

import argparse
import gc
import time
import weakref

from pgoa_drake.experiments import bench, simulation
from pgoa_drake.experiments.bench.episode import resident_mb

KINDS = ("simple", "dense", "vortex")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--duration", type=float, default=None,
                    help="simulated seconds per episode (default: each map's own)")
    ap.add_argument("--warmup", type=int, default=6, help="episodes run before the baseline is taken")
    args = ap.parse_args()
    built_systems: list[weakref.ref] = []
    build = simulation.build_diagram

    def spying_build(*a, **k):
        built = build(*a, **k)
        built_systems.extend(weakref.ref(s) for s in built.systems.values())
        return built
    simulation.build_diagram = spying_build

    directory = bench.scenarios_dir(None)
    base = None
    start = time.perf_counter()
    for i in range(args.warmup + args.episodes):
        kind, seed = KINDS[i % len(KINDS)], i // len(KINDS) + 1
        job = bench.make_jobs([kind], ["pgoa"], [seed], directory, duration=args.duration)[0]
        simulation.run_episode(bench.job_scenario(job))
        done = i + 1 - args.warmup
        if done == 0:
            gc.collect()
            base = resident_mb()
        elif done > 0 and (done % 50 == 0 or done == args.episodes):
            gc.collect()
            alive = sum(r() is not None for r in built_systems)
            print(f"{done:4d} episodes: resident {resident_mb():.0f} MB, growth {resident_mb() - base:+.1f} MB "
                  f"since the warm-up; systems alive {alive} of {len(built_systems)}; "
                  f"{time.perf_counter() - start:.0f} s", flush=True)
    growth = resident_mb() - base
    print(f"growth over {args.episodes} episodes {growth:.1f} MB; target <= 50 MB over 300: "
          f"{'ok' if growth <= 50 else 'OVER'}")


if __name__ == "__main__":
    main()
