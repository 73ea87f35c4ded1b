"""The PGOA planner: decisions, fallbacks, the LeafSystem, and the paper scenarios."""

import dataclasses as dc
import math

import numpy as np
import pytest
from shapely.geometry import box

from pgoa_drake import sonar
from pgoa_drake.guidance_vector import GuidanceMode
from pgoa_drake.perception import perceive
from pgoa_drake.planners import make_planner
from pgoa_drake.planners.base import DIAG, EnvironmentType
from pgoa_drake.planners.pgoa import planner as pgoa_planner
from pgoa_drake.planners.pgoa import rules
from pgoa_drake.planners.pgoa.planner import Fallback, PgoaPlannerConfig
from pgoa_drake.scenario import Scenario, StartConfig, Waypoint, load_scenario
from pgoa_drake.simulation import run_episode
from pgoa_drake.systems.planner_system import PlannerSystem
from pgoa_drake.world import World

SCENARIO = Scenario(sonar=dc.replace(Scenario().sonar, noise_std_per_m=0.0))
STATE = np.array([0.0, 0.0, 0.0, 2.0])
TARGET = np.array([500.0, 0.0])


def perception_of(*polygons, state=STATE):
    cfg = SCENARIO.sonar
    ranges = sonar.scan(World(list(polygons)), state[:3], cfg, sonar.beam_offsets(cfg))
    return ranges, perceive(ranges, state[:3], cfg, SCENARIO.perception)


def plan_once(planner, *polygons, memory=None, t=0.0):
    ranges, p = perception_of(*polygons)
    return planner.plan(t, STATE, p, ranges, TARGET, memory or planner.initial_memory())


def test_clear_way_heads_for_the_target_at_cruise_without_a_solve():
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    res = plan_once(planner)
    assert res.env_type == EnvironmentType.NONE and res.status == -1
    assert res.guidance[0] == GuidanceMode.POINT and res.guidance[1:3] == pytest.approx(TARGET)
    assert res.guidance[7] == SCENARIO.auv.cruise_speed


@pytest.mark.parametrize("obstacle, turn", [(box(50, 5, 60, 25), -1), (box(50, -25, 60, -5), +1)],
                         ids=["left_obstacle_turns_right", "right_obstacle_turns_left"])
def test_simple_obstacle_is_avoided_on_the_rule_side(obstacle, turn):
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    res = plan_once(planner, obstacle)
    assert res.env_type == EnvironmentType.SIMPLE and res.status in (0, 1) and res.fallback == 0
    assert res.memory.side == turn
    assert res.guidance[7] == SCENARIO.auv.avoidance_speed               # Sec 5: 2 m/s avoiding
    pred = res.predicted
    assert turn * pred[-1, 1] > 0                                          # the path bends that way
    # Every predicted point keeps D_s from the obstacle (constraint b).
    clearance = World([obstacle]).clearance(pred)
    assert clearance.min() >= SCENARIO.auv.safety_distance - 0.5


def test_dense_field_goes_through_the_chosen_gap():
    # Two boxes across the way with a 36 m gap between them, both within l_s = 60 m.
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    polys = (box(45, 18, 55, 40), box(45, -40, 55, -18))
    ranges, p = perception_of(*polys)
    assert p.n_obstacles == 2
    cands = rules.gap_candidates(list(p.obstacles), STATE[:3], offset=PgoaPlannerConfig().edge_offset)
    best = rules.choose_gap(cands, 0.0, SCENARIO.auv.length, 0.5, SCENARIO.sonar.fov / 2)
    assert math.isfinite(best.width) and abs(best.point[1]) < 1.0     # the middle gap, dead ahead
    res = planner.plan(0.0, STATE, p, ranges, TARGET, planner.initial_memory())
    assert res.env_type == EnvironmentType.DENSE
    # The predicted path threads the gap: it crosses x = 50 between the boxes, clear of both.
    pred = res.predicted
    k = int(np.argmax(pred[:, 0] > 50.0))
    assert abs(pred[k, 1]) < 18.0 - 5.0
    assert World(list(polys)).clearance(pred).min() >= 0.5 * SCENARIO.auv.safety_distance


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
    system = PlannerSystem(make_planner(PgoaPlannerConfig(), SCENARIO), SCENARIO.sonar.n_beams, 3.5)
    ctx = system.CreateDefaultContext()
    ranges, p = perception_of(box(50, 5, 60, 25))
    system.GetInputPort("state").FixValue(ctx, STATE)
    system.GetInputPort("perception").FixValue(ctx, p)
    system.GetInputPort("ranges").FixValue(ctx, ranges)
    system.GetInputPort("target").FixValue(ctx, TARGET)
    scratch = ctx.Clone()
    system.CalcForcedUnrestrictedUpdate(ctx, scratch.get_mutable_state())
    ctx.SetAbstractState(0, scratch.get_abstract_state(0).get_value())
    g = system.GetOutputPort("guidance").Eval(ctx)
    diag = system.GetOutputPort("planner_diagnostics").Eval(ctx)
    assert g[0] in (GuidanceMode.ARC, GuidanceMode.POINT) and g[7] == SCENARIO.auv.avoidance_speed
    assert diag[DIAG["env_type"]] == EnvironmentType.SIMPLE and diag[DIAG["n_obstacles"]] == 1
    assert diag[DIAG["replans"]] == 1 and diag[DIAG["plan_ms"]] > 0
    pred = system.GetOutputPort("predicted_path").Eval(ctx)
    assert np.isfinite(pred[:20]).all()


def test_bad_solver_name_is_rejected():
    with pytest.raises(ValueError, match="planner.solver"):
        make_planner(PgoaPlannerConfig(solver="cplex"), SCENARIO)


@pytest.mark.parametrize("name", ["paper_simple_convex", "paper_dense_convex", "paper_vortex"])
def test_paper_scenarios_end_to_end(name):
    ep = run_episode(load_scenario(f"scenarios/{name}.yaml"))
    assert ep.outcome == "reached"
    assert ep.metrics["min_clearance_m"] >= 0.5 * ep.scenario.auv.safety_distance
    assert int(ep.log["mission_status"][-1, 0]) == len(ep.scenario.mission)


def test_ipopt_completes_a_paper_scenario():
    s = load_scenario("scenarios/paper_simple_convex.yaml")
    s = dc.replace(s, planner=dc.replace(s.planner, solver="ipopt"))
    ep = run_episode(s)
    assert ep.outcome == "reached"
    assert ep.metrics["min_clearance_m"] >= 0.5 * s.auv.safety_distance


def _following(planner, start_distance):
    return dc.replace(planner.initial_memory(), mode=pgoa_planner.Mode.FOLLOW, follow_side=rules.LEFT,
                      follow_start_distance=start_distance, target=tuple(TARGET))


@pytest.mark.parametrize("start_distance, wall_x, mode", [
    (50.0, None, pgoa_planner.Mode.NORMAL),     # whole way clear, target ahead: leave the wall
    (50.0, 100.0, pgoa_planner.Mode.FOLLOW),    # next l_s clear but not the rest, and farther than at the start
    (600.0, 100.0, pgoa_planner.Mode.NORMAL),   # next l_s clear and nearer than at the start
    (50.0, 60.0, pgoa_planner.Mode.FOLLOW),     # a wall within l_s
], ids=["clear", "blocked_beyond_l_s_farther", "blocked_beyond_l_s_nearer", "blocked_within_l_s"])
def test_wall_following_is_left_when_the_way_opens(start_distance, wall_x, mode):
    """A trap entered deep inside (start nearer the target than any point of the way out)
    is still left once the target is ahead and the whole way to it is clear."""
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    near = np.zeros((0, 2)) if wall_x is None else np.column_stack(
        [np.full(41, wall_x), np.linspace(-100.0, 100.0, 41)])
    mem = planner._update_mode(0.0, STATE[:2], 0.0, TARGET, near, _following(planner, start_distance))
    assert mem.mode == mode


@pytest.mark.parametrize("wall_x, env", [(60.0, EnvironmentType.SIMPLE), (120.0, EnvironmentType.NONE)],
                         ids=["wall_within_the_u_turn", "wall_beyond_it"])
def test_a_target_behind_is_turned_to_by_a_solve_when_the_u_turn_is_tight(wall_x, env):
    """The straight way back to a target behind is clear, but a U-turn (2 R_turn = 50 m
    aside) towards it would run into a wall 60 m ahead: PGOA solves for a safe turn
    instead of cruising into it; with the wall 120 m ahead it just cruises."""
    planner = make_planner(PgoaPlannerConfig(), SCENARIO)
    ranges, p = perception_of(box(wall_x, -40.0, wall_x + 10.0, 40.0))
    res = planner.plan(0.0, STATE, p, ranges, np.array([-500.0, 0.0]), planner.initial_memory())
    assert res.env_type == env
    if env == EnvironmentType.SIMPLE:
        assert res.status != -1                                    # a solve, not a cruise
        clearance = World([box(wall_x, -40.0, wall_x + 10.0, 40.0)]).clearance(res.predicted)
        assert clearance.min() >= SCENARIO.auv.safety_distance - 0.5
