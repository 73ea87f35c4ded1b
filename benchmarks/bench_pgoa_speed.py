"""PGOA replanning time, per mode, and episode wall time on the three paper scenarios.

Targets: replanning p99 <= 10 ms with SNOPT on every paper scenario, and the paper vortex
episode <= 4 s of wall time on the 2-core reference machine (issue 11). Run one episode at
a time (no other load) for honest figures:

    python benchmarks/bench_pgoa_speed.py [--solvers snopt,ipopt] [--planners pgoa,pgoa_paper] \
        [--set FIELD=VALUE ...]

``--set`` changes a field of the planner's config in every episode (the value read as YAML),
to measure a setting against the default.

The first table has one row per (planner, solver, scenario); the second splits the
replans of each episode by the mode PGOA was in (planner_diagnostics field ``mode``).
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import os
import sys

import yaml

import numpy as np

from pgoa_drake.planners.pgoa.modes import Mode
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.signals import PlannerDiagnostics, log_view
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.planners import PLANNERS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ("paper_simple_convex", "paper_vortex", "paper_dense_convex")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", default="snopt,ipopt")
    ap.add_argument("--planners", default="pgoa")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    args = ap.parse_args()
    overrides = {}
    for item in args.set:
        field, sep, value = item.partition("=")
        try:
            overrides[field] = yaml.safe_load(value) if sep else None
        except yaml.YAMLError:
            print(f"error: --set: {item}: the value is not YAML", file=sys.stderr)
            sys.exit(2)
        for planner in args.planners.split(","):
            config = PLANNERS[planner].config_type if planner in PLANNERS else None
            if not sep or config is None or field not in {f.name for f in dc.fields(config)}:
                print(f"error: --set: {item}: not FIELD=VALUE of a field of {planner}'s config", file=sys.stderr)
                sys.exit(2)
    per_mode = []
    print(f"{'planner':10s} {'scenario':20s} {'solver':6s} {'outcome':8s} {'min clr':>7s} {'replans':>7s} "
          f"{'solves':>6s} {'ms p50':>7s} {'ms p99':>7s} {'solve p50':>9s} {'solve p99':>9s} {'wall s':>7s}")
    for planner in args.planners.split(","):
        for solver in args.solvers.split(","):
            for name in SCENARIOS:
                s = load_scenario(os.path.join(ROOT, "scenarios", f"{name}.yaml"), planner=planner)
                s = dc.replace(s, planner=dc.replace(s.planner, solver=solver, **overrides))
                ep = run_episode(s)
                m, diag = ep.metrics, log_view(PlannerDiagnostics, ep.log, "planner_diagnostics")
                new = np.flatnonzero(np.diff(diag.replans, prepend=0.0) > 0)
                solved = new[diag.status[new] >= 0]          # status -1: nothing to avoid, -2: reused
                ms = diag.plan_ms[solved]
                print(f"{planner:10s} {name:20s} {solver:6s} {m['outcome']:8s} {m['min_clearance_m']:7.1f} "
                      f"{m['replans']:7d} {len(solved):6d} {m['planner_ms_p50']:7.1f} {m['planner_ms_p99']:7.1f} "
                      f"{np.percentile(ms, 50) if len(ms) else 0:9.1f} "
                      f"{np.percentile(ms, 99) if len(ms) else 0:9.1f} {m['wall_s']:7.1f}")
                for mode in Mode:
                    at = new[diag.mode[new] == mode]
                    if len(at):
                        t = diag.plan_ms[at]
                        per_mode.append((planner, name, solver, mode.name, len(at), np.percentile(t, 50),
                                         np.percentile(t, 99)))
    print(f"\n{'planner':10s} {'scenario':20s} {'solver':6s} {'mode':12s} {'replans':>7s} {'ms p50':>7s} {'ms p99':>7s}")
    for planner, name, solver, mode, n, p50, p99 in per_mode:
        print(f"{planner:10s} {name:20s} {solver:6s} {mode:12s} {n:7d} {p50:7.2f} {p99:7.2f}")


if __name__ == "__main__":
    main()
