"""Held-out figures with sensor and navigation faults against the targets of issue 12:

    python benchmarks/check_fault_targets.py FAULTS/pgoa/episodes.csv FAULTS/baselines/episodes.csv \\
        --seeds 1001-1300

Per kind and planner: episodes, share reached, collisions, timeouts, other outcomes, the
smallest minimum (true) clearance and how many episodes came closer than D_s - 2 m; then
each planner over every kind, and PGOA's figures against the targets (>= 98 % reached,
0 collisions, clearance >= D_s - 2 m in every episode) with PASS or FAIL. Each planner is
reported over the seeds it ran within --seeds (printed), so a baseline run on fewer seeds
says so.
"""

from __future__ import annotations

import argparse
import sys

from pgoa_drake.config import AuvConfig
from pgoa_drake.experiments import bench
from pgoa_drake.experiments.bench.stats import episode_figures

D_S = AuvConfig().safety_distance
TARGETS = {"reached": 0.98, "clearance": D_S - 2.0}


def stats(rows: list[dict]) -> dict:
    return episode_figures(rows, TARGETS["clearance"])


def _line(kind: str, planner: str, s: dict) -> str:
    return (f"| {kind} | {planner} | {s['n']} | {s['reached']:.1%} | {s['collisions']} | {s['timeouts']} | "
            f"{s['other']} | {s['min_clearance']:.1f} | {s['below']} |")


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("episodes", nargs="+", help="episodes.csv files written by pgoa bench")
    p.add_argument("--seeds", default="1001-1300")
    p.add_argument("--planner", default="pgoa", help="the planner held to the targets")
    args = p.parse_args(argv)
    seeds = set(bench.parse_seeds(args.seeds))
    rows = []
    for path in args.episodes:
        rows += [r for r in bench.read_table(path) if r["seed"] in seeds]
    planners = sorted({r["planner"] for r in rows}, key=lambda name: (name != args.planner, name))
    header = ["| kind | planner | n | reached | collision | timeout | other | min clearance m | "
              "< D_s - 2 m |", "|---|---|---|---|---|---|---|---|---|"]
    print("\n".join(header))
    for kind in sorted({r["kind"] for r in rows}):
        for planner in planners:
            sel = [r for r in rows if r["kind"] == kind and r["planner"] == planner]
            if sel:
                print(_line(kind, planner, stats(sel)))
    for planner in planners:
        sel = [r for r in rows if r["planner"] == planner]
        ran = sorted({r["seed"] for r in sel})
        print(_line("all", planner, stats(sel)) + f" seeds {ran[0]}-{ran[-1]} ({len(ran)})")
    mine = [r for r in rows if r["planner"] == args.planner]
    if not mine:
        print(f"error: no {args.planner} episodes in the seeds given", file=sys.stderr)
        return 2
    s = stats(mine)
    checks = [(f"{args.planner}: >= {TARGETS['reached']:.0%} reached", f"{s['reached']:.1%}",
               s["reached"] >= TARGETS["reached"]),
              (f"{args.planner}: 0 collisions", str(s["collisions"]), s["collisions"] == 0),
              (f"{args.planner}: min clearance >= D_s - 2 = {TARGETS['clearance']:g} m in every episode",
               f"{s['min_clearance']:.1f} m, {s['below']} below", s["below"] == 0)]
    print()
    for name, value, ok in checks:
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
