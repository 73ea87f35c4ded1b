"""Where the episodes run: a local process pool or a Dask cluster, and the progress line.

Both enforce each episode's wall-time limit from outside the worker, so that an episode
stuck in native code, or whose worker died, still ends: the local pool is pebble's
ProcessPool, which kills and replaces a worker whose task is over its timeout and reports a
worker that died (SIGKILL, out of memory, a segfault) as ProcessExpired; on Dask the result
is awaited with a timeout and the future cancelled. An episode whose worker died is run
once more, then recorded as outcome ``worker_died``; one over its limit is an ``error`` row.
"""

from __future__ import annotations

import collections
import signal
import time
from collections.abc import Callable

from pgoa_drake.experiments.bench.episode import run_job
from pgoa_drake.experiments.bench.jobs import BenchError
from pgoa_drake.experiments.bench.tables import COLUMNS

EPISODES_PER_WORKER = 300
"""Default episodes a local worker runs before it is replaced. It was 10 while pydrake kept
every system of every episode (3.2 MB each); now that they are freed
(:mod:`pgoa_drake.systems.lifetime`) a worker grows by tens of MB over 300 episodes
(``benchmarks/bench_memory.py``), and a replacement costs a process start and its imports."""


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


WALL_LIMIT_GRACE_S = 10.0
"""Time past an episode's wall-time limit before its worker is stopped from outside: within
the limit the worker's own alarm ends an episode stuck in Python and the worker goes on."""
WORKER_DIED = "worker_died"
"""The outcome of an episode whose worker process died on its run and on its retry."""
_STALL_MARGIN_S = 300.0
_MAX_FRUITLESS_POOLS = 2


def hard_limit_s(job: tuple) -> float | None:
    """The wall time after which the pool gives up on `job` and stops its worker [s]."""
    limit = job[6]
    return None if limit is None else limit + WALL_LIMIT_GRACE_S


def failed_row(job: tuple, outcome: str, error: str) -> dict:
    """The row of an episode that gave no result of its own (worker columns empty)."""
    row = {c: None for c in COLUMNS}
    row.update(kind=job[0], planner=job[1], seed=job[2], outcome=outcome, error=error)
    return row


def _timeout_row(job: tuple, how: str) -> dict:
    return failed_row(job, "error", f"EpisodeWallTimeout: episode over its wall-time limit of "
                                    f"{job[6]:g} s ({how})")


def _died_row(job: tuple, how: str) -> dict:
    return failed_row(job, WORKER_DIED, f"WorkerDied: {how}")


def _exit_how(exitcode) -> str:
    if isinstance(exitcode, int) and exitcode < 0:
        try:
            return f"the worker process was killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            pass
    return f"the worker process ended with exit status {exitcode}"


def _import_episode_code() -> None:
    """Pool initializer: pydrake is imported when a worker starts, not inside an episode's
    wall time."""
    import pgoa_drake.experiments.simulation  # noqa: F401


def _run_local(jobs, workers: int, on_result: Callable[[dict], None],
               episodes_per_worker: int = EPISODES_PER_WORKER, runner=run_job) -> None:
    """Run `jobs` in pebble's ProcessPool of spawned workers, each replaced after
    `episodes_per_worker` episodes (a bound on what a long-lived worker accumulates).

    A worker that dies while no episode runs (e.g. crashing on its way out after its last
    one) breaks a pebble pool: the pool is then replaced and the episodes it held, none of
    which had started, are scheduled again; after _MAX_FRUITLESS_POOLS broken pools in a
    row with no episode finished, the rest are ``worker_died`` rows."""
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    from pebble import ProcessExpired, ProcessPool

    def new_pool():
        return ProcessPool(max_workers=min(workers, len(jobs)) or 1, max_tasks=episodes_per_worker,
                           initializer=_import_episode_code, context=mp.get_context("spawn"))

    limits = [hard_limit_s(j) for j in jobs]
    # Backstop only: pebble ends every running task within its hard limit, so some episode
    # finishes within this; if none does, the pool itself is stuck.
    stall_s = None if None in limits else max(limits) + _STALL_MARGIN_S
    to_submit = collections.deque((job, 1) for job in jobs)
    pending: dict = {}  # future -> (job, attempt)
    pool, fruitless = None, 0
    try:
        while to_submit or pending:
            if pool is None or not pool.active:
                if pool is not None:  # broken: what it held had not started
                    fruitless += 1
                    pool.stop()
                    pool.join()
                    for future, (job, attempt) in pending.items():
                        if future.done() and future.exception() is None:
                            on_result(future.result())
                            fruitless = 0
                        else:
                            to_submit.append((job, attempt))
                    pending.clear()
                    if fruitless > _MAX_FRUITLESS_POOLS:
                        for job, _attempt in to_submit:
                            on_result(_died_row(job, "the pool's workers kept dying before it could run"))
                        return
                pool = new_pool()
            try:
                while to_submit:   # in order: the jobs are seed-major, for the time-left estimate
                    job, attempt = to_submit[0]
                    pending[pool.schedule(runner, args=(job,), timeout=hard_limit_s(job))] = (job, attempt)
                    to_submit.popleft()
            except RuntimeError:  # the pool broke meanwhile: replaced at the top
                continue
            done, _ = wait(pending, timeout=stall_s, return_when=FIRST_COMPLETED)
            if not done:
                for job, _attempt in pending.values():
                    on_result(failed_row(job, "error", f"PoolStalled: no episode ended in {stall_s:g} s"))
                return
            for future in done:
                job, attempt = pending.pop(future)
                try:
                    row = future.result()
                except TimeoutError:
                    row = _timeout_row(job, "its worker was stopped")
                except ProcessExpired as e:
                    if attempt == 1:
                        to_submit.append((job, 2))
                        continue
                    row = _died_row(job, f"{_exit_how(e.exitcode)}, on the first run and on the retry")
                except BrokenProcessPool:
                    to_submit.append((job, attempt))
                    continue
                except Exception as e:  # noqa: BLE001  (e.g. the job did not pickle): a row too
                    row = failed_row(job, "error", f"{type(e).__name__}: {e}".splitlines()[0])
                else:
                    fruitless = 0
                on_result(row)
    finally:
        if pool is not None:
            pool.stop()   # kills the workers of an interrupted bench; at the end there are none busy
            pool.join()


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


def _run_dask(jobs, client, on_result: Callable[[dict], None], runner=run_job) -> None:
    """Run `jobs` on the cluster, no more at a time than it has threads, so that an episode
    starts when it is submitted and its wall-time limit can be counted from then. An episode
    over its hard limit is cancelled (Dask cannot stop its thread: recycle workers with
    ``--lifetime``); one whose worker died is retried by the scheduler (its allowed-failures),
    then recorded as ``worker_died``."""
    import distributed

    slots = max(1, sum(client.nthreads().values()))
    queue = list(reversed(jobs))
    running: dict = {}  # future -> (job, submitted at)
    try:
        while queue or running:
            while queue and len(running) < slots:
                job = queue.pop()
                running[client.submit(runner, job, pure=False)] = (job, time.monotonic())
            now = time.monotonic()
            deadlines = [t0 + hard_limit_s(j) for j, t0 in running.values() if hard_limit_s(j) is not None]
            timeout = max(0.0, min(deadlines) - now) + 0.1 if deadlines else None
            try:
                done = distributed.wait(list(running), timeout=timeout, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = set()
            for future in done:
                job, _ = running.pop(future)
                try:
                    row = future.result()
                except distributed.KilledWorker as e:
                    row = failed_row(job, WORKER_DIED, f"WorkerDied: {e}".splitlines()[0])
                except Exception as e:  # noqa: BLE001  (the job raised outside run_job): a row too
                    row = failed_row(job, "error", f"{type(e).__name__}: {e}".splitlines()[0])
                on_result(row)
            now = time.monotonic()
            for future, (job, t0) in list(running.items()):
                limit = hard_limit_s(job)
                if limit is not None and now - t0 > limit:
                    future.cancel()
                    del running[future]
                    on_result(_timeout_row(job, "its task was cancelled"))
    finally:
        for future in running:
            future.cancel()
