"""Draw a current sweep (benchmarks/current_sweep.sh): for every planner, the share of
episodes reached and the smallest and median minimum clearance against the current's peak.

Run from the repository root:

    python docs/make_current_figure.py docs/results/currents --out docs/img/current_sweep.png
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pgoa_drake.config import AuvConfig  # noqa: E402
from pgoa_drake.experiments import bench  # noqa: E402
from pgoa_drake.experiments.bench.stats import episode_figures  # noqa: E402


def peaks(sweep: Path) -> dict[float, Path]:
    """{peak [m/s]: its bench directory} (0 for still water), in order."""
    out = {}
    for d in (p for p in sweep.iterdir() if (p / "episodes.csv").exists()):
        conditions = d / "conditions.json"
        peak = json.loads(conditions.read_text()).get("current_peak_m_s", 0.0) if conditions.exists() else 0.0
        out[float(peak)] = d
    return dict(sorted(out.items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", type=Path)
    ap.add_argument("--out", type=Path, default=Path("docs/img/current_sweep.png"))
    args = ap.parse_args()
    d_s = AuvConfig().safety_distance
    found = peaks(args.sweep)
    rows = {peak: bench.read_table(d / "episodes.csv") for peak, d in found.items()}
    planners = sorted({r["planner"] for rs in rows.values() for r in rs})
    figures = {(peak, p): episode_figures([r for r in rs if r["planner"] == p], d_s - 1.0)
               for peak, rs in rows.items() for p in planners}
    medians = {(peak, p): statistics.median(float(r["min_clearance_m"]) for r in rs if r["planner"] == p)
               for peak, rs in rows.items() for p in planners}
    fig, (ax_r, ax_c) = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = dict(zip(planners, plt.rcParams["axes.prop_cycle"].by_key()["color"]))
    x = list(found)
    for p in planners:
        c = colours[p]
        ax_r.plot(x, [100 * figures[k, p]["reached"] for k in x], "o-", color=c, label=p)
        ax_c.plot(x, [medians[k, p] for k in x], "o-", color=c, label=f"{p} median")
        ax_c.plot(x, [figures[k, p]["min_clearance"] for k in x], "v--", color=c, label=f"{p} smallest")
    ax_c.axhline(d_s - 1.0, color="k", lw=0.8, ls=":", label="D_s - 1 m")
    for ax in (ax_r, ax_c):
        ax.set_xlabel("peak current speed [m/s] (avoidance speed 2 m/s)")
        ax.grid(alpha=0.3)
    ax_r.set_ylabel("reached [%]")
    ax_c.set_ylabel("minimum clearance of an episode [m]")
    ax_r.legend(fontsize=8)
    ax_c.legend(fontsize=6, ncol=2)
    any_rows = next(iter(rows.values()))
    seeds = sorted({int(r["seed"]) for r in any_rows})
    n = figures[x[0], planners[0]]["n"]
    fig.suptitle(f"current sweep: simple, dense, vortex x seeds {seeds[0]}-{seeds[-1]} "
                 f"({n} episodes per planner and peak)", fontsize=10)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    for k in x:
        print(f"peak {k:4.2f} m/s  " + "  ".join(
            f"{p}: {100 * figures[k, p]['reached']:.0f} % / {medians[k, p]:.1f} / {figures[k, p]['min_clearance']:.1f} m"
            f" (coll {figures[k, p]['collisions']}, timeout {figures[k, p]['timeouts']})" for p in planners))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
