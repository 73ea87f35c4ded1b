"""What the bench runs: its kinds, its options parsed, one job per episode, and each
episode's scenario."""

from __future__ import annotations

import dataclasses as dc
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

KINDS = {"simple": "paper_simple_convex.yaml", "dense": "paper_dense_convex.yaml",
         "vortex": "paper_vortex.yaml"}
"""The paper's kinds, each a scenario file of the scenarios directory. The generated
families of :mod:`pgoa_drake.experiments.families` (``u_trap``, ``c_trap``, ...) are kinds too:
:func:`all_kinds`."""


def all_kinds() -> list[str]:
    """Every kind the bench runs: the paper's three, then the generated families."""
    from pgoa_drake.experiments.families import FAMILIES

    return list(KINDS) + list(FAMILIES)


EPISODE_WALL_LIMIT_S = 900.0
"""Default wall-time limit of one episode: it becomes an ``error`` row, the bench goes on.
Episodes take 1-30 s; the limit only catches a hang."""
EPISODE_WALL_LIMIT_MAX_S = 7 * 86400.0
"""The largest wall-time limit taken: a week (the alarm and the pool's timers overflow at
about 1e11 s, and no episode runs for days)."""


class BenchError(ValueError):
    """Bad bench input; ``str()`` is the one-line message."""


# -- input --------------------------------------------------------------------------------
def parse_seeds(text: str) -> list[int]:
    """'1-100', '3', '1,5,7-9' -> sorted unique seeds. Each must be a seed `pgoa run --seed`
    takes (:func:`pgoa_drake.experiments.scenario.check_seed`), and the list at most
    :data:`pgoa_drake.limits.MAX_BENCH_SEEDS` long (checked before it is built)."""
    from pgoa_drake.limits import MAX_BENCH_SEEDS
    from pgoa_drake.experiments.scenario import ScenarioError, check_seed

    seeds: set[int] = set()
    total = 0
    for part in text.split(","):
        lo, dash, hi = part.strip().partition("-")
        try:
            lo_i = int(lo)
            hi_i = int(hi) if dash else lo_i
        except ValueError:
            raise BenchError(f"--seeds: expected e.g. '1-100' or '1,3,5-7' (seeds >= 0), got '{text}'") from None
        try:
            check_seed(lo_i, "--seeds")
            check_seed(hi_i, "--seeds")
        except ScenarioError as e:
            raise BenchError(f"--seeds: {e.message}") from None
        if hi_i < lo_i:
            raise BenchError(f"--seeds: a range must not go down, got '{part.strip()}'")
        total += hi_i - lo_i + 1
        if total > MAX_BENCH_SEEDS:
            raise BenchError(f"--seeds: more than {MAX_BENCH_SEEDS:,} seeds, got '{text}'")
        seeds.update(range(lo_i, hi_i + 1))
    return sorted(seeds)


FAULT_SECTIONS = ("sonar", "navigation")
"""The scenario sections ``--faults`` may set fields of."""


def parse_faults(text: str | None) -> dict[str, dict[str, float]]:
    """'sonar.clutter_rate=0.01,navigation.drift_fraction=0.005' -> {section: {field: value}},
    checked on a default scenario against the fields' bounds (BenchError, one line)."""
    if not text:
        return {}
    from pgoa_drake.experiments.scenario import Scenario, ScenarioError, Waypoint, validate_scenario

    base = Scenario(mission=[Waypoint()])
    faults: dict[str, dict[str, float]] = {}
    for item in text.split(","):
        key, eq, value = item.strip().partition("=")
        section, dot, name = key.partition(".")
        if not (eq and dot) or section not in FAULT_SECTIONS:
            raise BenchError(f"--faults: expected SECTION.FIELD=VALUE with SECTION one of "
                             f"{', '.join(FAULT_SECTIONS)}, got '{item.strip()}'")
        if name not in {f.name for f in dc.fields(getattr(base, section))}:
            raise BenchError(f"--faults: {section} has no field '{name}'")
        try:
            faults.setdefault(section, {})[name] = float(value)
        except ValueError:
            raise BenchError(f"--faults: {key}: expected a number, got '{value}'") from None
    try:
        validate_scenario(with_faults(base, faults))
    except ScenarioError as e:
        raise BenchError(f"--faults: {e.field}: {e.message}") from None
    return faults


def with_faults(scenario, faults: dict[str, dict[str, float]]):
    """`scenario` with the fields of :func:`parse_faults`'s result set."""
    return dc.replace(scenario, **{section: dc.replace(getattr(scenario, section), **fields)
                                   for section, fields in faults.items()})


VEHICLES = ("kinematic", "nomoto", "remus")
"""``--vehicle``: the vehicle model of every episode (config.KinematicModel, config.NomotoModel,
config.RemusModel), each with its defaults."""
MAX_CURRENT_PEAK = 5.0
"""The largest ``--current`` [m/s]: above the vehicle's top speed nothing is a test of avoidance."""
MAX_VESSELS = 10
"""The largest ``--vessels``: twice the five of issue 14's targets (each vessel is a track
the planner predicts over its horizon)."""


@dc.dataclass(frozen=True)
class Conditions:
    """What a bench sets in every episode beyond its kind and seed."""

    faults: dict = dc.field(default_factory=dict)
    """:func:`parse_faults`'s result."""
    current_peak: float | None = None
    """Peak speed [m/s] of a random current drawn from each episode's seed (None: still water)."""
    vehicle: str | None = None
    """One of VEHICLES (None: the scenario's own)."""
    vessels: int | None = None
    """Up to this many vessels crossing the route, drawn from each episode's seed
    (:func:`pgoa_drake.experiments.families.traffic`; None: none added)."""

    def __bool__(self) -> bool:
        return bool(self.faults) or any(v is not None for v in (self.current_peak, self.vehicle, self.vessels))

    def summary(self) -> dict:
        """The conditions other than the faults, for conditions.json."""
        return {k: v for k, v in (("current_peak_m_s", self.current_peak), ("vehicle", self.vehicle),
                                  ("max_vessels", self.vessels)) if v is not None}


def check_conditions(current_peak: float | None, vehicle: str | None, vessels: int | None = None) -> None:
    """BenchError (one line) for a --current, --vehicle or --vessels out of bounds."""
    if current_peak is not None and not (math.isfinite(current_peak) and 0.0 < current_peak <= MAX_CURRENT_PEAK):
        raise BenchError(f"--current: must be > 0 and <= {MAX_CURRENT_PEAK:g} m/s, got {current_peak:g}")
    if vehicle is not None and vehicle not in VEHICLES:
        raise BenchError(f"--vehicle: must be one of {', '.join(VEHICLES)}, got '{vehicle}'")
    if vessels is not None and not 1 <= vessels <= MAX_VESSELS:
        raise BenchError(f"--vessels: must be an integer in [1, {MAX_VESSELS}], got {vessels}")


def with_conditions(scenario, conditions: Conditions, seed: int):
    """`scenario` under `conditions`; the current is drawn from (seed, 'curr'), the vessels
    from (seed, 'vess'), each independent of the map and of the other."""
    from pgoa_drake.config import KinematicModel, NomotoModel, RemusModel, TrackerConfig
    from pgoa_drake.experiments import families
    from pgoa_drake.experiments.scenario import resolve_scenario
    from pgoa_drake.world import currents

    scenario = with_faults(scenario, conditions.faults)
    if conditions.current_peak is not None:
        rng = np.random.default_rng([int(seed), 0x63757272])  # 'curr'
        scenario = dc.replace(scenario, current=currents.random_field(rng, scenario.world.bounds,
                                                                      conditions.current_peak))
    if conditions.vehicle is not None:
        model = {"kinematic": KinematicModel, "nomoto": NomotoModel, "remus": RemusModel}[conditions.vehicle]()
        scenario = dc.replace(scenario, auv=dc.replace(scenario.auv, model=model))
    if conditions.vessels is not None:
        scenario = resolve_scenario(scenario)   # the random obstacles the vessels keep clear of
        rng = np.random.default_rng([int(seed), 0x76657373])  # 'vess'
        scenario = dc.replace(scenario, moving_obstacles=list(scenario.moving_obstacles) + families.traffic(
            scenario, conditions.vessels, rng), tracking=scenario.tracking or TrackerConfig())
    return scenario


def parse_list(text: str, known: Iterable[str], option: str) -> list[str]:
    """'a,b' -> ['a', 'b'], each checked against `known` (order kept, duplicates dropped)."""
    known = list(known)
    items = list(dict.fromkeys(s.strip() for s in text.split(",") if s.strip()))
    if not items:
        raise BenchError(f"{option}: empty list")
    for item in items:
        if item not in known:
            raise BenchError(f"{option}: unknown '{item}' (known: {', '.join(known)})")
    return items


def scenarios_dir(given: str | None = None) -> Path:
    """`given`, else ./scenarios, else the repository's scenarios/ beside the package."""
    if given is not None:
        d = Path(given)
        if not d.is_dir():
            raise BenchError(f"{given}: scenarios directory not found")
        return d
    beside_package = Path(__file__).resolve().parents[3] / "scenarios"   # pgoa_drake/experiments/bench/
    for d in (Path.cwd() / "scenarios", beside_package):
        if d.is_dir():
            return d
    raise BenchError("scenarios/: not found in the current directory; pass --scenarios DIR")


def make_jobs(kinds: list[str], planners: list[str], seeds: list[int], directory: Path | None,
              duration: float | None = None,
              wall_limit_s: float | None = EPISODE_WALL_LIMIT_S) -> list[tuple]:
    """One picklable tuple (kind, planner, seed, path, yaml_text, duration, wall_limit_s)
    per episode (wall_limit_s None: no limit; path and yaml_text None for a generated
    family, whose map the worker generates from the seed).

    Each scenario file is read and validated here, once, so a bad file fails the whole
    bench with one message instead of every episode.
    """
    from pgoa_drake.experiments.scenario import parse_scenario

    if duration is not None and not duration > 0:
        raise BenchError(f"--duration: must be > 0, got {duration}")
    if wall_limit_s is not None and not 0 < wall_limit_s <= EPISODE_WALL_LIMIT_MAX_S:
        raise BenchError(f"--episode-timeout: must be > 0 and <= {EPISODE_WALL_LIMIT_MAX_S:g} s, "
                         f"got {wall_limit_s:g}")
    texts, paths = {}, {}
    for kind in kinds:
        if kind not in KINDS:   # a generated family
            texts[kind] = paths[kind] = None
            continue
        if directory is None:
            raise BenchError(f"--kinds {kind}: needs the scenarios directory")
        path = paths[kind] = directory / KINDS[kind]
        try:
            texts[kind] = path.read_text()
        except OSError as e:
            raise BenchError(f"{path}: {e.strerror or e}") from None
        parse_scenario(texts[kind], str(path))  # ScenarioError names file and field
    # Seed-major order: every stretch of the run mixes kinds and planners alike, so the
    # time-left estimate holds from the start (results are sorted afterwards).
    return [(k, p, s, None if paths[k] is None else str(paths[k]), texts[k], duration, wall_limit_s)
            for s in seeds for k in kinds for p in planners]


def episode_scenario(kind: str, seed: int, planner: str | None = None, *, path: str | None = None,
                     text: str | None = None, duration: float | None = None):
    """The scenario of the bench's episode (kind, planner, seed), so that any row can be run
    again on its own (``pgoa run --kind KIND --seed N``).

    A paper kind reads its file (`text` if given, else `path`, else from
    :func:`scenarios_dir`) with `seed` for its random obstacles and sonar noise, and the
    vortex is then perturbed by :func:`vortex_variant`; a generated family is built by
    :func:`pgoa_drake.experiments.families.generate`. `planner` and `duration` override the
    scenario's when given.
    """
    from pgoa_drake.experiments.scenario import parse_scenario, with_overrides
    from pgoa_drake.experiments.variants import vortex_variant

    if kind not in KINDS:
        from pgoa_drake.experiments.families import generate

        return with_overrides(generate(kind, seed), planner=planner, duration=duration)
    if text is None:
        path = str(path or scenarios_dir() / KINDS[kind])
        try:
            text = Path(path).read_text()
        except OSError as e:
            raise BenchError(f"{path}: {e.strerror or e}") from None
    scenario = with_overrides(parse_scenario(text, path), seed=seed, planner=planner, duration=duration)
    return vortex_variant(scenario, seed) if kind == "vortex" else scenario
