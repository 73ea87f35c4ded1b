"""Paper-style figures: trajectories side by side (Fig. 13-15) and planner costs (Fig. 16).

``pgoa figures --out DIR [--seed N]`` runs PGOA, APF and PSO once in each paper scenario
(same map and sonar noise seed for all three) and writes

- ``DIR/fig_<kind>.png``: one row of subplots, one per planner (Fig. 13-15 style);
- ``DIR/fig_cost.png``: a grouped bar chart of each planner's cost in each environment
  (Fig. 16), where the cost is the **path length in metres**; a bar of an episode that did
  not reach its target is hatched and labelled with its outcome;
- ``DIR/costs.csv``: kind, planner, seed, outcome, path_length_m, time_s, min_clearance_m;
- ``DIR/README.md``: the figures with their captions.

The vortex figure uses the paper's layout (the ``--seed`` only seeds the sonar noise
there); the convex scenarios regenerate their random obstacles from the seed.
"""

from __future__ import annotations

import csv
from pathlib import Path

KIND_TITLES = {"simple": "simple convex (Sec 5.1, Fig. 13)", "vortex": "vortex (Sec 5.2, Fig. 14)",
               "dense": "dense convex (Sec 5.3, Fig. 15)"}


def run_episodes(kinds, planners, seed: int, duration: float | None, directory: Path) -> dict:
    """(kind, planner) -> Episode, run in this process (a few episodes: no pool needed)."""
    from pgoa_drake.experiments.bench import KINDS
    from pgoa_drake.experiments.scenario import load_scenario, with_overrides
    from pgoa_drake.experiments.families import generate
    from pgoa_drake.experiments.simulation import run_episode

    episodes = {}
    for kind in kinds:
        for planner in planners:
            if kind in KINDS:
                scenario = load_scenario(directory / KINDS[kind], seed=seed, planner=planner)
            else:
                scenario = with_overrides(generate(kind, seed), planner=planner)
            if duration is not None:
                scenario = with_overrides(scenario, duration=duration)
            episodes[kind, planner] = run_episode(scenario)
    return episodes


def trajectory_figure(episodes: dict, kind: str, planners, path: Path) -> None:
    """1 x len(planners) subplots of one scenario."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pgoa_drake.visualisation.plotting import episode_extent, plot_episode

    extent = episode_extent([episodes[kind, p] for p in planners])   # one zoom for every panel
    fig, axes = plt.subplots(1, len(planners), figsize=(6 * len(planners), 6.2), squeeze=False)
    for ax, planner in zip(axes[0], planners):
        plot_episode(episodes[kind, planner], ax=ax, show_perception=False, extent=extent)
        ax.legend(loc="upper left", fontsize=6)
    fig.suptitle(f"{KIND_TITLES.get(kind, kind)}: {', '.join(p.upper() for p in planners)}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


COSTS = (("path_length_m", "path length [m]"), ("grid_cost", "grid cost [1 m cells visited]"))
"""The two costs of Fig. 16: path length, and the paper's grid cost as we read it
(:func:`pgoa_drake.experiments.metrics.grid_cost`)."""


def _bars(ax, kinds, planners, value, *, ylabel: str) -> None:
    """Grouped bars; value(kind, planner) -> (height, error or None, label, hatched)."""
    import numpy as np

    width = 0.8 / len(planners)
    x = np.arange(len(kinds))
    for j, planner in enumerate(planners):
        for i, kind in enumerate(kinds):
            height, err, text, hatched = value(kind, planner)
            height = 0.0 if height != height else height   # NaN: nothing reached
            bar = ax.bar(x[i] + (j - (len(planners) - 1) / 2) * width, height, width, yerr=err,
                         capsize=2, color=f"C{j}", hatch="//" if hatched else None, edgecolor="k",
                         label=planner.upper() if i == 0 else None)
            ax.bar_label(bar, labels=[text], fontsize=6.5, padding=2)
    ax.set_xticks(x, [KIND_TITLES.get(k, k).split(" (")[0] for k in kinds])
    ax.set_ylabel(ylabel)
    ax.margins(y=0.15)


def cost_figure(episodes: dict, kinds, planners, path: Path) -> None:
    """Fig. 16 for one seed: path length and grid cost of each planner in each environment;
    hatched: the target was not reached (its outcome is printed over the bar)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(COSTS), figsize=(2 * (2.2 + 2.2 * len(kinds)), 4.5))
    for ax, (key, ylabel) in zip(axes, COSTS):
        def value(kind, planner, key=key):
            m = episodes[kind, planner].metrics
            ok = m["outcome"] == "reached"
            return m[key], None, f"{m[key]:.0f}" + ("" if ok else f"\n{m['outcome']}"), not ok
        _bars(ax, kinds, planners, value, ylabel=ylabel)
    axes[0].legend()
    fig.suptitle("Planner cost per environment (one seed); hatched: target not reached", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def bench_cost_figure(summary: list[dict], path: Path) -> None:
    """Fig. 16 over a bench (``summary.csv`` of ``pgoa bench``): the mean path length and
    grid cost over the episodes that reached the target, with 95 % intervals, and each
    planner's success rate over its bar; hatched below 50 % success."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    order = {k: i for i, k in enumerate(KIND_TITLES)}
    kinds = sorted({s["kind"] for s in summary}, key=lambda k: order.get(k, len(order)))
    planners = sorted({s["planner"] for s in summary}, key=lambda p: (p != "pgoa", p))
    cell = {(s["kind"], s["planner"]): s for s in summary}
    ns = sorted({s["n"] for s in summary})
    seeds = f"{ns[0]} seeds each" if len(ns) == 1 else f"{ns[0]}-{ns[-1]} seeds per planner"
    fig, axes = plt.subplots(1, len(COSTS), figsize=(2 * (2.2 + 2.2 * len(kinds)), 4.5))
    for ax, (key, ylabel) in zip(axes, COSTS):
        def value(kind, planner, key=key):
            s = cell.get((kind, planner))
            if s is None:
                return float("nan"), None, "", False
            mean, ci = (float("nan") if v is None else v for v in (s[f"{key}_mean"], s[f"{key}_ci95"]))
            text = f"{s['success_rate']:.0%}"
            return mean, None if ci != ci else ci, text, s["success_rate"] < 0.5
        _bars(ax, kinds, planners, value, ylabel=f"mean {ylabel}, reached episodes")
    axes[0].legend()
    fig.suptitle(f"Planner cost per environment, {seeds} (mean and 95 % interval over the "
                 "episodes that reached the target; success rate over each bar; hatched: < 50 %)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def make_figures(out, *, kinds=("simple", "vortex", "dense"), planners=("pgoa", "apf", "pso"),
                 seed: int = 1, duration: float | None = None, scenarios=None,
                 bench_dir=None) -> list[Path]:
    """Run the episodes and write the figures, costs.csv and README.md; returns the paths.
    With `bench_dir` (a ``pgoa bench --out`` directory) also ``fig_cost_bench.png`` from
    its summary.csv, over the rows of `kinds`."""
    from pgoa_drake.experiments.bench import KINDS, BenchError, read_table, scenarios_dir

    summary = None
    if bench_dir is not None:   # read before the episodes run: a bad directory fails at once
        try:
            summary = read_table(Path(bench_dir) / "summary.csv")
        except OSError as e:
            raise BenchError(f"--bench: {Path(bench_dir) / 'summary.csv'}: {e.strerror or e}") from None
        if not summary or "grid_cost_mean" not in summary[0]:
            raise BenchError(f"--bench: {Path(bench_dir) / 'summary.csv'}: no rows with grid_cost_mean "
                             "(written by an older pgoa bench?)")
        # Fig. 16 is of the figure's environments; a bench of more kinds adds no bars.
        summary = [s for s in summary if s["kind"] in kinds]
        if not summary:
            raise BenchError(f"--bench: {Path(bench_dir) / 'summary.csv'}: no rows of the kinds "
                             f"{', '.join(kinds)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    kinds, planners = list(kinds), list(planners)
    directory = scenarios_dir(scenarios) if any(k in KINDS for k in kinds) else None
    episodes = run_episodes(kinds, planners, seed, duration, directory)
    written = []
    readme = ["# PGOA, APF and PSO in the paper's scenarios", "",
              f"`pgoa figures --seed {seed}`" + (f" `--duration {duration:g}`" if duration else "")
              + ": every planner on the same map and sonar-noise seed.", ""]
    for kind in kinds:
        p = out / f"fig_{kind}.png"
        trajectory_figure(episodes, kind, planners, p)
        written.append(p)
        readme += [f"![{kind}]({p.name})", "",
                   f"*{KIND_TITLES.get(kind, kind)}: trajectories of "
                   f"{', '.join(x.upper() for x in planners)} side by side (path blue, sonar "
                   "returns purple, known-map oracle path dashed).*", ""]
    p = out / "fig_cost.png"
    cost_figure(episodes, kinds, planners, p)
    written.append(p)
    readme += [f"![cost]({p.name})", "",
               "*Fig. 16 style: the cost of each planner in each environment, two ways: the "
               "**path length** in metres (start to the end of the episode), and the paper's "
               "**grid cost** as we read it, the number of distinct 1 m grid cells the path "
               "passes through (Sec 5 only says the map is divided into unit grids to evaluate "
               "the trajectory's cost). Hatched bars did not reach the target (their outcome "
               "is printed above the bar).*", ""]
    if summary is not None:
        p = out / "fig_cost_bench.png"
        bench_cost_figure(summary, p)
        written.append(p)
        ns = sorted({r["n"] for r in summary})
        seeds = f"{ns[0]}" if len(ns) == 1 else f"{ns[0]}-{ns[-1]}"
        readme += [f"![cost over {seeds} seeds]({p.name})", "",
                   f"*Fig. 16 over a bench of {seeds} seeds per environment and planner (`{bench_dir}`): the mean "
                   "path length and grid cost over the episodes that reached the target, with "
                   "95 % intervals; each bar is labelled with the planner's success rate.*", ""]
    p = out / "costs.csv"
    cols = ("kind", "planner", "seed", "outcome", "path_length_m", "grid_cost", "time_s", "min_clearance_m")
    with open(p, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for (kind, planner), ep in episodes.items():
            m = ep.metrics
            w.writerow([kind, planner, m["seed"], m["outcome"], repr(m["path_length_m"]),
                        m["grid_cost"], repr(m["time_s"]), repr(m["min_clearance_m"])])
    written.append(p)
    readme += ["| kind | planner | outcome | path length m | grid cost | time s |",
               "|---|---|---|---|---|---|"]
    readme += [f"| {k} | {pl} | {ep.metrics['outcome']} | {ep.metrics['path_length_m']:.0f} "
               f"| {ep.metrics['grid_cost']} | {ep.metrics['time_s']:.0f} |"
               for (k, pl), ep in episodes.items()]
    p = out / "README.md"
    p.write_text("\n".join(readme) + "\n")
    written.append(p)
    return written
