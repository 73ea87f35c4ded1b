"""PGOA's replan time with tracked vessels (issue 14's target: replan p99 <= 15 ms with 5 tracks).

    python benchmarks/bench_pgoa_tracks.py [--seeds 1-10]

Runs the `vessel_traffic` episodes of the given tuning seeds (2-5 vessels crossing the
route, tracking on) and prints, over every replan that had at least one MOVING track, the
replan time's median and 99th percentile, grouped by how many MOVING tracks it had.
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from pgoa_drake.experiments import bench
from pgoa_drake.experiments.signals import PlannerDiagnostics, log_view
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.tracking.tracker import TRACK_FIELDS, TrackClass


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-10")
    args = ap.parse_args()
    by_count = defaultdict(list)
    for seed in bench.parse_seeds(args.seeds):
        episode = run_episode(bench.episode_scenario("vessel_traffic", seed, "pgoa"))
        log = episode.log
        diag = log_view(PlannerDiagnostics, log, "planner_diagnostics")
        tracks = log["tracks"].reshape(len(log["tracks_t"]), -1, len(TRACK_FIELDS))
        moving = (tracks[:, :, 1] == TrackClass.MOVING).sum(axis=1)
        # One row per replan: where the replan counter steps up, its time and how many tracks were MOVING.
        steps = np.flatnonzero(np.diff(diag.replans, prepend=0) > 0)
        for k in steps:
            j = min(int(np.searchsorted(log["tracks_t"], log["t"][k], side="right")) - 1, len(moving) - 1)
            n = int(moving[max(j, 0)])
            if n:
                by_count[n].append(float(diag.plan_ms[k]))
        print(f"  vessel_traffic {seed}: {episode.outcome}, {len(episode.scenario.moving_obstacles)} vessels, "
              f"replan p99 {episode.metrics['planner_ms_p99']:.1f} ms over the episode")
    print("replans with MOVING tracks, by how many:")
    for n in sorted(by_count):
        v = np.array(by_count[n])
        print(f"  {n} tracks: {len(v):4d} replans, median {np.median(v):.2f} ms, p99 {np.percentile(v, 99):.2f} ms")


if __name__ == "__main__":
    main()
