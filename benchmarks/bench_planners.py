"""Per-replan planning time of every registered planner over one paper episode.

Runs paper_simple_convex (seed 1) to its end with each planner in ``PLANNERS`` (PGOA
included when registered) and prints, per planner, the replan time p50 / p99 / max (the
``plan()`` call, as ``planner_diagnostics.plan_ms`` records it), the number of replans, the
outcome, the path length against the oracle, the minimum clearance and the episode's wall
time.
Run: python benchmarks/bench_planners.py [scenario.yaml] [--seed N] [--planners dwa,pso]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pgoa_drake.experiments import metrics
from pgoa_drake.planners import PLANNERS
from pgoa_drake.experiments.signals import PlannerDiagnostics, log_view
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode

DEFAULT = Path(__file__).resolve().parent.parent / "scenarios" / "paper_simple_convex.yaml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=str(DEFAULT))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--planners", default=",".join(PLANNERS),
                    help="comma-separated planners to run (default: every registered one)")
    args = ap.parse_args()
    names = [n for n in args.planners.split(",") if n]
    unknown = sorted(set(names) - set(PLANNERS))
    if unknown:
        ap.error(f"unknown planner(s) {', '.join(unknown)}; known: {', '.join(PLANNERS)}")
    rows = []
    for name in names:
        ep = run_episode(load_scenario(args.scenario, seed=args.seed, planner=name))
        diag = log_view(PlannerDiagnostics, ep.log, "planner_diagnostics")
        ms = metrics.replan_times_ms(diag.replans, diag.plan_ms)
        m = ep.metrics
        rows.append((name, metrics.percentile(ms, 50), metrics.percentile(ms, 99),
                     float(ms.max()) if len(ms) else 0.0, len(ms), m["outcome"],
                     m["path_length_m"], m["oracle_length_m"], m["min_clearance_m"], m["wall_s"]))
    print(f"{Path(args.scenario).stem}, seed {args.seed}: per-replan plan() time")
    head = ("planner", "p50 ms", "p99 ms", "max ms", "replans", "outcome", "path m", "oracle m", "min clr m",
            "wall s")
    print("{:10s} {:>8s} {:>8s} {:>8s} {:>8s} {:>9s} {:>8s} {:>8s} {:>9s} {:>7s}".format(*head))
    for r in rows:
        print(f"{r[0]:10s} {r[1]:8.3f} {r[2]:8.3f} {r[3]:8.2f} {r[4]:8d} {r[5]:>9s} {r[6]:8.0f} "
              f"{r[7]:8.0f} {r[8]:9.1f} {r[9]:7.2f}")


if __name__ == "__main__":
    main()
