"""The bench's episodes of one planner with one setting changed, beside the default (tuning seeds).

    python benchmarks/compare_setting.py --kinds narrow_gaps,dense --seeds 1-20 \
        --set passage_band=false --workers 2 --out compare.csv
    python benchmarks/compare_setting.py --kinds edge_wall --seeds 1-30 \
        --set "route_edge_room=null;route_astern_deg=null" --out edge.csv    # two fields in one variant
    python benchmarks/compare_setting.py --kinds simple,dense,vortex --seeds 1-20 --current 0.5 \
        --set predict_current=true --out current.csv      # in the bench's random currents
    python benchmarks/compare_setting.py --kinds vortex --seeds 1-30 --set emergency_rank=widest \
        --faults navigation.drift_fraction=0.01 --without-default --out drift.csv   # pgoa bench --faults
    python benchmarks/compare_setting.py --planner dwa --kinds vortex --seeds 1-20 --current 0.5 \
        --set predict_current=true --out dwa_current.csv                        # another planner

For each kind and seed, runs the episode ``pgoa bench`` runs, once as it is (unless
``--without-default``) and once with each ``--set FIELD=VALUE[;FIELD=VALUE...]`` (a field of the
``--planner``'s config, PGOA's by default; ``tracking.FIELD`` a TrackerConfig field of the scenarios that track, or
``guidance.FIELD`` a LosConfig field; the value is read as YAML), under the bench's
``--current``, ``--vehicle`` and ``--faults``, and writes one row per episode to --out
(CSV: kind, seed, variant, outcome, min clearance, path ratio, time, and the vessel
columns). Prints, per kind and variant: episodes reached, episodes below D_s - 0.5 m, the
worst clearance, and the median and 95th percentile of the path ratio; with vessels, also
collisions (with a vessel), encounters, those closer than D_s, the least CPA, and the
COLREG-ruled encounters with those passed on the rule's side.
Use tuning seeds (1-100) only: held-out seeds are for reporting (docs/results.md).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses as dc
import functools
import sys

import yaml

from pgoa_drake.cli import MOVING_KEYS
from pgoa_drake.config import LosConfig, TrackerConfig
from pgoa_drake.experiments import bench
from pgoa_drake.experiments.bench.episode import conditioned_job_scenario, job_scenario, run_job
from pgoa_drake.experiments.bench.stats import encounter_count, encounter_figures, episode_figures
from pgoa_drake.planners import PLANNERS


SECTIONS = {"tracking": TrackerConfig, "guidance": LosConfig}
"""--set's prefixes: the scenario section a field belongs to (none: the planner's)."""


def _with_settings(overrides: dict, conditions, job: tuple):
    """The bench's scenario of `job` (under the bench `conditions`: --current, --vehicle)
    with the fields `overrides` ({(section, field): value}) set; a section the scenario
    does not have (no tracking) is left out."""
    scenario = conditioned_job_scenario(conditions, job) if conditions else job_scenario(job)
    for (section, field), value in overrides.items():
        name = section or "planner"
        owner = getattr(scenario, name)
        if owner is not None:
            scenario = dc.replace(scenario, **{name: dc.replace(owner, **{field: value})})
    return scenario


def _summary(rows: list[dict], d_s: float) -> None:
    print(f"{'kind':14s} {'variant':28s} {'n':>4s} {'reached':>8s} {'<Ds-0.5':>8s} {'worst m':>8s} "
          f"{'ratio med':>9s} {'p95':>6s}")
    keys = sorted({(r["kind"], r["variant"]) for r in rows}, key=lambda k: (k[0], k[1] != "default", k[1]))
    for kind, variant in keys:
        f = episode_figures([r for r in rows if r["kind"] == kind and r["variant"] == variant], d_s - 0.5)
        print(f"{kind:14s} {variant:28s} {f['n']:4d} {round(f['reached'] * f['n']):8d} {f['below']:8d} "
              f"{f['min_clearance']:8.1f} {f['median']:9.3f} {f['p95']:6.3f}")
    if not any(encounter_count(r) for r in rows):
        return
    print(f"\n{'kind':14s} {'variant':28s} {'collide':>7s} {'vessel':>6s} {'encount':>7s} {'CPA<Ds':>6s} "
          f"{'least m':>7s} {'ruled':>5s} {'kept':>5s}")
    for kind, variant in keys:
        f = encounter_figures([r for r in rows if r["kind"] == kind and r["variant"] == variant])
        print(f"{kind:14s} {variant:28s} {f['collisions']:7d} {f['with_vessel']:6d} {f['encounters']:7d} "
              f"{f['below']:6d} {f['least_cpa']:7.1f} {f['ruled']:5d} {f['kept']:5d}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kinds", required=True)
    ap.add_argument("--planner", default="pgoa", help="a bench planner (default pgoa)")
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--current", type=float, metavar="PEAK", help="as pgoa bench --current")
    ap.add_argument("--vehicle", metavar="MODEL", help="as pgoa bench --vehicle")
    ap.add_argument("--faults", metavar="SECTION.FIELD=V,...", help="as pgoa bench --faults")
    ap.add_argument("--vessels", type=int, metavar="N", help="as pgoa bench --vessels")
    ap.add_argument("--without-default", action="store_true",
                    help="run only the --set variants (the default's rows are already at hand)")
    args = ap.parse_args(argv)
    try:
        bench.check_conditions(args.current, args.vehicle, args.vessels)
        faults = bench.parse_faults(args.faults)
    except bench.BenchError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.planner not in PLANNERS:
        print(f"error: --planner: unknown planner '{args.planner}' (one of {', '.join(sorted(PLANNERS))})",
              file=sys.stderr)
        return 2
    sections = {"": PLANNERS[args.planner].config_type, **SECTIONS}
    conditions = bench.Conditions(faults, args.current, args.vehicle, args.vessels)
    kinds = bench.parse_list(args.kinds, bench.all_kinds(), "--kinds")
    seeds = bench.parse_seeds(args.seeds)
    variants = [] if args.without_default else [("default", {})]
    for item in args.set:
        overrides = {}
        for part in item.split(";"):     # one variant may change several fields
            key, sep, value = part.partition("=")
            section, _, field = key.rpartition(".")
            if not sep:
                print(f"error: --set: expected FIELD=VALUE, got '{part}'", file=sys.stderr)
                return 2
            config = sections.get(section)
            if config is None or field not in {f.name for f in dc.fields(config)}:
                print(f"error: --set: {key}: not a {sections[''].__name__} field, nor tracking.FIELD of "
                      f"TrackerConfig or guidance.FIELD of LosConfig", file=sys.stderr)
                return 2
            overrides[(section, field)] = yaml.safe_load(value)
        variants.append((item, overrides))
    if not variants:
        print("error: --without-default: give at least one --set", file=sys.stderr)
        return 2
    # The bench's own jobs and pool, once per variant.
    jobs = bench.make_jobs(kinds, [args.planner], seeds, bench.scenarios_dir(None))
    rows = []
    with open(args.out, "w", newline="") as f:
        writer = csv.DictWriter(f, ["kind", "seed", "variant", "outcome", "min_clearance_m",
                                    "path_length_ratio", "time_s", *MOVING_KEYS], extrasaction="ignore")
        writer.writeheader()
        for name, overrides in variants:
            runner = functools.partial(run_job, scenario_of=functools.partial(_with_settings, overrides, conditions))
            for row in bench.run_jobs(jobs, workers=args.workers, progress=sys.stderr, runner=runner):
                rows.append(dict(row, variant=name))
                writer.writerow(rows[-1])
                if row.get("outcome") == "error":   # counted as not reached; say why
                    print(f"\n{row['kind']} {row['seed']} {name}: {row.get('error')}", file=sys.stderr)
            f.flush()
    _summary(rows, bench.episode_scenario(kinds[0], seeds[0]).auv.safety_distance)
    return 0


if __name__ == "__main__":
    sys.exit(main())
