"""AUV kinematics (Eq 1-3): the planar constant-depth model with phi = theta = v = w = 0."""

from __future__ import annotations

import math

import numpy as np

from pgoa_drake.config import AuvConfig


def wrap_angle(a):
    """Wrap an angle (or array) to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def sanitize_commands(heading_rate: float, speed: float, u: float,
                      config: AuvConfig) -> tuple[float, float]:
    """Clamp commands to the vehicle's limits; a non-finite command means 0 turn / hold speed.

    The heading rate is bounded by min(u / R_turn, 35 deg/s) (Sec 4.1, 4.3.2a), the speed
    by [0, max_speed], so NaN or negative values never reach the dynamics.
    """
    if not math.isfinite(heading_rate):
        heading_rate = 0.0
    if not math.isfinite(speed):
        speed = u
    r_max = config.max_heading_rate(u)
    return min(max(heading_rate, -r_max), r_max), min(max(speed, 0.0), config.max_speed)


def step(state: np.ndarray, heading_rate: float, speed: float, config: AuvConfig,
         water=(0.0, 0.0)) -> np.ndarray:
    """One forward-Euler step of Eq 3 over dt: state = [x, y, psi, u].

    x += (u cos psi + c_x) dt, y += (u sin psi + c_y) dt, psi += r dt, and u moves toward
    the commanded speed at most max_acceleration * dt (the paper's u = v_c, made causal).
    (c_x, c_y) = `water` is the water's velocity [m/s] where the AUV is (beyond the paper;
    :mod:`pgoa_drake.world.currents`): u is the speed through the water.
    """
    x, y, psi, u = state
    r, u_cmd = sanitize_commands(heading_rate, speed, u, config)
    dt = config.dt
    du = min(max(u_cmd - u, -config.max_acceleration * dt), config.max_acceleration * dt)
    cx, cy = water
    return np.array([
        x + (u * math.cos(psi) + cx) * dt,
        y + (u * math.sin(psi) + cy) * dt,
        float(wrap_angle(psi + r * dt)),
        u + du,
    ])
