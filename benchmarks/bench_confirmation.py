"""The confirmation of returns over pings, per ping, on the pings of the paper's vortex.

    python benchmarks/bench_confirmation.py [--scenario scenarios/paper_vortex.yaml] [--repeat 3]

Runs the scenario once, keeps every ping the sonar took (its ranges and the pose it was
taken from), then replays them through ``confirmation.confirmed`` and ``pushed`` as
``ReturnConfirmation`` does, timing each ping. The confirmation runs at every ping of every
episode (``confirm_pings`` 3 by default), so its cost is paid 10 times a simulated second.
Prints the pings replayed, how many returns they held and kept (a digest of which beams were
kept, to check that a faster version keeps the same ones), and the median and 99th
percentile per ping, over pings with a return and over all of them.
"""

from __future__ import annotations

import argparse
import hashlib
import time
from pathlib import Path

import numpy as np

from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.perception import confirmation
from pgoa_drake.perception.segmentation import grouping_distance
from pgoa_drake.sensing.sonar import beam_offsets, beam_points

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "paper_vortex.yaml"))
    ap.add_argument("--repeat", type=int, default=3, help="replays; the fastest of each ping counts")
    args = ap.parse_args()
    scenario = load_scenario(args.scenario)
    log = run_episode(scenario).log
    son, per = scenario.sonar, scenario.perception
    # One row per ping: the log samples every step and holds the sonar's output between pings.
    ranges, poses = log["ranges"], log["ping_state"]
    first = np.flatnonzero(np.any(np.diff(poses, axis=0) != 0.0, axis=1) | np.any(np.diff(ranges, axis=0) != 0.0,
                                                                                   axis=1)) + 1
    rows = np.concatenate([[0], first])
    ranges, poses = ranges[rows], poses[rows]
    offsets = beam_offsets(son)
    d_b = grouping_distance(son.range, son.fov, son.n_beams, per.lambda_t)
    shape = (per.confirm_pings - 1, son.n_beams, 2)
    points = [beam_points(r, p[:3], offsets) for r, p in zip(ranges, poses)]
    best = np.full(len(points), np.inf)
    for _ in range(args.repeat):
        history = np.full(shape, np.nan)
        kept = []
        for k, (pts, r) in enumerate(zip(points, ranges)):
            t0 = time.perf_counter()
            keep = confirmation.confirmed(pts, r, history, d_b, per.confirm_distance, per.confirm_range_fraction,
                                          per.confirm_beams)
            history = confirmation.pushed(history, pts)
            best[k] = min(best[k], time.perf_counter() - t0)
            kept.append(keep)
    kept = np.array(kept)
    returning = (ranges > 0.0).any(axis=1)
    digest = hashlib.sha1(np.packbits(kept).tobytes()).hexdigest()[:12]
    print(f"{Path(args.scenario).name}: {len(points)} pings, {int(returning.sum())} with a return; "
          f"{int((ranges > 0).sum())} returns, {int(kept.sum())} kept (digest {digest})")
    for name, v in (("pings with a return", best[returning]), ("every ping", best)):
        print(f"  {name:20s} median {1e3 * np.median(v):.3f} ms   p99 {1e3 * np.percentile(v, 99):.3f} ms   "
              f"total {v.sum():.2f} s")


if __name__ == "__main__":
    main()
