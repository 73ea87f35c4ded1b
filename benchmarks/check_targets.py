"""Held-out figures against the targets of issue 11, from `pgoa bench` episodes.csv files:

    python benchmarks/check_targets.py heldout/episodes.csv --planner pgoa --seeds 1001-1300

Per kind: episodes, share reached, collisions, the smallest minimum clearance, how many
episodes came closer than D_s - 0.5 m, and the median and 95th percentile of the path
ratio over the episodes that reached. Then the trap families together, and each target
with PASS or FAIL. Several files are read as one table (later rows replace earlier ones).

With ``--compare pgoa,pgoa_paper,apf,...`` it prints instead one Markdown table of those
planners side by side (the one in docs/results.md), over the seeds every one of them ran,
then one row per planner over every kind (the ratios over the trap families).
"""

from __future__ import annotations

import argparse
import statistics
import sys

import numpy as np

from pgoa_drake.experiments import bench
from pgoa_drake.experiments.bench.stats import episode_figures
from pgoa_drake.config import AuvConfig

D_S = AuvConfig().safety_distance
"""D_s of the default vehicle [m], which every shipped scenario and family uses."""
TRAP_FAMILIES = ("u_trap", "c_trap", "spiral", "long_wall", "gap_barrier", "edge_wall", "cluttered", "narrow_gaps")
TARGETS = {
    "reached": 0.99,               # share reached over every kind
    "clearance": D_S - 0.5,        # minimum clearance in every episode [m]
    "trap_median": 1.35,           # median path ratio over the trap families together
    "trap_p95": 2.0,               # their 95th percentile
    "simple_median": 1.05,
    "dense_median": 1.07,
}


def kind_row(rows: list[dict]) -> dict:
    return episode_figures(rows, TARGETS["clearance"])


def comparison_markdown(rows: list[dict], planners: list[str]) -> str:
    """Per kind, one row per planner, over the (kind, seed) pairs that every planner ran."""
    runs = {}
    for r in rows:
        runs.setdefault((r["kind"], r["seed"]), {})[r["planner"]] = r
    common = {k: v for k, v in runs.items() if all(p in v for p in planners)}
    lines = ["| kind | planner | n | reached | collision | timeout | other | min clearance m | "
             "< D_s-0.5 | ratio median | ratio p95 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for kind in bench.all_kinds():
        for planner in planners:
            sel = [v[planner] for (k, _), v in sorted(common.items()) if k == kind]
            if not sel:
                continue
            s = kind_row(sel)
            timeouts = sum(r["outcome"] == "timeout" for r in sel)
            other = s["n"] - round(s["reached"] * s["n"]) - s["collisions"] - timeouts
            lines.append(f"| {kind} | {planner} | {s['n']} | {s['reached']:.1%} | {s['collisions']} | {timeouts} | "
                         f"{other} | {s['min_clearance']:.1f} | {s['below']} | {s['median']:.3f} | {s['p95']:.3f} |")
    lines += ["", "| planner | episodes | reached | collision | < D_s-0.5 | trap families: ratio median | p95 |",
              "|---|---|---|---|---|---|---|"]
    for planner in planners:
        s = kind_row([v[planner] for v in common.values()])
        trap_rows = [v[planner] for (k, _), v in common.items() if k in TRAP_FAMILIES]
        traps = kind_row(trap_rows) if trap_rows else None
        ratio = f"{traps['median']:.3f} | {traps['p95']:.3f}" if traps else "- | -"
        lines.append(f"| {planner} | {s['n']} | {s['reached']:.1%} | {s['collisions']} | {s['below']} | {ratio} |")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("episodes", nargs="+", help="episodes.csv files written by pgoa bench")
    p.add_argument("--planner", default="pgoa")
    p.add_argument("--seeds", default="1001-1300")
    p.add_argument("--compare", help="planners for one side-by-side Markdown table, comma-separated")
    args = p.parse_args(argv)
    seeds = set(bench.parse_seeds(args.seeds))
    wanted = args.compare.split(",") if args.compare else [args.planner]
    table = {}
    for path in args.episodes:
        try:
            for r in bench.read_table(path):
                if r["planner"] in wanted and r["seed"] in seeds:
                    table[bench.episode_key(r)] = r
        except OSError as e:
            print(f"error: {path}: {e.strerror}", file=sys.stderr)
            return 2
    missing = [w for w in wanted if not any(r["planner"] == w for r in table.values())]
    if missing:
        print(f"error: no {', '.join(missing)} episode with seeds {args.seeds}", file=sys.stderr)
        return 2
    if args.compare:
        print(comparison_markdown(list(table.values()), wanted))
        return 0
    rows = list(table.values())
    kinds = [k for k in bench.all_kinds() if any(r["kind"] == k for r in rows)]
    print(f"{args.planner}, seeds {args.seeds}: {len(rows)} episodes")
    print(f"{'kind':12s} {'n':>4s} {'reached':>8s} {'coll':>5s} {'min clr':>8s} {'< Ds-0.5':>8s} "
          f"{'ratio med':>9s} {'p95':>6s}")
    per_kind = {}
    for k in kinds:
        s = per_kind[k] = kind_row([r for r in rows if r["kind"] == k])
        print(f"{k:12s} {s['n']:4d} {s['reached']:8.1%} {s['collisions']:5d} {s['min_clearance']:8.1f} "
              f"{s['below']:8d} {s['median']:9.3f} {s['p95']:6.3f}")
    everything = kind_row(rows)
    traps = [x for k in TRAP_FAMILIES if k in per_kind for x in per_kind[k]["ratios"]]
    trap_median = statistics.median(traps) if traps else float("nan")
    trap_p95 = float(np.percentile(traps, 95)) if traps else float("nan")
    print(f"{'all':12s} {everything['n']:4d} {everything['reached']:8.1%} {everything['collisions']:5d} "
          f"{everything['min_clearance']:8.1f} {everything['below']:8d}")
    print(f"trap families together: {len(traps)} reached, path ratio median {trap_median:.3f}, p95 {trap_p95:.3f}")
    checks = [
        ("reached >= 99 % over every kind", everything["reached"] >= TARGETS["reached"]),
        ("0 collisions", everything["collisions"] == 0),
        ("min clearance >= D_s - 0.5 m in every episode", everything["below"] == 0),
        ("trap families: median ratio <= 1.35", trap_median <= TARGETS["trap_median"]),
        ("trap families: p95 ratio <= 2.0", trap_p95 <= TARGETS["trap_p95"]),
    ]
    for kind, key in (("simple", "simple_median"), ("dense", "dense_median")):
        if kind in per_kind:
            checks.append((f"{kind}: 100 % reached, median ratio <= {TARGETS[key]}",
                           per_kind[kind]["reached"] == 1.0 and per_kind[kind]["median"] <= TARGETS[key]))
    for text, ok in checks:
        print(f"  {'PASS' if ok else 'FAIL'}  {text}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
