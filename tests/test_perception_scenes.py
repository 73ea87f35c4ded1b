"""Analytic sonar scans for the perception tests (no ray caster involved).

Scenes are described in the AUV frame (x along the heading, y to the left); a beam at
offset theta is the ray t (cos theta, sin theta), t > 0. Ranges beyond the sonar range
read 0 (no return), as the sonar reports them. The test functions at the bottom check
the helpers themselves against hand values.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from pgoa_drake.config import SonarConfig
from pgoa_drake.sensing.sonar import beam_offsets

SONAR = SonarConfig()
OFFSETS = beam_offsets(SONAR)
RANGE = SONAR.range


def _clip(t: np.ndarray, max_range: float) -> np.ndarray:
    t = np.where(np.isfinite(t) & (t > 0.0) & (t <= max_range), t, 0.0)
    return t


def wall_ranges(d: float, y_min: float = -math.inf, y_max: float = math.inf,
                offsets: np.ndarray = OFFSETS, max_range: float = RANGE) -> np.ndarray:
    """A wall x = d (perpendicular to the heading) spanning y in [y_min, y_max]:
    beam theta hits it at y = d tan theta, range d / cos theta."""
    y = d * np.tan(offsets)
    t = np.where((y >= y_min) & (y <= y_max), d / np.cos(offsets), 0.0)
    return _clip(t, max_range)


def box_ranges(x_min: float, x_max: float, y_min: float, y_max: float,
               offsets: np.ndarray = OFFSETS, max_range: float = RANGE) -> np.ndarray:
    """An axis-aligned box in the AUV frame (slab method: the entry distance)."""
    ux, uy = np.cos(offsets), np.sin(offsets)
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.sort(np.stack((x_min / ux, x_max / ux)), axis=0)
        ty = np.sort(np.stack((y_min / uy, y_max / uy)), axis=0)
    # A ray parallel to a slab is inside it for all t, or never.
    tx[:, ux == 0.0] = [[-math.inf], [math.inf]] if x_min < 0.0 < x_max else math.nan
    ty[:, uy == 0.0] = [[-math.inf], [math.inf]] if y_min < 0.0 < y_max else math.nan
    enter = np.maximum(tx[0], ty[0])
    leave = np.minimum(tx[1], ty[1])
    return _clip(np.where(enter <= leave, enter, math.nan), max_range)


def disc_ranges(cx: float, cy: float, radius: float, offsets: np.ndarray = OFFSETS,
                max_range: float = RANGE) -> np.ndarray:
    """A disc centred (cx, cy) in the AUV frame: t = c.u - sqrt(r^2 - |c|^2 + (c.u)^2)."""
    cu = cx * np.cos(offsets) + cy * np.sin(offsets)
    disc = radius**2 - (cx**2 + cy**2) + cu**2
    with np.errstate(invalid="ignore"):
        t = cu - np.sqrt(disc)
    return _clip(t, max_range)


def combine(*scans: np.ndarray) -> np.ndarray:
    """The nearest return of several objects on each beam (occlusion)."""
    stacked = np.stack(scans)
    stacked = np.where(stacked > 0.0, stacked, math.inf)
    nearest = stacked.min(axis=0)
    return np.where(np.isfinite(nearest), nearest, 0.0)


def to_world(local: np.ndarray, pose) -> np.ndarray:
    """AUV-frame points to world points."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    local = np.asarray(local, dtype=float)
    return np.stack((pose[0] + c * local[..., 0] - s * local[..., 1],
                     pose[1] + s * local[..., 0] + c * local[..., 1]), axis=-1)


# -- hypothesis strategies ---------------------------------------------------------

poses = st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3),
                  st.floats(-math.pi, math.pi))


@st.composite
def disc_scenes(draw, max_discs: int = 4) -> np.ndarray:
    """Ranges of 1..max_discs discs somewhere ahead (some may be out of the fan), all at
    least 1 m clear of the AUV."""
    scans = []
    for _ in range(draw(st.integers(1, max_discs))):
        bearing = draw(st.floats(-1.3, 1.3))
        dist = draw(st.floats(10.0, 100.0))
        radius = draw(st.floats(0.5, min(30.0, dist - 1.0)))
        scans.append(disc_ranges(dist * math.cos(bearing), dist * math.sin(bearing), radius))
    return combine(*scans)


@st.composite
def raw_scans(draw) -> np.ndarray:
    """Arbitrary valid ranges: each beam 0 or in (0, range], runs of equal values likely."""
    values = draw(st.lists(st.one_of(st.just(0.0), st.floats(0.5, RANGE)),
                           min_size=SONAR.n_beams, max_size=SONAR.n_beams))
    return np.array(values)


# -- the helpers themselves ---------------------------------------------------------

def test_wall_ranges_are_d_over_cos() -> None:
    r = wall_ranges(30.0)
    assert math.isclose(r[0], 60.0)  # 30 / cos 60 deg
    assert math.isclose(r[-1], 60.0)
    assert np.all(r >= 30.0)


def test_box_ranges_front_face_and_miss() -> None:
    r = box_ranges(30.0, 40.0, -5.0, 5.0)
    mid = SONAR.n_beams // 2
    assert math.isclose(r[mid], 30.0 / math.cos(OFFSETS[mid]))
    assert r[0] == 0.0 and r[-1] == 0.0
    # Straight ahead (a ray parallel to the y slabs) and a face seen edge-on.
    assert box_ranges(30.0, 40.0, -5.0, 5.0, np.array([0.0]))[0] == 30.0
    assert box_ranges(30.0, 40.0, 5.0, 15.0, np.array([0.0]))[0] == 0.0
    # The side face y = 5 of a box to the left: hit at x = 5 / tan(theta).
    theta = math.atan2(5.0, 35.0)
    assert math.isclose(box_ranges(30.0, 40.0, 5.0, 15.0, np.array([theta]))[0],
                        math.hypot(35.0, 5.0))


def test_disc_ranges_straight_ahead() -> None:
    offsets = np.array([0.0])
    assert math.isclose(disc_ranges(50.0, 0.0, 10.0, offsets)[0], 40.0)
    assert disc_ranges(50.0, 20.0, 10.0, offsets)[0] == 0.0
