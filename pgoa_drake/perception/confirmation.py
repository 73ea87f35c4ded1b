"""Confirmation of sonar returns over consecutive pings (beyond the paper; issue 12).

The paper takes every return as an obstacle. A spurious return (clutter: an echo from the
water column, a fish, multipath) is a lone echo at a random range that does not come back
in the next ping; a surface returns ping after ping from nearly the same place. So a
return is kept only if each of the previous ``confirm_pings - 1`` pings that returned
anything had a return near the same world point. "Near" is measured to the polyline
through that ping's returns, not to its points alone, so a wall seen at a grazing angle,
whose hit points lie far apart along it, and a wall with a dropped beam confirm
themselves: returning beams at most two apart (one dropped beam between) are linked when
their points are closer than the grouping distance d_b (Eq 8) per beam they span; and
only pieces within a few beams of the return count. A ping
with no return at all carries no evidence (a lost ping, or open water) and is not kept.

``confirm_pings = 1`` keeps every return, the paper's behaviour.
"""

from __future__ import annotations

import numpy as np

MAX_LINK_SPAN = 2
"""Returns at most this many beams apart are joined: a wall with one beam dropped between
them still confirms along its length, while lone spurious returns across the fan are not
joined into a web that would confirm anything near it."""


def tolerances(ranges: np.ndarray, distance: float, range_fraction: float) -> np.ndarray:
    """How far [m] a return may lie from the previous ping's returns and still be the same
    surface: ``distance + range_fraction * range`` (noise, motion and heading error)."""
    return distance + range_fraction * np.asarray(ranges, float)


def links(points: np.ndarray, d_b: float) -> tuple[np.ndarray, np.ndarray]:
    """The returning beams of one ping (``points`` (n_beams, 2), NaN rows where a beam has
    no return), and which consecutive ones are joined: (beams (m,), linked (m - 1,) bool,
    beams[k] to beams[k + 1]). Beams i < j are joined when j - i <= MAX_LINK_SPAN and their
    points are closer than ``d_b * (j - i)``."""
    beams = np.flatnonzero(~np.isnan(points[:, 0]))
    p = points[beams]
    gap = np.hypot(*(p[1:] - p[:-1]).T)
    span = np.diff(beams)
    return beams, (span <= MAX_LINK_SPAN) & (gap < d_b * span)


def return_polyline(points: np.ndarray, d_b: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pieces of the polyline through one ping's returns (:func:`links`): ends A, B
    (s, 2) and the beams (s, 2) of their ends; every return is also a piece of zero length."""
    beams, linked = links(points, d_b)
    p = points[beams]
    a = np.concatenate([p, p[:-1][linked]])
    b = np.concatenate([p, p[1:][linked]])
    ends = np.concatenate([np.stack([beams, beams], axis=1),
                           np.stack([beams[:-1][linked], beams[1:][linked]], axis=1)])
    return a, b, ends


def segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of `points` to the pieces a-b, all broadcast together (..., 2) -> (...).
    Written out per coordinate: on the few dozen pieces of a ping, a sum over the last axis
    costs more than the arithmetic."""
    px, py, ax, ay = points[..., 0], points[..., 1], a[..., 0], a[..., 1]
    abx, aby = b[..., 0] - ax, b[..., 1] - ay
    length2 = np.maximum(abx * abx + aby * aby, 1e-12)
    s = np.clip(((px - ax) * abx + (py - ay) * aby) / length2, 0.0, 1.0)
    dx, dy = px - (ax + s * abx), py - (ay + s * aby)
    return np.sqrt(dx * dx + dy * dy)


def distances_to_polyline(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, s) distance of each of `points` (n, 2) to each piece a[k]-b[k]."""
    return segment_distances(points[:, None, :], a[None, :, :], b[None, :, :])


def confirmed(points: np.ndarray, ranges: np.ndarray, history: np.ndarray, d_b: float,
              distance: float, range_fraction: float, beam_window: int) -> np.ndarray:
    """(n_beams,) bool: the beams whose return is confirmed by every ping of `history`.

    ``points`` (n_beams, 2) world points of this ping (NaN: no return), ``ranges`` their
    ranges, ``history`` (k, n_beams, 2) the world points of the previous k pings with any
    return. A return of beam i confirms from a piece whose beams span [j0, j1] only if
    j0 - beam_window <= i <= j1 + beam_window: near the sonar, where beams are dense, the
    distance alone would let a spurious return confirm from any other nearby. With k = 0
    every return is confirmed.

    Only the pieces that can qualify are measured (this runs at every ping): for beam i, the
    returns of beams i - beam_window .. i + beam_window and the links that start at beams
    i - beam_window - MAX_LINK_SPAN .. i + beam_window.
    """
    keep = ~np.isnan(points[:, 0])
    if not keep.any():
        return keep
    n = len(points)
    history = np.asarray(history, float).reshape(-1, n, 2)
    if any(not np.isfinite(previous).any() for previous in history):   # not yet filled: nothing confirms
        return np.zeros_like(keep)
    beams = np.flatnonzero(keep)
    tol = tolerances(ranges[beams], distance, range_fraction)
    out = np.zeros_like(keep)
    # Most returns are confirmed by their own beam's return in every previous ping (a
    # surface moves a fraction of a metre between pings): settle those first, and measure
    # the rest against every candidate. The same-beam return is one of those candidates, so
    # the answer is the same.
    dx = points[beams, 0] - history[:, beams, 0]
    dy = points[beams, 1] - history[:, beams, 1]
    settled = (np.sqrt(dx * dx + dy * dy) <= tol).all(axis=0)
    out[beams[settled]] = True
    if settled.all():
        return out
    beams, tol = beams[~settled], tol[~settled]
    offsets = np.arange(-(beam_window + MAX_LINK_SPAN), beam_window + 1)
    start = beams[:, None] + offsets[None, :]                               # (m, K) candidate beams
    inside = (start >= 0) & (start < n)
    start = np.clip(start, 0, n - 1)
    here = points[beams][:, None, :]
    # Every previous ping at once: (k, m, K) candidates.
    joined = np.full((len(history), n), -1)
    for h, previous in enumerate(history):
        returning, linked = links(previous, d_b)
        joined[h, returning[:-1][linked]] = returning[1:][linked]
    a = history[:, start]                                                   # (k, m, K, 2)
    has = inside & ~np.isnan(a[..., 0])
    a = np.where(has[..., None], a, 0.0)
    point_ok = has & (np.abs(offsets) <= beam_window)
    to = joined[:, start]
    link_ok = has & (to >= 0) & (offsets <= beam_window) & (to >= beams[:, None] - beam_window)
    rows = np.arange(len(history))[:, None, None]
    b = np.where(link_ok[..., None], history[rows, np.maximum(to, 0)], a)
    # The distance to a return alone is segment_distances(here, a, a), bit for bit, made cheaper.
    dx, dy = here[..., 0] - a[..., 0], here[..., 1] - a[..., 1]
    d = np.minimum(np.where(point_ok, np.sqrt(dx * dx + dy * dy), np.inf),
                   np.where(link_ok, segment_distances(here, a, b), np.inf))
    out[beams[(d.min(axis=2) <= tol).all(axis=0)]] = True
    return out


def pushed(history: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The history (k, n_beams, 2) with `points` as its newest ping (index 0), unless the
    ping returned nothing, which carries no evidence."""
    if not len(history) or np.isnan(points[:, 0]).all():
        return history
    return np.concatenate([points[None], history[:-1]])
