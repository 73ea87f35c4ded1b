"""Episode metrics (docs/design.md sec 4), from logged arrays. One definition for CLI, bench, tests.

The oracle metrics are added by :func:`pgoa_drake.experiments.simulation.run_episode` through
:func:`pgoa_drake.experiments.oracle.episode_oracle_metrics`: ``oracle_length_m`` (the known-map shortest
path keeping D_s, :mod:`pgoa_drake.experiments.oracle`), ``path_length_ratio``
(:func:`path_length_ratio`) and ``oracle_error`` (None, or the one-line reason the oracle is
undefined, e.g. a start within D_s of an obstacle; the length and ratio are then NaN,
``null`` in ``pgoa run --json``).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from pgoa_drake.planners.pgoa import colreg
from pgoa_drake.vehicle.kinematics import wrap_angle

OUTCOMES = ("reached", "collision", "timeout", "stuck", "out_of_bounds", "running")
"""How an episode ended; ``running``: it has not (the Gymnasium environment's episode so far)."""


def path_length(xy: np.ndarray) -> float:
    """Sum of the lengths of the logged position steps [m]."""
    if len(xy) < 2:
        return 0.0
    return float(np.hypot(*np.diff(xy, axis=0).T).sum())


GRID_CELL_M = 1.0
"""Side of the grid cells of :func:`grid_cost` [m]: the paper's 'unit length'."""


def grid_cost(xy: np.ndarray, cell: float = GRID_CELL_M) -> int:
    """The paper's trajectory cost (Sec 5, Fig. 16) as we read it: the number of distinct
    cells of a square grid of side `cell` that the path passes through.

    The paper divides the map into 'grids of equal size ... according to unit length to
    evaluate the cost of AUV's trajectory' and says no more; we count each cell once, so a
    path that doubles back over its own cells costs less than its length, and a diagonal
    one more (up to sqrt 2 per metre). The path is resampled every cell/8, so a cell whose
    corner it clips by less than that may be missed.
    """
    xy = np.asarray(xy, float)[:, :2]
    if len(xy) == 0:
        return 0
    seg = np.diff(xy, axis=0)
    n = np.maximum(np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / (cell / 8)).astype(np.int64), 1)
    owner = np.repeat(np.arange(len(seg)), n)
    frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    points = np.vstack([xy[owner] + frac[:, None] * seg[owner], xy[-1:]])
    return int(len(np.unique(np.floor(points / cell).astype(np.int64), axis=0)))


def heading_increments(psi: np.ndarray) -> np.ndarray:
    """Wrapped heading change between consecutive samples [rad]."""
    return wrap_angle(np.diff(psi)) if len(psi) > 1 else np.zeros(0)


def aol_rad_per_m(psi: np.ndarray, length: float) -> float:
    """Total turning over path length: the integral of |psi'| dt divided by the length."""
    if length <= 0.0:
        return 0.0
    return float(np.abs(heading_increments(psi)).sum() / length)


def max_abs_heading_rate(t: np.ndarray, psi: np.ndarray) -> float:
    """Largest |d psi / dt| between samples [rad/s]."""
    if len(t) < 2:
        return 0.0
    return float(np.max(np.abs(heading_increments(psi) / np.diff(t))))


def time_in_danger_frac(t: np.ndarray, clearance: np.ndarray, safety_distance: float) -> float:
    """Fraction of the episode's time with clearance < D_s (sample-and-hold over each step)."""
    if len(t) < 2:
        return float(clearance[0] < safety_distance) if len(clearance) else 0.0
    dt = np.diff(t)
    return float(dt[clearance[:-1] < safety_distance].sum() / dt.sum())


def replan_times_ms(replans: np.ndarray, plan_ms: np.ndarray) -> np.ndarray:
    """The plan time of each distinct replan seen in a diagnostics log."""
    if len(replans) == 0:
        return np.zeros(0)
    new = np.flatnonzero(np.diff(replans, prepend=0.0) > 0)
    return plan_ms[new]


def path_length_ratio(path_length_m: float, oracle_length_m: float) -> float:
    """path_length_m / oracle_length_m; NaN when the oracle length is undefined (NaN) or 0.

    At least 1 for a path that kept D_s (the oracle is a lower bound for those); the
    end of a path that did not reach the target counts as it is (no extrapolation).
    """
    if not (oracle_length_m > 0.0):   # also catches NaN
        return float("nan")
    return float(path_length_m / oracle_length_m)


def percentile(values: np.ndarray, q: float) -> float:
    return float(np.percentile(values, q)) if len(values) else 0.0


def sonar_fault_totals(faults: np.ndarray) -> dict:
    """Totals over the pings of a logged ``sonar_faults`` array (N, 5) (rows [ping, lost,
    dropped, clutter, biased_out], :data:`pgoa_drake.sensing.sonar.FAULT_FIELDS`): each ping counted
    once however often the log sampled it, rows before the first ping (-1) left out. A
    ping held between two samples that fell on other pings is not in the log at all."""
    faults = np.asarray(faults, dtype=float).reshape(-1, 5)
    faults = faults[faults[:, 0] >= 0]
    _, first = np.unique(faults[:, 0], return_index=True)
    sums = faults[first, 1:].sum(axis=0)
    return {"pings": int(first.size), "lost": int(sums[0]), "dropped": int(sums[1]),
            "clutter": int(sums[2]), "biased_out": int(sums[3])}


def episode_metrics(t: np.ndarray, state: np.ndarray, clearance: np.ndarray,
                    plan_ms: np.ndarray, *, outcome: str, safety_distance: float,
                    wall_s: float) -> dict:
    """Every non-oracle metric of docs/design.md sec 4 from the logs of one episode.

    `state` is (N, 4) [x, y, psi, u] sampled at `t`; `clearance` (N,) is the distance from the
    AUV centre to the nearest true obstacle boundary; `plan_ms` the per-replan times.
    """
    if outcome not in OUTCOMES:
        raise ValueError(f"unknown outcome '{outcome}' (expected one of {', '.join(OUTCOMES)})")
    length = path_length(state[:, :2])
    finite = clearance[np.isfinite(clearance)]
    return {
        "outcome": outcome,
        "path_length_m": length,
        "grid_cost": grid_cost(state[:, :2]),
        "time_s": float(t[-1] - t[0]) if len(t) else 0.0,
        "min_clearance_m": float(finite.min()) if len(finite) else float("inf"),
        "time_in_danger_frac": time_in_danger_frac(t, clearance, safety_distance),
        "aol_rad_per_m": aol_rad_per_m(state[:, 2], length),
        "max_abs_heading_rate": max_abs_heading_rate(t, state[:, 2]),
        "planner_ms_p50": percentile(plan_ms, 50),
        "planner_ms_p99": percentile(plan_ms, 99),
        "replans": int(len(plan_ms)),
        "wall_s": float(wall_s),
    }


# -- moving obstacles: the closest point of approach of each encounter ---------------------------
@dc.dataclass(frozen=True)
class Encounter:
    """One moving obstacle's pass of the AUV."""

    obstacle: int
    """Index into the scenario's moving_obstacles."""
    cpa_m: float
    """Closest point of approach: the least distance from the AUV's centre to the obstacle's
    true polygon over the episode [m] (the clearance's measure)."""
    t_cpa_s: float
    """When it happened [s]."""
    situation: str = "none"
    """The COLREG situation (:func:`pgoa_drake.planners.pgoa.colreg.encounter_of`, lower case)
    when the obstacle first came within sight of the AUV: 'head_on', 'crossing_starboard',
    'crossing_port', 'overtaking', or 'none' (never within sight, or astern)."""
    rule_side: bool | None = None
    """For 'head_on' and 'crossing_starboard': whether it was passed on the rule's side
    (head-on: the vessel on the AUV's port side at the CPA, Rule 14; crossing from
    starboard: the AUV did not cross ahead of it, :func:`crossed_astern`, Rule 15); else None."""


def encounters(t: np.ndarray, distances: np.ndarray, auv_poses: np.ndarray | None = None,
               vessel_poses: np.ndarray | None = None, sight: float = math.inf) -> list[Encounter]:
    """One :class:`Encounter` per column of `distances` (N, M): the AUV's distance to each
    moving obstacle at the times `t` (N,). With the AUV's poses (N, >= 3) and the obstacles'
    (N, 3 M: x, y, heading each), each gets its COLREG situation when it first came within
    `sight` [m] (the sonar's range) and whether it was passed on the rule's side."""
    out = []
    for j in range(distances.shape[1]):
        k = int(np.argmin(distances[:, j]))
        e = Encounter(j, float(distances[k, j]), float(t[k]))
        if auv_poses is not None and vessel_poses is not None:
            e = _with_rule_side(e, t, distances[:, j], auv_poses, vessel_poses[:, 3 * j:3 * j + 3], k, sight)
        out.append(e)
    return out


def _with_rule_side(e: Encounter, t, distance, auv, vessel, k: int, sight: float) -> Encounter:
    """`e` with its situation at first sight (its true velocity then, from the poses) and
    the side it was passed on: a head-on vessel's side at its CPA (sample `k`), and for one
    crossing from starboard where the AUV crossed its line from first sight on."""
    seen = np.flatnonzero(distance <= sight)
    if not len(seen) or len(t) < 2:
        return e
    i = int(seen[0])
    i1 = min(i + 1, len(t) - 1)
    i0 = i1 - 1
    velocity = (vessel[i1, :2] - vessel[i0, :2]) / max(t[i1] - t[i0], 1e-9)
    situation = colreg.encounter_of(auv[i, :3], vessel[i, :2], velocity, colreg.HEAD_ON_DEG)
    kept = None
    if situation == colreg.Encounter.HEAD_ON:
        bearing = math.atan2(vessel[k, 1] - auv[k, 1], vessel[k, 0] - auv[k, 0]) - auv[k, 2]
        kept = math.sin(bearing) > 0.0                        # the vessel to port: port to port
    elif situation == colreg.Encounter.CROSSING_STARBOARD:
        kept = crossed_astern(auv[i:, :2], vessel[i:])
    return dc.replace(e, situation=situation.name.lower(), rule_side=kept)


def crossed_astern(auv_xy: np.ndarray, vessel_poses: np.ndarray) -> bool:
    """Rule 15's side with a vessel crossing from starboard ("avoid crossing ahead of the
    other vessel"): whether the AUV at `auv_xy` (N, 2), first crossing the vessel's centre
    line (the line along its heading through its centre; `vessel_poses` (N, 3): x, y,
    heading) from the first sample on, crossed it abaft the vessel's beam, i.e. across its wake
    and not its bow. True if it never crossed: it never crossed ahead either. Where the two
    meet does not matter (a CPA still forward of the beam, with the AUV turned away and the
    vessel passing ahead, is astern once the AUV crosses behind)."""
    rel = np.asarray(auv_xy, float) - vessel_poses[:, :2]
    c, s = np.cos(vessel_poses[:, 2]), np.sin(vessel_poses[:, 2])
    along, lateral = rel[:, 0] * c + rel[:, 1] * s, c * rel[:, 1] - s * rel[:, 0]
    crossed = np.flatnonzero((lateral[1:] > 0.0) != (lateral[:-1] > 0.0))
    if not len(crossed):
        return True
    j = int(crossed[0])
    f = lateral[j] / (lateral[j] - lateral[j + 1]) if lateral[j] != lateral[j + 1] else 0.0
    return bool(along[j] + f * (along[j + 1] - along[j]) < 0.0)


def moving_summary(found: list[Encounter], safety_distance: float) -> dict:
    """``moving_encounters``, how many there were (one per moving obstacle); ``moving_cpa_m``,
    the least CPA over them; ``cpa_below_ds``, how many had a CPA below `safety_distance`;
    ``colreg_encounters``, how many were head-on or crossing
    from starboard, and ``colreg_kept``, how many of those were passed on the rule's side."""
    cpa = [e.cpa_m for e in found]
    ruled = [e for e in found if e.rule_side is not None]
    return {"moving_encounters": len(found), "moving_cpa_m": min(cpa) if cpa else float("inf"),
            "cpa_below_ds": sum(c < safety_distance for c in cpa),
            "colreg_encounters": len(ruled), "colreg_kept": sum(bool(e.rule_side) for e in ruled)}


def collision_with(final_clearance: float, found: list[Encounter]) -> str:
    """'moving' if the episode's last sample, a collision, touched a moving obstacle, else
    'static'. The episode ends at its first contact, so the obstacle hit is one whose CPA
    is no more than the clearance at the end."""
    return "moving" if any(e.cpa_m <= final_clearance for e in found) else "static"


# -- was a collision avoidable when the obstacle was first seen? ----------------------------------
def first_sighting(ranges: np.ndarray, ping_poses: np.ndarray, offsets: np.ndarray, polygon,
                   tolerance: float = 2.0) -> int | None:
    """Index of the first sample whose ping has a return within `tolerance` [m] of `polygon`
    (shapely), or None: `ranges` (N, n_beams; 0 = no return) and `ping_poses` (N, >= 3: the
    pose each ping was taken from) as logged, `offsets` the beam angles."""
    import shapely

    hit = ranges > 0.0
    rows = np.flatnonzero(hit.any(axis=1))
    if not len(rows):
        return None
    # Only the pings whose returns change need looking at (a ping is held for several samples).
    changed = np.ones(len(rows), bool)
    changed[1:] = np.any(ranges[rows[1:]] != ranges[rows[:-1]], axis=1)
    for i in rows[changed]:
        a = ping_poses[i, 2] + offsets[hit[i]]
        r = ranges[i, hit[i]]
        pts = shapely.points(ping_poses[i, 0] + r * np.cos(a), ping_poses[i, 1] + r * np.sin(a))
        if (shapely.distance(polygon, pts) <= tolerance).any():
            return int(i)
    return None


def avoidable_from(pose, turn_radius: float, reach: float, polygon, body_radius: float,
                   n_points: int = 64) -> bool:
    """Whether the vehicle at `pose` (x, y, psi) could still miss `polygon` by `body_radius`:
    a hard turn either way at `turn_radius` until its heading is reversed, or `reach` metres
    straight on. A vehicle that cannot stop and turns no tighter than `turn_radius` has no
    other way out, so False means the collision was unavoidable from there."""
    import shapely

    x, y, psi = (float(v) for v in pose[:3])
    body = polygon.buffer(body_radius)
    theta = np.linspace(0.0, np.pi, n_points)
    ways = [np.column_stack([x + np.linspace(0.0, reach, n_points) * np.cos(psi),
                             y + np.linspace(0.0, reach, n_points) * np.sin(psi)])]
    for side in (1.0, -1.0):
        cx, cy = x - side * turn_radius * np.sin(psi), y + side * turn_radius * np.cos(psi)
        start = psi - side * 0.5 * np.pi               # the angle of the vehicle seen from the centre
        ways.append(np.column_stack([cx + turn_radius * np.cos(start + side * theta),
                                     cy + turn_radius * np.sin(start + side * theta)]))
    return any(not shapely.LineString(w).intersects(body) for w in ways)


def collision_when_seen(ranges: np.ndarray, ping_poses: np.ndarray, offsets: np.ndarray, polygons,
                        position, *, turn_radius: float, reach: float, body_radius: float) -> dict:
    """For an episode that ended in a collision at `position`: how far off the obstacle hit
    was when the sonar first saw it (``collision_first_seen_m``, NaN if never seen) and
    whether the collision was unavoidable from there (``collision_unavoidable``: no hard turn
    nor the straight way missed it, :func:`avoidable_from`; True if it was never seen)."""
    import shapely

    hit = min(polygons, key=lambda p: p.distance(shapely.Point(position)))
    i = first_sighting(ranges, ping_poses, offsets, hit)
    if i is None:
        return {"collision_first_seen_m": float("nan"), "collision_unavoidable": True}
    pose = ping_poses[i]
    return {"collision_first_seen_m": float(hit.distance(shapely.Point(pose[0], pose[1]))),
            "collision_unavoidable": not avoidable_from(pose, turn_radius, reach, hit, body_radius)}
