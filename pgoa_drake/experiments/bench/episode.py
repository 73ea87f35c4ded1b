"""One episode as a worker runs it: the wall-time limit, the row, the worker's memory."""

from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Callable

from pgoa_drake.experiments.bench.jobs import Conditions, episode_scenario, with_conditions
from pgoa_drake.experiments.bench.tables import COLUMNS, METRIC_COLUMNS


class EpisodeWallTimeout(BaseException):  # not Exception: no fallback may swallow it
    pass


class _WallLimit:
    """Raise EpisodeWallTimeout in this thread after `seconds` of wall time (SIGALRM: POSIX,
    main thread only, so the local pool's workers; elsewhere, e.g. in a Dask worker's thread,
    no limit), as a context manager. The alarm repeats every 50 ms after the limit: one
    raised inside a solver callback can be swallowed by the solver, the next one outside it
    is not. One raised while pybind11 converts a call's arguments comes out as a TypeError
    instead, so ``expired`` says whether the limit was reached whatever came out."""

    def __init__(self, seconds: float | None):
        self.seconds = seconds
        self.expired = False
        self.message = f"episode over its wall-time limit of {seconds:g} s" if seconds is not None else ""
        self._previous = None

    def _expire(self, signum, frame):
        self.expired = True
        raise EpisodeWallTimeout(self.message)

    def __enter__(self) -> "_WallLimit":
        if (self.seconds is not None and hasattr(signal, "setitimer")
                and threading.current_thread() is threading.main_thread()):
            self._previous = signal.signal(signal.SIGALRM, self._expire)
            signal.setitimer(signal.ITIMER_REAL, self.seconds, 0.05)
        return self

    def __exit__(self, *exc) -> None:
        if self._previous is not None:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._previous)
            self._previous = None


def job_scenario(job: tuple):
    """The scenario of a (kind, planner, seed, path, text, duration, wall_limit_s) job."""
    kind, planner, seed, path, text, duration, _ = job
    return episode_scenario(kind, seed, planner, path=path, text=text, duration=duration)


def conditioned_job_scenario(conditions: Conditions, job: tuple):
    """:func:`job_scenario` in the bench's `conditions`: the ``--faults`` fields set
    (:func:`~pgoa_drake.experiments.bench.jobs.with_faults`), a random current of peak
    ``--current`` drawn from the job's seed, and the ``--vehicle`` model."""
    return with_conditions(job_scenario(job), conditions, seed=job[2])


def run_job(job: tuple, scenario_of: Callable[[tuple], object] = job_scenario) -> dict:
    """Run one (kind, planner, seed, path, text, duration, wall_limit_s) job; never raises.

    An episode that raises, or runs over its wall-time limit, gives a row with outcome
    'error' and the message in 'error'. `scenario_of` builds the job's scenario (a soak
    passes one that perturbs it; raising there is an error row too).
    """
    kind, planner, seed, _, _, _, wall_limit_s = job
    row = {c: None for c in COLUMNS}
    row.update(kind=kind, planner=planner, seed=seed)
    limit = _WallLimit(wall_limit_s)
    try:
        from pgoa_drake.experiments.simulation import run_episode

        scenario = scenario_of(job)
        with limit:
            metrics = run_episode(scenario).metrics
        row.update({k: metrics.get(k) for k in METRIC_COLUMNS})
        row.update(kind=kind, planner=planner, seed=seed)
    except (Exception, EpisodeWallTimeout) as e:  # an episode that raises is a result too
        error = f"EpisodeWallTimeout: {limit.message}" if limit.expired else f"{type(e).__name__}: {e}"
        row.update(outcome="error", error=error.splitlines()[0])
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
