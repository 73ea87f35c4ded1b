"""Trajectory figures in the style of the paper's Fig. 13-15."""

from __future__ import annotations

import numpy as np

from pgoa_drake.sensing import sonar
from pgoa_drake.world import currents
from pgoa_drake.world.moving import to_world
from pgoa_drake.experiments.signals import Guidance, MissionStatus, PlannerDiagnostics, log_view

MODE_COLOURS = {"CRUISE": "tab:blue", "APPROACH": "tab:olive", "AVOID": "tab:green", "GAP": "gold",
                "DETOUR": "tab:brown", "FOLLOW_WALL": "magenta", "BACKTRACK": "crimson", "ROUTE": "navy",
                "GIVE_WAY": "darkorange"}
"""Path colour of each PGOA mode (:class:`~pgoa_drake.planners.pgoa.modes.Mode`)."""


def _path_by_mode(ax, xy: np.ndarray, modes: np.ndarray, label: str | None) -> None:
    """The path, each step coloured by the PGOA mode of the replan it follows."""
    from matplotlib.collections import LineCollection

    from pgoa_drake.planners.pgoa.modes import Mode

    codes = np.asarray(modes, int)
    segments = np.stack([xy[:-1], xy[1:]], axis=1)
    names = [Mode(c).name if c in Mode._value2member_map_ else "CRUISE" for c in codes[:-1]]
    ax.add_collection(LineCollection(segments, colors=[MODE_COLOURS[n] for n in names], linewidths=2.2,
                                     zorder=3.5))
    for mode in Mode:
        if mode.name in names:
            ax.plot([], [], color=MODE_COLOURS[mode.name], linewidth=1.8,
                    label=f"{label + ': ' if label else 'path, '}{mode.name.lower()}")


def sonar_hits(log: dict, sonar_config, every: int = 5) -> np.ndarray:
    """World points of the logged sonar returns, every `every`-th ping, shape (M, 2)."""
    offsets = sonar.beam_offsets(sonar_config)
    rows = range(0, len(log["t"]), every)
    pts = [sonar.beam_points(log["ranges"][i], log["ping_state"][i, :3], offsets) for i in rows]
    if not pts:
        return np.zeros((0, 2))
    pts = np.concatenate(pts)
    return pts[np.isfinite(pts[:, 0])]


def perceived_boundaries(log: dict, scenario, every_s: float = 5.0):
    """(hulls, boundaries): the convex hulls and Bezier boundaries of what the sonar saw,
    recomputed with :func:`pgoa_drake.perception.perceive` from the logged pings every
    `every_s` seconds (so nothing extra has to be logged)."""
    from pgoa_drake.perception import perceive

    t = log["t"]
    step = max(1, int(round(every_s / max(t[1] - t[0], 1e-9)))) if len(t) > 1 else 1
    hulls, boundaries = [], []
    for i in range(0, len(t), step):
        p = perceive(log["ranges"][i], log["ping_state"][i, :3], scenario.sonar, scenario.perception)
        for ob in p.obstacles:
            if len(ob.hull) >= 3:
                hulls.append(np.vstack([ob.hull, ob.hull[:1]]))
            boundaries.append(ob.boundary)
    return hulls, boundaries


MOVING_MARK_S = 60.0
"""Moving obstacles (and the AUV) are drawn where they are every this many seconds [s]."""


def _draw_moving(ax, episode, every_s: float = MOVING_MARK_S) -> None:
    """Each moving obstacle's track, its outline every `every_s` seconds marked with the
    time, the AUV's position at the same times, and each encounter's closest approach."""
    log, world = episode.log, episode.world
    t = log["t"]
    marks = np.searchsorted(t, np.arange(0.0, t[-1] + 1e-9, every_s))
    marks = marks[marks < len(t)]
    xy = log["state"][:, :2]
    ax.scatter(xy[marks, 0], xy[marks, 1], s=12, color="tab:blue", zorder=5)
    poses = log["moving_obstacles"].reshape(len(t), -1, 3)
    for j, body in enumerate(world.moving):
        track = poses[:, j]
        ax.plot(track[:, 0], track[:, 1], color="tab:brown", linewidth=0.8, linestyle=":", zorder=2,
                label="moving obstacle (every %g s)" % every_s if j == 0 else None)
        outline = np.asarray(body.polygon.exterior.coords)[:-1]
        for k in marks:
            shape = to_world(outline, track[k])
            ax.fill(shape[:, 0], shape[:, 1], color="tab:brown", alpha=0.55, zorder=2)
            ax.annotate(f"{t[k]:.0f}", track[k, :2], fontsize=6, color="tab:brown", zorder=6,
                        xytext=(3, 3), textcoords="offset points")
    for e in getattr(episode, "encounters", []):
        k = int(np.searchsorted(t, e.t_cpa_s))
        ax.plot(*xy[min(k, len(t) - 1)], marker="x", color="tab:red", markersize=7, zorder=6,
                label="closest approach" if e.obstacle == 0 else None)
        ax.annotate(f"CPA {e.cpa_m:.0f} m", xy[min(k, len(t) - 1)], fontsize=7, color="tab:red", zorder=6,
                    xytext=(5, -10), textcoords="offset points")


def episode_extent(episodes, margin: float = 100.0) -> tuple[float, float, float, float]:
    """A square (xmin, ymin, xmax, ymax) holding every episode's path, start and targets
    with `margin`, clipped to the first episode's world bounds."""
    pts = []
    for ep in episodes:
        pts.append(ep.log["state"][:, :2])
        pts.append(np.array([ep.scenario.start.position] + [w.position for w in ep.scenario.mission], float))
    pts = np.vstack(pts)
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    bx0, by0, bx1, by1 = episodes[0].scenario.world.bounds
    return (max(bx0, centre[0] - half), max(by0, centre[1] - half),
            min(bx1, centre[0] + half), min(by1, centre[1] + half))


def plot_episode(episode, path=None, ax=None, *, show_sonar: bool = True,
                 show_perception: bool = True, label: str | None = None, extent=None,
                 format: str | None = None):
    """Draw obstacles, the path (PGOA's coloured by its mode), start, targets and sonar
    detections; save to `path` (a file name or an open binary file) if given, in `format`
    (e.g. 'png'; default: from the file name's extension).

    `extent` (xmin, ymin, xmax, ymax) zooms in; the default is the world's bounds.
    With `show_perception`, the detected convex hulls (red) and smoothed boundaries (blue)
    of Sec 3.4, Fig. 6 are drawn every 5 s. Returns the matplotlib Axes. Detected
    'detect' waypoints are drawn green, as in Fig. 14.
    """
    import matplotlib

    if ax is None and path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(7, 7))
    scenario, log = episode.scenario, episode.log
    for poly in episode.world.polygons:
        x, y = poly.exterior.xy
        ax.fill(x, y, color="0.55", edgecolor="0.3", linewidth=0.8, zorder=1)
    if show_sonar:
        hits = sonar_hits(log, scenario.sonar)
        if len(hits):
            ax.scatter(hits[:, 0], hits[:, 1], s=1.5, color="tab:purple", alpha=0.5,
                       label="sonar returns", zorder=2)
    if show_perception:
        hulls, boundaries = perceived_boundaries(log, scenario)
        for i, h in enumerate(hulls):
            ax.plot(h[:, 0], h[:, 1], color="tab:red", linewidth=0.6, alpha=0.7, zorder=2,
                    label="detected hull" if i == 0 else None)
        for i, b in enumerate(boundaries):
            ax.plot(b[:, 0], b[:, 1], color="tab:cyan", linewidth=0.9, zorder=2,
                    label="Bezier boundary" if i == 0 else None)
    pred = log.get("predicted_path")
    if pred is not None and np.isfinite(pred).any():
        pts = pred.reshape(len(pred), -1, 2).reshape(-1, 2)
        pts = pts[np.isfinite(pts[:, 0])]
        ax.scatter(pts[:, 0], pts[:, 1], s=4, color="tab:orange", alpha=0.6, zorder=3,
                   label="predicted trajectory")
        guidance = log_view(Guidance, log, "guidance")
        guide = np.column_stack([guidance.px, guidance.py])[guidance.mode > 0]
        ax.scatter(guide[::10, 0], guide[::10, 1], s=10, facecolors="none", edgecolors="tab:pink",
                   zorder=3, label="guidance points")
    oracle_path = getattr(episode, "oracle", None)
    if oracle_path is not None:
        ax.plot(oracle_path.points[:, 0], oracle_path.points[:, 1], color="k", linestyle="--",
                linewidth=1.0, zorder=3, label=f"oracle ({oracle_path.length:.0f} m, D_s clear)")
    xy = log["state"][:, :2]
    if str(episode.metrics.get("planner", "")).startswith("pgoa"):
        _path_by_mode(ax, xy, log_view(PlannerDiagnostics, log, "planner_diagnostics").mode, label)
    else:
        ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", linewidth=1.6,
                label=label or f"path ({episode.metrics['planner']})", zorder=3)
    if episode.world.moving and "moving_obstacles" in log:
        _draw_moving(ax, episode)
    ax.plot(*scenario.start.position, marker="o", color="k", markersize=6, linestyle="none",
            label="start", zorder=4)
    done = int(MissionStatus(log["mission_status"][-1]).index)
    for i, wp in enumerate(scenario.mission):
        colour = "tab:green" if i < done else "tab:red"
        ax.add_patch(plt.Circle(wp.position, max(wp.radius, 10.0), color=colour, zorder=4))
    ax.plot([], [], marker="o", color="tab:red", linestyle="none", label="target (green: done)")
    ax.set_aspect("equal")
    xmin, ymin, xmax, ymax = scenario.world.bounds if extent is None else extent
    if scenario.current:
        gx, gy = np.meshgrid(np.linspace(xmin, xmax, 16)[1:-1], np.linspace(ymin, ymax, 16)[1:-1])
        t_mid = 0.5 * float(log["t"][-1])
        v = currents.water_velocity(scenario.current, np.stack([gx, gy], axis=-1), t_mid)
        ax.quiver(gx, gy, v[..., 0], v[..., 1], color="tab:purple", alpha=0.45, width=0.003, zorder=0,
                  label=f"current at t = {t_mid:.0f} s (peak {np.hypot(v[..., 0], v[..., 1]).max():.2f} m/s)")
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    m = episode.metrics
    ax.set_title(f"{m['scenario']} - {m['planner']}: {m['outcome']}, "
                 f"{m['path_length_m']:.0f} m, {m['time_s']:.0f} s", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    if own and path is not None:
        fig.tight_layout()
        fig.savefig(path, dpi=120, format=format)
        plt.close(fig)
    return ax
