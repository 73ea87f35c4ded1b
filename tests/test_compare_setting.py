"""benchmarks/compare_setting.py: its variants, its bench conditions and its bad input."""

import csv
import sys
from pathlib import Path

# Imported by name (not from a file spec): the bench's worker processes unpickle the
# script's scenario function, so they must be able to import its module too.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import compare_setting  # noqa: E402


def test_a_variant_alone_runs_under_the_bench_faults(tmp_path, capsys):
    out = tmp_path / "rows.csv"
    code = compare_setting.main(["--kinds", "simple", "--seeds", "1", "--set", "emergency_rank=widest",
                                 "--faults", "navigation.drift_fraction=0.005", "--without-default",
                                 "--workers", "1", "--out", str(out)])
    assert code == 0
    rows = list(csv.DictReader(out.open()))
    assert [(r["kind"], r["seed"], r["variant"]) for r in rows] == [("simple", "1", "emergency_rank=widest")]
    assert rows[0]["outcome"] == "reached"
    assert "emergency_rank=widest" in capsys.readouterr().out


def test_bad_settings_and_faults_get_one_line_and_exit_2(tmp_path, capsys):
    out = tmp_path / "rows.csv"
    common = ["--kinds", "simple", "--seeds", "1", "--out", str(out)]
    for extra, message in ((["--without-default"], "give at least one --set"),
                           (["--set", "no_such_field=1"], "not a PgoaPlannerConfig field"),
                           (["--set", "emergency_rank=widest;no_such_field=1"], "no_such_field: not a"),
                           (["--set", "emergency_rank=widest;colreg"], "expected FIELD=VALUE, got 'colreg'"),
                           (["--set", "emergency_rank=widest", "--faults", "sonar.bogus=1"], "no field 'bogus'"),
                           (["--planner", "dwa", "--set", "emergency_rank=widest"], "not a DwaPlannerConfig field"),
                           (["--planner", "nope", "--set", "x=1"], "unknown planner 'nope'")):
        assert compare_setting.main(common + extra) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and err.count("\n") == 1
    assert not out.exists()


def test_one_variant_may_change_several_fields(tmp_path):
    out = tmp_path / "rows.csv"
    assert compare_setting.main(["--kinds", "simple", "--seeds", "1", "--without-default", "--workers", "1",
                                 "--set", "emergency_rank=widest;turn_lag_s=null", "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert [r["variant"] for r in rows] == ["emergency_rank=widest;turn_lag_s=null"]
    from pgoa_drake.experiments import bench
    job = bench.make_jobs(["simple"], ["pgoa"], [1], bench.scenarios_dir(None))[0]
    planner = compare_setting._with_settings({("", "emergency_rank"): "widest", ("", "k_safety"): 3.0}, None, job).planner
    assert planner.emergency_rank == "widest" and planner.k_safety == 3.0


def test_another_planner_with_its_own_setting(tmp_path):
    from pgoa_drake.experiments import bench
    from pgoa_drake.planners.dwa import DwaPlannerConfig
    job = bench.make_jobs(["simple"], ["dwa"], [1], bench.scenarios_dir(None))[0]
    scenario = compare_setting._with_settings({("", "predict_current"): True}, bench.Conditions({}, 0.5), job)
    assert isinstance(scenario.planner, DwaPlannerConfig) and scenario.planner.predict_current
    assert scenario.current                                   # under the bench's current
    out = tmp_path / "rows.csv"
    assert compare_setting.main(["--planner", "dwa", "--kinds", "simple", "--seeds", "1",
                                 "--set", "predict_current=true", "--current", "0.5", "--without-default",
                                 "--workers", "1", "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert [(r["kind"], r["seed"], r["variant"]) for r in rows] == [("simple", "1", "predict_current=true")]


def test_the_summary_adds_the_vessel_figures_when_there_are_encounters(capsys):
    row = dict(kind="vessel_crossing", variant="default", outcome="reached", min_clearance_m=30.0,
               path_length_ratio=1.1, moving_encounters=2, moving_cpa_m=21.0, cpa_below_ds=1,
               colreg_encounters=1, colreg_kept=0, collision_with="")
    compare_setting._summary([row, dict(row, variant="x=1", moving_cpa_m=35.0, cpa_below_ds=0, colreg_kept=1)], 25.0)
    lines = capsys.readouterr().out.splitlines()
    table = lines[lines.index("") + 2:]
    assert table[0].split() == ["vessel_crossing", "default", "0", "0", "2", "1", "21.0", "1", "0"]
    assert table[1].split() == ["vessel_crossing", "x=1", "0", "0", "2", "0", "35.0", "1", "1"]
    compare_setting._summary([dict(kind="simple", variant="default", outcome="reached", min_clearance_m=30.0,
                                   path_length_ratio=1.1)], 25.0)
    assert "" not in capsys.readouterr().out.splitlines()          # no vessels: no second table
