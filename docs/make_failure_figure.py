"""Regenerate a figure of a bench's failures: every episode that did not reach its target and
the worst clearances below D_s - 0.5 m, each run again and drawn with its path coloured by
PGOA's mode. For looking at what failed after an evaluation, never for choosing what to tune.

Run from the repository root:

    python docs/make_failure_figure.py heldout/episodes.csv --planner pgoa --out docs/img/heldout_failures.png
"""

from __future__ import annotations

import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pgoa_drake.experiments import bench  # noqa: E402
from pgoa_drake.config import AuvConfig  # noqa: E402
from pgoa_drake.visualisation.plotting import plot_episode  # noqa: E402
from pgoa_drake.experiments.simulation import run_episode  # noqa: E402

D_S = AuvConfig().safety_distance
"""D_s of the default vehicle [m], which every shipped scenario and family uses."""


def failures(rows: list[dict], per_kind: int, max_clearance_panels: int) -> list[dict]:
    """The first `per_kind` rows of each kind that did not reach (by seed), then the
    `max_clearance_panels` lowest clearances below D_s - 0.5 m among those that did (the
    lowest of each kind first)."""
    failed, count = [], {}
    for r in sorted((r for r in rows if r["outcome"] != "reached"), key=lambda r: (r["kind"], r["seed"])):
        count[r["kind"]] = count.get(r["kind"], 0) + 1
        if count[r["kind"]] <= per_kind:
            failed.append(r)
    close = sorted((r for r in rows if r["outcome"] == "reached" and r["min_clearance_m"] is not None
                    and r["min_clearance_m"] < D_S - 0.5), key=lambda r: r["min_clearance_m"])
    firsts = {}
    for r in close:
        firsts.setdefault(r["kind"], r)
    ordered = list(firsts.values()) + [r for r in close if r not in firsts.values()]
    return failed + ordered[:max_clearance_panels]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes", help="an episodes.csv written by pgoa bench")
    ap.add_argument("--planner", default="pgoa")
    ap.add_argument("--seeds", default="1001-1300")
    ap.add_argument("--per-kind", type=int, default=2, help="failed episodes drawn per kind")
    ap.add_argument("--clearance-panels", type=int, default=4, help="how many close passes to draw")
    ap.add_argument("--columns", type=int, default=4)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    seeds = set(bench.parse_seeds(args.seeds))
    rows = [r for r in bench.read_table(args.episodes) if r["planner"] == args.planner and r["seed"] in seeds]
    chosen = failures(rows, args.per_kind, args.clearance_panels)
    if not chosen:
        print(f"{args.episodes}: no failure of {args.planner} to draw", file=sys.stderr)
        return 0
    cols = min(args.columns, len(chosen))
    nrows = math.ceil(len(chosen) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 4.4 * nrows), squeeze=False)
    for ax in axes.flat[len(chosen):]:
        ax.axis("off")
    for ax, r in zip(axes.flat, chosen):
        ep = run_episode(bench.episode_scenario(r["kind"], r["seed"], args.planner))
        m = ep.metrics
        plot_episode(ep, ax=ax, show_sonar=False, show_perception=False)
        ax.set_title(f"{r['kind']} {r['seed']}: {m['outcome']}, min clearance {m['min_clearance_m']:.1f} m",
                     fontsize=9)
        legend = ax.get_legend()
        if ax is not axes.flat[0] and legend is not None:
            legend.remove()
        elif legend is not None:
            ax.legend(loc="upper left", fontsize=6)
        same = (m["outcome"], round(m["min_clearance_m"], 6)) == (r["outcome"], round(r["min_clearance_m"], 6))
        print(f"{r['kind']:12s} {r['seed']:5d} {m['outcome']:14s} {m['min_clearance_m']:6.1f} m"
              f"{'' if same else '   (differs from the bench row: other code?)'}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=72)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
