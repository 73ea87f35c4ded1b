"""Check that two `pgoa bench` runs agree: python benchmarks/compare_episodes.py A.csv B.csv

Compares the episodes both files hold (keyed by kind, planner, seed) on every column but the
timing and worker ones (pgoa_drake.experiments.bench.RUN_COLUMNS). Prints what was compared and every
difference; exits 1 if there is one, 2 if a file cannot be read.
"""

import sys

from pgoa_drake.experiments import bench


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: compare_episodes.py A/episodes.csv B/episodes.csv", file=sys.stderr)
        return 2
    try:
        a, b = (bench.read_table(p) for p in argv)
    except OSError as e:
        print(f"error: {e.filename}: {e.strerror}", file=sys.stderr)
        return 2
    keys_b = {bench.episode_key(r) for r in b}
    common = sum(bench.episode_key(r) in keys_b for r in a)
    diffs = bench.compare_episodes(a, b)
    columns = len(set(bench.COLUMNS) - set(bench.RUN_COLUMNS))
    print(f"{argv[0]}: {len(a)} episodes; {argv[1]}: {len(b)} episodes; {common} in common, "
          f"{columns} columns compared (ignoring {', '.join(bench.RUN_COLUMNS)})")
    for d in diffs:
        print("  " + d)
    print("identical" if not diffs else f"{len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
