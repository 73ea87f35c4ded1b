"""Sonar faults (bias, absolute noise, dropout, clutter, ping loss): rates, exactness,
determinism and the default left bit-identical, through the pure functions, the system's
context, a simulated episode and the command line."""

import dataclasses as dc
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from shapely.geometry import box

from pgoa_drake.experiments import metrics

from pgoa_drake.sensing import sonar
from pgoa_drake.cli import main
from pgoa_drake.config import SonarConfig
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.signals import SonarFaults, log_view
from pgoa_drake.experiments.simulation import LOGGED_PORTS, run_episode
from pgoa_drake.systems.forward_looking_sonar import ForwardLookingSonar
from pgoa_drake.world.obstacles import World

QUIET = SonarConfig(noise_std_per_m=0.0)
WALL = World([box(30.0, -200.0, 40.0, 200.0)])  # the plane x = 30: every beam hits (at most 60 m)
POSE = np.zeros(3)
N_PINGS = 125                                    # x 80 beams = 10,000 beam draws


def within_4_sigma(count, n, p):
    """`count` successes of `n` Bernoulli(p) trials within 4 binomial standard deviations."""
    return abs(count - n * p) <= 4.0 * math.sqrt(n * p * (1.0 - p))


def old_scan(world, pose, config, offsets, noise=None):
    """sonar.scan before the faults existed (Eq 4-6), kept verbatim as the reference."""
    true = world.cast_rays(pose[:2], pose[2] + offsets, config.range)
    hit = np.isfinite(true)
    ranges = np.zeros(offsets.shape)
    if noise is None or config.noise_std_per_m == 0.0:
        ranges[hit] = true[hit]
    else:
        noisy = true[hit] * (1.0 + config.noise_std_per_m * noise[hit])
        ranges[hit] = np.clip(noisy, 1e-3, config.range)
    return ranges


def pings(config, world=WALL, seed=0, n=N_PINGS):
    """(ranges (n, beams), counts (n, 4)) of pings 0..n-1 as the system takes them."""
    off = sonar.beam_offsets(config)
    noise, draws = sonar.NoiseTable(seed, config.n_beams), sonar.FaultDraws(seed, config)
    out = [sonar.scan_ping(world, POSE, config, off, noise.row(k), draws.ping(k)) for k in range(n)]
    return np.array([r for r, _ in out]), np.array([c for _, c in out])


def test_default_config_is_the_old_formula_bit_for_bit():
    cfg = SonarConfig()
    world = World([box(30.0, -8.0, 40.0, 8.0), box(60.0, -40.0, 75.0, 40.0), box(-5.0, 70.0, 5.0, 79.0)])
    off = sonar.beam_offsets(cfg)
    noise, draws = sonar.NoiseTable(11, cfg.n_beams), sonar.FaultDraws(11, cfg)
    for k, psi in enumerate(np.linspace(-math.pi, math.pi, 40)):
        pose = np.array([0.5 * k, -0.3 * k, psi])
        new, counts = sonar.scan_ping(world, pose, cfg, off, noise.row(k), draws.ping(k))
        assert np.array_equal(new, old_scan(world, pose, cfg, off, noise.row(k)))
        assert counts == sonar.FaultCounts()
    assert draws.ping(0) == sonar.PingDraws()            # no fault draws when every fault is off


def test_stream_zero_is_philox_keyed_by_the_seed_with_the_block_in_the_third_word():
    """The Eq 6 stream is Philox keyed by the seed alone; block k starts at counter k << 128."""
    old = np.random.Generator(np.random.Philox(key=9, counter=2 << 128)).standard_normal((1024, 80))
    assert np.array_equal(sonar.NoiseTable(9, 80).row(2 * 1024 + 17), old[17])


def test_consecutive_blocks_share_no_draws():
    """With the block index as the counter itself, block k + 1 was block k shifted by one
    Philox step (4 draws): the noise and every fault repeated every 1024 pings, four beams
    over. No draw of block 1 may equal one of block 0."""
    table = sonar.NoiseTable(3, 80, uniform=True)
    first = np.stack([table.row(k).copy() for k in range(1024)])
    second = np.stack([table.row(1024 + k).copy() for k in range(1024)])
    assert not np.isin(second, first).any()


def test_dropout_rate_within_binomial_bounds():
    cfg = dc.replace(QUIET, dropout_prob=0.05)
    ranges, counts = pings(cfg)
    clean = sonar.scan(WALL, POSE, QUIET, sonar.beam_offsets(QUIET))
    assert np.all(clean > 0)                             # every beam hits: 10,000 beam-hits
    dropped = ranges == 0.0
    assert within_4_sigma(dropped.sum(), clean.size * N_PINGS, 0.05)
    assert np.array_equal(counts[:, 1], dropped.sum(axis=1))
    assert np.array_equal(ranges[~dropped], np.broadcast_to(clean, ranges.shape)[~dropped])  # the rest untouched


def test_dropout_draws_are_common_to_every_level():
    """One stream for every level: raising dropout_prob drops a superset of the beams."""
    low, _ = pings(dc.replace(QUIET, dropout_prob=0.05))
    high, _ = pings(dc.replace(QUIET, dropout_prob=0.2))
    assert np.all((low == 0) <= (high == 0)) and (high == 0).sum() > (low == 0).sum()


def test_ping_loss_rate_and_lost_pings_are_empty():
    cfg = dc.replace(SonarConfig(), ping_loss_prob=0.02, dropout_prob=0.1, clutter_rate=0.1)
    ranges, counts = pings(cfg, n=10_000)
    lost = counts[:, 0] == 1
    assert within_4_sigma(lost.sum(), 10_000, 0.02)
    assert not ranges[lost].any()                       # all beams 0
    assert not counts[lost, 1:].any()                   # a lost ping counts only `lost`
    assert ranges[~lost].any(axis=1).all()              # every other ping sees the wall


def test_clutter_rate_and_range_on_empty_beams():
    cfg = dc.replace(QUIET, clutter_rate=0.01)
    ranges, counts = pings(cfg, world=World([]), n=1250)  # 100,000 empty beams
    shown = ranges[ranges > 0]
    assert within_4_sigma(shown.size, ranges.size, 0.01)
    assert counts[:, 2].sum() == shown.size
    assert np.all(shown <= cfg.range)
    # Uniform on (0, range]: mean range / 2, std range / sqrt(12).
    assert abs(shown.mean() - 40.0) <= 4.0 * (80.0 / math.sqrt(12.0)) / math.sqrt(shown.size)


def test_clutter_replaces_only_a_farther_return():
    cfg = dc.replace(QUIET, clutter_rate=0.2)
    ranges, counts = pings(cfg)
    clean = np.broadcast_to(sonar.scan(WALL, POSE, QUIET, sonar.beam_offsets(QUIET)), ranges.shape)
    assert np.all(ranges <= clean) and np.all(ranges > 0)
    replaced = ranges < clean
    assert counts[:, 2].sum() == replaced.sum()
    # A spurious echo shows if drawn (0.2) and nearer than the wall (about 50/80 of them).
    p = 0.2 * float(np.mean(clean / cfg.range))
    assert within_4_sigma(replaced.sum(), ranges.size, p)


def test_absolute_noise_std_within_bounds():
    abs_only = dc.replace(SonarConfig(noise_std_per_m=0.0), noise_std_abs=2.0)
    both = dc.replace(SonarConfig(noise_std_per_m=0.02), noise_std_abs=2.0)
    clean = sonar.scan(WALL, POSE, QUIET, sonar.beam_offsets(QUIET))
    n = clean.size * N_PINGS
    for cfg, expected in ((abs_only, np.full(clean.shape, 2.0)),
                          (both, np.sqrt(4.0 + (0.02 * clean) ** 2))):   # sqrt(abs^2 + (k d)^2)
        ranges, _ = pings(cfg)
        z = (ranges - clean) / expected
        assert abs(z.mean()) <= 4.0 / math.sqrt(n)                    # unbiased
        assert abs(z.std() - 1.0) <= 4.0 / math.sqrt(2.0 * n)         # std as stated


def test_absolute_noise_is_a_second_independent_draw():
    """Adding absolute noise leaves the Eq 6 draw alone: the difference is std_abs x its own stream."""
    cfg = SonarConfig(noise_std_per_m=0.02)
    with_abs = dc.replace(cfg, noise_std_abs=1.5)
    base, _ = pings(cfg, n=3)
    noisy, _ = pings(with_abs, n=3)
    stream = sonar.NoiseTable(0, 80, stream=sonar.ABS_NOISE_STREAM)
    assert noisy == pytest.approx(base + 1.5 * np.array([stream.row(k) for k in range(3)]), abs=1e-12)


def test_bias_is_exact_and_a_return_pushed_out_of_range_is_lost():
    off = sonar.beam_offsets(QUIET)
    world = World([box(50.0, -10.0, 60.0, 10.0), box(77.0, 15.0, 90.0, 25.0)])
    clean = sonar.scan(world, POSE, QUIET, off)
    ranges, counts = sonar.scan_ping(world, POSE, dc.replace(QUIET, range_bias=3.0), off)
    near = (clean > 0) & (clean + 3.0 <= QUIET.range)
    assert np.array_equal(ranges[near], clean[near] + 3.0)
    pushed_out = (clean > 0) & ~near
    assert pushed_out.any() and not ranges[pushed_out].any()
    assert counts.biased_out == pushed_out.sum()
    assert not ranges[clean == 0].any()


def test_negative_bias_brings_a_farther_obstacle_into_range():
    off = sonar.beam_offsets(QUIET)
    world = World([box(85.0, -10.0, 95.0, 10.0)])        # beyond 80 m
    assert not sonar.scan(world, POSE, QUIET, off).any()
    ranges, counts = sonar.scan_ping(world, POSE, dc.replace(QUIET, range_bias=-10.0), off)
    hit = ranges > 0
    assert hit.any() and ranges[hit] == pytest.approx(85.0 / np.cos(off[hit]) - 10.0)
    assert counts == sonar.FaultCounts()


def test_pure_fault_functions_edge_cases():
    r = np.array([0.0, 10.0, 20.0])
    assert sonar.drop_beams(r, 1.0, np.zeros(3))[1] == 2   # a beam without a return is not "dropped"
    assert sonar.lose_ping(r, 0.5, 0.5)[1] is False        # u < p, strictly
    assert sonar.lose_ping(r, 0.5, 0.4999)[0].tolist() == [0.0, 0.0, 0.0]
    out, n = sonar.add_clutter(r, 1.0, np.zeros(3), np.array([0.75, 0.75, 0.9]), 80.0)
    assert out.tolist() == [20.0, 10.0, pytest.approx(8.0)] and n == 2
    assert sonar.bias_returns(np.array([np.inf, 1.0]), -5.0, 80.0)[0].tolist() == [np.inf, sonar.MIN_RETURN]


def test_same_seed_and_ping_same_ranges_different_seeds_differ():
    cfg = dc.replace(SonarConfig(), noise_std_abs=1.0, dropout_prob=0.1, ping_loss_prob=0.05,
                     clutter_rate=0.05, range_bias=0.5)
    off = sonar.beam_offsets(cfg)

    def ping(seed, k, warm=()):
        noise, draws = sonar.NoiseTable(seed, cfg.n_beams), sonar.FaultDraws(seed, cfg)
        for j in warm:                                   # what else the process drew first
            draws.ping(j), noise.row(j)
        return sonar.scan_ping(WALL, POSE, cfg, off, noise.row(k), draws.ping(k))

    for k in (0, 7, 5000):
        a, ca = ping(3, k)
        b, cb = ping(3, k, warm=range(0, 3000, 97))
        assert np.array_equal(a, b) and ca == cb
    seeds = [ping(s, 7)[0] for s in (3, 4)]
    assert not np.array_equal(*seeds)
    # Each fault has its own stream: dropout and clutter draws of one ping differ.
    d = sonar.FaultDraws(3, cfg).ping(7)
    assert not np.array_equal(d.dropout, d.clutter) and not np.array_equal(d.clutter, d.clutter_range)


def _pinged(system, ctx, t):
    """The system's outputs after its periodic ping at time `t`."""
    ctx.SetTime(t)
    update = system.EvalUniquePeriodicDiscreteUpdate(ctx)
    for i in range(ctx.num_discrete_state_groups()):
        ctx.SetDiscreteState(i, update.get_vector(i).CopyToVector())
    return (system.GetOutputPort("ranges").Eval(ctx).copy(),
            SonarFaults(system.GetOutputPort("sonar_faults").Eval(ctx).copy()))


def test_system_default_config_is_the_old_formula():
    system = ForwardLookingSonar(WALL, SonarConfig(), seed=5)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 3.5])
    assert SonarFaults(system.GetOutputPort("sonar_faults").Eval(ctx)).ping == -1   # no ping yet
    off, noise = sonar.beam_offsets(SonarConfig()), sonar.NoiseTable(5, 80)
    for k in (0, 1, 42):
        ranges, faults = _pinged(system, ctx, k * 0.1)
        assert np.array_equal(ranges, old_scan(WALL, POSE, SonarConfig(), off, noise.row(k)))
        assert faults.ping == k and faults.lost == faults.dropped == faults.clutter == faults.biased_out == 0


def test_system_outputs_the_faults_of_each_ping():
    cfg = dc.replace(SonarConfig(), dropout_prob=0.3, clutter_rate=0.2, ping_loss_prob=0.3)
    system = ForwardLookingSonar(WALL, cfg, seed=8)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 3.5])
    off, noise, draws = sonar.beam_offsets(cfg), sonar.NoiseTable(8, 80), sonar.FaultDraws(8, cfg)
    seen_lost = seen_kept = False
    for k in range(20):
        ranges, faults = _pinged(system, ctx, k * cfg.ping_period)
        expected, counts = sonar.scan_ping(WALL, POSE, cfg, off, noise.row(k), draws.ping(k))
        assert np.array_equal(ranges, expected)
        assert faults.ping == k and [faults.lost, faults.dropped, faults.clutter, faults.biased_out] == list(counts)
        seen_lost |= faults.lost == 1
        seen_kept |= faults.lost == 0 and faults.dropped > 0 and faults.clutter > 0
    assert seen_lost and seen_kept


def test_simulator_steps_hold_the_ping_and_its_faults():
    cfg = dc.replace(SonarConfig(ping_period=0.5), dropout_prob=0.5)
    system = ForwardLookingSonar(WALL, cfg, seed=1)
    simulator = Simulator(system)
    ctx = simulator.get_mutable_context()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 3.5])
    simulator.AdvanceTo(1.2)                                    # pings at 0, 0.5, 1.0
    faults = SonarFaults(system.GetOutputPort("sonar_faults").Eval(ctx))
    ranges = system.GetOutputPort("ranges").Eval(ctx)
    assert faults.ping == 2
    assert faults.dropped == 80 - np.count_nonzero(ranges) and 20 < faults.dropped < 60


FAULTS = {"noise_std_abs": "2.0", "dropout_prob": "0.05", "ping_loss_prob": "0.05", "clutter_rate": "0.01",
          "range_bias": "1.0"}


def scenario_text(**sonar_fields):
    """A short scenario with a box ahead and the sonar faults FAULTS, updated by `sonar_fields`."""
    fields = {**FAULTS, **sonar_fields}
    return f"""\
name: faulty sonar
seed: 4
duration: 20.0
start: {{position: [180.0, 180.0], psi_deg: 45.0}}
mission:
  - {{position: [1800.0, 1800.0]}}
obstacles:
  - !PolygonObstacle {{vertices: [[220, 200], [260, 200], [260, 300], [220, 300]]}}
sonar: {{{", ".join(f"{k}: {v}" for k, v in fields.items())}}}
"""


def test_episode_logs_the_faults_and_default_logs_none(tmp_path):
    path = tmp_path / "faulty.yaml"
    path.write_text(scenario_text())
    scenario = load_scenario(path)
    assert scenario.sonar.dropout_prob == 0.05 and scenario.sonar.range_bias == 1.0
    ep = run_episode(scenario, duration=20.0)
    assert "sonar_faults" in LOGGED_PORTS
    f = log_view(SonarFaults, ep.log, "sonar_faults")
    assert f.ping[0] == -1 and f.ping[-1] == pytest.approx(199.0)
    assert f.lost.sum() > 0 and f.dropped.sum() > 0 and f.clutter.sum() > 0
    assert not ep.log["ranges"][f.lost == 1].any()
    totals = metrics.sonar_fault_totals(ep.log["sonar_faults"])
    assert totals["pings"] == 200 and totals["lost"] == f.lost.sum()     # dt = ping period: one row a ping
    clean = run_episode(dc.replace(scenario, sonar=SonarConfig()), duration=5.0)
    assert not clean.log["sonar_faults"][:, 1:].any()


def test_fault_totals_count_each_ping_once():
    log = np.array([[-1, 0, 0, 0, 0], [0, 0, 2, 1, 0], [0, 0, 2, 1, 0], [1, 1, 0, 0, 0],
                    [1, 1, 0, 0, 0], [2, 0, 3, 0, 1]], dtype=float)     # sampled twice a ping
    assert metrics.sonar_fault_totals(log) == {"pings": 3, "lost": 1, "dropped": 5, "clutter": 1,
                                               "biased_out": 1}
    assert metrics.sonar_fault_totals(log[:1])["pings"] == 0


def test_pgoa_run_a_scenario_with_sonar_faults_reproducibly(tmp_path):
    """The real command, twice: exit 0 and the same trajectory metrics (the faults are seeded)."""
    path = tmp_path / "faulty.yaml"
    path.write_text(scenario_text())
    runs = []
    for _ in range(2):
        p = subprocess.run([sys.executable, "-m", "pgoa_drake.cli", "run", str(path), "--duration", "20",
                            "--json"], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
        runs.append(json.loads(p.stdout))
    keys = ("path_length_m", "min_clearance_m", "time_in_danger_frac", "aol_rad_per_m", "replans")
    assert [runs[0][k] for k in keys] == [runs[1][k] for k in keys]


@pytest.mark.parametrize("field, value, fragment", [
    ("dropout_prob", "1.5", "must be >= 0 and <= 1"), ("clutter_rate", "-0.1", "must be >= 0 and <= 1"),
    ("ping_loss_prob", "abc", "expected a number"), ("noise_std_abs", "-2.0", "must be >= 0 and <= 100 m"),
    ("range_bias", "500.0", "must be >= -100 and <= 100 m")])
def test_bad_fault_values_refused_in_one_line(field, value, fragment, tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(scenario_text(**{field: value}))
    assert main(["run", str(path), "--duration", "20"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: sonar.{field}:") and fragment in lines[0], lines
