"""planners.geometry: point and segment clearances, by hand."""

import numpy as np
import pytest

from pgoa_drake.planners.geometry import point_clearance, segment_clearance

OBSTACLES = np.array([[3.0, 4.0], [10.0, 0.0]])


def test_point_clearance_by_hand_keeps_the_points_shape():
    # (0, 0): 5 to (3, 4), 10 to (10, 0); (10, 1): 1 to (10, 0); (3, 0): 4 to (3, 4).
    assert point_clearance(np.array([0.0, 0.0]), OBSTACLES) == pytest.approx(5.0)
    assert np.shape(point_clearance(np.array([0.0, 0.0]), OBSTACLES)) == ()
    arcs = np.array([[[0.0, 0.0], [10.0, 1.0], [3.0, 0.0]],
                     [[3.0, 4.0], [13.0, 4.0], [-3.0, -4.0]]])            # (2, 3, 2)
    got = point_clearance(arcs, OBSTACLES)
    assert got.shape == (2, 3)
    np.testing.assert_allclose(got, [[5.0, 1.0, 4.0], [0.0, 5.0, 10.0]])


def test_point_clearance_without_obstacles_is_inf_in_the_points_shape():
    got = point_clearance(np.zeros((4, 5, 2)), np.zeros((0, 2)))
    assert got.shape == (4, 5) and np.isinf(got).all()


def test_point_clearance_matches_the_plain_expression_bit_for_bit():
    rng = np.random.default_rng(7)
    xy, obstacles = rng.normal(0.0, 50.0, (31, 20, 2)), rng.normal(0.0, 50.0, (257, 2))
    d = xy[..., None, :] - obstacles
    plain = np.sqrt((d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]).min(axis=-1))
    assert np.array_equal(point_clearance(xy, obstacles), plain)


def test_segment_clearance_by_hand():
    # The segment (0, 0)-(10, 0) passes 4 below (3, 4) and through (10, 0); (0, 0)-(0, 1)
    # ends 3 * sqrt(2) from (3, 4) at (0, 1); the point segment at (0, 10) is
    # 3 * sqrt(5) from it.
    a = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 10.0]])
    b = np.array([[10.0, 0.0], [0.0, 1.0], [0.0, 10.0]])
    np.testing.assert_allclose(segment_clearance(a, b, OBSTACLES[:1]), [4.0, 3.0 * np.sqrt(2.0), 3.0 * np.sqrt(5.0)])
