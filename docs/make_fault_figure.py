"""Draw a fault sweep (benchmarks/fault_sweep.sh): for every planner, the share of episodes
reached and the median and smallest minimum clearance, against the level of each fault
alone; all four faults together are the last point of every panel.

Run from the repository root:

    python docs/make_fault_figure.py docs/results/faults --out docs/img/fault_sweep.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pgoa_drake.experiments import bench  # noqa: E402
from pgoa_drake.config import AuvConfig  # noqa: E402

FAULTS = {"noise_std_abs": ("absolute range noise [m]", 1.0),
          "dropout_prob": ("beam dropout [%]", 100.0),
          "clutter_rate": ("clutter [% of beams a ping]", 100.0),
          "drift_fraction": ("navigation drift [% of distance]", 100.0)}
"""Each fault field swept alone: axis label and the factor from the field to the axis."""


def levels(sweep: Path) -> dict:
    """{level directory name: {field: value}} of every level of the sweep ('none': {})."""
    out = {}
    for d in sorted(p for p in sweep.iterdir() if (p / "episodes.csv").exists()):
        faults = json.loads((d / "faults.json").read_text()) if (d / "faults.json").exists() else {}
        out[d.name] = {field: value for section in faults.values() for field, value in section.items()}
    return out


def stats(rows: list) -> dict:
    """{planner: (reached share, median min clearance, smallest min clearance, n)}."""
    out = {}
    for planner in sorted({r["planner"] for r in rows}):
        mine = [r for r in rows if r["planner"] == planner]
        clear = np.array([r["min_clearance_m"] for r in mine if r["min_clearance_m"] is not None], float)
        out[planner] = (sum(r["outcome"] == "reached" for r in mine) / len(mine), float(np.median(clear)),
                        float(clear.min()), len(mine))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", type=Path)
    ap.add_argument("--out", type=Path, default=Path("docs/img/fault_sweep.png"))
    args = ap.parse_args()
    found = levels(args.sweep)
    data = {name: stats(bench.read_table(args.sweep / name / "episodes.csv")) for name in found}
    together = [name for name, f in found.items() if len(f) > 1]
    planners = sorted({p for by in data.values() for p in by})
    colours = dict(zip(planners, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    fig, axes = plt.subplots(2, len(FAULTS), figsize=(4 * len(FAULTS), 7), sharey="row")
    d_s = AuvConfig().safety_distance
    for col, (field, (label, scale)) in enumerate(FAULTS.items()):
        names = ["none"] + sorted((n for n, f in found.items() if list(f) == [field]), key=lambda n: found[n][field])
        x = [0.0] + [scale * found[n][field] for n in names[1:]]
        ax_r, ax_c = axes[0, col], axes[1, col]
        for k, planner in enumerate(planners):
            c = colours[planner]
            ax_r.plot(x, [100 * data[n][planner][0] for n in names], "o-", color=c, label=planner)
            ax_c.plot(x, [data[n][planner][1] for n in names], "o-", color=c, label=f"{planner} median")
            ax_c.plot(x, [data[n][planner][2] for n in names], "v--", color=c, label=f"{planner} smallest")
            for n in together:   # all faults at once, right of the sweep
                xa = x[-1] * (1.12 + 0.03 * k)
                ax_r.plot(xa, 100 * data[n][planner][0], "*", ms=11, color=c)
                ax_c.plot(xa, data[n][planner][2], "*", ms=11, color=c)
        ax_c.axhline(d_s - 2.0, color="k", lw=0.8, ls=":", label="D_s - 2 m")
        ax_c.set_xlabel(label + ("; *: all four faults" if together else ""))
        for ax in (ax_r, ax_c):
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("reached [%]")
    axes[1, 0].set_ylabel("minimum clearance of an episode [m]")
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].legend(fontsize=6, ncol=2)
    rows = bench.read_table(args.sweep / "none" / "episodes.csv")
    seeds = sorted({r["seed"] for r in rows})
    fig.suptitle(f"fault sweep: simple, dense, vortex x seeds {seeds[0]}-{seeds[-1]} "
                 f"({data['none'][planners[0]][3]} episodes per planner and level)", fontsize=10)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    for name in found:
        print(f"{name:14s}", "  ".join(f"{p}: {100 * v[0]:.0f} % / {v[1]:.1f} / {v[2]:.1f} m"
                                      for p, v in data[name].items()))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
