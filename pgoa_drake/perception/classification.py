"""Obstacle condition classification (Sec 3.3, Figure 4).

The class says which of the obstacle's sides the fan sees. With this package's beam
convention (:func:`pgoa_drake.sensing.sonar.beam_offsets`: beam 0 is the left edge at +fov/2,
beam n-1 the right edge at -fov/2), an obstacle whose segment reaches an edge beam
continues outside the fan on that side:

======  ==========================  =================================================
class   paper                       segment of beams [first, last]
======  ==========================  =================================================
BO      bounded                     first > 0 and last < n-1 (both ends seen)
LB      left bounded: left end in   first > 0 and last == n-1 (runs off the right edge)
        the fan, right end outside
RBO     right bounded: right end    first == 0 and last < n-1 (runs off the left edge)
        in the fan, left end outside
UBO     unbounded                   first == 0 and last == n-1 (runs off both edges)
======  ==========================  =================================================

The paper's set conditions (1)-(4) of Sec 3.3 say the same with beam 1 = left edge,
beam 80 = right edge: LB has empty beams S_1..S_k left of the obstacle, RBO empty
beams right of it.
"""

from __future__ import annotations

from enum import IntEnum


class ObstacleClass(IntEnum):
    """Sec 3.3 obstacle classes; the value indexes ``Perception.class_counts``."""

    BO = 0
    LB = 1
    RBO = 2
    UBO = 3


def classify(first_beam: int, last_beam: int, n_beams: int) -> ObstacleClass:
    """Sec 3.3 (1)-(4): the class of the segment of beams [first_beam, last_beam]."""
    off_left = first_beam == 0
    off_right = last_beam == n_beams - 1
    if off_left and off_right:
        return ObstacleClass.UBO
    if off_right:
        return ObstacleClass.LB
    if off_left:
        return ObstacleClass.RBO
    return ObstacleClass.BO
