"""PGOA over many random maps: outcome rates per scenario kind (issue 4 asks >= 95% reached,
no collision, over seeds 1-50 of the simple and dense paper scenarios).

Run: python benchmarks/bench_pgoa_seeds.py [--seeds 1-50] [--kinds simple,dense] [--workers 2]
     [--solver snopt|ipopt]
Prints one row per episode that did not reach its target, then the table.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import dataclasses as dc
import os
import statistics
import time

KINDS = {"simple": "scenarios/paper_simple_convex.yaml", "dense": "scenarios/paper_dense_convex.yaml",
         "vortex": "scenarios/paper_vortex.yaml"}
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def episode(job: tuple[str, int, str]) -> dict:
    kind, seed, solver = job
    from pgoa_drake.experiments.scenario import load_scenario
    from pgoa_drake.experiments.simulation import run_episode

    try:
        scenario = load_scenario(os.path.join(ROOT, KINDS[kind]), seed=seed, planner="pgoa")
        scenario = dc.replace(scenario, planner=dc.replace(scenario.planner, solver=solver))
        return dict(kind=kind, **run_episode(scenario).metrics)
    except Exception as e:  # an episode that raises is a result too
        return dict(kind=kind, seed=seed, outcome="error", error=f"{type(e).__name__}: {e}")


def seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="1-50")
    ap.add_argument("--kinds", default="simple,dense")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--solver", default="snopt")
    args = ap.parse_args()
    jobs = [(k, s, args.solver) for k in args.kinds.split(",") for s in seeds(args.seeds)]
    start = time.perf_counter()
    # Workers replaced as the bench's are (multiprocessing.Pool: concurrent.futures'
    # max_tasks_per_child can hang on Python 3.11).
    from pgoa_drake.experiments.bench import EPISODES_PER_WORKER
    with mp.get_context("spawn").Pool(args.workers, maxtasksperchild=EPISODES_PER_WORKER) as pool:
        rows = pool.map(episode, jobs, chunksize=1)
    wall = time.perf_counter() - start
    rows.sort(key=lambda r: (r["kind"], r["seed"]))
    for r in rows:
        if r["outcome"] != "reached":
            print(f"  {r['kind']:6s} seed {r['seed']:3d}: {r['outcome']}"
                  + (f" ({r['error']})" if "error" in r else
                     f" at t={r['time_s']:.0f} s, min clearance {r['min_clearance_m']:.1f} m"))
    print(f"PGOA ({args.solver}), seeds {args.seeds}, {len(rows)} episodes in {wall:.0f} s "
          f"on {args.workers} workers")
    print(f"{'kind':7s} {'n':>3s} {'reached':>8s} {'collision':>9s} {'other':>6s} {'min clear':>9s} "
          f"{'path m':>7s} {'ms p50':>7s} {'ms p99':>7s} {'wall s':>7s}")
    for kind in args.kinds.split(","):
        rs = [r for r in rows if r["kind"] == kind]
        ok = [r for r in rs if r["outcome"] != "error"]
        reached = sum(r["outcome"] == "reached" for r in rs)
        coll = sum(r["outcome"] == "collision" for r in rs)
        print(f"{kind:7s} {len(rs):3d} {reached / len(rs):8.0%} {coll:9d} {len(rs) - reached - coll:6d} "
              f"{min(r['min_clearance_m'] for r in ok):9.1f} "
              f"{statistics.mean(r['path_length_m'] for r in ok):7.0f} "
              f"{statistics.median(r['planner_ms_p50'] for r in ok):7.1f} "
              f"{max(r['planner_ms_p99'] for r in ok):7.1f} "
              f"{statistics.mean(r['wall_s'] for r in ok):7.1f}")


if __name__ == "__main__":
    main()
