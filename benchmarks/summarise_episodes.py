"""Summarise (part of) a `pgoa bench` episodes.csv again, e.g. its first 20 seeds:

    python benchmarks/summarise_episodes.py bench100/episodes.csv --seeds 1-20

Prints the summary.md table of the selected episodes, then the workers' memory figures.
"""

import argparse
import sys

from pgoa_drake.experiments import bench


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("episodes", help="an episodes.csv written by pgoa bench")
    p.add_argument("--seeds", help="only these seeds, e.g. 1-20")
    p.add_argument("--kinds", help="only these kinds, comma-separated")
    p.add_argument("--planners", help="only these planners, comma-separated")
    args = p.parse_args(argv)
    try:
        rows = bench.read_tables([args.episodes], args.seeds)
    except bench.BenchError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    kinds = set(args.kinds.split(",")) if args.kinds else None
    planners = set(args.planners.split(",")) if args.planners else None
    rows = [r for r in rows if (kinds is None or r["kind"] in kinds) and (planners is None or r["planner"] in planners)]
    if not rows:
        print(f"error: {args.episodes}: no episode matches the selection", file=sys.stderr)
        return 2
    seeds_run = sorted({r["seed"] for r in rows})
    print(bench.summary_markdown(bench.summarise(rows),
                                 f"{len(rows)} episodes, seeds {seeds_run[0]}-{seeds_run[-1]}"))
    mem = bench.memory_growth(rows)
    print(f"{mem['workers']} worker processes, up to {mem['max_episodes']} episodes each; resident memory "
          f"after a first episode up to {mem['first_rss_mb']:.0f} MB, growth since up to {mem['max_growth_mb']:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
