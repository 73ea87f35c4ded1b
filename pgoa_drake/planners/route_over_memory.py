"""A route over the remembered map, with unknown water assumed free.

This is the free-space assumption of navigation in unknown terrain (Koenig and Likhachev's
D* Lite, Stentz's D*): plan the shortest route on what is known, treating what has never
been seen as open, and replan as the sonar fills the map in. In a finite static world the
vehicle then always gets out of a trap, whatever its shape: every replan either follows a
route that stays open or learns a blocked cell, and there are finitely many cells.

:class:`RouteMap` is an occupancy grid over the world's bounds. A cell is blocked once its
centre has come within ``inflation`` (D_s) of a sonar return, and costs ``margin_cost``
times a free cell within a further ``margin`` (so routes keep to the middle of a passage
and take a narrow one only when it saves that much); returns are never forgotten
(obstacles do not move here). :meth:`RouteMap.with_edge` blocks a band along the world's
bounds from the start: the operating area is known, not sensed, and a route that runs
along the edge into a corner has to be able to turn round there. :meth:`RouteMap.route`
is an 8-connected A* over the cells that are not blocked (python-tcod's libtcod A*, in C:
under half a millisecond on a 200 x 200 grid).
:func:`farthest_visible` picks the farthest point of a route that the vehicle can reach in
a straight line keeping a clearance from the remembered returns: the guidance point that
PGOA's predictive program (and the route planner) are given.

Pure numpy and tcod; no Drake.
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np
import tcod.path

from pgoa_drake.planners.geometry import segment_clearance
from pgoa_drake.immutable import Immutable, frozen

DIAGONAL_COST = math.sqrt(2.0)


@functools.lru_cache(maxsize=16)
def _stencil(cell: float, inflation: float) -> np.ndarray:
    """(K, 2) cell offsets that a point can block: every cell whose centre may be within
    `inflation` of a point anywhere in the cell (0, 0)."""
    r = int(math.ceil(inflation / cell)) + 1
    di, dj = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1), indexing="ij")
    # Nearest distance from the cell (0, 0) square to the centre of cell (di, dj).
    gx = np.maximum(np.abs(di) - 0.5, 0.0) * cell
    gy = np.maximum(np.abs(dj) - 0.5, 0.0) * cell
    keep = gx * gx + gy * gy < inflation * inflation
    return np.column_stack([di[keep], dj[keep]])


@dc.dataclass(frozen=True, eq=False)
class RouteMap(Immutable):
    """Occupancy grid of the world: cells within `inflation` of a remembered return are
    blocked, cells within a further `margin` cost `margin_cost`; every other cell, seen or
    not, is free. Cell (i, j) has its centre at (xmin + (i + 0.5) cell, ymin + (j + 0.5) cell)."""

    bounds: tuple[float, float, float, float]
    """xmin, ymin, xmax, ymax [m]."""
    cell: float
    """Side of a cell [m]."""
    inflation: float
    """A cell whose centre is within this of a return is blocked [m] (D_s)."""
    margin: float
    """Cells within inflation + margin of a return cost margin_cost [m]."""
    margin_cost: int
    """The step cost of a margin cell, in free cells (>= 1)."""
    level: np.ndarray
    """(nx, ny) int8, read-only: FREE, MARGIN, EDGE or BLOCKED."""
    _astar: object = dc.field(default=None, compare=False, repr=False)
    """The A* over this map's step costs, made on first use (the map never changes)."""
    _edge_depth: float = 0.0
    """See :attr:`edge_depth`."""

    FREE, MARGIN, EDGE, BLOCKED = 0, 1, 2, 3
    """EDGE: blocked for routes by the band along the bounds (:meth:`with_edge`), not by a
    return; a return there makes the cell BLOCKED."""

    @staticmethod
    def empty(bounds, cell: float, inflation: float, margin: float = 0.0, margin_cost: int = 1) -> "RouteMap":
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        if not (cell > 0 and inflation >= 0 and margin >= 0 and margin_cost >= 1 and xmax > xmin and ymax > ymin):
            raise ValueError(f"route map: need cell > 0, inflation and margin >= 0, margin_cost >= 1 and "
                             f"min < max bounds, got cell {cell}, inflation {inflation}, margin {margin}, "
                             f"margin_cost {margin_cost}, bounds {bounds}")
        shape = (max(1, math.ceil((xmax - xmin) / cell)), max(1, math.ceil((ymax - ymin) / cell)))
        return RouteMap((xmin, ymin, xmax, ymax), float(cell), float(inflation), float(margin), int(margin_cost),
                        frozen(np.zeros(shape, np.int8)))

    @property
    def shape(self) -> tuple[int, int]:
        return self.level.shape

    @property
    def blocked(self) -> np.ndarray:
        """(nx, ny) bool: the cells no route enters (within `inflation` of a return, or in
        the edge band)."""
        return self.level >= self.EDGE

    @property
    def edge_depth(self) -> float:
        """How far in from the bounds the edge band reaches [m] (0: none)."""
        return self._edge_depth

    def with_edge(self, depth: float) -> "RouteMap":
        """This map with every cell whose centre is within `depth` [m] of the bounds at least
        EDGE, and those within a further `margin` at least MARGIN (`depth` 0: self)."""
        if not depth > 0.0:
            return self
        nx, ny = self.shape
        xmin, ymin, xmax, ymax = self.bounds
        x = xmin + (np.arange(nx) + 0.5) * self.cell
        y = ymin + (np.arange(ny) + 0.5) * self.cell
        inward = np.minimum(np.minimum(x - xmin, xmax - x)[:, None], np.minimum(y - ymin, ymax - y)[None, :])
        band = np.where(inward < depth, self.EDGE, np.where(inward < depth + self.margin, self.MARGIN, self.FREE))
        level = np.maximum(self.level, band.astype(np.int8))
        return dc.replace(self, level=frozen(level), _astar=None, _edge_depth=max(float(depth), self._edge_depth))

    def centre(self, ij) -> np.ndarray:
        """World centres of cells `ij` (..., 2)."""
        return np.asarray(self.bounds[:2]) + (np.asarray(ij, float) + 0.5) * self.cell

    def cell_of(self, points) -> np.ndarray:
        """(..., 2) int cell indices of world points, clipped into the grid."""
        ij = np.floor((np.asarray(points, float) - np.asarray(self.bounds[:2])) / self.cell).astype(int)
        return np.clip(ij, 0, np.asarray(self.shape) - 1)

    def updated(self, points) -> "RouteMap":
        """This map with the cells within `inflation` of `points` (K, 2; NaN rows ignored)
        blocked and those within a further `margin` at least MARGIN. Returns self when no
        cell changes (no copy)."""
        pts = np.asarray(points, float).reshape(-1, 2)
        pts = pts[np.isfinite(pts).all(axis=1)]
        if not len(pts):
            return self
        reach = self.inflation + self.margin
        stencil = _stencil(self.cell, reach)
        base = np.floor((pts - np.asarray(self.bounds[:2])) / self.cell).astype(int)
        cells = base[:, None, :] + stencil[None, :, :]                       # (K, S, 2)
        centres = np.asarray(self.bounds[:2]) + (cells + 0.5) * self.cell
        d2 = ((centres - pts[:, None, :]) ** 2).sum(axis=2)
        nx, ny = self.shape
        inside = (cells[..., 0] >= 0) & (cells[..., 0] < nx) & (cells[..., 1] >= 0) & (cells[..., 1] < ny)
        near = inside & (d2 < reach * reach)
        hit = cells[near]
        new = np.where(d2[near] < self.inflation ** 2, self.BLOCKED, self.MARGIN).astype(np.int8)
        if not len(hit) or (self.level[hit[:, 0], hit[:, 1]] >= new).all():
            return self
        level = self.level.copy()
        np.maximum.at(level, (hit[:, 0], hit[:, 1]), new)
        return dc.replace(self, level=frozen(level), _astar=None)

    def segment_blocked(self, start, end) -> bool:
        """Whether the straight segment start-end passes through a cell blocked by a return
        (sampled every half cell; the edge band does not count, nor do the cells of its two
        ends, so that a start within the inflation does not block every way out)."""
        a, b = np.asarray(start, float)[:2], np.asarray(end, float)[:2]
        n = max(2, int(math.ceil(np.hypot(*(b - a)) / (0.5 * self.cell))) + 1)
        ij = self.cell_of(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
        ends = np.all(ij == ij[0], axis=1) | np.all(ij == ij[-1], axis=1)
        return bool((self.level[ij[~ends, 0], ij[~ends, 1]] == self.BLOCKED).any())

    def nearest_free(self, point, radius: float) -> np.ndarray | None:
        """The free cell nearest `point` within `radius` [m] (its own cell if free), or None."""
        ij = self.cell_of(point)
        if self.level[ij[0], ij[1]] < self.EDGE:
            return ij
        r = int(math.ceil(radius / self.cell))
        lo = np.maximum(ij - r, 0)
        hi = np.minimum(ij + r + 1, np.asarray(self.shape))
        window = self.level[lo[0]:hi[0], lo[1]:hi[1]] >= self.EDGE
        free = np.argwhere(~window)
        if not len(free):
            return None
        cells = free + lo
        d2 = ((self.centre(cells) - np.asarray(point, float)[:2]) ** 2).sum(axis=1)
        k = int(np.argmin(d2))
        return cells[k] if d2[k] <= radius * radius else None

    def route(self, start, goal, snap_radius: float | None = None) -> np.ndarray | None:
        """The shortest 8-connected route over free cells from `start` to `goal` (world
        points), as a (K, 2) polyline from `start` through cell centres to `goal`; None when
        no route exists. A start or goal in a blocked cell (e.g. the AUV within D_s of a
        wall) is joined to the nearest free cell within `snap_radius` (default 2 x
        inflation + a cell, plus the edge band's depth)."""
        start, goal = np.asarray(start, float)[:2], np.asarray(goal, float)[:2]
        snap = 2.0 * self.inflation + self.cell + self.edge_depth if snap_radius is None else snap_radius
        a, b = self.nearest_free(start, snap), self.nearest_free(goal, snap)
        if a is None or b is None:
            return None
        if tuple(a) == tuple(b):
            return np.vstack([start, goal])
        if self._astar is None:
            cost = np.array([1, self.margin_cost, 0, 0], np.int8)[self.level]
            object.__setattr__(self, "_astar", tcod.path.AStar(cost, diagonal=DIAGONAL_COST))
        cells = self._astar.get_path(int(a[0]), int(a[1]), int(b[0]), int(b[1]))
        if not cells:
            return None
        return np.vstack([start, self.centre(np.array(cells[:-1]).reshape(-1, 2)), goal])


def route_length(route: np.ndarray) -> float:
    return float(np.hypot(*np.diff(route, axis=0).T).sum()) if len(route) > 1 else 0.0


def resample(route: np.ndarray, step: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Points every `step` metres along `route` up to arc length `length` (and its end if
    nearer): (points (S, 2), their arc lengths (S,))."""
    seg = np.hypot(*np.diff(route, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    end = min(float(s[-1]), length)
    at = np.append(np.arange(step, end, step), end) if end > 0 else np.array([0.0])
    return np.column_stack([np.interp(at, s, route[:, 0]), np.interp(at, s, route[:, 1])]), at


def in_fan(points: np.ndarray, pose, half_fov: float, max_range: float) -> np.ndarray:
    """Which of `points` (S, 2) lie in the sonar fan of `pose` (x, y, psi): within
    `max_range` and `half_fov` of the heading."""
    d = np.asarray(points, float) - np.asarray(pose, float)[:2]
    bearing = np.arctan2(d[:, 1], d[:, 0]) - pose[2]
    bearing = (bearing + math.pi) % (2.0 * math.pi) - math.pi
    return (np.abs(bearing) <= half_fov) & (np.hypot(d[:, 0], d[:, 1]) <= max_range)


def farthest_visible(route: np.ndarray, position, obstacles: np.ndarray, clearance: float, *,
                     lookahead: float, step: float, fan=None) -> tuple[np.ndarray, float] | None:
    """The farthest point of `route` within `lookahead` metres of arc length that the
    straight segment from `position` reaches keeping `clearance` from every obstacle point
    (and, with `fan` = (heading, half_fov, range), that lies in the sonar fan, where what
    is there has been seen), with its arc length; None when no sampled point is visible so."""
    points, at = resample(route, step, lookahead)
    start = np.broadcast_to(np.asarray(position, float)[:2], points.shape)
    ok = segment_clearance(start, points, obstacles) >= clearance
    if fan is not None:
        heading, half_fov, max_range = fan
        pose = (float(start[0, 0]), float(start[0, 1]), heading)
        ok &= in_fan(points, pose, half_fov, max_range)
    if not ok.any():
        return None
    k = int(np.flatnonzero(ok)[-1])
    return points[k], float(at[k])
