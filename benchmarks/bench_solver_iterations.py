"""What PGOA's iteration cap buys: every solve of one paper episode, solved again under each cap.

    python benchmarks/bench_solver_iterations.py [--scenario paper_vortex] [--caps 2,3,4,6,10] \
        [--solver snopt|ipopt]

Runs the scenario once with PGOA (SNOPT) and keeps every program it solved. Each is then
solved again from the same starts with `--solver` under each cap on its iterations (SNOPT's
major iterations, IPOPT's iterations), and the script
prints, per cap: the evaluations of the cost and distances per solve (total, p50, p99,
max), the solve time (p50, p99; wall time, so quote it on a quiet machine), how far the
result moves from the episode's own cap (the largest relative change of the cost, and of
the first heading rate, which is what the guidance flies), and the solves' statuses (0
converged, 1 stopped at the cap but kept, 2 failed).

It also prints, for the solves that need more major iterations than the next-lower cap,
how many of their evaluations came after one had reached a cost within 1e-5 of where the
solve ended: the share of a hard solve's work that buys nothing.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.planners.pgoa import prediction, program

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class _Counted:
    """prediction.cost_constraint_and_gradients, counting its calls and keeping the costs."""

    def __init__(self, fun):
        self.fun, self.costs = fun, []

    def __call__(self, *args, **kwargs):
        out = self.fun(*args, **kwargs)
        self.costs.append(out[0][0])
        return out


def _settled_after(costs: list[float], final: float, tolerance: float = 1e-5) -> int:
    """Evaluations after the first one whose cost came within `tolerance` (relative) of
    `final` or below it (the line search's trial points in between cost more)."""
    close = np.flatnonzero(np.asarray(costs) <= final + tolerance * max(1.0, abs(final)))
    return len(costs) - 1 - int(close[0]) if len(close) else 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper_vortex", help="a scenario of scenarios/ (default paper_vortex)")
    ap.add_argument("--caps", default="2,3,4,6,10", help="iteration caps to compare")
    ap.add_argument("--solver", default="snopt", choices=program.SOLVERS, help="the solver of the re-solves")
    args = ap.parse_args()
    caps = [int(c) for c in args.caps.split(",")]
    scenario = load_scenario(os.path.join(ROOT, "scenarios", f"{args.scenario}.yaml"), planner="pgoa")
    own_cap = scenario.planner.max_iterations

    solves = []
    solve = program.solve

    def keep(p, guesses, **kwargs):
        solves.append((p, [np.array(g) for g in guesses], kwargs))
        return solve(p, guesses, **kwargs)

    program.solve = keep
    try:
        episode = run_episode(scenario)
    finally:
        program.solve = solve
    print(f"{args.scenario}: {episode.outcome}, {len(solves)} solves, re-solved with {args.solver}; "
          f"changes are against cap {own_cap}")

    counted = _Counted(prediction.cost_constraint_and_gradients)
    prediction.cost_constraint_and_gradients = counted
    results, evals, times, traces = {}, {}, {}, {}
    try:
        for cap in sorted(set(caps) | {own_cap}):
            results[cap], evals[cap], times[cap], traces[cap] = [], [], [], []
            for p, guesses, kwargs in solves:
                counted.costs = []
                start = time.perf_counter()
                results[cap].append(program.solve(p, guesses, **dict(kwargs, solver=args.solver, max_iterations=cap)))
                times[cap].append(1e3 * (time.perf_counter() - start))
                evals[cap].append(len(counted.costs))
                traces[cap].append(counted.costs)
    finally:
        prediction.cost_constraint_and_gradients = counted.fun

    base = results[own_cap]
    print(f"{'cap':>4s} {'evals':>6s} {'p50':>4s} {'p99':>4s} {'max':>4s} {'ms p50':>7s} {'ms p99':>7s} "
          f"{'cost change':>11s} {'r0 change':>10s} {'r0 > 1e-3':>9s} {'status 0/1/2':>13s}")
    for cap in sorted(results):
        e, t = np.array(evals[cap]), np.array(times[cap])
        cost = max(abs(r.cost - b.cost) / max(1.0, abs(b.cost)) for r, b in zip(results[cap], base))
        r0 = np.array([abs(r.rates[0] - b.rates[0]) for r, b in zip(results[cap], base)])
        status = np.array([r.status for r in results[cap]])
        print(f"{cap:4d} {e.sum():6d} {np.percentile(e, 50):4.0f} {np.percentile(e, 99):4.0f} {e.max():4d} "
              f"{np.percentile(t, 50):7.2f} {np.percentile(t, 99):7.2f} {cost:11.1e} {r0.max():10.1e} "
              f"{int((r0 > 1e-3).sum()):9d} {int((status == 0).sum()):5d}/{int((status == 1).sum())}/{int((status == 2).sum())}")
    # The hard solves: those the next-lower cap stops earlier.
    lower = max((c for c in results if c < own_cap), default=None)
    if lower is not None:
        hard = [i for i in range(len(solves)) if evals[own_cap][i] > evals[lower][i]]
        total = sum(evals[own_cap][i] for i in hard)
        idle = sum(_settled_after(traces[own_cap][i], base[i].cost) for i in hard)
        print(f"solves that used more than {lower} iterations: {len(hard)} of {len(solves)}, "
              f"{total} evaluations, {idle} of them ({100.0 * idle / max(total, 1):.0f} %) after the cost "
              f"had come within 1e-5 of its final value")


if __name__ == "__main__":
    main()
