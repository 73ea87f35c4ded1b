"""Vectorised point and segment clearances to sets of obstacle points (used by every planner).

The point clearance reuses its first two (N, M) arrays of point-obstacle differences for
every later step, in place: a new array of a few MB costs the page faults of a fresh
allocation, which took most of the time of a DWA replan in the paper vortex (1240 arc
points against up to 540 returns). The arithmetic is the same, in the same order, as the
plain expression in the comment, so the distances are the same bits. The segment clearance
is called on a few thousand pairs at a time, where the extra in-place calls cost more
than they save.
"""

from __future__ import annotations

import numpy as np


def point_clearance(xy: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """Distance from each point of `xy` (..., 2) to the nearest of `obstacles` (M, 2); inf if none."""
    xy = np.asarray(xy, float)
    if not len(obstacles):
        return np.full(xy.shape[:-1], np.inf)
    q = xy.reshape(-1, 2)
    # sqrt(min over obstacles of (x - ox)^2 + (y - oy)^2)
    dx = np.subtract.outer(q[:, 0], obstacles[:, 0])
    dy = np.subtract.outer(q[:, 1], obstacles[:, 1])
    dx *= dx
    dy *= dy
    dx += dy
    return np.sqrt(dx.min(axis=1)).reshape(xy.shape[:-1])


def segment_clearance(a: np.ndarray, b: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """Distance from each segment a[...] -> b[...] (..., 2) to the nearest obstacle point; inf if none."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not len(obstacles):
        return np.full(a.shape[:-1], np.inf)
    ox, oy = obstacles[:, 0], obstacles[:, 1]
    ax, ay = a[..., 0, None], a[..., 1, None]
    dx, dy = b[..., 0, None] - ax, b[..., 1, None] - ay
    dd = dx * dx + dy * dy
    wx, wy = ox - ax, oy - ay
    s = np.clip((wx * dx + wy * dy) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    rx, ry = wx - s * dx, wy - s * dy
    return np.sqrt((rx * rx + ry * ry).min(axis=-1))
