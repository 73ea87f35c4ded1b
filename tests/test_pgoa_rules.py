"""PGOA rules and guidance points (Sec 4.2, 4.5.1, 4.5.3) on hand-made scans."""

import math

import numpy as np
import pytest
from shapely.geometry import box

from pgoa_drake.sensing import sonar
from pgoa_drake.config import PerceptionConfig, SonarConfig
from pgoa_drake.perception import ObstacleClass, perceive
from pgoa_drake.planners.pgoa import rules
from pgoa_drake.planners.pgoa.rules import LEFT, RIGHT
from pgoa_drake.world.obstacles import World

SONAR = SonarConfig(noise_std_per_m=0.0)
POSE = np.array([0.0, 0.0, 0.0])          # at the origin, heading +x


def seen(*polygons, pose=POSE):
    ranges = sonar.scan(World(list(polygons)), pose, SONAR, sonar.beam_offsets(SONAR))
    return perceive(ranges, pose, SONAR, PerceptionConfig())


def test_rule1_classes():
    assert rules.rule1_side(ObstacleClass.LB, 0.1, 0.9) == LEFT
    assert rules.rule1_side(ObstacleClass.RBO, 0.9, 0.1) == RIGHT
    assert rules.rule1_side(ObstacleClass.BO, 0.2, 0.5) == LEFT     # Eq 20: lambda_r > lambda_l
    assert rules.rule1_side(ObstacleClass.UBO, 0.5, 0.2) == RIGHT


def test_side_deviations_by_hand():
    # Edges at +10 and -30 deg, 5 deg clearance, target at 0: left way 15 deg, right way 35.
    lam_l, lam_r = rules.side_deviations(math.radians(10), math.radians(-30), 0.0, math.radians(5))
    assert lam_l == pytest.approx(math.radians(15)) and lam_r == pytest.approx(math.radians(35))


def test_rule2_eq20_and_the_turning_radius_term_of_eq21():
    assert rules.rule2_side(500.0, 0.2, 0.4, r_min_right=0.0) == LEFT      # Eq 20
    assert rules.rule2_side(500.0, 0.4, 0.2, r_min_right=0.0) == RIGHT
    # D_v sin(0.3) - 2 sqrt(100) = 147.8 - 20 = 127.8 < 500 sin(0.28) = 138.2: right stays right.
    assert rules.rule2_side(500.0, 0.28, 0.30, r_min_right=100.0) == RIGHT
    assert rules.rule2_side(500.0, 0.28, 0.30, r_min_right=0.0) == LEFT


def test_obstacle_on_the_left_is_passed_on_the_right():
    # Sec 4.5.1 step 4: P_min in beams 1-40 (left half), SOA, Hobs -> guidance on the right.
    p = seen(box(50, 5, 60, 25))
    (ob,) = p.obstacles
    assert ob.obstacle_class == ObstacleClass.BO and ob.nearest.beam < SONAR.n_beams // 2
    lam_l, lam_r = rules.side_deviations(rules.bearing_of(ob.points[0], POSE),
                                         rules.bearing_of(ob.points[-1], POSE), 0.0, 0.3)
    side = rules.rule1_side(ob.obstacle_class, lam_l, lam_r)
    assert side == RIGHT
    goal, step = rules.simple_guidance_point(ob, POSE, side, offset=40.0, fov=SONAR.fov, fan_distance=60.0)
    assert step == 6 and rules.bearing_of(goal, POSE) < rules.bearing_of(ob.points[-1], POSE)
    # The point is past the right edge by the offset, perpendicular to the line of sight.
    edge = ob.points[-1]
    assert np.hypot(*(goal - edge)) == pytest.approx(40.0)
    assert (goal - edge) @ edge == pytest.approx(0.0, abs=1e-6)


def test_obstacle_on_the_right_is_passed_on_the_left():
    p = seen(box(50, -25, 60, -5))
    (ob,) = p.obstacles
    lam_l, lam_r = rules.side_deviations(rules.bearing_of(ob.points[0], POSE),
                                         rules.bearing_of(ob.points[-1], POSE), 0.0, 0.3)
    assert rules.rule1_side(ob.obstacle_class, lam_l, lam_r) == LEFT


def test_wide_obstacle_sends_the_auv_to_the_fan_edge():
    # Sec 4.5.1 step 5: OHobs / Eobs -> P_guide = S_1 (left) or S_80 (right), then arc guidance.
    p = seen(box(30, -200, 40, 20))         # fills the fan from the right edge to +34 deg
    (ob,) = p.obstacles
    assert ob.obstacle_class == ObstacleClass.LB and ob.eta_obs > 0.5
    goal, step = rules.simple_guidance_point(ob, POSE, LEFT, offset=40.0, fov=SONAR.fov, fan_distance=60.0)
    assert step == 7
    assert goal == pytest.approx(60.0 * np.array([math.cos(math.radians(60)), math.sin(math.radians(60))]))


def test_width_factor_eq51_by_hand():
    l_o = 5.0
    assert rules.width_factor(20.0, l_o) == 0.0                       # <= 4 l_o: never chosen
    assert rules.width_factor(25.0, l_o) == pytest.approx(math.sqrt(5.0 / 30.0))
    assert rules.width_factor(30.0, l_o) == 1.0
    assert rules.width_factor(math.inf, l_o) == 1.0


def dense_scene():
    """Three boxes across the way at x = 70..80: gaps of 15 m (left) and 45 m (right)."""
    return seen(box(70, 30, 80, 45), box(70, 0, 80, 15), box(70, -60, 80, -30))


def test_dense_gaps_candidates_widths_and_choice():
    p = dense_scene()
    assert p.n_obstacles == 3
    cands = rules.gap_candidates(list(p.obstacles), POSE, offset=40.0)
    inner = sorted((c for c in cands if math.isfinite(c.width)), key=lambda c: -c.bearing)
    # Eq 50: distance of the closest returns (beam spacing at 70 m is 1.9 m, so up to 2 m more).
    assert [c.width for c in inner] == [pytest.approx(15.0 + 1.0, abs=1.0), pytest.approx(30.0 + 1.0, abs=1.0)]
    assert inner[0].point == pytest.approx([70.0, 22.5], abs=0.6)     # Eq 48: their midpoint
    # Target straight ahead: the 30 m gap (6 l_o) nearest the target wins; the 15 m never does.
    best = rules.choose_gap(cands, 0.0, 5.0, 0.5, SONAR.fov / 2)
    assert best is inner[1]
    narrow_only = [inner[0]]
    assert rules.choose_gap(narrow_only, inner[0].bearing, 5.0, 0.5, SONAR.fov / 2) is None


def test_dense_choice_prefers_the_gap_nearer_the_target_among_equals():
    a = rules.GapCandidate(np.array([60.0, 20.0]), 40.0, math.radians(18), 63.0)
    b = rules.GapCandidate(np.array([60.0, -20.0]), 40.0, math.radians(-18), 63.0)
    assert rules.choose_gap([a, b], math.radians(-5), 5.0, 0.5, math.radians(60)) is b
    assert rules.choose_gap([a, b], math.radians(5), 5.0, 0.5, math.radians(60)) is a


def test_mapped_guidance_segment_eq47():
    wall = np.array([[0.0, 10.0], [10.0, 12.0], [20.0, 15.0]])
    seg = rules.mapped_guidance_segment(wall, wall[0], np.array([0.0, -30.0]))
    assert seg == pytest.approx(wall - [0.0, 40.0])                  # the wall's shape, 40 m across


def test_path_blocked_and_blocked_bearings():
    pts = np.array([[50.0, 20.0]])
    assert rules.path_blocked(pts, (0, 0), (100, 0), width=25.0, length=120.0)
    assert not rules.path_blocked(pts, (0, 0), (100, 0), width=15.0, length=120.0)
    assert not rules.path_blocked(pts, (0, 0), (100, 0), width=25.0, length=20.0)   # beyond the look
    ring = np.column_stack([50 * np.cos(np.linspace(0, 2 * np.pi, 100)), 50 * np.sin(np.linspace(0, 2 * np.pi, 100))])
    assert rules.blocked_bearing_fraction(ring, (0, 0), 100.0) == 1.0
    assert rules.blocked_bearing_fraction(ring[:25], (0, 0), 100.0) == pytest.approx(9 / 36, abs=1 / 36)
