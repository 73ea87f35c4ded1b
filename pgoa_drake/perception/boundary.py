"""Obstacle boundary processing (Sec 3.4 steps 1-4, Eq 9-12).

Step 1 (Eq 9-10), returns to world points, is :func:`pgoa_drake.sensing.sonar.beam_points`:
O_i = A + d_i (cos(psi + theta_i), sin(psi + theta_i)) with the signed, CCW-positive
beam offset theta_i. (Eq 9 writes psi - theta_i for the left half and Eq 10 psi +
theta_i for the right half with unsigned angles; one signed formula is what they mean.)

Step 2: the convex hull of the obstacle's points (GEOS via shapely; timed faster than a
Python monotone chain for 2-80 points, see ``benchmarks/bench_perception.py``).

Step 3 (Eq 11-12), the reading chosen: the hull chain that faces the AUV is smoothed.
It runs counter-clockwise round the hull from the leftmost-beam return to the
rightmost-beam return; because the fan is narrower than 180 deg both of those returns
are hull vertices (each lies outside the angular sector, seen from the AUV, of all the
other returns) and the chain between them is the part of the hull visible from the AUV.
The chain is smoothed by a C1 piecewise cubic Bezier curve that interpolates every chain
vertex: span k is one Eq 12 cubic with P0 = V_k, P3 = V_k+1 and
P1 = V_k + (L_k / 3) t_k, P2 = V_k+1 - (L_k / 3) t_k+1, where L_k = |V_k+1 - V_k| and
t_k is the unit tangent at V_k (the direction V_k+1 - V_k-1 inside, the end edges'
directions at the two ends). Handles of a third of the span length cannot loop; a
two-vertex chain gives the straight segment. The curve starts and ends exactly on the
chain's end points (the first and last beam returns).

Step 4: the curve is sampled at ``n`` points evenly spaced in chord length over the
spans, from the left end to the right end, i.e. in beam order left to right.
"""

from __future__ import annotations

import functools

import numpy as np
import shapely


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Sec 3.4 step 2: the hull vertices of ``points`` (m, 2), counter-clockwise, open.

    One point gives itself; collinear points give the two extreme points.
    """
    if len(points) < 2:
        return points.copy()
    # A LineString through the points is one GEOS object: cheaper than a MultiPoint of
    # m point objects, and it has the same hull.
    hull = shapely.convex_hull(shapely.linestrings(points))
    coords = shapely.get_coordinates(hull)
    if len(coords) <= 2:  # all collinear: GEOS returns a LineString or a Point
        return coords
    return coords[-2::-1].copy()  # GEOS rings are clockwise and closed


def local_bearings(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Bearing of each point (m, 2) relative to the heading of `pose` (3,) [rad], CCW
    positive: (m,); or from each of several poses (..., 3), broadcast: (..., m)."""
    pose = np.asarray(pose)
    dx = points[:, 0] - pose[..., 0:1] if pose.ndim > 1 else points[:, 0] - pose[0]
    dy = points[:, 1] - pose[..., 1:2] if pose.ndim > 1 else points[:, 1] - pose[1]
    heading = pose[..., 2:3] if pose.ndim > 1 else pose[2]
    c, s = np.cos(heading), np.sin(heading)
    return np.arctan2(c * dy - s * dx, c * dx + s * dy)


def facing_chain(hull: np.ndarray, first: np.ndarray, last: np.ndarray,
                 pose: np.ndarray) -> np.ndarray:
    """Sec 3.4 step 3: the hull chain facing the AUV, walking counter-clockwise round the
    hull from ``first`` (the leftmost-beam return) to ``last`` (the rightmost-beam return).

    Both are hull vertices (module docstring) and GEOS keeps input coordinates exactly,
    so they are found by equality. Only if rounding has merged points (ranges of a few
    ulp) does the walk fall back to the hull vertices of extreme bearing.
    """
    is_first = (hull == first).all(axis=1)
    is_last = (hull == last).all(axis=1)
    i, j = int(is_first.argmax()), int(is_last.argmax())
    if not (is_first[i] and is_last[j]):
        bearing = local_bearings(hull, pose)
        i, j = int(np.argmax(bearing)), int(np.argmin(bearing))
    if i == j:
        return hull[i:i + 1]
    if len(hull) == 2:
        return hull[[i, j]]
    return hull[(i + np.arange((j - i) % len(hull) + 1)) % len(hull)]


def cubic_bezier(controls: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Eq 12: B(t) = (1-t)^3 P0 + 3(1-t)^2 t P1 + 3(1-t) t^2 P2 + t^3 P3.

    ``controls`` is (k, 4, 2) (one cubic per row), ``t`` is (k,); returns (k, 2).
    """
    s = 1.0 - t
    weights = np.empty((len(t), 4))
    weights[:, 0] = s * s * s
    weights[:, 1] = 3.0 * s * s * t
    weights[:, 2] = 3.0 * s * t * t
    weights[:, 3] = t * t * t
    return np.einsum("kj,kjd->kd", weights, controls)


def bezier_controls(chain: np.ndarray) -> np.ndarray:
    """Eq 11-12 control points (c-1, 4, 2) of the C1 cubic spline through ``chain`` (c >= 2).

    See the module docstring for the construction.
    """
    edges = chain[1:] - chain[:-1]
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    # Tangent directions: central differences inside, the end edges at the two ends.
    tangents = np.empty_like(chain)
    tangents[0] = edges[0]
    tangents[-1] = edges[-1]
    tangents[1:-1] = chain[2:] - chain[:-2]
    norms = np.hypot(tangents[:, 0], tangents[:, 1])
    norms[norms == 0.0] = 1.0
    tangents /= norms[:, None]
    handles = (lengths / 3.0)[:, None]
    controls = np.empty((len(edges), 4, 2))
    controls[:, 0] = chain[:-1]
    controls[:, 1] = chain[:-1] + handles * tangents[:-1]
    controls[:, 2] = chain[1:] - handles * tangents[1:]
    controls[:, 3] = chain[1:]
    return controls


@functools.lru_cache(maxsize=8)
def _unit_grid(n: int) -> np.ndarray:
    grid = np.linspace(0.0, 1.0, n)
    grid.flags.writeable = False
    return grid


def bezier_boundary(chain: np.ndarray, n: int) -> np.ndarray:
    """Sec 3.4 steps 3-4: ``n`` points (n, 2) of the smoothed chain, left end to right end.

    A one-point chain gives ``n`` copies of the point.
    """
    if len(chain) == 1:
        return np.repeat(chain, n, axis=0)
    controls = bezier_controls(chain)
    last = len(controls) - 1
    edges = chain[1:] - chain[:-1]
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    cumulative = np.zeros(len(chain))
    np.cumsum(lengths, out=cumulative[1:])
    s = cumulative[-1] * _unit_grid(n)
    span = np.searchsorted(cumulative, s, side="right") - 1
    np.minimum(span, last, out=span)
    t = (s - cumulative[span]) / lengths[span]
    np.minimum(t, 1.0, out=t)
    # Exact end points: t = 0 on the first span gives P0, t = 1 on the last gives P3.
    t[-1] = 1.0
    return cubic_bezier(controls[span], t)
