"""Forward-looking sonar model (Eq 4-6), vectorised ray casting, and its sensor faults.

Each ping casts ``n_beams`` rays over the fan; a ray returns the distance to the first
obstacle edge it crosses (occlusion), perturbed by Gaussian noise whose standard
deviation grows with distance (Eq 6). 0 means no return, the paper's convention.

Sensor faults (all beyond the paper, all off by default; :class:`SonarConfig` fields),
applied by :func:`measure` in this order:

1. range bias (:func:`bias_returns`): a constant added to every true return;
2. noise (:func:`noisy_returns`): range-proportional (Eq 6) plus absolute;
3. beam dropout (:func:`drop_beams`): a return is lost;
4. clutter (:func:`add_clutter`): a spurious return, kept if nearer than the true one;
5. ping loss (:func:`lose_ping`): the whole ping is empty.

Every random draw is a pure function of (seed, stream, ping index) (:class:`NoiseTable`,
:class:`FaultDraws`), one stream per fault, so a run is reproducible bit for bit and
turning one fault on does not change the draws of another.
"""

from __future__ import annotations

import dataclasses as dc
from typing import NamedTuple

import numpy as np

from pgoa_drake.config import SonarConfig


def beam_offsets(config: SonarConfig) -> np.ndarray:
    """Beam angles relative to the heading [rad], counter-clockwise positive.

    Beam 0 is the leftmost (+fov/2), beam n-1 the rightmost (-fov/2); with one beam it
    points straight ahead. This fixes the paper's beam numbering (beam 1 = left edge,
    beam 80 = right edge; Eq 18-19, 30-42).
    """
    n = config.n_beams
    if n == 1:
        return np.zeros(1)
    return np.linspace(0.5 * config.fov, -0.5 * config.fov, n)


def beam_points(ranges: np.ndarray, pose: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """World coordinates of beam returns (Eq 9-10), shape (n, 2); NaN where no return.

    ``pose`` is (x, y, psi); ``offsets`` from :func:`beam_offsets`.
    """
    ranges = np.asarray(ranges, dtype=float)
    angles = pose[2] + offsets
    pts = np.empty((ranges.size, 2))
    pts[:, 0] = pose[0] + ranges * np.cos(angles)
    pts[:, 1] = pose[1] + ranges * np.sin(angles)
    pts[ranges <= 0.0] = np.nan
    return pts


class NoiseTable:
    """Standard normal (or, `uniform`, [0, 1)) draws for ping k, a pure function of (seed, stream, k).

    Rows are drawn in blocks of `block` pings from a counter-based Philox stream keyed by
    (seed, stream): the seed in the key's low 64 bits, the stream id in its high ones
    (stream 0, the Eq 6 noise, is keyed by the seed alone, as before the faults), the
    block index in the counter's third 64-bit word, so blocks never overlap. A ping's draws do not depend on how many pings came before
    it in this process (bit-for-bit reproducible, restartable), at ~0.1 us a ping instead
    of the ~100 us of building a generator per ping.
    """

    def __init__(self, seed: int, n_beams: int, block: int = 1024, stream: int = 0,
                 uniform: bool = False):
        self.seed = int(seed)
        self.n_beams = n_beams
        self.block = block
        self.stream = int(stream)
        self.uniform = uniform
        self._index = -1
        self._rows = np.zeros((0, n_beams))

    def row(self, ping: int) -> np.ndarray:
        index, offset = divmod(int(ping), self.block)
        if index != self._index:
            # The block index goes in the counter's third word: Philox increments the low
            # word as it draws, so counter=index would start block k+1 one step into block k.
            bitgen = np.random.Philox(key=self.seed | (self.stream << 64), counter=index << 128)
            gen = np.random.Generator(bitgen)
            shape = (self.block, self.n_beams)
            self._rows = gen.random(shape) if self.uniform else gen.standard_normal(shape)
            self._index = index
        return self._rows[offset]


MIN_RETURN = 1e-3
"""The nearest return a perturbed range is clipped to [m] (0 means no return)."""

FAULT_FIELDS = ("ping", "lost", "dropped", "clutter", "biased_out")
"""The ``sonar_faults`` port of :class:`~pgoa_drake.systems.forward_looking_sonar.ForwardLookingSonar`:
the ping index (-1 before the first ping) and that ping's :class:`FaultCounts`."""

# Philox stream ids (the key's high 64 bits) of the fault draws; 0 is the Eq 6 noise.
ABS_NOISE_STREAM, DROPOUT_STREAM, PING_LOSS_STREAM, CLUTTER_STREAM, CLUTTER_RANGE_STREAM = 1, 2, 3, 4, 5


class FaultCounts(NamedTuple):
    """What the faults did to one ping (counts of beams)."""

    lost: int = 0
    """1 if the whole ping was lost (then the other counts are 0)."""
    dropped: int = 0
    """Returns removed by beam dropout."""
    clutter: int = 0
    """Spurious returns in the output (drawn and nearer than the true return, or on an empty beam)."""
    biased_out: int = 0
    """True returns the range bias pushed beyond the sonar range."""


@dc.dataclass(frozen=True)
class PingDraws:
    """The fault draws of one ping, per beam unless stated; None for a fault that is off."""

    abs_noise: np.ndarray | None = None
    """Standard normal, the absolute range noise."""
    dropout: np.ndarray | None = None
    """Uniform [0, 1): beam dropped if below ``dropout_prob``."""
    ping_loss: float | None = None
    """Uniform [0, 1), one a ping: ping lost if below ``ping_loss_prob``."""
    clutter: np.ndarray | None = None
    """Uniform [0, 1): spurious return if below ``clutter_rate``."""
    clutter_range: np.ndarray | None = None
    """Uniform [0, 1): u gives the spurious range (1 - u) x range, in (0, range] [m]."""


class FaultDraws:
    """:class:`PingDraws` for ping k, a pure function of (seed, k): one :class:`NoiseTable`
    stream per fault that is on in `config`, none for a fault that is off."""

    def __init__(self, seed: int, config: SonarConfig, block: int = 1024):
        n = config.n_beams

        def table(stream, on, width=n, uniform=True):
            return NoiseTable(seed, width, block, stream, uniform) if on else None

        self._abs = table(ABS_NOISE_STREAM, config.noise_std_abs > 0.0, uniform=False)
        self._dropout = table(DROPOUT_STREAM, config.dropout_prob > 0.0)
        self._loss = table(PING_LOSS_STREAM, config.ping_loss_prob > 0.0, width=1)
        self._clutter = table(CLUTTER_STREAM, config.clutter_rate > 0.0)
        self._clutter_range = table(CLUTTER_RANGE_STREAM, config.clutter_rate > 0.0)

    def ping(self, k: int) -> PingDraws:
        def row(t):
            return None if t is None else t.row(k)

        loss = row(self._loss)
        return PingDraws(row(self._abs), row(self._dropout), None if loss is None else float(loss[0]),
                         row(self._clutter), row(self._clutter_range))


# -- the faults, each a pure function -------------------------------------------------
def bias_returns(true: np.ndarray, bias: float, max_range: float) -> tuple[np.ndarray, int]:
    """Range bias [m]: a constant offset on every true return (a timing or transducer
    offset). `true` is inf where nothing was hit; a return pushed beyond `max_range`
    becomes inf (lost; counted if it was within `max_range`), one pushed below MIN_RETURN
    is held there. Returns (distances, returns lost)."""
    if bias == 0.0:
        return true, 0
    hit = np.isfinite(true)
    out = np.full(true.shape, np.inf)
    biased = true[hit] + bias
    kept = biased <= max_range
    out[np.flatnonzero(hit)[kept]] = np.maximum(biased[kept], MIN_RETURN)
    # Only returns that were in range count as lost (a negative bias casts farther).
    return out, int(np.count_nonzero(~kept & (true[hit] <= max_range)))


def noisy_returns(d: np.ndarray, std_per_m: float, zeta: np.ndarray | None, std_abs: float,
                  zeta_abs: np.ndarray | None, max_range: float) -> np.ndarray:
    """Range noise on the hit distances `d` [m]: d (1 + std_per_m zeta) (Eq 6) plus
    std_abs zeta_abs [m], the sum of two independent standard normal draws, so the
    standard deviation is sqrt(std_abs^2 + (std_per_m d)^2); clipped to
    [MIN_RETURN, max_range] so a noisy return never leaves the declared range. A term
    whose draws are None or whose std is 0 is left out (no noise: `d` unchanged)."""
    noisy, perturbed = d, False
    if zeta is not None and std_per_m != 0.0:
        noisy, perturbed = d * (1.0 + std_per_m * zeta), True
    if zeta_abs is not None and std_abs != 0.0:
        noisy, perturbed = noisy + std_abs * zeta_abs, True
    return np.clip(noisy, MIN_RETURN, max_range) if perturbed else noisy


def drop_beams(ranges: np.ndarray, prob: float, u: np.ndarray | None) -> tuple[np.ndarray, int]:
    """Beam dropout: each return (range > 0) is lost with probability `prob` (u < prob),
    as a weak echo or a bad grazing angle loses it. Returns (ranges, returns dropped)."""
    if u is None or prob == 0.0:
        return ranges, 0
    dropped = (ranges > 0.0) & (u < prob)
    return np.where(dropped, 0.0, ranges), int(np.count_nonzero(dropped))


def add_clutter(ranges: np.ndarray, rate: float, u: np.ndarray | None, u_range: np.ndarray | None,
                max_range: float) -> tuple[np.ndarray, int]:
    """Clutter: each beam, hit or not, gets with probability `rate` (u < rate) a spurious
    echo at (1 - u_range) x max_range, uniform in (0, max_range] [m] (fish, bubbles, a
    multipath echo in the water column). The first echo wins: it replaces a farther
    return and fills an empty beam. Returns (ranges, spurious returns in the output)."""
    if u is None or rate == 0.0:
        return ranges, 0
    spurious = (1.0 - u_range) * max_range
    shown = (u < rate) & ((ranges <= 0.0) | (spurious < ranges))
    return np.where(shown, spurious, ranges), int(np.count_nonzero(shown))


def lose_ping(ranges: np.ndarray, prob: float, u: float | None) -> tuple[np.ndarray, bool]:
    """Ping loss: with probability `prob` (u < prob) the whole ping is empty (all 0), as a
    dropped telegram or a transmit fault would leave it. Returns (ranges, lost)."""
    if u is None or prob == 0.0 or not u < prob:
        return ranges, False
    return np.zeros_like(ranges), True


def measure(true: np.ndarray, config: SonarConfig, noise: np.ndarray | None = None,
            draws: PingDraws | None = None) -> tuple[np.ndarray, FaultCounts]:
    """Ranges of one ping from the true first-hit distances `true` (inf = none) [m], with
    noise `noise` (Eq 6) and the faults of `draws` applied in the module's order: bias,
    noise, dropout, clutter, ping loss. 0 means no return. A lost ping is all 0 and counts
    only ``lost``. With `draws` None (or every fault off) this is Eq 6 alone."""
    draws = draws or PingDraws()
    d, biased_out = bias_returns(true, config.range_bias, config.range)
    hit = np.isfinite(d)
    ranges = np.zeros(true.shape)
    ranges[hit] = noisy_returns(d[hit], config.noise_std_per_m, None if noise is None else noise[hit],
                                config.noise_std_abs,
                                None if draws.abs_noise is None else draws.abs_noise[hit], config.range)
    ranges, dropped = drop_beams(ranges, config.dropout_prob, draws.dropout)
    ranges, clutter = add_clutter(ranges, config.clutter_rate, draws.clutter, draws.clutter_range,
                                  config.range)
    ranges, lost = lose_ping(ranges, config.ping_loss_prob, draws.ping_loss)
    if lost:
        return ranges, FaultCounts(lost=1)
    return ranges, FaultCounts(0, dropped, clutter, biased_out)


def true_ranges(world, pose: np.ndarray, config: SonarConfig, offsets: np.ndarray, t: float = 0.0) -> np.ndarray:
    """First-hit distance of each beam (Eq 4) [m], inf where none, with the moving obstacles
    where they are at the ping time `t` [s]; cast past `config.range` by a negative range
    bias, which can bring a farther obstacle into range."""
    return world.cast_rays(pose[:2], pose[2] + offsets, config.range + max(0.0, -config.range_bias), t)


def scan_ping(world, pose: np.ndarray, config: SonarConfig, offsets: np.ndarray,
              noise: np.ndarray | None = None, draws: PingDraws | None = None, t: float = 0.0
              ) -> tuple[np.ndarray, FaultCounts]:
    """One ping at time `t` with its faults: (:func:`scan`'s ranges, the :class:`FaultCounts`)."""
    return measure(true_ranges(world, pose, config, offsets, t), config, noise, draws)


def scan(world, pose: np.ndarray, config: SonarConfig, offsets: np.ndarray,
         noise: np.ndarray | None = None, draws: PingDraws | None = None, t: float = 0.0) -> np.ndarray:
    """One ping (Eq 4-6) at time `t` [s]: ranges per beam, 0 where nothing is within `config.range`.

    The true first-hit distance d gets noise d * noise_std_per_m * zeta (Eq 6, with the
    paper's d(x, q) zeta scaled to a realistic relative error), and is clipped to
    (0, range] so a noisy return never leaves the sonar's declared range; `draws` add the
    sensor faults (:func:`measure`).
    """
    return scan_ping(world, pose, config, offsets, noise, draws, t)[0]
