"""benchmarks/check_targets.py on hand-made episode tables."""

import importlib.util
from pathlib import Path

import pytest

from pgoa_drake.experiments import bench

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "check_targets.py"
spec = importlib.util.spec_from_file_location("check_targets", SCRIPT)
check_targets = importlib.util.module_from_spec(spec)
spec.loader.exec_module(check_targets)


def row(kind, planner, seed, outcome="reached", ratio=1.0, clearance=30.0):
    return dict(kind=kind, planner=planner, seed=seed, outcome=outcome,
                path_length_ratio=ratio if outcome == "reached" else None, min_clearance_m=clearance)


def write(tmp_path, rows) -> str:
    path = tmp_path / "episodes.csv"
    bench.write_csv(path, rows, bench.COLUMNS)
    return str(path)


def test_kind_row_counts_and_ratio_statistics():
    rows = [row("u_trap", "pgoa", 1, ratio=1.0), row("u_trap", "pgoa", 2, ratio=3.0),
            row("u_trap", "pgoa", 3, outcome="collision", clearance=0.0),
            row("u_trap", "pgoa", 4, ratio=2.0, clearance=24.0)]
    s = check_targets.kind_row(rows)
    assert s["n"] == 4 and s["reached"] == 0.75 and s["collisions"] == 1
    assert s["min_clearance"] == 0.0 and s["below"] == 2          # 0.0 and 24.0 < 24.5
    assert s["median"] == 2.0 and s["p95"] == pytest.approx(2.9)  # numpy's linear percentile


def test_targets_pass_and_fail(tmp_path, capsys):
    good = [row(k, "pgoa", s, ratio=1.01) for k in ("simple", "dense", "u_trap") for s in (1001, 1002)]
    assert check_targets.main([write(tmp_path, good), "--seeds", "1001-1002"]) == 0
    out = capsys.readouterr().out
    assert "FAIL" not in out and out.count("PASS") == 7

    bad = good + [row("u_trap", "pgoa", 1003, clearance=20.0, ratio=2.5)]
    assert check_targets.main([write(tmp_path, bad), "--seeds", "1001-1003"]) == 0
    out = capsys.readouterr().out
    assert "FAIL  min clearance" in out and "FAIL  trap families: p95" in out
    assert "PASS  0 collisions" in out


def test_compare_uses_only_seeds_every_planner_ran(tmp_path, capsys):
    rows = [row("spiral", "pgoa", s, ratio=1.2) for s in (1001, 1002, 1003)]
    rows += [row("spiral", "apf", 1001, outcome="timeout"), row("spiral", "apf", 1002, ratio=1.5)]
    assert check_targets.main([write(tmp_path, rows), "--compare", "pgoa,apf", "--seeds", "1001-1300"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[2] == "| spiral | pgoa | 2 | 100.0% | 0 | 0 | 0 | 30.0 | 0 | 1.200 | 1.200 |"
    assert lines[3] == "| spiral | apf | 2 | 50.0% | 0 | 1 | 0 | 30.0 | 0 | 1.500 | 1.500 |"
    assert lines[-2:] == ["| pgoa | 2 | 100.0% | 0 | 0 | 1.200 | 1.200 |", "| apf | 2 | 50.0% | 0 | 0 | 1.500 | 1.500 |"]


def test_a_planner_without_episodes_is_an_error(tmp_path, capsys):
    path = write(tmp_path, [row("simple", "pgoa", 1001)])
    assert check_targets.main([path, "--compare", "pgoa,dwa"]) == 2
    assert capsys.readouterr().err.strip() == "error: no dwa episode with seeds 1001-1300"
