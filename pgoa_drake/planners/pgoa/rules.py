"""Avoidance rules and guidance points of PGOA (Sec 4.2, 4.5.1, 4.5.3; Eq 20-21, 30-42, 48-53).

Sides are +1 = left (counter-clockwise, the paper's beams 1-40 side) and -1 = right.
Bearings are relative to the AUV heading, counter-clockwise positive, in [-pi, pi).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from pgoa_drake.planners import geometry
from pgoa_drake.perception import ObstacleClass, PerceivedObstacle
from pgoa_drake.perception.zones import EtaClass, Zone
from pgoa_drake.vehicle.kinematics import wrap_angle

LEFT, RIGHT = 1, -1


def unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def bearing_of(point, pose) -> float:
    """Bearing of a world point relative to the heading of pose (x, y, psi)."""
    return float(wrap_angle(math.atan2(point[1] - pose[1], point[0] - pose[0]) - pose[2]))


def segment_clearance(points: np.ndarray, start, end) -> float:
    """Smallest distance from `points` (K, 2) to the segment start-end (inf if K = 0)."""
    return float(geometry.segment_clearance(np.asarray(start, float)[:2], np.asarray(end, float)[:2], points))


def path_blocked(points: np.ndarray, position, target, width: float, length: float) -> bool:
    """Sec 4.4(1): is the straight way to the target, up to `length`, within `width` of a
    remembered obstacle point? (No: move toward the virtual target, the minimum-cost way.)"""
    p, t = np.asarray(position, float)[:2], np.asarray(target, float)
    d = float(np.hypot(*(t - p)))
    end = t if d <= length else p + (t - p) * (length / d)
    return segment_clearance(points, p, end) < width


# -- Rule 1 and Rule 2 (Sec 4.2) --------------------------------------------------------------
def rule1_side(obstacle_class: ObstacleClass, lam_l: float, lam_r: float) -> int:
    """Rule 1: LB -> pass on the left (1a), RBO -> on the right (1b), BO / UBO -> the side
    "close to the virtual target" (1c): the way round that turns less from it, measured as
    in Eq 20 (lambda_r > lambda_l: left). So an obstacle on the left of a target dead ahead
    is passed on the right, as in Sec 4.5.1 step 4."""
    if obstacle_class == ObstacleClass.LB:
        return LEFT
    if obstacle_class == ObstacleClass.RBO:
        return RIGHT
    return LEFT if lam_r > lam_l else RIGHT


def side_deviations(left_edge: float, right_edge: float, target_bearing: float,
                    clearance_angle: float) -> tuple[float, float]:
    """lambda_l, lambda_r of Eq 20: how far the way round each edge turns from the target."""
    lam_l = abs(float(wrap_angle(left_edge + clearance_angle - target_bearing)))
    lam_r = abs(float(wrap_angle(right_edge - clearance_angle - target_bearing)))
    return lam_l, lam_r


def rule2_side(distance_to_target: float, lam_l: float, lam_r: float, r_min_right: float,
               delta: float = 0.5) -> int:
    """Rule 2a, Eq 20-21: in an emergency choose the side that turns less from the target.

    Eq 21 (reading): turn left iff D_v sin(lambda_r) - 2 R_min^delta > D_v sin(lambda_l), with
    R_min the expected maximum turning radius on the right (a roomy right turn, large R,
    discounts the right side's deviation); sgn(R_min) = 1 for the radii here. With
    R_min = 0 it reduces to Eq 20 (lambda_r > lambda_l: left).
    """
    r_term = 2.0 * (max(r_min_right, 0.0) ** delta if math.isfinite(r_min_right) else 0.0)
    s = lambda lam: math.sin(min(lam, math.pi / 2))   # deviations past 90 deg count as 90
    return LEFT if distance_to_target * s(lam_r) - r_term > distance_to_target * s(lam_l) else RIGHT


# -- guidance points for a simple convex obstacle (Sec 4.5.1 steps 4-5) --------------------------
def edge_guidance_point(obstacle: PerceivedObstacle, pose, side: int, offset: float) -> np.ndarray:
    """Eq 37-42 (their evident intent): a point beyond the obstacle's edge on `side`.

    The printed formulas mix points and ratios dimensionally (e.g. S_80 / P_psi); what they
    do in Fig. 10 is place the guidance point past the edge return (our beam `first_beam`
    for the left edge, `last_beam` for the right), pushed out perpendicular to the line of
    sight by `offset` (D_s plus a margin), so passing through it clears the obstacle.
    """
    edge = obstacle.points[0] if side == LEFT else obstacle.points[-1]
    sight = math.atan2(edge[1] - pose[1], edge[0] - pose[0])
    return np.asarray(edge, float) + offset * unit(sight + side * math.pi / 2)


def fan_edge_point(pose, side: int, fov: float, distance: float) -> np.ndarray:
    """Step 5: P_guide = S_1 or S_80, the fan's edge on `side`, at `distance` [m]."""
    return np.asarray(pose[:2], float) + distance * unit(pose[2] + side * 0.5 * fov)


def simple_guidance_point(obstacle: PerceivedObstacle, pose, side: int, *, offset: float,
                          fov: float, fan_distance: float) -> tuple[np.ndarray, int]:
    """Steps 4-5: Hobs -> past the edge (Eq 37-42, then step 6, straight LOS); OHobs / Eobs
    -> the fan edge S_1 / S_80 (then step 7, arc guidance). Returns (point, step)."""
    edge_inside = (obstacle.obstacle_class in (ObstacleClass.BO, ObstacleClass.LB) if side == LEFT
                   else obstacle.obstacle_class in (ObstacleClass.BO, ObstacleClass.RBO))
    if obstacle.eta_class == EtaClass.HOBS and edge_inside:
        return edge_guidance_point(obstacle, pose, side, offset), 6
    return fan_edge_point(pose, side, fov, fan_distance), 7


def is_emergency(obstacle: PerceivedObstacle) -> bool:
    """Eq 35: EOA when the nearest return is inside l_d."""
    return obstacle.zone == Zone.EOA


# -- dense convex obstacles (Sec 4.5.3, Eq 48-53) ------------------------------------------------
@dc.dataclass(frozen=True)
class GapCandidate:
    point: np.ndarray
    """Candidate guidance point P_{j,i,guide} (Eq 48)."""
    width: float
    """Gap width l_j (Eq 50); inf for the open side beyond the outermost obstacle."""
    bearing: float
    """Bearing of the point from the AUV, relative to its heading."""
    distance: float
    """rho_d: distance of the point from the AUV."""


def width_factor(width: float, length: float) -> float:
    """Eq 51: lambda_s = 0 for a gap <= 4 l_o, sqrt(|G - 4 l_o| / (6 l_o)) up to 6 l_o, then 1.

    (At 6 l_o the middle branch gives sqrt(1/3), so the factor jumps to 1 there, as printed.)
    """
    if width <= 4.0 * length:
        return 0.0
    if width < 6.0 * length:
        return math.sqrt(abs(width - 4.0 * length) / (6.0 * length))
    return 1.0


def selection_factor(candidate: GapCandidate, target_bearing: float, length: float,
                     gamma_c: float, half_fov: float) -> float:
    """Eq 52 (reading): lambda_c = lambda_s - gamma_c |bearing - target bearing| / (fov / 2).

    The printed rho_d sin(phi) gamma_c + lambda_s grows with the candidate's distance and its
    angle, which would favour far, oblique gaps; the surrounding text asks the opposite
    (gaps that keep the AUV near its course to the target). We keep lambda_s and weigh the
    turn away from the target by the attenuation factor gamma_c = 0.5.
    """
    turn = abs(float(wrap_angle(candidate.bearing - target_bearing)))
    return width_factor(candidate.width, length) - gamma_c * turn / half_fov


def closest_pair(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    d2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
    i, j = np.unravel_index(int(np.argmin(d2)), d2.shape)
    return a[i], b[j], float(math.sqrt(d2[i, j]))


def gap_candidates(obstacles: list[PerceivedObstacle], pose, *, offset: float) -> list[GapCandidate]:
    """Eq 48-50: a candidate in every gap between neighbouring obstacles (midpoint of their
    closest returns, width = that distance), and past each outer obstacle's visible edge."""
    pos = np.asarray(pose[:2], float)
    out = []

    def make(point, width):
        return GapCandidate(np.asarray(point, float), width, bearing_of(point, pose),
                            float(np.hypot(*(np.asarray(point) - pos))))

    for left, right in zip(obstacles[:-1], obstacles[1:]):
        p, q, width = closest_pair(left.points, right.points)
        out.append(make(0.5 * (p + q), width))
    first, last = obstacles[0], obstacles[-1]
    if first.obstacle_class in (ObstacleClass.BO, ObstacleClass.LB):
        out.append(make(edge_guidance_point(first, pose, LEFT, offset), math.inf))
    if last.obstacle_class in (ObstacleClass.BO, ObstacleClass.RBO):
        out.append(make(edge_guidance_point(last, pose, RIGHT, offset), math.inf))
    return out


def choose_gap(candidates: list[GapCandidate], target_bearing: float, length: float,
               gamma_c: float, half_fov: float, min_width: float = 0.0) -> GapCandidate | None:
    """Eq 53: the candidate with the best selection factor among gaps wider than 4 l_o (and
    at least `min_width`: the planner asks for room to keep half the safety distance)."""
    usable = [c for c in candidates if width_factor(c.width, length) > 0.0 and c.width >= min_width]
    if not usable:
        return None
    scores = [selection_factor(c, target_bearing, length, gamma_c, half_fov) for c in usable]
    return usable[int(np.argmax(scores))]


# -- vortex obstacles (Sec 4.5.2, Eq 47) ---------------------------------------------------------
def mapped_guidance_segment(wall: np.ndarray, anchor: np.ndarray, position) -> np.ndarray:
    """Eq 47: p_gv = wall points - P_ov with the mapping vector P_ov = p_o - p_v.

    p_o is the wall point `anchor` and p_v the point the AUV should hold beside it
    (`position`): the wall's own shape, translated to pass through p_v, is the predicted
    guidance segment (the orange segment of Fig. 11).
    """
    return np.asarray(wall, float) - (np.asarray(anchor, float) - np.asarray(position, float)[:2])


def blocked_bearing_fraction(points: np.ndarray, position, radius: float, bins: int = 36) -> float:
    """Share of directions round the AUV with a remembered obstacle within `radius` (hemmed in)."""
    if len(points) == 0:
        return 0.0
    d = points - np.asarray(position, float)[:2]
    near = np.hypot(d[:, 0], d[:, 1]) <= radius
    if not near.any():
        return 0.0
    angles = np.arctan2(d[near, 1], d[near, 0])
    idx = np.floor((angles + math.pi) / (2 * math.pi) * bins).astype(int) % bins
    return len(np.unique(idx)) / bins
