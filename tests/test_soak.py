"""The soak benchmark's draws: reproducible, valid, and every perturbation applied."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "soak.py"
spec = importlib.util.spec_from_file_location("soak", SCRIPT)
soak = importlib.util.module_from_spec(spec)
spec.loader.exec_module(soak)


def test_draws_are_reproducible_and_vary():
    assert soak.draw(7) == soak.draw(7)
    jobs = [soak.draw(i) for i in range(200)]
    assert len({j[0] for j in jobs}) >= 8 and len({j[1] for j in jobs}) >= 6     # kinds, planners


def test_every_drawn_scenario_is_valid_and_perturbed():
    import json

    for i in range(40):
        job = soak.draw(i)
        scenario = soak.soak_scenario(job)          # validated inside: raises if a draw is out of bounds
        changes = json.loads(job[4])
        assert scenario.sonar.range == changes["sonar"]["range"]
        assert scenario.start.speed == changes["start_speed"]
        for field, value in changes["sonar"].items():
            assert getattr(scenario.sonar, field) == value
        for field, value in changes["navigation"].items():
            assert getattr(scenario.navigation, field) == value
        assert [list(c.velocity) for c in scenario.current] == [changes["current"]]
