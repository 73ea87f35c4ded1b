"""Mission progress: an ordered list of waypoints, each 'reach' or 'detect' (Sec 5)."""

from __future__ import annotations

import math

import numpy as np

from pgoa_drake.config import SonarConfig
from pgoa_drake.vehicle.kinematics import wrap_angle


def target_detected(state: np.ndarray, target, ranges: np.ndarray, sonar: SonarConfig,
                    offsets: np.ndarray) -> bool:
    """A 'detect' waypoint is marked (Sec 5.2): within the sonar range, inside the fan, and
    not behind an obstacle (the beam nearest its bearing has no return nearer than it)."""
    dx, dy = target[0] - state[0], target[1] - state[1]
    dist = math.hypot(dx, dy)
    if dist > sonar.range:
        return False
    bearing = float(wrap_angle(math.atan2(dy, dx) - state[2]))
    if abs(bearing) > 0.5 * sonar.fov + 1e-12:
        return False
    beam = int(np.argmin(np.abs(offsets - bearing)))
    hit = ranges[beam]
    return not (0.0 < hit < dist)


def waypoint_done(state, waypoint, ranges, sonar: SonarConfig, offsets) -> bool:
    """Whether `waypoint` (position, radius, mode) is done at `state`."""
    if waypoint.mode == "detect":
        return target_detected(state, waypoint.position, ranges, sonar, offsets)
    return math.hypot(waypoint.position[0] - state[0], waypoint.position[1] - state[1]) <= waypoint.radius


def advance(index: int, state, ranges, waypoints, sonar: SonarConfig, offsets) -> int:
    """The index of the current waypoint after this step (len(waypoints) when all done).

    At most one waypoint completes per step, so a 'detect' and the next 'reach' cannot be
    ticked off by the same sample.
    """
    if index < len(waypoints) and waypoint_done(state, waypoints[index], ranges, sonar, offsets):
        return index + 1
    return index
