"""The obstacle tracker run over the logged pings of whole bench episodes (tuning seeds).

    python benchmarks/tracker_on_episodes.py simple:1 dense:2 cluttered:2 vortex:1
    python benchmarks/tracker_on_episodes.py --planner direct vessel_head_on:1 vessel_crossing:1
    python benchmarks/tracker_on_episodes.py --set extent_std_fraction=1.0 simple:1   # a TrackerConfig field

For each KIND:SEED, runs the bench's episode, then steps the tracker with every new ping
as the diagram would (its perception's obstacles, the ping's pose and ranges). In a static
world every MOVING track is a false one; with vessels it prints when the first one was
first seen, when a track first became MOVING and that track's velocity error then. Over
all the vessel episodes it prints the velocity error of every MOVING track within 15 m
of a vessel at every ping (against that vessel's velocity): its median, 90th percentile
and the share above 1 m/s. With --set, the same logs are tracked again with the default
config, and both are printed (the episodes themselves run as the bench runs them).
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


ON_VESSEL_M = 15.0
"""A track within this of a vessel's polygon is on it [m] (for the velocity error)."""


def _velocity(body, t: float) -> np.ndarray:
    """A moving body's velocity at `t` [m/s], over the second about it (any motion)."""
    before, after = body.poses(np.array([t - 0.5, t + 0.5]))
    return after[:2] - before[:2]


def _replay(sc, ep, cfg: TrackerConfig) -> dict:
    """The tracker stepped over the episode's pings with `cfg`: pings, when a detection was
    first seen, the MOVING track ids, the first MOVING time and that track's velocity error,
    and the velocity errors of MOVING tracks on a vessel at every ping."""
    log, offsets = ep.log, beam_offsets(sc.sonar)
    index = log["sonar_faults"][:, 0]
    state, last, pings, moving_ids, errors = tk.TrackerState(), None, 0, set(), []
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
                error = float(np.hypot(*(tr.velocity - _velocity(ep.world.moving[0], tp))))
            gaps = [float(b.distance(tr.position[None], tp)[0]) for b in ep.world.moving]
            if gaps and min(gaps) <= ON_VESSEL_M:
                errors.append(float(np.hypot(*(tr.velocity - _velocity(ep.world.moving[int(np.argmin(gaps))], tp)))))
    return dict(pings=pings, first_seen=first_seen, moving_ids=moving_ids, first_moving=first_moving, error=error,
                errors=errors, started=state.next_id)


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
    configs = {"default": TrackerConfig()}
    if overrides:
        configs[" ".join(args.set)] = dc.replace(TrackerConfig(), **{k: yaml.safe_load(v) for k, v in overrides.items()})
    totals = {name: dict(pings=0, false=0, errors=[]) for name in configs}
    for item in args.episodes:
        kind, seed = item.split(":")
        sc = bench.episode_scenario(kind, int(seed), args.planner)
        ep = run_episode(sc)
        for name, cfg in configs.items():
            r = _replay(sc, ep, cfg)
            total = totals[name]
            total["pings"] += r["pings"]
            total["errors"] += r["errors"]
            label = f"{kind} {seed}" + (f" [{name}]" if len(configs) > 1 else "")
            if ep.world.moving:
                late = "never" if r["first_moving"] is None else \
                    f"{r['first_moving'] - r['first_seen']:.1f} s after first seen (velocity error {r['error']:.2f} m/s)"
                print(f"{label}: {ep.outcome}, {r['pings']} pings, vessel first seen at {r['first_seen']} s, MOVING {late}")
            else:
                total["false"] += len(r["moving_ids"])
                print(f"{label}: {ep.outcome}, {r['pings']} pings, {r['started']} tracks started, "
                      f"MOVING (all false) {len(r['moving_ids'])}")
    for name, total in totals.items():
        e = np.array(total["errors"])
        speed = (f"; velocity error of MOVING tracks on a vessel, {len(e)} track-pings: median {np.median(e):.2f}, "
                 f"p90 {np.percentile(e, 90):.2f} m/s, {np.mean(e > 1.0):.1%} above 1 m/s") if len(e) else ""
        print(f"{name}: static episodes: {total['false']} false MOVING tracks over all pings "
              f"({total['pings']} pings in all){speed}")


if __name__ == "__main__":
    main()
