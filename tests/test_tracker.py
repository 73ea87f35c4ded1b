"""The obstacle tracker (issue 14, part 2) on synthetic detections and on real pings."""

import dataclasses as dc
import math

import numpy as np
import pytest
import shapely

from pgoa_drake.config import PerceptionConfig, SonarConfig
from pgoa_drake.immutable import frozen
from pgoa_drake.perception.perception import perceive
from pgoa_drake.sensing import sonar
from pgoa_drake.tracking import tracker as tk
from pgoa_drake.tracking.tracker import Detection, TrackClass, TrackerConfig, TrackerState
from pgoa_drake.world.moving import ConstantVelocity, MovingBody
from pgoa_drake.world.obstacles import World

CFG = TrackerConfig()
PING = 0.1


def _det(centre, extent=8.0, clipped=False):
    return Detection(frozen(np.asarray(centre, float)), extent, clipped)


def _run(truths, seconds, noise=1.0, seed=0, hidden=lambda t, k: False):
    """Track the true centres `truths(t)` (K, 2) every PING seconds, with Gaussian noise."""
    rng = np.random.default_rng(seed)
    state, history = TrackerState(), []
    for n in range(int(round(seconds / PING)) + 1):
        t = n * PING
        centres = truths(t)
        found = [_det(c + rng.normal(0.0, noise, 2)) for k, c in enumerate(centres) if not hidden(t, k)]
        state = tk.step(state, found, t, CFG)
        history.append((t, state))
    return state, history


# -- the filter, by hand ---------------------------------------------------------------------------
def test_predict_moves_the_mean_and_grows_the_covariance():
    x, P = tk.predict(np.array([0.0, 0.0, 2.0, -1.0]), np.eye(4), 2.0, 0.0)
    assert np.allclose(x, [4.0, -2.0, 2.0, -1.0])
    # Without process noise P' = F P F^T: var(px) = 1 + dt^2 = 5, cov(px, vx) = dt = 2.
    assert P[0, 0] == pytest.approx(5.0) and P[0, 2] == pytest.approx(2.0) and P[2, 2] == pytest.approx(1.0)
    _, Pq = tk.predict(np.zeros(4), np.zeros((4, 4)), 1.0, 0.5)
    assert Pq[0, 0] == pytest.approx(0.25 / 4.0) and Pq[2, 2] == pytest.approx(0.25) and Pq[0, 2] == pytest.approx(0.125)


def test_update_with_equal_variances_splits_the_difference():
    # Prior position variance 4 (std 2) and a measurement of std 2: the mean moves halfway.
    x, P = tk.update(np.zeros(4), np.diag([4.0, 4.0, 1.0, 1.0]), np.array([2.0, -6.0]), 2.0)
    assert np.allclose(x, [1.0, -3.0, 0.0, 0.0]) and P[0, 0] == pytest.approx(2.0)


# -- tracking ----------------------------------------------------------------------------------
def test_one_vessel_converges_to_its_velocity():
    v = np.array([1.5, -0.5])
    state, history = _run(lambda t: [np.array([10.0, 40.0]) + v * t], 30.0)
    (tr,) = state.tracks
    assert tr.cls == TrackClass.MOVING
    assert np.hypot(*(tr.velocity - v)) < 0.15                    # [m/s], from 1 m noise at 10 Hz
    assert np.hypot(*(tr.position - (np.array([10.0, 40.0]) + v * 30.0))) < 1.5
    # Moving within 5 s of first sight, and one identity all the way.
    first_moving = next(t for t, s in history if s.tracks and s.tracks[0].cls == TrackClass.MOVING)
    assert first_moving <= 5.0
    assert {tr.id for _, s in history for tr in s.tracks} == {0}
    # The reported covariance covers the error (within 3 sigma).
    err = tr.velocity - v
    assert float(err @ np.linalg.solve(tr.P[2:, 2:], err)) < 3.0 ** 2


def test_two_crossing_vessels_keep_their_identities():
    a0, va = np.array([0.0, 0.0]), np.array([2.0, 1.0])
    b0, vb = np.array([0.0, 40.0]), np.array([2.0, -1.0])     # they cross at (40, 20) at t = 20 s
    state, history = _run(lambda t: [a0 + va * t, b0 + vb * t], 40.0)
    assert len(state.tracks) == 2
    for t, s in history:
        if t < 3.0:
            continue
        by_id = {tr.id: tr.position for tr in s.tracks}
        assert np.hypot(*(by_id[0] - (a0 + va * t))) < 6.0, t   # track 0 stays on vessel a
        assert np.hypot(*(by_id[1] - (b0 + vb * t))) < 6.0, t
    assert all(tr.cls == TrackClass.MOVING for tr in state.tracks)


def test_a_track_survives_a_short_occlusion_and_is_dropped_after_a_long_one():
    v = np.array([-1.0, 1.0])
    truth = lambda t: [np.array([30.0, 0.0]) + v * t]                # noqa: E731
    state, history = _run(truth, 20.0, hidden=lambda t, k: 8.0 <= t < 11.0)
    assert [tr.id for tr in state.tracks] == [0] and state.tracks[0].cls == TrackClass.MOVING
    during = [s for t, s in history if 8.0 <= t < 11.0]
    assert all(len(s.tracks) == 1 for s in during)                  # coasted on its prediction
    state, _ = _run(truth, 10.0 + CFG.moving_coast_s + 1.0, hidden=lambda t, k: t >= 10.0)
    assert state.tracks == ()                                       # gone moving_coast_s after the last sighting


def test_in_view_by_hand():
    offsets = sonar.beam_offsets(SONAR)                              # +-60 deg, 80 m
    ping = tk.Ping(0.0, frozen(np.array([0.0, 0.0, math.pi / 2])), frozen(np.full(SONAR.n_beams, 80.0)))
    assert tk.in_view(np.array([0.0, 50.0]), 5.0, ping, offsets, 80.0)          # dead ahead (north)
    assert not tk.in_view(np.array([50.0, 0.0]), 5.0, ping, offsets, 80.0)      # 90 deg to starboard
    assert tk.in_view(np.array([0.0, 90.0]), 15.0, ping, offsets, 80.0)         # its near side at 75 m
    assert not tk.in_view(np.array([0.0, 90.0]), 5.0, ping, offsets, 80.0)      # at 85 m


def _coast_unseen(state, t0, psi, seconds):
    """`state` after `seconds` of pings from t0 on that see nothing, the AUV at the origin
    heading `psi`, every beam reaching the sonar's range."""
    offsets, reach = sonar.beam_offsets(SONAR), frozen(np.full(SONAR.n_beams, SONAR.range))
    for n in range(1, int(round(seconds / PING)) + 1):
        t = t0 + n * PING
        state = tk.step(state, [], t, CFG, tk.Ping(t, frozen(np.array([0.0, 0.0, psi])), reach), offsets, SONAR.range)
    return state


def test_a_moving_track_out_of_the_fan_outlives_one_that_vanishes_in_view():
    # A vessel 30 m ahead of the AUV at (0, 0) is tracked to MOVING, then seen no more. Facing
    # it, the miss means it is not there: dropped after moving_coast_s. Facing away, it
    # cannot be seen: kept until unseen_coast_s.
    v = np.array([0.0, 0.5])
    state, _ = _run(lambda t: [np.array([30.0, 0.0]) + v * t], 10.0)
    assert [tr.cls for tr in state.tracks] == [TrackClass.MOVING]
    assert _coast_unseen(state, 10.0, 0.0, CFG.moving_coast_s + 1.0).tracks == ()
    kept = _coast_unseen(state, 10.0, math.pi, CFG.moving_coast_s + 1.0).tracks
    assert [tr.id for tr in kept] == [0]
    assert kept[0].P[0, 0] > state.tracks[0].P[0, 0]                # predicted, at a growing uncertainty
    assert _coast_unseen(state, 10.0, math.pi, CFG.unseen_coast_s + 1.0).tracks == ()


def test_a_moving_track_whose_prediction_has_spread_past_max_position_std_is_dropped():
    # The same vessel out of the fan, its velocity known to +-1.7 m/s (a hull's fragment
    # after a few updates): its position's standard deviation passes 30 m within about 18 s,
    # and it is dropped then, long before unseen_coast_s.
    v = np.array([0.0, 0.5])
    state, _ = _run(lambda t: [np.array([30.0, 0.0]) + v * t], 10.0)
    (tr,) = state.tracks
    vague = dc.replace(state, tracks=(dc.replace(tr, P=frozen(np.diag([4.0, 4.0, 1.7 ** 2, 1.7 ** 2]))),))
    assert [t.id for t in _coast_unseen(vague, 10.0, math.pi, 15.0).tracks] == [0]
    assert _coast_unseen(vague, 10.0, math.pi, 20.0).tracks == ()
    assert [t.id for t in _coast_unseen(state, 10.0, math.pi, 20.0).tracks] == [0]    # known to +-0.1 m/s: kept


def test_only_the_time_predicted_in_view_counts_as_a_miss():
    # A MOVING track out of the fan for 30 s is not dropped the moment the AUV turns to face
    # where it is predicted: it gets moving_coast_s in view from then (a vessel abeam that the
    # AUV turns back towards is met again by its track, not as a new, static one).
    v = np.array([0.0, 0.5])
    state, _ = _run(lambda t: [np.array([30.0, 0.0]) + v * t], 10.0)
    away = _coast_unseen(state, 10.0, math.pi, 30.0)
    assert [tr.missed_in_view_s for tr in away.tracks] == [0.0]
    facing = _coast_unseen(away, 40.0, 0.0, CFG.moving_coast_s - 1.0)
    assert [tr.id for tr in facing.tracks] == [0]                   # 49 s unseen, 19 s of it in view
    assert facing.tracks[0].missed_in_view_s == pytest.approx(CFG.moving_coast_s - 1.0)
    assert _coast_unseen(facing, 40.0 + CFG.moving_coast_s - 1.0, 0.0, 2.0).tracks == ()


def test_clipped_detections_cast_no_velocity_vote():
    state = TrackerState()
    for n in range(50):   # a clipped view whose centre slides at 10 m/s
        state = tk.step(state, [_det([10.0 + n, 0.0], clipped=True)], n * PING, CFG)
    assert [tr.cls for tr in state.tracks] == [TrackClass.STATIC]


def test_a_large_obstacle_is_static_whatever_its_centroid_does():
    state = TrackerState()
    for n in range(100):   # a 150 m wall whose visible part slides along at 3 m/s
        state = tk.step(state, [_det([0.3 * n, 50.0], extent=75.0)], n * PING, CFG)
    assert [tr.cls for tr in state.tracks] == [TrackClass.STATIC]


# -- on real pings ------------------------------------------------------------------------------
SONAR = SonarConfig()
PERCEPTION = PerceptionConfig()


def _ping_track(world, pose_at, seconds, config=CFG):
    offsets = sonar.beam_offsets(SONAR)
    noise = sonar.NoiseTable(7, SONAR.n_beams)
    state, classes = TrackerState(), []
    for n in range(int(round(seconds / PING)) + 1):
        t = n * PING
        pose = pose_at(t)
        ranges = sonar.scan(world, pose, SONAR, offsets, noise.row(n), t=t)
        found = tk.detections(perceive(ranges, pose[:3], SONAR, PERCEPTION), SONAR.n_beams, SONAR.range, config)
        state = tk.step(state, found, t, config, tk.ping_of(t, pose, ranges, SONAR.range), offsets, SONAR.range)
        classes.append({tr.id: tr.cls for tr in state.tracks})
    return state, classes


def test_a_real_vessel_crossing_the_fan_is_tracked_as_moving():
    # A 30 m x 8 m hull crossing 60 m ahead of a still AUV at 1.5 m/s, right to left.
    body = MovingBody([[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]],
                      ConstantVelocity([60.0, -40.0], heading_deg=90.0, speed=1.5))
    state, _ = _ping_track(World([], moving=(body,)), lambda t: np.array([0.0, 0.0, 0.0, 0.0]), 50.0)
    moving = [tr for tr in state.tracks if tr.cls == TrackClass.MOVING]
    assert len(moving) == 1
    assert np.hypot(*(moving[0].velocity - [0.0, 1.5])) < 0.3


def test_a_hull_coming_into_range_bow_first_is_tracked_at_its_speed_through_its_bow():
    # A 60 m x 8 m hull at 2 m/s along its length, 70 m ahead of a still AUV, its bow in
    # range and its stern beyond it for the first 25 s: the part in range grows at the bow's
    # speed, so the middle of what shows moves at 1 m/s. Through the bow, held at its offset
    # from the centre, the track moves at the hull's 2 m/s.
    body = MovingBody([[-30, -4], [27, -4], [30, 0], [27, 4], [-30, 4]],
                      ConstantVelocity([70.0, -60.0], heading_deg=90.0, speed=2.0))
    still = lambda t: np.array([0.0, 0.0, 0.0, 0.0])
    errors = {}
    for anchored in (True, False):
        state, _ = _ping_track(World([], moving=(body,)), still, 20.0, dc.replace(CFG, anchor_ends=anchored))
        (track,) = [tr for tr in state.tracks if tr.cls != TrackClass.TENTATIVE]
        errors[anchored] = float(np.hypot(*(track.velocity - [0.0, 2.0])))
        if anchored:   # its disc takes in the side seen so far: y from the range's -45 m to the bow's +10 m
            side = np.column_stack([np.full(6, 66.0), np.linspace(-40.0, 10.0, 6)])
            assert np.hypot(*(side - track.position).T).max() <= track.extent + 1.0
    assert errors[True] < 0.3                    # [m/s]
    assert errors[False] > 0.6                   # the middle's slide, 1 m/s, less what the filter doubts


def test_detections_say_which_end_is_clipped():
    # Returns from beam 0 (the fan's edge) out to one near the range: both ends clipped; one
    # in the middle of the fan and near: neither.
    pts = np.array([[10.0, 0.0], [10.0, 1.0], [10.0, 2.0]])
    edge, far = tk.detection_of(pts, 0, 2, np.array([10.0, 10.0, 79.0]), 80, 80.0, CFG), \
        tk.detection_of(pts, 30, 32, np.array([10.0, 79.0, 10.0]), 80, 80.0, CFG)
    assert edge.ends_clipped == (True, True) and edge.clipped
    assert far.ends_clipped == (False, False) and far.clipped    # a far return inside: clipped, ends whole
    whole = tk.detection_of(pts, 30, 32, np.array([10.0, 10.0, 10.0]), 80, 80.0, CFG)
    assert whole.ends_clipped == (False, False) and not whole.clipped


def test_a_real_wall_passed_at_cruise_speed_is_static():
    # The AUV flies at 3.5 m/s along a 400 m wall 40 m to its left, with a 10 m post ahead.
    wall = shapely.box(0.0, 40.0, 400.0, 50.0)
    post = shapely.Point(200.0, -20.0).buffer(5.0)
    world = World([wall, post])
    state, classes = _ping_track(world, lambda t: np.array([3.5 * t, 0.0, math.radians(10.0), 3.5]), 60.0)
    assert all(c != TrackClass.MOVING for seen in classes for c in seen.values())
    assert any(tr.cls == TrackClass.STATIC for tr in state.tracks)


def test_tracks_vector_lays_out_confirmed_tracks():
    state, _ = _run(lambda t: [np.array([5.0, 5.0]) + np.array([1.0, 0.0]) * t], 10.0)
    v = tk.tracks_vector(state, 3).reshape(3, len(tk.TRACK_FIELDS))
    assert v[0, 0] == 0 and v[0, 1] == TrackClass.MOVING and np.isnan(v[1:]).all()
    assert v[0, 2] == pytest.approx(15.0, abs=1.5) and v[0, 4] == pytest.approx(1.0, abs=0.2)


def _ping_track_velocity_only(world, pose_at, seconds):
    offsets = sonar.beam_offsets(SONAR)
    noise = sonar.NoiseTable(7, SONAR.n_beams)
    state, moving = TrackerState(), False
    for n in range(int(round(seconds / PING)) + 1):
        t = n * PING
        pose = pose_at(t)
        ranges = sonar.scan(world, pose, SONAR, offsets, noise.row(n), t=t)
        state = tk.step(state, tk.detections(perceive(ranges, pose[:3], SONAR, PERCEPTION), SONAR.n_beams,
                                             SONAR.range, CFG), t, CFG)
        moving |= any(tr.cls == TrackClass.MOVING for tr in state.tracks)
    return moving


def test_a_large_convex_obstacle_passed_close_is_static_by_free_space_not_by_velocity():
    # A convex obstacle of radius 60 m whose middle the AUV passes at 40 m: the middle of the
    # face it sees slides round it at about the AUV's speed.
    rock = shapely.Point(150.0, 100.0).buffer(60.0, 4)
    world = World([rock])
    pose_at = lambda t: np.array([3.5 * t, 0.0, 0.0, 3.5])             # noqa: E731
    _, classes = _ping_track(world, pose_at, 80.0)
    assert any(classes) and all(c != TrackClass.MOVING for seen in classes for c in seen.values())
    assert _ping_track_velocity_only(world, pose_at, 80.0)             # what the velocity test alone says


def test_free_space_of_a_ping_by_hand():
    offsets = sonar.beam_offsets(SONAR)
    reach = np.full(SONAR.n_beams, 50.0)
    ping = tk.Ping(0.0, frozen(np.zeros(3)), frozen(reach))
    pts = np.array([[30.0, 0.0], [48.0, 0.0], [30.0, 60.0], [-30.0, 0.0]])
    # Ahead at 30 m: free (the beams reached 50 m); at 48 m: within the 3 m margin; 63 deg off: outside the fan; behind.
    assert tk.in_free_space(pts, ping, offsets, SONAR.range, 3.0).tolist() == [True, False, False, False]


# -- the system, through a context -------------------------------------------------------------
def test_tracker_system_steps_once_per_new_ping_at_its_ping_time():
    from pgoa_drake.systems.obstacle_tracker import ObstacleTracker

    system = ObstacleTracker(SONAR, PERCEPTION, CFG, max_tracks=4)
    ctx = system.CreateDefaultContext()
    body = MovingBody([[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]],
                      ConstantVelocity([60.0, -20.0], heading_deg=90.0, speed=1.5))
    world, offsets = World([], moving=(body,)), sonar.beam_offsets(SONAR)
    pose = np.zeros(4)
    system.GetInputPort("ping_state").FixValue(ctx, pose)
    faults = np.zeros(5)
    for k in range(60):
        t = k * PING
        system.GetInputPort("ranges").FixValue(ctx, sonar.scan(world, pose, SONAR, offsets, t=t))
        faults[0] = k
        system.GetInputPort("sonar_faults").FixValue(ctx, faults)
        for _ in range(2):   # the same ping twice: stepped once
            ctx.SetTime(t + PING)
            system.CalcForcedUnrestrictedUpdate(ctx, ctx.get_mutable_state())
    tracks = system.GetOutputPort("tracks").Eval(ctx)
    assert tracks.t == pytest.approx(59 * PING)             # the held ping's own time
    (tr,) = [tr for tr in tracks.tracks if tr.hits >= CFG.confirm_hits]
    assert tr.hits == 60 and tr.cls == TrackClass.MOVING
    v = system.GetOutputPort("tracks_vector").Eval(ctx).reshape(4, len(tk.TRACK_FIELDS))
    assert v[0, 1] == TrackClass.MOVING and v[0, 5] == pytest.approx(1.5, abs=0.3) and np.isnan(v[1:]).all()
