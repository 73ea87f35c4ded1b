"""The planner port contract, exercised with the direct planner."""

import numpy as np
import pytest

from pgoa_drake.guidance import vector as guidance_vector
from pgoa_drake.guidance.vector import GuidanceMode
from pgoa_drake.planners import PLANNERS, default_planner_config, make_planner, planner_name
from pgoa_drake.planners.base import DIAGNOSTIC_SIZE, PlanResult
from pydrake.common.value import AbstractValue
from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.systems.planner_system import PlannerSystem
from pgoa_drake.experiments.signals import PlannerDiagnostics


def make_system():
    return PlannerSystem(make_planner(DirectPlannerConfig(speed=3.0), None), initial_speed=3.5)


def test_ports_match_the_contract():
    system = make_system()
    assert [system.get_input_port(i).get_name() for i in range(system.num_input_ports())] == [
        "state", "perception", "target"]
    assert [system.get_output_port(i).get_name() for i in range(system.num_output_ports())] == [
        "guidance", "planner_diagnostics", "predicted_path"]
    assert system.GetOutputPort("guidance").size() == guidance_vector.GUIDANCE_SIZE
    assert system.GetOutputPort("planner_diagnostics").size() == DIAGNOSTIC_SIZE


def test_holds_before_the_first_replan_then_points_at_target():
    system = make_system()
    ctx = system.CreateDefaultContext()
    assert system.GetOutputPort("guidance").Eval(ctx)[0] == GuidanceMode.HOLD
    system.GetInputPort("state").FixValue(ctx, [10.0, 20.0, 0.0, 3.5])
    system.GetInputPort("target").FixValue(ctx, [100.0, 200.0])
    scratch = ctx.Clone()
    state = scratch.get_mutable_state()
    system.CalcForcedUnrestrictedUpdate(ctx, state)
    ctx.SetAbstractState(0, state.get_abstract_state(0).get_value())
    g = system.GetOutputPort("guidance").Eval(ctx)
    assert g[0] == GuidanceMode.POINT
    assert g[1:5] == pytest.approx([100.0, 200.0, 10.0, 20.0])
    assert g[7] == 3.0
    diag = system.GetOutputPort("planner_diagnostics").Eval(ctx)
    diag = PlannerDiagnostics(diag)
    assert diag.replans == 1 and diag.plan_ms >= 0.0 and diag.stuck == 0


def test_registry_round_trip():
    for name, info in PLANNERS.items():
        cfg = default_planner_config(name)
        assert isinstance(cfg, info.config_type) and all(getattr(cfg, k) == v for k, v in info.settings)
        # A variant that is its type's default is named as the plain entry.
        plain = not info.settings or cfg == info.config_type()
        assert planner_name(cfg) == (next(i.name for i in PLANNERS.values() if i.config_type is info.config_type
                                          and not i.settings) if plain else name)
    with pytest.raises(ValueError, match="unknown planner 'nope'"):
        default_planner_config("nope")


def test_every_registered_planner_satisfies_the_contract():
    from pgoa_drake.planners.base import Planner
    from pgoa_drake.experiments.scenario import Scenario

    for name in PLANNERS:
        planner = make_planner(default_planner_config(name), Scenario())
        assert isinstance(planner, Planner), name
        assert planner.config.replan_period > 0
    with pytest.raises(TypeError, match="Planner contract"):
        PlannerSystem(object(), 3.5)


def test_geofence_points_lie_outside_the_bounds_by_d_s_less_the_margin():
    from pgoa_drake.planners.common import geofence_points

    # 30 m from the left bound: the fence at x = -(25 - 5) = -20 is 50 m away, so it shows
    # over y = 1000 +- sqrt(80^2 - 50^2) = 1000 +- 62.4 m, every 4 m.
    pts = geofence_points((0.0, 0.0, 2000.0, 2000.0), 5.0, 25.0, (30.0, 1000.0), 80.0)
    assert np.all(pts[:, 0] == -20.0)
    assert pts[:, 1].min() == 940.0 and pts[:, 1].max() == 1060.0 and len(pts) == 31
    corner = geofence_points((0.0, 0.0, 2000.0, 2000.0), 5.0, 25.0, (30.0, 30.0), 80.0)
    assert set(np.unique(corner[:, 0] == -20.0)) == {True, False}         # both edges of the corner
    assert len(geofence_points((0.0, 0.0, 2000.0, 2000.0), 5.0, 25.0, (1000.0, 1000.0), 80.0)) == 0
    assert len(geofence_points((0.0, 0.0, 2000.0, 2000.0), None, 25.0, (30.0, 1000.0), 80.0)) == 0


def test_every_planner_that_remembers_also_remembers_the_geofence():
    from pgoa_drake.perception import perceive
    from pgoa_drake.experiments.scenario import Scenario

    scenario = Scenario()
    state = np.array([30.0, 1000.0, 0.0, 2.0])                 # 30 m inside the left bound
    p = perceive(np.zeros(scenario.sonar.n_beams), state[:3], scenario.sonar, scenario.perception)
    for name in ("pgoa", "apf", "pso", "dwa", "route"):
        planner = make_planner(default_planner_config(name), scenario)
        memory = planner.plan(0.0, state, p, np.array([1000.0, 1000.0]), planner.initial_memory()).memory
        assert len(memory.obstacles) > 0 and memory.obstacles.points[:, 0].max() < 0.0, name


def _pgoa_system(emergency_reaction: bool):
    from pgoa_drake.planners.pgoa.planner import PgoaPlannerConfig
    from pgoa_drake.experiments.scenario import Scenario

    return PlannerSystem(make_planner(PgoaPlannerConfig(emergency_reaction=emergency_reaction), Scenario()), 3.5)


@pytest.mark.parametrize("nearest, urgent", [(30.0, 1), (50.0, 0), (np.inf, 0)])
def test_a_return_newly_inside_l_d_is_replanned_at_the_next_ping(nearest, urgent):
    """Periodic replans at 0 and 1 s; with the latest ping's nearest return inside l_d (40 m)
    and none at the last replan, one more at the next ping (0.1 s), and only one, although
    the fixed (empty) perception never clears the urgency."""
    from pydrake.systems.analysis import Simulator

    from pgoa_drake.perception import perceive
    from pgoa_drake.experiments.scenario import Scenario

    system = _pgoa_system(True)
    ctx = system.CreateDefaultContext()
    cfg = Scenario()
    system.GetInputPort("state").FixValue(ctx, [1000.0, 1000.0, 0.0, 3.5])     # far from the world's edge
    system.GetInputPort("target").FixValue(ctx, [1500.0, 1000.0])
    system.GetInputPort("perception").FixValue(ctx, perceive(np.zeros(cfg.sonar.n_beams), np.zeros(3), cfg.sonar,
                                                             cfg.perception))
    system.GetInputPort("nearest_return").FixValue(ctx, [nearest])
    sim = Simulator(system, ctx)
    sim.AdvanceTo(0.95)
    plan = system.plan_state(sim.get_context())
    assert (plan.replans, plan.urgent_replans) == (1 + urgent, urgent)
    sim.AdvanceTo(1.05)                                          # the periodic replan at 1 s
    plan = system.plan_state(sim.get_context())
    assert plan.replans == 2 + urgent and not plan.urgent_pending


def test_without_the_emergency_reaction_there_is_no_nearest_return_input():
    assert not _pgoa_system(False).HasInputPort("nearest_return")
    assert _pgoa_system(True).HasInputPort("nearest_return")


def test_the_velocity_over_ground_is_appended_to_the_planners_state():
    from pgoa_drake.planners.common import predicted_drift, water_estimate

    seen = []

    class Recorder:
        config = type("C", (), {"replan_period": 1.0})()
        needs_perception = False

        def initial_memory(self):
            return None

        def plan(self, t, state, perception, target, memory):
            seen.append(np.array(state))
            return PlanResult(guidance_vector.hold(1.0))

    system = PlannerSystem(Recorder(), 1.0, ground_velocity=True)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [1.0, 2.0, 0.0, 2.0])
    system.GetInputPort("target").FixValue(ctx, [10.0, 0.0])
    system.GetInputPort("perception").FixValue(ctx, AbstractValue.Make(None))
    system.GetInputPort("ground_velocity").FixValue(ctx, [2.0, 0.3])
    system.CalcForcedUnrestrictedUpdate(ctx, ctx.Clone().get_mutable_state())
    np.testing.assert_allclose(seen[-1], [1.0, 2.0, 0.0, 2.0, 2.0, 0.3])
    np.testing.assert_allclose(water_estimate(seen[-1]), [0.0, 0.3])       # over ground less through water
    np.testing.assert_allclose(water_estimate(seen[-1][:4]), [0.0, 0.0])
    np.testing.assert_allclose(predicted_drift(seen[-1], True), [0.0, 0.3])
    assert predicted_drift(seen[-1], False) is None and predicted_drift(seen[-1][:4], True) is None
