"""Ray casting and the ForwardLookingSonar system against hand-placed geometry."""

import math

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from pgoa_drake.sensing import sonar
from pgoa_drake.config import SonarConfig
from pgoa_drake.systems.forward_looking_sonar import ForwardLookingSonar
from pgoa_drake.world.obstacles import World

QUIET = SonarConfig(noise_std_per_m=0.0)


def square_ahead(distance=50.0, half=10.0):
    """A square whose near face is `distance` m ahead (+x) of the origin, 2*half wide."""
    return box(distance, -half, distance + 2 * half, half)


def test_beam_convention_left_to_right():
    off = sonar.beam_offsets(QUIET)
    assert off[0] == pytest.approx(math.radians(60))
    assert off[-1] == pytest.approx(math.radians(-60))
    assert np.all(np.diff(off) < 0)
    assert sonar.beam_offsets(SonarConfig(n_beams=1)) == pytest.approx([0.0])


def test_square_at_known_distance_hits_expected_beams_with_expected_ranges():
    world = World([square_ahead(50.0, 10.0)])
    off = sonar.beam_offsets(QUIET)
    r = sonar.scan(world, np.array([0.0, 0.0, 0.0]), QUIET, off)
    half_angle = math.atan2(10.0, 50.0)                  # 11.31 deg to the near corners
    expected_hit = np.abs(off) <= half_angle
    assert np.array_equal(r > 0, expected_hit)
    # The near face is the plane x = 50: range = 50 / cos(offset).
    assert r[expected_hit] == pytest.approx(50.0 / np.cos(off[expected_hit]))
    # Beam spacing is 120 / 79 = 1.519 deg: 2 * 11.31 / 1.519 -> 14 beams hit.
    assert expected_hit.sum() == 14


def test_heading_rotates_the_fan():
    world = World([box(-10, 40, 10, 60)])                # north of the AUV
    off = sonar.beam_offsets(QUIET)
    east = sonar.scan(world, np.array([0.0, 0.0, 0.0]), QUIET, off)
    north = sonar.scan(world, np.array([0.0, 0.0, math.pi / 2]), QUIET, off)
    assert not east.any()                                # 90 deg off the east heading
    assert north.max() > 0 and north[north > 0].min() == pytest.approx(40.0 / math.cos(math.radians(60 / 79)))


def test_near_obstacle_occludes_far_one():
    world = World([square_ahead(30.0, 5.0), square_ahead(60.0, 20.0)])
    off = sonar.beam_offsets(QUIET)
    r = sonar.scan(world, np.array([0.0, 0.0, 0.0]), QUIET, off)
    centre = np.abs(off) <= math.atan2(5.0, 30.0) - 1e-9
    assert r[centre] == pytest.approx(30.0 / np.cos(off[centre]))
    outer = (np.abs(off) > math.atan2(5.0, 30.0) + 1e-9) & (np.abs(off) < math.atan2(20.0, 60.0))
    assert outer.any() and r[outer] == pytest.approx(60.0 / np.cos(off[outer]))


def test_nothing_outside_range_or_fan():
    world = World([square_ahead(85.0, 10.0),             # beyond 80 m
                   box(-40, -5, -30, 5),                 # behind
                   box(-5, 40, 5, 50)])                  # 90 deg to the left
    r = sonar.scan(world, np.array([0.0, 0.0, 0.0]), QUIET, sonar.beam_offsets(QUIET))
    assert not r.any()
    long = SonarConfig(range=SonarConfig.SEABAT_6012_RANGE, noise_std_per_m=0.0)
    r = sonar.scan(world, np.array([0.0, 0.0, 0.0]), long, sonar.beam_offsets(long))
    assert r[r > 0].min() == pytest.approx(85.0 / math.cos(math.radians(60 / 79)))  # the 150 m preset sees it


def test_concave_polygon_first_hit_only():
    # A U open towards the AUV: beams into the U hit the back wall, not the arm behind it.
    u = Polygon([(40, -20), (70, -20), (70, 20), (40, 20), (40, 10), (60, 10), (60, -10), (40, -10)])
    world = World([u])
    off = sonar.beam_offsets(QUIET)
    r = sonar.scan(world, np.array([0.0, 0.0, 0.0]), QUIET, off)
    straight = np.argmin(np.abs(off))
    assert r[straight] == pytest.approx(60.0 / math.cos(off[straight]))


def test_noise_statistics_scale_with_distance():
    cfg = SonarConfig(noise_std_per_m=0.02)
    world = World([square_ahead(50.0, 30.0)])
    off = sonar.beam_offsets(cfg)
    pose = np.array([0.0, 0.0, 0.0])
    true = sonar.scan(world, pose, QUIET, off)
    table = sonar.NoiseTable(seed=7, n_beams=cfg.n_beams)
    rel = np.array([(sonar.scan(world, pose, cfg, off, table.row(k)) - true)[true > 0] / true[true > 0]
                    for k in range(400)]).ravel()
    assert abs(rel.mean()) < 0.002                       # unbiased
    assert rel.std() == pytest.approx(0.02, rel=0.05)    # std = 0.02 x distance


def test_noise_is_a_pure_function_of_seed_and_ping():
    a = sonar.NoiseTable(seed=3, n_beams=80)
    b = sonar.NoiseTable(seed=3, n_beams=80)
    assert np.array_equal(a.row(5000), b.row(5000))      # b never drew rows 0..4999
    assert np.array_equal(a.row(12), b.row(12))
    assert not np.array_equal(a.row(12), sonar.NoiseTable(seed=4, n_beams=80).row(12))


def test_noisy_ranges_stay_inside_the_declared_range():
    cfg = SonarConfig(noise_std_per_m=0.5)
    world = World([square_ahead(78.0, 30.0)])
    off = sonar.beam_offsets(cfg)
    table = sonar.NoiseTable(seed=1, n_beams=cfg.n_beams)
    for k in range(50):
        r = sonar.scan(world, np.zeros(3), cfg, off, table.row(k))
        assert np.all((r == 0) | ((r > 0) & (r <= cfg.range)))


def test_sonar_system_through_context():
    world = World([square_ahead(50.0, 10.0)])
    system = ForwardLookingSonar(world, QUIET, seed=0)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 3.5])
    assert not system.GetOutputPort("ranges").Eval(ctx).any()   # nothing before the first ping
    update = system.EvalUniquePeriodicDiscreteUpdate(ctx)
    ctx.SetDiscreteState(0, update.get_vector(0).CopyToVector())
    ctx.SetDiscreteState(1, update.get_vector(1).CopyToVector())
    ranges = system.GetOutputPort("ranges").Eval(ctx)
    assert ranges[np.argmin(np.abs(system.offsets))] == pytest.approx(50.0, abs=0.02)
    assert system.GetOutputPort("ping_state").Eval(ctx) == pytest.approx([0.0, 0.0, 0.0, 3.5])
