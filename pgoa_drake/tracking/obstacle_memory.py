"""World-frame memory of sonar returns, shared by every planner that needs one.

Obstacles leave the 120 deg fan while the AUV passes them; a planner that forgets them
turns back into them (docs/design.md sec 5). This keeps the returns of the last
``horizon_s`` seconds, thinned to one per ``cell`` x ``cell`` grid cell (the newest), and at
most ``max_points`` of them. It generalises the paper's memory unit D (Sec 4.5.2), which
keeps the travelled positions and headings: that part is :class:`TrackMemory`.

Both are immutable values: ``updated`` returns a new memory, so a copy held in a Drake
abstract state can never be changed behind its back.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from pgoa_drake.immutable import Immutable, frozen as _frozen


def cell_keys(points: np.ndarray, cell: float) -> np.ndarray:
    """One int64 per point naming its `cell` x `cell` grid cell (cheaper to unique than rows)."""
    ij = np.floor(points / cell).astype(np.int64)
    return (ij[:, 0] << 32) ^ (ij[:, 1] & 0xFFFFFFFF)


@dc.dataclass(frozen=True, eq=False)
class ObstacleMemory(Immutable):
    points: np.ndarray = dc.field(default_factory=lambda: _frozen(np.zeros((0, 2))))
    """(M, 2) remembered return positions [m]."""
    times: np.ndarray = dc.field(default_factory=lambda: _frozen(np.zeros(0)))
    """(M,) when each was last seen [s]."""
    cell: float = 2.0
    horizon_s: float = 300.0
    max_points: int = 6000

    def updated(self, new_points: np.ndarray, t: float) -> "ObstacleMemory":
        """A memory with `new_points` (K, 2; NaN rows ignored) seen at time `t` added."""
        new = np.asarray(new_points, float).reshape(-1, 2)
        new = new[np.isfinite(new).all(axis=1)]
        if not len(new) and (not len(self.times) or float(self.times.min()) >= t - self.horizon_s):
            # Nothing seen and nothing forgotten: the thinning below would give these points
            # back in this order (each cell once, by time, ties in cell order), so skip it.
            return self
        pts = np.concatenate([self.points, new])
        times = np.concatenate([self.times, np.full(len(new), float(t))])
        keep = times >= t - self.horizon_s
        pts, times = pts[keep], times[keep]
        if len(pts):
            # One point per grid cell, the newest: reverse so np.unique's first index is the last seen.
            _, first = np.unique(cell_keys(pts[::-1], self.cell), return_index=True)
            idx = len(pts) - 1 - first
            idx = idx[np.argsort(times[idx], kind="stable")][-self.max_points:]
            pts, times = pts[idx], times[idx]
        return dc.replace(self, points=_frozen(pts.copy()), times=_frozen(times.copy()))

    def near(self, position, radius: float) -> np.ndarray:
        """The remembered points within `radius` of `position`, (K, 2)."""
        if not len(self.points):
            return self.points
        d2 = ((self.points - np.asarray(position, float)[:2]) ** 2).sum(axis=1)
        return self.points[d2 <= radius * radius]

    def __len__(self) -> int:
        return len(self.points)


@dc.dataclass(frozen=True, eq=False)
class TrackMemory(Immutable):
    """The paper's memory unit D (Sec 4.5.2): travelled positions and headings.

    A new sample is kept once the AUV has moved `spacing` metres from the last one, so
    the memory is a breadcrumb trail that can be followed back.
    """

    positions: np.ndarray = dc.field(default_factory=lambda: _frozen(np.zeros((0, 2))))
    headings: np.ndarray = dc.field(default_factory=lambda: _frozen(np.zeros(0)))
    spacing: float = 5.0
    max_samples: int = 4000

    def updated(self, position, heading: float) -> "TrackMemory":
        p = np.asarray(position, float)[:2]
        if len(self.positions) and np.hypot(*(p - self.positions[-1])) < self.spacing:
            return self
        pos = np.vstack([self.positions, p])[-self.max_samples:]
        hdg = np.append(self.headings, float(heading))[-self.max_samples:]
        return dc.replace(self, positions=_frozen(pos), headings=_frozen(hdg))

    def __len__(self) -> int:
        return len(self.positions)
