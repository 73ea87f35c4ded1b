"""The obstacle tracker's cost per ping, with 10 vessels in the sonar's fan (issue 14's
target: <= 0.5 ms a ping with 10 tracks).

    python benchmarks/bench_tracker.py [--pings 600] [--repeat 3]

Ten 6-10 m hulls in two staggered rows at 40 and 70 m in the fan of a still AUV, each
moving along its bearing at 0.3-0.6 m/s (over the 60 s none leaves the fan or meets another). Each ping
is cast (not timed), then timed: its segmentation into detections
(``detections_from_ranges``), and ``step`` with the free-space test against the pings of
the last 12 s. The pings are replayed --repeat times from an empty tracker, and each
ping's fastest time counts (the tracker is deterministic: every replay does the same work,
and the fastest is the one the shared machine disturbed least). Prints the tracks held and
the median and 99th percentile of each part.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from pgoa_drake.config import PerceptionConfig, SonarConfig, TrackerConfig
from pgoa_drake.perception.segmentation import grouping_distance
from pgoa_drake.sensing import sonar
from pgoa_drake.tracking import tracker as tk
from pgoa_drake.world.moving import ConstantVelocity, MovingBody
from pgoa_drake.world.obstacles import World


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pings", type=int, default=600)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    cfg, son, per = TrackerConfig(), SonarConfig(), PerceptionConfig()
    bodies = []
    # Five 6-10 m hulls at 40 m and five at 70 m, 24 deg apart in each row and staggered, so
    # each is seen on its own; each moves slowly along its bearing (towards or away).
    for k in range(10):
        r, bearing = (40.0, -48.0 + 24.0 * k) if k < 5 else (70.0, -36.0 + 24.0 * (k - 5))
        at = r * np.array([math.cos(math.radians(bearing)), math.sin(math.radians(bearing))])
        length = rng.uniform(6.0, 10.0)
        hull = [[-length / 2, -1.5], [length / 2, -1.5], [length / 2, 1.5], [-length / 2, 1.5]]
        heading = bearing + (0.0 if k % 2 else 180.0)
        bodies.append(MovingBody(hull, ConstantVelocity(at.tolist(), heading, rng.uniform(0.3, 0.6))))
    world = World([], moving=tuple(bodies))
    offsets = sonar.beam_offsets(son)
    d_b = grouping_distance(son.range, son.fov, son.n_beams, per.lambda_t)
    noise = sonar.NoiseTable(3, son.n_beams)
    pose = np.zeros(4)
    pings = [(n * son.ping_period, sonar.scan(world, pose, son, offsets, noise.row(n), t=n * son.ping_period))
             for n in range(args.pings)]
    seg_ms = np.full(args.pings, np.inf)
    step_ms = np.full(args.pings, np.inf)
    both = np.full(args.pings, np.inf)
    for _ in range(args.repeat):
        state = tk.TrackerState()
        held = []
        for n, (t, ranges) in enumerate(pings):
            t0 = time.perf_counter()
            found = tk.detections_from_ranges(ranges, pose, offsets, d_b, son.range, cfg)
            t1 = time.perf_counter()
            state = tk.step(state, found, t, cfg, tk.ping_of(t, pose, ranges, son.range), offsets, son.range)
            t2 = time.perf_counter()
            seg_ms[n], step_ms[n] = min(seg_ms[n], 1e3 * (t1 - t0)), min(step_ms[n], 1e3 * (t2 - t1))
            both[n] = min(both[n], 1e3 * (t2 - t0))
            held.append(sum(tr.cls != tk.TrackClass.TENTATIVE for tr in state.tracks))
    # After the tracks have formed.
    seg_ms, step_ms, both, held = seg_ms[50:], step_ms[50:], both[50:], held[50:]
    print(f"{args.pings} pings, 10 vessels in the fan; confirmed tracks held: median {np.median(held):.0f}, "
          f"min {min(held)}, max {max(held)}; MOVING at the end: {len(tk.moving(state))}")
    for name, v in (("detections_from_ranges", seg_ms), ("step", step_ms), ("per ping, both", both)):
        print(f"  {name:24s} median {np.median(v):.3f} ms   p99 {np.percentile(v, 99):.3f} ms")


if __name__ == "__main__":
    main()
