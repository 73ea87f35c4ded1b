"""Every bound on the inputs, in one place (listed in docs/input_limits.md).

Sizes and magnitudes that would exhaust memory or time (file size, YAML nodes after alias
expansion, obstacles, vertices, beams, steps, grid cells) are the constants below. Each
config dataclass (:mod:`pgoa_drake.config`, :mod:`pgoa_drake.experiments.scenario`, every planner's
config) has a ``BOUNDS`` table next to its fields, field name -> :class:`Range`,
:class:`OneOf`, :class:`Items`, ...; :func:`check_fields` checks a config and everything
nested in it against those tables when a scenario loads, and a config may add a
``validate(scenario)`` method for the rules that join fields or need the vehicle. A broken
bound is a :class:`FieldError` naming the dotted field. Imports nothing from the package.
"""

from __future__ import annotations

import dataclasses as dc
import math

MAX_FILE_BYTES = 1_000_000
"""A scenario file larger than this is refused before it is parsed [bytes]."""
MAX_YAML_NODES = 200_000
"""YAML nodes (scalars, lists, mappings) a scenario may have once its aliases are expanded."""
MAX_OBSTACLES = 1_000
"""Obstacles in a scenario, explicit and random together."""
MAX_CURRENT_FIELDS = 100
"""Current fields listed in a scenario."""
MAX_POLYGON_VERTICES = 10_000
"""Vertices of one polygon obstacle, points of one wall."""
MAX_TOTAL_VERTICES = 100_000
"""Vertices and wall points over every obstacle of a scenario."""
MAX_WAYPOINTS = 1_000
"""Waypoints of a mission."""
MAX_RANDOM_OBSTACLES = 200
"""``random_obstacles.count``."""
MIN_BEAMS, MAX_BEAMS = 3, 1024
"""``sonar.n_beams``: a fan needs a left, a middle and a right beam."""
MAX_VORTEX_TURNS = 20.0
"""Turns of a vortex wall (90 centre-line points a turn)."""
MAX_COORD = 1e6
"""The largest absolute x or y of every position, vertex and bound [m]."""
MAX_EXTENT = 20_000.0
"""Width and height of world.bounds [m]."""
MAX_DISTANCE = MAX_EXTENT
"""Every length, radius, distance and thickness [m]: none is longer than the largest world."""
MAX_SPEED = 50.0
"""Every speed, and each component of a uniform current [m/s]."""
MIN_DT, MAX_DT = 1e-3, 1.0
"""``auv.dt``, the plant step [s]."""
MIN_PERIOD, MAX_PERIOD = 1e-3, 600.0
"""Sonar ping and planner replan periods [s]."""
MAX_DURATION = 86_400.0
"""Simulated time limit of an episode [s] (a day)."""
MAX_TIME = MAX_DURATION
"""Every hold, window and memory time of a planner [s]."""
MAX_LOGGED_VALUES = 30_000_000
"""duration / dt x (n_beams + 16): the values an episode logs (8 bytes each, 240 MB)."""
MAX_GRID_CELLS = 4_000_000
"""Cells of a route planner's occupancy grid over world.bounds (2000 x 2000)."""
MAX_PSO_EVALUATIONS = 100_000
"""PSO swarm_size x iterations: fitness evaluations per replan (default 900)."""
MAX_WEIGHT = 1e6
"""Every cost weight and gain (dimensionless unless stated)."""
MAX_SEED = 2**63 - 1
"""Seeds are in [0, MAX_SEED]: what numpy's generators and scenario_families take."""
MAX_BENCH_SEEDS = 100_000
"""Seeds in one ``pgoa bench --seeds`` list (for bench.parse_seeds to enforce)."""
MAX_TEXT = 10_000
"""Characters of a scenario's name or description."""


class FieldError(ValueError):
    """A value out of its bounds; ``field`` is the dotted path, ``message`` what is wrong."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}" if field else message)
        self.field, self.message = field, message


def show(value, width: int = 60) -> str:
    """`value` for a one-line message: strings quoted, long values cut to `width` characters."""
    text = repr(value) if isinstance(value, str) else str(value)
    text = " ".join(text.split())
    return text if len(text) <= width else text[: width - 3] + "..."


def _num(x) -> str:
    return "2**63 - 1" if x == MAX_SEED else f"{x:g}"


@dc.dataclass(frozen=True)
class Range:
    """A number in [lo, hi] (lo excluded if `lo_open`), in `unit`; `integer`: an int."""

    lo: float
    hi: float
    unit: str = ""
    lo_open: bool = False
    integer: bool = False

    def __str__(self) -> str:
        kind = "an integer " if self.integer else ""
        unit = f" {self.unit}" if self.unit else ""
        return f"{kind}{'>' if self.lo_open else '>='} {_num(self.lo)} and <= {_num(self.hi)}{unit}"

    def check(self, value, field: str) -> None:
        if isinstance(value, bool) or not isinstance(value, int if self.integer else (int, float)):
            raise FieldError(field, f"must be {'an integer' if self.integer else 'a number'}, got {show(value)}")
        if not math.isfinite(value):
            raise FieldError(field, f"must be finite, got {show(value)}")
        above = value > self.lo if self.lo_open else value >= self.lo
        if not (above and value <= self.hi):
            raise FieldError(field, f"must be {self}, got {show(value)}")


def positive(hi: float, unit: str = "") -> Range:
    """(0, hi] in `unit`."""
    return Range(0.0, hi, unit, lo_open=True)


def at_least(lo: float, hi: float, unit: str = "") -> Range:
    """[lo, hi] in `unit`."""
    return Range(lo, hi, unit)


def count(lo: int, hi: int) -> Range:
    """An integer in [lo, hi]."""
    return Range(lo, hi, integer=True)


@dc.dataclass(frozen=True)
class OneOf:
    """One of the given strings."""

    options: tuple

    def __str__(self) -> str:
        return "one of " + ", ".join(self.options)

    def check(self, value, field: str) -> None:
        if value not in self.options or not isinstance(value, str):
            raise FieldError(field, f"must be {self}, got {show(value)}")


@dc.dataclass(frozen=True)
class Flag:
    """true or false."""

    def __str__(self) -> str:
        return "true or false"

    def check(self, value, field: str) -> None:
        if not isinstance(value, bool):
            raise FieldError(field, f"must be true or false, got {show(value)}")


@dc.dataclass(frozen=True)
class Text:
    """A string of at most `max_len` characters."""

    max_len: int = MAX_TEXT

    def __str__(self) -> str:
        return f"a string of at most {self.max_len} characters"

    def check(self, value, field: str) -> None:
        if not isinstance(value, str) or len(value) > self.max_len:
            raise FieldError(field, f"must be {self}, got {show(value)}")


@dc.dataclass(frozen=True)
class Maybe:
    """null (unset), or a value within `bound`."""

    bound: object

    def __str__(self) -> str:
        return f"null or {self.bound}"

    def check(self, value, field: str) -> None:
        if value is not None:
            self.bound.check(value, field)


@dc.dataclass(frozen=True)
class Required:
    """A value that must be given (its default is None), within `bound`; `what` names it."""

    bound: object
    what: str

    def __str__(self) -> str:
        return f"required, {self.bound}"

    def check(self, value, field: str) -> None:
        if value is None:
            raise FieldError(field, f"is required ({self.what}), {self.bound}")
        self.bound.check(value, field)


@dc.dataclass(frozen=True)
class Items:
    """A list of `lo`..`hi` items, each within `item`."""

    item: object
    lo: int
    hi: int
    what: str = "items"

    def __str__(self) -> str:
        n = str(self.lo) if self.lo == self.hi else f"{self.lo} to {self.hi}"
        return f"a list of {n} {self.what}, each {self.item}"

    def check(self, value, field: str) -> None:
        if not isinstance(value, (list, tuple)):
            raise FieldError(field, f"must be a list, got {show(value)}")
        if not self.lo <= len(value) <= self.hi:
            n = str(self.lo) if self.lo == self.hi else f"{self.lo} to {self.hi}"
            raise FieldError(field, f"needs {n} {self.what}, got {len(value)}")
        for i, v in enumerate(value):
            self.item.check(v, f"{field}[{i}]")


COORD = Range(-MAX_COORD, MAX_COORD, "m")
POINT = Items(COORD, 2, 2, "coordinates [x, y]")
"""A position [x, y] [m]."""
DISTANCE = positive(MAX_DISTANCE, "m")
"""A length, radius or distance > 0 [m]."""
MARGIN = at_least(0.0, MAX_DISTANCE, "m")
"""A length, radius or distance >= 0 [m]."""
SPEED = positive(MAX_SPEED, "m/s")
PERIOD = Range(MIN_PERIOD, MAX_PERIOD, "s")
"""A ping or replan period [s]."""
HOLD = at_least(0.0, MAX_TIME, "s")
"""A hold, window or memory time >= 0 [s]."""
WEIGHT = at_least(0.0, MAX_WEIGHT)
"""A cost weight or gain >= 0."""
FRACTION = at_least(0.0, 1.0)
ANGLE = at_least(-360.0, 360.0, "deg")
"""A heading or direction [deg]."""
HALF_TURN = at_least(0.0, 180.0, "deg")
"""An angle between two directions [deg]."""
SEED = Range(0, MAX_SEED, integer=True)


@dc.dataclass(frozen=True)
class Nested:
    """A config dataclass, checked against its own ``BOUNDS``."""

    def __str__(self) -> str:
        return "a mapping of its fields"

    def check(self, value, field: str) -> None:
        if not dc.is_dataclass(value):
            raise FieldError(field, f"must be a mapping, got {show(value)}")
        check_fields(value, field)


@dc.dataclass(frozen=True)
class Each:
    """A list of `lo`..`hi` config dataclasses (`what`), each checked against its ``BOUNDS``."""

    lo: int
    hi: int
    what: str

    def __str__(self) -> str:
        return f"a list of {self.lo} to {self.hi} {self.what}"

    def check(self, value, field: str) -> None:
        if not isinstance(value, (list, tuple)):
            raise FieldError(field, f"must be a list, got {show(value)}")
        if not self.lo <= len(value) <= self.hi:
            raise FieldError(field, f"needs {self.lo} to {self.hi} {self.what}, got {len(value)}")
        for i, item in enumerate(value):
            Nested().check(item, f"{field}[{i}]")


def check_fields(obj, prefix: str = "") -> None:
    """FieldError for the first field of dataclass `obj`, or of a dataclass nested in it,
    outside its ``BOUNDS``; fields named by dotted path under `prefix`. A field that is a
    dataclass needs no entry (it is checked against its own table); any other field does."""
    bounds = getattr(type(obj), "BOUNDS", {})
    for f in dc.fields(obj):
        value = getattr(obj, f.name)
        field = f"{prefix}.{f.name}" if prefix else f.name
        if f.name in bounds:
            bounds[f.name].check(value, field)
        elif dc.is_dataclass(value):
            check_fields(value, field)
        else:
            raise TypeError(f"{type(obj).__name__}.{f.name} has no entry in BOUNDS")


def grid_cells(bounds, cell: float) -> float:
    """Cells of an occupancy grid of side `cell` [m] over `bounds` [xmin, ymin, xmax, ymax]."""
    return math.ceil((bounds[2] - bounds[0]) / cell) * math.ceil((bounds[3] - bounds[1]) / cell)


def check_grid(field: str, bounds, cell: float) -> None:
    """FieldError if a grid of side `cell` over `bounds` has more than MAX_GRID_CELLS cells."""
    n = grid_cells(bounds, cell)
    if n > MAX_GRID_CELLS:
        raise FieldError(field, f"{cell:g} m cells over world.bounds make {n:.3g} cells, more than "
                         f"{MAX_GRID_CELLS:,}: use a larger cell")
