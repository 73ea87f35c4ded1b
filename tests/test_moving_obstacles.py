"""Moving obstacles in the world (issue 14, part 1): their motions, the sonar and the clearance
at the right time, the episode's collision check, logs, metrics and figure."""

import dataclasses as dc
import math

import numpy as np
import pytest
import shapely

from pgoa_drake.config import SonarConfig
from pgoa_drake.experiments import metrics
from pgoa_drake.experiments.scenario import (
    Scenario,
    StartConfig,
    Waypoint,
    dump_scenario,
    parse_scenario,
)
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.sensing import sonar
from pgoa_drake.systems.forward_looking_sonar import ForwardLookingSonar
from pgoa_drake.world.moving import (
    ConstantTurn,
    ConstantVelocity,
    MovingBody,
    MovingObstacle,
    WaypointPath,
    poses,
    to_body,
    to_world,
)
from pgoa_drake.world.obstacles import World

BOX = [[-10.0, -5.0], [10.0, -5.0], [10.0, 5.0], [-10.0, 5.0]]


# -- motions, by hand --------------------------------------------------------------------------
def test_constant_velocity_moves_along_its_heading():
    p = poses(ConstantVelocity([100.0, 200.0], heading_deg=90.0, speed=2.0), [0.0, 10.0])
    assert np.allclose(p, [[100.0, 200.0, math.pi / 2], [100.0, 220.0, math.pi / 2]])


def test_constant_turn_quarter_circle():
    # 1 deg/s for 90 s at 2 m/s from heading 0: a quarter circle of radius 2 / (pi / 180).
    r = 2.0 / math.radians(1.0)
    p = poses(ConstantTurn([0.0, 0.0], heading_deg=0.0, speed=2.0, turn_rate_deg_s=1.0), [90.0])[0]
    assert np.allclose(p, [r, r, math.pi / 2])
    # Turning to starboard (negative rate) the centre is on the right.
    q = poses(ConstantTurn([0.0, 0.0], 0.0, 2.0, -1.0), [90.0])[0]
    assert np.allclose(q, [r, -r, -math.pi / 2])
    # A zero rate is a straight line.
    assert np.allclose(poses(ConstantTurn([0.0, 0.0], 0.0, 2.0, 0.0), [5.0])[0], [10.0, 0.0, 0.0])


def test_waypoint_path_once_stops_and_loop_goes_round():
    square = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]]
    once = WaypointPath(square, speed=10.0, loop=False)
    p = poses(once, [5.0, 15.0, 100.0])
    assert np.allclose(p[0], [50.0, 0.0, 0.0])                 # along the first leg
    assert np.allclose(p[1], [100.0, 50.0, math.pi / 2])       # along the second
    assert np.allclose(p[2, :2], [100.0, 100.0])               # stopped at the end
    loop = WaypointPath(square, speed=10.0, loop=True)
    # The closing leg (100, 100) -> (0, 0) is 141.4 m; the loop is 341.4 m.
    length = 200.0 + 100.0 * math.sqrt(2.0)
    q = poses(loop, [25.0, 5.0 + length / 10.0])
    assert np.allclose(q[0, :2], [100.0 - 50.0 / math.sqrt(2.0), 100.0 - 50.0 / math.sqrt(2.0)])
    assert np.isclose(q[0, 2], math.atan2(-1.0, -1.0))
    assert np.allclose(q[1], [50.0, 0.0, 0.0])                 # round again


def test_body_frame_round_trip():
    pose = np.array([30.0, -20.0, 0.7])
    pts = np.array([[1.0, 2.0], [-5.0, 8.0]])
    assert np.allclose(to_body(to_world(pts, pose), pose), pts)


# -- the world at a time -------------------------------------------------------------------------
def _crossing_world():
    """A 20 m x 10 m box that starts at (100, -100) and moves +y at 5 m/s: at (100, 0) at t = 20 s."""
    body = MovingBody(BOX, ConstantVelocity([100.0, -100.0], heading_deg=90.0, speed=5.0))
    return World([], moving=(body,)), body


def test_rays_see_a_moving_obstacle_where_it_is_at_the_ping():
    world, _ = _crossing_world()
    angles = np.array([0.0])
    # At t = 20 s the box's near side (it is heading +y, so its width of 10 m lies along x) is at x = 95.
    assert np.allclose(world.cast_rays(np.zeros(2), angles, 200.0, t=20.0), [95.0])
    assert np.isinf(world.cast_rays(np.zeros(2), angles, 200.0, t=0.0)).all()       # not there yet
    assert np.isinf(world.cast_rays(np.zeros(2), angles, 90.0, t=20.0)).all()        # out of range


def test_clearance_is_shapely_distance_to_the_polygon_at_each_time():
    world, body = _crossing_world()
    rng = np.random.default_rng(3)
    pts, times = rng.uniform(-50.0, 250.0, (40, 2)), rng.uniform(0.0, 60.0, 40)
    expected = [body.polygon_at(t).distance(shapely.Point(p)) for p, t in zip(pts, times)]
    assert np.allclose(world.clearance(pts, times), expected, atol=1e-9)
    assert world.clearance_at(100.0, 0.0, 20.0) == 0.0                                # inside it then
    with pytest.raises(ValueError, match="needs the time"):
        world.clearance(pts)


def test_static_and_moving_clearance_take_the_nearer():
    static = shapely.Polygon([[0.0, 50.0], [10.0, 50.0], [10.0, 60.0], [0.0, 60.0]])
    body = MovingBody(BOX, ConstantVelocity([0.0, -40.0], 0.0, 0.0))       # a still box centred at (0, -40)
    world = World([static], moving=(body,))
    assert np.allclose(world.clearance([[0.0, 0.0], [0.0, 40.0]], 0.0), [35.0, 10.0])
    assert world.moving_top_speed == 0.0


def test_sonar_system_pings_the_obstacle_at_the_context_time():
    body = MovingBody(BOX, ConstantVelocity([60.0, -100.0], heading_deg=90.0, speed=5.0))
    world = World([], moving=(body,))       # its near side at x = 55 at t = 20 s, inside the 80 m range
    config = SonarConfig(noise_std_per_m=0.0)
    system = ForwardLookingSonar(world, config, seed=1)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 2.0])
    middle = config.n_beams // 2
    seen = {}
    for t in (0.0, 20.0):
        ctx.SetTime(t)
        update = system.EvalUniquePeriodicDiscreteUpdate(ctx)
        seen[t] = update.get_vector(0).CopyToVector()
    assert not seen[0.0].any()
    offsets = sonar.beam_offsets(config)
    expected = 55.0 / np.cos(offsets[middle])
    assert seen[20.0][middle] == pytest.approx(expected, abs=1e-6)


# -- scenarios ---------------------------------------------------------------------------------
VESSEL = """\
name: head_on
duration: 400
start: {position: [1000.0, 300.0], psi_deg: 90.0}
mission: [{position: [1000.0, 1700.0]}]
planner: !DirectPlannerConfig {}
moving_obstacles:
  - shape: [[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]]
    motion: !ConstantVelocity {position: [1000.0, 1500.0], heading_deg: -90.0, speed: 2.0}
  - motion: !WaypointPath {points: [[300.0, 1000.0], [500.0, 1000.0]], speed: 1.0, loop: true}
  - motion: !ConstantTurn {position: [1600.0, 600.0], speed: 1.5, turn_rate_deg_s: -2.0}
"""


def test_moving_obstacles_round_trip_through_yaml():
    scenario = parse_scenario(VESSEL)
    assert [type(m.motion) for m in scenario.moving_obstacles] == [ConstantVelocity, WaypointPath, ConstantTurn]
    again = parse_scenario(dump_scenario(scenario))
    assert again.moving_obstacles == scenario.moving_obstacles


def test_head_on_vessel_hits_the_blind_direct_planner():
    episode = run_episode(parse_scenario(VESSEL))
    m = episode.metrics
    assert episode.outcome == "collision" and m["collision_with"] == "moving"
    # Closing at 2 + 3.5 m/s over the 1200 m less the hull's 15 m and the AUV's disc.
    assert m["time_s"] == pytest.approx((1200.0 - 15.0 - 0.5 * episode.scenario.auv.length) / 5.5, abs=0.3)
    # The logs hold every obstacle's true poses at the log's times.
    poses_log = episode.log["moving_obstacles"].reshape(len(episode.log["t"]), 3, 3)
    assert np.allclose(poses_log[:, 0, 1], 1500.0 - 2.0 * episode.log["t"])
    # One encounter per moving obstacle; the vessel's CPA is the contact.
    assert [e.obstacle for e in episode.encounters] == [0, 1, 2]
    hit = episode.encounters[0]
    assert hit.cpa_m <= 0.5 * episode.scenario.auv.length + 0.05 and hit.t_cpa_s == pytest.approx(m["time_s"])
    assert m["moving_cpa_m"] == hit.cpa_m and m["cpa_below_ds"] == 1
    assert m["min_clearance_m"] == pytest.approx(hit.cpa_m)


def test_a_vessel_that_passes_is_not_a_collision():
    # The same vessel 200 m to the side: passes at 200 m less its half-beam.
    scenario = parse_scenario(VESSEL.replace("position: [1000.0, 1500.0]", "position: [1200.0, 1500.0]"))
    episode = run_episode(dc.replace(scenario, duration=300.0))
    assert episode.outcome == "timeout" and "collision_with" not in episode.metrics
    assert episode.encounters[0].cpa_m == pytest.approx(196.0, abs=0.5)


def test_static_world_episode_has_no_moving_logs():
    scenario = Scenario(duration=5.0, start=StartConfig(position=[180.0, 180.0]),
                        mission=[Waypoint([1800.0, 1800.0])], planner=DirectPlannerConfig())
    episode = run_episode(scenario)
    assert "moving_obstacles" not in episode.log and episode.encounters == []
    assert "moving_cpa_m" not in episode.metrics


def test_plot_draws_the_vessels(tmp_path):
    from pgoa_drake.visualisation.plotting import plot_episode

    episode = run_episode(parse_scenario(VESSEL))
    ax = plot_episode(episode, tmp_path / "f.png")
    labels = ax.get_legend_handles_labels()[1]
    assert any(lab.startswith("moving obstacle") for lab in labels) and "closest approach" in labels
    assert (tmp_path / "f.png").stat().st_size > 10_000


def test_encounter_metrics_by_hand():
    t = np.array([0.0, 1.0, 2.0])
    d = np.array([[30.0, 5.0], [20.0, 9.0], [26.0, 1.0]])
    found = metrics.encounters(t, d)
    assert found == [metrics.Encounter(0, 20.0, 1.0), metrics.Encounter(1, 1.0, 2.0)]
    assert metrics.moving_summary(found, 25.0) == {"moving_encounters": 2, "moving_cpa_m": 1.0, "cpa_below_ds": 2,
                                                   "colreg_encounters": 0, "colreg_kept": 0}
    assert metrics.collision_with(1.0, found) == "moving"
    assert metrics.collision_with(0.5, found) == "static"


def _pass(vessel_start, vessel_heading_deg, auv_offset_y):
    """The AUV along +x at 3.5 m/s from (0, auv_offset_y), a vessel at 2 m/s from
    `vessel_start` on `vessel_heading_deg`, for 60 s: the encounter as the metric reads it."""
    t = np.arange(0.0, 60.0, 0.5)
    auv = np.column_stack([3.5 * t, np.full_like(t, auv_offset_y), np.zeros_like(t), np.full_like(t, 3.5)])
    h = math.radians(vessel_heading_deg)
    vessel = np.column_stack([vessel_start[0] + 2.0 * math.cos(h) * t, vessel_start[1] + 2.0 * math.sin(h) * t,
                              np.full_like(t, h)])
    d = np.hypot(*(auv[:, :2] - vessel[:, :2]).T)[:, None]
    return metrics.encounters(t, d, auv, vessel, sight=80.0)[0]


def test_encounter_situation_and_rule_side_by_hand():
    # Met head-on (from 150 m ahead on the reciprocal), it passes to port of the AUV when the
    # AUV is offset to starboard (y < 0): port to port, Rule 14's side. Offset to port: not.
    e = _pass((150.0, 0.0), 180.0, -30.0)
    assert (e.situation, e.rule_side) == ("head_on", True)
    assert _pass((150.0, 0.0), 180.0, 30.0).rule_side is False
    # Crossing from starboard, heading north: from (105, -30) it crosses the AUV's line at
    # 15 s, and the AUV gets to x = 105 m at 30 s, so the AUV passes astern (its CPA at 26 s
    # with the vessel 23 m north of it). From (100, -100) it crosses at 50 s, after the AUV.
    astern = _pass((105.0, -30.0), 90.0, 0.0)
    assert (astern.situation, astern.rule_side) == ("crossing_starboard", True)
    ahead = _pass((100.0, -100.0), 90.0, 0.0)
    assert (ahead.situation, ahead.rule_side) == ("crossing_starboard", False)
    # Rule 15 asks the AUV not to cross ahead, not for a CPA abaft the beam: turned away to
    # starboard, it meets the vessel 7 m forward of its midship (CPA 49.7 m at 28 s), lets
    # it pass ahead, and crosses its wake 139 m astern at 64.5 s. That is astern.
    t = np.arange(0.0, 120.0, 0.5)
    way = np.array([[0.0, 0.0], [60.0, 0.0], [45.0, -60.0], [45.0, -110.0], [200.0, -110.0]])
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(way, axis=0).T))])
    s = np.minimum(3.5 * t, along[-1])
    xy = np.column_stack([np.interp(s, along, way[:, 0]), np.interp(s, along, way[:, 1])])
    step = np.diff(xy, axis=0, append=xy[-1:] + [1.0, 0.0])
    heading = np.arctan2(step[:, 1], step[:, 0])
    auv = np.column_stack([xy, heading, np.full_like(t, 3.5)])
    vessel = np.column_stack([np.full_like(t, 100.0), -100.0 + 2.0 * t, np.full_like(t, math.pi / 2)])
    d = np.hypot(*(auv[:, :2] - vessel[:, :2]).T)
    k = int(np.argmin(d))
    assert (t[k], round(float(d[k]), 1), round(float(auv[k, 1] - vessel[k, 1]), 1)) == (28.0, 49.7, 7.1)
    turned_away = metrics.encounters(t, d[:, None], auv, vessel, sight=80.0)[0]
    assert (turned_away.situation, turned_away.rule_side) == ("crossing_starboard", True)
    # Across the line of a vessel heading north at x = 100: 50 m behind it is astern, 50 m
    # ahead of it is across its bow; not across the line at all, it never crossed ahead.
    north = math.pi / 2
    crossing = np.array([[90.0, 0.0], [110.0, 0.0]])
    assert metrics.crossed_astern(crossing, np.array([[100.0, 50.0, north]] * 2))
    assert not metrics.crossed_astern(crossing, np.array([[100.0, -50.0, north]] * 2))
    assert metrics.crossed_astern(np.array([[90.0, 0.0], [95.0, 0.0]]), np.array([[100.0, -50.0, north]] * 2))
    # From port: no rule side; never within sight: no situation.
    assert _pass((100.0, 100.0), -90.0, 0.0).rule_side is None
    far = _pass((100.0, 500.0), 0.0, 0.0)
    assert (far.situation, far.rule_side) == ("none", None)


def test_moving_obstacle_defaults_are_valid():
    spec = MovingObstacle()
    assert shapely.Polygon(spec.shape).is_valid and isinstance(spec.motion, ConstantVelocity)


def test_the_gym_reward_sees_the_vessel_where_it_is(tmp_path):
    pytest.importorskip("gymnasium")
    from pgoa_drake.gym.env import AuvAvoidEnv

    path = tmp_path / "v.yaml"
    path.write_text(VESSEL)
    env = AuvAvoidEnv(scenario=str(path))
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    world, t = env.unwrapped.built.world, info["t"]
    state = env.unwrapped.built.systems["auv"].GetOutputPort("state").Eval(
        env.unwrapped.built.systems["auv"].GetMyContextFromRoot(env.unwrapped.simulator.get_context()))
    assert info["clearance"] == pytest.approx(world.clearance_at(state[0], state[1], t))
    assert info["clearance"] != pytest.approx(world.clearance_at(state[0], state[1], 0.0))


# -- end to end: a vessel crossing the route at 2 m/s (issue 14's test) -------------------------
CROSSING = """
name: crossing
duration: 700
start: {position: [300.0, 1000.0], psi_deg: 0.0}
mission: [{position: [1700.0, 1000.0]}]
tracking: {}
moving_obstacles:
  - shape: [[-15, -4], [12, -4], [15, 0], [12, 4], [-15, 4]]
    motion: !ConstantVelocity {position: [1000.0, Y0], heading_deg: HEADING, speed: 2.0}
"""


def _crossing(side: str, planner: str = ""):
    """A 30 m vessel at 2 m/s crossing the route 700 m ahead, from starboard (heading north
    from 400 m south of the route) or from port: where an AUV flying straight at 3.5 m/s is
    at t = 200 s, so is the vessel."""
    y0, heading = {"starboard": ("600.0", "90.0"), "port": ("1400.0", "-90.0")}[side]
    text = CROSSING.replace("Y0", y0).replace("HEADING", heading)
    return parse_scenario(text + (f"planner: !{planner} {{}}\n" if planner else ""))


def test_a_vessel_crossing_at_2_m_s_hits_the_blind_direct_planner():
    episode = run_episode(_crossing("starboard", "DirectPlannerConfig"))
    assert episode.outcome == "collision" and episode.metrics["collision_with"] == "moving"


@pytest.mark.parametrize("side", ["starboard", "port"])
def test_pgoa_passes_a_vessel_crossing_at_2_m_s_keeping_d_s(side):
    # Tracked (its returns kept out of the memory), predicted over the horizon, and kept
    # while it is beside the AUV, out of the fan; the code of eba8339 passed at 2.5 m.
    episode = run_episode(_crossing(side))
    assert episode.outcome == "reached"
    assert episode.encounters[0].cpa_m >= episode.scenario.auv.safety_distance


# -- end to end: a vessel met head-on at 2 m/s, COLREG on (issue 14's test) --------------------
HEAD_ON = CROSSING.replace("Y0", "1000.0").replace("HEADING", "180.0").replace("position: [1000.0", "position: [1500.0")


def test_pgoa_with_colreg_passes_a_head_on_vessel_to_starboard_keeping_d_s():
    # First seen 76 m ahead (its bow), closing at 5.5 m/s: the side is chosen from that first
    # ping (Rule 14(c), colreg_in_doubt), before the tracker knows the course, and once the
    # course is known the turn is flown at cruise speed (head_on_at_cruise: the radius is
    # R_turn at any speed). The code of e13609a passed to port at 21.7 m (docs/results.md,
    # Moving vessels).
    episode = run_episode(parse_scenario(HEAD_ON + "planner: !PgoaPlannerConfig {colreg: true}\n"))
    assert episode.outcome == "reached"
    [meeting] = episode.encounters
    assert meeting.situation == "head_on" and meeting.rule_side
    assert meeting.cpa_m >= episode.scenario.auv.safety_distance
