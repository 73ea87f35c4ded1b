"""PGOA's predictive program against tracked moving obstacles (issue 14, part 3): the
time-indexed distance, its gradient, the program's constraint, the planner's use of tracks."""

import dataclasses as dc

import numpy as np
import pytest

from pgoa_drake.immutable import frozen
from pgoa_drake.planners.pgoa import prediction, program
from pgoa_drake.planners.pgoa.modes import Mode
from pgoa_drake.planners.pgoa.prediction import CostWeights
from pgoa_drake.tracking import tracker as tk
from pgoa_drake.tracking.tracker import Track, TrackClass

H, N, U = 3.0, 10, 2.0
TIMES = H * np.arange(1, N + 1)


def _track(position, velocity, extent=10.0, std=0.5):
    P = np.diag([std ** 2, std ** 2, 0.01, 0.01])
    return Track(7, frozen(np.array([*position, *velocity], float)), frozen(P), extent, 20, 10, 0.0,
                 TrackClass.MOVING)


def test_movers_by_hand():
    # A track at (100, 0) moving +y at 2 m/s, extent 10 m, no uncertainty: at t = 5 s it is at (100, 10).
    movers = tk.predicted_movers([_track((100.0, 0.0), (0.0, 2.0), std=0.0)], 0.0, np.array([5.0]), 2.0)
    assert movers.shape == (1, 1, 3) and np.allclose(movers[0, 0], [100.0, 10.0, 10.0 + 2.0 * 0.5])
    # Predicted distance: |p - c| - radius, and its unit vector from the centre.
    d, unit, closer = prediction.with_movers(np.array([50.0]), np.array([[100.0, 40.0]]), movers)
    assert d[0] == pytest.approx(30.0 - 11.0) and np.allclose(unit, [[0.0, 1.0]]) and closer[0]
    # A static point nearer wins.
    d, _, closer = prediction.with_movers(np.array([5.0]), np.array([[100.0, 40.0]]), movers)
    assert d[0] == 5.0 and not closer[0]


def test_the_moving_distance_and_its_gradient_match_finite_differences():
    rng = np.random.default_rng(4)
    movers = tk.predicted_movers([_track((60.0, -40.0), (0.0, 1.5)), _track((90.0, 30.0), (-1.0, -0.5))],
                                 0.0, TIMES, 2.0)
    obstacles = np.array([[40.0, 60.0], [45.0, 62.0]])
    goal = np.array([200.0, 0.0])
    w = CostWeights()
    for _ in range(5):
        r = rng.uniform(-0.05, 0.05, N)
        (J, g), (d, jac) = prediction.cost_constraint_and_gradients(r, np.zeros(2), 0.0, U, H, goal, obstacles, w,
                                                                     movers=movers)
        eps = 1e-6
        for j in range(N):
            e = np.zeros(N)
            e[j] = eps
            (Jp, _), (dp, _) = prediction.cost_constraint_and_gradients(r + e, np.zeros(2), 0.0, U, H, goal,
                                                                         obstacles, w, movers=movers)
            (Jm, _), (dm, _) = prediction.cost_constraint_and_gradients(r - e, np.zeros(2), 0.0, U, H, goal,
                                                                         obstacles, w, movers=movers)
            assert g[j] == pytest.approx((Jp - Jm) / (2 * eps), rel=1e-4, abs=1e-6)
            assert np.allclose(jac[:, j], (dp - dm) / (2 * eps), atol=1e-5)
        # The batch and single-plan distances agree.
        _, batch = prediction.predicted_distances(r[None], np.zeros(2), 0.0, U, H, obstacles, movers=movers)
        d_ref, _ = prediction.distance_constraint(r, np.zeros(2), 0.0, U, H, obstacles, movers=movers)
        assert np.allclose(batch[0], d) and np.allclose(d_ref, d)


def test_the_program_keeps_each_step_clear_of_the_track_at_that_time():
    # Straight ahead at 2 m/s along +x for 30 s; a vessel crossing from the right (+y at
    # 1 m/s) that is at (60, 0), on the straight line, at t = 30 s, the horizon's end.
    vessel = _track((60.0, -30.0), (0.0, 1.0), extent=5.0, std=0.3)
    movers = tk.predicted_movers([vessel], 0.0, TIMES, 2.0)
    straight = np.zeros(N)
    p = program.ProgramInput(position=np.zeros(2), psi=0.0, speed=U, step_s=H, goal=np.array([120.0, 0.0]),
                             obstacles=np.zeros((0, 2)), rate_bound=U / 25.0, weights=CostWeights(),
                             min_distance=25.0, movers=movers)
    assert program.clearance(straight, p) < 1.0                     # the straight plan meets it
    # A static point where the vessel is at t = 0 would not stop the straight plan.
    static = program.ProgramInput(**{**p.__dict__, "movers": None, "obstacles": np.array([[60.0, -30.0]])})
    assert program.clearance(straight, static) > 10.0
    result = program.solve(p, program.manoeuvres(N, p.rate_bound), max_iterations=50)
    assert result.status < 2 and result.min_distance >= 25.0 - program.FEASIBILITY_TOLERANCE
    d, _ = prediction.distance_constraint(result.rates, p.position, p.psi, U, H, p.obstacles, movers=movers)
    assert d.min() == pytest.approx(result.min_distance)


def test_split_returns_keeps_a_moving_tracks_returns_out_of_memory():
    tracks = [_track((50.0, 0.0), (1.0, 0.0), extent=10.0)]
    pts = np.array([[52.0, 3.0], [64.0, 0.0], [100.0, 0.0]])
    static, moving = tk.split_returns(pts, tracks, margin=5.0)
    assert moving.tolist() == [[52.0, 3.0], [64.0, 0.0]] and static.tolist() == [[100.0, 0.0]]
    static, moving = tk.split_returns(pts, [], margin=5.0)
    assert len(static) == 3 and not len(moving)


# -- the planner and its system ---------------------------------------------------------------
def _vessel_scene(centre=(570.0, 470.0), heading_deg=90.0, speed=2.0, target=(900.0, 500.0)):
    """An AUV at (500, 500) heading +x at 2 m/s and a 30 m hull at `centre` heading
    `heading_deg` at `speed`, the target at `target`; its scan and a MOVING track of it (a
    4 m off, as a track is). By default the hull is 66 m ahead and 30 m to starboard,
    crossing to port at 2 m/s, and the target 400 m ahead."""
    from pgoa_drake.experiments.scenario import Scenario, StartConfig, Waypoint
    from pgoa_drake.perception.perception import perceive
    from pgoa_drake.sensing import sonar
    from pgoa_drake.world.moving import ConstantVelocity, MovingBody
    from pgoa_drake.world.obstacles import World

    scenario = Scenario(start=StartConfig(position=[500.0, 500.0], psi_deg=0.0), mission=[Waypoint(list(target))])
    body = MovingBody([[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]],
                      ConstantVelocity(list(centre), heading_deg=heading_deg, speed=speed))
    pose = np.array([500.0, 500.0, 0.0, 2.0])
    ranges = sonar.scan(World([], moving=(body,)), pose, scenario.sonar, sonar.beam_offsets(scenario.sonar))
    perception = perceive(ranges, pose[:3], scenario.sonar, scenario.perception)
    h = np.radians(heading_deg)
    x = np.array([centre[0] - 4.0, centre[1], speed * np.cos(h), speed * np.sin(h)])
    track = Track(3, frozen(x), frozen(np.diag([1.0, 1.0, 0.04, 0.04])), 15.0, 30, 10, 0.0, TrackClass.MOVING)
    return scenario, pose, perception, tk.TrackerState((track,), 4, 0.0)


def test_a_moving_tracks_returns_stay_out_of_the_memory_and_its_prediction_shapes_the_plan():
    from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig

    scenario, pose, perception, tracks = _vessel_scene()
    assert perception.n_obstacles >= 1
    vessel_then = {}
    for use_tracks in (True, False):
        # The solve fails here; the emergency turn at the solve's speed shows the side (at the
        # cruise speed it crosses ahead instead, further off: the test below).
        planner = PgoaPlanner(PgoaPlannerConfig(use_tracks=use_tracks, emergency_cruise_with_vessels=False), scenario)
        result = planner.plan(0.0, pose, perception, np.array([900.0, 500.0]), planner.initial_memory(),
                              tracks=tracks)
        remembered = result.memory.obstacles.points
        wake = (np.hypot(*(remembered - [566.0, 470.0]).T) < 20.0).any() if len(remembered) else False
        assert wake != use_tracks                    # with tracks, no wake of the vessel in the memory
        times = planner.config.step_s * np.arange(1, len(result.predicted) + 1)
        movers = tk.predicted_movers(tk.moving(tracks), tracks.t, times, 0.0)
        d, _, _ = prediction.with_movers(np.full(len(times), np.inf), result.predicted, movers)
        vessel_then[use_tracks] = (d.min(), result.predicted[3, 1] - pose[1])
    # Treated as static, the vessel is passed on the port side, ahead of where it is going;
    # predicted, on the starboard side, behind it, and further from where it will be.
    assert vessel_then[False][1] > 0.0 > vessel_then[True][1]
    assert vessel_then[True][0] > vessel_then[False][0] + 10.0
    planner = PgoaPlanner(PgoaPlannerConfig(), scenario)
    result = planner.plan(0.0, pose, perception, np.array([900.0, 500.0]), planner.initial_memory(), tracks=tracks)
    d, _, _ = prediction.with_movers(np.full(len(times), np.inf), result.predicted, movers)
    assert result.guidance[-1] == scenario.auv.cruise_speed and d.min() > vessel_then[True][0]


def test_the_planner_system_hands_the_tracks_to_a_planner_that_sees_them():
    from pgoa_drake.planners.direct import DirectPlanner, DirectPlannerConfig
    from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig
    from pgoa_drake.systems.planner_system import PlannerSystem

    scenario, pose, perception, tracks = _vessel_scene()
    system = PlannerSystem(PgoaPlanner(PgoaPlannerConfig(), scenario), 2.0, tracks=True)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, pose)
    system.GetInputPort("perception").FixValue(ctx, perception)
    system.GetInputPort("target").FixValue(ctx, np.array([900.0, 500.0]))
    system.GetInputPort("nearest_return").FixValue(ctx, np.array([perception.nearest_distance]))
    system.GetInputPort("tracks").FixValue(ctx, tracks)
    system.CalcForcedUnrestrictedUpdate(ctx, ctx.get_mutable_state())
    memory = system.plan_state(ctx).memory
    assert not (np.hypot(*(memory.obstacles.points - [566.0, 470.0]).T) < 20.0).any()
    # The blind direct planner gets no tracks port.
    assert not PlannerSystem(DirectPlanner(DirectPlannerConfig(), scenario), 2.0, tracks=True).HasInputPort("tracks")


def test_a_vessel_the_auv_overtakes_is_passed_at_cruise_speed():
    # A 30 m hull 60 m dead ahead on the AUV's course at 1.8 m/s, the AUV at 2 m/s: at the
    # avoidance speed it would follow the vessel, never pass it (vessel_overtaking seed 7).
    from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig

    target = np.array([1200.0, 500.0])
    scenario, pose, perception, tracks = _vessel_scene((575.0, 500.0), 0.0, 1.8, target)
    speeds = {}
    for on in (True, False):
        planner = PgoaPlanner(PgoaPlannerConfig(overtake_at_cruise=on), scenario)
        result = planner.plan(0.0, pose, perception, target, planner.initial_memory(), tracks=tracks)
        assert result.mode != Mode.CRUISE
        speeds[on] = result.guidance[-1]
    assert speeds == {True: scenario.auv.cruise_speed, False: scenario.auv.avoidance_speed}
    # A vessel crossing ahead is not overtaken: the avoidance speed.
    track = tracks.tracks[0]
    crossing = tk.TrackerState((dc.replace(track, x=frozen(np.array([575.0, 500.0, 0.0, 1.8]))),), 4, 0.0)
    planner = PgoaPlanner(PgoaPlannerConfig(), scenario)
    result = planner.plan(0.0, pose, perception, target, planner.initial_memory(), tracks=crossing)
    assert result.guidance[-1] == scenario.auv.avoidance_speed


def test_a_young_track_dead_ahead_is_met_as_head_on_with_colreg():
    # Rule 14(c): a 30 m hull 75 m dead ahead, its track a ping old (TENTATIVE, no course):
    # with colreg the planner gives way to starboard at once, at the avoidance speed (it may
    # be crossing); once MOVING head-on with its course known, at cruise speed. A track that
    # could not be a vessel (too big), an old static one, one beside the way, or
    # colreg_in_doubt off gives no way.
    from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig

    target = np.array([1200.0, 500.0])
    scenario, pose, perception, tracks = _vessel_scene((590.0, 500.0), 180.0, 2.0, target)
    head_on = tracks.tracks[0]
    young = dc.replace(head_on, x=frozen(np.array([575.0, 500.0, 0.0, 0.0])), hits=1, votes=0,
                       cls=TrackClass.TENTATIVE)

    def plan(track, **config):
        planner = PgoaPlanner(PgoaPlannerConfig(colreg=True, **config), scenario)
        return planner.plan(0.0, pose, perception, target, planner.initial_memory(),
                            tracks=tk.TrackerState((track,), 4, 0.0))

    result = plan(young)
    assert result.mode == Mode.GIVE_WAY and result.guidance[-1] == scenario.auv.avoidance_speed
    assert result.predicted[-1, 1] < pose[1]                              # turned to starboard (-y)
    result = plan(head_on)
    assert result.mode == Mode.GIVE_WAY and result.guidance[-1] == scenario.auv.cruise_speed
    assert result.predicted[-1, 1] < pose[1]
    # Without head_on_at_cruise the solve's speed is the avoidance speed; the solve fails here,
    # and the emergency turn beside a vessel may keep the cruise speed unless told not to.
    assert plan(head_on, head_on_at_cruise=False, emergency_cruise_with_vessels=False).guidance[-1] == \
        scenario.auv.avoidance_speed
    for track, config in ((dc.replace(young, extent=80.0), {}), (young, {"colreg_in_doubt": False}),
                          (dc.replace(young, hits=80, cls=TrackClass.STATIC), {}),
                          (dc.replace(young, x=frozen(np.array([575.0, 620.0, 0.0, 0.0]))), {})):
        assert plan(track, **config).mode != Mode.GIVE_WAY


def test_a_vessel_crossing_from_starboard_is_given_way_until_the_auv_is_across_its_wake():
    # The crossing scene: a hull 30 m to starboard crossing to port is given way (astern of
    # it). Seconds later it has drawn ahead to port, where, judged anew, it crosses from port
    # and gets no side; held, it is still given way, astern of it. Once the AUV is across
    # its wake (on its starboard side) the situation ends.
    from pgoa_drake.planners.pgoa.colreg import Encounter
    from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig

    target = np.array([900.0, 500.0])

    def plan(centre, memory=None, **config):
        scenario, pose, perception, tracks = _vessel_scene(centre, target=target)
        planner = PgoaPlanner(PgoaPlannerConfig(colreg=True, **config), scenario)
        return planner.plan(0.0, pose, perception, target, memory or planner.initial_memory(), tracks=tracks)

    first = plan((570.0, 470.0))
    assert first.mode == Mode.GIVE_WAY and first.memory.situations == ((3, Encounter.CROSSING_STARBOARD),)
    ahead_to_port = (570.0, 530.0)
    held = plan(ahead_to_port, first.memory)
    assert held.mode == Mode.GIVE_WAY and held.memory.situations == first.memory.situations
    assert plan(ahead_to_port).mode != Mode.GIVE_WAY                            # judged anew: no side
    unheld = plan((570.0, 470.0), colreg_hold_situation=False)
    assert unheld.memory.situations == () and plan(ahead_to_port, unheld.memory, colreg_hold_situation=False).mode \
        != Mode.GIVE_WAY
    across = plan((470.0, 530.0), first.memory)                                # the AUV east of its track
    assert across.memory.situations == () and across.mode != Mode.GIVE_WAY


def test_dwa_keeps_its_arcs_from_a_tracked_vessel_where_it_will_be():
    # The crossing scene: DWA with the track keeps the vessel's returns out of its memory and
    # judges each arc against the vessel where it will be when the arc gets there.
    from pgoa_drake.planners.dwa import DwaPlanner, DwaPlannerConfig
    from pgoa_drake.systems.planner_system import PlannerSystem

    scenario, pose, perception, tracks = _vessel_scene()
    target = np.array([900.0, 500.0])
    movers = tk.moving(tracks)
    ahead = {}
    for use_tracks in (True, False):
        planner = DwaPlanner(DwaPlannerConfig(use_tracks=use_tracks), scenario)
        result = planner.plan(0.0, pose, perception, target, planner.initial_memory(), tracks=tracks)
        remembered = result.memory.obstacles.points
        wake = (np.hypot(*(remembered - [566.0, 470.0]).T) < 20.0).any() if len(remembered) else False
        assert wake != use_tracks
        # The chosen arc's points, at the avoidance speed's times, from the predicted vessel.
        s = np.linalg.norm(np.diff(np.vstack([pose[:2], result.predicted]), axis=0), axis=1).cumsum()
        times = s / scenario.auv.avoidance_speed
        gaps, _ = tk.mover_gaps(result.predicted, tk.predicted_movers(movers, tracks.t, times, 0.0))
        ahead[use_tracks] = gaps.min()
    assert ahead[True] > ahead[False]
    assert ahead[True] >= DwaPlannerConfig().admissible_clearance - 1.0
    assert PlannerSystem(DwaPlanner(DwaPlannerConfig(), scenario), 0.5, tracks=True).HasInputPort("tracks")
