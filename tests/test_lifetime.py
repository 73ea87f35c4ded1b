"""Systems freed once their episode is over (pgoa_drake.systems.lifetime)."""

import dataclasses as dc
import gc
import weakref

import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from pgoa_drake.config import NavigationConfig, NomotoModel
from pgoa_drake.experiments import simulation
from pgoa_drake.experiments.bench.episode import resident_mb
from pgoa_drake.experiments.scenario import load_scenario, resolve_scenario
from pgoa_drake.planners import make_planner
from pgoa_drake.systems.lifetime import release, weak_calc
from pgoa_drake.systems.planner_system import PlannerSystem
from pgoa_drake.tracking.tracker import TrackerConfig
from pgoa_drake.world.currents import UniformCurrent


class Doubler(LeafSystem):
    def __init__(self):
        super().__init__()
        self._u = self.DeclareVectorInputPort("u", 1)
        self.DeclareVectorOutputPort("y", 1, weak_calc(self._calc))

    def _calc(self, context, output):
        output.SetAtIndex(0, 2.0 * self._u.Eval(context)[0])


def test_a_weak_calc_computes_what_the_method_does_and_release_frees_the_system():
    builder = DiagramBuilder()
    doubler = builder.AddSystem(Doubler())
    builder.ExportInput(doubler.get_input_port(0), "u")
    builder.ExportOutput(doubler.get_output_port(0), "y")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.get_input_port(0).FixValue(context, [1.5])
    assert diagram.get_output_port(0).Eval(context)[0] == 3.0
    ref = weakref.ref(doubler)
    release([doubler])
    del doubler, builder, diagram, context
    gc.collect()
    assert ref() is None


@pytest.fixture
def built_systems(monkeypatch):
    """Weak references to every system run_episode builds."""
    refs = []
    build = simulation.build_diagram

    def spy(*args, **kwargs):
        built = build(*args, **kwargs)
        refs.extend((name, weakref.ref(s)) for name, s in built.systems.items())
        return built
    monkeypatch.setattr(simulation, "build_diagram", spy)
    return refs


def every_optional_system(scenario):
    """`scenario` with a current (and DVL), navigation faults, the tracker and the Nomoto plant."""
    return dc.replace(scenario, current=[UniformCurrent([0.3, 0.0])], tracking=TrackerConfig(),
                      navigation=NavigationConfig(drift_fraction=0.01, heading_noise_std_deg=1.0),
                      auv=dc.replace(scenario.auv, model=NomotoModel()))


@pytest.mark.parametrize("optional", [False, True], ids=["paper", "every_optional_system"])
def test_run_episode_leaves_none_of_its_systems_alive(built_systems, optional):
    scenario = load_scenario("scenarios/paper_dense_convex.yaml")
    episode = simulation.run_episode(every_optional_system(scenario) if optional else scenario, duration=3.0)
    assert episode.log["state"].shape[0] > 20          # the log outlives the systems
    gc.collect()
    names = [name for name, _ in built_systems]
    assert {"auv", "sonar", "planner"} <= set(names)
    if optional:
        assert {"current", "dvl", "navigation", "tracker"} <= set(names)
    assert [name for name, ref in built_systems if ref() is not None] == []


def test_a_planner_system_the_caller_passed_stays_usable(built_systems):
    scenario = load_scenario("scenarios/paper_simple_convex.yaml")
    resolved = resolve_scenario(scenario)
    mine = PlannerSystem(make_planner(resolved.planner, resolved), 0.0)
    first = simulation.run_episode(scenario, duration=3.0, planner_system=mine)
    assert first.outcome == "timeout"
    assert mine.planner is not None and mine.replan_period > 0      # not released
    # It keeps its Diagram, and so the other systems, alive (pydrake's reference cycle
    # between a Diagram and its systems), but they are released: empty shells.
    gc.collect()
    others = [ref() for name, ref in built_systems if name != "planner"]
    assert others and all(s is None or vars(s) == {} for s in others)


def test_memory_over_50_episodes_in_one_process_stays_bounded():
    """A loose bound: pydrake kept 3.2 MB of every episode (160 MB over these 50) before
    the systems were released; benchmarks/bench_memory.py gives the figure."""
    scenario = load_scenario("scenarios/paper_vortex.yaml")
    for _ in range(5):
        simulation.run_episode(scenario, duration=2.0)
    gc.collect()
    before = resident_mb()
    for _ in range(50):
        simulation.run_episode(scenario, duration=2.0)
    gc.collect()
    assert resident_mb() - before < 60.0
