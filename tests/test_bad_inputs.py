"""A corpus of malformed inputs: each is refused by ``pgoa run`` with exit 2, one line
``error: FILE: FIELD: message`` on stderr, no traceback and no output file.

The field cases are generated from the bounds tables (every field of every scenario and
planner config: wrong type, below, above, NaN, infinite, huge); the rest are written out.
"""

import dataclasses as dc
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pgoa_drake import limits as lim
from pgoa_drake.cli import main
from pgoa_drake.config import AuvConfig, LosConfig, NavigationConfig, PerceptionConfig, SonarConfig
from pgoa_drake.planners import PLANNERS
from pgoa_drake.config import NomotoModel, RemusModel, TrackerConfig
from pgoa_drake.world.currents import EddyCurrent, ShearCurrent, TidalCurrent, UniformCurrent
from pgoa_drake.world.moving import ConstantTurn, ConstantVelocity, MovingObstacle, WaypointPath
from pgoa_drake.experiments.scenario import (RandomObstacles, Scenario, StartConfig, VortexObstacle, WallObstacle,
                                 Waypoint, WorldConfig)

MINIMAL = """\
name: minimal
duration: 2.0
start: {position: [180.0, 180.0]}
mission:
  - {position: [1800.0, 1800.0]}
"""
WALL = "[[500, 900], [900, 500]]"


def _yaml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return ".nan" if math.isnan(v) else (".inf" if v == math.inf else "-.inf" if v == -math.inf else repr(v))
    if isinstance(v, list):
        return "[" + ", ".join(_yaml(x) for x in v) + "]"
    return str(v)


# Where each config's fields go in a scenario: (config class, YAML text putting {field: value}).
SECTIONS = {
    "auv": (AuvConfig, lambda kv: f"auv: {{{kv}}}\n"),
    "sonar": (SonarConfig, lambda kv: f"sonar: {{{kv}}}\n"),
    "perception": (PerceptionConfig, lambda kv: f"perception: {{{kv}}}\n"),
    "guidance": (LosConfig, lambda kv: f"guidance: {{{kv}}}\n"),
    "navigation": (NavigationConfig, lambda kv: f"navigation: {{{kv}}}\n"),
    "world": (WorldConfig, lambda kv: f"world: {{{kv}}}\n"),
    "start": (StartConfig, None),
    "mission[0]": (Waypoint, None),
    "random_obstacles": (RandomObstacles, lambda kv: f"random_obstacles: {{{kv}}}\n"),
    "obstacles[0]:vortex": (VortexObstacle, lambda kv: f"obstacles:\n  - !VortexObstacle {{{kv}}}\n"),
    "obstacles[0]:wall": (WallObstacle, lambda kv: f"obstacles:\n  - !WallObstacle {{points: {WALL}, {kv}}}\n"),
    "auv.model:nomoto": (NomotoModel, lambda kv: f"auv: {{model: !NomotoModel {{{kv}}}}}\n"),
    "auv.model:remus": (RemusModel, lambda kv: f"auv: {{model: !RemusModel {{{kv}}}}}\n"),
    "current[0]:uniform": (UniformCurrent, lambda kv: f"current:\n  - !UniformCurrent {{{kv}}}\n"),
    "current[0]:shear": (ShearCurrent, lambda kv: f"current:\n  - !ShearCurrent {{{kv}}}\n"),
    # An eddy needs its core radius: given, unless it is the field under test.
    "current[0]:eddy": (EddyCurrent, lambda kv: "current:\n  - !EddyCurrent {"
                        + (kv if kv.startswith("core_radius:") else "core_radius: 50.0, " + kv) + "}\n"),
    "current[0]:tidal": (TidalCurrent, lambda kv: f"current:\n  - !TidalCurrent {{{kv}}}\n"),
    "tracking": (TrackerConfig, lambda kv: f"tracking: {{{kv}}}\n"),
    "moving_obstacles[0]": (MovingObstacle, lambda kv: f"moving_obstacles:\n  - {{{kv}}}\n"),
    "moving_obstacles[0].motion:velocity": (
        ConstantVelocity, lambda kv: f"moving_obstacles:\n  - {{motion: !ConstantVelocity {{{kv}}}}}\n"),
    "moving_obstacles[0].motion:turn": (
        ConstantTurn, lambda kv: f"moving_obstacles:\n  - {{motion: !ConstantTurn {{{kv}}}}}\n"),
    "moving_obstacles[0].motion:path": (
        WaypointPath, lambda kv: f"moving_obstacles:\n  - {{motion: !WaypointPath {{{kv}}}}}\n"),
}
for _name, _info in PLANNERS.items():
    if not _info.settings:
        _tag = "" if _name == "pgoa" else f"!{_info.config_type.__name__} "
        SECTIONS[f"planner:{_name}"] = (_info.config_type, lambda kv, t=_tag: f"planner: {t}{{{kv}}}\n")


def _scenario_text(section: str, key: str, value: str) -> str:
    kv = f"{key}: {value}"
    if section == "start":
        return MINIMAL.replace("start: {position: [180.0, 180.0]}",
                               "start: {position: [180.0, 180.0], " + kv + "}" if key != "position"
                               else "start: {" + kv + "}")
    if section == "mission[0]":
        body = "{position: [1800.0, 1800.0], " + kv + "}" if key != "position" else "{" + kv + "}"
        return MINIMAL.replace("{position: [1800.0, 1800.0]}", body)
    if section == "":
        return "".join(line for line in MINIMAL.splitlines(True) if not line.startswith(f"{key}:")) + kv + "\n"
    if section == "obstacles[0]:wall" and key == "points":
        return MINIMAL + f"obstacles:\n  - !WallObstacle {{{kv}}}\n"
    return MINIMAL + SECTIONS[section][1](kv)


def _range_values(b: lim.Range):
    """(label, YAML value, message fragment) that break Range `b`."""
    if b.integer:
        yield "wrong_type", "abc", "expected an integer"
        yield "float", "1.5", "expected an integer"
        yield "below", str(int(b.lo) - 1), "must be an integer"
        yield "above", str(int(b.hi) + 1), "must be an integer"
        yield "nan", ".nan", "expected an integer"
        return
    yield "wrong_type", "abc", "expected a number"
    yield "list", "[1.0]", "expected"
    yield "below", _yaml(float(b.lo) if b.lo_open else float(b.lo) - 1.0), "must be"
    if b.lo == 0.0 and b.lo_open:
        yield "negative", "-1.5", "must be"
    yield "above", _yaml(float(b.hi) * 2 + 1), "must be"
    yield "huge", "1.0e+308", "must be"
    yield "nan", ".nan", "finite"
    yield "inf", ".inf", "finite"


def _field_cases():
    sections = dict(SECTIONS)
    sections[""] = (Scenario, None)
    for section, (cls, _) in sections.items():
        prefix = section.split(":")[0]
        for name, bound in cls.BOUNDS.items():
            field = f"{prefix}.{name}" if prefix else name
            b = bound.bound if isinstance(bound, (lim.Maybe, lim.Required)) else bound
            values = []
            if isinstance(b, lim.Range):
                values = list(_range_values(b))
            elif isinstance(b, lim.OneOf):
                values = [("unknown", "foo", "must be one of"), ("number", "3", "expected a string")]
            elif isinstance(b, lim.Flag):
                values = [("int", "1", "true or false"), ("string", "maybe", "true or false")]
            elif isinstance(b, lim.Text):
                values = [("number", "5", "expected a string")]
            elif isinstance(b, lim.Items):
                values = [("scalar", "3.0", "expected a list")] + ([("empty", "[]", "needs")] if b.lo else [])
            for label, value, fragment in values:
                yield f"{section}.{name}-{label}", _scenario_text(section, name, value), field, fragment


FIELD_CASES = {case_id: (text, [], field, fragment) for case_id, text, field, fragment in _field_cases()}

BOMB_ROW = "[" + ", ".join(["*p"] * 3001) + "]"
HAND_CASES = {
    # current fields
    "eddy_without_radius": (MINIMAL + "current:\n  - !EddyCurrent {centre: [500.0, 500.0], circulation: 3000.0}\n",
                            [], "current[0].core_radius", "is required"),
    "current_unknown_kind": (MINIMAL + "current:\n  - !RiverCurrent {speed: 1.0}\n", [], "current[0]", "unknown type tag"),
    "current_negative_amplitude": (MINIMAL + "current:\n  - !TidalCurrent {amplitude: -0.5}\n", [],
                                   "current[0].amplitude", "must be >= 0"),
    "current_nan_velocity": (MINIMAL + "current:\n  - !UniformCurrent {velocity: [.nan, 0.0]}\n", [],
                             "current[0].velocity[0]", "finite"),
    # moving obstacles (issue 14)
    "moving_inside_static": (MINIMAL + "obstacles:\n  - {vertices: [[900, 900], [1100, 900], [1100, 1100], [900, 1100]]}\n"
                             "moving_obstacles:\n  - {motion: !ConstantVelocity {position: [1000, 1000]}}\n", [],
                             "moving_obstacles[0]", "starts inside obstacles[0]"),
    "moving_inside_moving": (MINIMAL + "moving_obstacles:\n  - {motion: !ConstantVelocity {position: [1000, 1000]}}\n"
                             "  - {motion: !ConstantTurn {position: [1010, 1000]}}\n", [],
                             "moving_obstacles[1]", "starts inside moving_obstacles[0]"),
    "moving_near_start": (MINIMAL + "moving_obstacles:\n  - {motion: !WaypointPath {points: [[200, 180], [900, 180]]}}\n",
                          [], "moving_obstacles[0]", "within auv.safety_distance"),
    "moving_nan_speed": (MINIMAL + "moving_obstacles:\n  - {motion: !ConstantVelocity {speed: .nan}}\n", [],
                         "moving_obstacles[0].motion.speed", "finite"),
    "moving_negative_speed": (MINIMAL + "moving_obstacles:\n  - {motion: !ConstantTurn {speed: -2.0}}\n", [],
                              "moving_obstacles[0].motion.speed", "must be >= 0"),
    "moving_one_waypoint": (MINIMAL + "moving_obstacles:\n  - {motion: !WaypointPath {points: [[500, 500]]}}\n", [],
                            "moving_obstacles[0].motion.points", "needs 2 to"),
    "moving_flat_shape": (MINIMAL + "moving_obstacles:\n  - {shape: [[0, 0], [10, 0], [20, 0]]}\n", [],
                          "moving_obstacles[0].shape", "degenerate"),
    "moving_unknown_motion": (MINIMAL + "moving_obstacles:\n  - {motion: !Drifting {speed: 1.0}}\n", [],
                              "moving_obstacles[0].motion", "unknown type tag"),
    # cross-field rules
    "start_speed_over_max": (MINIMAL.replace("[180.0, 180.0]}", "[180.0, 180.0], speed: 10.0}")
                             + "auv: {max_speed: 5.0}\n", [], "start.speed", "max_speed"),
    "cruise_over_max": (MINIMAL + "auv: {cruise_speed: 6.0, max_speed: 5.0}\n", [], "auv.cruise_speed", "max_speed"),
    "dwa_short_horizon": (MINIMAL + "planner: !DwaPlannerConfig {horizon_m: 50.0}\n", [], "planner.horizon_m",
                          "half a minimum turning circle"),
    "dwa_default_horizon_wide_turn": (MINIMAL + "auv: {min_turn_radius: 40.0}\n", ["--planner", "dwa"],
                                      "planner.horizon_m", "turning circle"),
    "apf_influence_inside_ds": (MINIMAL + "planner: !ApfPlannerConfig {influence_distance: 25.0}\n", [],
                                "planner.influence_distance", "safety_distance"),
    "pso_min_range_beyond_sonar": (MINIMAL + "planner: !PsoPlannerConfig {min_range: 80.0}\n", [],
                                   "planner.min_range", "sonar.range"),
    "pso_too_many_evaluations": (MINIMAL + "planner: !PsoPlannerConfig {swarm_size: 1000, iterations: 1000}\n", [],
                                 "planner.iterations", "evaluations"),
    "too_many_waypoints": (MINIMAL + "  - &w {position: [1000.0, 1000.0]}\n" + "  - *w\n" * 1000, [], "mission",
                           "needs 1 to 1000"),
    "direct_speed_over_max": (MINIMAL + "planner: !DirectPlannerConfig {speed: 6.0}\n", [], "planner.speed",
                              "max_speed"),
    "route_grid_too_big": (MINIMAL + "world: {bounds: [0.0, 0.0, 20000.0, 20000.0]}\n"
                           "planner: !RoutePlannerConfig {cell: 1.0}\n", [], "planner.cell", "cells"),
    "pgoa_route_grid_too_big": (MINIMAL + "world: {bounds: [0.0, 0.0, 20000.0, 20000.0]}\n"
                                "planner: {route_cell: 0.5}\n", [], "planner.route_cell", "cells"),
    "world_too_wide": (MINIMAL + "world: {bounds: [0.0, 0.0, 30000.0, 2000.0]}\n", [], "world.bounds", "wide"),
    "world_min_over_max": (MINIMAL + "world: {bounds: [2000.0, 0.0, 0.0, 2000.0]}\n", [], "world.bounds", "min < max"),
    "world_bounds_huge": (MINIMAL + "world: {bounds: [-1.0e+308, -1.0e+308, 1.0e+308, 1.0e+308]}\n", [],
                          "world.bounds[0]", "must be"),
    "too_many_logged_values": (MINIMAL.replace("duration: 2.0", "duration: 80000.0")
                               + "auv: {dt: 0.001}\n", [], "duration", "logs"),
    "dt_tiny": (MINIMAL + "auv: {dt: 1.0e-300}\n", [], "auv.dt", "must be"),
    "vortex_thick_walls": (MINIMAL + "obstacles:\n  - !VortexObstacle {pitch: 50.0, thickness: 60.0}\n", [],
                           "obstacles[0].thickness", "pitch"),
    "vortex_million_turns": (MINIMAL + "obstacles:\n  - !VortexObstacle {turns: 1000000.0}\n", [],
                             "obstacles[0].turns", "must be"),
    "vortex_radius_1e308": (MINIMAL + "obstacles:\n  - !VortexObstacle {inner_radius: 1.0e+308}\n", [],
                            "obstacles[0].inner_radius", "must be"),
    "polygon_two_vertices": (MINIMAL + "obstacles:\n  - {vertices: [[500, 500], [600, 600]]}\n", [],
                             "obstacles[0].vertices", "needs 3"),
    "polygon_vertex_1e308": (MINIMAL + "obstacles:\n  - {vertices: [[500, 500], [1.0e+308, 600], [600, 700]]}\n",
                             [], "obstacles[0].vertices[1][0]", "must be"),
    "polygon_too_many_vertices": (MINIMAL + "obstacles:\n  - {vertices: ["
                                  + ", ".join(f"[{500 + 100 * math.cos(k / 1600)}, {500 + 100 * math.sin(k / 1600)}]"
                                              for k in range(10001)) + "]}\n", [], "obstacles[0].vertices",
                                  "needs 3 to 10000"),
    "too_many_obstacles": (MINIMAL + "obstacles:\n" + "  - &o {vertices: [[500, 900], [520, 900], [510, 920]]}\n"
                           + "  - *o\n" * 1000, [], "obstacles", "needs 0 to 1000"),
    "random_count_huge": (MINIMAL + "random_obstacles: {count: 100000}\n", [], "random_obstacles.count", "must be"),
    "random_size_min_over_max": (MINIMAL + "random_obstacles: {size_range: [120.0, 60.0]}\n", [],
                                 "random_obstacles.size_range", "min <= max"),
    "random_blocking_over_count": (MINIMAL + "random_obstacles: {count: 2, blocking: 3}\n", [],
                                   "random_obstacles.blocking", "count"),
    "n_beams_two": (MINIMAL + "sonar: {n_beams: 2}\n", [], "sonar.n_beams", ">= 3"),
    "n_beams_one": (MINIMAL + "sonar: {n_beams: 1}\n", [], "sonar.n_beams", ">= 3"),
    "n_beams_2_70": (MINIMAL + f"sonar: {{n_beams: {2 ** 70}}}\n", [], "sonar.n_beams", "<= 1024"),
    "n_beams_100000": (MINIMAL + "sonar: {n_beams: 100000}\n", [], "sonar.n_beams", "<= 1024"),
    "fov_wide": (MINIMAL + "sonar: {fov_deg: 200.0}\n", [], "perception", "fov_deg"),
    "zones_out_of_order": (MINIMAL + "perception: {l_d: 70.0}\n", [], "perception", "l_d < l_s"),
    "ds_mismatch": (MINIMAL + "perception: {safety_distance: 20.0}\n", [], "perception.safety_distance", "equal"),
    "solver_foo": (MINIMAL + "planner: {solver: foo}\n", [], "planner.solver", "one of snopt, ipopt"),
    "solver_newline": (MINIMAL + 'planner: {solver: "a\\nb"}\n', [], "planner.solver", "one of"),
    "horizon_steps_zero": (MINIMAL + "planner: {horizon_steps: 0}\n", [], "planner.horizon_steps", "must be"),
    "horizon_steps_negative": (MINIMAL + "planner: {horizon_steps: -1}\n", [], "planner.horizon_steps", "must be"),
    "pso_swarm_zero": (MINIMAL + "planner: !PsoPlannerConfig {swarm_size: 0}\n", [], "planner.swarm_size", "must be"),
    "pso_iterations_negative": (MINIMAL + "planner: !PsoPlannerConfig {iterations: -5}\n", [],
                                "planner.iterations", "must be"),
    "apf_k_rep_negative": (MINIMAL + "planner: !ApfPlannerConfig {k_rep: -1.0}\n", [], "planner.k_rep", "must be"),
    "pgoa_step_s_negative": (MINIMAL + "planner: {step_s: -3.0}\n", [], "planner.step_s", "must be"),
    "pgoa_max_iterations_zero": (MINIMAL + "planner: {max_iterations: 0}\n", [], "planner.max_iterations", "must be"),
    "dwa_n_rates_zero": (MINIMAL + "planner: !DwaPlannerConfig {n_rates: 0}\n", [], "planner.n_rates", "must be"),
    "pgoa_turn_steps_zero": (MINIMAL + "planner: {turn_steps: [1, 0]}\n", [], "planner.turn_steps[1]", "must be"),
    "pgoa_turn_steps_float": (MINIMAL + "planner: {turn_steps: [1.5]}\n", [], "planner.turn_steps[0]", "integer"),
    # the file itself
    "alias_bomb": (MINIMAL + "obstacles:\n  - &o {vertices: &v " + BOMB_ROW.replace("*p", "&p [1.0, 2.0]", 1) + "}\n"
                   + "  - *o\n" * 3000, [], "", "YAML nodes"),
    "recursive_alias": (MINIMAL + "world: {bounds: &b [0.0, 0.0, 2000.0, *b]}\n", [], "", "recursive alias"),
    "deep_nesting": (MINIMAL + "world: {bounds: " + "[" * 2000 + "]" * 2000 + "}\n", [], "", "nesting"),
    "over_one_megabyte": (MINIMAL + "description: '" + "x" * 1_000_001 + "'\n", [], "", "larger than"),
    "long_description": (MINIMAL + "description: '" + "x" * 10_001 + "'\n", [], "description", "at most"),
    "bad_yaml": (MINIMAL + "auv: {dt: [\n", [], "", "invalid YAML"),
    "empty": ("", [], "", "empty"),
    "only_comment": ("# nothing\n", [], "", "empty"),
    "top_level_list": ("- 1\n- 2\n", [], "", "mapping"),
    "no_mission": (MINIMAL.replace("mission:\n  - {position: [1800.0, 1800.0]}\n", "mission: []\n"), [],
                   "mission", "needs 1"),
    # command-line values
    "cli_seed_negative": (MINIMAL, ["--seed", "-1"], "seed", "must be"),
    "cli_seed_2_63": (MINIMAL, ["--seed", str(2 ** 63)], "seed", "2**63 - 1"),
    "cli_duration_zero": (MINIMAL, ["--duration", "0"], "duration", "must be"),
    "cli_duration_negative": (MINIMAL, ["--duration", "-5"], "duration", "must be"),
    "cli_duration_nan": (MINIMAL, ["--duration", "nan"], "duration", "finite"),
    "cli_duration_inf": (MINIMAL, ["--duration", "inf"], "duration", "finite"),
    "cli_duration_huge": (MINIMAL, ["--duration", "1e9"], "duration", "must be"),
    "cli_planner_unknown": (MINIMAL, ["--planner", "nope"], "planner", "nope"),
}


# id: (extra args, the path the error names (relative; "" the directory itself), field, fragment)
OUTPUT_CASES = {
    "plot_unknown_extension": (["--plot", "fig.xyz"], "fig.xyz", "--plot", "unknown extension '.xyz'"),
    "plot_no_extension": (["--plot", "fig"], "fig", "--plot", "no extension"),
    "plot_directory": (["--plot", ""], "", "--plot", "is a directory"),
    "plot_missing_directory": (["--plot", "nodir/fig.png"], "nodir/fig.png", "--plot", "no such directory"),
    "log_directory": (["--log", ""], "", "--log", "is a directory"),
    "log_missing_directory": (["--log", "nodir/log.csv"], "nodir/log.csv", "--log", "no such directory"),
    "log_same_as_plot": (["--plot", "same.png", "--log", "same.png"], "same.png", "--log", "--plot path"),
}


def _run_case(tmp_path, capsys, text, extra, outputs=True):
    path = tmp_path / "bad.yaml"
    if text is not None:
        path.write_text(text)
    args = list(extra)
    if outputs:
        args += ["--plot", str(tmp_path / "out.png"), "--log", str(tmp_path / "out.csv")]
    rc = main(["run", str(path), *args])
    out, err = capsys.readouterr()
    return path, rc, out, err


def assert_refused(rc, out, err, source, field, fragment, tmp_path, keep=("bad.yaml",)):
    assert rc == 2, err
    assert "Traceback" not in err
    assert err.endswith("\n") and len(err.splitlines()) == 1, err
    assert err.startswith(f"error: {source}: "), err
    if field:
        assert err.startswith(f"error: {source}: {field}: "), err
    if fragment:
        assert fragment in err, err
    assert out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(keep), "an output file was left behind"


CASES = FIELD_CASES | HAND_CASES


def test_corpus_size():
    assert len(CASES) + len(OUTPUT_CASES) >= 200


def test_minimal_runs(tmp_path, capsys):
    """Every case is MINIMAL plus one fault, so MINIMAL itself must run (and write both outputs)."""
    _, rc, _, err = _run_case(tmp_path, capsys, MINIMAL, [])
    assert rc == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "out.csv", "out.png"]


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_refused(case, tmp_path, capsys):
    text, extra, field, fragment = CASES[case]
    path, rc, out, err = _run_case(tmp_path, capsys, text, extra)
    assert_refused(rc, out, err, path, field, fragment, tmp_path)


@pytest.mark.parametrize("case", list(OUTPUT_CASES), ids=list(OUTPUT_CASES))
def test_output_refused_before_the_run(case, tmp_path, capsys):
    extra, source, field, fragment = OUTPUT_CASES[case]
    extra = [str(tmp_path / a) if i % 2 else a for i, a in enumerate(extra)]
    _, rc, out, err = _run_case(tmp_path, capsys, MINIMAL, extra, outputs=False)
    assert_refused(rc, out, err, tmp_path / source if source else tmp_path, field, fragment, tmp_path)


def test_dev_zero_refused(tmp_path, capsys):
    rc = main(["run", "/dev/zero", "--log", str(tmp_path / "x.csv")])
    out, err = capsys.readouterr()
    assert_refused(rc, out, err, "/dev/zero", "", "larger than", tmp_path, keep=())


@pytest.mark.parametrize("argv, source, field", [
    (["run", "--kind", "simple", "--seed", str(2 ** 63)], "pgoa run", "--seed"),
    (["run", "--kind", "simple", "--seed", "-3"], "pgoa run", "--seed"),
    (["scenario", "--kind", "u_trap", "--seed", "-3"], "pgoa scenario", "--seed"),
    (["run", "--kind", "nope"], "pgoa run", "--kind"),
    (["run", "--kind", "simple", "--current", "9"], "pgoa run", "--current"),
    (["run", "--kind", "simple", "--current", "nan"], "pgoa run", "--current"),
    (["scenario", "--kind", "simple", "--current", "-0.5"], "pgoa scenario", "--current"),
    (["run", "--kind", "simple", "--vehicle", "boat"], "pgoa run", "--vehicle"),
    (["run", "--kind", "simple", "--faults", "sonar.nope=1"], "pgoa run", "--faults"),
    (["scenario", "--kind", "simple", "--faults", "sonar.dropout_prob=2"], "pgoa scenario", "--faults"),
    (["run", "--kind", "simple", "--vessels", "0"], "pgoa run", "--vessels"),
    (["scenario", "--kind", "dense", "--vessels", "11"], "pgoa scenario", "--vessels"),
], ids=["kind_seed_2_63", "kind_seed_negative", "scenario_kind_seed_negative", "unknown_kind",
        "current_too_fast", "current_nan", "scenario_current_negative", "unknown_vehicle", "unknown_fault",
        "scenario_fault_out_of_bounds", "no_vessels", "too_many_vessels"])
def test_cli_kind_refused(argv, source, field, tmp_path, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert_refused(rc, out, err, source, field, "", tmp_path, keep=())


def test_a_vehicle_the_files_auv_cannot_take_is_refused(tmp_path, capsys):
    """--vehicle on a scenario file is checked against the file's auv: a REMUS whose full-fin
    turn is wider than the file's R_turn gets one line, before any output."""
    path = tmp_path / "bad.yaml"
    path.write_text("mission: [{position: [500, 500]}]\nauv: {min_turn_radius: 5.0}\n")
    rc = main(["run", str(path), "--vehicle", "remus", "--log", str(tmp_path / "x.csv")])
    out, err = capsys.readouterr()
    assert_refused(rc, out, err, path, "auv.model", "wider than auv.min_turn_radius", tmp_path)


def test_every_config_field_has_a_bound():
    """check_fields raises TypeError for a field without a bound: the defaults of every config pass."""
    configs = [Scenario(mission=[Waypoint()], obstacles=[VortexObstacle(), WallObstacle([[0, 0], [1, 1]])],
                        random_obstacles=RandomObstacles())]
    configs += [info.config_type() for info in PLANNERS.values()]
    for c in configs:
        lim.check_fields(c)
        for f in dc.fields(c):
            assert f.name in type(c).BOUNDS or dc.is_dataclass(getattr(c, f.name)), f.name


def test_bounds_are_documented():
    """docs/input_limits.md names every size limit of pgoa_drake.limits and every field's bound."""
    doc = (Path(__file__).resolve().parents[1] / "docs" / "input_limits.md").read_text()
    for name in dir(lim):
        if name.startswith(("MAX_", "MIN_")):
            assert f"`{name}`" in doc, name
    for cls, _ in list(SECTIONS.values()) + [(Scenario, None)]:
        for name, bound in cls.BOUNDS.items():
            assert f"| `{name}` | {bound} |" in doc, f"{cls.__name__}.{name}"


@pytest.mark.parametrize("name", [n for n, info in PLANNERS.items() if not info.settings])
def test_every_planner_field_loads_from_yaml(name, tmp_path, capsys):
    """Each planner's full config, every field written out, loads back equal (inherited fields too)."""
    from pgoa_drake.experiments.scenario import dump_scenario, parse_scenario, with_overrides

    scenario = with_overrides(parse_scenario(MINIMAL), planner=name)
    text = dump_scenario(scenario)
    assert all(f"{f.name}:" in text for f in dc.fields(scenario.planner))
    assert parse_scenario(text) == scenario


SUBPROCESS = ("solver_foo", "horizon_steps_zero", "alias_bomb", "dt_tiny", "n_beams_2_70",
              "vortex_million_turns")


@pytest.mark.parametrize("case", SUBPROCESS, ids=SUBPROCESS)
def test_refused_by_the_real_command(case, tmp_path):
    """The installed entry point: exit status 2 (not a signal), one line, no traceback."""
    text, extra, field, fragment = CASES[case]
    (tmp_path / "bad.yaml").write_text(text)
    p = subprocess.run([sys.executable, "-m", "pgoa_drake.cli", "run", "bad.yaml", *extra, "--plot", "o.png"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert_refused(p.returncode, p.stdout, p.stderr, "bad.yaml", field, fragment, tmp_path)


@pytest.mark.parametrize("argv, fragment", [
    (["bench", "--duration", "1e9"], "--duration: must be"),
    (["bench", "--duration", "nan"], "--duration: must be finite"),
    (["figures", "--duration", "-1"], "--duration: must be"),
    (["figures", "--seed", "-1"], "pgoa figures: --seed: must be"),
], ids=["bench_duration_huge", "bench_duration_nan", "figures_duration_negative", "figures_seed_negative"])
def test_bench_and_figures_options_refused(argv, fragment, tmp_path, capsys):
    rc = main([*argv, "--out", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert rc == 2 and out == "" and len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith("error: ") and fragment in err, err
    assert not (tmp_path / "out").exists()


def test_a_failed_write_leaves_nothing(tmp_path, capsys, monkeypatch):
    """A figure that fails half-way through its write leaves neither PATH nor a temporary file."""
    import pgoa_drake.visualisation.plotting

    def failing_plot(episode, f, **kwargs):
        f.write(b"\x89PNG partial")
        raise OSError(28, "No space left on device", "fig.png")

    monkeypatch.setattr(pgoa_drake.visualisation.plotting, "plot_episode", failing_plot)
    (tmp_path / "ok.yaml").write_text(MINIMAL)
    rc = main(["run", str(tmp_path / "ok.yaml"), "--plot", str(tmp_path / "fig.png")])
    out, err = capsys.readouterr()
    assert rc == 2 and out == "" and err == "error: fig.png: No space left on device\n", err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.yaml"]


def test_replacing_writes_whole_files_with_the_usual_mode(tmp_path):
    from pgoa_drake.outputs import replacing

    target = tmp_path / "t.csv"
    target.write_text("old\n")
    with pytest.raises(RuntimeError), replacing(target) as f:
        f.write("new, half")
        raise RuntimeError("stop")
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]
    with replacing(target) as f:
        f.write("new\n")
    assert target.read_text() == "new\n" and sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask


def test_plot_writes_exactly_the_path(tmp_path, capsys):
    """An upper-case extension is still its format, and nothing else is written."""
    (tmp_path / "ok.yaml").write_text(MINIMAL)
    rc = main(["run", str(tmp_path / "ok.yaml"), "--plot", str(tmp_path / "FIG.SVG")])
    assert rc == 0, capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["FIG.SVG", "ok.yaml"]
    assert b"<svg" in (tmp_path / "FIG.SVG").read_bytes()[:500]


def test_check_seed_is_the_rule_scenario_families_uses():
    """check_seed (pgoa run/scenario --seed; for pgoa bench --seeds too) takes exactly the
    seeds generate takes: integers in [0, 2**63 - 1]."""
    from pgoa_drake.experiments.scenario import ScenarioError, check_seed
    from pgoa_drake.experiments.families import generate

    for seed in (0, 1, 2**63 - 1):
        assert check_seed(seed) == seed
    assert generate("u_trap", 2**63 - 1).seed == 2**63 - 1
    for seed in (-1, 2**63, 1.0, True, "3"):
        with pytest.raises(ScenarioError, match="seed: must be an integer"):
            check_seed(seed)
    with pytest.raises(ValueError):
        generate("u_trap", 2**63)
