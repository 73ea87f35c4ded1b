"""Draw a fault sweep (benchmarks/fault_sweep.sh): for every planner, the share of episodes
reached, and the median and the smallest minimum clearance, at each fault level.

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

from pgoa_drake import bench  # noqa: E402
from pgoa_drake.config import AuvConfig  # noqa: E402

LEVELS = ("none", "noise_2m", "dropout_5pc", "clutter_1pc", "drift_0.5pc", "all")
"""The sweep's levels, in the order benchmarks/fault_sweep.sh runs them."""


def table(sweep: Path) -> dict:
    """{planner: {level: (reached share, median min clearance, smallest min clearance, n)}}."""
    out: dict = {}
    for level in LEVELS:
        rows = bench.read_table(sweep / level / "episodes.csv")
        for planner in sorted({r["planner"] for r in rows}):
            mine = [r for r in rows if r["planner"] == planner]
            clear = np.array([r["min_clearance_m"] for r in mine if r["min_clearance_m"] is not None], float)
            out.setdefault(planner, {})[level] = (
                sum(r["outcome"] == "reached" for r in mine) / len(mine), float(np.median(clear)),
                float(clear.min()), len(mine))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", type=Path)
    ap.add_argument("--out", type=Path, default=Path("docs/img/fault_sweep.png"))
    args = ap.parse_args()
    data = table(args.sweep)
    x = np.arange(len(LEVELS))
    fig, (ax_r, ax_c) = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, (planner, by_level) in enumerate(sorted(data.items())):
        reached = [100 * by_level[lv][0] for lv in LEVELS]
        median = [by_level[lv][1] for lv in LEVELS]
        worst = [by_level[lv][2] for lv in LEVELS]
        line, = ax_r.plot(x + 0.04 * (k - 1.5), reached, "o-", label=planner)
        ax_c.plot(x, median, "o-", color=line.get_color(), label=f"{planner} median")
        ax_c.plot(x, worst, "v--", color=line.get_color(), label=f"{planner} smallest")
    d_s = AuvConfig().safety_distance
    ax_c.axhline(d_s - 2.0, color="k", lw=0.8, ls=":", label="D_s - 2 m")
    for ax, title in ((ax_r, "reached [%]"), (ax_c, "minimum clearance of an episode [m]")):
        ax.set_xticks(x, LEVELS, rotation=20)
        ax.set_title(title)
        ax.grid(alpha=0.3)
    ax_r.legend()
    ax_c.legend(fontsize=7, ncol=2)
    first = bench.read_table(args.sweep / LEVELS[0] / "episodes.csv")
    seeds = sorted({r["seed"] for r in first})
    faults = json.loads((args.sweep / "all" / "faults.json").read_text())
    fig.suptitle(f"simple, dense, vortex x seeds {seeds[0]}-{seeds[-1]} per planner and level; "
                 f"'all' = {faults}", fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    for planner, by_level in sorted(data.items()):
        print(planner, "  ".join(f"{lv}: {100 * v[0]:.0f} % / {v[1]:.1f} / {v[2]:.1f} m (n {v[3]})"
                                 for lv, v in by_level.items()))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
