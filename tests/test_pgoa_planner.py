"""The PGOA planner: decisions, fallbacks, the LeafSystem, and the paper scenarios."""

import dataclasses as dc
import math

import numpy as np
import pytest
from shapely.geometry import box

from pgoa_drake.sensing import sonar
from pgoa_drake.guidance.vector import GuidanceMode
from pgoa_drake.tracking.obstacle_memory import ObstacleMemory, TrackMemory
from pgoa_drake.perception import perceive
from pgoa_drake.planners import make_planner
from pgoa_drake.planners.base import EnvironmentType
from pgoa_drake.planners.pgoa import planner as pgoa_planner
from pgoa_drake.planners.pgoa import rules
from pgoa_drake.planners.pgoa.memory import Progress, TrapState
from pgoa_drake.planners.pgoa.modes import Mode
from pgoa_drake.planners.pgoa.planner import Fallback, PgoaPlannerConfig
from pgoa_drake.experiments.scenario import Scenario, WorldConfig, load_scenario
from pgoa_drake.experiments.families import head_on
from pgoa_drake.experiments.signals import MissionStatus, PlannerDiagnostics
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.systems.planner_system import PlannerSystem
from pgoa_drake.world.obstacles import World

SCENARIO = Scenario(sonar=dc.replace(Scenario().sonar, noise_std_per_m=0.0),
                    world=WorldConfig([-1000.0, -1000.0, 1000.0, 1000.0]))
"""Noise-free sonar; the AUV at the origin, in the middle of the world."""
PAPER = PgoaPlannerConfig(trap_strategy="paper")
"""The paper's rules and trap handling alone (Sec 4.5), for the tests of those."""
STATE = np.array([0.0, 0.0, 0.0, 2.0])
TARGET = np.array([500.0, 0.0])


def perception_of(*polygons, state=STATE):
    cfg = SCENARIO.sonar
    ranges = sonar.scan(World(list(polygons)), state[:3], cfg, sonar.beam_offsets(cfg))
    return ranges, perceive(ranges, state[:3], cfg, SCENARIO.perception)


def plan_once(planner, *polygons, memory=None, t=0.0):
    ranges, p = perception_of(*polygons)
    return planner.plan(t, STATE, p, TARGET, memory or planner.initial_memory())


def test_clear_way_heads_for_the_target_at_cruise_without_a_solve():
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    res = plan_once(planner)
    assert res.env_type == EnvironmentType.NONE and res.status == -1
    assert res.guidance[0] == GuidanceMode.POINT and res.guidance[1:3] == pytest.approx(TARGET)
    assert res.guidance[7] == SCENARIO.auv.cruise_speed


@pytest.mark.parametrize("obstacle, turn", [(box(50, 5, 60, 25), -1), (box(50, -25, 60, -5), +1)],
                         ids=["left_obstacle_turns_right", "right_obstacle_turns_left"])
def test_simple_obstacle_is_avoided_on_the_rule_side(obstacle, turn):
    planner = make_planner(PAPER, SCENARIO)
    res = plan_once(planner, obstacle)
    assert res.env_type == EnvironmentType.SIMPLE and res.status in (0, 1) and res.fallback == 0
    assert res.memory.holds.side == turn and res.memory.mode == Mode.AVOID
    assert res.guidance[7] == SCENARIO.auv.avoidance_speed               # Sec 5: 2 m/s avoiding
    pred = res.predicted
    assert turn * pred[-1, 1] > 0                                          # the path bends that way
    # Every predicted point keeps D_s from the obstacle (constraint b).
    clearance = World([obstacle]).clearance(pred)
    assert clearance.min() >= SCENARIO.auv.safety_distance - 0.5


def test_dense_field_goes_through_the_chosen_gap():
    # Two boxes across the way with a 60 m gap between them, both within l_s = 60 m.
    planner = make_planner(PAPER, SCENARIO)
    polys = (box(45, 30, 55, 52), box(45, -52, 55, -30))
    ranges, p = perception_of(*polys)
    assert p.n_obstacles == 2
    cands = rules.gap_candidates(list(p.obstacles), STATE[:3], offset=PgoaPlannerConfig().edge_offset)
    best = rules.choose_gap(cands, 0.0, SCENARIO.auv.length, 0.5, SCENARIO.sonar.fov / 2)
    assert math.isfinite(best.width) and abs(best.point[1]) < 1.0     # the middle gap, dead ahead
    res = planner.plan(0.0, STATE, p, TARGET, planner.initial_memory())
    assert res.env_type == EnvironmentType.DENSE and res.mode == Mode.GAP
    # The predicted path threads the gap: it crosses x = 50 between the boxes, keeping D_s.
    pred = res.predicted
    k = int(np.argmax(pred[:, 0] > 50.0))
    assert abs(pred[k, 1]) < 30.0 - SCENARIO.auv.safety_distance + 1.0
    assert World(list(polys)).clearance(pred).min() >= SCENARIO.auv.safety_distance - 0.5


def test_a_gap_too_narrow_to_keep_the_safety_distance_is_not_taken():
    """Eq 51 would take a 36 m gap (over 4 l_o), but through it D_s cannot be kept on both
    sides (Sec 4.4(2)): of Eq 48's candidates only those past the outer edges are left."""
    planner = make_planner(PAPER, SCENARIO)
    ranges, p = perception_of(box(45, 18, 55, 40), box(45, -40, 55, -18))
    res = planner.plan(0.0, STATE, p, TARGET, planner.initial_memory())
    assert res.mode == Mode.GAP and abs(res.memory.holds.goal[1]) > 40.0


@pytest.mark.parametrize("previous, expected", [(True, Fallback.PREVIOUS_PLAN), (False, Fallback.RULE_POINT)])
def test_forced_solver_failure_falls_back_and_is_counted(monkeypatch, previous, expected):
    planner = make_planner(PgoaPlannerConfig(reuse_plan_s=0.0), SCENARIO)   # solve every replan
    memory = planner.initial_memory()
    if previous:
        first = plan_once(planner, box(50, 5, 60, 25))
        memory = first.memory
    def broken(*args, **kwargs):
        raise RuntimeError("solver crashed")
    monkeypatch.setattr(pgoa_planner.program, "solve", broken)
    res = plan_once(planner, box(50, 5, 60, 25), memory=memory, t=1.0)
    assert res.status == 2 and res.fallback == expected
    assert np.all(np.isfinite(res.guidance))
    if expected == Fallback.PREVIOUS_PLAN:
        assert res.guidance == pytest.approx(first.guidance)


def test_emergency_turn_when_nothing_else_is_left(monkeypatch):
    # No previous plan and no usable rule point: Rule 2's emergency turn, the constant turn
    # that keeps the most clearance; with the obstacle ahead-left that is a hard right.
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    monkeypatch.setattr(pgoa_planner.program, "solve", lambda *a, **k: (_ for _ in ()).throw(ValueError("nan")))
    decision = pgoa_planner.Decision(EnvironmentType.SIMPLE, np.array([np.nan, np.nan]), -1)
    near = np.array([[40.0, 8.0], [40.0, 12.0], [40.0, 16.0]])
    res = planner._solve(0.0, STATE[:3], 2.0, near, decision, planner.initial_memory(), 1)
    assert res.fallback == Fallback.EMERGENCY_TURN and res.status == 2
    assert res.guidance[0] == GuidanceMode.ARC and res.guidance[6] == -1
    assert res.guidance[5] == pytest.approx(SCENARIO.auv.min_turn_radius)   # the tightest turn
    assert np.all(np.isfinite(res.guidance))


@pytest.mark.parametrize("with_cruise", [False, True])
def test_the_emergency_turn_with_a_vessel_catching_up_may_keep_the_cruise_speed(monkeypatch, with_cruise):
    """A 15 m vessel disc 30 m behind and 25 m to starboard, coming up at (2.5, 0.8) m/s, and
    a failed solve: at the avoidance speed (2 m/s) every turn lets it close to 18 m; tried
    at the cruise speed too, the turn flown at 3.5 m/s keeps 26 m."""
    planner = make_planner(PgoaPlannerConfig(emergency_cruise_with_vessels=with_cruise), SCENARIO)
    monkeypatch.setattr(pgoa_planner.program, "solve", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("x")))
    times = 3.0 * np.arange(1, 11)
    centres = np.array([-30.0, -25.0]) + times[:, None] * np.array([2.5, 0.8])
    movers = np.concatenate([centres, np.full((10, 1), 15.0)], axis=1)[None]
    decision = pgoa_planner.Decision(EnvironmentType.SIMPLE, np.array([np.nan, np.nan]), 0)
    res = planner._solve(0.0, STATE[:3], 2.0, np.zeros((0, 2)), decision, planner.initial_memory(), 1,
                         movers=movers)
    gap = np.hypot(*(res.predicted - centres).T) - 15.0
    assert res.fallback == Fallback.EMERGENCY_TURN
    if with_cruise:
        assert res.guidance[7] == SCENARIO.auv.cruise_speed and gap.min() > 25.0
    else:
        assert res.guidance[7] == SCENARIO.auv.avoidance_speed and gap.min() < 20.0


def test_a_still_clear_plan_is_reused_between_solves():
    planner = make_planner(PgoaPlannerConfig(reuse_plan_s=2.0), SCENARIO)
    first = plan_once(planner, box(50, 5, 60, 25))
    assert first.status in (0, 1)
    again = plan_once(planner, box(50, 5, 60, 25), memory=first.memory, t=1.0)
    assert again.status == pgoa_planner.REUSED and again.guidance == pytest.approx(first.guidance)
    later = plan_once(planner, box(50, 5, 60, 25), memory=again.memory, t=2.0)
    assert later.status in (0, 1)                                   # solved afresh after 2 s
    never = make_planner(PgoaPlannerConfig(reuse_plan_s=0.0), SCENARIO)
    first = plan_once(never, box(50, 5, 60, 25))
    assert plan_once(never, box(50, 5, 60, 25), memory=first.memory, t=1.0).status in (0, 1)


def test_pgoa_system_through_context():
    system = PlannerSystem(make_planner(PgoaPlannerConfig(), SCENARIO), 3.5)
    ctx = system.CreateDefaultContext()
    ranges, p = perception_of(box(50, 5, 60, 25))
    system.GetInputPort("state").FixValue(ctx, STATE)
    system.GetInputPort("perception").FixValue(ctx, p)
    system.GetInputPort("target").FixValue(ctx, TARGET)
    scratch = ctx.Clone()
    system.CalcForcedUnrestrictedUpdate(ctx, scratch.get_mutable_state())
    ctx.SetAbstractState(0, scratch.get_abstract_state(0).get_value())
    g = system.GetOutputPort("guidance").Eval(ctx)
    diag = system.GetOutputPort("planner_diagnostics").Eval(ctx)
    assert g[0] in (GuidanceMode.ARC, GuidanceMode.POINT) and g[7] == SCENARIO.auv.avoidance_speed
    diag = PlannerDiagnostics(diag)
    assert diag.env_type == EnvironmentType.SIMPLE and diag.n_obstacles == 1 and diag.mode == Mode.AVOID
    assert diag.replans == 1 and diag.plan_ms > 0
    pred = system.GetOutputPort("predicted_path").Eval(ctx)
    assert np.isfinite(pred[:20]).all()


def test_bad_solver_name_is_rejected():
    with pytest.raises(ValueError, match="planner.solver"):
        make_planner(PgoaPlannerConfig(solver="cplex"), SCENARIO)


PAPER_RATIO_BOUND = {"paper_simple_convex": 1.10, "paper_dense_convex": 1.12, "paper_vortex": 1.35}
"""Path ratio each paper scenario must stay under (measured, SNOPT / IPOPT, seed 1: 1.036 /
1.036, 1.063 / 1.068, 1.220 / 1.239)."""


@pytest.mark.parametrize("solver", ["snopt", "ipopt"])
@pytest.mark.parametrize("name", ["paper_simple_convex", "paper_dense_convex", "paper_vortex"])
def test_paper_scenarios_end_to_end(name, solver):
    s = load_scenario(f"scenarios/{name}.yaml")
    s = dc.replace(s, planner=dc.replace(s.planner, solver=solver))
    ep = run_episode(s)
    assert ep.outcome == "reached"
    assert ep.metrics["min_clearance_m"] >= s.auv.safety_distance - 0.5
    assert ep.metrics["path_length_ratio"] <= PAPER_RATIO_BOUND[name]
    assert MissionStatus(ep.log["mission_status"][-1]).index == len(ep.scenario.mission)


EMPTY = perception_of()[1]


def step(planner, mem, near, target=TARGET):
    """One transition (and the mode's guidance) on hand-made remembered points `near`."""
    scene = planner.scene(0.0, STATE[:3], target, near, EMPTY)
    mode, obs, mem = planner.step_mode(scene, mem)
    _, mem = planner.guide(mode, scene, obs, mem)
    return mode, mem


def _following(planner, start_distance):
    return dc.replace(planner.initial_memory(), mode=Mode.FOLLOW_WALL, progress=Progress(tuple(TARGET)),
                      trap=TrapState(follow_side=rules.LEFT, follow_start_distance=start_distance))


@pytest.mark.parametrize("start_distance, wall_x, mode", [
    (50.0, None, Mode.CRUISE),         # whole way clear, target ahead: leave the wall
    (50.0, 100.0, Mode.FOLLOW_WALL),   # next l_s clear but not the rest, and farther than at the start
    (600.0, 100.0, Mode.DETOUR),       # next l_s clear and nearer than at the start
    (50.0, 60.0, Mode.FOLLOW_WALL),    # a wall within l_s
], ids=["clear", "blocked_beyond_l_s_farther", "blocked_beyond_l_s_nearer", "blocked_within_l_s"])
def test_wall_following_is_left_when_the_way_opens(start_distance, wall_x, mode):
    """A trap entered deep inside (start nearer the target than any point of the way out)
    is still left once the target is ahead and the whole way to it is clear."""
    planner = make_planner(PAPER, SCENARIO)
    near = np.zeros((0, 2)) if wall_x is None else np.column_stack(
        [np.full(41, wall_x), np.linspace(-100.0, 100.0, 41)])
    assert step(planner, _following(planner, start_distance), near)[0] == mode


@pytest.mark.parametrize("wall_x, env", [(60.0, EnvironmentType.SIMPLE), (120.0, EnvironmentType.NONE)],
                         ids=["wall_within_the_u_turn", "wall_beyond_it"])
def test_a_target_behind_is_turned_to_by_a_solve_when_the_u_turn_is_tight(wall_x, env):
    """The straight way back to a target behind is clear, but a U-turn (2 R_turn = 50 m
    aside) towards it would run into a wall 60 m ahead: PGOA solves for a safe turn
    instead of cruising into it; with the wall 120 m ahead it just cruises."""
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    ranges, p = perception_of(box(wall_x, -40.0, wall_x + 10.0, 40.0))
    res = planner.plan(0.0, STATE, p, np.array([-500.0, 0.0]), planner.initial_memory())
    assert res.env_type == env
    if env == EnvironmentType.SIMPLE:
        assert res.status != -1                                    # a solve, not a cruise
        clearance = World([box(wall_x, -40.0, wall_x + 10.0, 40.0)]).clearance(res.predicted)
        assert clearance.min() >= SCENARIO.auv.safety_distance - 0.5


def _walled(planner, wall_deg):
    """Remembered walls 150 m round the AUV over wall_deg, centred ahead (+x), and a track
    that came in along -x: (the wall points, the memory)."""
    angles = np.radians(np.linspace(-0.5 * wall_deg, 0.5 * wall_deg, 121))
    walls = 150.0 * np.column_stack([np.cos(angles), np.sin(angles)])
    track = TrackMemory()
    for x in np.arange(-100.0, 1.0, 5.0):
        track = track.updated([x, 0.0], 0.0)
    return walls, dc.replace(planner.initial_memory(), obstacles=ObstacleMemory().updated(walls, 0.0),
                             track=track)


@pytest.mark.parametrize("wall_deg, old_target, mode", [
    (300.0, (0.0, 0.0), Mode.BACKTRACK),   # walled round but for the way in: a trap
    (120.0, (0.0, 0.0), Mode.DETOUR),      # a wall ahead only: avoid it as usual
    (300.0, (), Mode.DETOUR),              # the mission's first target: nothing to go back to
], ids=["trap", "wall_ahead", "first_target"])
def test_a_target_reached_inside_a_trap_is_left_the_way_we_came(wall_deg, old_target, mode):
    """A wide trap can be entered without ever feeling hemmed in (no wall following). When
    the target inside it is reached, the remembered walls within trap_radius (150 m away
    here, beyond hemmed_radius) show the trap, and PGOA goes back along its track."""
    planner = make_planner(PAPER, SCENARIO)
    walls, mem = _walled(planner, wall_deg)
    new_mode, new = step(planner, dc.replace(mem, progress=Progress(old_target)), walls)
    assert new_mode == mode
    if mode == Mode.BACKTRACK:
        goal, _ = planner._breadcrumb(STATE[:2], new.track, new.trap)
        assert goal[0] <= -planner.config.follow_distance + 1e-9 and goal[1] == 0.0   # back along the track


@pytest.mark.parametrize("wall_deg, target, escape_index, mode, entry_index", [
    (300.0, TARGET, 10, Mode.BACKTRACK, 0),                   # back at the entry, still walled round
    (120.0, TARGET, 10, Mode.DETOUR, 10),                     # back at the entry, walls ahead only
    (300.0, np.array([-500.0, 0.0]), 20, Mode.BACKTRACK, 10),   # way clear, target behind, walled round
    (120.0, np.array([-500.0, 0.0]), 20, Mode.CRUISE, 10),      # way clear, no longer walled round
], ids=["entry_walled_round", "entry_open", "clear_walled_round", "clear_open"])
def test_escape_goes_back_until_out_of_the_trap(wall_deg, target, escape_index, mode, entry_index):
    """A trap noticed deep inside began where it is still walled round: going back along D
    goes on past that point (perturbed vortex seeds 49 and 55 turned to the wall there and
    went round the long way). With the way clear and no longer walled round, the escape
    ends even with the target behind; still walled round, only with the target ahead."""
    planner = make_planner(PAPER, SCENARIO)
    walls, mem = _walled(planner, wall_deg)
    mem = dc.replace(mem, mode=Mode.BACKTRACK, progress=Progress(tuple(target)),
                     trap=TrapState(entry_index=10, escape_index=escape_index))
    new_mode, new = step(planner, mem, walls, target)
    assert new_mode == mode
    if mode == Mode.BACKTRACK:
        assert new.trap.entry_index == entry_index


def _u_memory(planner):
    """A remembered U opening towards +x (base at x = -100, arms to x = 300, 200 m wide), the
    AUV inside it heading for the base, the target 300 m behind the base."""

    def wall(a, b):
        return np.asarray(a, float) + np.linspace(0.0, 1.0, 200)[:, None] * (np.asarray(b, float) - a)

    u = np.vstack([wall((-100, -100), (-100, 100)), wall((-100, 100), (300, 100)), wall((-100, -100), (300, -100))])
    mem = planner.initial_memory()
    return u, dc.replace(mem, obstacles=mem.obstacles.updated(u, 0.0), route_map=mem.route_map.updated(u))


def test_route_strategy_leaves_a_u_by_its_mouth():
    scenario = SCENARIO
    planner = make_planner(PgoaPlannerConfig(trap_strategy="route"), scenario)
    u, mem = _u_memory(planner)

    def guidance(psi):
        state = np.array([0.0, 0.0, psi, 2.0])
        near = planner._relevant_points(mem.obstacles, state[:2], 2.0)
        scene = planner.scene(0.0, state[:3], [-400.0, 0.0], near, EMPTY)
        mode, obs, new = planner.step_mode(scene, mem)
        assert obs.blocked and mode == Mode.ROUTE
        return scene, planner.guide(mode, scene, obs, new)[0].goal

    # Facing the mouth: the route's farthest point in view, towards the mouth.
    _, goal = guidance(0.0)
    assert goal[0] > 50.0 and abs(goal[1]) < 100.0 - planner.auv.safety_distance
    # Facing the base: the route is behind, out of view: the fan's edge, to turn round.
    scene, goal = guidance(math.pi)
    assert abs(abs(rules.bearing_of(goal, scene.pose)) - 0.5 * SCENARIO.sonar.fov) < 1e-9
    # The paper strategy, on the same map, passes the base round its least-turn side instead.
    paper = make_planner(PgoaPlannerConfig(trap_strategy="paper"), scenario)
    assert paper.step_mode(scene, dc.replace(paper.initial_memory(), obstacles=mem.obstacles))[0] == Mode.DETOUR


@pytest.mark.parametrize("y, side", [(50.0, rules.LEFT), (-50.0, rules.RIGHT)], ids=["near_left_arm", "near_right_arm"])
def test_route_behind_turns_to_the_side_with_room(y, side):
    """In the U of _u_memory, facing the base 50 m from one arm: the route out of the mouth
    starts to the right (a slight climb out of its cell row) in both cases, but at y = +50
    the right-hand turning circle runs into the arm. The fan-edge point is then on the left,
    where the circle keeps 50 m; at y = -50 the route's side has room and is kept."""
    planner = make_planner(PgoaPlannerConfig(trap_strategy="route"), SCENARIO)
    _, mem = _u_memory(planner)
    state = np.array([0.0, y, math.pi, 2.0])
    near = planner._relevant_points(mem.obstacles, state[:2], 2.0)
    left, right = pgoa_planner.prediction.turning_circle_clearances(state[:2], math.pi, 25.0, near)[0]
    assert (right if y > 0 else left) < 5.0 and (left if y > 0 else right) > 45.0
    scene = planner.scene(0.0, state[:3], [-400.0, 0.0], near, EMPTY)
    mode, obs, new = planner.step_mode(scene, mem)
    goal = planner.guide(mode, scene, obs, new)[0].goal
    assert mode == Mode.ROUTE
    assert rules.bearing_of(goal, scene.pose) == pytest.approx(side * 0.5 * SCENARIO.sonar.fov)


def _astern_route_point(wall_y: float, target_y: float, astern):
    """Heading east 55 m from the world's edge (x = 1000, its geofence points 20 m beyond),
    a wall along y = `wall_y` from x = 800 to the edge, the route back west to (500,
    `target_y`), out of the fan: the turning circles' rooms (left, right) and the bearing
    of the route point."""
    wall = np.column_stack([np.linspace(800.0, 1000.0, 201), np.full(201, wall_y)])
    planner = make_planner(PgoaPlannerConfig(route_astern_deg=astern), SCENARIO)
    mem = planner.initial_memory()
    mem = dc.replace(mem, obstacles=mem.obstacles.updated(wall, 0.0), route_map=mem.route_map.updated(wall))
    state = np.array([945.0, 5.0, 0.0, 2.0])
    near = np.concatenate([planner._relevant_points(mem.obstacles, state[:2], 2.0), planner.ctx.fence(state[:2])])
    rooms = pgoa_planner.prediction.turning_circle_clearances(state[:2], 0.0, 25.0, near)[0]
    scene = planner.scene(0.0, state[:3], [500.0, target_y], near, EMPTY)
    goal, _ = planner._route_point(scene, mem.route_map, scene.nearest)
    return rooms, rules.bearing_of(goal, scene.pose)


@pytest.mark.parametrize("target_y", [25.0, 5.0, -15.0])
def test_a_route_astern_turns_to_the_side_clear_of_the_safety_band(target_y):
    """A wall 85 m to the right. Both turning circles keep D_s: the right one 35 m from the
    wall, inside D_s + safety_margin = 40 m, the left one 50 m from the geofence. The route's
    first grid step falls to the right, whichever side of dead astern the target is; with
    `route_astern_deg` the turn is to the left, the side clear of the band, and without it
    (None) to the right, towards the wall."""
    sides = {}
    for astern in (30.0, None):
        (left, right), bearing = _astern_route_point(-80.0, target_y, astern)
        assert left == pytest.approx(50.0, abs=1.0) and right == pytest.approx(35.0, abs=1.0)
        sides[astern] = np.sign(bearing)
    assert sides == {30.0: rules.LEFT, None: rules.RIGHT}


def test_a_route_astern_between_two_open_circles_keeps_its_side():
    """As above with the wall 200 m off: both circles are clear of the band (right 150 m,
    left 50 m), so the route's side is kept. Taking the roomier one there flipped the side
    every replan inside a vortex (tuning seed 2), as the rooms' order swapped with a few
    degrees of heading."""
    _, bearing = _astern_route_point(-200.0, -15.0, 30.0)
    assert bearing == pytest.approx(-0.5 * SCENARIO.sonar.fov)


@pytest.mark.parametrize("rank", pgoa_planner.EMERGENCY_RANKS)
def test_the_rule_point_fallback_needs_a_turn_that_keeps_the_distance(monkeypatch, rank):
    """The guidance point lies 90 deg to the left, 100 m off; the straight line to it keeps
    30 m from a wall ahead-left, but the AUV cannot turn on the spot: turning towards it on
    its 25 m circle takes it within 10 m of the wall. So the fallback is the emergency
    manoeuvre, not the line of sight to the point."""
    planner = make_planner(PgoaPlannerConfig(emergency_rank=rank), SCENARIO)
    monkeypatch.setattr(pgoa_planner.program, "solve", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("x")))
    wall = np.column_stack([np.full(36, 30.0), np.linspace(-10.0, 60.0, 36)])
    assert rules.segment_clearance(wall, STATE[:2], [0.0, 100.0]) >= SCENARIO.auv.safety_distance
    decision = pgoa_planner.Decision(EnvironmentType.SIMPLE, np.array([0.0, 100.0]), rules.LEFT)
    res = planner._solve(0.0, STATE[:3], 2.0, wall, decision, planner.initial_memory(), 1)
    assert res.fallback == Fallback.EMERGENCY_TURN
    from pgoa_drake.planners.pgoa.prediction import rates_towards, rollout
    towards = rollout(rates_towards([0.0, 100.0], STATE[:2], 0.0, 2.0, 3.0, 10, 0.08), STATE[:2], 0.0, 2.0, 3.0)
    world = World([box(29.0, -10.0, 31.0, 60.0)])
    assert world.clearance(towards.points).min() < 15.0                           # the turn towards it
    assert world.clearance(res.predicted).min() > world.clearance(towards.points).min()   # the manoeuvre instead


def test_an_unknown_emergency_rank_is_refused():
    with pytest.raises(ValueError, match="planner.emergency_rank"):
        make_planner(PgoaPlannerConfig(emergency_rank="bold"), SCENARIO)


def _head_on(obstacle: str, config: PgoaPlannerConfig, confirm_pings: int | None = None):
    scenario = dc.replace(head_on(obstacle), planner=config)
    if confirm_pings is not None:
        scenario = dc.replace(scenario, perception=dc.replace(scenario.perception, confirm_pings=confirm_pings))
    ep = run_episode(scenario)
    turning = np.flatnonzero(np.abs(ep.log["heading_rate_cmd"][:, 0]) > 0.02)
    return ep.metrics["min_clearance_m"], float(ep.log["t"][turning[0]])


@pytest.mark.parametrize("obstacle", ["wall", "block"])
def test_head_on_at_cruise_speed_first_seen_40_m_ahead(obstacle):
    """A full turn at R_turn = 25 m reaches 25 m forward, so 15 m is possible from 40 m: the
    emergency reaction turns at the first ping after the obstacle is confirmed (seen in 3
    pings: 0.2 s; then 0.1 s to the next check, and the first replan, at 0 s, precedes any
    ping) at the full rate of the cruise speed, and passes at >= 12 m. Without the
    confirmation it turns 0.2 s sooner. The paper's behaviour (a replan every second, the
    avoidance speed's rate bound) comes closer."""
    period = head_on(obstacle).sonar.ping_period
    clearance, first_turn = _head_on(obstacle, PgoaPlannerConfig())
    assert clearance >= 12.0 and first_turn <= 0.3 + 2 * period + 1e-9
    unconfirmed, unconfirmed_first_turn = _head_on(obstacle, PgoaPlannerConfig(), confirm_pings=1)
    assert unconfirmed >= 12.0 and unconfirmed_first_turn <= 0.3
    paper_clearance, paper_first_turn = _head_on(obstacle, PgoaPlannerConfig(emergency_reaction=False))
    assert paper_clearance < clearance and paper_first_turn > 1.0


@pytest.mark.parametrize("nearest_return, at_plan, urgent", [(30.0, math.inf, True), (30.0, 35.0, False),
                                                             (45.0, math.inf, False), (39.9, 40.0, True)])
def test_urgent_means_newly_inside_l_d(nearest_return, at_plan, urgent):
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    memory = dc.replace(planner.initial_memory(), nearest_at_plan=at_plan)
    assert planner.urgent(0.0, STATE, nearest_return, memory) is urgent
    assert planner.check_period == SCENARIO.sonar.ping_period
    assert make_planner(PgoaPlannerConfig(emergency_reaction=False), SCENARIO).check_period is None


def _passage(width: float, start_x: float = 60.0) -> np.ndarray:
    """Two walls of remembered points along y = +-width / 2 from x = start_x to 258 m."""
    xs = np.arange(start_x, 260.0, 2.0)
    return np.vstack([np.column_stack([xs, np.full_like(xs, 0.5 * width)]),
                      np.column_stack([xs, np.full_like(xs, -0.5 * width)])])


@pytest.mark.parametrize("band, enters", [(True, True), (False, False)])
def test_a_passage_narrower_than_the_safety_band_is_entered_only_with_the_band_narrowed(band, enters):
    """Facing a 60 m passage 60 m ahead, its guidance point 100 m in: the paper's fixed band
    (Eq 22 acts below D_s + 15 = 40 m, so everywhere inside) costs the way in more than a
    circle in open water, and the plan turns away (the orbit before a gap of
    ``narrow_gaps``). With the band narrowed to the passage's 30 m clearance the plan flies
    straight in, keeping 30 m."""
    planner = make_planner(PgoaPlannerConfig(passage_band=band), SCENARIO)
    decision = pgoa_planner.Decision(EnvironmentType.SIMPLE, np.array([100.0, 0.0]), 0, passage_clearance=30.0)
    res = planner._solve(0.0, STATE[:3], 2.0, _passage(60.0), decision, planner.initial_memory(), 1)
    end = res.predicted[-1]
    assert res.status in (0, 1) and res.fallback == Fallback.NONE
    if enters:
        assert end[0] > 55.0 and abs(end[1]) < 5.0
    else:
        assert end[0] < 30.0 and abs(end[1]) > 30.0


def test_the_passage_clearance_is_the_least_over_the_horizon_reach_of_the_route():
    """A route along y = 0. Reach = 2 m/s x 3 s x 10 + D_s 25 + margin 15 = 100 m of it,
    leaving out its first cell (10 m). Walls at +-30 m from x = 60: 30 m. Walls from x = 150
    only: the nearest is (150, +-30) from the route's point at x = 100: sqrt(50^2 + 30^2)."""
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    route = np.array([[0.0, 0.0], [300.0, 0.0]])
    assert planner._passage_clearance(route, _passage(60.0)) == pytest.approx(30.0)
    assert planner._passage_clearance(route, _passage(60.0, start_x=150.0)) == pytest.approx(math.hypot(50.0, 30.0))
    assert planner._passage_clearance(route, np.zeros((0, 2))) == math.inf


@pytest.mark.parametrize("model, kind", [("drift", np.ndarray), ("course", pgoa_planner.HeldCourse)])
def test_the_current_model_decides_how_the_estimated_water_enters_the_program(monkeypatch, model, kind):
    """With a velocity over ground in the state (here 0.3 m/s north of the through-water
    velocity), the solve is handed the estimated water: as a drift, or as a held course."""
    from pgoa_drake.planners.pgoa import program

    seen = []
    solve = program.solve
    monkeypatch.setattr(program, "solve", lambda p, *a, **k: seen.append(p.drift) or solve(p, *a, **k))
    planner = make_planner(PgoaPlannerConfig(current_model=model), SCENARIO)
    state = np.array([0.0, 0.0, 0.0, 2.0, 2.0, 0.3])
    ranges, p = perception_of(box(50, -25, 60, -5))
    planner.plan(0.0, state, p, TARGET, planner.initial_memory())
    assert seen and isinstance(seen[0], kind)
    water = seen[0].velocity if model == "course" else seen[0]
    np.testing.assert_allclose(water, [0.0, 0.3], atol=1e-12)


@pytest.mark.parametrize("lag_s", [0.0, 2.5])
def test_the_turn_lag_starts_from_the_rate_flown_since_the_last_replan(monkeypatch, lag_s):
    """The second replan, 1 s and 0.04 rad later, hands the solve a lag from 0.04 rad/s
    (none with turn_lag_s 0); a replan long after the last starts from rest, and the rate
    is kept within the bound."""
    from pgoa_drake.planners.pgoa import prediction, program

    seen = []
    solve = program.solve
    monkeypatch.setattr(program, "solve", lambda p, *a, **k: seen.append(p.lag) or solve(p, *a, **k))
    planner = make_planner(PgoaPlannerConfig(turn_lag_s=lag_s, reuse_plan_s=0.0), SCENARIO)   # solve every replan
    ranges, p = perception_of(box(50, -25, 60, -5))
    first = planner.plan(0.0, STATE, p, TARGET, planner.initial_memory())
    assert first.memory.heading_at_plan == (0.0, 0.0)
    turned = np.array([0.0, 0.0, 0.04, 2.0])
    planner.plan(1.0, turned, p, TARGET, first.memory)
    if lag_s == 0.0:
        assert seen == [None, None]
        # Unset, the vehicle model's: none on the paper's kinematic vehicle, 3 s on Nomoto's.
        from pgoa_drake.config import NomotoModel
        kinematic = make_planner(PgoaPlannerConfig(), SCENARIO)
        assert kinematic._turn_lag(1.0, 0.04, (0.0, 0.0), 0.08) is None
        nomoto = make_planner(PgoaPlannerConfig(), dc.replace(SCENARIO, auv=dc.replace(SCENARIO.auv, model=NomotoModel())))
        lag = nomoto._turn_lag(1.0, 0.04, (0.0, 0.0), 0.08)
        assert lag.offset[0] == pytest.approx(3.0 / 3.0 * (1.0 - math.exp(-1.0)) * 0.04)
        return
    c = planner.config
    beta = lag_s / c.step_s * (1.0 - math.exp(-c.step_s / lag_s))
    assert seen[0].offset == pytest.approx(np.zeros(c.horizon_steps))          # the first replan: from rest
    assert seen[1].offset[0] == pytest.approx(beta * 0.04)
    bound = SCENARIO.auv.max_heading_rate(2.0)
    assert planner._turn_lag(1.0, 1.0, (0.0, 0.0), bound).offset[0] == pytest.approx(beta * bound)   # clipped
    assert not planner._turn_lag(9.0, 1.0, (0.0, 0.0), bound).offset.any()                         # too old
    assert isinstance(seen[1], prediction.TurnLag)
