"""Command line: ``pgoa run``, ``pgoa scenario``, ``pgoa planners``, ``pgoa bench``, ``pgoa figures``.

Bad input prints one line ``error: FILE: FIELD: what is wrong`` and exits 2.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import os
import signal
import sys
import threading
import time


SUMMARY_KEYS = ("outcome", "path_length_m", "grid_cost", "time_s", "min_clearance_m", "time_in_danger_frac",
                "aol_rad_per_m", "max_abs_heading_rate", "planner_ms_p50", "planner_ms_p99", "wall_s",
                "oracle_length_m", "path_length_ratio")
MOVING_KEYS = ("moving_encounters", "moving_cpa_m", "cpa_below_ds", "colreg_encounters", "colreg_kept", "collision_with")
"""Printed too when the scenario has moving obstacles (and, for a collision, what was hit)."""


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that the bench stops its workers and keeps its journal
    (by default SIGTERM kills the parent alone and its workers finish their episodes orphaned)."""


def _raise_terminated(signum, frame):
    raise _Terminated()


@contextlib.contextmanager
def _sigterm_as_interrupt():
    if threading.current_thread() is not threading.main_thread():  # signal() needs the main thread
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors also exit 2, on one line
        self.exit(2, f"error: {self.prog}: {message}\n")


def _add_conditions(parser: argparse.ArgumentParser, what: str) -> None:
    """--faults, --current, --vehicle and --vessels, the bench's conditions
    (:class:`pgoa_drake.experiments.bench.Conditions`): one set of options, so that ``pgoa run``
    and ``pgoa scenario`` give any bench row's episode as the bench ran it."""
    parser.add_argument("--faults", metavar="SECTION.FIELD=VALUE,...",
                        help=f"set sonar or navigation fault fields in {what}, e.g. "
                             "sonar.clutter_rate=0.01,sonar.dropout_prob=0.05,navigation.drift_fraction=0.005")
    parser.add_argument("--current", type=float, metavar="PEAK",
                        help=f"give {what} a random current (uniform, eddies, a tide) drawn from its "
                             "seed, peaking at PEAK m/s (replacing a scenario's own current)")
    parser.add_argument("--vehicle", metavar="MODEL",
                        help=f"vehicle model of {what}: kinematic, nomoto or remus")
    parser.add_argument("--vessels", type=int, metavar="N",
                        help=f"add 1-N vessels (drawn from the seed) crossing the route of {what} at "
                             "0.5-2 m/s, clear of its static obstacles, and the tracker")


def _parser() -> argparse.ArgumentParser:
    from pgoa_drake.experiments import bench  # numpy and the standard library only

    p = _Parser(prog="pgoa", description="PGOA AUV obstacle avoidance on Drake")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate one episode of a scenario")
    run.add_argument("scenario", nargs="?", help="scenario YAML file (or --kind)")
    run.add_argument("--kind", metavar="KIND", help="a bench kind instead of a file: the episode "
                     "'pgoa bench' runs for it at --seed (default 1): simple, dense, vortex, or a generated "
                     "family (u_trap, c_trap, spiral, long_wall, gap_barrier, edge_wall, cluttered, narrow_gaps, and the vessel "
                     "encounters vessel_head_on, vessel_crossing, vessel_overtaking, vessel_overtaken, vessel_traffic)")
    run.add_argument("--planner", help="planner name, overriding the scenario's")
    run.add_argument("--seed", type=int, help="seed for random obstacles and sonar noise")
    run.add_argument("--duration", type=float, help="simulated time limit [s], overriding the scenario's")
    run.add_argument("--plot", metavar="PATH", help="write a trajectory figure (PNG, PDF, SVG)")
    run.add_argument("--log", metavar="PATH.csv", help="write the logged trajectory as CSV")
    run.add_argument("--html", metavar="PATH.html", help="write an animated replay (Meshcat, seen from above) "
                     "as one self-contained HTML page")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    _add_conditions(run, "the episode")
    sc = sub.add_parser("scenario", help="print the resolved scenario (random obstacles written out)")
    sc.add_argument("scenario", nargs="?", help="scenario YAML file (or --kind)")
    sc.add_argument("--kind", metavar="KIND", help="a bench kind instead of a file (simple, dense, vortex "
                    "or a generated family); --seed picks the map (default 1)")
    sc.add_argument("--seed", type=int, help="seed for random obstacles (a family's map)")
    _add_conditions(sc, "the scenario")
    sub.add_parser("planners", help="list the available planners")
    b = sub.add_parser("bench", help="run many episodes (kinds x planners x seeds) and summarise them")
    b.add_argument("--kinds", default="simple,dense,vortex",
                   help="comma list of simple, dense, vortex and the generated families u_trap, c_trap, "
                   "spiral, long_wall, gap_barrier, edge_wall, cluttered, narrow_gaps, vessel_head_on, vessel_crossing, "
                   "vessel_overtaking, vessel_overtaken, vessel_traffic")
    b.add_argument("--planners", default="pgoa,apf,pso,dwa", help="comma list of planner names")
    b.add_argument("--seeds", default="1-100", help="seeds, e.g. 1-100 or 1,3,5-7")
    b.add_argument("--workers", type=int, help="local worker processes (default: the CPU count)")
    b.add_argument("--out", default="bench_out", metavar="DIR", help="output directory")
    b.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    b.add_argument("--resume", action="store_true",
                   help="reuse the episodes a previous (e.g. interrupted) bench left in --out")
    b.add_argument("--duration", type=float, help="simulated time limit [s] of every episode")
    b.add_argument("--episode-timeout", type=float, default=bench.EPISODE_WALL_LIMIT_S,
                   metavar="SECONDS", help="wall-time limit of one episode; over it, the episode is "
                   "an error row (default %(default)g; its worker is stopped 10 s later)")
    b.add_argument("--episodes-per-worker", type=int, default=bench.EPISODES_PER_WORKER, metavar="N",
                   help="replace a local worker after N episodes, to keep its memory flat "
                   "(default %(default)d)")
    b.add_argument("--scenarios", metavar="DIR", help="directory of the paper_*.yaml scenarios")
    _add_conditions(b, "every episode")
    b.add_argument("--html-failures", action="store_true",
                   help="write a Meshcat replay (OUT/replays/KIND_PLANNER_SEED.html) of every episode that did "
                   "not reach its target")
    f = sub.add_parser("figures", help="paper-style figures: trajectories (Fig. 13-15), costs (Fig. 16)")
    f.add_argument("--out", required=True, metavar="DIR", help="output directory")
    f.add_argument("--seed", type=int, default=1, help="seed of every episode (default 1)")
    f.add_argument("--kinds", default="simple,vortex,dense", help="comma list of simple, dense, vortex")
    f.add_argument("--planners", default="pgoa,apf,pso", help="comma list of planner names")
    f.add_argument("--duration", type=float, help="simulated time limit [s] of every episode")
    f.add_argument("--bench", metavar="DIR", help="also draw Fig. 16 over a pgoa bench: DIR/summary.csv")
    f.add_argument("--scenarios", metavar="DIR", help="directory of the paper_*.yaml scenarios")
    return p


def _json_value(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def write_log_csv(episode, path) -> None:
    """time, x, y, psi, u, heading_rate_cmd, speed_cmd, nearest sonar return (0 = none);
    written whole or not at all (:func:`pgoa_drake.outputs.replacing`)."""
    from pgoa_drake.outputs import replacing

    log = episode.log
    ranges = log["ranges"]
    nearest = [float(r[r > 0].min()) if (r > 0).any() else 0.0 for r in ranges]
    with replacing(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "x", "y", "psi", "u", "heading_rate_cmd", "speed_cmd", "nearest_return"])
        for i, t in enumerate(log["t"]):
            x, y, psi, u = log["state"][i]
            w.writerow([f"{t:.3f}"] + [repr(float(v)) for v in (
                x, y, psi, u, log["heading_rate_cmd"][i, 0], log["speed_cmd"][i, 0], nearest[i])])


def _print_summary(m: dict) -> None:
    print(f"{m['scenario']} / {m['planner']} / seed {m['seed']}: {m['outcome']}")
    for key in SUMMARY_KEYS[1:] + tuple(k for k in MOVING_KEYS if k in m):
        v = m[key]
        print(f"  {key:22s} {v:.4g}" if isinstance(v, float) else f"  {key:22s} {v}")
    if m.get("oracle_error"):
        print(f"  {'oracle_error':22s} {m['oracle_error']}")


def _load(args, planner: str | None = None):
    """The scenario of ``pgoa run`` / ``pgoa scenario``: the file, or the bench's episode of
    --kind at --seed (:func:`pgoa_drake.experiments.bench.episode_scenario`), under the
    --faults, --current and --vehicle given, as ``pgoa bench`` sets them
    (:func:`pgoa_drake.experiments.bench.with_conditions`, the current drawn from the seed)."""
    from pgoa_drake.experiments import bench
    from pgoa_drake.experiments.scenario import ScenarioError, check_seed, load_scenario, validate_scenario

    source = f"pgoa {args.command}"
    if (args.scenario is None) == (args.kind is None):
        raise ScenarioError("", "give a scenario file or --kind KIND (one of them)", source)
    try:
        conditions = bench.Conditions(bench.parse_faults(args.faults), args.current, args.vehicle, args.vessels)
        bench.check_conditions(conditions.current_peak, conditions.vehicle, conditions.vessels)
    except bench.BenchError as e:   # '--OPTION: what is wrong'
        option, _, message = str(e).partition(": ")
        raise ScenarioError(option, message, source) from None
    if args.scenario is not None:
        scenario = load_scenario(args.scenario, seed=args.seed, planner=planner)
        if not conditions:
            return scenario
        # A file's own vehicle may not take the model given (a REMUS too wide for its R_turn).
        scenario = bench.with_conditions(scenario, conditions, seed=scenario.seed)
        validate_scenario(scenario)
        return scenario
    kinds = bench.all_kinds()
    if args.kind not in kinds:
        raise ScenarioError("--kind", f"unknown kind '{args.kind}' (known: {', '.join(kinds)})", source)
    seed = 1 if args.seed is None else check_seed(args.seed, "--seed", source)
    try:
        scenario = bench.episode_scenario(args.kind, seed, planner)
    except ScenarioError as e:
        raise e.with_source(source) from None
    except bench.BenchError as e:
        raise ScenarioError("--kind", str(e), source) from None
    return bench.with_conditions(scenario, conditions, seed) if conditions else scenario


def _check_outputs(args) -> None:
    """The --plot, --log and --html paths can be written, and are not one file (before the
    episode runs)."""
    from pgoa_drake.outputs import check_output, plot_formats
    from pgoa_drake.experiments.scenario import ScenarioError

    if args.plot is not None:
        check_output(args.plot, "--plot", plot_formats())
    if args.log is not None:
        check_output(args.log, "--log")
    if args.html is not None:
        check_output(args.html, "--html", {"html": "an HTML page", "htm": "an HTML page"})
    seen = {}
    for option, path in (("--plot", args.plot), ("--log", args.log), ("--html", args.html)):
        if path is None:
            continue
        if os.path.abspath(path) in seen:
            raise ScenarioError(option, f"is the {seen[os.path.abspath(path)]} path too", path)
        seen[os.path.abspath(path)] = option


def _cmd_run(args) -> int:
    from pgoa_drake.experiments.scenario import ScenarioError, with_overrides
    from pgoa_drake.experiments.simulation import run_episode

    scenario = _load(args, planner=args.planner)
    if args.duration is not None:
        try:
            scenario = with_overrides(scenario, duration=args.duration)
        except ScenarioError as e:
            raise e.with_source(args.scenario or f"pgoa {args.command}") from None
    _check_outputs(args)
    episode = run_episode(scenario)
    if args.plot:
        from pgoa_drake.outputs import replacing
        from pgoa_drake.visualisation.plotting import plot_episode
        with replacing(args.plot, "wb") as f:
            plot_episode(episode, f, format=os.path.splitext(args.plot)[1][1:].lower())
    if args.log:
        write_log_csv(episode, args.log)
    if args.html:
        from pgoa_drake.outputs import replacing
        from pgoa_drake.visualisation.replay import write_html
        with replacing(args.html, "w", encoding="utf-8") as f:
            write_html(episode, f)
    if args.json:
        print(json.dumps({k: _json_value(v) for k, v in episode.metrics.items()}))
    else:
        _print_summary(episode.metrics)
        for what, path in (("figure", args.plot), ("log", args.log), ("replay", args.html)):
            if path:
                print(f"  wrote {what}: {path}")
    return 0


def _cmd_scenario(args) -> int:
    from pgoa_drake.experiments.scenario import dump_scenario, resolve_scenario

    scenario = resolve_scenario(_load(args))
    sys.stdout.write(dump_scenario(scenario))
    return 0


def _cmd_planners(args) -> int:
    from pgoa_drake.planners import PLANNERS

    width = max(len(name) for name in PLANNERS)
    for name, info in PLANNERS.items():
        print(f"{name:{width}s}  {info.description}")
    return 0


def _bench_inputs(args):
    from pgoa_drake.experiments import bench
    from pgoa_drake.planners import PLANNERS

    kinds = bench.parse_list(args.kinds, bench.all_kinds(), "--kinds")
    planners = bench.parse_list(args.planners, PLANNERS, "--planners")
    if args.duration is not None:   # the bound of a scenario's duration
        from pgoa_drake import limits
        from pgoa_drake.experiments.scenario import Scenario
        try:
            Scenario.BOUNDS["duration"].check(args.duration, "--duration")
        except limits.FieldError as e:
            raise bench.BenchError(str(e)) from None
    if getattr(args, "seed", None) is not None:   # pgoa figures --seed
        from pgoa_drake.experiments.scenario import check_seed
        check_seed(args.seed, "--seed", f"pgoa {args.command}")
    paper = any(k in bench.KINDS for k in kinds)
    return kinds, planners, bench.scenarios_dir(args.scenarios) if paper else None


def _cmd_bench(args) -> int:
    from pgoa_drake.experiments import bench
    from pgoa_drake.experiments.scenario import ScenarioError

    try:
        kinds, planners, directory = _bench_inputs(args)
        seeds = bench.parse_seeds(args.seeds)
        faults = bench.parse_faults(args.faults)
        if args.workers is not None and args.workers < 1:
            raise bench.BenchError(f"--workers: must be >= 1, got {args.workers}")
        if args.scheduler and "://" not in args.scheduler:
            raise bench.BenchError(f"--scheduler: expected tcp://HOST:PORT, got '{args.scheduler}'")
        start = time.perf_counter()
        with _sigterm_as_interrupt():
            rows = bench.run_bench(kinds, planners, seeds, args.out, workers=args.workers,
                                   scheduler=args.scheduler, duration=args.duration,
                                   scenarios=directory, wall_limit_s=args.episode_timeout,
                                   resume=args.resume,
                                   episodes_per_worker=args.episodes_per_worker, faults=faults,
                                   current_peak=args.current, vehicle=args.vehicle, vessels=args.vessels,
                                   html_failures=args.html_failures)
    except (bench.BenchError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as e:
        how = "terminated" if isinstance(e, _Terminated) else "interrupted"
        print(f"\n{how}: the finished episodes are in {os.path.join(args.out, bench.JOURNAL)}; "
              "run the same command with --resume to go on", file=sys.stderr)
        return 128 + int(signal.SIGTERM if isinstance(e, _Terminated) else signal.SIGINT)
    errors = sum(r["outcome"] in bench.FAILED_OUTCOMES for r in rows)
    print(f"{len(rows)} episodes in {time.perf_counter() - start:.1f} s"
          + (f" ({errors} failed: see the error column)" if errors else ""))
    mem = bench.memory_growth(rows)
    if mem["workers"]:
        print(f"  {mem['workers']} worker processes, up to {mem['max_episodes']} episodes each; resident "
              f"memory after a first episode up to {mem['first_rss_mb']:.0f} MB, growth since up to "
              f"{mem['max_growth_mb']:.0f} MB")
    for name in ("episodes.csv", "summary.csv", "summary.md"):
        print(f"  wrote {os.path.join(args.out, name)}")
    return 0


def _cmd_figures(args) -> int:
    from pgoa_drake.experiments import bench
    from pgoa_drake.visualisation import figures
    from pgoa_drake.experiments.scenario import ScenarioError

    try:
        kinds, planners, directory = _bench_inputs(args)
        written = figures.make_figures(args.out, kinds=kinds, planners=planners, seed=args.seed,
                                       duration=args.duration, scenarios=directory,
                                       bench_dir=args.bench)
    except (bench.BenchError, ScenarioError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for path in written:
        print(f"  wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    from pgoa_drake.experiments.scenario import ScenarioError

    args = _parser().parse_args(argv)
    try:
        return {"run": _cmd_run, "scenario": _cmd_scenario,
                "planners": _cmd_planners, "bench": _cmd_bench,
                "figures": _cmd_figures}[args.command](args)
    except ScenarioError as e:
        if e.source == "<scenario>":
            e.with_source(args.scenario)
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # e.g. an unwritable --plot or --log path
        print(f"error: {e.filename or ''}: {e.strerror or e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
