"""Fuzzing ``pgoa run``: the paper scenarios mutated (keys deleted and added, types changed,
extreme magnitudes, structure rearranged, planner sections swapped in) are either run or
refused with one line ``error: ...`` and exit 2; never a traceback, never another status.

Every case is bounded by limits, not by a clock: ``--duration 1`` (one simulated second)
and the input limits of :mod:`pgoa_drake.limits` cap the work an accepted input can ask for.
"""

import math
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pgoa_drake.cli import main
from pgoa_drake.planners import PLANNERS

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
PAPER = sorted(SCENARIOS.glob("paper_*.yaml"))


class Tagged:
    """A YAML mapping with a type tag (e.g. ``!VortexObstacle``), kept through load and dump."""

    def __init__(self, tag: str, value):
        self.tag, self.value = tag, value


class _Loader(yaml.SafeLoader):
    pass


class _Dumper(yaml.SafeDumper):
    pass


_Loader.add_multi_constructor("!", lambda loader, suffix, node: Tagged(
    "!" + suffix, loader.construct_mapping(node, deep=True) if isinstance(node, yaml.MappingNode)
    else loader.construct_object(node, deep=True)))
_Dumper.add_representer(Tagged, lambda dumper, t: dumper.represent_mapping(t.tag, t.value)
                        if isinstance(t.value, dict) else dumper.represent_scalar(t.tag, str(t.value)))

BASES = [yaml.load(p.read_text(), Loader=_Loader) for p in PAPER]

MAGNITUDES = [0, -1, 1, 2, 3, -1.5, 0.5, 1e-300, 1e-3, 1e308, -1e308, 1e6, 2**31, 2**63, 2**70, -2**63,
              math.nan, math.inf, -math.inf, 80, 100000, 1500.0]
SCALARS = st.one_of(st.sampled_from(MAGNITUDES), st.booleans(), st.none(), st.text(max_size=8),
                    st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True))
KEYS = st.sampled_from(["auv", "sonar", "perception", "guidance", "world", "start", "mission", "obstacles",
                        "random_obstacles", "planner", "seed", "duration", "name", "dt", "n_beams", "bounds",
                        "count", "turns", "radius", "vertices", "speed", "max_speed", "solver", "bogus"])
PLANNER_FIELDS = sorted({(n, f) for n, info in PLANNERS.items()
                         for f in info.config_type.BOUNDS})


def _containers(doc, path=()):
    """(path, container) of every mapping and list in `doc` (tagged mappings included)."""
    inner = doc.value if isinstance(doc, Tagged) else doc
    if isinstance(inner, dict):
        yield path, inner
        for k, v in inner.items():
            yield from _containers(v, path + (k,))
    elif isinstance(inner, list):
        yield path, inner
        for i, v in enumerate(inner):
            yield from _containers(v, path + (i,))


@st.composite
def mutation(draw, doc):
    """Change `doc` (in place) once."""
    containers = list(_containers(doc))
    _, box = draw(st.sampled_from(containers))
    keys = list(box) if isinstance(box, dict) else list(range(len(box)))
    kind = draw(st.sampled_from(["delete", "add", "retype", "magnitude", "restructure", "planner", "repeat"]))
    if kind == "planner":
        name, field = draw(st.sampled_from(PLANNER_FIELDS))
        value = draw(st.one_of(st.sampled_from(MAGNITUDES), SCALARS))
        tag = PLANNERS[name].config_type.__name__
        doc["planner"] = Tagged(f"!{tag}", {field: value})
        return
    if kind == "add" or not keys:
        value = draw(SCALARS)
        if isinstance(box, dict):
            box[draw(KEYS)] = value
        else:
            box.append(value)
        return
    key = draw(st.sampled_from(keys))
    old = box[key]
    if kind == "delete":
        del box[key]
    elif kind == "retype":
        box[key] = draw(st.one_of(SCALARS, st.just([old]), st.just({"x": old}), st.just([])))
    elif kind == "magnitude":
        if isinstance(old, list) and old:
            old[draw(st.integers(0, len(old) - 1))] = draw(st.sampled_from(MAGNITUDES))
        else:
            box[key] = draw(st.sampled_from(MAGNITUDES))
    elif kind == "restructure":
        box[key] = draw(st.sampled_from([[old], {"value": old}, [old, old], None]))
    else:   # repeat a list many times over (as YAML aliases: cheap to write, large once expanded)
        box[key] = [old] * draw(st.sampled_from([2, 10, 1000, 5000]))


@st.composite
def mutated_scenario(draw):
    import copy

    doc = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 4))):
        draw(mutation(doc))
    return yaml.dump(doc, Dumper=_Dumper, sort_keys=False)


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture])
@given(text=mutated_scenario())
def test_mutated_paper_scenarios_run_or_are_refused(text, tmp_path, capsys):
    path = tmp_path / "fuzz.yaml"
    path.write_text(text)
    rc = main(["run", str(path), "--duration", "1", "--json"])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert rc in (0, 2), err
    if rc == 2:
        assert err.startswith(f"error: {path}") and err.endswith("\n") and len(err.splitlines()) == 1, err
        assert out == ""
    else:
        assert err == "" and out.startswith("{")
