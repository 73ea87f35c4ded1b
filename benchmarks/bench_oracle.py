"""Time the known-map oracle (the shortest D_s-clear path every episode's path ratio uses).

Target: under 0.5 s per paper scenario, so that it costs little beside the episode it
scores. Prints the median and the worst of `--repeats` runs per scenario. Run on a quiet
machine: python benchmarks/bench_oracle.py
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from pgoa_drake.experiments import oracle
from pgoa_drake.experiments.scenario import load_scenario, resolve_scenario

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ("paper_simple_convex", "paper_dense_convex", "paper_vortex")
TARGET_S = 0.5


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"{'scenario':22s} {'length m':>9s} {'median s':>9s} {'max s':>7s}  target <= {TARGET_S} s")
    for name in SCENARIOS:
        scenario = resolve_scenario(load_scenario(os.path.join(ROOT, "scenarios", f"{name}.yaml")))
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            path = oracle.scenario_oracle(scenario)
            times.append(time.perf_counter() - start)
        median = float(np.median(times))
        print(f"{name:22s} {path.length:9.0f} {median:9.3f} {max(times):7.3f}  "
              f"{'ok' if median <= TARGET_S else 'NOT MET'}")


if __name__ == "__main__":
    main()
