"""A soak: thousands of random short episodes that mix kinds, planners, sensor faults and
scenario parameters, run through the bench's own pool (wall limits, dead workers).

Every episode must end in an outcome (reached, collision, timeout, stuck, out_of_bounds);
the soak counts the rest: exceptions and wall-limit hits (outcome ``error``), dead workers
(``worker_died``), and the largest growth of a worker's resident memory. Episode i draws
everything from numpy's generator seeded with i (`--first` shifts the range), so a row is
reproduced by `python benchmarks/soak.py --first I --episodes 1 --show`.

Run: python benchmarks/soak.py --episodes 3000 --workers 2 --out soak/
"""

from __future__ import annotations

import argparse
import collections
import dataclasses as dc
import functools
import json
import sys
import time
from pathlib import Path

import numpy as np

from pgoa_drake.experiments import bench
from pgoa_drake.experiments.bench.episode import job_scenario, run_job
from pgoa_drake.experiments.bench.tables import write_csv
from pgoa_drake.planners import PLANNERS
from pgoa_drake.experiments.scenario import validate_scenario
from pgoa_drake.world.currents import UniformCurrent

OUTCOMES = ("reached", "collision", "timeout", "stuck", "out_of_bounds")
SONAR_FAULTS = {"noise_std_abs": (0.0, 3.0), "dropout_prob": (0.0, 0.2), "ping_loss_prob": (0.0, 0.1),
                "clutter_rate": (0.0, 0.03), "range_bias": (-2.0, 2.0)}
"""The sonar's fault fields and the range each is drawn from (off in a quarter of episodes;
the navigation faults likewise)."""
WALL_LIMIT_S = 300.0
MAX_GROWTH_MB = 400.0
"""The soak's bound on a worker's memory growth [MB] (the bench replaces a worker after
bench.EPISODES_PER_WORKER episodes)."""


def draw(i: int) -> tuple:
    """Episode i's job: a kind, a planner, a simulated duration of 30-300 s, and its
    perturbations (JSON in the job's text field): sonar range (l_s = 60 m to 150 m) and
    beams, range noise, the sonar and navigation faults, the start speed and a constant
    current."""
    rng = np.random.default_rng([i, 0x736F616B])   # 'soak'
    kind = str(rng.choice(bench.all_kinds()))
    planner = str(rng.choice(sorted(PLANNERS)))
    faults = {} if rng.uniform() < 0.25 else {k: float(rng.uniform(*r)) for k, r in SONAR_FAULTS.items()}
    changes = {"sonar": dict(range=float(rng.uniform(60.0, 150.0)), n_beams=int(rng.choice([40, 80, 120])),
                             noise_std_per_m=float(rng.uniform(0.0, 0.03)), **faults),
               "navigation": {} if rng.uniform() < 0.25 else dict(
                   drift_fraction=float(rng.uniform(0.0, 0.01)), heading_noise_std_deg=float(rng.uniform(0.0, 2.0))),
               "start_speed": float(rng.uniform(0.5, 5.0)),
               "current": [float(v) for v in rng.uniform(-0.3, 0.3, 2)]}
    return (kind, planner, i, None, json.dumps(changes), float(rng.uniform(30.0, 300.0)), WALL_LIMIT_S)


def soak_scenario(job: tuple):
    """The job's bench scenario with the perturbations of its text field applied."""
    kind, planner, seed, _, text, duration, limit = job
    changes = json.loads(text)
    scenario = job_scenario((kind, planner, seed, None, None, duration, limit))
    scenario = dc.replace(scenario, sonar=dc.replace(scenario.sonar, **changes["sonar"]),
                          navigation=dc.replace(scenario.navigation, **changes["navigation"]),
                          start=dc.replace(scenario.start, speed=changes["start_speed"]),
                          current=[UniformCurrent(velocity=changes["current"])])
    validate_scenario(scenario)   # a draw out of bounds is an error row: the draw is wrong
    return scenario


soak_job = functools.partial(run_job, scenario_of=soak_scenario)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3000)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default=None, help="write the rows to OUT/soak.csv")
    ap.add_argument("--show", action="store_true", help="print each job's perturbations")
    args = ap.parse_args()
    jobs = [draw(i) for i in range(args.first, args.first + args.episodes)]
    if args.show:
        for job in jobs:
            print(job)
    start = time.perf_counter()
    rows = bench.run_jobs(jobs, workers=args.workers, progress=sys.stderr, runner=soak_job)
    wall = time.perf_counter() - start
    by_outcome = collections.Counter(r["outcome"] for r in rows)
    unclassified = [r for r in rows if r["outcome"] not in OUTCOMES]
    growth = max((r["worker_rss_growth_mb"] or 0.0) for r in rows)
    print(f"{len(rows)} episodes in {wall:.0f} s; outcomes: "
          + ", ".join(f"{k} {v}" for k, v in sorted(by_outcome.items())))
    print(f"not an outcome: {len(unclassified)} (errors {by_outcome['error']}, worker_died "
          f"{by_outcome['worker_died']}); largest worker memory growth {growth:.0f} MB "
          f"(bound {MAX_GROWTH_MB:.0f} MB)")
    for r in unclassified[:20]:
        print(f"  {r['kind']} {r['planner']} episode {r['seed']}: {r['outcome']}: {r['error']}")
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        write_csv(Path(args.out) / "soak.csv", rows, list(rows[0]))
        print(f"wrote {Path(args.out) / 'soak.csv'}")
    return 0 if not unclassified and growth <= MAX_GROWTH_MB else 1


if __name__ == "__main__":
    sys.exit(main())
