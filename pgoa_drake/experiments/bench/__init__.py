"""Batch benchmark: every (kind, planner, seed) of the paper scenarios as one episode.

``pgoa bench --kinds simple,dense,vortex --planners pgoa,apf,pso,dwa --seeds 1-100`` writes

- ``episodes.csv``: one row per episode, every metric of docs/design.md sec 4 plus ``kind``,
  ``planner``, ``seed`` and ``error`` (the message of an episode that raised or ran over its
  wall-time limit, outcome ``error``, or whose worker process died twice, outcome
  ``worker_died``; the bench goes on), and the worker's process id and resident memory
  after the episode. Rows are sorted by (kind, planner, seed), so the file is the same
  whatever the number of workers, apart from the columns of :data:`RUN_COLUMNS` (timing
  and worker); :func:`compare_episodes` checks that.
- ``summary.csv`` and ``summary.md``: per kind and planner (:func:`summarise`).

Episodes run in a local pool of spawned processes (pebble) whose workers are recycled every
:data:`EPISODES_PER_WORKER` episodes by default (a bound on what a worker accumulates: docs/design.md sec 6),
or on a Dask distributed cluster (``scheduler="tcp://host:port"``). Workers receive
plain tuples (kind, planner, seed, scenario path, scenario YAML text, duration), never
pydrake objects. Start Dask workers with ``dask worker ADDRESS --lifetime 30m
--lifetime-restart`` (or ``--nworkers N --nthreads 1``) to recycle them likewise.

Seeds: for ``simple`` and ``dense`` the seed regenerates the random obstacles and the
sonar noise. For ``vortex`` it also perturbs the layout (:func:`vortex_variant`); seed 0
is the paper's layout, every seed >= 1 (seed 1 included) is a perturbed variant. For a
generated family (``u_trap``, ``c_trap``, ``spiral``, ``long_wall``, ``gap_barrier``, ``edge_wall``, ``narrow_gaps``,
``cluttered``: :mod:`pgoa_drake.experiments.families`) the seed draws the whole map. Seeds
1-100 are for tuning, 1001-1300 for reporting (docs/results.md).

The modules: :mod:`~pgoa_drake.experiments.bench.jobs` (kinds, options, jobs, each episode's scenario),
:mod:`~pgoa_drake.experiments.bench.episode` (one episode in a worker), :mod:`~pgoa_drake.experiments.bench.pool`
(the local pool and Dask), :mod:`~pgoa_drake.experiments.bench.stats` (the summary) and
:mod:`~pgoa_drake.experiments.bench.tables` (the files and the journal); the vortex perturbation is
:mod:`pgoa_drake.experiments.variants`. This module runs a whole bench and re-exports them.
"""

from __future__ import annotations

import csv
import functools
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path

from pgoa_drake.experiments.bench.episode import (
    EpisodeWallTimeout,
    _WallLimit,
    conditioned_job_scenario,
    job_scenario,
    resident_mb,
    run_job,
)
from pgoa_drake.experiments.bench.jobs import (
    EPISODE_WALL_LIMIT_S,
    KINDS,
    VEHICLES,
    BenchError,
    Conditions,
    all_kinds,
    check_conditions,
    episode_scenario,
    make_jobs,
    parse_faults,
    parse_list,
    parse_seeds,
    scenarios_dir,
    with_conditions,
)
from pgoa_drake.experiments.bench.pool import (
    EPISODES_PER_WORKER,
    WALL_LIMIT_GRACE_S,
    WORKER_DIED,
    Progress,
    _run_dask,
    _run_local,
    dask_client,
    failed_row,
    hard_limit_s,
)
from pgoa_drake.experiments.bench.stats import (
    FAILED_OUTCOMES,
    MEAN_METRICS,
    OUTCOMES,
    mean_ci,
    memory_growth,
    summarise,
    t975,
)
from pgoa_drake.experiments.bench.tables import (
    COLUMNS,
    JOURNAL,
    KEY_COLUMNS,
    METRIC_COLUMNS,
    RUN_COLUMNS,
    TIMING_COLUMNS,
    WORKER_COLUMNS,
    compare_episodes,
    csv_row,
    earlier_rows,
    episode_key,
    read_table,
    read_tables,
    summary_markdown,
    write_csv,
    write_outputs,
)
from pgoa_drake.experiments.variants import vortex_variant

__all__ = [
    "COLUMNS",
    "EPISODES_PER_WORKER",
    "EPISODE_WALL_LIMIT_S",
    "FAILED_OUTCOMES",
    "JOURNAL",
    "KEY_COLUMNS",
    "KINDS",
    "MEAN_METRICS",
    "METRIC_COLUMNS",
    "OUTCOMES",
    "RUN_COLUMNS",
    "TIMING_COLUMNS",
    "WALL_LIMIT_GRACE_S",
    "WORKER_COLUMNS",
    "WORKER_DIED",
    "VEHICLES",
    "BenchError",
    "Conditions",
    "EpisodeWallTimeout",
    "Progress",
    "_run_dask",
    "_run_local",
    "_WallLimit",
    "all_kinds",
    "check_conditions",
    "conditioned_job_scenario",
    "compare_episodes",
    "csv_row",
    "dask_client",
    "earlier_rows",
    "episode_key",
    "episode_scenario",
    "failed_row",
    "hard_limit_s",
    "make_jobs",
    "mean_ci",
    "memory_growth",
    "parse_faults",
    "parse_list",
    "parse_seeds",
    "read_table",
    "read_tables",
    "resident_mb",
    "with_conditions",
    "run_bench",
    "run_job",
    "run_jobs",
    "scenarios_dir",
    "summarise",
    "summary_markdown",
    "t975",
    "vortex_variant",
    "write_csv",
    "write_outputs",
]


def run_jobs(jobs: list[tuple], *, workers: int | None = None, scheduler: str | None = None,
             progress=None, on_row: Callable[[dict], None] | None = None,
             episodes_per_worker: int = EPISODES_PER_WORKER,
             runner: Callable[[tuple], dict] = run_job) -> list[dict]:
    """Run every job (local pool, or Dask when `scheduler` is given); rows sorted by
    (kind, planner, seed). `progress` is a stream for the progress line, or None;
    `on_row` is called with each row as it arrives; a local worker is replaced after
    `episodes_per_worker` episodes. `runner` runs one job in a worker (a module-level
    function, sent by reference: the tests' fault injection)."""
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
            _run_dask(jobs, client, on_result, runner=runner)
        finally:
            client.close()
    else:
        _run_local(jobs, workers or os.cpu_count() or 1, on_result, episodes_per_worker, runner=runner)
    rows.sort(key=episode_key)
    return rows


def run_bench(kinds, planners, seeds, out, *, workers: int | None = None,
              scheduler: str | None = None, duration: float | None = None,
              scenarios: str | Path | None = None, progress: bool = True,
              wall_limit_s: float | None = EPISODE_WALL_LIMIT_S, resume: bool = False,
              episodes_per_worker: int = EPISODES_PER_WORKER,
              runner: Callable[[tuple], dict] = run_job, faults: dict | None = None,
              current_peak: float | None = None, vehicle: str | None = None,
              vessels: int | None = None, html_failures: bool = False) -> list[dict]:
    """Run the whole bench and write episodes.csv, summary.csv, summary.md under `out`.
    Returns the episode rows. `progress`: the progress line on stderr. With `resume`, an
    episode that a previous bench in `out` already ran is taken from its files, not rerun
    (run it with the same options). `faults` (:func:`parse_faults`) are set in every
    episode's scenario, and written to `out`/faults.json; with `current_peak` [m/s] every
    episode gets a random current of that peak drawn from its seed, and with `vehicle`
    that vehicle model, and with `vessels` up to that many vessels crossing the route
    (all three written to `out`/conditions.json). With `html_failures`, every
    episode that did not reach its target is run again and its Meshcat replay written to
    `out`/replays/KIND_PLANNER_SEED.html (:func:`write_failure_replays`)."""
    check_conditions(current_peak, vehicle, vessels)
    conditions = Conditions(faults or {}, current_peak, vehicle, vessels)
    scenario_of = functools.partial(conditioned_job_scenario, conditions) if conditions else job_scenario
    if conditions:
        runner = functools.partial(runner, scenario_of=scenario_of)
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
        try:
            rows = reused + run_jobs(todo, workers=workers, scheduler=scheduler, progress=progress,
                                     on_row=record, episodes_per_worker=episodes_per_worker,
                                     runner=runner)
        except BenchError:   # e.g. a refused scheduler: no journal of nothing is left behind
            if not reused:
                journal.close()
                (out / JOURNAL).unlink()
            raise
    rows.sort(key=episode_key)
    write_outputs(out, rows)
    if faults:
        (out / "faults.json").write_text(json.dumps(faults, indent=1, sort_keys=True) + "\n")
    if conditions.summary():
        (out / "conditions.json").write_text(json.dumps(conditions.summary(), indent=1, sort_keys=True) + "\n")
    (out / JOURNAL).unlink()
    if html_failures:
        write_failure_replays(rows, jobs, out / "replays", scenario_of, progress)
    return rows


def write_failure_replays(rows: list[dict], jobs: list[tuple], directory: Path,
                          scenario_of: Callable[[tuple], object] = job_scenario, progress=None) -> list[Path]:
    """Run every job whose row did not reach its target again (episodes are deterministic:
    the same seed gives the same run) and write its Meshcat replay to
    `directory`/KIND_PLANNER_SEED.html; returns the pages written."""
    from pgoa_drake.experiments.simulation import run_episode
    from pgoa_drake.outputs import replacing
    from pgoa_drake.visualisation.replay import write_html

    by_key = {episode_key(j): j for j in jobs}
    failed = [r for r in rows if r["outcome"] != "reached" and episode_key(r) in by_key]
    written = []
    if failed:
        directory.mkdir(parents=True, exist_ok=True)
    for i, row in enumerate(failed):
        job = by_key[episode_key(row)]
        path = directory / f"{row['kind']}_{row['planner']}_{row['seed']}.html"
        if progress is not None:
            progress.write(f"\rreplay {i + 1}/{len(failed)}: {path.name}")
        episode = run_episode(scenario_of(job))
        with replacing(str(path), "w", encoding="utf-8") as f:
            write_html(episode, f)
        written.append(path)
    if failed and progress is not None:
        progress.write("\n")
    return written
