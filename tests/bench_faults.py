"""Episodes that fail the way real workers do, for the bench's fault tests.

Each is a `runner` for :func:`pgoa_drake.experiments.bench.run_jobs`: a module-level function (bound with
functools.partial), so the pool sends it to its worker processes by reference and the fault
happens in the worker itself. Run as ``python -c 'import bench_faults; ...held_bench(ARGS)'``
for a ``pgoa bench`` whose episodes after the first wait for a release file.
"""

import atexit
import ctypes
import functools
import os
import signal
import time
from pathlib import Path

from pgoa_drake.experiments import bench


def kill_on(marker: str, planner: str, seed: int, job: tuple) -> dict:
    """run_job, except that episode (planner, seed) notes its try in `marker`, then SIGKILLs
    its own worker process."""
    if (job[1], job[2]) == (planner, seed):
        with open(marker, "a") as f:
            f.write(f"{os.getpid()}\n")
        os.kill(os.getpid(), signal.SIGKILL)
    return bench.run_job(job)


def crash_on_exit(job: tuple) -> dict:
    """run_job, after which the worker process ends with exit status 3 when it exits, as
    a native destructor crashing at interpreter shutdown would."""
    atexit.register(os._exit, 3)
    return bench.run_job(job)


def _wait_for(release: str) -> None:
    while not Path(release).exists():
        time.sleep(0.05)


def hang_on(seed: int, job: tuple) -> dict:
    """run_job, except that episode `seed` hangs in native code (libc sleep) with SIGALRM and
    SIGTERM blocked: its own wall-time alarm is armed but its handler never runs."""
    if job[2] == seed:
        libc = ctypes.CDLL(None)
        with bench._WallLimit(job[6]):
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM, signal.SIGTERM})
            while True:
                libc.sleep(3600)
    return bench.run_job(job)


def wait_on(release: str, seed: int, job: tuple) -> dict:
    """run_job, except that episode `seed` first waits until `release` exists (on Dask, in a
    worker thread, where no alarm can stop it)."""
    if job[2] == seed:
        _wait_for(release)
    return bench.run_job(job)


def hold_after_first(release: str, job: tuple) -> dict:
    """run_job for seed 1; any other episode first waits until `release` exists."""
    if job[2] != 1:
        _wait_for(release)
    return bench.run_job(job)


def held_bench(release: str, args: list[str]) -> int:
    """``pgoa bench ARGS`` (the real command line, SIGTERM handling and all) with
    :func:`hold_after_first` as the runner."""
    from pgoa_drake import cli

    bench.run_bench = functools.partial(bench.run_bench,
                                        runner=functools.partial(hold_after_first, release))
    return cli.main(["bench", *args])
