"""Small hand-made scenes and a context harness shared by the baseline planner tests."""

import dataclasses as dc

import numpy as np

from pgoa_drake.config import SonarConfig
from pgoa_drake.perception import perceive
from pgoa_drake.planners import make_planner
from pgoa_drake.experiments.scenario import PolygonObstacle, Scenario, StartConfig, Waypoint, WallObstacle
from pgoa_drake.systems.planner_system import PlannerSystem

START = (500.0, 200.0)
TARGET = (500.0, 650.0)


def one_obstacle_scenario(planner, *, seed: int = 0, duration: float = 260.0) -> Scenario:
    """Start heading north at (500, 200), target (500, 650), a 60 m square dead ahead at y = 400."""
    return Scenario(name="one_obstacle", seed=seed, duration=duration,
                    start=StartConfig(position=list(START), psi_deg=90.0),
                    mission=[Waypoint(position=list(TARGET), radius=10.0)],
                    obstacles=[PolygonObstacle(vertices=[[470, 370], [530, 370], [530, 430], [470, 430]])],
                    planner=planner)


def u_trap_scenario(planner, *, duration: float = 900.0) -> Scenario:
    """A cup 240 m wide and 220 m deep opening toward the start; the target is behind its end."""
    return Scenario(name="u_trap", duration=duration,
                    start=StartConfig(position=[500.0, 200.0], psi_deg=90.0),
                    mission=[Waypoint(position=[500.0, 900.0], radius=10.0)],
                    obstacles=[WallObstacle(points=[[380, 430], [380, 650], [620, 650], [620, 430]],
                                            thickness=10.0)],
                    planner=planner)


def passed_obstacle(episode) -> bool:
    """The AUV got beyond the obstacle (y > 430 + D_s) without touching it."""
    return episode.outcome != "collision" and episode.log["state"][:, 1].max() > 455.0


def empty_perception(state, sonar: SonarConfig | None = None, scenario: Scenario | None = None):
    scenario = scenario or Scenario()
    sonar = sonar or scenario.sonar
    return np.zeros(sonar.n_beams), perceive(np.zeros(sonar.n_beams), np.asarray(state)[:3], sonar,
                                             scenario.perception)


def guidance_through_context(config, state, ranges, target, scenario: Scenario | None = None):
    """Build the planner's PlannerSystem, fix its inputs, run one forced replan; returns
    (guidance, diagnostics)."""
    scenario = scenario or Scenario()
    sonar = scenario.sonar
    system = PlannerSystem(make_planner(config, scenario), scenario.auv.cruise_speed)
    ctx = system.CreateDefaultContext()
    perception = perceive(np.asarray(ranges, float), np.asarray(state, float)[:3], sonar, scenario.perception)
    system.GetInputPort("state").FixValue(ctx, np.asarray(state, float))
    system.GetInputPort("perception").FixValue(ctx, perception)
    system.GetInputPort("target").FixValue(ctx, np.asarray(target, float))
    state_out = ctx.Clone().get_mutable_state()
    system.CalcForcedUnrestrictedUpdate(ctx, state_out)
    ctx.SetAbstractState(0, state_out.get_abstract_state(0).get_value())
    return (system.GetOutputPort("guidance").Eval(ctx).copy(),
            system.GetOutputPort("planner_diagnostics").Eval(ctx).copy())


def wall_ahead_ranges(distance: float = 40.0, sonar: SonarConfig | None = None,
                      beams=range(30, 50)) -> np.ndarray:
    """A return at `distance` on the central beams (an obstacle dead ahead)."""
    sonar = sonar or SonarConfig()
    r = np.zeros(sonar.n_beams)
    r[list(beams)] = distance
    return r


def replace(config, **kw):
    return dc.replace(config, **kw)
