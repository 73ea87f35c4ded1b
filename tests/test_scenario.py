"""Scenario files: loading, validation, overrides, random obstacles, resolve/dump round trip."""

import dataclasses as dc
import itertools
import math
from pathlib import Path

import pytest
from shapely.geometry import LineString, Point, box

from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.planners.pgoa.planner import PgoaPlannerConfig
from pgoa_drake.experiments.scenario import (
    PolygonObstacle, RandomObstacles, Scenario, ScenarioError, VortexObstacle, WallObstacle,
    Waypoint, dump_scenario, load_scenario, obstacle_polygon, parse_scenario, resolve_scenario,
    validate_scenario, with_overrides)

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
CONVEX = ("paper_simple_convex", "paper_dense_convex")
ALL = CONVEX + ("paper_vortex",)
SEEDS = range(1, 21)

MINIMAL = """\
name: minimal
start: {position: [180.0, 180.0]}
mission:
  - {position: [1800.0, 1800.0]}
"""


def scenario_file(name: str) -> Path:
    return SCENARIOS / f"{name}.yaml"


def generated(name: str, seed: int):
    """(loaded scenario, resolved scenario, generated polygons) for a paper scenario."""
    s = load_scenario(scenario_file(name), seed=seed)
    r = resolve_scenario(s)
    polys = [obstacle_polygon(o) for o in r.obstacles[len(s.obstacles):]]
    return s, r, polys


def layout(resolved: Scenario) -> tuple:
    return tuple(tuple(map(tuple, o.vertices)) for o in resolved.obstacles)


# -- loading the paper scenarios ----------------------------------------------------------
@pytest.mark.parametrize("name", ALL)
def test_paper_scenarios_load(name):
    s = load_scenario(scenario_file(name))
    assert s.name == name
    assert s.seed == 1
    validate_scenario(s)


def test_minimal_scenario_defaults():
    s = parse_scenario(MINIMAL)
    assert s.mission == [Waypoint(position=[1800.0, 1800.0])]
    assert s.obstacles == [] and s.random_obstacles is None
    assert s.start.position == [180.0, 180.0]


# -- the vortex scenario (Sec 5.2) --------------------------------------------------------
def test_paper_vortex_geometry():
    s = load_scenario(scenario_file("paper_vortex"))
    assert s.start.position == [700.0, 1200.0]
    assert [wp.position for wp in s.mission] == [[910.0, 1010.0], [1400.0, 300.0]]
    assert [wp.mode for wp in s.mission] == ["detect", "reach"]
    assert len(s.obstacles) == 1 and isinstance(s.obstacles[0], VortexObstacle)
    wall = obstacle_polygon(s.obstacles[0])
    target = Point(910.0, 1010.0)
    assert wall.is_valid and wall.area > 0
    assert wall.convex_hull.contains(target), "target must be inside the trap"
    assert not wall.contains(target)
    assert wall.distance(target) > 0.5 * s.auv.length, "target must be clear of the wall"
    assert wall.distance(Point(s.start.position)) > 0.5 * s.auv.length
    assert wall.distance(Point(s.mission[1].position)) > 0.5 * s.auv.length
    assert LineString([s.start.position, s.mission[0].position]).intersects(wall)


# -- random obstacles -----------------------------------------------------------------------
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", CONVEX)
def test_random_obstacles_properties(name, seed):
    s, r, polys = generated(name, seed)
    spec = s.random_obstacles
    assert r.random_obstacles is None
    assert len(polys) == spec.count
    assert all(isinstance(o, PolygonObstacle) for o in r.obstacles)
    for p in polys:
        assert p.is_valid and p.area > 0
        assert abs(p.convex_hull.area - p.area) <= 1e-6, "generated polygon is not convex"
    start, target = s.start.position, s.mission[0].position
    assert any(LineString([start, target]).intersects(p) for p in polys), "straight line not blocked"
    for p in polys:
        assert p.distance(Point(start)) >= spec.keep_clear
        assert p.distance(Point(target)) >= spec.keep_clear
    for a, b in itertools.combinations(polys, 2):
        assert a.distance(b) >= spec.min_gap
    world = box(*s.world.bounds)
    assert all(world.contains(p) for p in polys)
    validate_scenario(r)


@pytest.mark.parametrize("name", CONVEX)
def test_random_obstacles_same_seed_same_layout(name):
    for seed in (1, 2, 13):
        a = generated(name, seed)[1]
        b = generated(name, seed)[1]
        assert layout(a) == layout(b)


@pytest.mark.parametrize("name", CONVEX)
def test_random_obstacles_different_seeds_differ(name):
    layouts = {layout(generated(name, seed)[1]) for seed in SEEDS}
    assert len(layouts) == len(SEEDS)


def test_resolve_does_not_mutate_and_is_noop_without_generator():
    s = load_scenario(scenario_file("paper_simple_convex"))
    before = dc.replace(s)
    resolve_scenario(s)
    assert s == before and s.random_obstacles is not None and s.obstacles == []
    v = load_scenario(scenario_file("paper_vortex"))
    assert resolve_scenario(v) == v


def test_random_obstacles_kept_clear_of_explicit_obstacles():
    text = (scenario_file("paper_simple_convex").read_text()
            + "obstacles:\n  - vertices: [[900, 1100], [1100, 1100], [1100, 1300], [900, 1300]]\n")
    s = parse_scenario(text)
    r = resolve_scenario(s)
    assert r.obstacles[0] == s.obstacles[0]
    fixed = obstacle_polygon(s.obstacles[0])
    for o in r.obstacles[1:]:
        assert obstacle_polygon(o).distance(fixed) >= s.random_obstacles.min_gap


def _pinned(tmp_path, random_seed: int, scenario_seed: int = 1) -> Path:
    text = scenario_file("paper_simple_convex").read_text()
    text = text.replace("seed: 1\n", f"seed: {scenario_seed}\n")
    text = text.replace("  kind: convex\n", f"  kind: convex\n  seed: {random_seed}\n")
    p = tmp_path / f"pinned_{random_seed}_{scenario_seed}.yaml"
    p.write_text(text)
    return p


def test_random_obstacles_seed_pins_layout(tmp_path):
    a = resolve_scenario(load_scenario(_pinned(tmp_path, 5, scenario_seed=1)))
    b = resolve_scenario(load_scenario(_pinned(tmp_path, 5, scenario_seed=2)))
    assert layout(a) == layout(b), "random_obstacles.seed must win over the scenario seed"
    assert layout(a) == layout(generated("paper_simple_convex", 5)[1])


def test_seed_override_beats_random_obstacles_seed(tmp_path):
    path = _pinned(tmp_path, 5)
    pinned = resolve_scenario(load_scenario(path))
    over = load_scenario(path, seed=7)
    assert over.seed == 7 and over.random_obstacles.seed is None
    resolved = resolve_scenario(over)
    assert layout(resolved) != layout(pinned)
    assert layout(resolved) == layout(generated("paper_simple_convex", 7)[1])


def test_unsatisfiable_random_obstacles():
    s = parse_scenario(MINIMAL + "random_obstacles: {count: 200, blocking: 3}\n")
    with pytest.raises(ScenarioError) as e:
        resolve_scenario(s)
    assert e.value.field == "random_obstacles"


def test_every_blocking_obstacle_crosses_the_line():
    s, _, polys = generated("paper_dense_convex", 16)
    seg = LineString([s.start.position, s.mission[0].position])
    assert all(seg.intersects(p) for p in polys[:s.random_obstacles.blocking])


# -- dump / parse round trip ------------------------------------------------------------
@pytest.mark.parametrize("seed", [None, 7])
@pytest.mark.parametrize("name", ALL)
def test_dump_resolved_round_trip(name, seed):
    r = resolve_scenario(load_scenario(scenario_file(name), seed=seed))
    text = dump_scenario(r)
    assert "random_obstacles" not in text
    back = parse_scenario(text)
    assert back == r
    assert dump_scenario(back) == text


def test_dump_round_trip_all_obstacle_kinds():
    s = parse_scenario(MINIMAL + """\
obstacles:
  - vertices: [[500, 900], [700, 900], [600, 1000]]
  - !WallObstacle {points: [[1200, 300], [1500, 600], [1500, 900]], thickness: 12.5}
  - !VortexObstacle {centre: [400, 1500], clockwise: true, turns: 1.2}
  - !PolygonObstacle {vertices: [[1500, 1200], [1600, 1200], [1600, 1300], [1500, 1300]]}
""")
    kinds = [type(o) for o in s.obstacles]
    assert kinds == [PolygonObstacle, WallObstacle, VortexObstacle, PolygonObstacle]
    assert parse_scenario(dump_scenario(s)) == s


# -- ScenarioError, validation, overrides ------------------------------------------------
def test_scenario_error_text_and_source():
    e = ScenarioError("auv.cruise_speed", "must be > 0, got 0.0")
    assert (e.field, e.message, e.source) == ("auv.cruise_speed", "must be > 0, got 0.0", "<scenario>")
    assert str(e) == "<scenario>: auv.cruise_speed: must be > 0, got 0.0"
    assert e.with_source("f.yaml") is e
    assert str(e) == "f.yaml: auv.cruise_speed: must be > 0, got 0.0" and e.source == "f.yaml"
    assert str(ScenarioError("", "no such file", "x.yaml")) == "x.yaml: no such file"
    assert isinstance(e, ValueError)


@pytest.mark.parametrize("extra, field", [
    ("auv:\n  cruise_sped: 3\n", "auv.cruise_sped"),
    ("auv: {cruise_speed: 0}\n", "auv.cruise_speed"),
    ("sonar: {n_beams: 80.5}\n", "sonar.n_beams"),
    ("sonar: {range: -1}\n", "sonar.range"),
    ("obstacles:\n  - !WallObstacle {points: [[0, 0], [1, 1]], thick: 1}\n", "obstacles[0].thick"),
    ("obstacles:\n  - vertices: [[500, 500], [600, 600], [700, 700]]\n", "obstacles[0]"),
    ("obstacles:\n  - vertices: [[100, 100], [300, 100], [300, 300]]\n", "start.position"),
], ids=["misspelt", "zero_speed", "float_for_int", "neg_range", "tagged_item_key", "collinear",
        "start_inside"])
def test_parse_scenario_error_fields(extra, field):
    with pytest.raises(ScenarioError) as e:
        parse_scenario(MINIMAL + extra, source="in.yaml")
    assert e.value.field == field
    assert e.value.source == "in.yaml"
    assert e.value.message and "\n" not in str(e.value)
    assert str(e.value).startswith(f"in.yaml: {field}: ")


def test_load_scenario_missing_file_and_directory(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ScenarioError) as e:
        load_scenario(missing)
    assert (e.value.field, e.value.source) == ("", str(missing))
    assert "no such file" in e.value.message
    with pytest.raises(ScenarioError) as e:
        load_scenario(tmp_path)
    assert e.value.source == str(tmp_path)


def test_load_scenario_sets_source(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(MINIMAL + "sonar: {range: .inf}\n")
    with pytest.raises(ScenarioError) as e:
        load_scenario(p)
    assert (e.value.field, e.value.source) == ("sonar.range", str(p))


def test_load_scenario_planner_override(tmp_path):
    path = scenario_file("paper_vortex")
    assert load_scenario(path).planner == PgoaPlannerConfig()            # untagged default
    assert load_scenario(path, planner="direct").planner == DirectPlannerConfig()
    with pytest.raises(ScenarioError) as e:
        load_scenario(path, planner="nope")
    assert (e.value.field, e.value.source) == ("planner", str(path))
    assert "nope" in e.value.message


def test_with_overrides():
    s = load_scenario(scenario_file("paper_simple_convex"))
    s = dc.replace(s, random_obstacles=dc.replace(s.random_obstacles, seed=5))
    o = with_overrides(s, seed=9, duration=60)
    assert (o.seed, o.duration, o.random_obstacles.seed) == (9, 60.0, None)
    assert (s.seed, s.duration, s.random_obstacles.seed) == (1, 1500.0, 5), "input mutated"
    assert with_overrides(s) == s
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ScenarioError) as e:
            with_overrides(s, duration=bad)
        assert e.value.field == "duration"


def test_validate_scenario_catches_programmatic_values():
    s = parse_scenario(MINIMAL)
    with pytest.raises(ScenarioError) as e:
        validate_scenario(dc.replace(s, duration=math.inf))
    assert e.value.field == "duration"
    with pytest.raises(ScenarioError) as e:
        validate_scenario(dc.replace(s, random_obstacles=RandomObstacles(count=2, blocking=3)))
    assert e.value.field == "random_obstacles.blocking"
    with pytest.raises(ScenarioError) as e:
        validate_scenario(dc.replace(s, obstacles=[PolygonObstacle([[0, 0], [1, 1]])]))
    assert e.value.field == "obstacles[0].vertices"
