"""The DWA baseline: rollouts by hand, the planner port, end to end."""

import math

import numpy as np
import pytest

from baseline_scenes import (empty_perception, guidance_through_context, one_obstacle_scenario,
                             passed_obstacle, wall_ahead_ranges)
from pgoa_drake.guidance.vector import GuidanceMode
from pgoa_drake.planners.dwa import DwaPlanner, DwaPlannerConfig, rollouts
from pgoa_drake.experiments.simulation import run_episode

R = 25.0


def test_rollouts_by_hand():
    u = 3.5
    pts, psi_end = rollouts((0.0, 0.0), 0.0, np.array([u, u, u]), np.array([u / R, 0.0, -u / R]),
                            math.pi * R, 8)
    # A full-rate left turn over half a turning circle ends 2R to the left, heading back.
    assert pts[0, -1] == pytest.approx([0.0, 2 * R], abs=1e-9) and psi_end[0] == pytest.approx(math.pi)
    assert pts[1, -1] == pytest.approx([math.pi * R, 0.0]) and psi_end[1] == 0.0
    assert pts[2, -1] == pytest.approx([0.0, -2 * R], abs=1e-9)
    # Every point of the left arc is R from its centre (0, R).
    assert np.hypot(pts[0, :, 0], pts[0, :, 1] - R) == pytest.approx(np.full(8, R))


def test_horizon_shorter_than_half_a_turning_circle_is_refused():
    with pytest.raises(ValueError, match="half a minimum turning circle"):
        DwaPlanner(DwaPlannerConfig(horizon_m=60.0), None)


def test_window_never_stops_and_spans_the_turn_rates():
    planner = DwaPlanner(DwaPlannerConfig(n_rates=5), None)
    speeds, rates = planner.window(math.inf)
    assert set(speeds) == {2.0, 3.5} and (speeds > 0).all()
    assert rates[speeds == 3.5] == pytest.approx(np.linspace(-1, 1, 5) * 3.5 / R)
    speeds, _ = planner.window(10.0)                  # something within caution distance
    assert set(speeds) == {2.0}


@pytest.mark.parametrize("bearing_deg, mode", [(0.0, GuidanceMode.POINT), (90.0, GuidanceMode.ARC)])
def test_empty_sonar_heads_for_the_target(bearing_deg, mode):
    planner = DwaPlanner(DwaPlannerConfig(), None)
    state = np.array([10.0, 20.0, 0.0, 3.5])
    ranges, perception = empty_perception(state)
    b = math.radians(bearing_deg)
    target = state[:2] + 500.0 * np.array([math.cos(b), math.sin(b)])
    g = planner.plan(0.0, state, perception, target, planner.initial_memory()).guidance
    assert g[0] == mode and g[7] == 3.5
    if mode == GuidanceMode.POINT:
        # Straight ahead: LOS from the AUV to the end of the 80 m straight arc.
        assert g[1:5] == pytest.approx([90.0, 20.0, 10.0, 20.0])
    else:
        # Target abeam to the left: the full-rate left turn, about the centre R to the left.
        assert g[3:7] == pytest.approx([10.0, 20.0 + R, R, 1.0])


def test_leaf_system_through_a_context_avoids_a_wall_ahead():
    state = np.array([500.0, 200.0, math.pi / 2, 3.5])
    g, diag = guidance_through_context(DwaPlannerConfig(), state, wall_ahead_ranges(45.0), [500.0, 700.0])
    assert g[0] == GuidanceMode.ARC and g[5] == pytest.approx(R * 2.0 / 2.0)   # u / r_max = R
    assert g[7] == 2.0
    # Its predicted arc keeps out of the wall's way: the guidance point is off the centre line.
    assert abs(g[1] - 500.0) > 30.0


def test_single_obstacle_dead_ahead_is_passed():
    ep = run_episode(one_obstacle_scenario(DwaPlannerConfig()))
    assert ep.outcome == "reached" and passed_obstacle(ep)
    assert np.abs(ep.log["state"][:, 0] - 500.0).max() > 30.0 + 20.0
    assert ep.metrics["path_length_ratio"] >= 1.0


def test_rollouts_carry_each_point_for_the_time_to_reach_it():
    from pgoa_drake.planners.dwa import rollouts

    still, _ = rollouts((0.0, 0.0), 0.0, np.array([2.0]), np.array([0.0]), 40.0, 4)
    moving, _ = rollouts((0.0, 0.0), 0.0, np.array([2.0]), np.array([0.0]), 40.0, 4, drift=(0.0, 0.5))
    # Points every 10 m through the water, reached after 5, 10, 15, 20 s: carried 2.5 m a point.
    np.testing.assert_allclose(moving[0] - still[0], [[0.0, 2.5 * k] for k in range(1, 5)])
