"""The perception stage: one sonar scan in, immutable obstacle descriptions out.

``perceive`` runs Sec 3.3-3.4 and Sec 4.1 / 4.5.1 steps 2-3 on one scan: segmentation
(Eq 7-8), classification (Sec 3.3), world points, hull and Bezier boundary (Eq 9-12),
nearest / farthest points, zone and fan share (Eq 30-36), and the expected maximum
turning radii (Eq 13-19).

The results are frozen dataclasses whose numpy arrays are read-only, and copying one
returns the same object: a Drake abstract output port hands the same value to every
reader, so the value must not be modifiable.
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np

from pgoa_drake.config import PerceptionConfig, SonarConfig
from pgoa_drake.immutable import Immutable, frozen
from pgoa_drake.perception.boundary import bezier_boundary, convex_hull, facing_chain
from pgoa_drake.perception.classification import ObstacleClass, classify
from pgoa_drake.perception.segmentation import grouping_distance, segment_beams
from pgoa_drake.perception.turning import beam_turning_radii, max_turning_radii
from pgoa_drake.perception.zones import (EtaClass, Zone, eta_class, extreme_indices,
                                         fan_share, zone_of)
from pgoa_drake.sensing.sonar import beam_offsets, beam_points

SUMMARY_FIELDS: tuple[str, ...] = (
    "n_obstacles", "n_BO", "n_LB", "n_RBO", "n_UBO", "nearest_distance")
"""Names of the entries of :meth:`Perception.summary_vector`, in order."""


@dc.dataclass(frozen=True, slots=True, eq=False)
class BeamReturn(Immutable):
    """One return of an obstacle: the nearest or the farthest (Eq 30-33)."""

    beam: int
    bearing: float
    """Beam angle relative to the heading [rad], CCW positive (world angle psi + bearing)."""
    distance: float
    """Range from the AUV [m]."""
    point: np.ndarray
    """World (x, y), read-only."""


@dc.dataclass(frozen=True, slots=True, eq=False)
class PerceivedObstacle(Immutable):
    """One segmented obstacle of a scan. Arrays are read-only."""

    first_beam: int
    """Leftmost beam of the obstacle (inclusive)."""
    last_beam: int
    """Rightmost beam (inclusive); the beams between all return."""
    obstacle_class: ObstacleClass
    ranges: np.ndarray
    """(m,) ranges of beams first_beam .. last_beam."""
    points: np.ndarray
    """(m, 2) world points of those returns, left to right (Eq 9-10)."""
    hull: np.ndarray
    """(h, 2) convex hull vertices, counter-clockwise (1 or 2 rows when degenerate)."""
    hull_chain: np.ndarray
    """(c, 2) the hull chain facing the AUV, from the first beam's to the last beam's
    return: the polygon that is smoothed."""
    boundary: np.ndarray
    """(n_boundary, 2) Bezier-smoothed facing boundary, left to right (Eq 11-12)."""
    nearest: BeamReturn
    farthest: BeamReturn
    zone: Zone
    """By the nearest distance (Eq 27, 35)."""
    eta_obs: float
    """Share of the fan between the obstacle's extreme beams (Eq 34)."""
    eta_class: EtaClass
    r_max_left: float
    """Expected maximum turning radius passing on the left (Eq 19); inf if no returns in
    the left half of the fan, 0 if one is within the safety distance."""
    r_max_right: float
    """Same for passing on the right (Eq 18)."""

    @property
    def n_returns(self) -> int:
        return self.last_beam - self.first_beam + 1


@dc.dataclass(frozen=True, slots=True, eq=False)
class Perception(Immutable):
    """Everything perceived in one scan."""

    pose: np.ndarray
    """(x, y, psi) the scan was taken from, read-only."""
    obstacles: tuple[PerceivedObstacle, ...]
    """In beam order, left to right."""
    nearest_distance: float
    """Nearest return over all obstacles [m]; inf when nothing returns."""
    class_counts: tuple[int, int, int, int]
    """Number of obstacles of each class, indexed by ObstacleClass (BO, LB, RBO, UBO)."""
    r_max_left: float
    """Minimum of the obstacles' r_max_left (inf if none)."""
    r_max_right: float
    """Minimum of the obstacles' r_max_right (inf if none)."""

    @property
    def n_obstacles(self) -> int:
        return len(self.obstacles)

    def nearest_obstacle(self) -> PerceivedObstacle | None:
        """The obstacle holding the nearest return (None if there is none)."""
        if not self.obstacles:
            return None
        return min(self.obstacles, key=lambda o: o.nearest.distance)

    def summary_vector(self) -> np.ndarray:
        """Floats named by SUMMARY_FIELDS; nearest_distance is 0 when nothing returns."""
        nearest = self.nearest_distance if self.obstacles else 0.0
        return np.array([len(self.obstacles), *self.class_counts, nearest], dtype=float)


@functools.lru_cache(maxsize=16)
def _offsets(n_beams: int, fov_deg: float) -> np.ndarray:
    return frozen(beam_offsets(SonarConfig(n_beams=n_beams, fov_deg=fov_deg)))


def _checked_ranges(ranges, sonar: SonarConfig) -> np.ndarray:
    r = np.array(ranges, dtype=float)  # a copy: obstacles keep slices of it
    if r.shape != (sonar.n_beams,):
        raise ValueError(f"ranges has shape {r.shape}, expected ({sonar.n_beams},) "
                         f"(n_beams)")
    bad = ~np.isfinite(r) | (r < 0.0) | (r > sonar.range)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        v = r[i]
        if np.isnan(v):
            raise ValueError(f"ranges[{i}] is NaN")
        if np.isinf(v):
            raise ValueError(f"ranges[{i}] is {v}")
        if v < 0.0:
            raise ValueError(f"ranges[{i}] = {v:g} is negative")
        raise ValueError(f"ranges[{i}] = {v:g} exceeds the sonar range {sonar.range:g}")
    return r


def _checked_pose(pose) -> np.ndarray:
    p = np.array(pose, dtype=float)
    if p.shape != (3,):
        raise ValueError(f"pose has shape {p.shape}, expected (3,) (x, y, psi)")
    if not np.isfinite(p).all():
        raise ValueError(f"pose {p.tolist()} is not finite")
    return p


def _beam_return(i: int, first: int, ranges: np.ndarray, points: np.ndarray,
                 offsets: np.ndarray) -> BeamReturn:
    beam = first + i
    return BeamReturn(beam, float(offsets[beam]), float(ranges[i]), frozen(points[i].copy()))


def _perceive_segment(first: int, last: int, ranges: np.ndarray, points: np.ndarray,
                      radii: np.ndarray, pose: np.ndarray, offsets: np.ndarray,
                      sonar: SonarConfig, config: PerceptionConfig) -> PerceivedObstacle:
    seg_ranges = ranges[first:last + 1]
    seg_points = points[first:last + 1]
    hull = convex_hull(seg_points)
    chain = facing_chain(hull, seg_points[0], seg_points[-1], pose)
    i_min, i_max = extreme_indices(seg_ranges)
    eta = fan_share(first, last, offsets, sonar.fov)
    r_left, r_right = max_turning_radii(radii, first, last)
    return PerceivedObstacle(
        first_beam=first,
        last_beam=last,
        obstacle_class=classify(first, last, sonar.n_beams),
        ranges=frozen(seg_ranges),
        points=frozen(seg_points),
        hull=frozen(hull),
        hull_chain=frozen(chain),
        boundary=frozen(bezier_boundary(chain, config.n_boundary)),
        nearest=_beam_return(i_min, first, seg_ranges, seg_points, offsets),
        farthest=_beam_return(i_max, first, seg_ranges, seg_points, offsets),
        zone=zone_of(float(seg_ranges[i_min]), config.l_s, config.l_d),
        eta_obs=eta,
        eta_class=eta_class(eta),
        r_max_left=r_left,
        r_max_right=r_right,
    )


def perceive(ranges, pose, sonar_config: SonarConfig,
             perception_config: PerceptionConfig) -> Perception:
    """Perceive one scan (Sec 3.3-3.4, Eq 7-19, 27-36).

    ``ranges``: n_beams ranges in beam order (beam 0 leftmost), 0 = no return, each in
    [0, sonar range]. ``pose``: (x, y, psi) of the AUV when the scan was taken.
    Raises ValueError (one line naming the problem) on a wrong length, NaN, inf,
    negative or out-of-range value, a bad pose or inconsistent configs.
    """
    perception_config.check(sonar_config)
    r = _checked_ranges(ranges, sonar_config)
    p = _checked_pose(pose)
    offsets = _offsets(sonar_config.n_beams, sonar_config.fov_deg)
    points = beam_points(r, p, offsets)
    d_b = grouping_distance(sonar_config.range, sonar_config.fov, sonar_config.n_beams,
                            perception_config.lambda_t)
    radii = beam_turning_radii(r, offsets, perception_config.safety_distance)
    obstacles = tuple(
        _perceive_segment(first, last, r, points, radii, p, offsets, sonar_config,
                          perception_config)
        for first, last in segment_beams(points, d_b))
    counts = [0, 0, 0, 0]
    for obstacle in obstacles:
        counts[obstacle.obstacle_class] += 1
    return Perception(
        pose=frozen(p),
        obstacles=obstacles,
        nearest_distance=min((o.nearest.distance for o in obstacles), default=math.inf),
        class_counts=tuple(counts),
        r_max_left=min((o.r_max_left for o in obstacles), default=math.inf),
        r_max_right=min((o.r_max_right for o in obstacles), default=math.inf),
    )
