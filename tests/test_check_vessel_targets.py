"""benchmarks/check_vessel_targets.py on hand-made episode tables."""

import importlib.util
from pathlib import Path

from pgoa_drake.experiments import bench

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "check_vessel_targets.py"
spec = importlib.util.spec_from_file_location("check_vessel_targets", SCRIPT)
check = importlib.util.module_from_spec(spec)
spec.loader.exec_module(check)


def row(kind, seed, outcome="reached", cpa=40.0, below=0):
    return dict(kind=kind, planner="pgoa", seed=seed, outcome=outcome, moving_encounters=1, moving_cpa_m=cpa,
                cpa_below_ds=below, colreg_encounters=0, colreg_kept=0,
                collision_with="moving" if outcome == "collision" else None)


def test_kinds_keeps_only_the_kinds_named(tmp_path, capsys):
    path = tmp_path / "episodes.csv"
    rows = [row("vessel_crossing", s) for s in (1001, 1002)] + [row("vessel_overtaken", 1001, "collision", 2.0, 1)]
    bench.write_csv(path, rows, bench.COLUMNS)
    assert check.main([str(path), "--seeds", "1001-1002"]) == 0
    out = capsys.readouterr().out
    assert "| pgoa | 66.7 % **FAIL** | 1 **FAIL** | 66.7 % **FAIL** |" in out
    assert check.main([str(path), "--seeds", "1001-1002", "--kinds", "vessel_crossing"]) == 0
    out = capsys.readouterr().out
    assert "vessel_overtaken" not in out and "| pgoa | 100.0 % PASS | 0 PASS | 100.0 % PASS |" in out
