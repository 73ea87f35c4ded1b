"""The world-frame memory of sonar returns (tracking.obstacle_memory)."""

import numpy as np

from pgoa_drake.tracking.obstacle_memory import ObstacleMemory


def test_one_point_per_cell_the_newest_and_old_ones_forgotten():
    m = ObstacleMemory(cell=2.0, horizon_s=10.0)
    m = m.updated(np.array([[0.5, 0.5], [10.2, 0.1], [np.nan, 1.0]]), 0.0)      # the NaN row is ignored
    m = m.updated(np.array([[1.5, 1.5]]), 5.0)                                   # same cell as (0.5, 0.5)
    assert m.points.tolist() == [[10.2, 0.1], [1.5, 1.5]] and m.times.tolist() == [0.0, 5.0]
    m = m.updated(np.zeros((0, 2)), 12.0)                                        # (10.2, 0.1) is 12 s old
    assert m.points.tolist() == [[1.5, 1.5]] and m.times.tolist() == [5.0]


def test_nothing_seen_and_nothing_forgotten_is_the_same_memory():
    rng = np.random.default_rng(0)
    m = ObstacleMemory(cell=2.0, horizon_s=100.0)
    for t in range(5):
        m = m.updated(rng.uniform(0.0, 40.0, (60, 2)), float(t))
    assert m.updated(np.zeros((0, 2)), 5.0) is m
    assert m.updated(np.full((3, 2), np.nan), 5.0) is m
    # What the thinning would have given back: the same points in the same order (by time,
    # ties in cell order), as a new point in a cell of its own shows.
    more = m.updated(np.array([[500.0, 500.0]]), 5.0)
    assert np.array_equal(more.points[:-1], m.points) and np.array_equal(more.times[:-1], m.times)
    assert more.points[-1].tolist() == [500.0, 500.0]
