"""The baselines end to end: selected by YAML tag or on the command line, and the oracle
as a lower bound of every reached path."""

import json
import math
from pathlib import Path

import pytest

from pgoa_drake.cli import main
from pgoa_drake.experiments.metrics import OUTCOMES
from pgoa_drake.planners import PLANNERS
from pgoa_drake.planners.apf import ApfPlannerConfig
from pgoa_drake.planners.dwa import DwaPlannerConfig
from pgoa_drake.planners.pso import PsoPlannerConfig
from pgoa_drake.experiments.scenario import (Scenario, ScenarioError, StartConfig, Waypoint, load_scenario,
                                 parse_scenario)
from pgoa_drake.experiments.simulation import run_episode

SCENARIOS = Path(__file__).parent.parent / "scenarios"
BASE = """
name: tagged
mission:
  - {position: [1800.0, 1800.0], radius: 10.0}
"""


def test_registered_with_descriptions():
    for name, config_type in (("apf", ApfPlannerConfig), ("pso", PsoPlannerConfig), ("dwa", DwaPlannerConfig)):
        info = PLANNERS[name]
        assert info.config_type is config_type and info.name == name
        assert 20 < len(info.description) and "\n" not in info.description


def test_planners_subcommand_lists_every_planner(capsys):
    assert main(["planners"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(PLANNERS)
    for line, info in zip(lines, PLANNERS.values()):
        assert line.endswith(info.description)


@pytest.mark.parametrize("tag, config_type, field, value", [
    ("ApfPlannerConfig", ApfPlannerConfig, "k_rep", 3.0),
    ("PsoPlannerConfig", PsoPlannerConfig, "swarm_size", 12),
    ("DwaPlannerConfig", DwaPlannerConfig, "horizon_m", 100.0),
])
def test_selected_by_yaml_tag(tag, config_type, field, value):
    s = parse_scenario(BASE + f"planner: !{tag} {{{field}: {value}}}\n")
    assert isinstance(s.planner, config_type) and getattr(s.planner, field) == value
    defaults = config_type()
    assert all(getattr(s.planner, f) == getattr(defaults, f) for f in vars(defaults) if f != field)
    with pytest.raises(ScenarioError, match="nonsense"):
        parse_scenario(BASE + f"planner: !{tag} {{nonsense: 1}}\n")


@pytest.mark.parametrize("planner", ["apf", "pso", "dwa", "direct"])
def test_cli_run_gives_an_outcome_and_the_oracle(planner, capsys):
    rc = main(["run", str(SCENARIOS / "paper_simple_convex.yaml"), "--planner", planner,
               "--duration", "120", "--json"])
    m = json.loads(capsys.readouterr().out)
    assert rc == 0 and m["planner"] == planner and m["outcome"] in OUTCOMES
    assert m["oracle_length_m"] == pytest.approx(2297.2, abs=0.5) and m["oracle_error"] is None
    assert m["path_length_ratio"] == pytest.approx(m["path_length_m"] / m["oracle_length_m"])


def test_oracle_is_below_a_reached_path_in_an_empty_world():
    s = Scenario(name="empty", start=StartConfig(position=[180.0, 180.0], psi_deg=90.0),
                 mission=[Waypoint(position=[1800.0, 1800.0], radius=10.0)])
    ep = run_episode(s)
    m = ep.metrics
    assert ep.outcome == "reached"
    assert m["oracle_length_m"] == pytest.approx(math.hypot(1620.0, 1620.0) - 10.0)
    assert m["oracle_length_m"] <= m["path_length_m"] and m["path_length_ratio"] >= 1.0


def test_oracle_is_below_a_baseline_reaching_a_paper_target():
    ep = run_episode(load_scenario(SCENARIOS / "paper_simple_convex.yaml", planner="dwa"))
    m = ep.metrics
    assert ep.outcome == "reached"
    assert m["oracle_length_m"] <= m["path_length_m"]
    assert 1.0 <= m["path_length_ratio"] < 1.5
