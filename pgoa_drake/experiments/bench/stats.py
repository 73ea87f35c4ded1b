"""The bench's statistics: the per-(kind, planner) summary, t-intervals, worker memory."""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable

import numpy as np

OUTCOMES = ("reached", "collision", "timeout", "stuck")
"""Outcomes with their own rate column; any other (e.g. out_of_bounds) counts as 'other'."""
FAILED_OUTCOMES = ("error", "worker_died")
"""Episodes that gave no result: they raised, ran over their wall-time limit, or their
worker died; counted in ``error_rate`` and left out of every mean."""

MEAN_METRICS = {
    # metric: which episodes it is averaged over
    "path_length_m": "reached",
    "path_length_ratio": "reached",
    "grid_cost": "reached",
    "min_clearance_m": "all",
    "time_in_danger_frac": "all",
    "aol_rad_per_m": "all",
}
"""Path length and its ratio to the oracle are averaged over the episodes that reached
the target (a path cut short by a collision or timeout is not comparable); clearance,
time in danger and AOL over every episode that ran (outcome not in FAILED_OUTCOMES)."""


# Two-sided 95% Student t critical values t_{0.975, df}, df = 1..30.
_T975 = (12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
         2.2010, 2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
         2.0796, 2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423)


def t975(df: int) -> float:
    """t_{0.975} with `df` degrees of freedom: a table to 30, then the Cornish-Fisher
    expansion about z = 1.95996 (error < 1e-4 for df > 30)."""
    if df < 1:
        return math.nan
    if df <= 30:
        return _T975[df - 1]
    z = 1.959964
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def mean_ci(values: Iterable[float]) -> tuple[float, float, int]:
    """(mean, half-width of the 95% t-interval, n) over the finite values.

    The half-width is t_{0.975, n-1} * s / sqrt(n) with s the sample standard deviation;
    NaN for n < 2 (mean NaN for n = 0)."""
    xs = [float(v) for v in values if _finite(v)]
    n = len(xs)
    if n == 0:
        return math.nan, math.nan, 0
    m = statistics.fmean(xs)
    if n < 2:
        return m, math.nan, 1
    return m, t975(n - 1) * statistics.stdev(xs) / math.sqrt(n), n


def _finite(v) -> bool:
    try:
        return v is not None and v != "" and math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _median(values) -> float:
    xs = [float(v) for v in values if _finite(v)]
    return statistics.median(xs) if xs else math.nan


def _max(values) -> float:
    xs = [float(v) for v in values if _finite(v)]
    return max(xs) if xs else math.nan


def episode_figures(rows: list[dict], clearance_floor: float) -> dict:
    """The figures a target is checked on, over the episode rows `rows` (as read back by
    ``read_table``): n, the share reached, collisions, timeouts, other outcomes, the
    smallest minimum clearance, how many episodes came closer than `clearance_floor` [m],
    and the median and 95th percentile of the path ratio over those that reached (with
    the ratios themselves)."""
    ratios = [float(r["path_length_ratio"]) for r in rows
              if r["outcome"] == "reached" and _finite(r["path_length_ratio"])]
    clear = [float(r["min_clearance_m"]) for r in rows if _finite(r["min_clearance_m"])]
    count = {o: sum(r["outcome"] == o for r in rows) for o in ("reached", "collision", "timeout")}
    return dict(n=len(rows), reached=count["reached"] / len(rows) if rows else math.nan,
                collisions=count["collision"], timeouts=count["timeout"], other=len(rows) - sum(count.values()),
                min_clearance=min(clear) if clear else math.nan,
                below=sum(c < clearance_floor for c in clear),
                median=statistics.median(ratios) if ratios else math.nan,
                p95=float(np.percentile(ratios, 95)) if ratios else math.nan, ratios=ratios)


def encounter_count(row: dict) -> int:
    """How many moving obstacles the episode `row` met (its ``moving_encounters``; a table
    from before that column counts one for an episode with a finite CPA)."""
    n = row.get("moving_encounters")
    if n is not None:
        return int(n)
    return 1 if _finite(row.get("moving_cpa_m")) else 0


def encounter_figures(rows: list[dict]) -> dict:
    """The figures the vessel targets (issue 14) are checked on, over the episode rows `rows`:
    n, the share reached, collisions (``with_vessel``: those with a moving obstacle),
    encounters, how many passed closer than D_s (``below``), the least CPA [m], and the
    encounters the COLREG rules give a side for (``ruled``) and those passed on it (``kept``)."""
    n = len(rows)
    cpas = [float(r["moving_cpa_m"]) for r in rows if _finite(r.get("moving_cpa_m"))]
    return {"n": n, "reached": sum(r["outcome"] == "reached" for r in rows) / n if n else math.nan,
            "collisions": sum(r["outcome"] == "collision" for r in rows),
            "with_vessel": sum(r["outcome"] == "collision" and r.get("collision_with") == "moving" for r in rows),
            "encounters": sum(encounter_count(r) for r in rows),
            "below": sum(int(r.get("cpa_below_ds") or 0) for r in rows),
            "least_cpa": min(cpas) if cpas else math.inf,
            "ruled": sum(int(r.get("colreg_encounters") or 0) for r in rows),
            "kept": sum(int(r.get("colreg_kept") or 0) for r in rows)}


def summarise(rows: list[dict]) -> list[dict]:
    """One summary row per (kind, planner), in sorted order.

    - ``n``; ``success_rate`` (outcome reached), ``collision_rate``, ``timeout_rate``,
      ``stuck_rate``, ``other_rate`` (any other outcome, e.g. out_of_bounds) and
      ``error_rate`` (outcome in :data:`FAILED_OUTCOMES`), as fractions of n.
    - For each metric of :data:`MEAN_METRICS`: ``<m>_mean``, ``<m>_ci95`` (half-width of
      the 95% Student t-interval, :func:`mean_ci`) and ``<m>_n`` (episodes averaged).
    - ``planner_ms_p50``: median over episodes of each episode's p50; ``planner_ms_p99``:
      median over episodes of each episode's p99; ``planner_ms_p99_max``: their maximum.
    - ``wall_s_mean``: mean wall time per episode.
    """
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["kind"], r["planner"]), []).append(r)
    out = []
    for (kind, planner), rs in sorted(groups.items()):
        n = len(rs)
        s = {"kind": kind, "planner": planner, "n": n}
        known = set(OUTCOMES) | set(FAILED_OUTCOMES)
        s["success_rate"] = sum(r["outcome"] == "reached" for r in rs) / n
        for o in OUTCOMES[1:]:
            s[f"{o}_rate"] = sum(r["outcome"] == o for r in rs) / n
        s["other_rate"] = sum(r["outcome"] not in known for r in rs) / n
        s["error_rate"] = sum(r["outcome"] in FAILED_OUTCOMES for r in rs) / n
        ran = [r for r in rs if r["outcome"] not in FAILED_OUTCOMES]
        reached = [r for r in rs if r["outcome"] == "reached"]
        for m, over in MEAN_METRICS.items():
            mean, ci, k = mean_ci(r.get(m) for r in (reached if over == "reached" else ran))
            s[f"{m}_mean"], s[f"{m}_ci95"], s[f"{m}_n"] = mean, ci, k
        s["planner_ms_p50"] = _median(r.get("planner_ms_p50") for r in ran)
        s["planner_ms_p99"] = _median(r.get("planner_ms_p99") for r in ran)
        s["planner_ms_p99_max"] = _max(r.get("planner_ms_p99") for r in ran)
        s["wall_s_mean"] = mean_ci(r.get("wall_s") for r in ran)[0]
        out.append(s)
    return out


def memory_growth(rows: list[dict]) -> dict:
    """Worker memory over a bench: the number of workers, the most episodes one ran, the
    largest resident memory after a first episode [MB] and the largest growth since it [MB]."""
    rows = [r for r in rows if r.get("worker_pid") is not None]
    if not rows:
        return dict(workers=0, max_episodes=0, first_rss_mb=float("nan"), max_growth_mb=float("nan"))
    return dict(workers=len({r["worker_pid"] for r in rows}),
                max_episodes=max(r["worker_episode"] for r in rows),
                first_rss_mb=max(r["worker_rss_mb"] - r["worker_rss_growth_mb"] for r in rows),
                max_growth_mb=max(r["worker_rss_growth_mb"] for r in rows))
