"""The generated scenario families: every map valid (start and targets clear of every
obstacle by more than D_s, a D_s-clear route on the known map), seeded, and reachable from
the command line and the bench."""

import json
import math

import numpy as np
import pytest
import shapely

from pgoa_drake.experiments import bench, families

from pgoa_drake.experiments import oracle
from pgoa_drake.cli import main
from pgoa_drake.experiments.scenario import load_scenario, obstacle_polygon, parse_scenario, validate_scenario
from pgoa_drake.experiments.families import CRUISE, ENCOUNTERS, FAMILIES, OVERTAKING_SPEEDS, VESSEL_SPEEDS, generate
from pgoa_drake.world.moving import MovingBody

SEEDS = {kind: range(1, 9) for kind in FAMILIES} | {"cluttered": range(1, 3)}
STATIC = [kind for kind in FAMILIES if kind not in ENCOUNTERS]


@pytest.mark.parametrize("kind", STATIC)
def test_every_map_is_valid(kind):
    for seed in SEEDS[kind]:
        s = generate(kind, seed)
        validate_scenario(s)
        polys = [obstacle_polygon(o) for o in s.obstacles]
        union = shapely.union_all(polys)
        d_s = s.auv.safety_distance
        for p in [s.start.position] + [w.position for w in s.mission]:
            assert union.distance(shapely.Point(p)) >= d_s, (kind, seed, p)
            assert 0 < p[0] < 2000 and 0 < p[1] < 2000
        route = oracle.scenario_oracle(s, polys)      # raises if there is no D_s-clear route
        assert route.length >= math.dist(s.start.position, s.mission[0].position) - s.sonar.range
        assert union.distance(shapely.LineString(route.points)) >= d_s - 0.5


def test_the_families_are_what_they_say():
    u = generate("u_trap", 1)
    assert len(u.obstacles) >= 1 and len(u.obstacles[0].points) == 4          # base and two arms
    for kind in ("c_trap", "spiral"):
        s = generate(kind, 2)
        assert [w.mode for w in s.mission] == ["detect", "reach"]
        wall = obstacle_polygon(s.obstacles[0])
        assert wall.convex_hull.contains(shapely.Point(s.mission[0].position))   # the target is inside
    posts = [obstacle_polygon(o).bounds for o in generate("cluttered", 1).obstacles]
    extents = [max(b[2] - b[0], b[3] - b[1]) for b in posts]
    assert len(posts) >= 200 and 3.0 <= min(extents) and max(extents) <= 15.0     # hundreds of 5-15 m posts
    barrier = generate("gap_barrier", 3)
    walls = [obstacle_polygon(o) for o in barrier.obstacles[:2]]
    span = shapely.union_all(walls).bounds
    assert min(span[0], span[1]) <= 0.0 + 1e-6 or max(span[2], span[3]) >= 2000.0 - 1e-6
    for seed in (1, 2, 3):    # two barriers, each with one clear gap of 55-80 m
        walls = [obstacle_polygon(o) for o in generate("narrow_gaps", seed).obstacles[:4]]
        for a, b in (walls[:2], walls[2:]):
            assert 55.0 - 1e-6 <= a.distance(b) <= 80.0 + 1e-6
        assert walls[0].distance(walls[2]) >= 139.0   # 150 m x cos(tilt) less a 10 m wall at least
    edge = shapely.box(0.0, 0.0, 2000.0, 2000.0).exterior
    for seed in (1, 2, 3, 4):    # a wall from within 100 m of an edge (or through it), across the route near it
        s = generate("edge_wall", seed)
        w = obstacle_polygon(s.obstacles[0])
        near_end = -100.0 if not shapely.box(0.0, 0.0, 2000.0, 2000.0).contains(w) else w.distance(edge)
        assert near_end <= families.EDGE_GAPS[1] + 1e-6 and w.length > 2 * 600.0
        crossing = w.intersection(shapely.LineString([s.start.position, s.mission[0].position]))
        assert not crossing.is_empty and crossing.distance(edge) <= families.EDGE_CROSSING[1] + 100.0


def test_same_seed_same_map_other_seed_other_map():
    for kind in FAMILIES:
        if kind == "cluttered":
            continue
        assert generate(kind, 5) == generate(kind, 5)
        if kind in ENCOUNTERS:
            assert generate(kind, 5).moving_obstacles != generate(kind, 6).moving_obstacles
        else:
            assert generate(kind, 5).obstacles != generate(kind, 6).obstacles


def _straight_line_miss(s, body: MovingBody) -> tuple[float, float]:
    """(least distance [m], when [s]) between a vessel and the AUV flying straight at the
    target at cruise speed, every 0.5 s."""
    start, target = np.asarray(s.start.position), np.asarray(s.mission[0].position)
    u = (target - start) / np.linalg.norm(target - start)
    t = np.arange(0.0, np.linalg.norm(target - start) / CRUISE, 0.5)
    d = body.distance(start + CRUISE * t[:, None] * u, t)
    return float(d.min()), float(t[np.argmin(d)])


@pytest.mark.parametrize("kind", ENCOUNTERS)
def test_every_encounter_is_a_collision_course_of_its_kind(kind):
    for seed in SEEDS[kind]:
        s = generate(kind, seed)
        validate_scenario(s)
        assert not s.obstacles and 1 <= len(s.moving_obstacles) <= 5
        if kind != "vessel_traffic":
            assert len(s.moving_obstacles) == 1
        start, target = np.asarray(s.start.position), np.asarray(s.mission[0].position)
        route = math.degrees(math.atan2(*(target - start)[::-1]))
        first_meeting = math.inf
        for m in s.moving_obstacles:
            body = MovingBody.of(m)
            length = np.ptp(np.asarray(m.shape)[:, 0])
            assert 5.0 - 1e-9 <= length <= 60.0 + 1e-9
            speeds = OVERTAKING_SPEEDS if kind == "vessel_overtaken" else VESSEL_SPEEDS
            assert speeds[0] <= m.motion.speed <= speeds[1]
            miss, when = _straight_line_miss(s, body)
            assert miss <= 0.5 * s.auv.length, (kind, seed, miss)       # a blind AUV would hit it
            first_meeting = min(first_meeting, when * CRUISE)
            relative = (m.motion.heading_deg - route + 180.0) % 360.0 - 180.0
            expected = {"vessel_head_on": (175.0, 180.0), "vessel_crossing": (60.0, 120.0),
                        "vessel_overtaking": (0.0, 5.0), "vessel_overtaken": (5.0, 20.0),
                        "vessel_traffic": (45.0, 135.0)}[kind]
            assert expected[0] - 1e-6 <= abs(relative) <= expected[1] + 1e-6, (kind, seed, relative)
        assert 200.0 - 20.0 <= first_meeting <= 1200.0 + 20.0


def test_crossings_come_from_both_sides():
    sides = set()
    for seed in range(1, 9):
        s = generate("vessel_crossing", seed)
        start, target = np.asarray(s.start.position), np.asarray(s.mission[0].position)
        route = math.degrees(math.atan2(*(target - start)[::-1]))
        sides.add((s.moving_obstacles[0].motion.heading_deg - route) % 360.0 < 180.0)
    assert sides == {True, False}


def test_unknown_family_is_refused():
    with pytest.raises(ValueError, match="unknown scenario family 'maze'.*u_trap"):
        generate("maze", 1)


def test_scenario_command_writes_a_family_map_that_loads_back(capsys):
    assert main(["scenario", "--kind", "spiral", "--seed", "4"]) == 0
    text = capsys.readouterr().out
    assert parse_scenario(text) == generate("spiral", 4)


@pytest.mark.parametrize("argv, message", [
    (["scenario", "--kind", "maze"], "error: pgoa scenario: --kind: unknown kind 'maze'"),
    (["scenario"], "error: pgoa scenario: give a scenario file or --kind KIND"),
    (["run", "scenarios/paper_vortex.yaml", "--kind", "u_trap"], "error: pgoa run: give a scenario file or --kind"),
    (["bench", "--kinds", "maze", "--out", "x"], "error: --kinds: unknown 'maze'"),
])
def test_bad_family_arguments_get_one_line_and_exit_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1


@pytest.mark.parametrize("kind", ["vortex", "dense", "c_trap"])
def test_run_kind_replays_the_bench_episode(kind, capsys):
    """`pgoa run --kind K --seed N` is the bench's episode (K, planner, N), paper kinds too
    (the vortex perturbed by the seed), so a bench row can be looked at on its own."""
    [job] = bench.make_jobs([kind], ["direct"], [7], bench.scenarios_dir(), duration=60.0, wall_limit_s=None)
    row = bench.run_job(job)
    assert main(["run", "--kind", kind, "--seed", "7", "--planner", "direct", "--duration", "60", "--json"]) == 0
    ran = json.loads(capsys.readouterr().out)
    assert row["error"] is None and (ran["outcome"], ran["path_length_m"]) == (row["outcome"], row["path_length_m"])
    assert ran["scenario"] == row["scenario"]


def test_a_vortex_kind_seed_is_its_variant():
    assert bench.episode_scenario("vortex", 0) == load_scenario("scenarios/paper_vortex.yaml", seed=0)
    assert bench.episode_scenario("vortex", 3).obstacles != bench.episode_scenario("vortex", 0).obstacles


def test_bench_runs_a_family_by_name(tmp_path):
    rows = bench.run_bench(["long_wall"], ["direct"], [1, 2], tmp_path, duration=30.0, progress=False)
    assert [(r["kind"], r["seed"]) for r in rows] == [("long_wall", 1), ("long_wall", 2)]
    assert all(r["outcome"] in ("timeout", "collision", "reached") and r["error"] is None for r in rows)
    assert rows[0]["scenario"] == "long_wall_1" and rows[0]["oracle_length_m"] > 0


# -- traffic crossing any kind's route (--vessels) ---------------------------------------------------
def _traffic_scenario(kind: str, seed: int, vessels: int = 5):
    job = bench.make_jobs([kind], ["pgoa"], [seed], bench.scenarios_dir() if kind in bench.KINDS else None)[0]
    return bench.conditioned_job_scenario(bench.Conditions({}, None, None, vessels), job)


def _route_distance(s, points: np.ndarray) -> np.ndarray:
    legs = shapely.LineString([s.start.position] + [w.position for w in s.mission])
    return shapely.distance(shapely.points(points), legs)


@pytest.mark.parametrize("kind,seeds", [("simple", (1, 2, 3)), ("dense", (1, 2)), ("vortex", (1, 2)),
                                        ("c_trap", (1, 2)), ("cluttered", (1,))])
def test_traffic_crosses_the_route_and_keeps_clear_of_every_static_obstacle(kind, seeds):
    for seed in seeds:
        s = _traffic_scenario(kind, seed)
        validate_scenario(s)
        assert s.tracking is not None and s.random_obstacles is None
        assert 1 <= len(s.moving_obstacles) <= 5
        statics = shapely.union_all([obstacle_polygon(o) for o in s.obstacles])
        x0, y0, x1, y1 = s.world.bounds
        for m in s.moving_obstacles:
            body = MovingBody.of(m)
            assert VESSEL_SPEEDS[0] <= m.motion.speed <= VESSEL_SPEEDS[1]
            assert 5.0 - 1e-9 <= np.ptp(np.asarray(m.shape)[:, 0]) <= 60.0 + 1e-9
            t = np.arange(0.0, s.duration, 1.0)
            xy = body.poses(t)[:, :2]
            inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
            assert inside[0]                                    # starts in the world
            in_world = xy[: np.argmin(inside) if not inside.all() else len(t)]
            gap = shapely.distance(shapely.points(in_world), statics).min()
            assert gap >= body.radius + families.TRAFFIC_CLEARANCE - 1e-6, (kind, seed, gap)
            assert _route_distance(s, xy).min() < 3.0            # it crosses the route
            start_gap = body.polygon_at(0.0).distance(shapely.Point(s.start.position))
            assert start_gap >= s.auv.safety_distance + families.TRAFFIC_CLEARANCE


@pytest.mark.parametrize("kind", ENCOUNTERS)
def test_traffic_added_to_an_encounter_keeps_clear_of_its_own_vessels(kind):
    """Before, the traffic kept clear only of the vessels it placed itself: on seeds 1-100 of
    the five kinds with 5 vessels, 11 maps started two hulls within TRAFFIC_CLEARANCE of each
    other, 5 of them overlapping (crossing 17 among them)."""
    for seed in range(1, 21):
        job = bench.make_jobs([kind], ["pgoa"], [seed], None)[0]
        own = len(bench.job_scenario(job).moving_obstacles)
        s = _traffic_scenario(kind, seed)
        validate_scenario(s)
        hulls = [MovingBody.of(m).polygon_at(0.0) for m in s.moving_obstacles]
        assert len(hulls) > own
        gaps = [a.distance(b) for a in hulls[:own] for b in hulls[own:]]
        assert min(gaps) >= families.TRAFFIC_CLEARANCE, (kind, seed, min(gaps))
    if kind == "vessel_crossing":   # the overlapping map of before
        validate_scenario(_traffic_scenario(kind, 17))


def test_traffic_is_drawn_from_the_seed_apart_from_the_map():
    a, again, other = _traffic_scenario("dense", 2), _traffic_scenario("dense", 2), _traffic_scenario("dense", 3)
    assert a.moving_obstacles == again.moving_obstacles and a.moving_obstacles != other.moving_obstacles
    plain = bench.job_scenario(bench.make_jobs(["dense"], ["pgoa"], [2], bench.scenarios_dir())[0])
    from pgoa_drake.experiments.scenario import resolve_scenario
    assert resolve_scenario(plain).obstacles == a.obstacles          # the map itself is untouched
    assert max(len(_traffic_scenario("simple", seed, 1).moving_obstacles) for seed in range(1, 6)) == 1


def test_a_route_walled_in_on_both_sides_gets_no_traffic():
    """Every track that crosses the route would cross one of the two walls beside it."""
    from pgoa_drake.experiments.scenario import PolygonObstacle, Scenario, StartConfig, Waypoint, WorldConfig
    import dataclasses as dc
    walls = [PolygonObstacle(vertices=[[0.0, y], [2000.0, y], [2000.0, y + 10.0], [0.0, y + 10.0]]) for y in (930.0, 1060.0)]
    s = dc.replace(Scenario(), world=WorldConfig([0.0, 0.0, 2000.0, 2000.0]), obstacles=walls,
                   start=StartConfig(position=[200.0, 1000.0], psi_deg=0.0), mission=[Waypoint([1800.0, 1000.0])])
    assert families.traffic(s, 5, np.random.default_rng(1)) == []
    short = dc.replace(s, obstacles=[], mission=[Waypoint([450.0, 1000.0])])   # 250 m: nowhere to cross
    assert families.traffic(short, 5, np.random.default_rng(1)) == []
    open_water = dc.replace(s, obstacles=[])
    assert len(families.traffic(open_water, 5, np.random.default_rng(1))) >= 1


def test_scenario_command_writes_the_traffic_it_runs_with(capsys):
    from pgoa_drake.experiments.scenario import dump_scenario, resolve_scenario
    assert main(["scenario", "--kind", "simple", "--seed", "3", "--vessels", "4"]) == 0
    written = capsys.readouterr().out
    assert written == dump_scenario(resolve_scenario(_traffic_scenario("simple", 3, 4)))
    assert "moving_obstacles:" in written and "tracking:" in written
