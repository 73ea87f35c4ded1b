"""The route over the remembered map (free-space assumption) on hand-made maps."""

import math

import numpy as np
import pytest

from pgoa_drake.planners.route_over_memory import RouteMap, farthest_visible, route_length

BOUNDS = (0.0, 0.0, 2000.0, 2000.0)
D_S = 25.0


def wall(a, b, spacing=2.0):
    """Remembered returns every `spacing` metres along the segment a-b."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(2, int(np.hypot(*(b - a)) / spacing) + 1)
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)


def clearance(route, points):
    """Smallest distance from the route's vertices to a remembered point."""
    return float(np.sqrt(((route[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)).min())


def test_empty_memory_gives_the_straight_line():
    m = RouteMap.empty(BOUNDS, 10.0, D_S)
    start, goal = np.array([180.0, 180.0]), np.array([1800.0, 1800.0])
    route = m.route(start, goal)
    assert route[0] == pytest.approx(start) and route[-1] == pytest.approx(goal)
    # 8-connected cells round a straight diagonal: no longer than the line plus a cell.
    assert route_length(route) <= math.dist(start, goal) + 10.0
    point, _ = farthest_visible(route, start, np.zeros((0, 2)), D_S, lookahead=3000.0, step=5.0)
    assert point == pytest.approx(goal)


def test_a_u_with_the_target_behind_its_base_is_left_round_an_arm():
    # A U opening towards +x: base x = 1000 from y = 800 to 1200, arms to x = 1400.
    u = np.vstack([wall((1000, 800), (1000, 1200)), wall((1000, 1200), (1400, 1200)),
                   wall((1000, 800), (1400, 800))])
    m = RouteMap.empty(BOUNDS, 10.0, D_S).updated(u)
    start, goal = np.array([1100.0, 1000.0]), np.array([700.0, 1000.0])    # inside; behind the base
    route = m.route(start, goal)
    assert route is not None
    assert route[:, 0].max() >= 1400.0 + D_S - 1e-9                         # out past the arms' ends, D_s off
    assert route[:, 1].max() >= 1200.0 + D_S - 1e-9 or route[:, 1].min() <= 800.0 - D_S + 1e-9   # round an arm
    assert clearance(route[1:-1], u) >= D_S - 10.0 * math.sqrt(0.5)       # cell centres keep D_s
    # What the AUV is given: a point it can see, inside the U towards the mouth.
    point, _ = farthest_visible(route, start, u, D_S, lookahead=200.0, step=5.0)
    assert point[0] > start[0] + 50.0 and 800.0 < point[1] < 1200.0


def test_a_c_whose_exit_is_behind_its_wall_is_left_by_its_mouth():
    # A ring of radius 200 about (1000, 1000) open over 60 deg towards +x; the next target
    # lies 600 m behind the wall, at -x.
    theta = np.radians(np.arange(30.0, 330.0, 0.5))
    ring = np.column_stack([1000 + 200 * np.cos(theta), 1000 + 200 * np.sin(theta)])
    m = RouteMap.empty(BOUNDS, 10.0, D_S).updated(ring)
    start, goal = np.array([1000.0, 1000.0]), np.array([400.0, 1000.0])
    route = m.route(start, goal)
    assert route is not None
    r = np.hypot(*(route - [1000.0, 1000.0]).T)
    leave = int(np.argmax(r > 200.0))                      # where the route first crosses the ring
    bearing = math.degrees(math.atan2(*(route[leave] - [1000.0, 1000.0])[::-1]))
    assert abs(bearing) < 30.0                             # through the mouth
    assert route_length(route) > 600.0 + 2 * 200.0 - 100.0  # out and round, not through the wall


def test_no_route_when_walled_in():
    theta = np.radians(np.arange(0.0, 360.0, 0.5))
    ring = np.column_stack([1000 + 200 * np.cos(theta), 1000 + 200 * np.sin(theta)])
    m = RouteMap.empty(BOUNDS, 10.0, D_S).updated(ring)
    assert m.route([1000.0, 1000.0], [400.0, 1000.0]) is None


def test_a_start_within_the_inflation_is_joined_to_the_nearest_free_cell():
    m = RouteMap.empty(BOUNDS, 10.0, D_S).updated(wall((1000, 500), (1000, 1500)))
    start = np.array([985.0, 1000.0])                      # 15 m from the wall
    route = m.route(start, [500.0, 1000.0])
    assert route is not None and route[0] == pytest.approx(start)
    assert route[1][0] < 1000.0 - D_S + 1e-9                # the first cell is out of the inflation


def test_updating_blocks_exactly_the_cells_within_the_inflation():
    m = RouteMap.empty((0.0, 0.0, 200.0, 200.0), 10.0, D_S)
    p = np.array([[103.0, 97.0]])
    new = m.updated(p)
    centres = m.centre(np.argwhere(np.ones(m.shape, bool))).reshape(*m.shape, 2)
    expected = np.hypot(*(centres - p[0]).transpose(2, 0, 1)) < D_S
    assert np.array_equal(new.blocked, expected)
    assert not m.blocked.any()                             # the old map is unchanged
    assert new.updated(p) is new                           # nothing new: no copy
    assert m.updated(np.array([[np.nan, np.nan]])) is m


def test_the_edge_band_keeps_routes_off_the_bounds_and_closes_a_corner():
    """A wall up from near the bottom edge to y = 640, whose lower end is 40 m off the edge:
    without the band a route passes between it and the edge (the inflation leaves a 15 m
    strip); with a 30 m band (the 5 m geofence and 25 m of room) it goes round the top."""
    w = wall((1000, 640), (1000, 40))
    start, goal = np.array([900.0, 200.0]), np.array([1100.0, 200.0])
    plain = RouteMap.empty(BOUNDS, 10.0, D_S).updated(w)
    assert plain.route(start, goal)[:, 1].min() < 40.0
    banded = plain.with_edge(30.0)
    route = banded.route(start, goal)
    assert route[:, 1].max() >= 640.0 + D_S - 1e-9                        # round the wall's far end
    assert route[1:-1, 1].min() >= 30.0                                   # cell centres out of the band
    centres = banded.centre(np.argwhere(np.ones(banded.shape, bool))).reshape(*banded.shape, 2)
    inward = np.minimum.reduce([centres[..., 0], 2000.0 - centres[..., 0], centres[..., 1], 2000.0 - centres[..., 1]])
    assert np.array_equal(banded.blocked, plain.blocked | (inward < 30.0))
    # The band is known ground, not an obstacle in the way: a straight way along it is
    # not "blocked", and a start inside it is joined to the nearest free cell.
    assert not banded.segment_blocked([100.0, 10.0], [800.0, 10.0])
    edge_start = np.array([500.0, 8.0])
    r = banded.route(edge_start, [500.0, 600.0])
    assert r is not None and r[0] == pytest.approx(edge_start) and r[1][1] >= 30.0
    # A return inside the band makes its cells BLOCKED, so they then count as in the way.
    assert banded.updated(wall((400, 10), (400, 20))).segment_blocked([100.0, 10.0], [800.0, 10.0])
    assert plain.with_edge(0.0) is plain and banded.edge_depth == 30.0
