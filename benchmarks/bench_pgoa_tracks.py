"""PGOA's replan time with tracked vessels (issue 14's target: replan p99 <= 15 ms with 5 tracks).

    python benchmarks/bench_pgoa_tracks.py [--seeds 1-10]
    python benchmarks/bench_pgoa_tracks.py --scene [--repeats 200]

Runs the `vessel_traffic` episodes of the given tuning seeds (2-5 vessels crossing the
route, tracking on) and prints, over every replan that had at least one MOVING track, the
replan time's median and 99th percentile, grouped by how many MOVING tracks it had. Those
episodes meet their vessels one after another, so few replans have more than two; with
--scene it times ``PgoaPlanner.plan`` itself on a made-up scene of 1 to 5 vessels crossing
50-150 m ahead (each repeat jittered, from an empty memory so that every call solves).
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from pgoa_drake.experiments import bench
from pgoa_drake.experiments.signals import PlannerDiagnostics, log_view
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.tracking.tracker import TRACK_FIELDS, TrackClass


def _scene_times(repeats: int) -> None:
    """Replan times on a made-up scene of 1-5 crossing vessels (see the module docstring)."""
    import time

    from pgoa_drake.experiments.scenario import Scenario, StartConfig, Waypoint
    from pgoa_drake.immutable import frozen
    from pgoa_drake.perception.perception import perceive
    from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig
    from pgoa_drake.sensing import sonar
    from pgoa_drake.tracking import tracker as tk
    from pgoa_drake.world.moving import ConstantVelocity, MovingBody
    from pgoa_drake.world.obstacles import World

    hull = [[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]]
    scenario = Scenario(start=StartConfig(position=[500.0, 500.0], psi_deg=0.0), mission=[Waypoint([1200.0, 500.0])])
    planner = PgoaPlanner(PgoaPlannerConfig(), scenario)
    offsets = sonar.beam_offsets(scenario.sonar)
    pose = np.array([500.0, 500.0, 0.0, 2.0])
    rng = np.random.default_rng(0)
    # Ahead, 50-150 m, to either side, crossing either way at 1-2 m/s.
    slots = [(560.0, 470.0, 90.0), (600.0, 540.0, -90.0), (640.0, 460.0, 80.0), (600.0, 430.0, 100.0),
             (650.0, 560.0, -100.0)]
    for n in range(1, len(slots) + 1):
        times, solved = [], 0
        for _ in range(repeats):
            bodies, tracks = [], []
            for i, (x, y, h) in enumerate(slots[:n]):
                x, y = x + rng.uniform(-5, 5), y + rng.uniform(-5, 5)
                speed = rng.uniform(1.0, 2.0)
                bodies.append(MovingBody(hull, ConstantVelocity([x, y], heading_deg=h, speed=speed)))
                v = speed * np.array([np.cos(np.radians(h)), np.sin(np.radians(h))])
                tracks.append(tk.Track(i, frozen(np.array([x, y, *v])), frozen(np.diag([1.0, 1.0, 0.04, 0.04])),
                                       15.0, 30, 10, 0.0, tk.TrackClass.MOVING))
            ranges = sonar.scan(World([], moving=tuple(bodies)), pose, scenario.sonar, offsets)
            perception = perceive(ranges, pose[:3], scenario.sonar, scenario.perception)
            state = tk.TrackerState(tuple(tracks), n, 0.0)
            start = time.perf_counter()
            result = planner.plan(0.0, pose, perception, np.array([1200.0, 500.0]), planner.initial_memory(),
                                  tracks=state)
            times.append(1e3 * (time.perf_counter() - start))
            solved += result.status >= 0    # the program ran (not CRUISE, not a reused plan)
        v = np.array(times)
        print(f"  {n} tracks: {len(v):4d} replans ({solved} solved), median {np.median(v):.2f} ms, "
              f"p99 {np.percentile(v, 99):.2f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--scene", action="store_true", help="time a made-up scene of 1-5 vessels instead")
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    if args.scene:
        print(f"PgoaPlanner.plan on 1-5 crossing vessels, {args.repeats} jittered repeats each:")
        _scene_times(args.repeats)
        return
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
