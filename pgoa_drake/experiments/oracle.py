"""The known-map oracle: the shortest path that keeps the safety distance D_s (docs/design.md sec 4).

Given the true obstacle polygons, the start and the mission's waypoints in order, the
oracle is the shortest polyline from the start through each waypoint's *goal region* in
turn that stays outside every obstacle inflated by D_s. No online planner that keeps D_s
can be shorter, so ``path_length_ratio = path_length_m / oracle_length_m >= 1`` for those;
a ratio below 1 means the AUV came closer than D_s to something (or the inflation tolerance
below, a few centimetres).

Definitions (chosen so that the result is a lower bound and exactly hand-computable):

- **Inflation.** Each obstacle is ``polygon.buffer(D_s, quad_segs=q)`` (shapely/GEOS: the
  offset edges and, at every convex corner, an arc approximated by chords whose *vertices
  lie on the D_s circle*), the union of those is taken (overlaps merge) and simplified
  with tolerance ``simplify_tol`` (Douglas-Peucker, topology preserving). The chords cut
  the true arcs by at most ``D_s (1 - cos(pi / 4q))`` (0.12 m for D_s = 25 m, q = 8), so the
  oracle path keeps at least ``D_s - 0.12 m - simplify_tol`` and its length is at most the
  exact tangent-and-arc optimum. A test computes the single-square case by hand.
- **Goal regions.** A ``reach`` waypoint is done within its acceptance radius, so its
  region is the disc of that radius; a ``detect`` waypoint is done once seen within the
  sonar range (Sec 5.2), so its region is the disc of the sonar range (line of sight and
  the fan are ignored, which can only shorten the path: still a lower bound). With radius
  0 the region is the point itself. In an empty world the oracle is the straight line from
  the start to the target's acceptance circle: ``|target - start| - radius``.
- **Graph.** Nodes are the convex vertices of the inflated polygons (only those can be on
  a shortest path) plus the start and candidate end points on each goal region (the
  nearest region point seen from every node, where the region's circle meets an inflated
  edge, the nodes inside the region, and its centre). Node-to-node edges are kept only
  when tangent at both ends (both polygon neighbours of each end vertex on one side of
  the line), which loses no shortest path; an edge is free when it properly crosses no
  inflated edge and its quarter points lie outside the inflated obstacles. Dijkstra runs
  once per waypoint, seeded with the costs of the previous region's candidates (a layered
  graph), so the regions are visited in order and the choice of the point in each region
  is globally optimal over the candidates.
- **World bounds.** The AUV may not leave the world, so :func:`scenario_oracle` adds four
  frame obstacles just outside it (D_s beyond each bound: inflated, they stop the path at
  the bound). A path that stays inside the world is unchanged by them; on the paper maps
  none comes near a bound. :func:`shortest_path` itself knows no bounds.

A start (or a whole goal region) inside the inflated obstacles raises ``ValueError`` with
a one-line message (e.g. ``start (10, 0) is 12.0 m from obstacle 0, inside D_s = 25 m``); so
does a region the start cannot reach. :func:`episode_oracle_metrics` turns that into
``oracle_length_m = nan`` with the message in ``oracle_error``, so an episode with a tight
(but legitimate) start still runs.
"""

from __future__ import annotations

import dataclasses as dc
import heapq
import math

import numpy as np
import shapely
from shapely.geometry import Polygon

_EPS = 1e-9
_CHUNK = 1_000_000
"""Segment x edge pairs per vectorised chunk."""


@dc.dataclass(frozen=True)
class OraclePath:
    length: float
    """Length of the shortest D_s-clear path [m]."""
    points: np.ndarray
    """(K, 2) the path's vertices, from the start to the end point in the last region."""
    leg_lengths: tuple[float, ...]
    """Length of each leg (start -> region 1, region 1 -> region 2, ...)."""


@dc.dataclass(frozen=True)
class Goal:
    """A goal region: the disc of `radius` about `position` (radius 0: the point)."""

    position: tuple[float, float]
    radius: float = 0.0


def inflate(polygons, safety_distance: float, quad_segs: int = 8,
            simplify_tol: float = 0.1) -> list[Polygon]:
    """The obstacles inflated by D_s, merged where they overlap, simplified, oriented
    (exteriors counter-clockwise, holes clockwise: the obstacle lies left of every edge)."""
    if not polygons:
        return []
    grown = shapely.buffer(np.asarray(list(polygons), dtype=object), safety_distance,
                           quad_segs=quad_segs)
    merged = shapely.unary_union(grown)
    if simplify_tol > 0:
        merged = merged.simplify(simplify_tol, preserve_topology=True)
    parts = list(merged.geoms) if hasattr(merged, "geoms") else [merged]
    return [shapely.orient_polygons(p) for p in parts if isinstance(p, Polygon) and not p.is_empty]


def _rings(polys: list[Polygon]) -> list[np.ndarray]:
    out = []
    for p in polys:
        for ring in (p.exterior, *p.interiors):
            xy = np.asarray(ring.coords)[:-1]
            if len(xy) >= 3:
                out.append(xy)
    return out


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


class _Geometry:
    """Inflated obstacles as flat arrays: edges, convex vertices and their neighbours."""

    def __init__(self, inflated: list[Polygon]):
        self.polys = inflated
        rings = _rings(inflated)
        if rings:
            self.edge_a = np.concatenate(rings)
            self.edge_b = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
            prev = np.concatenate([np.roll(r, 1, axis=0) for r in rings])
            nxt = self.edge_b
            v = self.edge_a
            convex = _cross(v - prev, nxt - v) > _EPS   # a left turn: the obstacle's corner
            self.nodes, self.node_prev, self.node_next = v[convex], prev[convex], nxt[convex]
        else:
            self.edge_a = self.edge_b = np.zeros((0, 2))
            self.nodes = self.node_prev = self.node_next = np.zeros((0, 2))
        self._blocks = self._edge_blocks()
        self.union = shapely.union_all(inflated) if inflated else shapely.Polygon()
        shapely.prepare(self.union)
        self.boundary = self.union.boundary

    def _edge_blocks(self, size: int = 8):
        """Edges grouped `size` at a time (consecutive along the rings, so spatially close),
        with each block's bounding box: (a, b) (nb, size, 2) and (lo, hi) (nb, 2)."""
        n = len(self.edge_a)
        nb = max(1, -(-n // size))
        pad = nb * size - n
        a = np.concatenate([self.edge_a, np.repeat(self.edge_a[-1:], pad, axis=0)]) if n else np.zeros((size, 2))
        b = np.concatenate([self.edge_b, np.repeat(self.edge_b[-1:], pad, axis=0)]) if n else np.zeros((size, 2))
        a, b = a.reshape(nb, size, 2), b.reshape(nb, size, 2)
        return a, b, np.minimum(a, b).min(axis=1), np.maximum(a, b).max(axis=1)

    def inside(self, pts: np.ndarray) -> np.ndarray:
        """Strictly inside an inflated obstacle (a point on the boundary is free)."""
        pts = np.asarray(pts, float).reshape(-1, 2)
        if self.union.is_empty or not len(pts):
            return np.zeros(len(pts), bool)
        inside = shapely.contains_xy(self.union, pts[:, 0], pts[:, 1])
        if inside.any():
            idx = np.flatnonzero(inside)
            d = shapely.distance(self.boundary, shapely.points(pts[idx]))
            inside[idx[d < 1e-6]] = False
        return inside

    def segments_free(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """For segments p[i] -> q[i]: no proper crossing of an inflated edge, and the
        quarter points outside the inflated obstacles.

        Edges are tested in blocks of consecutive ring edges: a segment is only tested
        against the edges of blocks whose bounding box it overlaps and whose corners are
        not all on one side of its line.
        """
        p, q = np.asarray(p, float).reshape(-1, 2), np.asarray(q, float).reshape(-1, 2)
        n = len(p)
        free = np.ones(n, bool)
        if n == 0 or not len(self.edge_a):
            return free
        ba, bb, blo, bhi = self._blocks
        corners = np.stack([blo, np.column_stack([blo[:, 0], bhi[:, 1]]), bhi,
                            np.column_stack([bhi[:, 0], blo[:, 1]])], axis=1)   # (nb, 4, 2)
        step = max(1, _CHUNK // (4 * len(blo)))
        for s in range(0, n, step):
            ps, qs = p[s:s + step], q[s:s + step]
            lo, hi = np.minimum(ps, qs), np.maximum(ps, qs)
            box = ((lo[:, None, 0] <= bhi[None, :, 0]) & (hi[:, None, 0] >= blo[None, :, 0])
                   & (lo[:, None, 1] <= bhi[None, :, 1]) & (hi[:, None, 1] >= blo[None, :, 1]))
            si, bi = np.nonzero(box)
            if not len(si):
                continue
            d = (qs - ps)[si]
            side = _cross(d[:, None, :], corners[bi] - ps[si][:, None, :])          # (k, 4)
            straddle = (side.max(axis=1) >= 0) & (side.min(axis=1) <= 0)
            si, bi, d = si[straddle], bi[straddle], d[straddle]
            if not len(si):
                continue
            p0 = ps[si][:, None, :]
            a, b = ba[bi], bb[bi]                                                     # (k, B, 2)
            e = b - a
            dd = d[:, None, :]
            o1, o2 = _cross(dd, a - p0), _cross(dd, b - p0)
            o3, o4 = _cross(e, p0 - a), _cross(e, p0 + dd - a)
            tol = 1e-12 * (dd ** 2).sum(axis=2) * (e ** 2).sum(axis=2)
            hit = ((o1 * o2 < -tol) & (o3 * o4 < -tol)).any(axis=1)
            free[s + si[hit]] = False
        idx = np.flatnonzero(free)
        if len(idx):
            for f in (0.25, 0.5, 0.75):
                mid = p[idx] + f * (q[idx] - p[idx])
                free[idx[self.inside(mid)]] = False
        return free

    def tangent_at(self, k: np.ndarray, other: np.ndarray) -> np.ndarray:
        """The line node[k] -> other leaves both polygon neighbours of node k on one side."""
        v = self.nodes[k]
        d = other - v
        c1 = _cross(d, self.node_prev[k] - v)
        c2 = _cross(d, self.node_next[k] - v)
        return c1 * c2 >= -_EPS

    def circle_crossings(self, centre: np.ndarray, radius: float) -> np.ndarray:
        """Points where the circle meets an inflated edge."""
        if not len(self.edge_a) or radius <= 0:
            return np.zeros((0, 2))
        a, e = self.edge_a - centre, self.edge_b - self.edge_a
        qa = (e ** 2).sum(axis=1)
        qb = 2.0 * (a * e).sum(axis=1)
        qc = (a ** 2).sum(axis=1) - radius ** 2
        disc = qb ** 2 - 4 * qa * qc
        ok = (disc >= 0) & (qa > 0)
        sq = np.sqrt(np.where(ok, disc, 0.0))
        out = []
        for sign in (-1.0, 1.0):
            t = (-qb + sign * sq) / np.where(qa > 0, 2 * qa, 1.0)
            hit = ok & (t >= 0) & (t <= 1)
            out.append(self.edge_a[hit] + t[hit, None] * e[hit])
        return np.concatenate(out)


def _dijkstra(n: int, adj: list[list[tuple[int, float]]], sources: dict[int, float]):
    dist = np.full(n, np.inf)
    pred = np.full(n, -1)
    heap = []
    for i, c in sources.items():
        if c < dist[i]:
            dist[i] = c
            heap.append((c, i))
    heapq.heapify(heap)
    while heap:
        c, i = heapq.heappop(heap)
        if c > dist[i]:
            continue
        for j, w in adj[i]:
            nc = c + w
            if nc < dist[j]:
                dist[j] = nc
                pred[j] = i
                heapq.heappush(heap, (nc, j))
    return dist, pred


def _fmt(p) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def shortest_path(polygons, start, goals: list[Goal], safety_distance: float, *,
                  quad_segs: int = 8, simplify_tol: float = 0.1,
                  circle_step_deg: float = 2.0) -> OraclePath:
    """The shortest D_s-clear path from `start` through the goal regions in order.

    The end point in the last region is exact over the candidates of the module docstring;
    in an intermediate region (one the path goes on from) its circle is also sampled every
    `circle_step_deg`, since the best point there need not be the nearest one seen from a
    vertex (a path may pass through the region), so the length is exact to within about
    radius * circle_step_deg per intermediate region (2.8 m for the 80 m detect disc).

    ValueError (one line) for a start inside the inflated obstacles, a goal region wholly
    inside them, or a region that cannot be reached.
    """
    polygons = list(polygons)
    start = np.asarray(start, float)[:2]
    if not goals:
        raise ValueError("the oracle needs at least one goal")
    geo = _Geometry(inflate(polygons, safety_distance, quad_segs, simplify_tol))
    if geo.inside(start[None])[0]:
        d = [shapely.Point(start).distance(p) for p in polygons]
        j = int(np.argmin(d))
        raise ValueError(f"start {_fmt(start)} is {d[j]:.1f} m from obstacle {j}, inside "
                         f"D_s = {safety_distance:g} m: no D_s-clear path")

    nodes = geo.nodes
    n_nodes = len(nodes)
    pts: list[np.ndarray] = [nodes]
    adj: list[list[tuple[int, float]]] = [[] for _ in range(n_nodes)]

    def link(i: np.ndarray, j: np.ndarray, xy: np.ndarray) -> None:
        w = np.hypot(*(xy[j] - xy[i]).T)
        for a, b, c in zip(i.tolist(), j.tolist(), w.tolist()):
            adj[a].append((b, c))
            adj[b].append((a, c))

    # Node-to-node edges: tangent at both ends, then free.
    if n_nodes > 1:
        i, j = np.triu_indices(n_nodes, k=1)
        keep = geo.tangent_at(i, nodes[j]) & geo.tangent_at(j, nodes[i])
        i, j = i[keep], j[keep]
        free = geo.segments_free(nodes[i], nodes[j])
        link(i[free], j[free], nodes)

    def add_points(new: np.ndarray, connect: bool = True) -> np.ndarray:
        """Append points; with `connect`, link each to every node it sees (tangent at the
        node). Returns their indices."""
        first = sum(len(p) for p in pts)
        pts.append(new)
        adj.extend([] for _ in range(len(new)))
        if connect and n_nodes and len(new):
            k = np.repeat(np.arange(n_nodes), len(new))
            x = np.tile(np.arange(len(new)), n_nodes)
            keep = geo.tangent_at(k, new[x])
            k, x = k[keep], x[keep]
            free = geo.segments_free(nodes[k], new[x])
            xy = np.concatenate([nodes, new])
            i, j = k[free], n_nodes + x[free]
            w = np.hypot(*(xy[j] - xy[i]).T)
            for a, b, c in zip(i.tolist(), (j - n_nodes + first).tolist(), w.tolist()):
                adj[a].append((b, c))
                adj[b].append((a, c))
        return np.arange(first, first + len(new))

    def relax(dist, pred, src: np.ndarray, dst: np.ndarray, xy: np.ndarray) -> None:
        """One-way relaxation along the free segments src[k] -> dst[k] (indices into xy)."""
        ok = np.isfinite(dist[src])
        src, dst = src[ok], dst[ok]
        free = geo.segments_free(xy[src], xy[dst])
        src, dst = src[free], dst[free]
        cost = dist[src] + np.hypot(*(xy[dst] - xy[src]).T)
        for a, b, c in zip(src.tolist(), dst.tolist(), cost.tolist()):
            if c < dist[b]:
                dist[b], pred[b] = c, a

    sources = {int(add_points(start[None])[0]): 0.0}
    layers = []
    for gi, goal in enumerate(goals):
        last = gi == len(goals) - 1
        g = np.asarray(goal.position, float)[:2]
        rho = float(goal.radius)
        src_ids = np.fromiter(sources, int, len(sources))
        xy = np.concatenate(pts)
        off = xy - g
        inside_region = np.hypot(off[:, 0], off[:, 1]) <= rho
        # Region points linked to everything: the centre, where the circle meets an
        # inflated edge and, in an intermediate region, the sampled circle.
        generic = [g[None]]
        if rho > 0:
            generic.append(geo.circle_crossings(g, rho))
            if not last:
                th = np.radians(np.arange(0.0, 360.0, circle_step_deg))
                generic.append(g + rho * np.column_stack([np.cos(th), np.sin(th)]))
        generic = np.concatenate(generic)
        generic = generic[~geo.inside(generic)]
        # The nearest region point seen from each node and each source outside the region.
        origin = np.flatnonzero(~inside_region[:n_nodes])
        origin = np.concatenate([origin, src_ids[~inside_region[src_ids]]]) if rho > 0 else np.zeros(0, int)
        proj = g + rho * off[origin] / np.hypot(*off[origin].T)[:, None] if len(origin) else np.zeros((0, 2))
        ok = ~geo.inside(proj)
        origin, proj = origin[ok], proj[ok]
        if not len(generic) and not len(proj) and not inside_region.any():
            raise ValueError(f"goal {gi} {_fmt(g)}: no point within {rho:g} m of it is "
                             f"D_s = {safety_distance:g} m clear of the obstacles")
        gen_idx = add_points(generic)
        proj_idx = add_points(proj, connect=not last)
        xy = np.concatenate(pts)
        dist, pred = _dijkstra(len(xy), adj, sources)
        # Direct segments: sources -> generic points, origins -> their projections.
        relax(dist, pred, np.repeat(src_ids, len(gen_idx)), np.tile(gen_idx, len(src_ids)), xy)
        relax(dist, pred, origin, proj_idx, xy)
        cand = np.concatenate([gen_idx, proj_idx, np.flatnonzero(inside_region)])
        costs = dist[cand]
        ok = np.isfinite(costs)
        if not ok.any():
            raise ValueError(f"goal {gi} {_fmt(g)} cannot be reached on a D_s = "
                             f"{safety_distance:g} m clear path")
        layers.append((dist, pred, cand[ok]))
        sources = {int(k): float(v) for k, v in zip(cand[ok], costs[ok])}

    # Reconstruct: the best end point, then back through each layer's predecessors; a
    # layer's walk stops at one of its sources, a point of the previous region.
    xy = np.concatenate(pts)
    dist, _, cand = layers[-1]
    node = int(cand[np.argmin(dist[cand])])
    total = float(dist[node])
    path, cum = [node], [total]
    for dist, pred, _ in reversed(layers):
        while pred[node] >= 0:
            node = int(pred[node])
            path.append(node)
        cum.append(float(dist[node]))
    points = xy[path[::-1]]
    keep = np.ones(len(points), bool)
    keep[1:] = np.hypot(*np.diff(points, axis=0).T) > 1e-9
    return OraclePath(total, points[keep], tuple(np.diff(cum[::-1]).tolist()))


def scenario_goals(scenario) -> list[Goal]:
    """The goal regions of a scenario's mission (see the module docstring)."""
    out = []
    for wp in scenario.mission:
        radius = scenario.sonar.range if wp.mode == "detect" else wp.radius
        out.append(Goal((float(wp.position[0]), float(wp.position[1])), float(radius)))
    return out


def world_frame(bounds, safety_distance: float, thickness: float = 100.0) -> list[Polygon]:
    """Four rectangles `safety_distance` outside `bounds` (xmin, ymin, xmax, ymax): inflated by
    it, they reach exactly to the bounds, so a D_s-clear path through them stays inside."""
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    d, t = safety_distance, thickness
    return [shapely.box(xmin - d - t, ymin - d - t, xmin - d, ymax + d + t),
            shapely.box(xmax + d, ymin - d - t, xmax + d + t, ymax + d + t),
            shapely.box(xmin - d, ymin - d - t, xmax + d, ymin - d),
            shapely.box(xmin - d, ymax + d, xmax + d, ymax + d + t)]


def scenario_oracle(scenario, polygons=None) -> OraclePath:
    """The oracle path of a *resolved* scenario (its true polygons unless given), inside
    its world's bounds."""
    if polygons is None:
        from pgoa_drake.experiments.scenario import obstacle_polygon
        polygons = [obstacle_polygon(o) for o in scenario.obstacles]
    frame = world_frame(scenario.world.bounds, scenario.auv.safety_distance)
    return shortest_path(list(polygons) + frame, scenario.start.position, scenario_goals(scenario),
                         scenario.auv.safety_distance)


def episode_oracle_metrics(scenario, polygons, path_length_m: float) -> tuple[dict, OraclePath | None]:
    """``oracle_length_m``, ``path_length_ratio`` and ``oracle_error`` for an episode.

    When the oracle is undefined (ValueError: a start inside D_s of an obstacle, an
    unreachable waypoint) the length and ratio are NaN (``null`` in ``--json``) and
    ``oracle_error`` holds the one-line reason; otherwise ``oracle_error`` is None.
    """
    try:
        path = scenario_oracle(scenario, polygons)
    except ValueError as e:
        return {"oracle_length_m": math.nan, "path_length_ratio": math.nan,
                "oracle_error": str(e)}, None
    from pgoa_drake.experiments.metrics import path_length_ratio

    return {"oracle_length_m": path.length,
            "path_length_ratio": path_length_ratio(path_length_m, path.length),
            "oracle_error": None}, path
