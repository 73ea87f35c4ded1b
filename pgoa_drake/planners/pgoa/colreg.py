"""The COLREG side preference (issue 14, beyond the paper; ``PgoaPlannerConfig.colreg``).

The International Regulations for Preventing Collisions at Sea (COLREG) say who keeps clear
and on which side: in a head-on situation both vessels turn to starboard and pass port to
port (Rule 14); a vessel that has another crossing from its starboard side keeps out of
its way, and avoids crossing ahead of it (Rule 15), so it passes astern; the overtaking
vessel keeps clear (Rule 13). :func:`encounter_of` tells the situation from the tracked
vessel's bearing and course, and :func:`past` when it ends; :func:`give_way_point` is the
guidance point that passes on the rule's side: to starboard of a vessel met head-on,
astern of one crossing from starboard. A vessel crossing from port, or one the AUV
overtakes, gets no point: the ordinary avoidance handles it. Pure numpy; no Drake.
"""

from __future__ import annotations

import enum
import math

import numpy as np

from pgoa_drake.vehicle.kinematics import wrap_angle

ABAFT_BEAM_DEG = 112.5
"""Rule 13: a vessel more than 22.5 deg abaft the beam is overtaking, not crossing."""
HEAD_ON_DEG = 22.5
"""Rule 14's "nearly ahead ... on reciprocal or nearly reciprocal courses" [deg]: the
default of PgoaPlannerConfig.colreg_head_on_deg, and what the metrics judge by."""


class Encounter(enum.IntEnum):
    """The COLREG situation with one tracked vessel, seen from the AUV."""

    NONE = 0
    """Astern, or not a situation the rules here give a side for."""
    HEAD_ON = 1
    """Rule 14: nearly ahead on a nearly reciprocal course: turn to starboard."""
    CROSSING_STARBOARD = 2
    """Rule 15: crossing from the starboard side: give way, pass astern of it."""
    CROSSING_PORT = 3
    """Rule 15 the other way: the AUV stands on (no side preference)."""
    OVERTAKING = 4
    """Rule 13: the AUV comes up on a vessel from more than 22.5 deg abaft its beam, and keeps clear."""


GIVE_WAY_SITUATIONS = (Encounter.HEAD_ON, Encounter.CROSSING_STARBOARD)
"""The situations in which the rules here give the AUV a side (:func:`give_way_point`)."""


def _bearing_and_course(pose, position, velocity) -> tuple[float, float]:
    """The vessel's bearing from the AUV and its course, both relative to the AUV's heading [rad]."""
    bearing = wrap_angle(math.atan2(position[1] - pose[1], position[0] - pose[0]) - pose[2])
    return bearing, wrap_angle(math.atan2(velocity[1], velocity[0]) - pose[2])


def encounter_of(pose, position, velocity, head_on_deg: float) -> Encounter:
    """The situation with a vessel at `position` moving at `velocity` (2,) [m/s], for the AUV
    at `pose` (x, y, psi). Head-on: within `head_on_deg` of dead ahead, on a course within
    `head_on_deg` of the reciprocal."""
    if float(np.hypot(*velocity)) <= 0.0:
        return Encounter.NONE
    bearing, course = _bearing_and_course(pose, position, velocity)
    limit = math.radians(head_on_deg)
    if abs(bearing) <= limit and abs(wrap_angle(course - math.pi)) <= limit:
        return Encounter.HEAD_ON
    if abs(bearing) > math.radians(ABAFT_BEAM_DEG):
        return Encounter.NONE
    # Rule 13: the AUV overtakes when it comes up from more than 22.5 deg abaft the vessel's
    # beam, i.e. the AUV's bearing from the vessel, off its course, exceeds 112.5 deg.
    aspect = wrap_angle(math.atan2(pose[1] - position[1], pose[0] - position[0]) - math.atan2(velocity[1], velocity[0]))
    if abs(aspect) > math.radians(ABAFT_BEAM_DEG):
        return Encounter.OVERTAKING
    return Encounter.CROSSING_STARBOARD if bearing < 0.0 else Encounter.CROSSING_PORT


SAME_WAY_DEG = 180.0 - ABAFT_BEAM_DEG
"""A vessel within this of dead ahead on a course within this of the AUV's goes its way
[deg] (:func:`same_way`)."""


def same_way(pose, position, velocity, max_bearing_deg: float = SAME_WAY_DEG) -> bool:
    """Whether a vessel at `position` moving at `velocity` is within `max_bearing_deg` of dead
    ahead (by default SAME_WAY_DEG: ahead of 22.5 deg abaft the AUV's beam; 180: anywhere)
    and going the AUV's way (its course within SAME_WAY_DEG of the AUV's heading). Wider
    than Rule 13's overtaking: it takes in a vessel the AUV has come to run beside, which it
    should leave at speed, not follow (``overtake_at_cruise``)."""
    if float(np.hypot(*velocity)) <= 0.0:
        return False
    bearing, course = _bearing_and_course(pose, position, velocity)
    return bool(abs(bearing) <= math.radians(max_bearing_deg) and abs(course) <= math.radians(SAME_WAY_DEG))


def past(pose, position, velocity, encounter: Encounter) -> bool:
    """Whether the AUV at `pose` is past a vessel at `position` moving at `velocity` that it
    met in the situation `encounter`, so that the situation ends (Rule 8(d): "until the
    other vessel is finally past and clear"): abaft the beam of one met head-on, on the
    starboard side of one crossing from starboard, i.e. across its wake. Other situations
    are never held."""
    v = np.asarray(velocity, float)
    speed = float(np.hypot(*v))
    if speed <= 0.0:
        return True
    rel = np.asarray(pose[:2], float) - np.asarray(position, float)
    if encounter == Encounter.HEAD_ON:
        return float(rel @ v) < 0.0
    if encounter == Encounter.CROSSING_STARBOARD:
        return float(v[0] * rel[1] - v[1] * rel[0]) < 0.0
    return True


def give_way_point(pose, position, velocity, encounter: Encounter, offset: float) -> np.ndarray | None:
    """The point `offset` [m] from the vessel on the rule's side: to the AUV's starboard of a
    vessel met head-on, astern of one crossing from starboard; None for the other situations."""
    p = np.asarray(position, float)
    if encounter == Encounter.HEAD_ON:
        starboard = np.array([math.sin(pose[2]), -math.cos(pose[2])])
        return p + offset * starboard
    if encounter == Encounter.CROSSING_STARBOARD:
        v = np.asarray(velocity, float)
        return p - offset * v / float(np.hypot(*v))
    return None
