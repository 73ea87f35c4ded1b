"""Vectorised point and segment clearances to sets of obstacle points (used by every planner)."""

from __future__ import annotations

import numpy as np


def point_clearance(xy: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    """Distance from each point of `xy` (..., 2) to the nearest of `obstacles` (M, 2); inf if none."""
    xy = np.asarray(xy, float)
    if not len(obstacles):
        return np.full(xy.shape[:-1], np.inf)
    ox, oy = obstacles[:, 0], obstacles[:, 1]
    dx = xy[..., 0, None] - ox
    dy = xy[..., 1, None] - oy
    return np.sqrt((dx * dx + dy * dy).min(axis=-1))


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
