"""Line-of-sight guidance (Eq 43-46): a `guidance` vector to heading-rate and speed commands."""

from __future__ import annotations

import math

import numpy as np

from pgoa_drake.config import AuvConfig, LosConfig
from pgoa_drake.guidance.vector import GuidanceMode
from pgoa_drake.vehicle.kinematics import wrap_angle


def cross_track(position, start, goal) -> tuple[float, float] | None:
    """(beta, eps) of the path start -> goal (Eq 43): beta = atan2(goal - start) its
    direction, eps = d sin(delta) the signed cross-track error, positive left of the path;
    None when start == goal."""
    gx, gy = goal
    if math.hypot(gx - start[0], gy - start[1]) < 1e-9:
        return None
    beta = math.atan2(gy - start[1], gx - start[0])
    d = math.hypot(gx - position[0], gy - position[1])
    # delta = angle of the path minus angle to the goal; eps > 0 means the AUV is left of it.
    delta = beta - math.atan2(gy - position[1], gx - position[0])
    return beta, d * math.sin(delta)


def los_point_heading(position, start, goal, lookahead: float) -> float:
    """Desired heading along the path start -> goal (Eq 43-44).

    alpha = asin(eps / Delta) when |eps| <= Delta, else +-pi/2 (Eq 44); psi_d = beta - alpha
    (:func:`cross_track`). With start == goal it points straight at the goal.
    """
    track = cross_track(position, start, goal)
    if track is None:
        return math.atan2(goal[1] - position[1], goal[0] - position[0])
    beta, eps = track
    alpha = math.asin(eps / lookahead) if abs(eps) <= lookahead else math.copysign(math.pi / 2, eps)
    return beta - alpha


def ilos_point_heading(position, start, goal, lookahead: float, sigma: float, integral: float) -> float:
    """Integral LOS (beyond the paper; Borhaug, Pavlov and Pettersen, CDC 2008):
    psi_d = beta - atan((eps + sigma y_int) / Delta). In a cross current the plain LOS
    (Eq 44) settles where its own angle cancels the drift, off the path; the integral y_int
    [m] (:func:`ilos_integral_rate`) builds that angle up instead, and eps goes to 0."""
    track = cross_track(position, start, goal)
    if track is None:
        return math.atan2(goal[1] - position[1], goal[0] - position[0])
    beta, eps = track
    return beta - math.atan((eps + sigma * integral) / lookahead)


def ilos_integral_rate(eps: float, integral: float, lookahead: float, sigma: float) -> float:
    """d y_int / dt = Delta eps / ((eps + sigma y_int)^2 + Delta^2) [m/s] (Borhaug et al. 2008):
    it winds up slowly far from the path, where the plain LOS term dominates anyway."""
    return lookahead * eps / ((eps + sigma * integral) ** 2 + lookahead * lookahead)


def los_arc_heading(position, centre, radius: float, direction: float, lookahead: float) -> float:
    """Desired heading to circle `centre` at `radius` (Eq 45-46).

    beta = atan2(centre - position); eps = |centre - position| - R. The paper's
    alpha = acos(|eps| / Delta) loses the side; we use the signed acos(clip(eps / Delta)),
    so alpha = 0 (head for the centre) far outside, pi/2 (tangent) on the circle and pi
    (head away) far inside; psi_d = beta - direction * alpha, direction +1 counter-clockwise.
    """
    dx, dy = centre[0] - position[0], centre[1] - position[1]
    beta = math.atan2(dy, dx)
    eps = math.hypot(dx, dy) - radius
    alpha = math.acos(min(max(eps / lookahead, -1.0), 1.0))
    return beta - direction * alpha


def speed_command(guidance: np.ndarray, auv: AuvConfig) -> float:
    """The commanded speed of `guidance` (never negative); cruise speed if it is not finite."""
    if not np.all(np.isfinite(guidance)):
        return auv.cruise_speed
    return max(float(guidance[7]), 0.0)


def heading_gain(los: LosConfig, auv: AuvConfig) -> float:
    """The heading controller's gain [1/s]: ``los.heading_gain`` if set, else the vehicle
    model's own (a vehicle whose steering lags needs a lower one to keep the loop from
    limit-cycling: :class:`~pgoa_drake.config.NomotoModel`)."""
    return auv.model.heading_gain if los.heading_gain is None else los.heading_gain


def heading_rate_command(state: np.ndarray, guidance: np.ndarray, auv: AuvConfig,
                         los: LosConfig, integral: float = 0.0) -> float:
    """The heading-rate command for `guidance` at `state` = [x, y, psi, u] (Eq 43-46).

    Heading control is proportional (:func:`heading_gain`) on the wrapped heading error, with the arc's
    feed-forward turn rate direction * u / R in ARC mode, clipped to the turn-rate limit.
    A non-finite guidance vector holds the heading. With ``los.law`` 'ilos' a POINT is
    followed by integral LOS with the cross-track integral `integral` [m].
    """
    x, y, psi, u = state
    if not np.all(np.isfinite(guidance)):
        return 0.0
    mode = int(guidance[0])
    feed_forward = 0.0
    if mode == GuidanceMode.POINT and los.law == "ilos":
        psi_d = ilos_point_heading((x, y), guidance[3:5], guidance[1:3], los.lookahead, los.integral_gain, integral)
    elif mode == GuidanceMode.POINT:
        psi_d = los_point_heading((x, y), guidance[3:5], guidance[1:3], los.lookahead)
    elif mode == GuidanceMode.ARC:
        radius, direction = float(guidance[5]), float(guidance[6])
        psi_d = los_arc_heading((x, y), guidance[3:5], radius, direction, los.lookahead)
        if radius > 0:
            feed_forward = direction * u / radius
    elif mode == GuidanceMode.HEADING:
        psi_d = float(guidance[1])
    else:
        psi_d = psi
    rate = feed_forward + heading_gain(los, auv) * float(wrap_angle(psi_d - psi))
    r_max = auv.max_heading_rate(u)
    return min(max(rate, -r_max), r_max)


def guidance_commands(state: np.ndarray, guidance: np.ndarray, auv: AuvConfig,
                      los: LosConfig) -> tuple[float, float]:
    """(heading_rate_command, speed_command) for `guidance` at `state` = [x, y, psi, u]."""
    return heading_rate_command(state, guidance, auv, los), speed_command(guidance, auv)
