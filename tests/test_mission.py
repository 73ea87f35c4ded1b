"""Mission transitions: reach and detect waypoints, and the MissionManager system."""

import math

import numpy as np
import pytest

from pgoa_drake.guidance import mission

from pgoa_drake.sensing import sonar
from pgoa_drake.config import SonarConfig
from pgoa_drake.experiments.scenario import Waypoint
from pgoa_drake.systems.mission_manager import MissionManager

CFG = SonarConfig()
OFF = sonar.beam_offsets(CFG)
NO_RETURNS = np.zeros(CFG.n_beams)


def test_reach_within_radius_only():
    wp = Waypoint(position=[100.0, 0.0], radius=10.0)
    assert mission.waypoint_done(np.array([90.5, 0, 0, 0]), wp, NO_RETURNS, CFG, OFF)
    assert not mission.waypoint_done(np.array([89.0, 0, 0, 0]), wp, NO_RETURNS, CFG, OFF)


def test_detect_needs_range_fan_and_line_of_sight():
    wp = Waypoint(position=[70.0, 0.0], mode="detect")
    ahead = np.array([0.0, 0.0, 0.0, 2.0])
    assert mission.waypoint_done(ahead, wp, NO_RETURNS, CFG, OFF)                  # 70 m, dead ahead
    assert not mission.waypoint_done(np.array([-20.0, 0, 0, 2]), wp, NO_RETURNS, CFG, OFF)  # 90 m
    assert not mission.waypoint_done(np.array([0, 0, math.radians(70), 2]), wp, NO_RETURNS, CFG, OFF)  # outside fan
    blocked = NO_RETURNS.copy()
    blocked[np.argmin(np.abs(OFF))] = 40.0                                        # a wall at 40 m
    assert not mission.waypoint_done(ahead, wp, blocked, CFG, OFF)
    behind = NO_RETURNS.copy()
    behind[np.argmin(np.abs(OFF))] = 75.0                                         # wall behind target
    assert mission.waypoint_done(ahead, wp, behind, CFG, OFF)


def test_advance_one_waypoint_per_step():
    wps = [Waypoint(position=[0.0, 0.0], radius=10.0), Waypoint(position=[1.0, 0.0], radius=10.0)]
    state = np.array([0.0, 0.0, 0.0, 0.0])
    assert mission.advance(0, state, NO_RETURNS, wps, CFG, OFF) == 1
    assert mission.advance(1, state, NO_RETURNS, wps, CFG, OFF) == 2
    assert mission.advance(2, state, NO_RETURNS, wps, CFG, OFF) == 2


def test_mission_manager_through_context():
    wps = [Waypoint(position=[60.0, 0.0], mode="detect"), Waypoint(position=[500.0, 0.0])]
    system = MissionManager(wps, CFG, period=0.1)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 2.0])
    system.GetInputPort("ranges").FixValue(ctx, NO_RETURNS)
    assert system.GetOutputPort("target").Eval(ctx) == pytest.approx([60.0, 0.0])
    assert system.GetOutputPort("mission_status").Eval(ctx) == pytest.approx([0.0, 0.0])
    update = system.EvalUniquePeriodicDiscreteUpdate(ctx)
    ctx.SetDiscreteState(update.get_vector(0).CopyToVector())
    assert system.GetOutputPort("target").Eval(ctx) == pytest.approx([500.0, 0.0])
    ctx.SetDiscreteState([2.0])
    assert system.GetOutputPort("mission_status").Eval(ctx) == pytest.approx([2.0, 1.0])
    assert system.GetOutputPort("target").Eval(ctx) == pytest.approx([500.0, 0.0])
