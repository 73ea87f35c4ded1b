"""The true obstacle geometry: ray casting for the sonar, clearance for collisions and metrics.

Obstacles are shapely polygons; their boundary edges are also kept as flat numpy arrays so
an 80-beam ping is one vectorised beams x edges intersection over the edges whose bounding
boxes reach the sonar's range (3-130 ms for a LineString per beam; ~0.1 ms this way).
Moving obstacles (:mod:`pgoa_drake.world.moving`) are cast and measured in their own frame
at the given time, so the sonar, the collision check and the clearance see each one where
it is then.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from pgoa_drake.world.moving import MovingBody, to_body

_PARALLEL_EPS = 1e-12


def _cast(edge_start: np.ndarray, edge_vec: np.ndarray, origin, angles: np.ndarray) -> np.ndarray:
    """Distance along each ray from `origin` at `angles` (n,) to the first of the edges
    (k, 2) it crosses, inf where none: one vectorised rays x edges solve."""
    e = edge_vec
    w = edge_start - (float(origin[0]), float(origin[1]))
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
    denom = dx * e[:, 1] - dy * e[:, 0]          # (n, k) cross(d, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
        s = (w[:, 0] * dy - w[:, 1] * dx) / denom
    hit = (np.abs(denom) > _PARALLEL_EPS) & (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
    return np.where(hit, t, np.inf).min(axis=1)


class World:
    """Immutable obstacle geometry inside rectangular bounds (xmin, ymin, xmax, ymax):
    static `polygons` and `moving` bodies."""

    def __init__(self, polygons: list[Polygon], bounds=(0.0, 0.0, 2000.0, 2000.0),
                 moving: tuple[MovingBody, ...] = ()):
        self.polygons: tuple[Polygon, ...] = tuple(polygons)
        self.bounds = tuple(float(b) for b in bounds)
        self.moving: tuple[MovingBody, ...] = tuple(moving)
        self.moving_top_speed = max((b.top_speed for b in self.moving), default=0.0)
        """The fastest moving obstacle's speed [m/s] (0 without any)."""
        starts, ends = [], []
        for poly in self.polygons:
            for ring in (poly.exterior, *poly.interiors):
                xy = np.asarray(ring.coords)
                starts.append(xy[:-1])
                ends.append(xy[1:])
        self.edge_start = np.concatenate(starts) if starts else np.zeros((0, 2))
        self.edge_vec = (np.concatenate(ends) if ends else np.zeros((0, 2))) - self.edge_start
        lo = np.minimum(self.edge_start, self.edge_start + self.edge_vec)
        hi = np.maximum(self.edge_start, self.edge_start + self.edge_vec)
        self.edge_box = np.hstack([lo, hi])  # (E, 4): xmin, ymin, xmax, ymax
        self._tree = shapely.STRtree(self.polygons) if self.polygons else None

    # -- sonar -------------------------------------------------------------------
    def cast_rays(self, origin: np.ndarray, angles: np.ndarray, max_range: float, t: float = 0.0) -> np.ndarray:
        """Distance along each ray to the first edge it crosses, or inf (Eq 4, 6 'none'),
        with every moving obstacle where it is at time `t` [s].

        Only edges whose bounding box meets the square of half-side `max_range` about the
        origin are tested; the intersection is solved for all rays and edges at once.
        """
        ox, oy = float(origin[0]), float(origin[1])
        box = self.edge_box
        near = ((box[:, 0] <= ox + max_range) & (box[:, 2] >= ox - max_range)
                & (box[:, 1] <= oy + max_range) & (box[:, 3] >= oy - max_range))
        out = np.full(angles.shape, np.inf)
        if near.any():
            out[:] = _cast(self.edge_start[near], self.edge_vec[near], (ox, oy), angles)
        for body in self.moving:
            pose = body.poses(t)[0]
            if np.hypot(pose[0] - ox, pose[1] - oy) - body.radius > max_range:
                continue
            local = to_body(np.array([ox, oy]), pose)
            out = np.minimum(out, _cast(body.edge_start, body.edge_vec, local, angles - pose[2]))
        return np.where(out <= max_range, out, np.inf)

    # -- clearance -----------------------------------------------------------------
    def clearance(self, points: np.ndarray, t=None) -> np.ndarray:
        """Distance from each point (N, 2) to the nearest obstacle; 0 inside one; inf if
        none. With moving obstacles, `t` is each point's time (N,) or one time [s]."""
        return self.clearances(points, t)[0]

    def clearances(self, points: np.ndarray, t=None) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`clearance` (N,), the distance to each moving obstacle (N, M)): both from
        one distance computation per moving obstacle."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        out = np.full(len(pts), np.inf)
        if self._tree is not None:
            geoms = shapely.points(pts)
            idx, dist = self._tree.query_nearest(geoms, return_distance=True, all_matches=False)
            out[idx[0]] = dist
        if not self.moving:
            return out, np.zeros((len(pts), 0))
        if t is None:
            raise ValueError("World.clearance: a world with moving obstacles needs the time of each point")
        per = np.column_stack([b.distance(pts, t) for b in self.moving])
        return np.minimum(out, per.min(axis=1)), per

    def clearance_at(self, x: float, y: float, t: float | None = None) -> float:
        """Scalar :meth:`clearance` for one point at time `t` (the collision monitor's hot path)."""
        if self.moving and t is None:
            raise ValueError("World.clearance_at: a world with moving obstacles needs the time")
        out = np.inf
        if self._tree is not None:
            _, dist = self._tree.query_nearest(shapely.Point(x, y), return_distance=True)
            out = float(dist[0]) if len(dist) else np.inf
        for body in self.moving:
            out = min(out, float(body.distance(np.array([[x, y]]), t)[0]))
        return out

    def in_bounds(self, x: float, y: float) -> bool:
        xmin, ymin, xmax, ymax = self.bounds
        return xmin <= x <= xmax and ymin <= y <= ymax
