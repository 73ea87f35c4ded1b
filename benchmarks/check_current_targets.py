"""Held-out figures in a current against the targets of issue 13:

    python benchmarks/check_current_targets.py CURRENT/episodes.csv STILL/episodes.csv [STILL2/episodes.csv ...] --seeds 1001-1100

CURRENT is a bench run with ``--current 0.5`` (and a ``--vehicle``), STILL the same kinds,
planner, vehicle and seeds in still water. Per kind: episodes, share reached, collisions,
timeouts, the smallest minimum clearance and how many came closer than D_s - 1 m, and the
median path ratio in the current beside the one in still water on the same seeds; then
PGOA against the targets (>= 98 % reached, 0 collisions, clearance >= D_s - 1 m in every
episode, each kind's median path ratio within 10 % of its still-water figure) with PASS or
FAIL.
"""

from __future__ import annotations

import argparse
import sys

from pgoa_drake.config import AuvConfig
from pgoa_drake.experiments import bench
from pgoa_drake.experiments.bench.stats import episode_figures

D_S = AuvConfig().safety_distance
FLOOR = D_S - 1.0
RATIO_TOLERANCE = 0.10


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("current", help="episodes.csv of the bench in a current")
    p.add_argument("still", nargs="+", help="episodes.csv of the same bench in still water (one or more)")
    p.add_argument("--seeds", default="1001-1300")
    p.add_argument("--planner", default="pgoa")
    args = p.parse_args(argv)
    seeds = set(bench.parse_seeds(args.seeds))

    def load(path):
        return [r for r in bench.read_table(path) if r["seed"] in seeds and r["planner"] == args.planner]

    current, still = load(args.current), [r for path in args.still for r in load(path)]
    shared = {(r["kind"], r["seed"]) for r in current} & {(r["kind"], r["seed"]) for r in still}
    current = [r for r in current if (r["kind"], r["seed"]) in shared]
    still = [r for r in still if (r["kind"], r["seed"]) in shared]
    if not current:
        print("no episodes in both files on these seeds", file=sys.stderr)
        return 2
    print("| kind | n | reached | collision | timeout | min clearance m | < D_s - 1 m | median ratio | still water |"
          " change |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    worst_change = 0.0
    for kind in sorted({r["kind"] for r in current}):
        c = episode_figures([r for r in current if r["kind"] == kind], FLOOR)
        s = episode_figures([r for r in still if r["kind"] == kind], FLOOR)
        change = c["median"] / s["median"] - 1.0
        worst_change = max(worst_change, abs(change))
        print(f"| {kind} | {c['n']} | {c['reached']:.1%} | {c['collisions']} | {c['timeouts']} | "
              f"{c['min_clearance']:.1f} | {c['below']} | {c['median']:.3f} | {s['median']:.3f} | {change:+.1%} |")
    a = episode_figures(current, FLOOR)
    ran = sorted({r["seed"] for r in current})
    print(f"\n{args.planner} over {a['n']} episodes, seeds {ran[0]}-{ran[-1]} ({len(ran)}):")
    for name, ok, value in (
            ("reached >= 98 %", a["reached"] >= 0.98, f"{a['reached']:.1%}"),
            ("0 collisions", a["collisions"] == 0, str(a["collisions"])),
            (f"clearance >= D_s - 1 = {FLOOR:g} m in every episode", a["below"] == 0,
             f"{a['below']} below, smallest {a['min_clearance']:.1f} m"),
            ("each kind's median ratio within 10 % of still water", worst_change <= RATIO_TOLERANCE,
             f"largest change {worst_change:.1%}")):
        print(f"  {name}: {value} {'PASS' if ok else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
