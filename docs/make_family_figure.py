"""Regenerate docs/img/families.png: PGOA's two trap strategies on one map of each family.

Top row the route strategy, bottom row the paper's (Sec 4.5.2), the path coloured by
PGOA's mode; tuning seeds (1-100) only, so the figure shows nothing of the held-out set.
Run from the repository root: python docs/make_family_figure.py [--seed N]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pgoa_drake.visualisation.plotting import episode_extent, plot_episode  # noqa: E402
from pgoa_drake.experiments.scenario import with_overrides  # noqa: E402
from pgoa_drake.experiments.families import FAMILIES, generate  # noqa: E402
from pgoa_drake.experiments.simulation import run_episode  # noqa: E402

STRATEGIES = ("pgoa_route", "pgoa_paper")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--out", default="docs/img/families.png")
    args = ap.parse_args()
    if not 1 <= args.seed <= 100:
        ap.error("--seed: use a tuning seed (1-100)")
    kinds = list(FAMILIES)
    fig, axes = plt.subplots(len(STRATEGIES), len(kinds), figsize=(4.2 * len(kinds), 4.6 * len(STRATEGIES)),
                             squeeze=False)
    for col, kind in enumerate(kinds):
        episodes = [run_episode(with_overrides(generate(kind, args.seed), planner=p)) for p in STRATEGIES]
        extent = episode_extent(episodes)
        for row, (planner, ep) in enumerate(zip(STRATEGIES, episodes)):
            ax = axes[row][col]
            plot_episode(ep, ax=ax, show_sonar=False, show_perception=False, extent=extent)
            m = ep.metrics
            ratio = m["path_length_ratio"]
            ax.set_title(f"{kind} {args.seed}, {planner}: {m['outcome']}, ratio {ratio:.2f}", fontsize=9)
            if (row, col) != (0, 0):
                ax.get_legend().remove()
            else:
                ax.legend(loc="upper left", fontsize=6)
            print(kind, planner, m["outcome"], f"{ratio:.3f}", f"{m['min_clearance_m']:.1f}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=80)


if __name__ == "__main__":
    main()
