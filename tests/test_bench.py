"""`pgoa bench`: files and columns, reproducibility across worker counts and Dask, error rows,
workers that die or hang (tests/bench_faults.py), SIGTERM,
summary statistics on a hand-made table, and the seeded vortex variants."""

import contextlib
import csv
import functools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import bench_faults
import numpy as np
import pytest

from pgoa_drake.experiments import bench
from pgoa_drake.cli import main
from pgoa_drake.experiments.scenario import VortexObstacle, load_scenario, validate_scenario

TESTS = Path(__file__).resolve().parent
SCENARIOS = TESTS.parent / "scenarios"
TINY = ["--kinds", "simple", "--planners", "direct,apf", "--seeds", "1-2", "--duration", "60",
        "--scenarios", str(SCENARIOS)]


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def without_timing(rows):
    return [{k: v for k, v in r.items() if k not in bench.RUN_COLUMNS} for r in rows]


@pytest.fixture(scope="module")
def pool_runs(tmp_path_factory):
    """The tiny bench with 1 and with 2 local workers: {workers: output dir}."""
    out = {}
    for workers in (1, 2):
        d = tmp_path_factory.mktemp(f"bench{workers}")
        assert main(["bench", *TINY, "--workers", str(workers), "--out", str(d)]) == 0
        out[workers] = d
    return out


# -- the local pool -----------------------------------------------------------------------------
def test_bench_writes_files_and_columns(pool_runs):
    d = pool_runs[2]
    rows = read_rows(d / "episodes.csv")
    assert list(rows[0]) == list(bench.COLUMNS)
    assert [(r["kind"], r["planner"], r["seed"]) for r in rows] == [
        ("simple", "apf", "1"), ("simple", "apf", "2"), ("simple", "direct", "1"), ("simple", "direct", "2")]
    for r in rows:
        assert r["outcome"] in ("timeout", "collision", "reached", "stuck"), r
        assert r["error"] == ""
        assert float(r["time_s"]) <= 60.0 + 1e-6
        assert r["scenario"] == "paper_simple_convex"
    summary = read_rows(d / "summary.csv")
    assert [(s["kind"], s["planner"], s["n"]) for s in summary] == [("simple", "apf", "2"), ("simple", "direct", "2")]
    for key in ("success_rate", "collision_rate", "timeout_rate", "stuck_rate", "other_rate",
                "error_rate", "path_length_m_mean", "path_length_m_ci95", "min_clearance_m_mean",
                "min_clearance_m_ci95", "time_in_danger_frac_mean", "aol_rad_per_m_mean",
                "path_length_ratio_mean", "planner_ms_p50", "planner_ms_p99", "wall_s_mean"):
        assert key in summary[0], key
    md = (d / "summary.md").read_text()
    assert "| simple | apf | 2 |" in md and "| simple | direct | 2 |" in md


def test_bench_is_reproducible_across_worker_counts(pool_runs):
    one = read_rows(pool_runs[1] / "episodes.csv")
    two = read_rows(pool_runs[2] / "episodes.csv")
    assert without_timing(one) == without_timing(two)
    assert one != [] and any(r["wall_s"] for r in one)


def test_worker_columns_record_each_worker_and_its_memory(pool_runs):
    rows = bench.read_table(pool_runs[1] / "episodes.csv")
    assert len({r["worker_pid"] for r in rows}) == 1          # one worker ran all four
    assert sorted(r["worker_episode"] for r in rows) == [1, 2, 3, 4]
    for r in rows:
        assert 50.0 < r["worker_rss_mb"] < 4000.0, r
    first, = (r for r in rows if r["worker_episode"] == 1)
    assert first["worker_rss_growth_mb"] == 0.0
    for r in rows:
        assert r["worker_rss_growth_mb"] == pytest.approx(r["worker_rss_mb"] - first["worker_rss_mb"], abs=1e-9)
    mem = bench.memory_growth(rows)
    assert (mem["workers"], mem["max_episodes"]) == (1, 4)
    assert mem["first_rss_mb"] == pytest.approx(first["worker_rss_mb"])


def test_workers_are_recycled(tmp_path):
    jobs = bench.make_jobs(["simple"], ["direct"], [1, 2, 3], SCENARIOS, duration=5.0)
    rows = bench.run_jobs(jobs, workers=1, progress=None, episodes_per_worker=2)
    assert len({r["worker_pid"] for r in rows}) == 2           # 2 episodes, then a new process
    assert sorted(r["worker_episode"] for r in rows) == [1, 1, 2]


def test_compare_episodes_by_hand():
    a = [dict(kind="simple", planner="p", seed=s, outcome="reached", path_length_m=100.0 + s,
              wall_s=1.0, worker_pid=7, min_clearance_m=float("nan")) for s in (1, 2, 3)]
    b = [dict(r, wall_s=9.0, worker_pid=8) for r in a[:2]]   # a subset, other timing and worker
    assert bench.compare_episodes(a, b) == []
    b[1]["path_length_m"] = 0.5
    assert bench.compare_episodes(a, b) == ["simple/p/2 path_length_m: 102.0 != 0.5"]
    assert bench.compare_episodes(a, [dict(a[0], seed=9)]) == ["no episode in common"]


def test_memory_growth_by_hand():
    rows = [dict(worker_pid=1, worker_episode=1, worker_rss_mb=300.0, worker_rss_growth_mb=0.0),
            dict(worker_pid=1, worker_episode=2, worker_rss_mb=330.0, worker_rss_growth_mb=30.0),
            dict(worker_pid=2, worker_episode=1, worker_rss_mb=310.0, worker_rss_growth_mb=0.0),
            dict(worker_pid=None)]
    assert bench.memory_growth(rows) == dict(workers=2, max_episodes=2, first_rss_mb=310.0,
                                             max_growth_mb=30.0)


def test_resume_reuses_the_episodes_an_interrupted_bench_left(pool_runs, tmp_path, capsys):
    full = read_rows(pool_runs[2] / "episodes.csv")
    with open(tmp_path / bench.JOURNAL, "w", newline="") as f:      # as if stopped after 3 rows
        f.write(",".join(bench.COLUMNS) + "\n")
        f.writelines(",".join(r[c] for c in bench.COLUMNS) + "\n" for r in full[:3])
    assert main(["bench", *TINY, "--workers", "1", "--resume", "--out", str(tmp_path)]) == 0
    assert "reusing 3 of 4 episodes" in capsys.readouterr().err
    resumed = read_rows(tmp_path / "episodes.csv")
    assert without_timing(resumed) == without_timing(full)
    assert resumed[:3] == full[:3]                        # taken as they were, worker columns too
    assert resumed[3]["worker_pid"] != full[3]["worker_pid"]   # only the fourth was run again
    assert not (tmp_path / bench.JOURNAL).exists()


def test_resume_refuses_files_of_another_version(tmp_path, capsys):
    (tmp_path / "episodes.csv").write_text("kind,planner,seed,outcome\nsimple,apf,1,reached\n")
    assert main(["bench", *TINY, "--resume", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "episodes.csv" in err and "--resume" in err


def test_a_bench_journals_rows_as_they_arrive(tmp_path, monkeypatch):
    seen = []

    def spy(jobs, workers, on_result, episodes_per_worker, runner):
        for job in jobs:
            on_result(bench.run_job(job))
            seen.append(bench.read_table(tmp_path / bench.JOURNAL))
    monkeypatch.setattr(bench, "_run_local", spy)
    bench.run_bench(["simple"], ["direct"], [1, 2], tmp_path, duration=5.0, scenarios=SCENARIOS,
                    progress=False)
    assert [len(rows) for rows in seen] == [1, 2]
    assert not (tmp_path / bench.JOURNAL).exists() and (tmp_path / "episodes.csv").exists()


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
def test_sigterm_stops_the_workers_and_keeps_the_journal(tmp_path):
    # Synchronised on events, not on sleeps or on racing the bench: every episode after the
    # first waits for a release file that is never made (bench_faults.held_bench), so the bench
    # cannot end by itself; the signal goes once the journal holds the first episode's row.
    out = tmp_path / "out"
    args = ["--kinds", "simple", "--planners", "direct", "--seeds", "1-3", "--duration", "60",
            "--workers", "1", "--scenarios", str(SCENARIOS), "--out", str(out)]
    code = "import sys, bench_faults; sys.exit(bench_faults.held_bench(sys.argv[1], sys.argv[2:]))"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(TESTS), os.environ.get("PYTHONPATH")])))
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path / "never"), *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    journal = out / bench.JOURNAL
    try:
        deadline = time.monotonic() + 300                 # a hang guard only
        while proc.poll() is None and time.monotonic() < deadline and not (
                journal.exists() and len(journal.read_text().splitlines()) >= 2):
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()[1]
        workers = _children(proc.pid)
        assert workers, "no worker process was started"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert "terminated: the finished episodes are in" in err and "Traceback" not in err
    assert [r["seed"] for r in bench.read_table(journal)] == [1]     # what --resume reads
    deadline = time.monotonic() + 60
    while any(map(_alive, workers)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(map(_alive, workers)), "a worker outlived the bench"


def test_a_killed_worker_is_retried_once_then_a_worker_died_row(pool_runs, tmp_path):
    marker = tmp_path / "tries"
    runner = functools.partial(bench_faults.kill_on, str(marker), "apf", 2)
    rows = bench.run_bench(["simple"], ["direct", "apf"], [1, 2], tmp_path / "out", duration=60.0,
                           scenarios=SCENARIOS, progress=False, workers=2, runner=runner)
    died, = (r for r in rows if r["outcome"] == "worker_died")
    assert (died["planner"], died["seed"]) == ("apf", 2)
    assert died["error"] == "WorkerDied: the worker process was killed by SIGKILL, on the first run and on the retry"
    tries = marker.read_text().split()
    assert len(tries) == 2 and tries[0] != tries[1]        # run once more, in a new process
    written = bench.read_table(tmp_path / "out" / "episodes.csv")
    assert len(written) == 4 and not (tmp_path / "out" / bench.JOURNAL).exists()
    normal = [r for r in written if r["outcome"] != "worker_died"]
    assert len(normal) == 3 and all(r["error"] is None for r in normal)
    assert bench.compare_episodes(normal, bench.read_table(pool_runs[2] / "episodes.csv")) == []
    apf, direct = bench.summarise(written)
    assert (apf["error_rate"], apf["other_rate"], direct["error_rate"]) == (0.5, 0.0, 0.0)


def test_workers_that_crash_on_their_way_out_lose_no_episode():
    # Each worker runs one episode, then ends with status 3 while no episode is running:
    # that breaks a pebble pool, which is replaced, and the episode it held is run.
    jobs = bench.make_jobs(["simple"], ["direct"], [1, 2, 3], SCENARIOS, duration=5.0)
    rows = bench.run_jobs(jobs, workers=1, progress=None, episodes_per_worker=1,
                          runner=bench_faults.crash_on_exit)
    assert [r["seed"] for r in rows] == [1, 2, 3]
    assert all(r["outcome"] != "error" and r["error"] is None for r in rows), rows
    assert len({r["worker_pid"] for r in rows}) == 3


def test_the_wall_limit_stops_an_episode_its_alarm_cannot(tmp_path):
    first, second = bench.make_jobs(["simple"], ["direct"], [1, 2], SCENARIOS, duration=5.0)
    stuck = second[:6] + (0.5,)                              # a 0.5 s limit
    runner = functools.partial(bench_faults.hang_on, 2)
    rows = bench.run_jobs([first, stuck], workers=2, progress=None, runner=runner)
    assert [r["seed"] for r in rows] == [1, 2]
    assert rows[0]["outcome"] != "error" and rows[0]["error"] is None
    assert rows[1]["outcome"] == "error"
    assert rows[1]["error"] == "EpisodeWallTimeout: episode over its wall-time limit of 0.5 s (its worker was stopped)"
    assert rows[1]["worker_pid"] is None


def test_episode_that_raises_becomes_an_error_row():
    good, = bench.make_jobs(["simple"], ["direct"], [1], SCENARIOS, duration=20.0)
    bad = (good[0], "no_such_planner") + good[2:]
    rows = bench.run_jobs([bad, good], workers=2, progress=None)
    assert [r["planner"] for r in rows] == ["direct", "no_such_planner"]
    assert rows[0]["outcome"] != "error" and rows[0]["error"] is None
    assert rows[1]["outcome"] == "error"
    assert "no_such_planner" in rows[1]["error"] and "\n" not in rows[1]["error"]
    summary = bench.summarise(rows)
    assert [s["error_rate"] for s in summary] == [0.0, 1.0]


@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="SIGALRM is POSIX")
def test_episode_over_its_wall_limit_becomes_an_error_row(monkeypatch):
    # A real dense PGOA episode (seconds) under a 0.3 s limit. A machine fast enough to finish
    # it first waits for the alarm, so the test hangs on the event, not on the machine's speed.
    from pgoa_drake.experiments import simulation

    real = simulation.run_episode

    def real_then_wait(scenario):
        episode = real(scenario)
        signal.pause()
        return episode

    monkeypatch.setattr(simulation, "run_episode", real_then_wait)
    job, = bench.make_jobs(["dense"], ["pgoa"], [1], SCENARIOS, wall_limit_s=0.3)
    row = bench.run_job(job)                       # in this (main) thread: SIGALRM applies
    assert row["outcome"] == "error"
    assert row["error"] == "EpisodeWallTimeout: episode over its wall-time limit of 0.3 s"
    assert row["worker_pid"] is not None
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)   # the timer is cleared


@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="SIGALRM is POSIX")
def test_a_wall_limit_converted_into_another_error_is_still_a_timeout(monkeypatch):
    # The alarm can land while pybind11 converts a call's arguments, which turns the
    # EpisodeWallTimeout it raises into a TypeError. The row still says timeout. The episode
    # here waits for the alarm itself (signal.pause), and converts it as pybind11 would.
    from pgoa_drake.experiments import simulation

    def converted(scenario):
        try:
            signal.pause()
        except bench.EpisodeWallTimeout:
            raise TypeError("set_value(): incompatible function arguments") from None

    monkeypatch.setattr(simulation, "run_episode", converted)
    job, = bench.make_jobs(["simple"], ["direct"], [1], SCENARIOS, wall_limit_s=0.2)
    row = bench.run_job(job)
    assert row["outcome"] == "error"
    assert row["error"] == "EpisodeWallTimeout: episode over its wall-time limit of 0.2 s"
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    # Another error before the limit is itself.
    monkeypatch.setattr(simulation, "run_episode", lambda scenario: 1 / 0)
    assert bench.run_job(job)["error"] == "ZeroDivisionError: division by zero"


def test_the_wall_limit_holds_on_dask(tmp_path):
    distributed = pytest.importorskip("distributed")
    first, second = bench.make_jobs(["simple"], ["direct"], [1, 2], SCENARIOS, duration=5.0)
    stuck = second[:6] + (0.5,)
    release = tmp_path / "release"
    runner = functools.partial(bench_faults.wait_on, str(release), 2)
    try:
        with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                                      dashboard_address=None) as cluster:
            rows = bench.run_jobs([first, stuck], scheduler=cluster.scheduler_address, runner=runner)
            release.touch()                                   # frees the worker's thread
    finally:
        release.touch()
    assert [r["seed"] for r in rows] == [1, 2]
    assert rows[0]["outcome"] != "error" and rows[0]["error"] is None
    assert rows[1]["outcome"] == "error"
    assert rows[1]["error"] == "EpisodeWallTimeout: episode over its wall-time limit of 0.5 s (its task was cancelled)"


def test_a_killed_dask_worker_gives_a_worker_died_row(tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask

    jobs = bench.make_jobs(["simple"], ["direct"], [1, 2], SCENARIOS, duration=5.0)
    marker = tmp_path / "tries"
    runner = functools.partial(bench_faults.kill_on, str(marker), "direct", 2)
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                     dashboard_address=None) as cluster:
        rows = bench.run_jobs(jobs, scheduler=cluster.scheduler_address, runner=runner)
    assert [(r["seed"], r["outcome"]) for r in rows][1] == (2, "worker_died")
    assert rows[1]["error"].startswith("WorkerDied: ") and "\n" not in rows[1]["error"]
    assert len(marker.read_text().split()) == 2               # the scheduler retried it once
    assert rows[0]["outcome"] != "error" and rows[0]["error"] is None


def test_progress_line_format():
    p = bench.Progress(240)
    assert p.line().startswith("[  0/240]   0% eta ?")
    p.done = 12
    assert p.line().startswith("[ 12/240]   5% eta ")


# -- Dask ----------------------------------------------------------------------------------------
def test_bench_on_a_dask_cluster_matches_the_pool(pool_runs, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        assert main(["bench", *TINY, "--scheduler", cluster.scheduler_address,
                     "--out", str(tmp_path)]) == 0
    assert without_timing(read_rows(tmp_path / "episodes.csv")) == \
        without_timing(read_rows(pool_runs[1] / "episodes.csv"))


def test_scheduler_without_dask_is_one_line_error(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    rc = main(["bench", *TINY, "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2
    assert err.startswith("error: ") and "pip install pgoa-drake[cluster]" in err


# -- bad input ------------------------------------------------------------------------------------
@pytest.mark.parametrize("args, fragment", [
    (["--kinds", "simple,nope"], "--kinds: unknown 'nope'"),
    (["--planners", "pgoa,astar"], "--planners: unknown 'astar'"),
    (["--seeds", "5-2"], "--seeds"),
    (["--seeds", "a"], "--seeds"),
    (["--seeds", "1-10000000000"], "--seeds: more than 100,000 seeds"),
    (["--seeds", "9223372036854775808"], "--seeds: must be an integer >= 0 and <= 2**63 - 1"),
    (["--seeds", "-3"], "--seeds"),
    (["--faults", "sonar.clutter_rate=2"], "--faults: sonar.clutter_rate: must be >= 0 and <= 1"),
    (["--faults", "sonar.nope=1"], "--faults: sonar has no field 'nope'"),
    (["--faults", "auv.max_speed=1"], "--faults: expected SECTION.FIELD=VALUE"),
    (["--faults", "sonar.dropout_prob=lots"], "--faults: sonar.dropout_prob: expected a number"),
    (["--workers", "0"], "--workers"),
    (["--episodes-per-worker", "0"], "--episodes-per-worker: must be >= 1"),
    (["--duration", "-1"], "--duration"),
    (["--episode-timeout", "0"], "--episode-timeout"),
    (["--episode-timeout", "inf"], "--episode-timeout: must be > 0 and <= 604800 s, got inf"),
    (["--episode-timeout", "nan"], "--episode-timeout"),
    (["--scheduler", "localhost"], "--scheduler"),
    (["--scenarios", "/no/such/dir"], "scenarios directory not found"),
])
def test_bad_bench_input_is_one_line_error(args, fragment, capsys, tmp_path):
    rc = main(["bench", "--scenarios", str(SCENARIOS), "--out", str(tmp_path / "o"), *args])
    out, err = capsys.readouterr()
    assert rc == 2
    assert err.startswith("error: ") and err.endswith("\n") and len(err.splitlines()) == 1, err
    assert fragment in err and out == ""
    assert not (tmp_path / "o").exists()


def test_missing_scenario_file_is_one_line_error(capsys, tmp_path):
    rc = main(["bench", "--kinds", "dense", "--scenarios", str(tmp_path), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.splitlines()) == 1 and "paper_dense_convex.yaml" in err


def test_resume_refuses_a_corrupt_journal_in_one_line(tmp_path, capsys):
    (tmp_path / bench.JOURNAL).write_bytes(b"\xff\xfe\x00kind,planner\n\x80\x81")
    assert main(["bench", *TINY, "--resume", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and bench.JOURNAL in err and "--resume" in err


def test_a_refused_scheduler_leaves_no_journal(tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main(["bench", *TINY, "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path)]) == 2
    assert "--scheduler" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_bench_and_run_take_the_same_seeds():
    from pgoa_drake.limits import MAX_SEED

    assert bench.parse_seeds(f"{MAX_SEED - 1}-{MAX_SEED}") == [MAX_SEED - 1, MAX_SEED]
    assert bench.parse_seeds("0") == [0]


def test_faults_are_set_in_every_episode_and_recorded(tmp_path, capsys):
    faults = bench.parse_faults("sonar.clutter_rate=0.01, sonar.dropout_prob=0.05,navigation.drift_fraction=0.005")
    assert faults == {"sonar": {"clutter_rate": 0.01, "dropout_prob": 0.05}, "navigation": {"drift_fraction": 0.005}}
    job = bench.make_jobs(["u_trap"], ["pgoa"], [3], None)[0]
    scenario = bench.conditioned_job_scenario(bench.Conditions(faults), job)
    assert (scenario.sonar.clutter_rate, scenario.sonar.dropout_prob, scenario.navigation.drift_fraction) == \
        (0.01, 0.05, 0.005)
    assert scenario.obstacles == bench.episode_scenario("u_trap", 3, "pgoa").obstacles
    assert main(["bench", *TINY, "--faults", "sonar.ping_loss_prob=0.5", "--out", str(tmp_path)]) == 0
    assert json.loads((tmp_path / "faults.json").read_text()) == {"sonar": {"ping_loss_prob": 0.5}}


def test_run_and_scenario_give_a_conditioned_rows_episode(capsys):
    """``pgoa scenario`` / ``pgoa run`` with --faults, --current and --vehicle give the
    episode the bench ran under those conditions: the same scenario, the same metrics."""
    import functools

    from pgoa_drake.experiments.scenario import dump_scenario, resolve_scenario

    conditions = bench.Conditions(bench.parse_faults("sonar.dropout_prob=0.05"), 0.5, "nomoto")
    options = ["--faults", "sonar.dropout_prob=0.05", "--current", "0.5", "--vehicle", "nomoto"]
    job = bench.make_jobs(["simple"], ["pgoa"], [2], bench.scenarios_dir())[0]
    assert main(["scenario", "--kind", "simple", "--seed", "2", *options]) == 0
    written = capsys.readouterr().out
    assert written == dump_scenario(resolve_scenario(bench.conditioned_job_scenario(conditions, job)))
    job = bench.make_jobs(["simple"], ["pgoa"], [2], bench.scenarios_dir(), duration=40.0)[0]
    assert "!NomotoModel" in written and "!EddyCurrent" in written and "dropout_prob: 0.05" in written
    row = bench.run_job(job, functools.partial(bench.conditioned_job_scenario, conditions))
    assert main(["run", "--kind", "simple", "--seed", "2", "--duration", "40", *options, "--json"]) == 0
    ran = json.loads(capsys.readouterr().out)
    assert row["outcome"] == ran["outcome"] == "timeout"
    for key in ("path_length_m", "min_clearance_m", "max_abs_heading_rate"):
        assert ran[key] == row[key], key
    still = bench.run_job(job)
    assert still["path_length_m"] != row["path_length_m"]          # the conditions were applied


def test_current_and_vehicle_are_set_in_every_episode_and_recorded(tmp_path, capsys):
    from pgoa_drake.config import NomotoModel
    from pgoa_drake.world import currents

    job = bench.make_jobs(["u_trap"], ["pgoa"], [4], None)[0]
    scenario = bench.conditioned_job_scenario(bench.Conditions({}, 0.5, "nomoto"), job)
    assert isinstance(scenario.auv.model, NomotoModel)
    assert currents.peak_speed(scenario.current, scenario.world.bounds) == pytest.approx(0.5)
    again = bench.conditioned_job_scenario(bench.Conditions({}, 0.5, "nomoto"), job)
    assert again.current == scenario.current                       # drawn from the seed
    other = bench.conditioned_job_scenario(bench.Conditions({}, 0.5), bench.make_jobs(["u_trap"], ["pgoa"], [5], None)[0])
    assert other.current != scenario.current
    # Sampled densely, the field never exceeds its peak anywhere, at any time.
    g = np.stack(np.meshgrid(np.linspace(0, 2000, 41), np.linspace(0, 2000, 41)), axis=-1)
    for t in (0.0, 1000.0, 5000.0):
        assert np.hypot(*currents.water_velocity(scenario.current, g, t).T).max() <= 0.5 + 1e-9
    assert main(["bench", *TINY, "--current", "0.3", "--vehicle", "nomoto", "--vessels", "2", "--out", str(tmp_path)]) == 0
    assert json.loads((tmp_path / "conditions.json").read_text()) == {"current_peak_m_s": 0.3, "vehicle": "nomoto",
                                                                      "max_vessels": 2}


@pytest.mark.parametrize("argv,message", [
    (["--current", "0"], "--current: must be > 0 and <= 5 m/s, got 0"),
    (["--current", "nan"], "--current: must be > 0"),
    (["--vehicle", "submarine"], "--vehicle: must be one of kinematic, nomoto, remus, got 'submarine'"),
    (["--vessels", "-1"], "--vessels: must be an integer in [1, 10], got -1"),
])
def test_bad_current_or_vehicle_refused_in_one_line(argv, message, tmp_path, capsys):
    assert main(["bench", *TINY, *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [f"error: {err.strip()[7:]}"] and message in err
    assert not (tmp_path / "o").exists()


def test_parse_seeds():
    assert bench.parse_seeds("1-4") == [1, 2, 3, 4]
    assert bench.parse_seeds("7") == [7]
    assert bench.parse_seeds("1,5-6,3,5") == [1, 3, 5, 6]


# -- statistics on a hand-made table -----------------------------------------------------------------
def _row(outcome, path=None, clear=None, p50=None, p99=None, wall=None, planner="a", kind="simple"):
    return dict(kind=kind, planner=planner, seed=0, outcome=outcome, path_length_m=path,
                path_length_ratio=None if path is None else path / 100.0, min_clearance_m=clear,
                time_in_danger_frac=0.0 if clear is not None else None,
                aol_rad_per_m=0.01 if clear is not None else None,
                planner_ms_p50=p50, planner_ms_p99=p99, wall_s=wall)


def test_summary_statistics_by_hand():
    rows = [_row("reached", 100.0, 10.0, 1.0, 10.0, 1.0),
            _row("reached", 200.0, 20.0, 2.0, 20.0, 2.0),
            _row("reached", 300.0, 30.0, 3.0, 30.0, 3.0),
            _row("collision", 50.0, 40.0, 4.0, 100.0, 6.0),
            _row("error"),
            _row("out_of_bounds", 70.0, 5.0, 1.0, 1.0, 1.0, planner="b"),
            _row("stuck", 80.0, 15.0, 3.0, 3.0, 3.0, planner="b")]
    a, b = bench.summarise(rows)
    assert (a["planner"], a["n"], b["planner"], b["n"]) == ("a", 5, "b", 2)
    assert a["success_rate"] == pytest.approx(0.6)
    assert a["collision_rate"] == pytest.approx(0.2) and a["error_rate"] == pytest.approx(0.2)
    assert a["timeout_rate"] == 0 and a["stuck_rate"] == 0 and a["other_rate"] == 0
    assert b["other_rate"] == pytest.approx(0.5) and b["stuck_rate"] == pytest.approx(0.5)
    # path length over the 3 reached: mean 200, s = 100, t_{0.975,2} = 4.3027
    assert a["path_length_m_mean"] == pytest.approx(200.0)
    assert a["path_length_m_ci95"] == pytest.approx(4.3027 * 100.0 / math.sqrt(3))
    assert a["path_length_m_n"] == 3
    assert a["path_length_ratio_mean"] == pytest.approx(2.0)
    # clearance over the 4 that ran: mean 25, s = sqrt(500/3), t_{0.975,3} = 3.1824
    assert a["min_clearance_m_mean"] == pytest.approx(25.0)
    assert a["min_clearance_m_ci95"] == pytest.approx(3.1824 * math.sqrt(500 / 3) / 2)
    assert a["min_clearance_m_n"] == 4
    assert a["aol_rad_per_m_ci95"] == pytest.approx(0.0)
    assert a["planner_ms_p50"] == pytest.approx(2.5)       # median of 1, 2, 3, 4
    assert a["planner_ms_p99"] == pytest.approx(25.0)      # median of 10, 20, 30, 100
    assert a["planner_ms_p99_max"] == pytest.approx(100.0)
    assert a["wall_s_mean"] == pytest.approx(3.0)
    assert math.isnan(b["path_length_m_mean"]) and b["path_length_m_n"] == 0
    md = bench.summary_markdown([a, b])
    assert "| simple | a | 5 | 60% | 20% | 0% | 0% | 0% | 20% | 200 ± 248 |" in md
    assert "| simple | b | 2 | 0% | 0% | 0% | 50% | 50% | 0% | - |" in md


def test_t_critical_values():
    assert bench.t975(1) == pytest.approx(12.7062)
    assert bench.t975(30) == pytest.approx(2.0423)
    assert bench.t975(31) == pytest.approx(2.0395, abs=2e-4)
    assert bench.t975(100) == pytest.approx(1.9840, abs=2e-4)
    m, ci, n = bench.mean_ci([5.0])
    assert (m, n) == (5.0, 1) and math.isnan(ci)
    m, ci, n = bench.mean_ci([None, float("nan"), 1.0, 3.0])
    assert (m, n) == (2.0, 2) and ci == pytest.approx(12.7062 * math.sqrt(2) / math.sqrt(2))


# -- vortex variants -----------------------------------------------------------------------------
def _vortex(s):
    return next(o for o in s.obstacles if isinstance(o, VortexObstacle))


def test_vortex_variant_is_valid_deterministic_and_seed_dependent():
    paper = load_scenario(SCENARIOS / "paper_vortex.yaml")
    v0 = _vortex(paper)
    assert bench.vortex_variant(paper, 0) is paper
    layouts = set()
    for seed in range(1, 21):
        s = bench.vortex_variant(paper, seed)
        validate_scenario(s)
        assert s == bench.vortex_variant(paper, seed)   # deterministic
        v = _vortex(s)
        assert abs(v.mouth_deg - v0.mouth_deg) <= 30.0
        assert all(abs(a - b) <= 40.0 for a, b in zip(v.centre, v0.centre))
        assert 0.9 <= v.inner_radius / v0.inner_radius <= 1.1
        assert 0.9 <= v.pitch / v0.pitch <= 1.1
        assert all(abs(a - b) <= 40.0 for a, b in zip(s.start.position, paper.start.position))
        # the detect target moves with the centre and stays inside; the end point does not move
        assert math.dist(s.mission[0].position, v.centre) == pytest.approx(
            math.dist(paper.mission[0].position, v0.centre), abs=1e-9)
        assert s.mission[1].position == paper.mission[1].position
        layouts.add((tuple(v.centre), v.mouth_deg, tuple(s.start.position)))
    assert len(layouts) == 20
    assert paper == load_scenario(SCENARIOS / "paper_vortex.yaml")   # input not mutated


def test_unwritable_out_fails_before_running(capsys, tmp_path):
    (tmp_path / "afile").write_text("")
    rc = main(["bench", *TINY, "--out", str(tmp_path / "afile" / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: ") and len(err.splitlines()) == 1, err


def test_the_paper_kinds_are_found_from_any_directory(tmp_path, monkeypatch):
    """Without ./scenarios, the repository's scenarios/ beside the package (a notebook runs
    in notebooks/, and the Gymnasium environment takes kind='simple' from anywhere)."""
    monkeypatch.chdir(tmp_path)
    found = bench.scenarios_dir()
    assert found == Path(bench.__file__).resolve().parents[3] / "scenarios"
    assert (found / bench.KINDS["simple"]).is_file()


def test_read_tables_joins_files_keeps_the_seeds_and_names_a_missing_file(tmp_path):
    rows = [{"kind": "simple", "planner": "pgoa", "seed": s, "outcome": "reached"} for s in (1, 2, 3)]
    for name, part in (("a.csv", rows[:2]), ("b.csv", rows[2:])):
        with open(tmp_path / name, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(part)
    paths = [tmp_path / "a.csv", tmp_path / "b.csv"]
    assert [r["seed"] for r in bench.read_tables(paths)] == [1, 2, 3]
    assert [r["seed"] for r in bench.read_tables(paths, "2-3")] == [2, 3]
    with pytest.raises(bench.BenchError, match="missing.csv: No such file"):
        bench.read_tables([tmp_path / "missing.csv"])
