"""The command line: one-line errors for bad input, `pgoa scenario` round trip, `pgoa run` outputs."""

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from pgoa_drake.cli import main
from pgoa_drake.experiments.scenario import (
    PolygonObstacle, dump_scenario, load_scenario, parse_scenario, resolve_scenario,
    with_overrides)

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
SIMPLE = SCENARIOS / "paper_simple_convex.yaml"
ALL = ("paper_simple_convex", "paper_dense_convex", "paper_vortex")
CSV_HEADER = "time,x,y,psi,u,heading_rate_cmd,speed_cmd,nearest_return"

MINIMAL = """\
name: minimal
start: {position: [180.0, 180.0]}
mission:
  - {position: [1800.0, 1800.0]}
"""
SQUARE_AT_START = "[[100, 100], [300, 100], [300, 300], [100, 300]]"


def cli(*args, cwd=None):
    """Run the real CLI as a subprocess; (returncode, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "pgoa_drake.cli", *map(str, args)],
                       cwd=cwd, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def assert_one_line_error(rc, out, err, path, field, fragment):
    assert rc == 2, err
    assert "Traceback" not in err
    assert err.endswith("\n") and len(err.splitlines()) == 1, err
    assert err.startswith(f"error: {path}: "), err
    if field:
        assert err.startswith(f"error: {path}: {field}: "), err
    if fragment:
        assert fragment in err, err
    assert out == ""


# -- bad input ------------------------------------------------------------------------------
# id: (file text, or None for no file; extra CLI args; expected field; a fragment of the message)
BAD = {
    "missing_file": (None, [], "", "no such file"),
    "invalid_yaml": (MINIMAL + "auv: {cruise_speed: [1,\n", [], "", "invalid YAML"),
    "empty_file": ("", [], "", "empty"),
    "unknown_key": (MINIMAL + "durration: 100\n", [], "durration", "unknown key"),
    "misspelt_nested_key": (MINIMAL + "auv:\n  cruise_sped: 3.0\n", [], "auv.cruise_sped",
                            "cruise_speed"),
    "unknown_key_tagged_item": (MINIMAL + "obstacles:\n  - !WallObstacle\n"
                                "    points: [[500, 900], [900, 500]]\n    thicknes: 10\n", [],
                                "obstacles[0].thicknes", "unknown key"),
    "unknown_key_untagged_item": (MINIMAL + "obstacles:\n"
                                  "  - {vertices: [[500, 900], [700, 900], [600, 1000]]}\n"
                                  "  - {vertices: [[900, 500], [900, 700], [1000, 600]], colour: red}\n",
                                  [], "obstacles[1].colour", "unknown key"),
    "duplicate_key": (MINIMAL + "auv: {dt: 0.1}\nauv: {dt: 0.2}\n", [], "auv", "duplicate"),
    "string_for_float": (MINIMAL + "auv: {cruise_speed: fast}\n", [], "auv.cruise_speed", "fast"),
    "float_for_int": (MINIMAL + "sonar: {n_beams: 80.5}\n", [], "sonar.n_beams", "integer"),
    "whole_float_for_int": (MINIMAL + "seed: 3.0\n", [], "seed", "integer"),
    "string_for_int": (MINIMAL + "seed: abc\n", [], "seed", "integer"),
    "list_for_float": (MINIMAL + "duration: [1500]\n", [], "duration", ""),
    "int_for_bool": (MINIMAL + "obstacles:\n  - !VortexObstacle {centre: [900, 1000], clockwise: 1}\n",
                     [], "obstacles[0].clockwise", ""),
    "wrong_type_tagged_item": (MINIMAL + "obstacles:\n  - !WallObstacle {points: [[500, 900], "
                               "[900, 500]], thickness: thick}\n", [], "obstacles[0].thickness", ""),
    "unknown_type_tag": (MINIMAL + "obstacles:\n  - !CircleObstacle {radius: 50}\n", [],
                         "obstacles[0]", "!CircleObstacle"),
    "bowtie": (MINIMAL + "obstacles:\n  - vertices: [[500, 500], [700, 700], [700, 500], [500, 800]]\n",
               [], "obstacles[0]", "simple polygon"),
    "bowtie_symmetric": (MINIMAL + "obstacles:\n  - vertices: [[500, 500], [600, 600], [600, 500], "
                         "[500, 600]]\n", [], "obstacles[0]", ""),
    "collinear": (MINIMAL + "obstacles:\n  - vertices: [[500, 500], [600, 600], [700, 700]]\n", [],
                  "obstacles[0]", "degenerate"),
    "zero_area": (MINIMAL + "obstacles:\n  - vertices: [[500, 500], [600, 500], [600, 500], [500, 500]]\n",
                  [], "obstacles[0]", "degenerate"),
    "two_vertices": (MINIMAL + "obstacles:\n  - vertices: [[500, 500], [600, 600]]\n", [],
                     "obstacles[0].vertices", "3"),
    "start_inside_obstacle": (MINIMAL + f"obstacles:\n  - vertices: {SQUARE_AT_START}\n", [],
                              "start.position", "inside obstacle"),
    "waypoint_inside_obstacle": (MINIMAL + "obstacles:\n  - vertices: [[1700, 1700], [1900, 1700], "
                                 "[1900, 1900], [1700, 1900]]\n", [], "mission[0].position",
                                 "inside obstacle"),
    "second_waypoint_inside_wall": (MINIMAL + "  - {position: [1000.0, 300.0]}\nobstacles:\n"
                                    "  - !WallObstacle {points: [[1000, 200], [1000, 400]], thickness: 20}\n",
                                    [], "mission[1].position", "inside obstacle"),
    "start_outside_world": (MINIMAL.replace("[180.0, 180.0]", "[-5.0, 180.0]"), [],
                            "start.position", "outside"),
    "cruise_speed_zero": (MINIMAL + "auv: {cruise_speed: 0}\n", [], "auv.cruise_speed", "> 0"),
    "cruise_speed_negative": (MINIMAL + "auv: {cruise_speed: -1.5}\n", [], "auv.cruise_speed", "> 0"),
    "avoidance_speed_zero": (MINIMAL + "auv: {avoidance_speed: 0.0}\n", [], "auv.avoidance_speed", "> 0"),
    "planner_speed_negative": (MINIMAL + "planner: !DirectPlannerConfig {speed: -2}\n", [], "planner.speed", "> 0"),
    "sonar_range_zero": (MINIMAL + "sonar: {range: 0}\n", [], "sonar.range", "> 0"),
    "sonar_range_negative": (MINIMAL + "sonar: {range: -80.0}\n", [], "sonar.range", "> 0"),
    "n_beams_zero": (MINIMAL + "sonar: {n_beams: 0}\n", [], "sonar.n_beams", ">= 3"),
    "n_beams_negative": (MINIMAL + "sonar: {n_beams: -4}\n", [], "sonar.n_beams", ">= 3"),
    "nan_speed": (MINIMAL + "auv: {cruise_speed: .nan}\n", [], "auv.cruise_speed", "finite"),
    "NaN_range": (MINIMAL + "sonar: {range: .NaN}\n", [], "sonar.range", "finite"),
    "inf_range": (MINIMAL + "sonar: {range: .inf}\n", [], "sonar.range", "finite"),
    "minus_inf_duration": (MINIMAL + "duration: -.inf\n", [], "duration", "finite"),
    "nan_vertex": (MINIMAL + "obstacles:\n  - vertices: [[500, 500], [.nan, 600], [600, 600]]\n", [],
                   "obstacles[0].vertices[1][0]", "finite"),
    "bad_waypoint_mode": (MINIMAL.replace("1800.0]}", "1800.0], mode: touch}"), [],
                          "mission[0].mode", "touch"),
    "no_mission": ("name: x\n", [], "mission", ""),
    "unsatisfiable_random_obstacles": (MINIMAL + "random_obstacles: {count: 200}\n", [],
                                       "random_obstacles", ""),
    "unknown_planner": (MINIMAL, ["--planner", "nope"], "planner", "nope"),
    "cli_duration_zero": (MINIMAL, ["--duration", "0"], "duration", "> 0"),
    "cli_duration_nan": (MINIMAL, ["--duration", "nan"], "duration", ""),
}
SUBPROCESS = ("missing_file", "invalid_yaml", "misspelt_nested_key", "unknown_key_tagged_item",
              "nan_speed", "unknown_planner")


def _write(tmp_path, text):
    path = tmp_path / "bad.yaml"
    if text is not None:
        path.write_text(text)
    return path


def test_minimal_scenario_is_valid(capsys):
    """The bad-input cases are MINIMAL plus one fault, so MINIMAL itself must be fine."""
    assert parse_scenario(MINIMAL).name == "minimal"


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_input_in_process(case, tmp_path, capsys):
    text, extra, field, fragment = BAD[case]
    path = _write(tmp_path, text)
    rc = main(["run", str(path), *extra])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, path, field, fragment)


@pytest.mark.parametrize("case", SUBPROCESS, ids=SUBPROCESS)
def test_bad_input_subprocess(case, tmp_path):
    text, extra, field, fragment = BAD[case]
    _write(tmp_path, text)
    rc, out, err = cli("run", "bad.yaml", *extra, cwd=tmp_path)
    assert_one_line_error(rc, out, err, "bad.yaml", field, fragment)


@pytest.mark.parametrize("case", ["missing_file", "misspelt_nested_key", "bowtie", "n_beams_zero"])
def test_bad_input_scenario_command(case, tmp_path, capsys):
    text, _, field, fragment = BAD[case]
    path = _write(tmp_path, text)
    rc = main(["scenario", str(path)])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, path, field, fragment)


def test_directory_as_scenario(tmp_path, capsys):
    rc = main(["run", str(tmp_path)])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, tmp_path, "", "")


@pytest.mark.parametrize("argv", [["run", str(SIMPLE), "--seed", "abc"], ["run"],
                                  ["bogus", str(SIMPLE)], ["run", str(SIMPLE), "--duration", "x"]],
                         ids=["seed_not_int", "no_file", "unknown_command", "duration_not_float"])
def test_usage_errors_one_line(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as e:      # argparse's own errors
        code = e.code
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.startswith("error: ") and len(err.splitlines()) == 1 and "Traceback" not in err


def test_unwritable_log_path(tmp_path, capsys):
    bad = tmp_path / "no_such_dir" / "out.csv"
    rc = main(["run", str(SIMPLE), "--duration", "2", "--log", str(bad), "--json"])
    _, err = capsys.readouterr()
    assert rc == 2 and len(err.splitlines()) == 1 and err.startswith("error: ")
    assert str(bad) in err


# -- bugs found by review, now fixed --------------------------------------------------------
@pytest.mark.parametrize("argv", [
    ["scenario", str(SIMPLE), "--seed", "-1"],
    ["run", str(SCENARIOS / "paper_vortex.yaml"), "--seed", "-1", "--duration", "1"],
    ["run", str(SCENARIOS / "paper_vortex.yaml"), "--seed", str(2 ** 128), "--duration", "1"],
], ids=["scenario_neg_seed", "run_neg_seed", "run_huge_seed"])
def test_bug_bad_seed_is_one_line_error(argv, capsys):
    rc = main(argv)
    _, err = capsys.readouterr()
    assert rc == 2 and "seed" in err and len(err.splitlines()) == 1


def test_bug_non_utf8_file(tmp_path, capsys):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(MINIMAL.replace("minimal", "caf\xe9").encode("latin-1"))
    rc = main(["scenario", str(path)])
    _, err = capsys.readouterr()
    assert rc == 2 and err.startswith(f"error: {path}: ")


@pytest.mark.parametrize("extra, field", [
    ("planner: !FooPlanner {}\n", "planner"),
    ("random_obstacles: !Foo {count: 3}\n", "random_obstacles"),
], ids=["planner_unknown_tag", "random_obstacles_unknown_tag"])
def test_bug_unknown_tag_on_plain_field(extra, field, tmp_path, capsys):
    path = _write(tmp_path, MINIMAL + extra)
    rc = main(["scenario", str(path)])
    out, err = capsys.readouterr()
    assert_one_line_error(rc, out, err, path, field, "")


def test_bug_documented_planner_tag_loads(tmp_path, capsys):
    path = _write(tmp_path, MINIMAL + "planner: !DirectPlannerConfig {}\n")
    assert main(["scenario", str(path)]) == 0, capsys.readouterr().err


def test_bug_symmetric_bowtie_message(tmp_path, capsys):
    path = _write(tmp_path, BAD["bowtie_symmetric"][0])
    main(["scenario", str(path)])
    assert "simple polygon" in capsys.readouterr().err


def test_bug_exponent_float_accepted(tmp_path, capsys):
    path = _write(tmp_path, MINIMAL + "duration: 1.0e3\n")
    assert main(["scenario", str(path)]) == 0, capsys.readouterr().err


# -- pgoa scenario: prints YAML that loads back unchanged -----------------------------------
@pytest.mark.parametrize("seed", [None, 1, 7])
@pytest.mark.parametrize("name", ALL)
def test_scenario_command_round_trip(name, seed, capsys):
    path = SCENARIOS / f"{name}.yaml"
    argv = ["scenario", str(path)] + ([] if seed is None else ["--seed", str(seed)])
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert err == ""
    source = load_scenario(path, seed=seed)
    expected = resolve_scenario(source)
    printed = parse_scenario(out)
    assert printed == expected
    assert printed.random_obstacles is None and "random_obstacles" not in out
    assert printed.seed == (1 if seed is None else seed)
    if source.random_obstacles is not None:
        assert len(printed.obstacles) == source.random_obstacles.count
        assert all(isinstance(o, PolygonObstacle) and len(o.vertices) >= 3 for o in printed.obstacles)
        assert out.count("vertices:") == source.random_obstacles.count
    assert dump_scenario(printed) == out
    # and it is stable: resolving the printed scenario changes nothing
    assert resolve_scenario(printed) == printed


def test_scenario_command_subprocess(tmp_path):
    rc, out, err = cli("scenario", SCENARIOS / "paper_dense_convex.yaml", "--seed", "4", cwd=tmp_path)
    assert rc == 0 and err == ""
    expected = resolve_scenario(load_scenario(SCENARIOS / "paper_dense_convex.yaml", seed=4))
    assert parse_scenario(out) == expected
    # the printed file is itself a scenario file the CLI reads back to the same output
    (tmp_path / "pinned.yaml").write_text(out)
    rc2, out2, _ = cli("scenario", "pinned.yaml", cwd=tmp_path)
    assert rc2 == 0 and out2 == out


def test_scenario_command_seed_overrides_pinned_seed(tmp_path, capsys):
    text = SIMPLE.read_text().replace("  kind: convex\n", "  kind: convex\n  seed: 5\n")
    path = tmp_path / "pinned.yaml"
    path.write_text(text)
    main(["scenario", str(path)])
    pinned = parse_scenario(capsys.readouterr().out)
    main(["scenario", str(path), "--seed", "7"])
    over = parse_scenario(capsys.readouterr().out)
    main(["scenario", str(SIMPLE), "--seed", "7"])
    seven = parse_scenario(capsys.readouterr().out)
    assert over.obstacles != pinned.obstacles
    assert over.obstacles == seven.obstacles and over.seed == 7


# -- pgoa run -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def json_run(tmp_path_factory):
    """One real `pgoa run --json --plot --log` of the simple scenario, 60 s simulated."""
    d = tmp_path_factory.mktemp("run")
    rc, out, err = cli("run", SIMPLE, "--duration", "60", "--json", "--plot", "out.png",
                       "--log", "out.csv", cwd=d)
    return d, rc, out, err


def test_run_json(json_run):
    _, rc, out, err = json_run
    assert rc == 0, err
    assert "Traceback" not in err
    lines = out.strip().splitlines()
    assert len(lines) == 1
    m = json.loads(lines[0])
    assert isinstance(m, dict)
    keys = {"outcome", "path_length_m", "time_s", "min_clearance_m", "time_in_danger_frac",
            "aol_rad_per_m", "max_abs_heading_rate", "planner_ms_p50", "planner_ms_p99", "wall_s",
            "scenario", "planner", "seed"}
    assert keys <= m.keys()
    assert (m["scenario"], m["planner"], m["seed"]) == ("paper_simple_convex", "pgoa", 1)
    assert m["outcome"] in ("reached", "collision", "stuck", "out_of_bounds", "timeout")
    assert 0 < m["time_s"] <= 60.0 + 1e-6
    assert m["path_length_m"] > 0 and 0 <= m["time_in_danger_frac"] <= 1
    assert m["planner_ms_p50"] <= m["planner_ms_p99"]


def test_run_plot_png(json_run):
    d, rc, _, _ = json_run
    assert rc == 0
    data = (d / "out.png").read_bytes()
    assert len(data) > 1000 and data.startswith(b"\x89PNG\r\n\x1a\n")


def test_run_log_csv(json_run):
    d, rc, out, _ = json_run
    assert rc == 0
    text = (d / "out.csv").read_text()
    assert text.splitlines()[0] == CSV_HEADER
    rows = list(csv.DictReader(text.splitlines()))
    # one row per logged sample of the same (deterministic) episode
    from pgoa_drake.experiments.simulation import run_episode
    scenario = with_overrides(load_scenario(SIMPLE), duration=60)
    episode = run_episode(scenario)
    t = episode.log["t"]
    assert len(rows) == len(t)
    assert [float(r["time"]) for r in rows] == pytest.approx(list(t), abs=1e-3)
    assert float(rows[-1]["time"]) == pytest.approx(json.loads(out)["time_s"], abs=1e-3)
    first = {k: float(v) for k, v in rows[0].items()}
    assert first["time"] == 0.0
    assert [first["x"], first["y"]] == scenario.start.position
    assert first["psi"] == pytest.approx(math.radians(scenario.start.psi_deg))
    assert first["u"] == pytest.approx(scenario.auv.cruise_speed)
    for r in rows:
        vals = [float(v) for v in r.values()]
        assert all(math.isfinite(v) for v in vals)
        assert float(r["nearest_return"]) >= 0.0
    state = episode.log["state"]
    assert [float(rows[-1][k]) for k in ("x", "y", "psi", "u")] == pytest.approx(list(state[-1]))


def test_run_text_summary(tmp_path, capsys):
    log = tmp_path / "t.csv"
    rc = main(["run", str(SCENARIOS / "paper_vortex.yaml"), "--duration", "5", "--log", str(log)])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    assert out.splitlines()[0].startswith("paper_vortex / pgoa / seed 1: ")
    assert f"wrote log: {log}" in out
    assert log.read_text().splitlines()[0] == CSV_HEADER


def test_run_seed_and_planner_flags(capsys):
    rc = main(["run", str(SIMPLE), "--duration", "5", "--seed", "3", "--planner", "direct", "--json"])
    out, _ = capsys.readouterr()
    m = json.loads(out)
    assert rc == 0 and m["seed"] == 3 and m["planner"] == "direct"
    assert m["time_s"] == pytest.approx(5.0)
