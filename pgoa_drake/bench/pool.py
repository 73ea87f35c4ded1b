"""Where the episodes run: a local process pool or a Dask cluster, and the progress line."""

from __future__ import annotations

import time
from collections.abc import Callable

from pgoa_drake.bench.episode import run_job
from pgoa_drake.bench.jobs import BenchError

EPISODES_PER_WORKER = 10
"""Default episodes a local worker runs before it is replaced: pydrake never frees a Python
system, so a worker's memory grows with every episode it runs (docs/design.md sec 6)."""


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
