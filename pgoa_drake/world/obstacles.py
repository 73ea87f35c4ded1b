"""The true obstacle geometry: ray casting for the sonar, clearance for collisions and metrics.

Obstacles are shapely polygons; their boundary edges are also kept as flat numpy arrays so
an 80-beam ping is one vectorised beams x edges intersection over the edges whose bounding
boxes reach the sonar's range (3-130 ms for a LineString per beam; ~0.1 ms this way).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

_PARALLEL_EPS = 1e-12


class World:
    """Immutable obstacle geometry inside rectangular bounds (xmin, ymin, xmax, ymax)."""

    def __init__(self, polygons: list[Polygon], bounds=(0.0, 0.0, 2000.0, 2000.0)):
        self.polygons: tuple[Polygon, ...] = tuple(polygons)
        self.bounds = tuple(float(b) for b in bounds)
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
    def cast_rays(self, origin: np.ndarray, angles: np.ndarray, max_range: float) -> np.ndarray:
        """Distance along each ray to the first edge it crosses, or inf (Eq 4, 6 'none').

        Only edges whose bounding box meets the square of half-side `max_range` about the
        origin are tested; the intersection is solved for all rays and edges at once.
        """
        ox, oy = float(origin[0]), float(origin[1])
        box = self.edge_box
        near = ((box[:, 0] <= ox + max_range) & (box[:, 2] >= ox - max_range)
                & (box[:, 1] <= oy + max_range) & (box[:, 3] >= oy - max_range))
        out = np.full(angles.shape, np.inf)
        if not near.any():
            return out
        e = self.edge_vec[near]                      # (k, 2)
        w = self.edge_start[near] - (ox, oy)         # (k, 2)
        dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]
        denom = dx * e[:, 1] - dy * e[:, 0]          # (n, k) cross(d, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
            s = (w[:, 0] * dy - w[:, 1] * dx) / denom
        hit = (np.abs(denom) > _PARALLEL_EPS) & (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
        t = np.where(hit, t, np.inf).min(axis=1)
        out[:] = np.where(t <= max_range, t, np.inf)
        return out

    # -- clearance -----------------------------------------------------------------
    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point (N, 2) to the nearest obstacle; 0 inside one; inf if none."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        if self._tree is None:
            return np.full(len(pts), np.inf)
        geoms = shapely.points(pts)
        idx, dist = self._tree.query_nearest(geoms, return_distance=True, all_matches=False)
        out = np.full(len(pts), np.inf)
        out[idx[0]] = dist
        return out

    def clearance_at(self, x: float, y: float) -> float:
        """Scalar :meth:`clearance` for one point (the collision monitor's hot path)."""
        if self._tree is None:
            return np.inf
        _, dist = self._tree.query_nearest(shapely.Point(x, y), return_distance=True)
        return float(dist[0]) if len(dist) else np.inf

    def in_bounds(self, x: float, y: float) -> bool:
        xmin, ymin, xmax, ymax = self.bounds
        return xmin <= x <= xmax and ymin <= y <= ymax
