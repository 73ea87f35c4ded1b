"""Obstacle tracking across pings: association with gating, a constant-velocity Kalman
filter per track, and static / moving classification (issue 14; beyond the paper).

Each ping's perceived obstacles (:mod:`pgoa_drake.perception.perception`) become
:class:`Detection` s, the centroid and extent of their returns. :func:`step` predicts every
track to the ping time, associates detections with tracks by global-nearest-neighbour on the
Mahalanobis distance inside a chi-square gate, updates the matched tracks, starts tentative
tracks from the detections left over, and drops tracks not seen for long enough: a
tentative one after ``tentative_coast_s``, a static one after ``max_coast_s``, a MOVING one
once it has been predicted where the sonar could see it for ``moving_coast_s`` in all
without being seen, or after ``unseen_coast_s`` (a vessel beside or behind the AUV cannot
be seen, so only the time it was in view counts as a miss; :func:`in_view`).

Moving or static is decided by free space, not by the filter's velocity: the middle of the
face the sonar sees of a large static obstacle slides along it as the AUV goes by, at
about the AUV's speed, so a velocity test alone calls it moving. A return lies in *free
space* if an earlier ping (``free_lags_s`` ago) looked through that point: both beams either
side of its bearing, from where the AUV was then, reached more than ``free_margin`` beyond
it. A static surface never does (its earlier beams stopped at it, were stopped nearer, or
did not reach), and a vessel's advancing end does. The same test the other way round finds
a receding vessel (one the AUV overtakes): the track's returns of ``free_lags_s`` ago lie
in this ping's free space. An update with at least ``free_points`` returns either way
votes moving; one with none, from a track whose velocity does
not differ from zero, votes static. A track is MOVING once its votes reach
``moving_votes`` and stays so while they are positive; a track larger than
``max_moving_extent`` (a wall, a reef) is always STATIC. A segment cut by the fan's edge
beams or by the sonar's range grows and shrinks as the AUV turns or closes: it updates a
track with its extent as its noise, and only its free-space evidence counts (its velocity
casts no static vote).

The filter is a small numpy one (about 30 lines, predict and update in closed form for
4 states): a library such as filterpy adds a dependency, unmaintained since 2018, for
the same equations. The association is greedy over the gated pairs in order of distance:
with at most a few tens of tracks it picks the same pairs as an optimal assignment except
in near-ties, and needs no scipy.

Pure numpy; no Drake.
"""

from __future__ import annotations

import bisect
import dataclasses as dc
import enum
import math

import numpy as np

from pgoa_drake.config import TrackerConfig
from pgoa_drake.immutable import Immutable, frozen
from pgoa_drake.perception.boundary import local_bearings


class TrackClass(enum.IntEnum):
    """What a track is taken to be."""

    TENTATIVE = 0
    """Fewer than confirm_hits updates: not yet trusted."""
    STATIC = 1
    """Confirmed and not moving: its returns belong in the obstacle memory."""
    MOVING = 2
    """Confirmed and moving: predicted, and kept out of the obstacle memory."""


@dc.dataclass(frozen=True, slots=True, eq=False)
class Detection(Immutable):
    """One perceived obstacle of one ping, as the tracker sees it."""

    centre: np.ndarray
    """Centroid of its returns (2,) [m], read-only."""
    extent: float
    """Largest distance of a return from the centroid [m]."""
    clipped: bool
    """Cut by the fan's edge or the sonar's range: its centroid and extent may move with
    the view, not with the obstacle."""
    points: np.ndarray | None = None
    """Its returns' world points (m, 2), read-only (None: no free-space test)."""
    ends: np.ndarray | None = None
    """(2, 2) its first and its last return (points[0], points[-1], in beam order), read-only
    (None: not known; no anchoring)."""
    ends_clipped: tuple[bool, bool] | None = None
    """Whether each of `ends` may be cut by the fan's edge or the range: within
    ``edge_beams`` of the edge, or beyond ``range_fraction`` of the range."""


@dc.dataclass(frozen=True, slots=True, eq=False)
class Track(Immutable):
    """One tracked obstacle. x = (px, py, vx, vy); arrays read-only."""

    id: int
    x: np.ndarray
    P: np.ndarray
    extent: float
    hits: int
    votes: int
    """Moving votes less static votes, at least 0."""
    t_seen: float
    """When it was last updated [s]."""
    cls: TrackClass
    seen: tuple = ()
    """(t, points) of its recent unclipped detections, oldest first, for the free-space test."""
    missed_in_view_s: float = 0.0
    """How long since its last update it has been predicted where the sonar could see it
    and was not seen [s] (MOVING tracks; :func:`in_view`)."""
    anchors: np.ndarray | None = None
    """(2, 2) the offsets from the first and the last end of its detections to its centre,
    a row NaN where that end was clipped when last seen; None where both were, or without
    ``anchor_ends``; read-only."""

    @property
    def position(self) -> np.ndarray:
        return self.x[:2]

    @property
    def velocity(self) -> np.ndarray:
        return self.x[2:]


@dc.dataclass(frozen=True, slots=True, eq=False)
class Ping(Immutable):
    """What a ping saw, kept for the free-space test: when, from where, how far each beam reached."""

    t: float
    pose: np.ndarray
    """(x, y, psi), read-only."""
    reach: np.ndarray
    """(n_beams,) each beam's range, the sonar's range where it had no return; read-only."""


@dc.dataclass(frozen=True, slots=True, eq=False)
class TrackerState(Immutable):
    tracks: tuple[Track, ...] = ()
    next_id: int = 0
    t: float = -math.inf
    pings: tuple[Ping, ...] = ()
    """The pings of the last max(free_lags_s) seconds, oldest first."""


def ping_of(t: float, pose, ranges, max_range: float) -> Ping:
    r = np.asarray(ranges, float)
    return Ping(float(t), frozen(np.asarray(pose, float)[:3].copy()), frozen(np.where(r > 0.0, r, max_range)))


def in_free_space(points: np.ndarray, ping: Ping, offsets: np.ndarray, max_range: float, margin: float) -> np.ndarray:
    """Which world `points` (m, 2) `ping` looked through: inside its fan, with both beams
    either side of the point's bearing reaching more than `margin` beyond it (and the point
    more than `margin` inside the sonar's range)."""
    return in_free_space_of_any(points, (ping,), offsets, max_range, margin)


def in_free_space_of_any(points: np.ndarray, pings, offsets: np.ndarray, max_range: float,
                         margin: float) -> np.ndarray:
    """Which world `points` (m, 2) any of `pings` looked through (:func:`in_free_space`),
    all the pings at once."""
    pts = np.asarray(points, float)
    if not len(pings):
        return np.zeros(len(pts), bool)
    pose = np.array([p.pose for p in pings])                            # (L, 3)
    rho = np.hypot(pts[:, 0] - pose[:, 0:1], pts[:, 1] - pose[:, 1:2])  # (L, m)
    bearing = local_bearings(pts, pose)
    n = len(offsets)
    k = (offsets[0] - bearing) / (offsets[0] - offsets[-1]) * (n - 1)   # fractional beam, 0 = leftmost
    lo = np.floor(k).astype(int)
    inside = (lo >= 0) & (lo < n - 1)
    lo = np.minimum(np.maximum(lo, 0), n - 2)
    reaches = np.array([p.reach for p in pings])
    rows = np.arange(len(pings))[:, None]
    reach = np.minimum(reaches[rows, lo], reaches[rows, lo + 1])
    return (inside & (rho + margin < reach) & (rho + margin < max_range)).any(axis=0)


def _lagged(times, t: float, lags) -> list[int]:
    """Indices of the `times` (ascending) nearest t - lag for each of `lags`, each if within
    half its lag (sorted, without repeats; the first of equally near ones)."""
    picked = set()
    n = len(times)
    for lag in lags:
        goal = t - lag
        k = bisect.bisect_left(times, goal)
        if k == n or (k > 0 and abs(times[k - 1] - goal) <= abs(times[k] - goal)):
            k -= 1
        if k < 0:
            continue
        while k > 0 and times[k - 1] == times[k]:
            k -= 1
        if abs(times[k] - goal) <= 0.5 * lag:
            picked.add(k)
    return sorted(picked)


def _free_counts(views: list, pings: tuple[Ping, ...], ping: Ping | None, t: float, offsets, max_range: float,
                 config: TrackerConfig) -> np.ndarray:
    """For each (seen, detection) of `views`, how many returns moved: the detection's in free
    space of the pings free_lags_s before `t` (advancing), or the track's of then in this
    `ping`'s free space (receding), the more of the two. Every view is tested in one call
    per lagged ping, and all the receding ones in one call."""
    counts = np.zeros(len(views), int)
    if not views or offsets is None:
        return counts
    points = [d.points for _, d in views]
    sizes = np.array([len(p) for p in points])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    every = np.concatenate(points)
    lagged = [pings[k] for k in _lagged([p.t for p in pings], t, config.free_lags_s)]
    free = in_free_space_of_any(every, lagged, offsets, max_range, config.free_margin)
    counts = np.add.reduceat(free.astype(int), starts) if len(every) else counts
    if ping is not None:
        old, owner = [], []
        for v, (seen, _) in enumerate(views):
            if seen:
                for k in _lagged([e[0] for e in seen], t, config.free_lags_s):
                    old.append(seen[k][1])
                    owner.append(v)
        if old:
            hit = in_free_space(np.concatenate(old), ping, offsets, max_range, config.free_margin).astype(int)
            per = np.add.reduceat(hit, np.concatenate([[0], np.cumsum([len(o) for o in old])[:-1]]))
            np.maximum.at(counts, np.array(owner), per)
    return counts


def detection_of(points: np.ndarray, first_beam: int, last_beam: int, ranges: np.ndarray, n_beams: int,
                 max_range: float, config: TrackerConfig) -> Detection:
    """A :class:`Detection` from one obstacle's world `points` (m, 2) in beam order, its beams
    and their `ranges`. Its centre is the midpoint of its first and last returns: the
    middle of the face the sonar sees, which moves with the obstacle wherever it is in the
    fan (the mean of the returns leans towards the middle of the fan, where beams are denser)."""
    return detections_of([points], [first_beam], [last_beam], [ranges], n_beams, max_range, config)[0]


def detections_of(points: list, first_beams: list, last_beams: list, ranges: list, n_beams: int,
                  max_range: float, config: TrackerConfig) -> list[Detection]:
    """:func:`detection_of` for several obstacles at once (each one's points, first and last
    beam, and ranges)."""
    if not points:
        return []
    sizes = np.array([len(p) for p in points])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    every = np.concatenate(points).astype(float, copy=False)
    ends = np.stack([every[starts], every[starts + sizes - 1]], axis=1)     # (K, 2, 2)
    centres = 0.5 * (ends[:, 0] + ends[:, 1])
    off = every - np.repeat(centres, sizes, axis=0)
    extents = np.maximum.reduceat(np.hypot(off[:, 0], off[:, 1]), starts)
    beyond = np.concatenate(ranges) > config.range_fraction * max_range
    far = np.logical_or.reduceat(beyond, starts)
    out = []
    for k, pts in enumerate(points):
        clipped = (bool(first_beams[k] < config.edge_beams or beyond[starts[k]]),
                   bool(last_beams[k] > n_beams - 1 - config.edge_beams or beyond[starts[k] + sizes[k] - 1]))
        out.append(Detection(frozen(centres[k]), float(extents[k]), bool(clipped[0] or clipped[1] or far[k]),
                             frozen(np.asarray(pts, float)), frozen(ends[k]), clipped))
    return out


def _groups(obstacles, merge_distance: float) -> list[list[int]]:
    """Indices of the obstacles (in beam order) joined where neighbours' returns come within
    `merge_distance` of each other."""
    groups: list[list[int]] = []
    for i, ob in enumerate(obstacles):
        if groups:
            prev = obstacles[groups[-1][-1]].points
            gap = np.hypot(*(prev[:, None, :] - ob.points[None, :, :]).transpose(2, 0, 1)).min()
            if gap <= merge_distance:
                groups[-1].append(i)
                continue
        groups.append([i])
    return groups


def detections(perception, n_beams: int, max_range: float, config: TrackerConfig) -> list[Detection]:
    """The detections of one :class:`~pgoa_drake.perception.perception.Perception`: its
    obstacles, neighbours within ``merge_distance`` joined."""
    obs = perception.obstacles
    groups = _groups(obs, config.merge_distance)
    return detections_of([np.concatenate([obs[i].points for i in g]) for g in groups],
                         [obs[g[0]].first_beam for g in groups], [obs[g[-1]].last_beam for g in groups],
                         [np.concatenate([obs[i].ranges for i in g]) for g in groups], n_beams, max_range, config)


# -- the constant-velocity filter ------------------------------------------------------------------
def transition(dt: float, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """The constant-velocity model over `dt` [s]: F and the white-acceleration process noise Q."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    q = accel_std ** 2
    Q = np.zeros((4, 4))
    Q[0, 0] = Q[1, 1] = q * dt ** 4 / 4.0
    Q[0, 2] = Q[2, 0] = Q[1, 3] = Q[3, 1] = q * dt ** 3 / 2.0
    Q[2, 2] = Q[3, 3] = q * dt ** 2
    return F, Q


def predict(x: np.ndarray, P: np.ndarray, dt: float, accel_std: float, model=None) -> tuple[np.ndarray, np.ndarray]:
    """Constant-velocity prediction over `dt` [s] with white-acceleration process noise
    (`model`: :func:`transition`'s (F, Q) for this dt, if already made), of one track (x (4,),
    P (4, 4)) or of many at once (x (T, 4), P (T, 4, 4)): the same arithmetic either way."""
    F, Q = transition(dt, accel_std) if model is None else model
    return (F @ np.asarray(x)[..., None])[..., 0], F @ P @ F.T + Q


_EYE2, _EYE4 = frozen(np.eye(2)), frozen(np.eye(4))


def innovation(x: np.ndarray, P: np.ndarray, z: np.ndarray, r) -> tuple[np.ndarray, np.ndarray]:
    """The innovation y = z - H x and its covariance S = H P H^T + r^2 I (H picks the
    position), of one track or of many (as :func:`update`)."""
    r2 = np.square(r)[..., None, None]
    return np.asarray(z, float) - x[..., :2], P[..., :2, :2] + r2 * _EYE2


def _mahalanobis2(y: np.ndarray, a, b, c) -> np.ndarray:
    """y^T S^-1 y for innovations `y` (..., 2) and the 2 x 2 covariance S = [[a, b], [b, c]],
    in closed form (any broadcast shape)."""
    return (c * y[..., 0] ** 2 - 2.0 * b * y[..., 0] * y[..., 1] + a * y[..., 1] ** 2) / (a * c - b * b)


def update(x: np.ndarray, P: np.ndarray, z: np.ndarray, r) -> tuple[np.ndarray, np.ndarray]:
    """Kalman update with a position measurement `z` of standard deviation `r` [m] (Joseph
    form), of one track (x (4,), P (4, 4), z (2,), r) or of many at once (x (T, 4),
    P (T, 4, 4), z (T, 2), r (T,)): the same arithmetic either way."""
    y, S = innovation(x, P, z, r)
    det = S[..., 0, 0] * S[..., 1, 1] - S[..., 0, 1] * S[..., 1, 0]
    inv = np.stack([np.stack([S[..., 1, 1], -S[..., 0, 1]], axis=-1),
                    np.stack([-S[..., 1, 0], S[..., 0, 0]], axis=-1)], axis=-2) / det[..., None, None]
    K = P[..., :, :2] @ inv
    IKH = np.broadcast_to(_EYE4, P.shape).copy()
    IKH[..., :, :2] -= K
    KT = np.swapaxes(K, -1, -2)
    return x + (K @ y[..., None])[..., 0], IKH @ P @ np.swapaxes(IKH, -1, -2) + np.square(r)[..., None, None] * (K @ KT)


def _measurement_std(d: Detection, config: TrackerConfig) -> float:
    return max(config.measurement_std, (1.0 if d.clipped else config.extent_std_fraction) * d.extent)


def _anchored(tr: Track, x: np.ndarray, P: np.ndarray, d: Detection, config: TrackerConfig
              ) -> tuple[np.ndarray, int] | None:
    """(z, the end it came through) of the update of the predicted track (x, P) by `d`
    through an end (``anchor_ends``), at ``measurement_std``; None for an update through the
    middle of the detection at its own standard deviation. A detection clipped at one end
    only measures the centre as its other end plus that end's anchor (the offset from it to
    the centre when it was last seen): a fixed point of the hull, not the middle of what
    shows, which slides along the hull. Not where no anchor is known, nor where the
    anchored centre falls outside the gate (the view's end has moved to another corner)."""
    if tr.anchors is None or d.ends is None or d.ends_clipped[0] == d.ends_clipped[1]:
        return None
    e = 1 if d.ends_clipped[0] else 0
    anchor = tr.anchors[e]
    if not np.isfinite(anchor).all():
        return None
    z = d.ends[e] + anchor
    y, S = innovation(x, P, z, config.measurement_std)
    if _mahalanobis2(y, S[0, 0], S[0, 1], S[1, 1]) > config.gate:
        return None
    return z, e


def _anchors(d: Detection, x: np.ndarray, held: int | None, before: np.ndarray | None,
             config: TrackerConfig) -> np.ndarray | None:
    """A track's anchors after its update to `x` by `d` through the end `held` (or None,
    :func:`_anchored`): that end keeps its anchor, each other unclipped end gets its
    offset to the updated centre, and a clipped end none (both clipped: None)."""
    if not config.anchor_ends or d.ends is None or all(d.ends_clipped):
        return None
    if not any(d.ends_clipped):
        return frozen(x[:2] - d.ends)
    out = np.full((2, 2), np.nan)
    k = 1 if d.ends_clipped[0] else 0
    out[k] = before[k] if k == held else x[:2] - d.ends[k]
    return frozen(out)


def _moving_evidence(x: np.ndarray, P: np.ndarray, config: TrackerConfig) -> bool:
    v = x[2:]
    if float(np.hypot(*v)) < config.min_speed:
        return False
    return float(v @ np.linalg.solve(P[2:, 2:], v)) > config.moving_test


def _vote(moved: int, d: Detection, x, P, offsets, config: TrackerConfig) -> int:
    """+1 (moving), -1 (static) or 0 (no evidence) from one update with `moved` returns in
    free space (:func:`_free_counts`). A clipped view's velocity says nothing, but its
    returns in free space still do."""
    if offsets is not None and moved >= config.free_points:
        return 1
    if d.clipped:
        return 0
    if offsets is None:   # no pings kept: the velocity test alone
        return 1 if _moving_evidence(x, P, config) else -1
    return 0 if _moving_evidence(x, P, config) else -1


def in_view(position: np.ndarray, extent: float, ping: Ping, offsets: np.ndarray, max_range: float) -> bool:
    """Whether a body at `position` of `extent` [m] could be seen from the ping's pose: its
    centre within the fan's bearings, its near side within the range."""
    bearing = float(local_bearings(np.asarray(position, float)[None, :2], ping.pose)[0])
    near = float(np.hypot(*(np.asarray(position[:2]) - ping.pose[:2]))) - extent
    return float(offsets.min()) <= bearing <= float(offsets.max()) and near <= max_range


def _coasted(tr: Track, x: np.ndarray, P: np.ndarray, t: float, dt: float, ping: Ping | None, offsets,
             max_range: float, config: TrackerConfig) -> float | None:
    """The unmatched track `tr` (predicted at `x`, covariance `P`) at time `t`, `dt` [s] after
    the last ping: its time missed in view if it is kept, None if it is dropped. A tentative
    track is kept tentative_coast_s after its last sighting, a static one max_coast_s. A
    MOVING one is dropped once it has been predicted in view, and not seen, for
    moving_coast_s in all since its last sighting (then it is not where it is predicted),
    unseen_coast_s after that sighting whatever the view, or once its position's standard
    deviation exceeds max_position_std; without the ping, moving_coast_s after it."""
    since = t - tr.t_seen
    if tr.cls == TrackClass.TENTATIVE:
        return 0.0 if since <= config.tentative_coast_s else None
    if tr.cls != TrackClass.MOVING:
        return 0.0 if since <= config.max_coast_s else None
    if ping is None or offsets is None:
        return 0.0 if since <= config.moving_coast_s else None
    missed = tr.missed_in_view_s + (dt if in_view(x, tr.extent, ping, offsets, max_range) else 0.0)
    lost = max(P[0, 0], P[1, 1]) > config.max_position_std ** 2
    return missed if missed <= config.moving_coast_s and since <= config.unseen_coast_s and not lost else None


def _kept(seen: tuple, t: float, config: TrackerConfig) -> tuple:
    """The entries of `seen` recent enough for the longest lag to pick."""
    return tuple(s for s in seen if s[0] >= t - 1.5 * max(config.free_lags_s))


def _classify(votes: int, hits: int, extent: float, was: TrackClass, config: TrackerConfig) -> TrackClass:
    if hits < config.confirm_hits:
        return TrackClass.TENTATIVE
    if extent > config.max_moving_extent:
        return TrackClass.STATIC
    if votes >= config.moving_votes or (was == TrackClass.MOVING and votes > 0):
        return TrackClass.MOVING
    return TrackClass.STATIC


# -- one ping -----------------------------------------------------------------------------------
def step(state: TrackerState, found: list[Detection], t: float, config: TrackerConfig, ping: Ping | None = None,
         offsets: np.ndarray | None = None, max_range: float = math.inf) -> TrackerState:
    """The tracks after the detections `found` of a ping at time `t` [s]. With the `ping`
    itself (:func:`ping_of`) and the beams' `offsets`, it is kept for the free-space test
    of later pings; without, moving and static are told by the filter's velocity alone."""
    dt = max(0.0, t - state.t)
    predicted = []
    if state.tracks:   # every track at once
        X, P_all = predict(np.array([tr.x for tr in state.tracks]), np.array([tr.P for tr in state.tracks]), dt,
                           config.accel_std)
        predicted = [(tr, X[i], P_all[i]) for i, tr in enumerate(state.tracks)]
    # Gated pairs, nearest first (squared Mahalanobis distance).
    pairs = []
    if predicted and found:
        centres = np.array([d.centre for d in found])                       # (J, 2)
        stds = np.array([_measurement_std(d, config) for d in found])     # (J,)
        r2 = stds ** 2
        # S = P_pp + r^2 I for every track and detection at once, inverted in closed form (2 x 2).
        y = centres[None, :, :] - X[:, None, :2]                            # (T, J, 2)
        a, b, c = P_all[:, 0, 0, None] + r2, P_all[:, 0, 1, None], P_all[:, 1, 1, None] + r2
        m2 = _mahalanobis2(y, a, b, c)
        near = (m2 <= config.gate) | (np.hypot(y[..., 0], y[..., 1]) <= config.gate_min_m)
        pairs = [(float(m2[i, j]), int(i), int(j)) for i, j in zip(*np.nonzero(near))]
    pairs.sort()
    track_of, detection_of_track = {}, {}
    for _, i, j in pairs:
        if i not in detection_of_track and j not in track_of:
            track_of[j], detection_of_track[i] = i, j
    # The free-space evidence of every matched track that can still be MOVING, at once.
    voting = {i: j for i, j in detection_of_track.items()
              if found[j].points is not None and max(predicted[i][0].extent, found[j].extent
                                                     if not found[j].clipped else 0.0) <= config.max_moving_extent}
    order = sorted(voting)
    moved = dict(zip(order, _free_counts([(predicted[i][0].seen, found[voting[i]]) for i in order], state.pings,
                                         ping, t, offsets, max_range, config)))
    # Every matched track's update at once.
    matched = sorted(detection_of_track)
    if matched:
        js = [detection_of_track[i] for i in matched]
        z, r, through = centres[js], stds[js], [None] * len(matched)
        if config.anchor_ends:
            for k, (i, j) in enumerate(zip(matched, js)):
                anchored = _anchored(predicted[i][0], X[i], P_all[i], found[j], config)
                if anchored is not None:
                    z[k], r[k], through[k] = anchored[0], config.measurement_std, anchored[1]
        X_up, P_up = update(X[matched], P_all[matched], z, r)
        updated = {i: (X_up[k], P_up[k], through[k]) for k, i in enumerate(matched)}
    tracks = []
    for i, (tr, x, P) in enumerate(predicted):
        j = detection_of_track.get(i)
        if j is None:
            missed = _coasted(tr, x, P, t, dt, ping, offsets, max_range, config)
            if missed is not None:
                tracks.append(dc.replace(tr, x=frozen(x), P=frozen(P), missed_in_view_s=missed))
            continue
        d = found[j]
        x, P, held = updated[i]
        votes = tr.votes
        extent = max(tr.extent, d.extent) if not d.clipped else tr.extent
        if held is not None:   # a fixed point of the hull reaches at least this far along it
            extent = max(extent, float(np.hypot(*(d.points - x[:2]).T).max()))
        seen = tr.seen
        if extent <= config.max_moving_extent:   # a larger one is STATIC whatever the votes
            votes = max(0, votes + _vote(int(moved.get(i, 0)), d, x, P, offsets, config))
            # Kept every half the shortest lag: enough for each lag to find one near it.
            if d.points is not None and (not seen or t - seen[-1][0] >= 0.5 * min(config.free_lags_s) - 1e-9):
                seen = _kept(seen, t, config) + ((t, d.points),)
        else:
            seen = ()
        hits = tr.hits + 1
        tracks.append(Track(tr.id, frozen(x), frozen(P), extent, hits, votes, t,
                            _classify(votes, hits, extent, tr.cls, config), seen,
                            anchors=_anchors(d, x, held, tr.anchors, config)))
    next_id = state.next_id
    for j, d in enumerate(found):
        if j in track_of:
            continue
        P = np.diag([_measurement_std(d, config) ** 2] * 2 + [config.initial_speed_std ** 2] * 2)
        x = np.array([*d.centre, 0.0, 0.0])
        tracks.append(Track(next_id, frozen(x), frozen(P), d.extent, 1, 0, t,
                            _classify(0, 1, d.extent, TrackClass.TENTATIVE, config),
                            () if d.points is None else ((t, d.points),), anchors=_anchors(d, x, None, None, config)))
        next_id += 1
    pings = state.pings
    if ping is not None:   # oldest first: drop from the front what no lag can pick
        horizon = t - 1.5 * max(config.free_lags_s)
        k = 0
        while k < len(pings) and pings[k].t < horizon:
            k += 1
        pings = pings[k:] + (ping,)
    return TrackerState(tuple(tracks), next_id, t, pings)


TRACK_FIELDS = ("id", "cls", "x", "y", "vx", "vy", "pxx", "pxy", "pyy", "pvxvx", "pvxvy", "pvyvy", "extent")
"""The entries of one track in :func:`tracks_vector`, in order."""


def tracks_vector(state: TrackerState, max_tracks: int) -> np.ndarray:
    """The confirmed tracks as a flat vector of `max_tracks` rows of TRACK_FIELDS, unused rows
    NaN (for a logged output port)."""
    out = np.full((max_tracks, len(TRACK_FIELDS)), np.nan)
    confirmed = [tr for tr in state.tracks if tr.cls != TrackClass.TENTATIVE][:max_tracks]
    for k, tr in enumerate(confirmed):
        P = tr.P
        out[k] = [tr.id, int(tr.cls), *tr.x, P[0, 0], P[0, 1], P[1, 1], P[2, 2], P[2, 3], P[3, 3], tr.extent]
    return out.ravel()


def detections_from_ranges(ranges: np.ndarray, pose, offsets: np.ndarray, d_b: float, max_range: float,
                           config: TrackerConfig) -> list[Detection]:
    """The detections of one ping straight from its ranges (Eq 7-8's segmentation, without
    the rest of the perception: the tracker looks at every ping, the planner once a replan)."""
    from pgoa_drake.perception.segmentation import segment_beams
    from pgoa_drake.sensing.sonar import beam_points

    r = np.asarray(ranges, float)
    points = beam_points(r, np.asarray(pose, float)[:3], offsets)
    segments = [_Segment(points[a:b + 1], a, b, r[a:b + 1]) for a, b in segment_beams(points, d_b)]
    return detections(_Scan(segments), len(r), max_range, config)


@dc.dataclass(frozen=True)
class _Segment:
    points: np.ndarray
    first_beam: int
    last_beam: int
    ranges: np.ndarray


@dc.dataclass(frozen=True)
class _Scan:
    obstacles: list


# -- what the planners read ---------------------------------------------------------------------
def moving(state: TrackerState | None) -> list[Track]:
    """The MOVING tracks of `state` (none for None)."""
    return [] if state is None else [tr for tr in state.tracks if tr.cls == TrackClass.MOVING]


def split_returns(points: np.ndarray, tracks: list[Track], margin: float) -> tuple[np.ndarray, np.ndarray]:
    """`points` (K, 2) as (static, moving): a return within a moving track's extent plus
    `margin` [m] of its centre is the track's, kept out of the obstacle memory (it would
    leave a wake of phantom walls)."""
    pts = np.asarray(points, float).reshape(-1, 2)
    if not tracks or not len(pts):
        return pts, np.zeros((0, 2))
    mine = np.zeros(len(pts), bool)
    for tr in tracks:
        mine |= np.hypot(*(pts - tr.position).T) <= tr.extent + margin
    return pts[~mine], pts[mine]


def predicted_movers(tracks: list[Track], t_tracks: float, times: np.ndarray, sigmas: float) -> np.ndarray:
    """(T, N, 3): each moving track's predicted centre at `times` (N,) [s] and its radius there,
    its extent plus `sigmas` standard deviations of its predicted position (the larger axis's,
    grown by the velocity's covariance), from its estimate at `t_tracks`."""
    tau = np.asarray(times, float) - t_tracks
    out = np.empty((len(tracks), len(tau), 3))
    for i, tr in enumerate(tracks):
        P = tr.P
        var_x = P[0, 0] + 2.0 * tau * P[0, 2] + tau * tau * P[2, 2]
        var_y = P[1, 1] + 2.0 * tau * P[1, 3] + tau * tau * P[3, 3]
        out[i, :, 0] = tr.x[0] + tau * tr.x[2]
        out[i, :, 1] = tr.x[1] + tau * tr.x[3]
        out[i, :, 2] = tr.extent + sigmas * np.sqrt(np.maximum(var_x, var_y))
    return out


def mover_gaps(points: np.ndarray, movers) -> tuple[np.ndarray, np.ndarray]:
    """(gap (..., T, N), offset (..., T, N, 2)): for `points` (..., N, 2) and `movers` (T, N,
    3) (:func:`predicted_movers`), |p_k - c_tk| - rho_tk and p_k - c_tk, mover by mover, step
    by step."""
    off = points[..., None, :, :] - movers[:, :, :2]
    return np.hypot(off[..., 0], off[..., 1]) - movers[:, :, 2], off
