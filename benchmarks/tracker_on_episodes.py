"""The obstacle tracker run over the logged pings of whole bench episodes (tuning seeds).

    python benchmarks/tracker_on_episodes.py simple:1 dense:2 cluttered:2 vortex:1
    python benchmarks/tracker_on_episodes.py --planner direct vessel_head_on:1 vessel_crossing:1
    python benchmarks/tracker_on_episodes.py --set extent_std_fraction=1.0 simple:1   # a TrackerConfig field

For each KIND:SEED, runs the bench's episode, then steps the tracker with every new ping
as the diagram would (its perception's obstacles, the ping's pose and ranges). In a static
world every MOVING track is a false one; with vessels it prints when the first one was
first seen, when a track first became MOVING and that track's velocity error then.
"""

from __future__ import annotations

import argparse
import dataclasses as dc

import numpy as np
import yaml

from pgoa_drake.config import TrackerConfig
from pgoa_drake.experiments import bench
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.perception.perception import perceive
from pgoa_drake.sensing.sonar import beam_offsets
from pgoa_drake.tracking import tracker as tk


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes", nargs="+", help="KIND:SEED")
    ap.add_argument("--planner", default="pgoa")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", help="a TrackerConfig field")
    args = ap.parse_args()
    fields = {f.name for f in dc.fields(TrackerConfig)}
    overrides = dict(item.split("=", 1) for item in args.set)
    unknown = sorted(set(overrides) - fields)
    if unknown:
        ap.error(f"--set: {unknown[0]}: not a TrackerConfig field")
    cfg = dc.replace(TrackerConfig(), **{k: yaml.safe_load(v) for k, v in overrides.items()})
    total_pings, total_false = 0, 0
    for item in args.episodes:
        kind, seed = item.split(":")
        sc = bench.episode_scenario(kind, int(seed), args.planner)
        ep = run_episode(sc)
        log, offsets = ep.log, beam_offsets(sc.sonar)
        index = log["sonar_faults"][:, 0]
        state, last, pings, moving_ids = tk.TrackerState(), None, 0, set()
        first_seen = first_moving = error = None
        for i in range(len(index)):
            if index[i] < 0 or index[i] == last:
                continue
            last, tp = index[i], index[i] * sc.sonar.ping_period
            found = tk.detections(perceive(log["ranges"][i], log["ping_state"][i, :3], sc.sonar, sc.perception),
                                  sc.sonar.n_beams, sc.sonar.range, cfg)
            if found and first_seen is None:
                first_seen = tp
            state = tk.step(state, found, tp, cfg, tk.ping_of(tp, log["ping_state"][i], log["ranges"][i],
                                                             sc.sonar.range), offsets, sc.sonar.range)
            pings += 1
            for tr in tk.moving(state):
                moving_ids.add(tr.id)
                if first_moving is None and ep.world.moving:
                    first_moving = tp
                    body = ep.world.moving[0]
                    heading = body.poses(tp)[0, 2]
                    error = float(np.hypot(*(tr.velocity - body.top_speed * np.array([np.cos(heading),
                                                                                       np.sin(heading)]))))
        total_pings += pings
        if ep.world.moving:
            late = "never" if first_moving is None else f"{first_moving - first_seen:.1f} s after first seen " \
                f"(velocity error {error:.2f} m/s)"
            print(f"{kind} {seed}: {ep.outcome}, {pings} pings, vessel first seen at {first_seen} s, MOVING {late}")
        else:
            total_false += len(moving_ids)
            print(f"{kind} {seed}: {ep.outcome}, {pings} pings, {state.next_id} tracks started, "
                  f"MOVING (all false) {len(moving_ids)}")
    print(f"static episodes: {total_false} false MOVING tracks over all pings ({total_pings} pings in all)")


if __name__ == "__main__":
    main()
