"""The PSO baseline: its geometry by hand, the planner port, end to end, reproducibility."""

import math

import numpy as np
import pytest

from baseline_scenes import (empty_perception, guidance_through_context, one_obstacle_scenario,
                             passed_obstacle, wall_ahead_ranges)
from pgoa_drake.guidance.vector import GuidanceMode
from pgoa_drake.planners.pso import (ArcClearance, PsoPlanner, PsoPlannerConfig, arc_polyline,
                                     turn_then_straight)
from pgoa_drake.experiments.simulation import run_episode

R = 25.0


def test_turn_then_straight_by_hand():
    wps = np.array([[50.0, 0.0], [0.0, 2 * R], [R, R + 30.0]])
    side, alpha, tangent, length, ok = turn_then_straight((0.0, 0.0), 0.0, wps, R)
    # Straight ahead: no turn.
    assert alpha[0] == pytest.approx(0.0, abs=1e-12) and length[0] == pytest.approx(50.0)
    # (0, 2R) is on the left turning circle: half a circle.
    assert side[1] == 1.0 and ok[1]
    assert alpha[1] == pytest.approx(math.pi) and length[1] == pytest.approx(math.pi * R)
    # (R, R + 30): a quarter turn left, then 30 m north.
    assert alpha[2] == pytest.approx(math.pi / 2) and tangent[2] == pytest.approx([R, R])
    assert length[2] == pytest.approx(math.pi * R / 2 + 30.0)
    # Inside the turning circle: unreachable.
    _, _, _, _, ok = turn_then_straight((0.0, 0.0), 0.0, np.array([[5.0, 20.0]]), R)
    assert not ok[0]


def test_arc_clearance_table_matches_brute_force():
    rng = np.random.default_rng(3)
    pts = rng.uniform(-60.0, 60.0, (200, 2))
    table = ArcClearance((0.0, 0.0), 0.3, R, pts)
    for side in (1.0, -1.0):
        for alpha in (0.0, 0.4, 1.3, 2.9):
            arc = arc_polyline((0.0, 0.0), 0.3, side, alpha, R, n=4000)
            brute = np.hypot(*(pts[None] - arc[:, None]).transpose(2, 0, 1)).min()
            # Looked up at the next tabulated angle up: a conservative (not larger) value.
            looked = table(np.array([side]), np.array([alpha]))[0]
            assert looked <= brute + 1e-6
            exact_k = alpha / table.step
            if abs(exact_k - round(exact_k)) < 1e-9:
                assert looked == pytest.approx(brute, abs=1e-3)


def test_empty_sonar_heads_for_the_target():
    planner = PsoPlanner(PsoPlannerConfig(), None)
    state = np.array([10.0, 20.0, 0.0, 3.5])
    ranges, perception = empty_perception(state)
    result = planner.plan(0.0, state, perception, np.array([110.0, 120.0]),
                          planner.initial_memory())
    g = result.guidance
    assert g[0] == GuidanceMode.POINT
    assert g[1:5] == pytest.approx([110.0, 120.0, 10.0, 20.0])   # LOS start -> target
    assert g[7] == 3.5 and result.n_obstacles == 0


def test_leaf_system_through_a_context_picks_a_waypoint_beside_a_wall():
    state = np.array([500.0, 200.0, math.pi / 2, 3.5])
    target = [500.0, 700.0]
    g, _ = guidance_through_context(PsoPlannerConfig(), state, wall_ahead_ranges(45.0), target)
    assert g[0] == GuidanceMode.POINT and g[3:5] == pytest.approx(state[:2])
    wp = g[1:3]
    rel = wp - state[:2]
    # A temporary waypoint inside the sonar sector, not on the blocked line ahead.
    assert 20.0 - 1e-9 <= math.hypot(*rel) <= 80.0 + 1e-9
    assert abs(math.atan2(rel[1], rel[0]) - math.pi / 2) <= math.radians(60) + 1e-9
    assert abs(rel[0]) > 10.0
    assert g[7] == 2.0


def test_single_obstacle_dead_ahead_is_passed():
    ep = run_episode(one_obstacle_scenario(PsoPlannerConfig()))
    assert ep.outcome == "reached" and passed_obstacle(ep)
    assert np.abs(ep.log["state"][:, 0] - 500.0).max() > 30.0 + 20.0
    assert ep.metrics["path_length_ratio"] >= 1.0


def test_same_seed_same_logs_bit_for_bit():
    scenario = one_obstacle_scenario(PsoPlannerConfig(), seed=7)
    a, b = run_episode(scenario, duration=100.0), run_episode(scenario, duration=100.0)
    assert (a.log["planner_diagnostics"][:, 4] >= 0).all()
    for name in ("state", "guidance", "heading_rate_cmd", "predicted_path"):
        assert np.array_equal(a.log[name], b.log[name], equal_nan=True), name
    # The swarm did run (waypoints other than the target were followed).
    assert (np.abs(a.log["guidance"][:, 2] - 650.0) > 1.0).any()


def test_search_is_a_function_of_seed_and_replan_index():
    planner = PsoPlanner(PsoPlannerConfig(), None)
    pts = np.column_stack([np.linspace(-30, 30, 31), np.full(31, 50.0)])
    runs = [planner.search(np.random.default_rng([5, 12]), (0.0, 0.0), math.pi / 2, (0.0, 300.0), pts, None)
            for _ in range(2)]
    assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][1] == runs[1][1]
    # Warm-started from a good waypoint, the result is at least as good.
    warm = planner.search(np.random.default_rng([5, 13]), (0.0, 0.0), math.pi / 2, (0.0, 300.0), pts, runs[0][0])
    assert warm[1] <= runs[0][1] + 1e-12
