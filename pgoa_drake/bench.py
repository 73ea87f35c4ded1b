"""Batch benchmark: every (kind, planner, seed) of the paper scenarios as one episode.

``pgoa bench --kinds simple,dense,vortex --planners pgoa,apf,pso,dwa --seeds 1-100`` writes

- ``episodes.csv``: one row per episode, every metric of docs/design.md sec 4 plus ``kind``,
  ``planner``, ``seed`` and ``error`` (the message of an episode that raised; its outcome
  is ``error`` and the bench goes on), and the worker's process id and resident memory
  after the episode. Rows are sorted by (kind, planner, seed), so the file is the same
  whatever the number of workers, apart from the columns of :data:`RUN_COLUMNS` (timing
  and worker); :func:`compare_episodes` checks that.
- ``summary.csv`` and ``summary.md``: per kind and planner (:func:`summarise`).

Episodes run in a local ``multiprocessing`` spawn pool whose workers are recycled every
:data:`EPISODES_PER_WORKER` episodes by default (pydrake Python systems are never freed, docs/design.md sec 6),
or on a Dask distributed cluster (``scheduler="tcp://host:port"``). Workers receive
plain tuples (kind, planner, seed, scenario path, scenario YAML text, duration), never
pydrake objects. Start Dask workers with ``dask worker ADDRESS --lifetime 30m
--lifetime-restart`` (or ``--nworkers N --nthreads 1``) to recycle them likewise.

Seeds: for ``simple`` and ``dense`` the seed regenerates the random obstacles and the
sonar noise. For ``vortex`` it also perturbs the layout (:func:`vortex_variant`); seed 0
is the paper's layout, every seed >= 1 (seed 1 included) is a perturbed variant. For a
generated family (``u_trap``, ``c_trap``, ``spiral``, ``long_wall``, ``gap_barrier``,
``cluttered``: :mod:`pgoa_drake.scenario_families`) the seed draws the whole map. Seeds
1-100 are for tuning, 1001-1300 for reporting (docs/results.md).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses as dc
import math
import os
import signal
import statistics
import sys
import threading
import time
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

KINDS = {"simple": "paper_simple_convex.yaml", "dense": "paper_dense_convex.yaml",
         "vortex": "paper_vortex.yaml"}
"""The paper's kinds, each a scenario file of the scenarios directory. The generated
families of :mod:`pgoa_drake.scenario_families` (``u_trap``, ``c_trap``, ...) are kinds too:
:func:`all_kinds`."""


def all_kinds() -> list[str]:
    """Every kind the bench runs: the paper's three, then the generated families."""
    from pgoa_drake.scenario_families import FAMILIES

    return list(KINDS) + list(FAMILIES)
EPISODES_PER_WORKER = 10
"""Default episodes a local worker runs before it is replaced: pydrake never frees a Python
system, so a worker's memory grows with every episode it runs (docs/design.md sec 6)."""
EPISODE_WALL_LIMIT_S = 900.0
"""Default wall-time limit of one episode: it becomes an ``error`` row, the bench goes on.
Episodes take 1-30 s; the limit only catches a hang."""

METRIC_COLUMNS = ("outcome", "path_length_m", "grid_cost", "time_s", "min_clearance_m", "time_in_danger_frac",
                  "aol_rad_per_m", "max_abs_heading_rate", "planner_ms_p50", "planner_ms_p99",
                  "replans", "wall_s", "oracle_length_m", "path_length_ratio", "oracle_error",
                  "scenario")
WORKER_COLUMNS = ("worker_pid", "worker_episode", "worker_rss_mb", "worker_rss_growth_mb")
"""The worker process, how many episodes it has run with this one, its resident memory
after this episode, and that less its resident memory after its first episode."""
COLUMNS = ("kind", "planner", "seed") + METRIC_COLUMNS + ("error",) + WORKER_COLUMNS
TIMING_COLUMNS = ("wall_s", "planner_ms_p50", "planner_ms_p99")
RUN_COLUMNS = TIMING_COLUMNS + WORKER_COLUMNS
"""Columns that depend on the machine and the scheduling, not on the episode."""
KEY_COLUMNS = ("kind", "planner", "seed")
OUTCOMES = ("reached", "collision", "timeout", "stuck")
"""Outcomes with their own rate column; any other (e.g. out_of_bounds) counts as 'other'."""

MEAN_METRICS = {
    # metric: which episodes it is averaged over
    "path_length_m": "reached",
    "path_length_ratio": "reached",
    "grid_cost": "reached",
    "min_clearance_m": "all",
    "time_in_danger_frac": "all",
    "aol_rad_per_m": "all",
}
"""Path length and its ratio to the oracle are averaged over the episodes that reached
the target (a path cut short by a collision or timeout is not comparable); clearance,
time in danger and AOL over every episode that ran (outcome not 'error')."""


class BenchError(ValueError):
    """Bad bench input; ``str()`` is the one-line message."""


# -- input --------------------------------------------------------------------------------
def parse_seeds(text: str) -> list[int]:
    """'1-100', '3', '1,5,7-9' -> sorted unique seeds."""
    seeds: set[int] = set()
    try:
        for part in text.split(","):
            lo, dash, hi = part.strip().partition("-")
            lo_i = int(lo)
            hi_i = int(hi) if dash else lo_i
            if lo_i < 0 or hi_i < lo_i:
                raise ValueError
            seeds.update(range(lo_i, hi_i + 1))
    except ValueError:
        raise BenchError(f"--seeds: expected e.g. '1-100' or '1,3,5-7' (seeds >= 0), got '{text}'") from None
    return sorted(seeds)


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
    for d in (Path.cwd() / "scenarios", Path(__file__).resolve().parents[1] / "scenarios"):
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
    from pgoa_drake.scenario import parse_scenario

    if duration is not None and not duration > 0:
        raise BenchError(f"--duration: must be > 0, got {duration}")
    if wall_limit_s is not None and not wall_limit_s > 0:
        raise BenchError(f"--episode-timeout: must be > 0, got {wall_limit_s}")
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


# -- the vortex variants -------------------------------------------------------------------
def vortex_variant(scenario, seed: int, *, max_tries: int = 50):
    """The vortex scenario perturbed by `seed` (pure: same input, same output).

    Seed 0 returns `scenario` unchanged (the paper's layout). Otherwise, from a numpy rng
    seeded with (seed, 'vortex'): every VortexObstacle's mouth turns by U(-30, 30) deg, its
    centre moves by U(-40, 40) m in x and y (the 'detect' waypoints inside it, i.e. within
    inner_radius of the centre, move with it), inner_radius and pitch scale by U(0.9, 1.1)
    each, and the start moves by U(-40, 40) m in x and y. Positions are clipped 20 m inside
    the world bounds. A draw that :func:`validate_scenario` rejects (e.g. the start inside
    the wall) is redrawn from the same rng, up to `max_tries` times.
    """
    from pgoa_drake.scenario import ScenarioError, VortexObstacle, validate_scenario

    if seed == 0:
        return scenario
    rng = np.random.default_rng([int(seed), 0x766F7274])  # 'vort'
    xmin, ymin, xmax, ymax = scenario.world.bounds
    margin = 20.0

    def clip(p):
        return [float(np.clip(p[0], xmin + margin, xmax - margin)),
                float(np.clip(p[1], ymin + margin, ymax - margin))]

    last_error = None
    for _ in range(max_tries):
        mission = list(scenario.mission)
        obstacles = []
        for ob in scenario.obstacles:
            if not isinstance(ob, VortexObstacle):
                obstacles.append(ob)
                continue
            shift = rng.uniform(-40.0, 40.0, 2)
            centre = clip(np.asarray(ob.centre) + shift)
            delta = np.asarray(centre) - np.asarray(ob.centre)
            for i, wp in enumerate(mission):
                if math.dist(wp.position, ob.centre) < ob.inner_radius:
                    mission[i] = dc.replace(wp, position=clip(np.asarray(wp.position) + delta))
            obstacles.append(dc.replace(
                ob, centre=centre,
                mouth_deg=float(ob.mouth_deg + rng.uniform(-30.0, 30.0)),
                inner_radius=float(ob.inner_radius * rng.uniform(0.9, 1.1)),
                pitch=float(ob.pitch * rng.uniform(0.9, 1.1))))
        start = dc.replace(scenario.start,
                           position=clip(np.asarray(scenario.start.position) + rng.uniform(-40.0, 40.0, 2)))
        variant = dc.replace(scenario, obstacles=obstacles, mission=mission, start=start)
        try:
            validate_scenario(variant)
            return variant
        except ScenarioError as e:
            last_error = e
    raise BenchError(f"vortex_variant: no valid variant for seed {seed} in {max_tries} draws ({last_error})")


# -- one episode (runs in a worker) ----------------------------------------------------------
class EpisodeWallTimeout(BaseException):  # not Exception: no fallback may swallow it
    pass


@contextlib.contextmanager
def _wall_limit(seconds: float | None):
    """Raise EpisodeWallTimeout in this thread after `seconds` of wall time (SIGALRM: POSIX,
    main thread only, so the local pool's workers; elsewhere, e.g. in a Dask worker's thread,
    no limit). The alarm repeats every 50 ms after the limit: one raised inside a solver
    callback can be swallowed by the solver, the next one outside it is not."""
    usable = (seconds is not None and hasattr(signal, "setitimer")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield
        return

    def expire(signum, frame):
        raise EpisodeWallTimeout(f"episode over its wall-time limit of {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds, 0.05)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def episode_scenario(kind: str, seed: int, planner: str | None = None, *, path: str | None = None,
                     text: str | None = None, duration: float | None = None):
    """The scenario of the bench's episode (kind, planner, seed), so that any row can be run
    again on its own (``pgoa run --kind KIND --seed N``).

    A paper kind reads its file (`text` if given, else `path`, else from
    :func:`scenarios_dir`) with `seed` for its random obstacles and sonar noise, and the
    vortex is then perturbed by :func:`vortex_variant`; a generated family is built by
    :func:`pgoa_drake.scenario_families.generate`. `planner` and `duration` override the
    scenario's when given.
    """
    from pgoa_drake.scenario import parse_scenario, with_overrides

    if kind not in KINDS:
        from pgoa_drake.scenario_families import generate

        return with_overrides(generate(kind, seed), planner=planner, duration=duration)
    if text is None:
        path = str(path or scenarios_dir() / KINDS[kind])
        try:
            text = Path(path).read_text()
        except OSError as e:
            raise BenchError(f"{path}: {e.strerror or e}") from None
    scenario = with_overrides(parse_scenario(text, path), seed=seed, planner=planner, duration=duration)
    return vortex_variant(scenario, seed) if kind == "vortex" else scenario


def run_job(job: tuple) -> dict:
    """Run one (kind, planner, seed, path, text, duration, wall_limit_s) job; never raises.

    An episode that raises, or runs over its wall-time limit, gives a row with outcome
    'error' and the message in 'error'.
    """
    kind, planner, seed, path, text, duration, wall_limit_s = job
    row = {c: None for c in COLUMNS}
    row.update(kind=kind, planner=planner, seed=seed)
    try:
        from pgoa_drake.simulation import run_episode

        scenario = episode_scenario(kind, seed, planner, path=path, text=text, duration=duration)
        with _wall_limit(wall_limit_s):
            metrics = run_episode(scenario).metrics
        row.update({k: metrics.get(k) for k in METRIC_COLUMNS})
        row.update(kind=kind, planner=planner, seed=seed)
    except (Exception, EpisodeWallTimeout) as e:  # an episode that raises is a result too
        row.update(outcome="error", error=f"{type(e).__name__}: {e}".splitlines()[0])
    row.update(_worker_memory())
    return row


_WORKER = {"episodes": 0, "first_rss_mb": 0.0}


def _worker_memory() -> dict:
    rss = round(resident_mb(), 1)
    _WORKER["episodes"] += 1
    if _WORKER["episodes"] == 1:
        _WORKER["first_rss_mb"] = rss
    return dict(worker_pid=os.getpid(), worker_episode=_WORKER["episodes"],
                worker_rss_mb=rss, worker_rss_growth_mb=round(rss - _WORKER["first_rss_mb"], 1))


def resident_mb() -> float:
    """This process's resident set size now [MB] (Linux /proc; elsewhere its peak)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        import resource

        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, B on macOS
        return peak / (2**20 if sys.platform == "darwin" else 2**10)


# -- running --------------------------------------------------------------------------------
def _fmt_s(s: float) -> str:
    s = int(round(s))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    return f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s"


class Progress:
    """Plain-text progress on a stream: ``\\r[ 12/240]   5% eta 3m10s``."""

    def __init__(self, total: int, stream=None):
        self.total, self.done, self.stream = total, 0, stream
        self.start = time.perf_counter()

    def line(self) -> str:
        w = len(str(self.total))
        pct = 100 * self.done // max(self.total, 1)
        elapsed = time.perf_counter() - self.start
        if self.done == 0:
            eta = "?"
        else:
            eta = _fmt_s(elapsed / self.done * (self.total - self.done))
        return f"[{self.done:{w}d}/{self.total}] {pct:3d}% eta {eta} "

    def step(self) -> None:
        self.done += 1
        if self.stream is not None:
            self.stream.write("\r" + self.line())
            if self.done == self.total:
                self.stream.write(f"done in {_fmt_s(time.perf_counter() - self.start)}\n")
            self.stream.flush()


def _run_local(jobs, workers: int, on_result: Callable[[dict], None],
               episodes_per_worker: int = EPISODES_PER_WORKER) -> None:
    import multiprocessing as mp

    # Spawned workers, recycled every few episodes: pydrake Python systems are never freed.
    # (multiprocessing.Pool: concurrent.futures' max_tasks_per_child hangs on Python 3.11.)
    with mp.get_context("spawn").Pool(min(workers, len(jobs)) or 1,
                                      maxtasksperchild=episodes_per_worker) as pool:
        for row in pool.imap_unordered(run_job, jobs, chunksize=1):
            on_result(row)


def dask_client(scheduler: str):
    """A ``distributed.Client`` on `scheduler` (dask imported only here); BenchError if
    dask is missing or the scheduler does not answer."""
    try:
        import distributed
    except ImportError:
        raise BenchError("--scheduler needs dask: pip install pgoa-drake[cluster]") from None
    try:
        return distributed.Client(scheduler, timeout="10s")
    except Exception as e:
        msg = f"--scheduler {scheduler}: cannot connect ({type(e).__name__}: {e})"
        raise BenchError(msg.splitlines()[0]) from None


def _run_dask(jobs, client, on_result: Callable[[dict], None]) -> None:
    import distributed

    futures = client.map(run_job, jobs, pure=False)
    for future in distributed.as_completed(futures):
        on_result(future.result())


def run_jobs(jobs: list[tuple], *, workers: int | None = None, scheduler: str | None = None,
             progress=None, on_row: Callable[[dict], None] | None = None,
             episodes_per_worker: int = EPISODES_PER_WORKER) -> list[dict]:
    """Run every job (local pool, or Dask when `scheduler` is given); rows sorted by
    (kind, planner, seed). `progress` is a stream for the progress line, or None;
    `on_row` is called with each row as it arrives; a local worker is replaced after
    `episodes_per_worker` episodes."""
    rows: list[dict] = []
    if not jobs:
        return rows
    client = dask_client(scheduler) if scheduler else None  # fail before any progress output
    bar = Progress(len(jobs), progress)
    if progress is not None:
        progress.write("\r" + bar.line())
        progress.flush()

    def on_result(row):
        rows.append(row)
        if on_row is not None:
            on_row(row)
        bar.step()

    if client is not None:
        try:
            _run_dask(jobs, client, on_result)
        finally:
            client.close()
    else:
        _run_local(jobs, workers or os.cpu_count() or 1, on_result, episodes_per_worker)
    rows.sort(key=episode_key)
    return rows


# -- statistics -------------------------------------------------------------------------------
# Two-sided 95% Student t critical values t_{0.975, df}, df = 1..30.
_T975 = (12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
         2.2010, 2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
         2.0796, 2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423)


def t975(df: int) -> float:
    """t_{0.975} with `df` degrees of freedom: a table to 30, then the Cornish-Fisher
    expansion about z = 1.95996 (error < 1e-4 for df > 30)."""
    if df < 1:
        return math.nan
    if df <= 30:
        return _T975[df - 1]
    z = 1.959964
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def mean_ci(values: Iterable[float]) -> tuple[float, float, int]:
    """(mean, half-width of the 95% t-interval, n) over the finite values.

    The half-width is t_{0.975, n-1} * s / sqrt(n) with s the sample standard deviation;
    NaN for n < 2 (mean NaN for n = 0)."""
    xs = [float(v) for v in values if _finite(v)]
    n = len(xs)
    if n == 0:
        return math.nan, math.nan, 0
    m = statistics.fmean(xs)
    if n < 2:
        return m, math.nan, 1
    return m, t975(n - 1) * statistics.stdev(xs) / math.sqrt(n), n


def _finite(v) -> bool:
    try:
        return v is not None and v != "" and math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _median(values) -> float:
    xs = [float(v) for v in values if _finite(v)]
    return statistics.median(xs) if xs else math.nan


def _max(values) -> float:
    xs = [float(v) for v in values if _finite(v)]
    return max(xs) if xs else math.nan


def summarise(rows: list[dict]) -> list[dict]:
    """One summary row per (kind, planner), in sorted order.

    - ``n``; ``success_rate`` (outcome reached), ``collision_rate``, ``timeout_rate``,
      ``stuck_rate``, ``other_rate`` (any other outcome, e.g. out_of_bounds) and
      ``error_rate`` (the episode raised), as fractions of n.
    - For each metric of :data:`MEAN_METRICS`: ``<m>_mean``, ``<m>_ci95`` (half-width of
      the 95% Student t-interval, :func:`mean_ci`) and ``<m>_n`` (episodes averaged).
    - ``planner_ms_p50``: median over episodes of each episode's p50; ``planner_ms_p99``:
      median over episodes of each episode's p99; ``planner_ms_p99_max``: their maximum.
    - ``wall_s_mean``: mean wall time per episode.
    """
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["kind"], r["planner"]), []).append(r)
    out = []
    for (kind, planner), rs in sorted(groups.items()):
        n = len(rs)
        s = {"kind": kind, "planner": planner, "n": n}
        known = set(OUTCOMES) | {"error"}
        s["success_rate"] = sum(r["outcome"] == "reached" for r in rs) / n
        for o in OUTCOMES[1:]:
            s[f"{o}_rate"] = sum(r["outcome"] == o for r in rs) / n
        s["other_rate"] = sum(r["outcome"] not in known for r in rs) / n
        s["error_rate"] = sum(r["outcome"] == "error" for r in rs) / n
        ran = [r for r in rs if r["outcome"] != "error"]
        reached = [r for r in rs if r["outcome"] == "reached"]
        for m, over in MEAN_METRICS.items():
            mean, ci, k = mean_ci(r.get(m) for r in (reached if over == "reached" else ran))
            s[f"{m}_mean"], s[f"{m}_ci95"], s[f"{m}_n"] = mean, ci, k
        s["planner_ms_p50"] = _median(r.get("planner_ms_p50") for r in ran)
        s["planner_ms_p99"] = _median(r.get("planner_ms_p99") for r in ran)
        s["planner_ms_p99_max"] = _max(r.get("planner_ms_p99") for r in ran)
        s["wall_s_mean"] = mean_ci(r.get("wall_s") for r in ran)[0]
        out.append(s)
    return out


# -- output ------------------------------------------------------------------------------------
def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def csv_row(row: dict, columns) -> list[str]:
    """One row's cells as write_csv writes them (NaN and None empty, floats exact)."""
    return [_cell(row.get(c)) for c in columns]


def write_csv(path: Path, rows: list[dict], columns) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        w.writerows(csv_row(r, columns) for r in rows)


def read_table(path) -> list[dict]:
    """A CSV written by :func:`write_csv` back as dicts: empty cells None, integers int,
    other numbers float, the rest str. Reads episodes.csv and summary.csv alike."""
    def value(v: str):
        if v == "":
            return None
        for kind in (int, float):
            try:
                return kind(v)
            except ValueError:
                pass
        return v

    with open(path, newline="") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]



def episode_key(row_or_job) -> tuple:
    """(kind, planner, seed) of an episode row or a job."""
    if isinstance(row_or_job, dict):
        return tuple(row_or_job[k] for k in KEY_COLUMNS)
    return tuple(row_or_job[:3])


def compare_episodes(a: list[dict], b: list[dict], ignore=RUN_COLUMNS) -> list[str]:
    """Differences between two episode tables on the episodes both hold, keyed by (kind,
    planner, seed), ignoring the `ignore` columns; [] when they agree. An episode in only
    one table is not a difference (a 1-20 bench compares with the first rows of a 1-100 one),
    but no common episode at all is."""
    index = {episode_key(r): r for r in b}
    common = [(episode_key(r), r) for r in a if episode_key(r) in index]
    if not common:
        return ["no episode in common"]
    diffs = []
    for key, ra in common:
        rb = index[key]
        for col in sorted((set(ra) | set(rb)) - set(ignore)):
            va, vb = ra.get(col), rb.get(col)
            if va != vb and not (isinstance(va, float) and isinstance(vb, float) and math.isnan(va) and math.isnan(vb)):
                diffs.append(f"{'/'.join(map(str, key))} {col}: {va!r} != {vb!r}")
    return diffs


def memory_growth(rows: list[dict]) -> dict:
    """Worker memory over a bench: the number of workers, the most episodes one ran, the
    largest resident memory after a first episode [MB] and the largest growth since it [MB]."""
    rows = [r for r in rows if r.get("worker_pid") is not None]
    if not rows:
        return dict(workers=0, max_episodes=0, first_rss_mb=float("nan"), max_growth_mb=float("nan"))
    return dict(workers=len({r["worker_pid"] for r in rows}),
                max_episodes=max(r["worker_episode"] for r in rows),
                first_rss_mb=max(r["worker_rss_mb"] - r["worker_rss_growth_mb"] for r in rows),
                max_growth_mb=max(r["worker_rss_growth_mb"] for r in rows))


def _pm(s: dict, m: str, digits: int) -> str:
    mean, ci = s[f"{m}_mean"], s[f"{m}_ci95"]
    if math.isnan(mean):
        return "-"
    return f"{mean:.{digits}f}" if math.isnan(ci) else f"{mean:.{digits}f} ± {ci:.{digits}f}"


def summary_markdown(summary: list[dict], title: str = "Benchmark summary") -> str:
    lines = [f"# {title}", "",
             "Rates are fractions of the n episodes. Means are ± the half-width of the 95% "
             "Student t-interval; path length, path-length ratio (to the known-map oracle) and "
             "grid cost (1 m cells visited, the paper's Fig. 16 cost as we read it) over the "
             "episodes that reached the target, clearance, time in danger (clearance "
             "< D_s) and AOL over every episode that ran. Planner ms: median over episodes of "
             "each episode's p50 and p99 (max p99 in brackets).", "",
             "| kind | planner | n | success | collision | timeout | stuck | other | error "
             "| path m | path ratio | grid cost | min clearance m | time in danger | AOL rad/m "
             "| ms p50 | ms p99 (max) | wall s |",
             "|" + "---|" * 18]
    for s in summary:
        rates = " | ".join(f"{s[k]:.0%}" for k in ("success_rate", "collision_rate", "timeout_rate",
                                                    "stuck_rate", "other_rate", "error_rate"))
        p99 = "-" if math.isnan(s["planner_ms_p99"]) else \
            f"{s['planner_ms_p99']:.1f} ({s['planner_ms_p99_max']:.1f})"
        p50 = "-" if math.isnan(s["planner_ms_p50"]) else f"{s['planner_ms_p50']:.2f}"
        wall = "-" if math.isnan(s["wall_s_mean"]) else f"{s['wall_s_mean']:.1f}"
        lines.append(
            f"| {s['kind']} | {s['planner']} | {s['n']} | {rates} | {_pm(s, 'path_length_m', 0)} "
            f"| {_pm(s, 'path_length_ratio', 3)} | {_pm(s, 'grid_cost', 0)} | {_pm(s, 'min_clearance_m', 1)} "
            f"| {_pm(s, 'time_in_danger_frac', 3)} | {_pm(s, 'aol_rad_per_m', 4)} "
            f"| {p50} | {p99} | {wall} |")
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, rows: list[dict]) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "episodes.csv", rows, COLUMNS)
    summary = summarise(rows)
    if summary:
        write_csv(out / "summary.csv", summary, list(summary[0]))
    else:
        write_csv(out / "summary.csv", [], ["kind", "planner", "n"])
    (out / "summary.md").write_text(summary_markdown(summary))
    return summary


JOURNAL = "episodes.partial.csv"
"""Rows are appended here as episodes finish, so an interrupted bench keeps them
(``--resume`` reuses them); removed once episodes.csv is written."""


def earlier_rows(out: Path) -> dict[tuple, dict]:
    """The episodes a previous bench left in `out` (episodes.csv, then the journal of an
    interrupted one), by (kind, planner, seed). BenchError if a file has other columns."""
    rows: dict[tuple, dict] = {}
    for path in (out / "episodes.csv", out / JOURNAL):
        if not path.exists():
            continue
        with open(path, newline="") as f:
            header = next(csv.reader(f), [])
        if tuple(header) != COLUMNS:
            raise BenchError(f"{path}: its columns are not this version's; run without --resume")
        rows.update((episode_key(r), r) for r in read_table(path))
    return rows


def run_bench(kinds, planners, seeds, out, *, workers: int | None = None,
              scheduler: str | None = None, duration: float | None = None,
              scenarios: str | Path | None = None, progress: bool = True,
              wall_limit_s: float | None = EPISODE_WALL_LIMIT_S, resume: bool = False,
              episodes_per_worker: int = EPISODES_PER_WORKER) -> list[dict]:
    """Run the whole bench and write episodes.csv, summary.csv, summary.md under `out`.
    Returns the episode rows. `progress`: the progress line on stderr. With `resume`, an
    episode that a previous bench in `out` already ran is taken from its files, not rerun
    (run it with the same options)."""
    if episodes_per_worker < 1:
        raise BenchError(f"--episodes-per-worker: must be >= 1, got {episodes_per_worker}")
    progress = sys.stderr if progress else None
    directory = scenarios_dir(scenarios) if any(k in KINDS for k in kinds) else None
    jobs = make_jobs(list(kinds), list(planners), list(seeds), directory, duration, wall_limit_s)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)  # an unwritable --out fails before the runs
    earlier = earlier_rows(out) if resume else {}
    reused = [earlier[episode_key(j)] for j in jobs if episode_key(j) in earlier]
    todo = [j for j in jobs if episode_key(j) not in earlier]
    if reused and progress is not None:
        progress.write(f"reusing {len(reused)} of {len(jobs)} episodes already in {out}\n")
    with open(out / JOURNAL, "w", newline="") as journal:
        writer = csv.writer(journal)
        writer.writerow(COLUMNS)

        def record(row):
            writer.writerow(csv_row(row, COLUMNS))
            journal.flush()

        for row in reused:
            record(row)
        rows = reused + run_jobs(todo, workers=workers, scheduler=scheduler, progress=progress,
                                 on_row=record, episodes_per_worker=episodes_per_worker)
    rows.sort(key=episode_key)
    write_outputs(out, rows)
    (out / JOURNAL).unlink()
    return rows
