"""What a planner was doing around each vessel encounter of one episode (tuning seeds).

    python benchmarks/trace_encounters.py vessel_crossing 1 2 3          # a kind and its seeds
    python benchmarks/trace_encounters.py vessel_overtaken 3 --planner dwa --timeline 14
    python benchmarks/trace_encounters.py my_head_on.yaml --timeline 40  # a scenario file

For each episode and each moving obstacle, prints its closest point of approach (CPA), its
COLREG situation and side (metrics.Encounter), and at 20, 10 and 5 s before the CPA and at
it: the mode (PGOA's, -1 for other planners), the plan's status and fallback, and how many
tracks were MOVING. With --timeline S, also every second of the last S seconds before the
CPA (and, with --after S, the S seconds after it): the vessel's range and bearing, the
AUV's heading and speed, and each confirmed track (id, class, range, bearing, velocity).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from pgoa_drake.experiments import bench
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.signals import PlannerDiagnostics, log_view
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.tracking.tracker import TRACK_FIELDS, TrackClass


def _range_bearing(xy, pose) -> str:
    """'(range m, bearing deg)' of `xy` from `pose`, the bearing off the heading, port positive."""
    dx, dy = xy[0] - pose[0], xy[1] - pose[1]
    bearing = (math.degrees(math.atan2(dy, dx) - pose[2]) + 180.0) % 360.0 - 180.0
    return f"({math.hypot(dx, dy):.0f} m, {bearing:+.0f} deg)"


def trace(scenario, label: str, timeline: float, after: float = 0.0) -> None:
    ep = run_episode(scenario)
    log, t, state = ep.log, ep.log["t"], ep.log["state"]
    diag = log_view(PlannerDiagnostics, log, "planner_diagnostics")
    tracks = (log["tracks"].reshape(len(log["tracks_t"]), -1, len(TRACK_FIELDS)) if "tracks" in log
              else np.zeros((1, 0, len(TRACK_FIELDS))))
    tracks_t = log.get("tracks_t", np.zeros(1))
    mode = diag.mode if scenario.planner.__class__.__name__ == "PgoaPlannerConfig" else np.full(len(t), -1)

    def at(time):
        k = min(int(np.searchsorted(t, time)), len(t) - 1)
        j = max(int(np.searchsorted(tracks_t, time, side="right")) - 1, 0)
        return k, tracks[j][np.isfinite(tracks[j][:, 0])]

    print(f"{label}: {ep.outcome}")
    for e in ep.encounters:
        row = []
        for dt in (-20.0, -10.0, -5.0, 0.0):
            k, rows = at(e.t_cpa_s + dt)
            moving = int(sum(r[1] == TrackClass.MOVING for r in rows))
            row.append(f"{dt:+.0f}s mode {int(mode[k])} status {int(diag.status[k])} "
                       f"fallback {int(diag.fallback[k])} MOVING {moving}")
        print(f"  obstacle {e.obstacle}: CPA {e.cpa_m:.1f} m at {e.t_cpa_s:.1f} s, {e.situation}, "
              f"rule side {e.rule_side}")
        print("    " + "; ".join(row))
        if timeline <= 0 and after <= 0:
            continue
        poses = log["moving_obstacles"][:, 3 * e.obstacle:3 * e.obstacle + 3]
        for time in np.arange(max(t[0], e.t_cpa_s - timeline), min(t[-1], e.t_cpa_s + after) + 1e-9, 1.0):
            k, rows = at(time)
            seen = " ".join(f"[{int(r[0])} {TrackClass(int(r[1])).name} {_range_bearing(r[2:4], state[k])} "
                            f"v ({r[4]:.1f}, {r[5]:.1f})]" for r in rows)
            print(f"    {t[k]:7.1f} s mode {int(mode[k]):2d} status {int(diag.status[k]):2d} "
                  f"psi {math.degrees(state[k, 2]):6.1f} u {state[k, 3]:.1f} "
                  f"vessel {_range_bearing(poses[k, :2], state[k])} {seen}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("kind", help="a bench kind, or a scenario YAML file")
    ap.add_argument("seeds", nargs="*", type=int, help="seeds of the kind (none for a file)")
    ap.add_argument("--planner", default="pgoa")
    ap.add_argument("--timeline", type=float, default=0.0, metavar="S")
    ap.add_argument("--after", type=float, default=0.0, metavar="S", help="the timeline also S s past the CPA")
    args = ap.parse_args()
    if args.kind.endswith((".yaml", ".yml")):
        trace(load_scenario(args.kind), args.kind, args.timeline, args.after)
        return
    for seed in args.seeds:
        trace(bench.episode_scenario(args.kind, seed, args.planner), f"{args.kind} {seed} {args.planner}",
              args.timeline, args.after)


if __name__ == "__main__":
    main()
