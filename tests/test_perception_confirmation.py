"""Confirmation of returns over pings (perception.confirmation) and its LeafSystem."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import pytest
from shapely.geometry import box

from pgoa_drake.sensing import sonar
from pgoa_drake.config import PerceptionConfig, SonarConfig
from pgoa_drake.perception import confirmation as cf
from pgoa_drake.perception.segmentation import grouping_distance
from pgoa_drake.systems.return_confirmation import ReturnConfirmation
from pgoa_drake.world.obstacles import World

CFG = PerceptionConfig()
NAN = [np.nan, np.nan]


def _confirm(points, history, d_b=8.0):
    points = np.asarray(points, float)
    ranges = np.where(np.isnan(points[:, 0]), 0.0, np.hypot(points[:, 0], points[:, 1]))
    return cf.confirmed(points, ranges, np.asarray(history, float), d_b, 1.0, 0.0, 1)


def test_tolerance_grows_with_range():
    np.testing.assert_allclose(cf.tolerances(np.array([0.0, 100.0]), 6.0, 0.03), [6.0, 9.0])


def test_polyline_bridges_one_dropped_beam_but_not_two():
    # beams 0, 2 (one dropped between, 5 m apart: linked since 5 < 8 x 2) and 5 (3 beams on).
    pts = np.array([[0.0, 0.0], NAN, [5.0, 0.0], NAN, NAN, [6.0, 0.0]])
    a, b, ends = cf.return_polyline(pts, d_b=8.0)
    assert len(a) == 4                                     # 3 points + one link
    np.testing.assert_array_equal(a[3], [0.0, 0.0])
    np.testing.assert_array_equal(b[3], [5.0, 0.0])
    np.testing.assert_array_equal(ends[3], [0, 2])


def test_distance_to_a_piece_is_to_its_nearest_point():
    d = cf.distances_to_polyline(np.array([[1.0, 1.0], [-3.0, 4.0]]),
                                 np.array([[0.0, 0.0]]), np.array([[2.0, 0.0]]))
    np.testing.assert_allclose(d[:, 0], [1.0, 5.0])        # above the middle; 3-4-5 off the end


def test_a_return_is_confirmed_only_by_every_previous_ping():
    here = [[50.0, 0.0], NAN, NAN]
    near = [[50.5, 0.5], NAN, NAN]
    far = [[80.0, 0.0], NAN, NAN]
    assert _confirm(here, [near, near]).tolist() == [True, False, False]
    assert _confirm(here, [near, far]).tolist() == [False, False, False]
    assert _confirm(here, []).tolist() == [True, False, False]          # confirm_pings = 1
    assert _confirm(here, [near, [NAN] * 3]).tolist() == [False] * 3    # history not yet filled


def test_a_return_far_in_beams_does_not_confirm():
    """Near the sonar beams are dense: a return 3 beams over, 0.5 m away, is another echo."""
    here = [[5.0, 0.0], NAN, NAN, NAN, NAN]
    other = [NAN, NAN, NAN, [5.0, 0.5], NAN]
    assert not _confirm(here, [other]).any()


def test_an_empty_ping_is_no_evidence():
    history = np.full((2, 3, 2), np.nan)
    ping = np.array([[1.0, 2.0], NAN, NAN])
    assert cf.pushed(history, np.full((3, 2), np.nan)) is history
    np.testing.assert_array_equal(cf.pushed(history, ping)[0], ping)
    assert cf.pushed(np.zeros((0, 3, 2)), ping).shape == (0, 3, 2)


def _run(world, config: SonarConfig, pings: int, seed: int = 7):
    """(spurious kept, spurious raw, true kept, true raw) over `pings` pings from a moving AUV."""
    off, d_b = sonar.beam_offsets(config), grouping_distance(config.range, config.fov, config.n_beams, CFG.lambda_t)
    noise, draws = sonar.NoiseTable(seed, config.n_beams), sonar.FaultDraws(seed, config)
    history = np.full((CFG.confirm_pings - 1, config.n_beams, 2), np.nan)
    counts = np.zeros(4, int)
    for k in range(pings):
        pose = np.array([-30.0 + 0.3 * (k % 200), 0.0, 0.3 * np.sin(0.05 * k)])
        true = sonar.true_ranges(world, pose, config, off)
        r, _ = sonar.scan_ping(world, pose, config, off, noise.row(k), draws.ping(k))
        points = sonar.beam_points(r, pose, off)
        keep = cf.confirmed(points, r, history, d_b, CFG.confirm_distance, CFG.confirm_range_fraction,
                            CFG.confirm_beams)
        history = cf.pushed(history, points)
        real = (r > 0) & (true > 0) & (np.abs(r - true) < 10.0)
        spurious = (r > 0) & ~real
        counts += [np.sum(keep & spurious), spurious.sum(), np.sum(keep & real), real.sum()]
    return counts


def test_clutter_at_1_percent_is_almost_never_confirmed_in_open_water():
    cfg = dc.replace(SonarConfig(), clutter_rate=0.01, noise_std_abs=2.0, dropout_prob=0.05)
    kept, raw, _, _ = _run(World([]), cfg, 3000)
    assert raw > 0.9 * 0.01 * 80 * 3000                   # about 0.8 spurious returns a ping
    assert kept <= 2                                     # of about 2400


def test_a_noisy_wall_with_dropout_is_confirmed():
    cfg = dc.replace(SonarConfig(), clutter_rate=0.01, noise_std_abs=2.0, dropout_prob=0.2)
    _, _, kept, raw = _run(World([box(100.0, -400.0, 110.0, 400.0)]), cfg, 1000)
    assert kept >= 0.9 * raw


# -- the LeafSystem through a context -------------------------------------------------

def _system(pings=3):
    system = ReturnConfirmation(SonarConfig(), dc.replace(CFG, confirm_pings=pings))
    return system, system.CreateDefaultContext()


def _step(system, context, ranges, pose):
    system.GetInputPort("ranges").FixValue(context, ranges)
    system.GetInputPort("ping_state").FixValue(context, pose)
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))
    return system.GetOutputPort("ranges").Eval(context), system.GetOutputPort("returns_rejected").Eval(context)[0]


def test_system_passes_a_wall_from_the_third_ping_and_holds_its_pose():
    system, context = _system()
    wall = np.full(80, 60.0)
    pose = np.array([1.0, 2.0, 0.0, 3.0])
    for k in range(2):
        out, rejected = _step(system, context, wall, pose)
        assert not out.any() and rejected == 80
    out, rejected = _step(system, context, wall, pose)
    np.testing.assert_array_equal(out, wall)
    assert rejected == 0
    np.testing.assert_array_equal(system.GetOutputPort("ping_state").Eval(context), pose)


def test_system_drops_a_lone_echo_among_a_wall():
    system, context = _system()
    wall = np.full(80, 60.0)
    for _ in range(2):
        _step(system, context, wall, np.zeros(4))
    echo = wall.copy()
    echo[10] = 20.0
    out, rejected = _step(system, context, echo, np.zeros(4))
    assert out[10] == 0.0 and rejected == 1
    assert (out[np.arange(80) != 10] == 60.0).all()


@pytest.mark.parametrize("pings", [2, 4])
def test_system_confirm_pings_is_the_number_of_pings_seen(pings):
    system, context = _system(pings)
    wall = np.full(80, 60.0)
    seen = [bool(_step(system, context, wall, np.zeros(4))[0].any()) for _ in range(pings + 1)]
    assert seen == [False] * (pings - 1) + [True, True]
