"""PGOA replanning time and episode wall time on the three paper scenarios, SNOPT and IPOPT.

Targets (issue 4): replanning p50 <= 10 ms and p99 <= 50 ms with SNOPT; a whole paper
episode <= 10 s of wall time on a 2-core machine. Run one episode at a time (no other
load) for honest figures: python benchmarks/bench_pgoa_speed.py [--solvers snopt,ipopt]
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import os

import numpy as np

from pgoa_drake.signals import PlannerDiagnostics, log_view
from pgoa_drake.scenario import load_scenario
from pgoa_drake.simulation import run_episode

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ("paper_simple_convex", "paper_vortex", "paper_dense_convex")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--solvers", default="snopt,ipopt")
    args = ap.parse_args()
    print(f"{'scenario':20s} {'solver':6s} {'outcome':8s} {'min clr':>7s} {'replans':>7s} {'solves':>6s} "
          f"{'ms p50':>7s} {'ms p99':>7s} {'solve p50':>9s} {'solve p99':>9s} {'wall s':>7s}")
    for solver in args.solvers.split(","):
        for name in SCENARIOS:
            s = load_scenario(os.path.join(ROOT, "scenarios", f"{name}.yaml"), planner="pgoa")
            s = dc.replace(s, planner=dc.replace(s.planner, solver=solver))
            ep = run_episode(s)
            m, diag = ep.metrics, log_view(PlannerDiagnostics, ep.log, "planner_diagnostics")
            new = np.flatnonzero(np.diff(diag.replans, prepend=0.0) > 0)
            solved = new[diag.status[new] >= 0]          # status -1: nothing to avoid, no solve
            ms = diag.plan_ms[solved]
            print(f"{name:20s} {solver:6s} {m['outcome']:8s} {m['min_clearance_m']:7.1f} {m['replans']:7d} "
                  f"{len(solved):6d} {m['planner_ms_p50']:7.1f} {m['planner_ms_p99']:7.1f} "
                  f"{np.percentile(ms, 50) if len(ms) else 0:9.1f} {np.percentile(ms, 99) if len(ms) else 0:9.1f} "
                  f"{m['wall_s']:7.1f}")


if __name__ == "__main__":
    main()
