"""Metric definitions (docs/design.md sec 4) on hand-made logs."""

import math

import numpy as np
import pytest

from pgoa_drake.experiments import metrics


def test_square_path_by_hand():
    # Four 10 m legs around a square at 1 m/s, turning +90 deg at each corner.
    t = np.arange(5) * 10.0
    xy = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], float)
    psi = np.array([0, math.pi / 2, math.pi, -math.pi / 2, 0.0])   # wrap at the third turn
    state = np.column_stack([xy, psi, np.ones(5)])
    clearance = np.array([30.0, 20.0, 10.0, 40.0, 50.0])
    m = metrics.episode_metrics(t, state, clearance, np.array([1.0, 2.0, 3.0, 100.0]),
                                outcome="reached", safety_distance=25.0, wall_s=0.5)
    assert m["path_length_m"] == pytest.approx(40.0)
    assert m["time_s"] == 40.0
    assert m["min_clearance_m"] == 10.0
    assert m["time_in_danger_frac"] == pytest.approx(0.5)        # intervals starting at 20 and 10
    assert m["aol_rad_per_m"] == pytest.approx(2 * math.pi / 40.0)
    assert m["max_abs_heading_rate"] == pytest.approx(math.pi / 2 / 10.0)
    assert m["planner_ms_p50"] == pytest.approx(2.5)
    assert m["planner_ms_p99"] == pytest.approx(3.0 + 0.97 * 97.0)
    assert m["replans"] == 4 and m["outcome"] == "reached" and m["wall_s"] == 0.5


def test_replan_times_take_each_replan_once():
    replans = np.array([0, 1, 1, 1, 2, 2, 3])
    plan_ms = np.array([0, 5, 5, 5, 7, 7, 9.0])
    assert metrics.replan_times_ms(replans, plan_ms) == pytest.approx([5.0, 7.0, 9.0])


def test_unknown_outcome_is_rejected():
    with pytest.raises(ValueError, match="unknown outcome"):
        metrics.episode_metrics(np.zeros(1), np.zeros((1, 4)), np.zeros(1), np.zeros(0),
                                outcome="won", safety_distance=25.0, wall_s=0.0)


def test_grid_cost_by_hand():
    """1 m cells: a straight run through 11 cells; back over them costs nothing more; an L
    turns into 2 more cells; a diagonal chord crosses (0,0), (1,0), (1,1), (2,1)."""
    assert metrics.grid_cost(np.array([[0.5, 0.5], [10.5, 0.5]])) == 11
    assert metrics.grid_cost(np.array([[0.5, 0.5], [10.5, 0.5], [0.5, 0.5]])) == 11
    assert metrics.grid_cost(np.array([[0.5, 0.5], [3.5, 0.5], [3.5, 2.5]])) == 6
    assert metrics.grid_cost(np.array([[0.2, 0.5], [2.2, 1.5]])) == 4
    assert metrics.grid_cost(np.array([[-0.5, -0.5], [-0.5, -3.5]])) == 4   # negative cells floor down
    assert metrics.grid_cost(np.array([[3.0, 4.0]])) == 1
    assert metrics.grid_cost(np.zeros((0, 2))) == 0
    assert metrics.grid_cost(np.array([[0.5, 0.5], [20.5, 0.5]]), cell=10.0) == 3


def test_grid_cost_is_in_the_episode_metrics():
    t = np.array([0.0, 1.0])
    state = np.array([[0.5, 0.5, 0.0, 1.0], [10.5, 0.5, 0.0, 1.0]])
    m = metrics.episode_metrics(t, state, np.array([50.0, 50.0]), np.zeros(0), outcome="reached",
                                safety_distance=25.0, wall_s=0.1)
    assert m["grid_cost"] == 11


# -- was a collision avoidable when first seen? ------------------------------------------------------
def test_avoidable_from_by_hand():
    from shapely.geometry import box

    # Heading +x at the origin, turning radius 25 m: a half turn reaches 25 m forward, so a
    # wall 40 m ahead can be turned away from, one 20 m ahead cannot (the body adds 2.5 m);
    # a post off to the side is missed by going straight on.
    wall = lambda x: box(x, -300.0, x + 10.0, 300.0)   # noqa: E731
    assert metrics.avoidable_from((0.0, 0.0, 0.0), 25.0, 80.0, wall(40.0), 2.5)
    assert not metrics.avoidable_from((0.0, 0.0, 0.0), 25.0, 80.0, wall(20.0), 2.5)
    assert not metrics.avoidable_from((0.0, 0.0, 0.0), 25.0, 80.0, wall(26.0), 2.5)      # 25 + 2.5 > 26
    assert metrics.avoidable_from((0.0, 0.0, 0.0), 25.0, 80.0, box(10.0, 10.0, 12.0, 12.0), 2.5)
    # Heading +y: the same wall 20 m to the right is missed straight on.
    assert metrics.avoidable_from((0.0, 0.0, 0.5 * np.pi), 25.0, 80.0, wall(20.0), 2.5)


def test_first_sighting_is_the_first_ping_with_a_return_on_the_obstacle():
    from shapely.geometry import box

    offsets = np.array([0.1, 0.0, -0.1])
    poses = np.array([[0.0, 0.0, 0.0]] * 4)
    ranges = np.array([[0.0, 0.0, 0.0],          # nothing
                       [0.0, 0.0, 30.0],         # a return elsewhere (at -0.1 rad: y = -3)
                       [0.0, 50.0, 0.0],         # on the box
                       [0.0, 50.0, 0.0]])
    obstacle = box(50.0, -1.0, 60.0, 1.0)
    assert metrics.first_sighting(ranges, poses, offsets, obstacle) == 2
    assert metrics.first_sighting(ranges[:2], poses[:2], offsets, obstacle) is None


@pytest.mark.parametrize("start_x, planner, first_seen, unavoidable",
                         [(500.0, "direct", 40.0, False), (515.0, "pgoa", 25.0, True)])
def test_a_collision_says_whether_it_was_avoidable_when_first_seen(start_x, planner, first_seen, unavoidable):
    """The head-on wall: the blind direct planner hits it although a turn when it was first
    seen, 40 m ahead, would have missed it; PGOA starting 25 m from it hits it too, but
    nothing could have missed it from there."""
    import dataclasses as dc

    from pgoa_drake.planners import default_planner_config
    from pgoa_drake.experiments.scenario import StartConfig
    from pgoa_drake.experiments.families import head_on
    from pgoa_drake.experiments.simulation import run_episode

    scenario = dc.replace(head_on("wall"), start=StartConfig(position=[start_x, 1000.0], psi_deg=0.0),
                          planner=default_planner_config(planner))
    m = run_episode(scenario).metrics
    assert m["outcome"] == "collision"
    assert m["collision_first_seen_m"] == pytest.approx(first_seen, abs=0.5)
    assert m["collision_unavoidable"] is unavoidable
