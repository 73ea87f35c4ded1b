"""`pgoa figures`: one short scenario gives the trajectory and cost PNGs and the captions."""

from pathlib import Path

import pytest

from pgoa_drake.experiments import bench
from pgoa_drake.cli import main

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
PNG = b"\x89PNG\r\n\x1a\n"


def test_figures_for_one_short_scenario(tmp_path, capsys):
    rc = main(["figures", "--out", str(tmp_path), "--kinds", "simple", "--duration", "30",
               "--seed", "2", "--scenarios", str(SCENARIOS)])
    assert rc == 0, capsys.readouterr().err
    for name in ("fig_simple.png", "fig_cost.png"):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000, name
    readme = (tmp_path / "README.md").read_text()
    assert "fig_simple.png" in readme and "fig_cost.png" in readme
    assert "**path length** in metres" in readme and "**grid cost**" in readme
    costs = (tmp_path / "costs.csv").read_text().splitlines()
    assert costs[0].startswith("kind,planner,seed,outcome,path_length_m,grid_cost")
    assert [c.split(",")[1] for c in costs[1:]] == ["pgoa", "apf", "pso"]
    assert all(c.split(",")[2] == "2" for c in costs[1:])


def test_figures_bad_kind_is_one_line_error(tmp_path, capsys):
    rc = main(["figures", "--out", str(tmp_path), "--kinds", "maze"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: --kinds: unknown 'maze'") and len(err.splitlines()) == 1


def _bench_dir(tmp_path):
    """A bench directory whose summary.csv comes from a hand-made episodes table."""
    rows = []
    for kind in ("simple", "vortex"):
        for planner, outcome in (("pgoa", "reached"), ("apf", "stuck" if kind == "vortex" else "reached")):
            for seed in (1, 2):
                ok = outcome == "reached"
                rows.append(dict(kind=kind, planner=planner, seed=seed, outcome=outcome,
                                 path_length_m=2400.0 + seed if ok else 900.0, grid_cost=3000 + seed,
                                 min_clearance_m=30.0, time_in_danger_frac=0.0, aol_rad_per_m=0.01,
                                 planner_ms_p50=1.0, planner_ms_p99=2.0, wall_s=3.0))
    d = tmp_path / "bench"
    bench.write_outputs(d, rows)
    return d


def test_figures_draw_fig16_over_a_bench(tmp_path, capsys):
    d = _bench_dir(tmp_path)
    rc = main(["figures", "--out", str(tmp_path / "f"), "--kinds", "simple", "--planners", "direct",
               "--duration", "5", "--scenarios", str(SCENARIOS), "--bench", str(d)])
    assert rc == 0, capsys.readouterr().err
    data = (tmp_path / "f" / "fig_cost_bench.png").read_bytes()
    assert data.startswith(PNG) and len(data) > 10_000
    assert "fig_cost_bench.png" in (tmp_path / "f" / "README.md").read_text()


def test_figures_bench_without_summary_is_one_line_error(tmp_path, capsys):
    rc = main(["figures", "--out", str(tmp_path / "f"), "--kinds", "simple", "--bench", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith("error: --bench: ") and "summary.csv" in err
    assert len(err.splitlines()) == 1 and not (tmp_path / "f").exists()


def test_figures_bench_draws_only_the_figures_kinds(tmp_path, capsys):
    """A bench of other kinds than --kinds adds no bars: one line, nothing written."""
    rc = main(["figures", "--out", str(tmp_path / "f"), "--kinds", "dense", "--bench", str(_bench_dir(tmp_path))])
    err = capsys.readouterr().err
    assert rc == 2 and err.strip().endswith("summary.csv: no rows of the kinds dense")
    assert len(err.splitlines()) == 1 and not (tmp_path / "f").exists()


def test_read_table_types_cells(tmp_path):
    rows = bench.read_table(_bench_dir(tmp_path) / "summary.csv")
    vortex_apf = next(r for r in rows if (r["kind"], r["planner"]) == ("vortex", "apf"))
    assert vortex_apf["n"] == 2 and isinstance(vortex_apf["n"], int)
    assert vortex_apf["success_rate"] == 0.0 and vortex_apf["path_length_m_mean"] is None
    simple_pgoa = next(r for r in rows if (r["kind"], r["planner"]) == ("simple", "pgoa"))
    assert simple_pgoa["grid_cost_mean"] == pytest.approx(3001.5)
