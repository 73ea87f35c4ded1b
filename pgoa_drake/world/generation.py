"""Obstacle geometry from scenario specs: polygons, buffered walls, the vortex, random fields.

Random convex fields follow docs/design.md sec 3: obstacles are placed about the start-target
line so that the straight line is blocked (the first ``blocking`` obstacles straddle it),
start and target stay clear, and neighbours keep ``min_gap`` between them so a gap is
never closed by accident (an overlap would make a concave trap the scenario did not ask
for).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon


class GenerationError(ValueError):
    """The random-obstacle spec cannot be satisfied."""


def polygon_from_vertices(vertices) -> Polygon:
    return Polygon(np.asarray(vertices, dtype=float))


def wall_polygon(points, thickness: float) -> Polygon:
    """A wall: the polyline `points` buffered to `thickness` with square ends."""
    return LineString(np.asarray(points, dtype=float)).buffer(
        0.5 * thickness, cap_style="flat", join_style="mitre", mitre_limit=4.0)


def spiral_centreline(centre, inner_radius: float, pitch: float, turns: float,
                      mouth_deg: float, clockwise: bool, step_deg: float = 4.0) -> np.ndarray:
    """Archimedean spiral r = inner_radius + pitch * theta / 2 pi, theta in [0, 2 pi turns].

    The outer end (the vortex mouth) points along `mouth_deg` from the centre. Followed
    from the mouth inward the wall turns clockwise (counter-clockwise if `clockwise`,
    i.e. the spiral itself, traced outward, turns the named way).
    """
    sweep = 2.0 * math.pi * turns
    theta = np.linspace(0.0, sweep, max(8, int(math.degrees(sweep) / step_deg) + 1))
    r = inner_radius + pitch * theta / (2.0 * math.pi)
    sign = -1.0 if clockwise else 1.0
    angle = math.radians(mouth_deg) - sign * (sweep - theta)
    return np.column_stack([centre[0] + r * np.cos(angle), centre[1] + r * np.sin(angle)])


def vortex_polygon(centre, inner_radius, pitch, turns, thickness, mouth_deg, clockwise) -> Polygon:
    """The concave trap of Sec 3.1(2) / 5.2: a spiral wall of the given thickness."""
    line = spiral_centreline(centre, inner_radius, pitch, turns, mouth_deg, clockwise)
    return wall_polygon(line, thickness)


def random_convex_polygon(rng: np.random.Generator, centre, radius: float,
                          n_vertices: int) -> np.ndarray:
    """A convex polygon: the hull of `n_vertices` points at 0.75-1.0 x radius about centre."""
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, n_vertices))
    radii = radius * rng.uniform(0.75, 1.0, n_vertices)
    pts = np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])
    hull = shapely.convex_hull(shapely.multipoints(pts))
    return np.asarray(hull.exterior.coords)[:-1]


def random_convex_field(rng: np.random.Generator, count: int, size_range, start, target,
                        bounds, *, blocking: int, min_gap: float, keep_clear: float,
                        spread: float, vertices_range=(5, 9), existing=(),
                        max_attempts: int = 20000) -> list[np.ndarray]:
    """`count` convex obstacles about the segment start-target (docs/design.md sec 3).

    The first `blocking` straddle the segment (their centre lies within 0.5 x radius of it,
    and a candidate the segment misses is drawn again); the rest
    are spread up to `spread` metres either side. Each keeps `min_gap` from the others and
    from `existing` polygons, `keep_clear` from start and target, and stays inside `bounds`.
    """
    start, target = np.asarray(start, float), np.asarray(target, float)
    axis = target - start
    length = float(np.hypot(*axis))
    if length == 0.0:
        raise GenerationError("start and target coincide")
    along, normal = axis / length, np.array([-axis[1], axis[0]]) / length
    xmin, ymin, xmax, ymax = bounds
    placed: list[Polygon] = list(existing)
    segment = LineString([start, target])
    out: list[np.ndarray] = []
    for _ in range(max_attempts):
        if len(out) == count:
            return out
        radius = rng.uniform(*size_range)
        if len(out) < blocking:
            offset = rng.uniform(-0.5, 0.5) * radius
        else:
            offset = rng.uniform(-spread, spread)
        f = rng.uniform(0.0, 1.0)
        centre = start + f * length * along + offset * normal
        if (np.hypot(*(centre - start)) < keep_clear + radius
                or np.hypot(*(centre - target)) < keep_clear + radius
                or not (xmin + radius <= centre[0] <= xmax - radius
                        and ymin + radius <= centre[1] <= ymax - radius)):
            continue
        verts = random_convex_polygon(rng, centre, radius,
                                      int(rng.integers(vertices_range[0], vertices_range[1] + 1)))
        poly = Polygon(verts)
        if len(out) < blocking and not poly.intersects(segment):
            continue
        if any(poly.distance(other) < min_gap for other in placed):
            continue
        placed.append(poly)
        out.append(verts)
    raise GenerationError(
        f"placed only {len(out)} of {count} obstacles in {max_attempts} attempts; "
        "lower count, size_range or min_gap, or widen spread")
