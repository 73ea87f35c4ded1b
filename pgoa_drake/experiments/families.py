"""Seeded families of trap and clutter scenarios, beyond the paper's three maps.

``generate(kind, seed)`` returns a validated :class:`~pgoa_drake.experiments.scenario.Scenario` with
every obstacle written out (no YAML file needed); the same (kind, seed) gives the same map
on every machine. ``pgoa scenario --kind NAME --seed N`` prints one as YAML and
``pgoa bench --kinds NAME,...`` runs them. Every map is checked before it is returned:
start and targets keep ``clearance`` (D_s + 10 m) from every obstacle, and the known-map
oracle (:mod:`pgoa_drake.experiments.oracle`) finds a D_s-clear route through the whole mission; a draw
that fails is redrawn from the same generator.

Families (the world is the paper's 2000 m x 2000 m; all walls are 10 m thick):

- ``u_trap``: a U of depth 200-600 m and inner width 150-500 m in any orientation, the
  start 250-500 m in front of its mouth (up to 45 deg off its axis), the target behind its base (70 %) or
  inside it near the base (30 %).
- ``c_trap``: a ring wall of radius 150-300 m open over 40-90 deg, the mouth facing any
  way; a ``detect`` target at its centre, then a next target anywhere, often behind the wall.
- ``spiral``: an Archimedean spiral (the paper's vortex) of either handedness with the
  mouth facing any way, 1.1-1.8 turns; a ``detect`` target at its centre, then a next
  target anywhere.
- ``long_wall``: a wall of 600-1500 m across the route, slightly bent, with none, one or two
  gaps of 90-160 m.
- ``gap_barrier``: a barrier across the whole world with one gap of 90-160 m, 200-700 m off
  the straight line.
- ``edge_wall``: a wall of 600-1500 m from near one edge of the world into it, up to 30 deg
  off square, across the route, which crosses it 100-400 m from the edge. Between the
  wall's end and the edge is a gap of -60 to 100 m: from a wall that runs out through the
  edge, through none, to a tight passage (a way round the end that keeps D_s from the wall
  and stays inside the 5 m geofence needs over 30 m, and room to turn). The nearer way
  round is that corner; the sure way out is round the wall's far end.
- ``narrow_gaps``: two barriers across the whole world, 150-250 m apart, each with one gap
  of 55-80 m (between 2 D_s and 2 (D_s + safety_margin)): the first within 30 m of where
  the straight line crosses it, the second 100-250 m further towards the target's side, so
  the way bends between them; in any of four orientations.
- ``cluttered``: a band across the world of hundreds of posts 5-15 m across, placed by a
  cellular automaton on a 70 m grid (the method of the BARN mobile-robot benchmark, scaled
  by about 100), 2 x 2 posts 35 m apart in each occupied cell: neighbouring posts are
  closer than 2 D_s, so runs of them are walls, and the free runs between them are
  corridors, bottlenecks of about 80-110 m and dead ends. (Narrower bottlenecks, down to
  the 50 m = 2 D_s the oracle can pass, are walls here: the AUV turns on a 25 m radius and
  cannot stop, so it can keep D_s through a gap only with room to line up with it, and
  it cannot turn round in a dead end under 2 R_turn + 2 D_s = 100 m wide.)

- ``vessel_head_on``, ``vessel_crossing`` (from either side, 60-120 deg off),
  ``vessel_overtaking`` (a slower vessel ahead), ``vessel_overtaken`` (a faster one from
  astern, converging) and ``vessel_traffic`` (2-5 vessels crossing the route): moving
  vessels in open water, each on a collision course with an AUV that flies straight at
  the target at cruise speed (issue 14); no convex clutter, and the tracker on
  (``tracking:``), for the planners that use tracks.

Every static family also gets 0-5 random convex obstacles (radius 30-80 m) scattered about the
route, kept ``min_gap`` from the structure (about a third of the maps get none).
"""

from __future__ import annotations

import dataclasses as dc
import math
from typing import Callable

import numpy as np
import shapely

from pgoa_drake.config import TrackerConfig
from pgoa_drake.world import generation as world_gen
from pgoa_drake.world.moving import ConstantVelocity, MovingBody, MovingObstacle
from pgoa_drake.experiments.scenario import (PolygonObstacle, Scenario, ScenarioError, StartConfig, VortexObstacle,
                                 WallObstacle, Waypoint, WorldConfig, obstacle_polygon, validate_scenario)

WORLD = (0.0, 0.0, 2000.0, 2000.0)
WALL_THICKNESS = 10.0
DURATION_S = 2400.0
"""Simulated time limit of a family episode [s]: 4800 m at the avoidance speed, 2.4 times
the longest straight route here."""
MAX_DRAWS = 50


class FamilyError(ValueError):
    """No valid map in MAX_DRAWS draws (should not happen for the families here)."""


@dc.dataclass(frozen=True)
class Layout:
    """One draw of a family: obstacles, start and mission, before the clutter and checks."""

    obstacles: list
    start: tuple[float, float]
    psi_deg: float
    mission: list[Waypoint]
    moving: list = dc.field(default_factory=list)
    """MovingObstacle entries (the vessel encounters)."""


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _place(points, angle: float, origin) -> np.ndarray:
    """Rotate `points` (K, 2) by `angle` about the origin, then move them to `origin`."""
    return np.asarray(points, float) @ _rot(angle).T + np.asarray(origin, float)


def _heading_to(start, target) -> float:
    return math.degrees(math.atan2(target[1] - start[1], target[0] - start[0]))


def _inside(p, margin: float = 60.0) -> bool:
    return WORLD[0] + margin <= p[0] <= WORLD[2] - margin and WORLD[1] + margin <= p[1] <= WORLD[3] - margin


def _xy(p) -> tuple[float, float]:
    return (round(float(p[0]), 3), round(float(p[1]), 3))


def _wall(points) -> WallObstacle:
    return WallObstacle(points=[list(_xy(p)) for p in points], thickness=WALL_THICKNESS)


# -- the families ---------------------------------------------------------------------------------
def u_trap(rng: np.random.Generator) -> Layout:
    depth, width = rng.uniform(200.0, 600.0), rng.uniform(150.0, 500.0)
    # In the U's own frame the base runs along x = 0 and the arms to x = depth (the mouth).
    half = 0.5 * (width + WALL_THICKNESS)
    frame = np.array([[depth, half], [0.0, half], [0.0, -half], [depth, -half]])
    angle = rng.uniform(0.0, 2.0 * math.pi)
    centre = np.array([1000.0, 1000.0]) + rng.uniform(-150.0, 150.0, 2)
    shift = np.array([0.5 * depth, 0.0])
    wall = _place(frame - shift, angle, centre)
    if rng.uniform() < 0.7:   # behind the base
        target_frame = np.array([-rng.uniform(150.0, 350.0), rng.uniform(-0.3, 0.3) * width])
    else:                     # inside, near the base
        target_frame = np.array([rng.uniform(60.0, min(150.0, 0.5 * depth)), rng.uniform(-0.25, 0.25) * width])
    # The start in front of the mouth, 250-500 m beyond it, off the U's axis by up to 45 deg.
    bearing = rng.uniform(-math.radians(45.0), math.radians(45.0))
    reach = depth + rng.uniform(250.0, 500.0)
    start_frame = np.array([reach * math.cos(bearing), reach * math.sin(bearing)])
    target, start = _place([target_frame - shift], angle, centre)[0], _place([start_frame - shift], angle, centre)[0]
    return Layout([_wall(wall)], _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))])


def _next_target(rng: np.random.Generator, centre, radius: float, behind) -> np.ndarray:
    """A second target 400-900 m from `centre`: behind the wall (opposite `behind`) half the
    time, else anywhere; inside the world."""
    for _ in range(200):
        if rng.uniform() < 0.5:
            direction = behind + rng.uniform(-0.6, 0.6)
        else:
            direction = rng.uniform(0.0, 2.0 * math.pi)
        p = np.asarray(centre) + rng.uniform(radius + 250.0, radius + 700.0) * np.array(
            [math.cos(direction), math.sin(direction)])
        if _inside(p):
            return p
    return np.asarray(centre) + np.array([radius + 250.0, 0.0])


def _start_near(rng: np.random.Generator, centre, radius: float) -> np.ndarray:
    for _ in range(200):
        direction = rng.uniform(0.0, 2.0 * math.pi)
        p = np.asarray(centre) + rng.uniform(radius + 150.0, radius + 450.0) * np.array(
            [math.cos(direction), math.sin(direction)])
        if _inside(p):
            return p
    return np.asarray(centre) - np.array([radius + 150.0, 0.0])


def c_trap(rng: np.random.Generator) -> Layout:
    radius = rng.uniform(150.0, 300.0)
    mouth = math.radians(rng.uniform(40.0, 90.0))
    facing = rng.uniform(0.0, 2.0 * math.pi)
    centre = np.array([1000.0, 1000.0]) + rng.uniform(-200.0, 200.0, 2)
    theta = np.linspace(facing + 0.5 * mouth, facing + 2.0 * math.pi - 0.5 * mouth,
                        max(12, int(math.degrees(2 * math.pi - mouth) / 6.0)))
    ring = centre + radius * np.column_stack([np.cos(theta), np.sin(theta)])
    start = _start_near(rng, centre, radius)
    after = _next_target(rng, centre, radius, facing + math.pi)
    mission = [Waypoint(list(_xy(centre)), mode="detect"), Waypoint(list(_xy(after)))]
    return Layout([_wall(ring)], _xy(start), _heading_to(start, centre), mission)


def spiral(rng: np.random.Generator) -> Layout:
    inner, pitch = rng.uniform(50.0, 80.0), rng.uniform(100.0, 140.0)
    turns = rng.uniform(1.1, 1.8)
    mouth_deg = rng.uniform(0.0, 360.0)
    centre = np.array([1000.0, 1000.0]) + rng.uniform(-200.0, 200.0, 2)
    vortex = VortexObstacle(centre=list(_xy(centre)), inner_radius=round(inner, 3), pitch=round(pitch, 3),
                            turns=round(turns, 3), thickness=WALL_THICKNESS, mouth_deg=round(mouth_deg, 3),
                            clockwise=bool(rng.uniform() < 0.5))
    outer = inner + pitch * turns
    start = _start_near(rng, centre, outer)
    after = _next_target(rng, centre, outer, math.radians(mouth_deg) + math.pi)
    mission = [Waypoint(list(_xy(centre)), mode="detect"), Waypoint(list(_xy(after)))]
    return Layout([vortex], _xy(start), _heading_to(start, centre), mission)


def _route_frame(rng: np.random.Generator, length: float):
    """A start and target `length` apart across the world's middle, in any direction:
    (start, target, unit along, unit across)."""
    angle = rng.uniform(0.0, 2.0 * math.pi)
    along = np.array([math.cos(angle), math.sin(angle)])
    across = np.array([-along[1], along[0]])
    mid = np.array([1000.0, 1000.0]) + rng.uniform(-100.0, 100.0, 2)
    return mid - 0.5 * length * along, mid + 0.5 * length * along, along, across


def long_wall(rng: np.random.Generator) -> Layout:
    start, target, along, across = _route_frame(rng, rng.uniform(1300.0, 1700.0))
    length = rng.uniform(600.0, 1500.0)
    crossing = rng.uniform(-0.4, 0.4) * length       # where the route meets the wall, from its middle
    at = start + rng.uniform(0.4, 0.6) * (target - start)
    bend = rng.uniform(-0.15, 0.15) * length         # the wall's middle pushed along the route
    s = np.array([-0.5, 0.0, 0.5]) * length - crossing
    line = at + s[:, None] * across + np.array([0.0, bend, 0.0])[:, None] * along
    dense = np.concatenate([np.linspace(line[0], line[1], 8, endpoint=False), np.linspace(line[1], line[2], 9)])
    n_gaps = int(rng.choice([0, 1, 2], p=[0.4, 0.35, 0.25]))
    walls = _split_with_gaps(rng, dense, n_gaps)
    return Layout(walls, _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))])


def _split_with_gaps(rng: np.random.Generator, line: np.ndarray, n_gaps: int, centres=None,
                     widths: tuple[float, float] = (90.0, 160.0)) -> list:
    """The polyline `line` as walls, with `n_gaps` gaps cut out (at the given arc-length
    `centres`, else at random ones at least 150 m from the ends), each a draw from `widths`
    [m] wide between the walls' (flat) ends."""
    seg = np.hypot(*np.diff(line, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(s[-1])
    if centres is None:
        centres = sorted(rng.uniform(150.0, total - 150.0, n_gaps))
    cuts = []
    for c in centres:
        w = rng.uniform(*widths)
        cuts.append((c - 0.5 * w, c + 0.5 * w))
    pieces, lo = [], 0.0
    for a, b in sorted(cuts) + [(total, total)]:
        if a - lo > 20.0:
            grid = np.concatenate([[lo], s[(s > lo) & (s < a)], [a]])
            pieces.append(_wall(np.column_stack([np.interp(grid, s, line[:, 0]), np.interp(grid, s, line[:, 1])])))
        lo = max(lo, b)
    return pieces


def gap_barrier(rng: np.random.Generator) -> Layout:
    vertical = rng.uniform() < 0.5
    flip = rng.uniform() < 0.5
    y = rng.uniform(850.0, 1150.0)
    tilt = rng.uniform(-120.0, 120.0)
    line = np.array([[WORLD[0], y - tilt], [WORLD[2], y + tilt]])
    xs = rng.uniform(600.0, 1400.0)
    start, target = np.array([xs, 200.0]), np.array([xs + rng.uniform(-300.0, 300.0), 1800.0])
    # The straight line meets the barrier near x = xs; the gap is 200-700 m to one side.
    offset = rng.choice([-1.0, 1.0]) * rng.uniform(200.0, 700.0)
    gap_x = float(np.clip(xs + offset, 150.0, 1850.0))
    total = float(np.hypot(*(line[1] - line[0])))
    walls = _split_with_gaps(rng, line, 1, centres=[gap_x / (WORLD[2] - WORLD[0]) * total])

    def orient(p):
        p = np.asarray(p, float)
        q = p[::-1] if vertical else p
        return np.array([q[0], 2000.0 - q[1]]) if flip else q

    walls = [_wall([orient(p) for p in w.points]) for w in walls]
    start, target = orient(start), orient(target)
    return Layout(walls, _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))])


EDGE_GAPS = (-60.0, 100.0)
"""The gap between an ``edge_wall``'s end and the world's edge [m]; below 0 the wall runs
out through the edge."""
EDGE_CROSSING = (100.0, 400.0)
"""How far from the world's edge the straight line crosses an ``edge_wall`` [m]: nearer the
closed end than the open one (the wall is at least 600 m long), so the end a route over an
unknown map tries first is the dead end against the edge."""


def edge_wall(rng: np.random.Generator) -> Layout:
    # In the frame of the chosen edge: the edge along y = 0, the world at y > 0, the wall up
    # from the edge at x = 0 (slightly bent), the start and the target on either side of it.
    length = rng.uniform(600.0, 1500.0)
    bend = rng.uniform(-0.1, 0.1) * length
    tilt = math.radians(rng.uniform(-30.0, 30.0))
    s = np.linspace(0.0, length, 9)
    line = np.column_stack([bend * np.sin(s / length * math.pi), s]) @ _rot(tilt).T
    line[:, 1] += rng.uniform(*EDGE_GAPS) + 0.5 * WALL_THICKNESS
    cross = rng.uniform(*EDGE_CROSSING)
    offsets = rng.uniform(300.0, 700.0, 2)
    start = np.array([-offsets[0], cross + rng.uniform(-100.0, 100.0)])
    target = np.array([offsets[1], cross + rng.uniform(-100.0, 100.0)])
    start[1], target[1] = (max(80.0, y) for y in (start[1], target[1]))
    # Which edge, where along it, and which side the start is on.
    edge = int(rng.integers(4))
    mirror = rng.uniform() < 0.5
    at = rng.uniform(800.0, 1200.0)

    def place(p):
        p = np.asarray(p, float) * np.array([-1.0 if mirror else 1.0, 1.0])
        x, y = at + p[..., 0], p[..., 1]
        side = WORLD[2] - WORLD[0]
        return np.stack([(x, y), (side - y, x), (side - x, side - y), (y, side - x)][edge], axis=-1)

    wall = _wall(place(line))
    start, target = place(start), place(target)
    return Layout([wall], _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))])


NARROW_GAP_WIDTHS = (55.0, 80.0)
"""Clear gap widths of ``narrow_gaps`` [m]: wider than 2 D_s = 50 m, so a D_s-clear way exists,
and narrower than 2 (D_s + safety_margin) = 80 m, so all the way through the Eq 22 safety
term pushes from both sides."""


def narrow_gaps(rng: np.random.Generator) -> Layout:
    # Two barriers across the world, 150-250 m apart, each with one narrow gap: the first
    # within 30 m of where the straight line crosses it, the second 100-250 m further
    # towards the target's side, so the way bends in the corridor between them. A test of
    # threading, not of exploring: a gap off the straight line is found by going along
    # the wall, and which end to try first is gap_barrier's question.
    y0 = rng.uniform(700.0, 900.0)
    y1 = y0 + rng.uniform(150.0, 250.0)
    tilt = rng.uniform(-60.0, 60.0)
    xs = rng.uniform(500.0, 1500.0)
    sign = 1.0 if xs < 1000.0 else -1.0
    target_x = xs + sign * rng.uniform(100.0, 500.0)
    first = xs + (target_x - xs) * (y0 - 200.0) / 1600.0 + rng.uniform(-30.0, 30.0)
    second = first + sign * rng.uniform(100.0, 250.0)
    walls = []
    for y, gap_x in ((y0, first), (y1, second)):
        line = np.array([[WORLD[0], y - tilt], [WORLD[2], y + tilt]])
        total = float(np.hypot(*(line[1] - line[0])))
        walls += _split_with_gaps(rng, line, 1, centres=[gap_x / (WORLD[2] - WORLD[0]) * total],
                                  widths=NARROW_GAP_WIDTHS)
    start, target = np.array([xs, 200.0]), np.array([target_x, 1800.0])
    turn = int(rng.integers(4))                 # the same map a quarter turn round the centre
    centre = np.array([1000.0, 1000.0])
    walls = [_wall(_place(np.asarray(w.points) - centre, turn * 0.5 * math.pi, centre)) for w in walls]
    start, target = (_place([p - centre], turn * 0.5 * math.pi, centre)[0] for p in (start, target))
    return Layout(walls, _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))])


def cluttered(rng: np.random.Generator) -> Layout:
    cell, nx, ny = 70.0, 28, 14              # a 1960 m x 980 m band across the world
    occupied = rng.uniform(size=(nx, ny)) < 0.5
    for _ in range(2):                       # cellular automaton smoothing (the 4-5 cave rule)
        padded = np.pad(occupied, 1)
        neighbours = sum(np.roll(np.roll(padded, i, 0), j, 1) for i in (-1, 0, 1) for j in (-1, 0, 1)
                         if (i, j) != (0, 0))[1:-1, 1:-1]
        occupied = (neighbours >= 5) | (occupied & (neighbours >= 4))
    origin = np.array([rng.uniform(0.0, 40.0), rng.uniform(480.0, 560.0)])
    posts = []
    # Each occupied cell holds 2 x 2 posts 35 m apart (closer than 2 D_s: a wall); between
    # the posts of two occupied cells one free cell apart there are 70 + 35 m less the
    # posts and their jitter: a bottleneck of about 80-110 m.
    sub = np.array([[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]) * cell
    for i, j in zip(*np.nonzero(occupied)):
        for offset in sub:
            centre = origin + np.array([i, j]) * cell + offset + rng.uniform(-4.0, 4.0, 2)
            radius = 0.5 * rng.uniform(5.0, 15.0)
            posts.append(PolygonObstacle(vertices=np.round(
                world_gen.random_convex_polygon(rng, centre, radius, 8), 3).tolist()))
    xs = rng.uniform(300.0, 1700.0, 2)
    start, target = np.array([xs[0], rng.uniform(150.0, 300.0)]), np.array([xs[1], rng.uniform(1700.0, 1850.0)])
    if rng.uniform() < 0.5:
        start, target = target, start
    return Layout(posts, _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))])


# -- vessel encounters (issue 14) -----------------------------------------------------------------
VESSEL_LENGTHS = (5.0, 60.0)
"""Length of a generated vessel [m]; its beam is 20-35 % of it."""
VESSEL_SPEEDS = (0.5, 2.0)
"""Speed of a generated vessel [m/s]: up to the AUV's avoidance speed."""
OVERTAKING_SPEEDS = (4.0, 5.0)
"""Speed of the vessel that overtakes the AUV [m/s]: above its 3.5 m/s cruise, the only
kind above VESSEL_SPEEDS (a 2 m/s vessel cannot catch it)."""
ENCOUNTER_AT = (400.0, 900.0)
"""How far along the route [m] the AUV would meet the vessel, flying straight at cruise speed."""
CRUISE = 3.5
"""The AUV's cruise speed the encounters are timed for [m/s] (AuvConfig's default)."""


def _hull(rng: np.random.Generator) -> list[list[float]]:
    """A vessel outline with a pointed bow along +x, 5-60 m long."""
    length = rng.uniform(*VESSEL_LENGTHS)
    beam = length * rng.uniform(0.2, 0.35)
    a, b = 0.5 * length, 0.5 * beam
    return [[round(x, 3), round(y, 3)] for x, y in ((-a, -b), (a - b, -b), (a, 0.0), (a - b, b), (-a, b))]


def _on_course(rng: np.random.Generator, meet, direction: float, speed: float, t_meet: float) -> MovingObstacle:
    """A vessel heading `direction` [rad] at `speed` that is at `meet` (jittered by up to
    2 m) at `t_meet` [s]: on a collision course with an AUV that is there then."""
    meet = np.asarray(meet, float) + rng.uniform(-2.0, 2.0, 2)
    start = meet - speed * t_meet * np.array([math.cos(direction), math.sin(direction)])
    return MovingObstacle(shape=_hull(rng), motion=ConstantVelocity(
        list(_xy(start)), round(math.degrees(direction), 3), round(speed, 3)))


def _encounter(rng: np.random.Generator, vessels) -> Layout:
    """A route across the world and the vessels `vessels(rng, start, along, t_meet, meet)`
    returns, the first meeting ENCOUNTER_AT along it."""
    start, target, along, _ = _route_frame(rng, rng.uniform(1300.0, 1700.0))
    d = rng.uniform(*ENCOUNTER_AT)
    heading = math.atan2(along[1], along[0])
    moving = vessels(rng, start, heading, d / CRUISE, start + d * along)
    return Layout([], _xy(start), _heading_to(start, target), [Waypoint(list(_xy(target)))], moving)


def vessel_head_on(rng: np.random.Generator) -> Layout:
    return _encounter(rng, lambda rng, s, h, t, m: [
        _on_course(rng, m, h + math.pi + math.radians(rng.uniform(-5.0, 5.0)), rng.uniform(*VESSEL_SPEEDS), t)])


def vessel_crossing(rng: np.random.Generator) -> Layout:
    # From starboard (the vessel heads to the AUV's port side) or from port, 60-120 deg off.
    side = rng.choice([1.0, -1.0])
    return _encounter(rng, lambda rng, s, h, t, m: [
        _on_course(rng, m, h + side * math.radians(rng.uniform(60.0, 120.0)), rng.uniform(*VESSEL_SPEEDS), t)])


def vessel_overtaking(rng: np.random.Generator) -> Layout:
    # The AUV overtakes a slower vessel ahead on (nearly) the same course.
    return _encounter(rng, lambda rng, s, h, t, m: [
        _on_course(rng, m, h + math.radians(rng.uniform(-5.0, 5.0)), rng.uniform(*VESSEL_SPEEDS), t)])


def vessel_overtaken(rng: np.random.Generator) -> Layout:
    # A faster vessel from astern, converging by 5-20 deg from either side, catches the AUV.
    side = rng.choice([1.0, -1.0])
    return _encounter(rng, lambda rng, s, h, t, m: [
        _on_course(rng, m, h + side * math.radians(rng.uniform(5.0, 20.0)), rng.uniform(*OVERTAKING_SPEEDS), t)])


def _crossing(rng: np.random.Generator, meet, heading: float, along_route: float) -> MovingObstacle:
    """A vessel crossing a route of direction `heading` [rad] from either side, 45-135 deg
    off it, on a collision course with an AUV that flies `along_route` [m] to `meet` at
    cruise speed."""
    side = rng.choice([1.0, -1.0])
    return _on_course(rng, meet, heading + side * math.radians(rng.uniform(45.0, 135.0)),
                      rng.uniform(*VESSEL_SPEEDS), along_route / CRUISE)


def vessel_traffic(rng: np.random.Generator) -> Layout:
    # 2-5 vessels crossing the route from either side, met 200-1200 m along it.
    def vessels(rng, start, h, _t, _m):
        along = np.array([math.cos(h), math.sin(h)])
        return [_crossing(rng, start + d * along, h, d)
                for d in np.sort(rng.uniform(200.0, 1200.0, int(rng.integers(2, 6))))]
    return _encounter(rng, vessels)


TRAFFIC_FROM = 200.0
"""Traffic (:func:`traffic`) crosses the route no nearer its start than this [m]..."""
TRAFFIC_BEFORE_END = 100.0
"""... and no nearer its last target than this [m]."""
TRAFFIC_CLEARANCE = 10.0
"""How far a traffic vessel's whole track in the world stays from every static obstacle,
beyond the vessel's own radius [m]: vessels sail round islands, not through them."""
TRAFFIC_ATTEMPTS = 30
"""Draws per traffic vessel before it is left out (a map may have no room for it)."""


def _route(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """The straight legs start -> each target: (K + 1, 2) corners and (K + 1,) distance along."""
    corners = np.array([scenario.start.position] + [w.position for w in scenario.mission], float)
    return corners, np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(corners, axis=0).T))])


def _track_in_world(body: MovingBody, bounds, duration: float) -> shapely.LineString:
    """Where a constant-velocity `body` goes from t = 0 until it leaves `bounds` or the
    episode ends."""
    x0, y0, h = body.poses(np.zeros(1))[0]
    speed = body.top_speed
    exits = [duration]
    for v, lo, hi, p in ((speed * math.cos(h), bounds[0], bounds[2], x0), (speed * math.sin(h), bounds[1], bounds[3], y0)):
        if abs(v) > 1e-12:
            exits.append(max((hi - p) / v, (lo - p) / v))
    t = max(min(exits), 0.0)
    return shapely.LineString([(x0, y0), tuple(body.poses(np.array([t]))[0, :2])])


def traffic(scenario: Scenario, max_vessels: int, rng: np.random.Generator) -> list[MovingObstacle]:
    """1 to `max_vessels` vessels (how many drawn from `rng`) crossing the straight legs of
    `scenario`'s mission (a resolved scenario: its obstacles written out), each as in
    ``vessel_traffic``: 5-60 m long, 0.5-2 m/s, 45-135 deg off the leg, on a collision
    course with an AUV flying the legs at cruise speed, met TRAFFIC_FROM along the route to
    TRAFFIC_BEFORE_END before its end. A vessel is kept only if it starts in the world,
    D_s + TRAFFIC_CLEARANCE from the AUV's start and TRAFFIC_CLEARANCE from every vessel
    already there (the scenario's own moving obstacles and those placed before it), and its
    track stays TRAFFIC_CLEARANCE clear of every static obstacle while it is in the world;
    each gets TRAFFIC_ATTEMPTS draws, so a crowded map gets fewer vessels."""
    corners, dist = _route(scenario)
    if dist[-1] - TRAFFIC_BEFORE_END <= TRAFFIC_FROM:
        return []
    polys = [obstacle_polygon(o) for o in scenario.obstacles]
    statics = shapely.union_all(polys) if polys else shapely.Polygon()
    bounds = scenario.world.bounds
    start = shapely.Point(scenario.start.position)
    keep_off_start = scenario.auv.safety_distance + TRAFFIC_CLEARANCE
    placed = []
    bodies = [MovingBody.of(m).polygon_at(0.0) for m in scenario.moving_obstacles]
    for _ in range(int(rng.integers(1, max_vessels + 1))):
        for _ in range(TRAFFIC_ATTEMPTS):
            d = rng.uniform(TRAFFIC_FROM, dist[-1] - TRAFFIC_BEFORE_END)
            leg = min(int(np.searchsorted(dist, d, side="right")) - 1, len(corners) - 2)
            a, b = corners[leg], corners[leg + 1]
            heading = math.atan2(b[1] - a[1], b[0] - a[0])
            vessel = _crossing(rng, a + (d - dist[leg]) / (dist[leg + 1] - dist[leg]) * (b - a), heading, d)
            body = MovingBody.of(vessel)
            hull = body.polygon_at(0.0)
            x0, y0 = body.poses(np.zeros(1))[0, :2]
            if not (bounds[0] <= x0 <= bounds[2] and bounds[1] <= y0 <= bounds[3]):
                continue
            if hull.distance(start) < keep_off_start or any(hull.distance(o) < TRAFFIC_CLEARANCE for o in bodies):
                continue
            track = _track_in_world(body, bounds, scenario.duration)
            if not statics.is_empty and track.distance(statics) < body.radius + TRAFFIC_CLEARANCE:
                continue
            placed.append(vessel)
            bodies.append(hull)
            break
    return placed


HEAD_ON = {"wall": [[540.0, 700.0], [550.0, 700.0], [550.0, 1300.0], [540.0, 1300.0]],
           "block": [[540.0, 950.0], [640.0, 950.0], [640.0, 1050.0], [540.0, 1050.0]]}
"""A 600 m wall and a 100 m block across the way of :func:`head_on`, near face 40 m ahead."""


def head_on(obstacle: str, duration: float = 40.0) -> Scenario:
    """The emergency case of issue 12: at cruise speed straight at a wall or a 100 m block
    (`obstacle`: a key of HEAD_ON) first seen 40 m ahead. A full turn at R_turn = 25 m
    reaches 25 m forward, so 15 m is the most any planner can keep."""
    if obstacle not in HEAD_ON:
        raise ValueError(f"unknown head-on obstacle '{obstacle}' (known: {', '.join(HEAD_ON)})")
    return dc.replace(Scenario(), name=f"head_on_{obstacle}", duration=duration,
                      start=StartConfig(position=[500.0, 1000.0], psi_deg=0.0),
                      mission=[Waypoint([1500.0, 1000.0])], obstacles=[PolygonObstacle(vertices=HEAD_ON[obstacle])])


FAMILIES: dict[str, Callable[[np.random.Generator], Layout]] = {
    "u_trap": u_trap, "c_trap": c_trap, "spiral": spiral, "long_wall": long_wall,
    "gap_barrier": gap_barrier, "edge_wall": edge_wall, "cluttered": cluttered, "narrow_gaps": narrow_gaps,
    "vessel_head_on": vessel_head_on, "vessel_crossing": vessel_crossing, "vessel_overtaking": vessel_overtaking,
    "vessel_overtaken": vessel_overtaken, "vessel_traffic": vessel_traffic,
}
"""Family name -> its generator."""
ENCOUNTERS = ("vessel_head_on", "vessel_crossing", "vessel_overtaking", "vessel_overtaken", "vessel_traffic")
"""The families of moving vessels in open water (no convex clutter)."""
CLUTTER_COUNTS = (0, 0, 1, 2, 3, 5)
"""How many random convex obstacles a map gets: one of these, uniformly."""


# -- building and checking a map ----------------------------------------------------------------------
def _with_clutter(rng: np.random.Generator, layout: Layout, clearance: float) -> list:
    count = int(rng.choice(CLUTTER_COUNTS))
    if not count:
        return list(layout.obstacles)
    existing = [obstacle_polygon(o) for o in layout.obstacles]
    points = [layout.start] + [tuple(w.position) for w in layout.mission]
    existing += [shapely.Point(p).buffer(clearance + 60.0) for p in points]
    target = layout.mission[-1].position
    for n in range(count, 0, -1):   # fewer if the map has no room for them all
        try:
            verts = world_gen.random_convex_field(
                rng, n, (30.0, 80.0), layout.start, target, WORLD, blocking=0, min_gap=50.0,
                keep_clear=clearance, spread=500.0, existing=existing, max_attempts=400)
        except world_gen.GenerationError:
            continue
        return list(layout.obstacles) + [PolygonObstacle(vertices=np.round(v, 3).tolist()) for v in verts]
    return list(layout.obstacles)


def check_map(scenario: Scenario, clearance: float) -> str | None:
    """Why `scenario` is not a valid family map (None if it is): start and targets inside
    the world and `clearance` from every obstacle, every vessel starting inside the world,
    and a D_s-clear route through the mission on the known map."""
    from pgoa_drake.experiments.oracle import scenario_oracle

    polys = [obstacle_polygon(o) for o in scenario.obstacles]
    union = shapely.union_all(polys) if polys else shapely.Polygon()
    points = [("start", scenario.start.position)] + [
        (f"mission[{i}]", w.position) for i, w in enumerate(scenario.mission)]
    for name, p in points:
        if not _inside(p, 20.0):
            return f"{name} {p} is outside the world"
        if polys and union.distance(shapely.Point(p)) < clearance:
            return f"{name} {p} is within {clearance:g} m of an obstacle"
    for i, m in enumerate(scenario.moving_obstacles):
        if not _inside(MovingBody.of(m).poses(0.0)[0], 0.0):
            return f"moving_obstacles[{i}] starts outside the world"
    try:
        scenario_oracle(scenario, polys)
    except ValueError as e:
        return f"no D_s-clear route: {e}"
    return None


def generate(kind: str, seed: int, *, clutter: bool = True) -> Scenario:
    """The (validated, checked) map of family `kind` for `seed`; the seed also seeds the
    sonar noise. ValueError for an unknown kind."""
    if kind not in FAMILIES:
        raise ValueError(f"unknown scenario family '{kind}' (known: {', '.join(FAMILIES)})")
    if not 0 <= int(seed) < 2**63:
        raise ValueError(f"seed must be in [0, 2**63 - 1], got {seed}")
    rng = np.random.default_rng([int(seed), sum(map(ord, kind))])
    base = Scenario()
    clearance = base.auv.safety_distance + 10.0
    reason = "no draw"
    for _ in range(MAX_DRAWS):
        layout = FAMILIES[kind](rng)
        mixed = clutter and kind not in ENCOUNTERS
        obstacles = _with_clutter(rng, layout, clearance) if mixed else list(layout.obstacles)
        scenario = dc.replace(
            base, name=f"{kind}_{seed}", description=f"scenario family {kind}, seed {seed}", seed=int(seed),
            duration=DURATION_S, world=WorldConfig(list(WORLD)),
            start=StartConfig(position=list(layout.start), psi_deg=round(layout.psi_deg, 3)),
            mission=layout.mission, obstacles=obstacles, moving_obstacles=list(layout.moving),
            tracking=TrackerConfig() if kind in ENCOUNTERS else None)
        try:
            validate_scenario(scenario)
        except ScenarioError as e:
            reason = str(e)
            continue
        reason = check_map(scenario, clearance)
        if reason is None:
            return scenario
    raise FamilyError(f"{kind} seed {seed}: no valid map in {MAX_DRAWS} draws (last: {reason})")
