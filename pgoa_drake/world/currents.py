"""Ocean current fields: the water's velocity [m/s] at a position and a time (issue 13).

Beyond the paper, whose closing section names currents as the next step. A scenario's
``current:`` section is a list of these fields; the water velocity is their sum
(:func:`water_velocity`). Every field is a pure, vectorised function of (points, time),
so the same field drives the plant (:class:`pgoa_drake.systems.ocean_current.OceanCurrent`)
and can be drawn or sampled anywhere.

- :class:`UniformCurrent`: one velocity everywhere.
- :class:`ShearCurrent`: a flow along one direction whose speed changes linearly across it
  (a current along a coast or a channel's edge).
- :class:`EddyCurrent`: a Lamb-Oseen vortex, the viscous eddy with a solid-body core and a
  1/r far field: v_theta(r) = Gamma / (2 pi r) (1 - exp(-r^2 / r_c^2)).
- :class:`TidalCurrent`: a tidal ellipse, a velocity that turns and changes strength
  sinusoidally in time, the same everywhere.
"""

# No "from __future__ import annotations": yaml_load_typed reads the fields' types.
import dataclasses as dc
import math
from typing import ClassVar, Optional, Union

import numpy as np

from pgoa_drake import limits as lim

LAMB_OSEEN_PEAK = 1.12091
"""r / r_c at which a Lamb-Oseen vortex's speed peaks (the root of 2 x^2 + 1 = exp(x^2))."""
LAMB_OSEEN_PEAK_FACTOR = 0.638
"""Its peak speed as a fraction of Gamma / (2 pi r_c) (0.6382)."""
M2_PERIOD_S = 44_712.0
"""The principal lunar semidiurnal tide, M2: 12.42 h [s]."""

SPEED = lim.at_least(0.0, lim.MAX_SPEED, "m/s")
CIRCULATION = lim.Range(-1e7, 1e7, "m^2/s")
SHEAR_RATE = lim.Range(-1.0, 1.0, "1/s")


def _unit(deg: float) -> np.ndarray:
    a = math.radians(deg)
    return np.array([math.cos(a), math.sin(a)])


@dc.dataclass
class UniformCurrent:
    """The same velocity everywhere, at all times."""

    velocity: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    """(vx, vy) [m/s]."""

    BOUNDS: ClassVar[dict] = {"velocity": lim.Items(lim.Range(-lim.MAX_SPEED, lim.MAX_SPEED, "m/s"), 2, 2,
                                                    "components [vx, vy]")}

    def velocity_at(self, points: np.ndarray, t: float) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.velocity, float), points.shape).copy()

    def scaled(self, factor: float) -> "UniformCurrent":
        """This field with every speed multiplied by `factor` (positions and sizes kept)."""
        return UniformCurrent([factor * v for v in self.velocity])

    def peak_speed(self, bounds) -> float:
        return float(np.hypot(*self.velocity))


@dc.dataclass
class ShearCurrent:
    """A flow along ``direction_deg`` of speed ``speed + shear_rate * s``, where s [m] is the
    distance from ``origin`` across the flow, positive to the left of it."""

    origin: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    """A point where the speed is ``speed`` [m]."""
    direction_deg: float = 0.0
    """Direction the water flows to, counter-clockwise from +x [deg]."""
    speed: float = 0.0
    """Speed at the origin [m/s]; negative flows the other way."""
    shear_rate: float = 0.0
    """Change of speed per metre across the flow [1/s] (1e-4: 0.1 m/s a kilometre)."""

    BOUNDS: ClassVar[dict] = {"origin": lim.POINT, "direction_deg": lim.ANGLE,
                              "speed": lim.Range(-lim.MAX_SPEED, lim.MAX_SPEED, "m/s"), "shear_rate": SHEAR_RATE}

    def velocity_at(self, points: np.ndarray, t: float) -> np.ndarray:
        d = _unit(self.direction_deg)
        n = np.array([-d[1], d[0]])
        s = (points - np.asarray(self.origin, float)) @ n
        return (self.speed + self.shear_rate * s)[..., None] * d

    def scaled(self, factor: float) -> "ShearCurrent":
        """This field with every speed multiplied by `factor` (positions and sizes kept)."""
        return dc.replace(self, speed=factor * self.speed, shear_rate=factor * self.shear_rate)

    def peak_speed(self, bounds) -> float:
        xmin, ymin, xmax, ymax = bounds
        corners = np.array([[xmin, ymin], [xmin, ymax], [xmax, ymin], [xmax, ymax]], float)
        return float(np.abs(np.hypot(*self.velocity_at(corners, 0.0).T)).max())


@dc.dataclass
class EddyCurrent:
    """A Lamb-Oseen vortex: tangential speed Gamma / (2 pi r) (1 - exp(-r^2 / r_c^2)) about
    ``centre``; its peak, 0.638 Gamma / (2 pi r_c), is at r = 1.121 r_c."""

    centre: list[float] = dc.field(default_factory=lambda: [1000.0, 1000.0])
    """[m]."""
    circulation: float = 0.0
    """Gamma [m^2/s], positive counter-clockwise."""
    core_radius: Optional[float] = None
    """r_c [m]; required."""

    BOUNDS: ClassVar[dict] = {"centre": lim.POINT, "circulation": CIRCULATION,
                              "core_radius": lim.Required(lim.DISTANCE, "the eddy's core radius r_c [m]")}

    def velocity_at(self, points: np.ndarray, t: float) -> np.ndarray:
        rel = points - np.asarray(self.centre, float)
        r2 = (rel * rel).sum(axis=-1)
        rc2 = float(self.core_radius) ** 2
        # v_theta / r, finite at the centre (-> Gamma / (2 pi r_c^2)).
        small = r2 < 1e-12 * rc2
        safe = np.where(small, 1.0, r2)
        omega = np.where(small, 1.0 / rc2, -np.expm1(-r2 / rc2) / safe) * self.circulation / (2.0 * math.pi)
        return omega[..., None] * np.stack([-rel[..., 1], rel[..., 0]], axis=-1)

    def scaled(self, factor: float) -> "EddyCurrent":
        """This field with every speed multiplied by `factor` (positions and sizes kept)."""
        return dc.replace(self, circulation=factor * self.circulation)

    def peak_speed(self, bounds) -> float:
        return LAMB_OSEEN_PEAK_FACTOR * abs(self.circulation) / (2.0 * math.pi * float(self.core_radius))


@dc.dataclass
class TidalCurrent:
    """A tidal ellipse, the same everywhere: at time t the water flows with
    ``amplitude * (cos(w t + phase) a + minor_ratio * sin(w t + phase) b)``, w = 2 pi / period,
    a along ``direction_deg`` and b 90 deg to its left: flood and ebb along a, turning
    through b (counter-clockwise with a positive minor_ratio)."""

    amplitude: float = 0.0
    """Peak speed along the major axis [m/s]."""
    direction_deg: float = 0.0
    """Direction of the flood, the major axis [deg]."""
    minor_ratio: float = 0.0
    """Minor over major axis of the ellipse [-1, 1]; 0: a rectilinear tide."""
    period_s: float = M2_PERIOD_S
    """[s]; the M2 tide's 12.42 h by default."""
    phase_deg: float = 0.0
    """Phase at t = 0 [deg]: 0 is full flood."""

    BOUNDS: ClassVar[dict] = {"amplitude": SPEED, "direction_deg": lim.ANGLE,
                              "minor_ratio": lim.at_least(-1.0, 1.0), "period_s": lim.positive(1e7, "s"),
                              "phase_deg": lim.ANGLE}

    def velocity_at(self, points: np.ndarray, t: float) -> np.ndarray:
        a = _unit(self.direction_deg)
        b = np.array([-a[1], a[0]])
        w = 2.0 * math.pi / self.period_s * t + math.radians(self.phase_deg)
        v = self.amplitude * (math.cos(w) * a + self.minor_ratio * math.sin(w) * b)
        return np.broadcast_to(v, points.shape).copy()

    def scaled(self, factor: float) -> "TidalCurrent":
        """This field with every speed multiplied by `factor` (positions and sizes kept)."""
        return dc.replace(self, amplitude=factor * self.amplitude)

    def peak_speed(self, bounds) -> float:
        return self.amplitude * max(1.0, abs(self.minor_ratio))


CurrentField = Union[UniformCurrent, ShearCurrent, EddyCurrent, TidalCurrent]
"""One field of a scenario's ``current:`` list (YAML tags !UniformCurrent, ...)."""


def water_velocity(fields, points, t: float) -> np.ndarray:
    """The sum of `fields`' velocities [m/s] at `points` (..., 2) and time `t` [s]."""
    pts = np.asarray(points, float)
    out = np.zeros(pts.shape)
    for field in fields:
        out += field.velocity_at(pts, float(t))
    return out


def peak_speed(fields, bounds) -> float:
    """An upper bound [m/s] of the water's speed over the world `bounds` and all times."""
    return float(sum(f.peak_speed(bounds) for f in fields))


def random_field(rng: np.random.Generator, bounds, peak: float) -> list:
    """A random current over the world `bounds` whose speed never exceeds `peak` [m/s]: a
    uniform drift, one to three Lamb-Oseen eddies of either sense and a tidal ellipse of a
    2-6 h period (shorter than a real tide, so that it turns within an episode), each with a
    random share of the peak; all scaled so that :func:`peak_speed` is `peak`."""
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    size = min(xmax - xmin, ymax - ymin)
    fields = [UniformCurrent([float(v) for v in rng.uniform(-1.0, 1.0, 2)])]
    for _ in range(int(rng.integers(1, 4))):
        core = float(rng.uniform(0.05, 0.2) * size)
        speed = float(rng.uniform(0.3, 1.0))
        circulation = speed * 2.0 * math.pi * core / LAMB_OSEEN_PEAK_FACTOR * float(rng.choice([-1.0, 1.0]))
        fields.append(EddyCurrent([float(rng.uniform(xmin, xmax)), float(rng.uniform(ymin, ymax))],
                                  circulation, core))
    fields.append(TidalCurrent(amplitude=float(rng.uniform(0.2, 1.0)), direction_deg=float(rng.uniform(0.0, 360.0)),
                               minor_ratio=float(rng.uniform(-0.5, 0.5)), period_s=float(rng.uniform(7200.0, 21600.0)),
                               phase_deg=float(rng.uniform(0.0, 360.0))))
    return scaled(fields, peak / peak_speed(fields, bounds))


def scaled(fields, factor: float) -> list:
    """`fields` with every speed multiplied by `factor` (positions and sizes kept)."""
    return [f.scaled(factor) for f in fields]
