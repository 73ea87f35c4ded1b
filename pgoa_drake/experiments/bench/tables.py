"""The bench's files: the episode columns, CSV tables, summary.md, the journal of an
interrupted bench."""

from __future__ import annotations

import csv
import math
from pathlib import Path

from pgoa_drake.experiments.bench.jobs import BenchError, parse_seeds
from pgoa_drake.experiments.bench.stats import summarise

METRIC_COLUMNS = ("outcome", "path_length_m", "grid_cost", "time_s", "min_clearance_m", "time_in_danger_frac",
                  "aol_rad_per_m", "max_abs_heading_rate", "planner_ms_p50", "planner_ms_p99",
                  "replans", "wall_s", "oracle_length_m", "path_length_ratio", "oracle_error",
                  "collision_first_seen_m", "collision_unavoidable", "moving_encounters", "moving_cpa_m", "cpa_below_ds",
                  "colreg_encounters", "colreg_kept", "collision_with", "scenario")
WORKER_COLUMNS = ("worker_pid", "worker_episode", "worker_rss_mb", "worker_rss_growth_mb")
"""The worker process, how many episodes it has run with this one, its resident memory
after this episode, and that less its resident memory after its first episode."""
COLUMNS = ("kind", "planner", "seed") + METRIC_COLUMNS + ("error",) + WORKER_COLUMNS
TIMING_COLUMNS = ("wall_s", "planner_ms_p50", "planner_ms_p99")
RUN_COLUMNS = TIMING_COLUMNS + WORKER_COLUMNS
"""Columns that depend on the machine and the scheduling, not on the episode."""
KEY_COLUMNS = ("kind", "planner", "seed")


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def csv_row(row: dict, columns) -> list[str]:
    """One row's cells as write_csv writes them (NaN and None empty, floats exact)."""
    return [_cell(row.get(c)) for c in columns]


def write_csv(path: Path, rows: list[dict], columns) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        w.writerows(csv_row(r, columns) for r in rows)


def read_table(path) -> list[dict]:
    """A CSV written by :func:`write_csv` back as dicts: empty cells None, integers int,
    other numbers float, the rest str. Reads episodes.csv and summary.csv alike."""
    def value(v: str):
        if v == "":
            return None
        for kind in (int, float):
            try:
                return kind(v)
            except ValueError:
                pass
        return v

    with open(path, newline="") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def read_tables(paths, seeds: str | None = None) -> list[dict]:
    """The rows of the episode tables at `paths` (:func:`read_table`), only those of `seeds`
    (a ``--seeds`` text) if given; BenchError naming the file one cannot be read (for the
    scripts that summarise bench tables)."""
    wanted = set(parse_seeds(seeds)) if seeds else None
    rows = []
    for path in paths:
        try:
            rows += read_table(path)
        except OSError as e:
            raise BenchError(f"{path}: {e.strerror}") from None
    return [r for r in rows if wanted is None or r["seed"] in wanted]


def episode_key(row_or_job) -> tuple:
    """(kind, planner, seed) of an episode row or a job."""
    if isinstance(row_or_job, dict):
        return tuple(row_or_job[k] for k in KEY_COLUMNS)
    return tuple(row_or_job[:3])


def compare_episodes(a: list[dict], b: list[dict], ignore=RUN_COLUMNS) -> list[str]:
    """Differences between two episode tables on the episodes both hold, keyed by (kind,
    planner, seed), ignoring the `ignore` columns; [] when they agree. An episode in only
    one table is not a difference (a 1-20 bench compares with the first rows of a 1-100 one),
    but no common episode at all is."""
    index = {episode_key(r): r for r in b}
    common = [(episode_key(r), r) for r in a if episode_key(r) in index]
    if not common:
        return ["no episode in common"]
    diffs = []
    for key, ra in common:
        rb = index[key]
        for col in sorted((set(ra) | set(rb)) - set(ignore)):
            va, vb = ra.get(col), rb.get(col)
            if va != vb and not (isinstance(va, float) and isinstance(vb, float) and math.isnan(va) and math.isnan(vb)):
                diffs.append(f"{'/'.join(map(str, key))} {col}: {va!r} != {vb!r}")
    return diffs


def _pm(s: dict, m: str, digits: int) -> str:
    mean, ci = s[f"{m}_mean"], s[f"{m}_ci95"]
    if math.isnan(mean):
        return "-"
    return f"{mean:.{digits}f}" if math.isnan(ci) else f"{mean:.{digits}f} ± {ci:.{digits}f}"


def summary_markdown(summary: list[dict], title: str = "Benchmark summary") -> str:
    lines = [f"# {title}", "",
             "Rates are fractions of the n episodes. Means are ± the half-width of the 95% "
             "Student t-interval; path length, path-length ratio (to the known-map oracle) and "
             "grid cost (1 m cells visited, the paper's Fig. 16 cost as we read it) over the "
             "episodes that reached the target, clearance, time in danger (clearance "
             "< D_s) and AOL over every episode that ran. Planner ms: median over episodes of "
             "each episode's p50 and p99 (max p99 in brackets).", "",
             "| kind | planner | n | success | collision | timeout | stuck | other | error "
             "| path m | path ratio | grid cost | min clearance m | time in danger | AOL rad/m "
             "| ms p50 | ms p99 (max) | wall s |",
             "|" + "---|" * 18]
    for s in summary:
        rates = " | ".join(f"{s[k]:.0%}" for k in ("success_rate", "collision_rate", "timeout_rate",
                                                    "stuck_rate", "other_rate", "error_rate"))
        p99 = "-" if math.isnan(s["planner_ms_p99"]) else \
            f"{s['planner_ms_p99']:.1f} ({s['planner_ms_p99_max']:.1f})"
        p50 = "-" if math.isnan(s["planner_ms_p50"]) else f"{s['planner_ms_p50']:.2f}"
        wall = "-" if math.isnan(s["wall_s_mean"]) else f"{s['wall_s_mean']:.1f}"
        lines.append(
            f"| {s['kind']} | {s['planner']} | {s['n']} | {rates} | {_pm(s, 'path_length_m', 0)} "
            f"| {_pm(s, 'path_length_ratio', 3)} | {_pm(s, 'grid_cost', 0)} | {_pm(s, 'min_clearance_m', 1)} "
            f"| {_pm(s, 'time_in_danger_frac', 3)} | {_pm(s, 'aol_rad_per_m', 4)} "
            f"| {p50} | {p99} | {wall} |")
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, rows: list[dict]) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "episodes.csv", rows, COLUMNS)
    summary = summarise(rows)
    if summary:
        write_csv(out / "summary.csv", summary, list(summary[0]))
    else:
        write_csv(out / "summary.csv", [], ["kind", "planner", "n"])
    (out / "summary.md").write_text(summary_markdown(summary))
    return summary


JOURNAL = "episodes.partial.csv"
"""Rows are appended here as episodes finish, so an interrupted bench keeps them
(``--resume`` reuses them); removed once episodes.csv is written."""


def earlier_rows(out: Path) -> dict[tuple, dict]:
    """The episodes a previous bench left in `out` (episodes.csv, then the journal of an
    interrupted one), by (kind, planner, seed). BenchError if a file has other columns."""
    rows: dict[tuple, dict] = {}
    for path in (out / "episodes.csv", out / JOURNAL):
        if not path.exists():
            continue
        try:
            with open(path, newline="") as f:
                header = next(csv.reader(f), [])
            if tuple(header) != COLUMNS:
                raise BenchError(f"{path}: its columns are not this version's; run without --resume")
            rows.update((episode_key(r), r) for r in read_table(path))
        except (UnicodeDecodeError, csv.Error, KeyError, TypeError) as e:   # a corrupt or foreign file
            reason = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise BenchError(f"{path}: not a bench table ({reason[:120]}); run without --resume") from None
    return rows
