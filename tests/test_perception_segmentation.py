"""Eq 7-8: grouping returns into obstacles."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given

from pgoa_drake.perception.segmentation import grouping_distance, segment_beams
from pgoa_drake.sensing.sonar import beam_points
from test_perception_scenes import OFFSETS, RANGE, SONAR, poses, raw_scans, wall_ranges

D_B = grouping_distance(RANGE, SONAR.fov, SONAR.n_beams, 2.0)
ORIGIN = np.zeros(3)


def segments_of(ranges: np.ndarray, pose=ORIGIN) -> list[tuple[int, int]]:
    return segment_beams(beam_points(ranges, np.asarray(pose, float), OFFSETS), D_B)


def test_grouping_distance_eq8_hand_value() -> None:
    # 2 * 80 m * (120 deg = 2.0944 rad) / 79 = 4.2418 m
    assert math.isclose(D_B, 4.2418, abs_tol=1e-4)
    assert grouping_distance(80.0, 1.0, 1, 2.0) == math.inf


def test_threshold_is_strict() -> None:
    nan = [math.nan, math.nan]
    linked = np.array([[0.0, 0.0], [0.999 * D_B, 0.0], nan])
    split = np.array([[0.0, 0.0], [D_B, 0.0], nan])
    assert segment_beams(linked, D_B) == [(0, 1)]
    assert segment_beams(split, D_B) == [(0, 0), (1, 1)]


def test_wall_across_the_fan_is_one_obstacle() -> None:
    assert segments_of(wall_ranges(30.0)) == [(0, SONAR.n_beams - 1)]


def test_a_missing_return_splits() -> None:
    r = wall_ranges(30.0)
    r[10] = 0.0
    assert segments_of(r) == [(0, 9), (11, 79)]


def test_a_range_jump_splits_adjacent_beams() -> None:
    r = np.zeros(SONAR.n_beams)
    r[20:31] = 30.0
    r[31:41] = 50.0
    assert segments_of(r) == [(20, 30), (31, 40)]


def test_single_return_and_empty_scan() -> None:
    r = np.zeros(SONAR.n_beams)
    assert segments_of(r) == []
    r[57] = 12.0
    assert segments_of(r) == [(57, 57)]


@given(raw_scans())
def test_segments_partition_the_returning_beams(r: np.ndarray) -> None:
    segs = segments_of(r)
    covered = [b for first, last in segs for b in range(first, last + 1)]
    assert covered == np.flatnonzero(r > 0).tolist()  # disjoint, ordered, complete
    for (_, last), (first, _) in zip(segs, segs[1:]):
        # Consecutive segments touch only across a real break (a gap or a jump).
        if first == last + 1:
            gap = math.dist(*beam_points(r, ORIGIN, OFFSETS)[[last, first]])
            assert gap >= D_B


@given(raw_scans(), poses)
def test_segmentation_is_invariant_to_moving_scene_and_auv(r: np.ndarray, pose) -> None:
    # Distance between adjacent hits by the law of cosines, independent of any pose;
    # skip scans with a gap within rounding of d_b.
    dtheta = OFFSETS[0] - OFFSETS[1]
    gaps = np.sqrt(r[1:] ** 2 + r[:-1] ** 2 - 2 * r[1:] * r[:-1] * math.cos(dtheta))
    assume(np.all(np.abs(gaps - D_B) > 1e-6))
    assert segments_of(r, pose) == segments_of(r)
