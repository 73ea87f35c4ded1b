"""Obstacle tracking across pings: association with gating, a constant-velocity Kalman
filter per track, and static / moving classification (issue 14; beyond the paper).

Each ping's perceived obstacles (:mod:`pgoa_drake.perception.perception`) become
:class:`Detection` s, the centroid and extent of their returns. :func:`step` predicts every
track to the ping time, associates detections with tracks by global-nearest-neighbour on the
Mahalanobis distance inside a chi-square gate, updates the matched tracks, starts tentative
tracks from the detections left over, and drops tracks not seen for ``max_coast_s``.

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
track with its extent as its noise, but starts none and casts no vote.

The filter is a small numpy one (about 30 lines, predict and update in closed form for
4 states): a library such as filterpy adds a dependency, unmaintained since 2018, for
the same equations. The association is greedy over the gated pairs in order of distance:
with at most a few tens of tracks it picks the same pairs as an optimal assignment except
in near-ties, and needs no scipy.

Pure numpy; no Drake.
"""

from __future__ import annotations

import dataclasses as dc
import enum
import math
from typing import ClassVar

import numpy as np

from pgoa_drake import limits as lim
from pgoa_drake.immutable import Immutable, frozen

CHI2_2DOF_99 = 9.2103
"""The 99 % point of the chi-square distribution with 2 degrees of freedom."""


@dc.dataclass
class TrackerConfig:
    """Thresholds of :func:`step`."""

    accel_std: float = 0.1
    """Process noise: the standard deviation of a track's unmodelled acceleration [m/s^2]
    (a vessel holding course and speed; a turning one needs more)."""
    measurement_std: float = 2.0
    """Least standard deviation of a detection's centroid in x and y [m]; a detection's own
    is the larger of this and a quarter of its extent."""
    gate: float = CHI2_2DOF_99
    """A detection may update a track only within this squared Mahalanobis distance."""
    gate_min_m: float = 10.0
    """...or within this distance of the track's predicted centre [m], whatever its
    covariance (a new track's is large, a long-lived one's may be too small)."""
    initial_speed_std: float = 3.0
    """Velocity standard deviation of a new track [m/s] (about the fastest vessel)."""
    confirm_hits: int = 3
    """Updates before a tentative track is classified."""
    max_coast_s: float = 5.0
    """A track not updated for this long is dropped [s] (it survives shorter occlusions)."""
    tentative_coast_s: float = 0.5
    """A tentative track not updated for this long is dropped [s]."""
    min_speed: float = 0.3
    """Speeds below this never count as moving [m/s]."""
    moving_test: float = CHI2_2DOF_99
    """An update votes 'moving' when v^T P_v^-1 v exceeds this (and the speed min_speed)."""
    moving_votes: int = 5
    """A track is MOVING once its moving votes exceed its static ones by this many; it
    stays MOVING until they no longer exceed them."""
    max_moving_extent: float = 70.0
    """A track whose extent (largest distance of a return from its centroid) exceeds this
    is STATIC [m]: vessels are 5-60 m."""
    edge_beams: int = 1
    """A detection whose first or last beam is within this many beams of the fan's edge
    is clipped."""
    range_fraction: float = 0.95
    """A detection with a return beyond this fraction of the sonar range is clipped."""
    merge_distance: float = 8.0
    """Perceived obstacles whose returns come within this of each other are one detection
    [m]: a vessel's bow and side split where the range jumps."""
    free_lags_s: list[float] = dc.field(default_factory=lambda: [1.0, 2.0, 4.0, 8.0])
    """How long ago the pings are that a return is checked against for free space [s]: a
    vessel at 0.5 m/s clears free_margin after about 6 s, one at 2 m/s after 1.5 s."""
    free_margin: float = 3.0
    """A return is in free space only where the earlier beams reached this much beyond it [m]
    (about 4 sigma of the range noise at 80 m, and the heading noise's sideways error)."""
    free_points: int = 2
    """Returns in free space that make an update vote moving."""

    BOUNDS: ClassVar[dict] = {
        "accel_std": lim.positive(100.0, "m/s^2"), "measurement_std": lim.DISTANCE, "gate": lim.positive(1e6),
        "gate_min_m": lim.MARGIN, "initial_speed_std": lim.SPEED, "confirm_hits": lim.count(1, 1000),
        "max_coast_s": lim.HOLD, "tentative_coast_s": lim.HOLD, "min_speed": lim.at_least(0.0, lim.MAX_SPEED, "m/s"),
        "moving_test": lim.positive(1e6), "moving_votes": lim.count(1, 1000), "max_moving_extent": lim.DISTANCE,
        "edge_beams": lim.count(0, lim.MAX_BEAMS), "range_fraction": lim.positive(1.0),
        "merge_distance": lim.MARGIN, "free_lags_s": lim.Items(lim.positive(lim.MAX_TIME, "s"), 1, 16, "lags"),
        "free_margin": lim.MARGIN, "free_points": lim.count(1, lim.MAX_BEAMS)}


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
    index: int = -1
    """The obstacle's index in its Perception (-1: none)."""
    points: np.ndarray | None = None
    """Its returns' world points (m, 2), read-only (None: no free-space test)."""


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
    matched: tuple[int, ...] = ()
    """For each detection of the last step, the id of the track it updated or started
    (-1: none)."""
    pings: tuple[Ping, ...] = ()
    """The pings of the last max(free_lags_s) seconds, oldest first."""


def ping_of(t: float, pose, ranges, max_range: float) -> Ping:
    r = np.asarray(ranges, float)
    return Ping(float(t), frozen(np.asarray(pose, float)[:3].copy()), frozen(np.where(r > 0.0, r, max_range)))


def in_free_space(points: np.ndarray, ping: Ping, offsets: np.ndarray, max_range: float, margin: float) -> np.ndarray:
    """Which world `points` (m, 2) `ping` looked through: inside its fan, with both beams
    either side of the point's bearing reaching more than `margin` beyond it (and the point
    more than `margin` inside the sonar's range)."""
    d = np.asarray(points, float) - ping.pose[:2]
    rho = np.hypot(d[:, 0], d[:, 1])
    bearing = (np.arctan2(d[:, 1], d[:, 0]) - ping.pose[2] + math.pi) % (2.0 * math.pi) - math.pi
    n = len(offsets)
    k = (offsets[0] - bearing) / (offsets[0] - offsets[-1]) * (n - 1)   # fractional beam, 0 = leftmost
    lo = np.floor(k).astype(int)
    inside = (lo >= 0) & (lo < n - 1)
    lo = np.clip(lo, 0, n - 2)
    reach = np.minimum(ping.reach[lo], ping.reach[lo + 1])
    return inside & (rho + margin < reach) & (rho + margin < max_range)


def _lagged(times: np.ndarray, t: float, lag: float) -> int | None:
    """Index of the time nearest t - lag, if within half the lag of it."""
    if not len(times):
        return None
    k = int(np.argmin(np.abs(times - (t - lag))))
    return k if abs(times[k] - (t - lag)) <= 0.5 * lag else None


def _free_votes(d: Detection, seen: tuple, pings: tuple[Ping, ...], ping: Ping | None, t: float, offsets,
                max_range: float, config: TrackerConfig) -> int:
    """How many returns moved: the detection's in free space of the pings free_lags_s before
    `t` (advancing), or the track's of then in this `ping`'s free space (receding)."""
    if d.points is None or offsets is None:
        return 0
    ping_times = np.array([p.t for p in pings])
    seen_times = np.array([s[0] for s in seen])
    free = np.zeros(len(d.points), bool)
    vacated = 0
    for lag in config.free_lags_s:
        k = _lagged(ping_times, t, lag)
        if k is not None:
            free |= in_free_space(d.points, pings[k], offsets, max_range, config.free_margin)
        k = _lagged(seen_times, t, lag)
        if k is not None and ping is not None:
            vacated = max(vacated, int(in_free_space(seen[k][1], ping, offsets, max_range, config.free_margin).sum()))
    return max(int(free.sum()), vacated)


def detection_of(points: np.ndarray, first_beam: int, last_beam: int, ranges: np.ndarray, n_beams: int,
                 max_range: float, config: TrackerConfig, index: int = -1) -> Detection:
    """A :class:`Detection` from one obstacle's world `points` (m, 2) in beam order, its beams
    and their `ranges`. Its centre is the midpoint of its first and last returns: the
    middle of the face the sonar sees, which moves with the obstacle wherever it is in the
    fan (the mean of the returns leans towards the middle of the fan, where beams are denser)."""
    pts = np.asarray(points, float)
    centre = 0.5 * (pts[0] + pts[-1])
    extent = float(np.hypot(*(pts - centre).T).max())
    clipped = (first_beam < config.edge_beams or last_beam > n_beams - 1 - config.edge_beams
               or bool((np.asarray(ranges) > config.range_fraction * max_range).any()))
    return Detection(frozen(centre), extent, bool(clipped), index, frozen(pts))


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
    obstacles, neighbours within ``merge_distance`` joined (``index``: the first's)."""
    obs = perception.obstacles
    out = []
    for group in _groups(obs, config.merge_distance):
        parts = [obs[i] for i in group]
        out.append(detection_of(np.concatenate([o.points for o in parts]), parts[0].first_beam, parts[-1].last_beam,
                                np.concatenate([o.ranges for o in parts]), n_beams, max_range, config, group[0]))
    return out


# -- the constant-velocity filter ------------------------------------------------------------------
def predict(x: np.ndarray, P: np.ndarray, dt: float, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """Constant-velocity prediction over `dt` [s] with white-acceleration process noise."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    q = accel_std ** 2
    g = np.array([[dt ** 4 / 4.0, dt ** 3 / 2.0], [dt ** 3 / 2.0, dt ** 2]]) * q
    Q = np.zeros((4, 4))
    Q[np.ix_([0, 2], [0, 2])] = g
    Q[np.ix_([1, 3], [1, 3])] = g
    return F @ x, F @ P @ F.T + Q


def innovation(x: np.ndarray, P: np.ndarray, z: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    """The innovation y = z - H x and its covariance S = H P H^T + r^2 I (H picks the position)."""
    return np.asarray(z, float) - x[:2], P[:2, :2] + (r * r) * np.eye(2)


def update(x: np.ndarray, P: np.ndarray, z: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Kalman update with a position measurement `z` of standard deviation `r` [m] (Joseph form)."""
    y, S = innovation(x, P, z, r)
    K = P[:, :2] @ np.linalg.inv(S)
    IKH = np.eye(4)
    IKH[:, :2] -= K
    return x + K @ y, IKH @ P @ IKH.T + (r * r) * (K @ K.T)


def _measurement_std(d: Detection, config: TrackerConfig) -> float:
    return max(config.measurement_std, (1.0 if d.clipped else 0.25) * d.extent)


def _moving_evidence(x: np.ndarray, P: np.ndarray, config: TrackerConfig) -> bool:
    v = x[2:]
    if float(np.hypot(*v)) < config.min_speed:
        return False
    return float(v @ np.linalg.solve(P[2:, 2:], v)) > config.moving_test


def _vote(d: Detection, x, P, seen, pings, ping, t: float, offsets, max_range: float, config: TrackerConfig) -> int:
    """+1 (moving), -1 (static) or 0 (no evidence) from one update."""
    if offsets is None:   # no pings kept: the velocity test alone
        return 1 if _moving_evidence(x, P, config) else -1
    if _free_votes(d, seen, pings, ping, t, offsets, max_range, config) >= config.free_points:
        return 1
    return 0 if _moving_evidence(x, P, config) else -1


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
    predicted = []
    for tr in state.tracks:
        x, P = predict(tr.x, tr.P, max(0.0, t - state.t), config.accel_std)
        predicted.append((tr, x, P))
    # Gated pairs, nearest first (squared Mahalanobis distance).
    pairs = []
    for i, (tr, x, P) in enumerate(predicted):
        for j, d in enumerate(found):
            y, S = innovation(x, P, d.centre, _measurement_std(d, config))
            m2 = float(y @ np.linalg.solve(S, y))
            if m2 <= config.gate or float(np.hypot(*y)) <= config.gate_min_m:
                pairs.append((m2, i, j))
    pairs.sort()
    track_of, detection_of_track = {}, {}
    for _, i, j in pairs:
        if i not in detection_of_track and j not in track_of:
            track_of[j], detection_of_track[i] = i, j
    tracks, matched = [], [-1] * len(found)
    for i, (tr, x, P) in enumerate(predicted):
        j = detection_of_track.get(i)
        if j is None:
            coast = config.tentative_coast_s if tr.cls == TrackClass.TENTATIVE else config.max_coast_s
            if t - tr.t_seen <= coast:
                tracks.append(dc.replace(tr, x=frozen(x), P=frozen(P)))
            continue
        d = found[j]
        x, P = update(x, P, d.centre, _measurement_std(d, config))
        votes = tr.votes
        extent = max(tr.extent, d.extent) if not d.clipped else tr.extent
        seen = tr.seen
        if not d.clipped:
            votes = max(0, votes + _vote(d, x, P, seen, state.pings, ping, t, offsets, max_range, config))
            seen = _kept(seen, t, config) + ((t, d.points),)
        hits = tr.hits + 1
        tracks.append(Track(tr.id, frozen(x), frozen(P), extent, hits, votes, t,
                            _classify(votes, hits, extent, tr.cls, config), seen))
        matched[j] = tr.id
    next_id = state.next_id
    for j, d in enumerate(found):
        if j in track_of or d.clipped:
            continue
        P = np.diag([_measurement_std(d, config) ** 2] * 2 + [config.initial_speed_std ** 2] * 2)
        tracks.append(Track(next_id, frozen(np.array([*d.centre, 0.0, 0.0])), frozen(P), d.extent, 1, 0, t,
                            _classify(0, 1, d.extent, TrackClass.TENTATIVE, config),
                            () if d.points is None else ((t, d.points),)))
        matched[j] = next_id
        next_id += 1
    pings = state.pings
    if ping is not None:
        pings = tuple(p for p in pings if p.t >= t - 1.5 * max(config.free_lags_s)) + (ping,)
    return TrackerState(tuple(tracks), next_id, t, tuple(matched), pings)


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
