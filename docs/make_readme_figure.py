"""Regenerate docs/img/pgoa_paper_scenarios.png: PGOA in the three paper scenarios.

Run from the repository root: python docs/make_readme_figure.py
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pgoa_drake.visualisation.plotting import plot_episode  # noqa: E402
from pgoa_drake.experiments.scenario import load_scenario  # noqa: E402
from pgoa_drake.experiments.simulation import run_episode  # noqa: E402

SCENARIOS = ("paper_simple_convex", "paper_vortex", "paper_dense_convex")
# The vortex is small in its 2 km world: show the part the AUV used.
VIEW = {"paper_vortex": ((550.0, 1550.0), (200.0, 1350.0))}


def main(out: str = "docs/img/pgoa_paper_scenarios.png") -> None:
    fig, axes = plt.subplots(1, 3, figsize=(18, 6.4))
    for ax, name in zip(axes, SCENARIOS):
        episode = run_episode(load_scenario(f"scenarios/{name}.yaml"))
        plot_episode(episode, ax=ax)
        if name in VIEW:
            ax.set_xlim(*VIEW[name][0])
            ax.set_ylim(*VIEW[name][1])
        print(name, episode.outcome, f"{episode.metrics['path_length_m']:.0f} m")
    for ax in axes[1:]:
        ax.get_legend().remove()
    fig.tight_layout()
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    main()
