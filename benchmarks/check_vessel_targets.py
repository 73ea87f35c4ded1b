"""Vessel encounters against the targets of issue 14:

    python benchmarks/check_vessel_targets.py EPISODES.csv [EPISODES.csv ...] --seeds 1-10
    python benchmarks/check_vessel_targets.py ... --kinds vessel_head_on,vessel_crossing,vessel_overtaking,vessel_traffic

Rows are the vessel encounter kinds' and those of any kind run with ``--vessels``. Per kind
and planner: episodes, share reached, collisions (and how many with a vessel),
encounters, how many passed closer than D_s, the least CPA, and the encounters the COLREG
rules cover (head-on, crossing from starboard) with how many were passed on the rule's
side. Then each planner against the targets (>= 98 % reached, 0 collisions, CPA >= D_s in
>= 99 % of encounters, >= 95 % of the ruled encounters on the rule's side, the last meant
for ``pgoa_colreg``) with PASS or FAIL. Rows need the ``moving_encounters`` column (bench
tables from before it count one encounter per episode with a CPA). ``--kinds`` keeps only
the kinds named, e.g. the four whose vessels are at most 2 m/s, the issue's set (the
overtaken kind's are at 4-5 m/s).
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict

from pgoa_drake.experiments import bench
from pgoa_drake.experiments.bench.stats import encounter_count, encounter_figures


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("episodes", nargs="+", help="episodes.csv files written by pgoa bench")
    p.add_argument("--seeds", help="only these seeds, e.g. 1001-1300")
    p.add_argument("--kinds", help="only these kinds, comma-separated")
    args = p.parse_args(argv)
    try:
        rows = bench.read_tables(args.episodes, args.seeds)
        kinds = bench.parse_list(args.kinds, bench.all_kinds(), "--kinds") if args.kinds else None
    except bench.BenchError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    # The encounter kinds, and any kind a bench ran with --vessels.
    rows = [r for r in rows if str(r["kind"]).startswith("vessel_") or encounter_count(r) > 0]
    if kinds:
        rows = [r for r in rows if r["kind"] in kinds]
    if not rows:
        print("error: no vessel episodes in the given tables and seeds", file=sys.stderr)
        return 2
    groups, planners = defaultdict(list), defaultdict(list)
    for r in rows:
        groups[(r["kind"], r["planner"])].append(r)
        planners[r["planner"]].append(r)
    print("| kind | planner | n | reached | collisions (with a vessel) | encounters | CPA < D_s | least CPA m "
          "| COLREG-ruled | on the rule's side |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (kind, planner), group in sorted(groups.items()):
        f = encounter_figures(group)
        print(f"| {kind} | {planner} | {f['n']} | {100 * f['reached']:.0f}% | {f['collisions']} ({f['with_vessel']}) "
              f"| {f['encounters']} | {f['below']} | {f['least_cpa']:.1f} | {f['ruled']} | {f['kept']} |")
    print()
    print("| planner | >= 98 % reached | 0 collisions | CPA >= D_s in >= 99 % of encounters | >= 95 % on the rule's side |")
    print("|---|---|---|---|---|")
    for planner, group in sorted(planners.items()):
        f = encounter_figures(group)
        clear = 1.0 - f["below"] / f["encounters"] if f["encounters"] else float("nan")
        kept = f["kept"] / f["ruled"] if f["ruled"] else float("nan")

        def verdict(ok: bool) -> str:
            return "PASS" if ok else "**FAIL**"
        print(f"| {planner} | {100 * f['reached']:.1f} % {verdict(f['reached'] >= 0.98)} "
              f"| {f['collisions']} {verdict(f['collisions'] == 0)} | {100 * clear:.1f} % {verdict(clear >= 0.99)} "
              f"| {100 * kept:.0f} % ({f['kept']} / {f['ruled']}) {verdict(kept >= 0.95)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
