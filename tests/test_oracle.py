"""The known-map oracle: exact cases by hand, errors, speed, and its lower-bound property."""

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from pgoa_drake.experiments import oracle
from pgoa_drake.experiments.oracle import Goal, shortest_path
from pgoa_drake.experiments.scenario import (PolygonObstacle, Scenario, StartConfig, Waypoint, load_scenario,
                                 obstacle_polygon, resolve_scenario)
from pgoa_drake.experiments.simulation import run_episode

DS = 25.0


def _hull_perimeter(points: np.ndarray) -> float:
    """Perimeter of the convex hull (Andrew's monotone chain), written out for the test."""
    pts = sorted(map(tuple, np.round(points, 12)))

    def chain(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    hull = chain(pts)[:-1] + chain(pts[::-1])[:-1]
    hull = np.array(hull + hull[:1])
    return float(np.hypot(*np.diff(hull, axis=0).T).sum())


def test_empty_world_is_the_straight_line():
    s, t = (180.0, 180.0), (1800.0, 1800.0)
    straight = math.hypot(1620.0, 1620.0)
    assert shortest_path([], s, [Goal(t)], DS).length == pytest.approx(straight, abs=1e-9)
    # A 'reach' waypoint is done within its radius: the straight line to that circle.
    path = shortest_path([], s, [Goal(t, 10.0)], DS)
    assert path.length == pytest.approx(straight - 10.0, abs=1e-9)
    assert path.points[0] == pytest.approx(s) and len(path.points) == 2
    scenario = Scenario(name="empty", start=StartConfig(position=list(s)),
                        mission=[Waypoint(position=list(t), radius=10.0)])
    assert oracle.scenario_oracle(scenario).length == pytest.approx(straight - 10.0, abs=1e-9)


def test_single_square_matches_the_hand_computed_polygonal_inflation():
    """A 40 m square centred on the start-target line.

    The inflation is GEOS's buffer with quad_segs q = 8: the square's edges offset by D_s
    and, at each corner, the quarter circle of radius D_s about it by its q + 1 vertices at
    multiples of 90/q deg. Around one convex polygon, the shortest path from s to t is the
    shorter chain of the convex hull of {s, t, vertices}; by symmetry, half its perimeter.
    """
    a, q = 20.0, 8
    square = box(-a, -a, a, a)
    s, t = (-100.0, 0.0), (100.0, 0.0)
    verts = []
    for (cx, cy), start_deg in (((a, a), 0), ((-a, a), 90), ((-a, -a), 180), ((a, -a), 270)):
        th = np.radians(start_deg + np.arange(q + 1) * 90.0 / q)
        verts.append(np.column_stack([cx + DS * np.cos(th), cy + DS * np.sin(th)]))
    verts = np.concatenate(verts)
    expected = 0.5 * _hull_perimeter(np.vstack([verts, [s, t]]))
    path = shortest_path([square], s, [Goal(t)], DS, quad_segs=q)
    assert path.length == pytest.approx(expected, abs=1e-9)
    # The exact tangent-and-arc optimum: tangent from s to the corner circle, arc to the top,
    # the top edge, and the mirror image. The chords cut the arcs, so the oracle is at most
    # that and within D_s (1 - cos(pi / 4q)) x the turned angle's share of it.
    c = np.array([-a, a])
    dist = math.hypot(*(np.array(s) - c))
    tangent = math.sqrt(dist ** 2 - DS ** 2)
    phi_t = math.atan2(s[1] - c[1], s[0] - c[0]) % (2 * math.pi) - math.acos(DS / dist)
    arc = DS * (phi_t - math.pi / 2)
    exact = 2 * (tangent + arc) + 2 * a
    assert exact == pytest.approx(224.82, abs=0.01)
    assert exact - 0.5 <= path.length <= exact
    # It goes over (or under) the square, never through it, and keeps D_s to within the chords' sagitta.
    line = shapely.LineString(path.points)
    assert not line.intersects(square)
    assert line.distance(square) >= DS * math.cos(math.pi / (4 * q)) - 1e-6


def test_two_goal_regions_in_order():
    # Empty world, through the circle of radius 10 about (100, 0), on to (100, 100).
    path = shortest_path([], (0.0, 0.0), [Goal((100.0, 0.0), 10.0), Goal((100.0, 100.0))], DS)
    # Lower bound: straight to the circle and from it; upper: via the circle's nearest point.
    assert path.length >= math.hypot(100.0, 100.0) - 1e-9
    assert path.length <= 90.0 + math.hypot(10.0, 100.0) + 1e-9
    mid = path.points[1]
    assert math.hypot(mid[0] - 100.0, mid[1]) == pytest.approx(10.0, abs=1e-6)
    assert len(path.leg_lengths) == 2 and sum(path.leg_lengths) == pytest.approx(path.length)


def test_blocked_start_is_a_clear_error():
    square = box(-20, -20, 20, 20)
    with pytest.raises(ValueError, match=r"^start \(0, 30\) is 10\.0 m from obstacle 0, inside D_s = 25 m"):
        shortest_path([square], (0.0, 30.0), [Goal((0.0, 200.0))], DS)
    with pytest.raises(ValueError, match="goal 0"):
        shortest_path([square], (0.0, 200.0), [Goal((0.0, 30.0))], DS)


def test_unreachable_goal_is_a_clear_error():
    ring = Polygon([(-200, -200), (200, -200), (200, 200), (-200, 200)],
                   holes=[[(-100, -100), (100, -100), (100, 100), (-100, 100)]])
    with pytest.raises(ValueError, match="cannot be reached"):
        shortest_path([ring], (0.0, 400.0), [Goal((0.0, 0.0))], DS)


def test_episode_with_a_tight_start_reports_nan_and_why():
    # Legitimate (the AUV disc is clear) but within D_s: the episode runs, the oracle is undefined.
    s = Scenario(name="tight", start=StartConfig(position=[500.0, 500.0], psi_deg=90.0),
                 mission=[Waypoint(position=[500.0, 900.0])],
                 obstacles=[PolygonObstacle(vertices=[[510, 480], [560, 480], [560, 520], [510, 520]])])
    ep = run_episode(s, duration=5.0)
    m = ep.metrics
    assert math.isnan(m["oracle_length_m"]) and math.isnan(m["path_length_ratio"])
    assert m["oracle_error"].startswith("start (500, 500) is 10.0 m from obstacle 0")
    assert ep.oracle is None


@pytest.mark.parametrize("name", ["paper_vortex", "paper_dense_convex"])
def test_paper_oracle_keeps_the_safety_distance(name):
    # Its speed (under 0.5 s) is measured by benchmarks/bench_oracle.py, not here.
    scenario = resolve_scenario(load_scenario(f"scenarios/{name}.yaml"))
    path = oracle.scenario_oracle(scenario)
    assert path.length > 0
    # The path keeps D_s (to within the chords' sagitta and the simplification).
    line = shapely.LineString(path.points)
    clearance = min(line.distance(obstacle_polygon(o)) for o in scenario.obstacles)
    assert clearance >= DS - 0.25


def test_vortex_oracle_enters_the_spiral_and_leaves_it():
    scenario = resolve_scenario(load_scenario("scenarios/paper_vortex.yaml"))
    path = oracle.scenario_oracle(scenario)
    centre = np.array([910.0, 1010.0])
    # It comes within the sonar range (80 m) of the target inside the vortex...
    assert np.hypot(*(path.points - centre).T).min() == pytest.approx(80.0, abs=1e-6)
    # ... and ends within the end point's 10 m, after at least the straight-line distances.
    assert math.hypot(*(path.points[-1] - (1400.0, 300.0))) == pytest.approx(10.0, abs=1e-6)
    assert path.leg_lengths[0] >= math.hypot(*(centre - (700.0, 1200.0))) - 80.0
