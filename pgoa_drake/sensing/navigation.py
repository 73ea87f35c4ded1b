"""The navigation estimate: the true pose plus a dead-reckoning drift and heading noise.

Pure numpy, no Drake; :class:`~pgoa_drake.systems.navigation.NavigationEstimate` wraps it.
The error record is [ex, ey, dpsi]: the position error [m] grows by drift_fraction x the
distance covered in each step, along one direction per episode; dpsi [rad] is redrawn
every step (white noise). Beyond the paper (issue 12).
"""

from __future__ import annotations

import math

import numpy as np

from pgoa_drake.config import NavigationConfig
from pgoa_drake.vehicle.kinematics import wrap_angle

DRIFT_STREAM = 0x6E6176   # 'nav': keys the drift direction and the heading noise apart from the sonar's


def drift_direction(seed: int) -> float:
    """The direction of the position drift for an episode seeded `seed` [rad]."""
    return float(np.random.default_rng([int(seed), DRIFT_STREAM]).uniform(-math.pi, math.pi))


def next_error(error: np.ndarray, speed: float, dt: float, config: NavigationConfig, direction: float,
               zeta: float) -> np.ndarray:
    """The error after one step of `dt` [s] at `speed` [m/s]: the drift grows by
    drift_fraction x speed x dt along `direction`; the heading error is zeta (a standard
    normal draw) x heading_noise_std_deg."""
    step = config.drift_fraction * abs(speed) * dt
    return np.array([error[0] + step * math.cos(direction), error[1] + step * math.sin(direction),
                     math.radians(config.heading_noise_std_deg) * zeta])


def estimated(state: np.ndarray, error: np.ndarray) -> np.ndarray:
    """The estimate of `state` [x, y, psi, u] under `error` [ex, ey, dpsi]."""
    x, y, psi, u = (float(v) for v in state[:4])
    return np.array([x + error[0], y + error[1], float(wrap_angle(psi + error[2])), u])
