"""Scenario files: dataclasses read with ``pydrake.common.yaml.yaml_load_typed``.

A scenario gives the world, its obstacles (explicit polygons, walls, a vortex, and a
random-obstacle generator section), the AUV, its sonar, the mission and the planner. Read
one with :func:`load_scenario`; turn its generator section into explicit polygons with
:func:`resolve_scenario`; write it back with :func:`dump_scenario`. Every problem is a
:class:`ScenarioError` naming the field (dotted path) and what is wrong with it.
"""


import dataclasses as dc
from pathlib import Path
from typing import ClassVar, Optional, Union

import numpy as np
import shapely

from pgoa_drake import limits as lim
from pgoa_drake import yaml_check
from pgoa_drake.world import generation as world_gen
from pgoa_drake.world.currents import CurrentField
from pgoa_drake.world.moving import MovingBody, MovingObstacle
from pgoa_drake.config import (AuvConfig, LosConfig, NavigationConfig, PerceptionConfig, RemusModel, SonarConfig,
                               TrackerConfig)
from pgoa_drake.planners import PlannerConfig, default_planner_config
from pgoa_drake.planners.pgoa.planner import PgoaPlannerConfig
from pgoa_drake.vehicle import remus


class ScenarioError(lim.FieldError):
    """A scenario is invalid. ``str()`` is ``FILE: FIELD: message``."""

    def __init__(self, field: str, message: str, source: str = "<scenario>"):
        super().__init__(field, message)
        self.source = source
        self.args = (self._text(),)

    def _text(self) -> str:
        return ": ".join(p for p in (self.source, self.field, self.message) if p)

    def with_source(self, source: str) -> "ScenarioError":
        self.source = source
        self.args = (self._text(),)
        return self


WAYPOINT_MODES = ("reach", "detect")
RANDOM_KINDS = ("convex",)


# -- obstacle specs ---------------------------------------------------------------------
@dc.dataclass
class PolygonObstacle:
    """A simple polygon (convex or not), vertices in order, not closed."""

    vertices: list[list[float]] = dc.field(default_factory=list)

    BOUNDS: ClassVar[dict] = {"vertices": lim.Items(lim.POINT, 3, lim.MAX_POLYGON_VERTICES, "[x, y] vertices")}


@dc.dataclass
class WallObstacle:
    """A wall: a polyline buffered to `thickness` metres."""

    points: list[list[float]] = dc.field(default_factory=list)
    thickness: float = 10.0

    BOUNDS: ClassVar[dict] = {"points": lim.Items(lim.POINT, 2, lim.MAX_POLYGON_VERTICES, "[x, y] points"),
                              "thickness": lim.DISTANCE}


@dc.dataclass
class VortexObstacle:
    """A spiral wall (Sec 3.1(2), 5.2) whose mouth lets the AUV in.

    Centre-line r = inner_radius + pitch * theta / 2 pi over `turns` turns; the corridor
    between windings is pitch - thickness wide; the outer end points along `mouth_deg`.
    """

    centre: list[float] = dc.field(default_factory=lambda: [910.0, 1010.0])
    inner_radius: float = 60.0
    pitch: float = 120.0
    turns: float = 1.4
    thickness: float = 10.0
    mouth_deg: float = 30.0
    clockwise: bool = False

    BOUNDS: ClassVar[dict] = {
        "centre": lim.POINT, "inner_radius": lim.DISTANCE, "pitch": lim.DISTANCE,
        "turns": lim.positive(lim.MAX_VORTEX_TURNS), "thickness": lim.DISTANCE, "mouth_deg": lim.ANGLE,
        "clockwise": lim.Flag()}
    """Field bounds (:mod:`pgoa_drake.limits`); thickness must also be less than pitch."""


Obstacle = Union[PolygonObstacle, WallObstacle, VortexObstacle]


@dc.dataclass
class RandomObstacles:
    """Random convex obstacles about the start-to-first-waypoint line (docs/design.md sec 3)."""

    kind: str = "convex"
    count: int = 7
    size_range: list[float] = dc.field(default_factory=lambda: [60.0, 120.0])
    """Circumradius range [m]."""
    seed: Optional[int] = None
    """Pins the layout; unset, the scenario seed is used (``--seed`` overrides both)."""
    blocking: int = 3
    """How many straddle the start-target line, so the straight line is blocked."""
    min_gap: float = 50.0
    """Minimum distance between obstacles [m] (2 D_s by default: every gap is passable)."""
    keep_clear: float = 100.0
    """Minimum distance from start and target [m]."""
    spread: float = 350.0
    """Lateral spread either side of the line for the non-blocking obstacles [m]."""

    BOUNDS: ClassVar[dict] = {
        "kind": lim.OneOf(RANDOM_KINDS), "count": lim.count(0, lim.MAX_RANDOM_OBSTACLES),
        "size_range": lim.Items(lim.DISTANCE, 2, 2, "radii [min, max]"), "seed": lim.Maybe(lim.SEED),
        "blocking": lim.count(0, lim.MAX_RANDOM_OBSTACLES), "min_gap": lim.MARGIN,
        "keep_clear": lim.MARGIN, "spread": lim.MARGIN}


# -- the rest -------------------------------------------------------------------------
@dc.dataclass
class WorldConfig:
    bounds: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 2000.0, 2000.0])
    """xmin, ymin, xmax, ymax [m] (Sec 3.1: 2000 m x 2000 m). Leaving them ends an episode
    as out_of_bounds."""
    geofence_inside: Optional[float] = 5.0
    """The bounds are the operating area, known before the mission: every planner remembers
    the stretch of them within sonar range as a wall D_s - geofence_inside outside them, so
    that keeping D_s keeps it this far inside [m]. Unset (null): no geofence."""

    BOUNDS: ClassVar[dict] = {"bounds": lim.Items(lim.COORD, 4, 4, "numbers [xmin, ymin, xmax, ymax]"),
                              "geofence_inside": lim.Maybe(lim.MARGIN)}
    """Field bounds (:mod:`pgoa_drake.limits`); also min < max, at most MAX_EXTENT apart."""


@dc.dataclass
class StartConfig:
    position: list[float] = dc.field(default_factory=lambda: [180.0, 180.0])
    psi_deg: float = 90.0
    """Heading, counter-clockwise from +x (Eq 3). The paper's "0 deg, y axis north" is 90."""
    speed: Optional[float] = None
    """Initial speed [m/s]; unset, the AUV's cruise speed; at most auv.max_speed."""

    BOUNDS: ClassVar[dict] = {"position": lim.POINT, "psi_deg": lim.ANGLE,
                              "speed": lim.Maybe(lim.at_least(0.0, lim.MAX_SPEED, "m/s"))}


@dc.dataclass
class Waypoint:
    position: list[float] = dc.field(default_factory=lambda: [1800.0, 1800.0])
    radius: float = 10.0
    """Acceptance radius [m] for mode 'reach'."""
    mode: str = "reach"
    """'reach': done within `radius`; 'detect': done once within sonar range, inside the fan
    and not hidden behind an obstacle (Sec 5.2)."""

    BOUNDS: ClassVar[dict] = {"position": lim.POINT, "radius": lim.DISTANCE,
                              "mode": lim.OneOf(WAYPOINT_MODES)}


@dc.dataclass
class Scenario:
    name: str = ""
    description: str = ""
    seed: int = 0
    """Seeds the random obstacles and the sonar noise."""
    duration: float = 1500.0
    """Simulated time limit [s]; the episode ends as 'timeout' after it."""
    world: WorldConfig = dc.field(default_factory=WorldConfig)
    start: StartConfig = dc.field(default_factory=StartConfig)
    mission: list[Waypoint] = dc.field(default_factory=list)
    obstacles: list[Obstacle] = dc.field(default_factory=list)
    random_obstacles: Optional[RandomObstacles] = None
    moving_obstacles: list[MovingObstacle] = dc.field(default_factory=list)
    """Obstacles that move on a known schedule (vessels; :mod:`pgoa_drake.world.moving`);
    empty, a static world (the paper)."""
    tracking: Optional[TrackerConfig] = None
    """Track the sonar's obstacles across pings (:mod:`pgoa_drake.tracking.tracker`), for the
    planners that use tracks (PGOA); null: no tracker, every return is static (the paper)."""
    current: list[CurrentField] = dc.field(default_factory=list)
    """The water's motion: the sum of these fields (:mod:`pgoa_drake.world.currents`); empty,
    still water (the paper)."""
    auv: AuvConfig = dc.field(default_factory=AuvConfig)
    sonar: SonarConfig = dc.field(default_factory=SonarConfig)
    perception: PerceptionConfig = dc.field(default_factory=PerceptionConfig)
    guidance: LosConfig = dc.field(default_factory=LosConfig)
    navigation: NavigationConfig = dc.field(default_factory=NavigationConfig)
    planner: PlannerConfig = dc.field(default_factory=PgoaPlannerConfig)

    BOUNDS: ClassVar[dict] = {
        "name": lim.Text(), "description": lim.Text(), "seed": lim.SEED,
        "duration": lim.positive(lim.MAX_DURATION, "s"),
        "mission": lim.Each(1, lim.MAX_WAYPOINTS, "waypoints"), "obstacles": lim.Each(0, lim.MAX_OBSTACLES, "obstacles"),
        "moving_obstacles": lim.Each(0, lim.MAX_OBSTACLES, "moving obstacles"),
        "current": lim.Each(0, lim.MAX_CURRENT_FIELDS, "current fields"),
        "random_obstacles": lim.Maybe(lim.Nested()), "tracking": lim.Maybe(lim.Nested())}
    """Field bounds (:mod:`pgoa_drake.limits`); every nested config has its own table."""


# -- loading --------------------------------------------------------------------------
def parse_scenario(text: str, source: str = "<scenario>") -> Scenario:
    """Scenario from YAML text: structure checked with paths, then yaml_load_typed."""
    from pydrake.common.yaml import yaml_load_typed

    try:
        node = yaml_check.compose(text)
        if node is None:
            raise yaml_check.SchemaError("", "the file is empty")
        yaml_check.expanded_size(node, lim.MAX_YAML_NODES)
        yaml_check.check(node, Scenario)
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except yaml_check.SchemaError as e:
        raise ScenarioError(e.field, e.message, source) from None
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:  # drake's own check, a last net
        raise ScenarioError("", str(e).splitlines()[0], source) from None
    try:
        validate_scenario(scenario)
    except ScenarioError as e:
        raise e.with_source(source) from None
    return scenario


def load_scenario(path: str | Path, *, seed: int | None = None,
                  planner: str | None = None) -> Scenario:
    """Read and validate a scenario file; `seed` and `planner` override the file's."""
    path = Path(path)
    try:
        with open(path, "rb") as f:   # at most one byte past the limit: /dev/zero ends too
            data = f.read(lim.MAX_FILE_BYTES + 1)
        if len(data) > lim.MAX_FILE_BYTES:
            raise ScenarioError("", f"larger than {lim.MAX_FILE_BYTES:,} bytes (the scenario file limit)",
                                str(path))
        text = data.decode("utf-8")
    except FileNotFoundError:
        raise ScenarioError("", "no such file", str(path)) from None
    except UnicodeDecodeError as e:
        raise ScenarioError("", f"not UTF-8 text (byte {e.start})", str(path)) from None
    except OSError as e:
        raise ScenarioError("", e.strerror or str(e), str(path)) from None
    scenario = parse_scenario(text, str(path))
    try:
        return with_overrides(scenario, seed=seed, planner=planner)
    except ScenarioError as e:
        raise e.with_source(str(path)) from None


def with_overrides(scenario: Scenario, *, seed: int | None = None,
                   planner: str | None = None, duration: float | None = None) -> Scenario:
    """A copy with the command-line overrides applied (seed also re-seeds the obstacles)."""
    changes = {}
    if seed is not None:
        changes["seed"] = check_seed(seed)
        if scenario.random_obstacles is not None:
            changes["random_obstacles"] = dc.replace(scenario.random_obstacles, seed=None)
    if planner is not None:
        try:
            changes["planner"] = default_planner_config(planner)
        except ValueError as e:
            raise ScenarioError("planner", str(e)) from None
    if duration is not None:
        try:
            Scenario.BOUNDS["duration"].check(duration, "duration")
        except lim.FieldError as e:
            raise ScenarioError(e.field, e.message) from None
        changes["duration"] = float(duration)
    if not changes:
        return scenario
    changed = dc.replace(scenario, **changes)
    if planner is not None or duration is not None:
        validate_scenario(changed)   # the new planner's bounds and the log size
    return changed


def dump_scenario(scenario: Scenario) -> str:
    """YAML text that :func:`parse_scenario` reads back to an equal Scenario."""
    from pydrake.common.yaml import yaml_dump_typed

    return yaml_dump_typed(scenario)


# -- geometry -------------------------------------------------------------------------
def obstacle_polygon(spec: Obstacle) -> shapely.Polygon:
    if isinstance(spec, PolygonObstacle):
        return world_gen.polygon_from_vertices(spec.vertices)
    if isinstance(spec, WallObstacle):
        return world_gen.wall_polygon(spec.points, spec.thickness)
    return world_gen.vortex_polygon(spec.centre, spec.inner_radius, spec.pitch, spec.turns,
                                    spec.thickness, spec.mouth_deg, spec.clockwise)


def resolve_scenario(scenario: Scenario) -> Scenario:
    """Replace the random-obstacle section by the explicit polygons it generates.

    The result has ``random_obstacles = None`` and every generated obstacle written out as
    a :class:`PolygonObstacle`, so ``dump_scenario`` pins the map.
    """
    spec = scenario.random_obstacles
    if spec is None:
        return scenario
    seed = scenario.seed if spec.seed is None else spec.seed
    rng = np.random.default_rng(seed)
    start = scenario.start.position
    target = scenario.mission[0].position
    existing = [obstacle_polygon(o) for o in scenario.obstacles]
    try:
        verts = world_gen.random_convex_field(
            rng, spec.count, spec.size_range, start, target, scenario.world.bounds,
            blocking=spec.blocking, min_gap=spec.min_gap, keep_clear=spec.keep_clear,
            spread=spec.spread, existing=existing)
    except world_gen.GenerationError as e:
        raise ScenarioError("random_obstacles", str(e)) from None
    generated = [PolygonObstacle(vertices=np.round(v, 6).tolist()) for v in verts]
    resolved = dc.replace(scenario, obstacles=list(scenario.obstacles) + generated,
                          random_obstacles=None)
    _check_clear_of_obstacles(resolved)
    return resolved


def scenario_polygons(scenario: Scenario) -> list[shapely.Polygon]:
    """The true obstacle polygons of a scenario (resolving its generator section)."""
    return [obstacle_polygon(o) for o in resolve_scenario(scenario).obstacles]


# -- validation -----------------------------------------------------------------------
def _check_polygon(field: str, poly: shapely.Polygon) -> None:
    if poly.is_empty or poly.convex_hull.area <= 0.0:
        raise ScenarioError(field, "is degenerate (zero area)")
    if not poly.is_valid:
        raise ScenarioError(field, f"is not a simple polygon ({shapely.is_valid_reason(poly)})")
    if poly.area <= 0.0:
        raise ScenarioError(field, "is degenerate (zero area)")


MAX_SEED = lim.MAX_SEED


def check_seed(seed, field: str = "seed", source: str = "<scenario>") -> int:
    """`seed` as an int if it is a valid seed (an integer in [0, 2**63 - 1]: what numpy's
    generators and :func:`pgoa_drake.experiments.families.generate` take), else ScenarioError.
    ``pgoa run --seed``, ``pgoa scenario --seed`` and ``pgoa bench --seeds`` all use this rule."""
    try:
        lim.SEED.check(seed, field)
    except lim.FieldError as e:
        raise ScenarioError(e.field, e.message, source) from None
    return int(seed)


def _vertex_count(ob: Obstacle) -> int:
    if isinstance(ob, PolygonObstacle):
        return len(ob.vertices)
    if isinstance(ob, WallObstacle):
        return len(ob.points)
    return 0


def validate_scenario(s: Scenario) -> None:
    """Raise ScenarioError for the first invalid value (field named by dotted path): every
    field against its bounds (``BOUNDS`` next to each config, :mod:`pgoa_drake.limits`), the
    planner config's own ``validate(scenario)``, then the rules that join fields."""
    try:
        lim.check_fields(s)
        check = getattr(s.planner, "validate", None)
        if check is not None:
            try:
                check(s)
            except lim.FieldError as e:
                raise lim.FieldError(f"planner.{e.field}", e.message) from None
    except ScenarioError:
        raise
    except lim.FieldError as e:
        raise ScenarioError(e.field, e.message) from None
    _check_sizes(s)
    a = s.auv
    for name in ("cruise_speed", "avoidance_speed"):
        if getattr(a, name) > a.max_speed:
            raise ScenarioError(f"auv.{name}", f"exceeds auv.max_speed ({a.max_speed})")
    if isinstance(a.model, RemusModel):
        reason = remus.unflyable_reason(a, a.model)
        if reason is not None:
            raise ScenarioError("auv.model", reason)
    if s.start.speed is not None and s.start.speed > a.max_speed:
        raise ScenarioError("start.speed", f"exceeds auv.max_speed ({a.max_speed:g} m/s), got {s.start.speed:g}")
    if s.perception.safety_distance != a.safety_distance:
        raise ScenarioError("perception.safety_distance",
                            f"must equal auv.safety_distance ({a.safety_distance}), got {s.perception.safety_distance}")
    try:
        s.perception.check(s.sonar)
    except ValueError as e:
        raise ScenarioError("perception", str(e)) from None
    for i, ob in enumerate(s.obstacles):
        field = f"obstacles[{i}]"
        if isinstance(ob, VortexObstacle) and ob.thickness >= ob.pitch:
            raise ScenarioError(f"{field}.thickness", "must be less than pitch (the windings would touch)")
        _check_polygon(field, obstacle_polygon(ob))
    for i, m in enumerate(s.moving_obstacles):
        _check_polygon(f"moving_obstacles[{i}].shape", shapely.Polygon(m.shape))
    r = s.random_obstacles
    if r is not None:
        sr = r.size_range
        if not sr[0] <= sr[1]:
            raise ScenarioError("random_obstacles.size_range", f"must be [min, max] with 0 < min <= max, got {sr}")
        if not r.blocking <= r.count:
            raise ScenarioError("random_obstacles.blocking", f"must be in [0, count], got {r.blocking}")
    _check_clear_of_obstacles(s)


def _check_sizes(s: Scenario) -> None:
    """The world's extent, the obstacle and vertex totals and the log size within their limits."""
    b = s.world.bounds
    if not (b[0] < b[2] and b[1] < b[3]):
        raise ScenarioError("world.bounds", f"must be [xmin, ymin, xmax, ymax] with min < max, got {b}")
    if max(b[2] - b[0], b[3] - b[1]) > lim.MAX_EXTENT:
        raise ScenarioError("world.bounds", f"must be at most {lim.MAX_EXTENT:g} m wide and high, got {b}")
    n = len(s.obstacles) + len(s.moving_obstacles) + (s.random_obstacles.count if s.random_obstacles is not None else 0)
    if n > lim.MAX_OBSTACLES:
        raise ScenarioError("obstacles", f"{n} obstacles (explicit and random) are more than {lim.MAX_OBSTACLES}")
    vertices = sum(_vertex_count(ob) for ob in s.obstacles) + sum(len(m.shape) for m in s.moving_obstacles)
    if vertices > lim.MAX_TOTAL_VERTICES:
        raise ScenarioError("obstacles", f"{vertices} vertices in all are more than {lim.MAX_TOTAL_VERTICES:,}")
    values = s.duration / s.auv.dt * (s.sonar.n_beams + 16)
    if values > lim.MAX_LOGGED_VALUES:
        raise ScenarioError("duration", f"{s.duration:g} s at auv.dt {s.auv.dt:g} s with {s.sonar.n_beams} "
                            f"beams logs {values:.3g} values, more than {lim.MAX_LOGGED_VALUES:,}")


def _check_clear_of_obstacles(s: Scenario) -> None:
    """Start and every waypoint inside the bounds and outside every obstacle (with the AUV disc)."""
    polys = [obstacle_polygon(o) for o in s.obstacles]
    xmin, ymin, xmax, ymax = s.world.bounds
    radius = 0.5 * s.auv.length
    points = [("start.position", s.start.position)] + [
        (f"mission[{i}].position", wp.position) for i, wp in enumerate(s.mission)]
    for field, p in points:
        if not (xmin <= p[0] <= xmax and ymin <= p[1] <= ymax):
            raise ScenarioError(field, f"{p} is outside world.bounds")
        for j, poly in enumerate(polys):
            if shapely.Point(p).distance(poly) <= radius:
                raise ScenarioError(field, f"{p} is inside obstacle {j}")
    _check_moving_start(s, polys)


def _check_moving_start(s: Scenario, polys: list[shapely.Polygon]) -> None:
    """Every moving obstacle starts clear of the static obstacles, of the other moving ones
    and of D_s about the AUV's start (else the episode opens with a collision or an
    unavoidable pass)."""
    start = shapely.Point(s.start.position)
    placed = []
    for i, m in enumerate(s.moving_obstacles):
        field = f"moving_obstacles[{i}]"
        body = MovingBody.of(m).polygon_at(0.0)
        gap = body.distance(start)
        if gap < s.auv.safety_distance:
            raise ScenarioError(field, f"starts {gap:.1f} m from start.position, within auv.safety_distance "
                                f"({s.auv.safety_distance:g} m)")
        for j, other in enumerate(polys):
            if body.intersects(other):
                raise ScenarioError(field, f"starts inside obstacles[{j}]")
        for j, other in enumerate(placed):
            if body.intersects(other):
                raise ScenarioError(field, f"starts inside moving_obstacles[{j}]")
        placed.append(body)
