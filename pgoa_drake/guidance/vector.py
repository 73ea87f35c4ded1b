"""The `guidance` vector every planner outputs and `LosGuidance` follows (docs/design.md sec 1).

Layout: ``[mode, px, py, cx, cy, radius, direction, speed]``.

- HOLD: keep the current heading (the value before a planner's first replan).
- POINT: line-of-sight guidance (Eq 43-44) along the segment from (cx, cy) to (px, py).
- ARC: turn about the centre (cx, cy) with ``radius``; ``direction`` +1 counter-clockwise
  (a left turn), -1 clockwise (Eq 45-46). (px, py) is the guidance point the arc leads to.
- HEADING: steer to the heading ``px`` [rad].

``speed`` is the commanded speed [m/s].
"""

from __future__ import annotations

import enum

import numpy as np


class GuidanceMode(enum.IntEnum):
    HOLD = 0
    POINT = 1
    ARC = 2
    HEADING = 3


GUIDANCE_FIELDS = ("mode", "px", "py", "cx", "cy", "radius", "direction", "speed")
GUIDANCE_SIZE = len(GUIDANCE_FIELDS)


def _vector(mode: GuidanceMode, speed: float, px=0.0, py=0.0, cx=0.0, cy=0.0,
            radius=0.0, direction=0.0) -> np.ndarray:
    return np.array([float(mode), px, py, cx, cy, radius, direction, speed])


def hold(speed: float) -> np.ndarray:
    """Keep the current heading at `speed`."""
    return _vector(GuidanceMode.HOLD, speed)


def point(goal, start, speed: float) -> np.ndarray:
    """LOS along the segment start -> goal (Eq 43-44)."""
    return _vector(GuidanceMode.POINT, speed, goal[0], goal[1], start[0], start[1])


def arc(centre, radius: float, direction: int, goal, speed: float) -> np.ndarray:
    """Circle about `centre` (Eq 45-46); `direction` +1 CCW (left), -1 CW (right)."""
    return _vector(GuidanceMode.ARC, speed, goal[0], goal[1], centre[0], centre[1],
                   radius, float(np.sign(direction) or 1.0))


def heading(psi: float, speed: float) -> np.ndarray:
    """Steer to the absolute heading `psi` [rad]."""
    return _vector(GuidanceMode.HEADING, speed, psi)
