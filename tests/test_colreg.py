"""The COLREG side preference (issue 14): the situation from a hand-made track, the point on
the rule's side, and the GIVE_WAY transition."""

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.planners.pgoa.colreg import Encounter, encounter_of, give_way_point, past
from pgoa_drake.planners.pgoa.modes import Mode, next_mode

POSE = np.array([0.0, 0.0, math.pi / 2])    # at the origin heading north


@pytest.mark.parametrize("position, velocity, expected", [
    ((0.0, 60.0), (0.0, -2.0), Encounter.HEAD_ON),                  # dead ahead, reciprocal course
    ((10.0, 60.0), (-0.3, -2.0), Encounter.HEAD_ON),                # nearly so
    ((60.0, 40.0), (-2.0, 0.0), Encounter.CROSSING_STARBOARD),      # from the right, heading west
    ((-60.0, 40.0), (2.0, 0.0), Encounter.CROSSING_PORT),           # from the left, heading east
    ((0.0, 60.0), (0.0, 1.0), Encounter.OVERTAKING),                # ahead on the same course
    ((40.0, 40.0), (1.0, 0.5), Encounter.OVERTAKING),               # moving away: the AUV 162 deg off its bow
    # To starboard on a course 60 deg off ours, converging: the AUV is 67 deg off its bow,
    # forward of its beam, so crossing (a test on the course alone called it overtaking).
    ((40.0, 30.0), (-math.sqrt(3.0) / 2.0, 0.5), Encounter.CROSSING_STARBOARD),
    ((0.0, -60.0), (0.0, 4.0), Encounter.NONE),                     # astern
    ((60.0, 40.0), (0.0, 0.0), Encounter.NONE),                     # not moving
])
def test_encounter_of_hand_made_tracks(position, velocity, expected):
    assert encounter_of(POSE, np.array(position), np.array(velocity), 22.5) == expected


def test_give_way_points_are_on_the_rules_side():
    # Head-on: to the AUV's starboard (east) of the vessel.
    assert np.allclose(give_way_point(POSE, np.array([0.0, 60.0]), np.array([0.0, -2.0]), Encounter.HEAD_ON, 50.0),
                       [50.0, 60.0])
    # Crossing from starboard, heading west: astern of it, to its east.
    assert np.allclose(give_way_point(POSE, np.array([60.0, 40.0]), np.array([-2.0, 0.0]),
                                      Encounter.CROSSING_STARBOARD, 50.0), [110.0, 40.0])
    for kind in (Encounter.CROSSING_PORT, Encounter.OVERTAKING, Encounter.NONE):
        assert give_way_point(POSE, np.array([0.0, 60.0]), np.array([1.0, 0.0]), kind, 50.0) is None


def test_past_by_hand():
    # A vessel at the origin heading east (+x) at 2 m/s.
    at, v = np.zeros(2), np.array([2.0, 0.0])
    # Met head-on: past once the AUV is abaft its beam (x < 0), on either side.
    assert not past(np.array([10.0, 30.0, 0.0]), at, v, Encounter.HEAD_ON)
    assert past(np.array([-5.0, 30.0, 0.0]), at, v, Encounter.HEAD_ON)
    # Crossing from starboard: the AUV starts on its port side (y > 0) and is past once
    # across its wake, on its starboard side (y < 0), ahead of the beam or abaft it.
    assert not past(np.array([-40.0, 30.0, 0.0]), at, v, Encounter.CROSSING_STARBOARD)
    assert past(np.array([-40.0, -5.0, 0.0]), at, v, Encounter.CROSSING_STARBOARD)
    # The situations the rules give no side for are never held.
    assert past(np.array([-40.0, 30.0, 0.0]), at, v, Encounter.CROSSING_PORT)


def test_a_give_way_point_takes_the_give_way_mode_before_anything_else():
    import test_pgoa_modes as tm

    obs = dc.replace(tm.CLEAR, give_way_point=np.array([10.0, 20.0]))
    for strategy in ("route", "paper"):
        assert next_mode(Mode.CRUISE, obs, strategy) == Mode.GIVE_WAY
        assert next_mode(Mode.FOLLOW_WALL, dc.replace(obs, blocked=True, hemmed=True), strategy) == Mode.GIVE_WAY
        assert next_mode(Mode.GIVE_WAY, tm.CLEAR, strategy) == Mode.CRUISE      # gone: back to the local choice


def test_every_mode_has_a_path_colour():
    # The --plot figure colours the path by mode; a mode without a colour made it raise
    # (GIVE_WAY did, on any episode with colreg on).
    from pgoa_drake.planners.pgoa.modes import Mode
    from pgoa_drake.visualisation.plotting import MODE_COLOURS

    assert {m.name for m in Mode} <= set(MODE_COLOURS)


@pytest.mark.parametrize("position, velocity, expected", [
    ((0.0, 60.0), (0.0, 1.0), True),                                 # ahead on our course
    ((40.0, 30.0), (-math.sqrt(3.0) / 2.0, 0.5), True),             # beside, 60 deg off ours, converging
    ((60.0, 40.0), (-2.0, 0.0), False),                             # crossing at 90 deg
    ((0.0, 60.0), (0.0, -2.0), False),                              # head-on
    ((0.0, -60.0), (0.0, 4.0), False),                              # astern
])
def test_same_way_by_hand(position, velocity, expected):
    from pgoa_drake.planners.pgoa.colreg import same_way

    assert same_way(POSE, np.array(position), np.array(velocity)) is expected


def test_same_way_anywhere_takes_in_a_vessel_on_the_quarter():
    # On the starboard quarter (135 deg off the bow, 40 m) on the AUV's course: ahead of
    # 22.5 deg abaft the beam it is not; with 180 deg it goes the AUV's way. A vessel on the
    # quarter on the reciprocal course does not, either way.
    from pgoa_drake.planners.pgoa.colreg import same_way

    quarter = np.array([40.0 * math.cos(math.radians(-45.0)), -40.0 * math.sin(math.radians(45.0))])
    assert not same_way(POSE, quarter, np.array([0.0, 2.0]))
    assert same_way(POSE, quarter, np.array([0.0, 2.0]), 180.0)
    assert not same_way(POSE, quarter, np.array([0.0, -2.0]), 180.0)
