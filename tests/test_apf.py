"""The APF baseline: hand-computed forces, the planner port, end to end, and giving up."""

import math

import numpy as np
import pytest

from baseline_scenes import (TARGET, empty_perception, guidance_through_context,
                             one_obstacle_scenario, passed_obstacle, u_trap_scenario,
                             wall_ahead_ranges)
from pgoa_drake.guidance.vector import GuidanceMode
from pgoa_drake.planners.apf import ApfPlanner, ApfPlannerConfig, apf_force, sector_nearest
from pgoa_drake.experiments.signals import PlannerDiagnostics
from pgoa_drake.experiments.simulation import run_episode


def test_empty_sonar_heads_for_the_target():
    planner = ApfPlanner(ApfPlannerConfig(), None)
    state = np.array([10.0, 20.0, 0.0, 3.5])
    ranges, perception = empty_perception(state)
    result = planner.plan(0.0, state, perception, np.array([110.0, 120.0]),
                          planner.initial_memory())
    g = result.guidance
    assert g[0] == GuidanceMode.HEADING
    assert g[1] == pytest.approx(math.pi / 4)          # atan2(100, 100)
    assert g[7] == 3.5                                  # cruise speed: nothing in view
    assert not result.stuck and result.n_obstacles == 0


def test_repulsion_profile_by_hand():
    cfg = ApfPlannerConfig(k_att=1.0, k_rep=2.0, k_tan=0.0, influence_distance=60.0)
    # One return 25 m (= D_s) east of the AUV, target north: push 2 west, pull 1 north.
    force, rep = apf_force((0.0, 0.0), (0.0, 100.0), np.array([[25.0, 0.0]]), cfg, 25.0)
    assert rep == pytest.approx([-2.0, 0.0])
    assert force == pytest.approx([-2.0, 1.0])
    # Beyond the influence distance nothing pushes; at 40 m Khatib's profile by hand.
    _, rep = apf_force((0.0, 0.0), (0.0, 100.0), np.array([[61.0, 0.0]]), cfg, 25.0)
    assert rep == pytest.approx([0.0, 0.0])
    g40 = (1 / 40 - 1 / 60) / (1 / 25 - 1 / 60) * (25 / 40) ** 2
    _, rep = apf_force((0.0, 0.0), (0.0, 100.0), np.array([[40.0, 0.0]]), cfg, 25.0)
    assert rep == pytest.approx([-2.0 * g40, 0.0])
    # The tangential part is the push turned by +90 deg (side +1).
    cfg_t = ApfPlannerConfig(k_rep=2.0, k_tan=0.5)
    force, _ = apf_force((0.0, 0.0), (0.0, 100.0), np.array([[25.0, 0.0]]), cfg_t, 25.0, side=1.0)
    assert force == pytest.approx([-2.0, 1.0 - 1.0])


def test_only_the_nearest_return_of_each_sector_pushes():
    pts = np.array([[30.0, 0.5], [40.0, 0.6], [0.0, 30.0], [0.0, 50.0]])
    near = sector_nearest((0.0, 0.0), pts, math.radians(5.0))
    assert sorted(map(tuple, near)) == [(0.0, 30.0), (30.0, 0.5)]


def test_leaf_system_through_a_context_turns_away_from_a_wall_ahead():
    state = np.array([500.0, 200.0, math.pi / 2, 3.5])
    g, diag = guidance_through_context(ApfPlannerConfig(), state, np.zeros(80), [500.0, 700.0])
    assert g[0] == GuidanceMode.HEADING and g[1] == pytest.approx(math.pi / 2)
    assert PlannerDiagnostics(diag).replans == 1 and PlannerDiagnostics(diag).stuck == 0
    # A wall 30 m ahead (central beams, slightly more on the right): the heading leaves pi/2.
    g, diag = guidance_through_context(ApfPlannerConfig(), state, wall_ahead_ranges(30.0, beams=range(36, 50)),
                                       [500.0, 700.0])
    assert g[0] == GuidanceMode.HEADING
    assert abs(g[1] - math.pi / 2) > math.radians(30)
    assert g[7] == 2.0                                  # avoidance speed
    assert PlannerDiagnostics(diag).n_obstacles > 0


def test_single_obstacle_dead_ahead_is_passed():
    ep = run_episode(one_obstacle_scenario(ApfPlannerConfig()))
    assert ep.outcome == "reached" and passed_obstacle(ep)
    x = ep.log["state"][:, 0]
    assert np.abs(x - TARGET[0]).max() > 30.0 + 25.0      # turned away: round the 60 m square
    assert ep.metrics["path_length_ratio"] >= 1.0


def test_u_shaped_trap_ends_as_stuck():
    ep = run_episode(u_trap_scenario(ApfPlannerConfig()))
    assert ep.outcome == "stuck"
    assert ep.metrics["time_s"] < 900.0                   # gave up well before the time limit
    assert PlannerDiagnostics(ep.log["planner_diagnostics"][-1]).stuck == 1.0
