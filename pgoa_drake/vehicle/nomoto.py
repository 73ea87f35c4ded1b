"""First-order Nomoto steering dynamics with a rate-limited, saturated rudder (beyond the paper).

The vehicle state is [x, y, psi, u, r, delta]: position, heading, speed through the water,
heading rate [rad/s] and rudder angle [rad]. Nomoto's first-order model (Nomoto, Taguchi,
Honda and Hirano 1957; Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control,
2011, Sec 7.2) is T dr/dt + r = K delta, with T = T' l_o / u and K = u / (R_turn
delta_max), so that full rudder turns on R_turn at every speed. An autopilot turns the
heading-rate command into a rudder command; the rudder follows it at a limited rate and
saturates. Speed and position are stepped as in Eq 3 (:mod:`pgoa_drake.vehicle.kinematics`).
"""

from __future__ import annotations

import math

import numpy as np

from pgoa_drake.config import AuvConfig, NomotoModel
from pgoa_drake.vehicle.kinematics import sanitize_commands, wrap_angle

MIN_SPEED = 0.1
"""Below this speed [m/s] T and K are those of this speed (both degenerate at rest)."""


def gain_and_time_constant(model: NomotoModel, auv: AuvConfig, u: float) -> tuple[float, float]:
    """(K [1/s], T [s]) at speed `u`."""
    u = max(abs(u), MIN_SPEED)
    return u / (auv.min_turn_radius * math.radians(model.max_rudder_deg)), model.time_constant_prime * auv.length / u


def rudder_command(r_cmd: float, r: float, model: NomotoModel, k: float) -> float:
    """The autopilot: delta_cmd = (r_cmd + g (r_cmd - r)) / K, within the rudder's limits [rad]."""
    limit = math.radians(model.max_rudder_deg)
    return min(max((r_cmd + model.rate_gain * (r_cmd - r)) / k, -limit), limit)


def step(state: np.ndarray, heading_rate: float, speed: float, auv: AuvConfig, model: NomotoModel,
         water=(0.0, 0.0)) -> np.ndarray:
    """One step of dt: the rudder moves towards the autopilot's command at its rate limit,
    r follows K delta exactly over the step (first order, delta held), psi by the trapezoid
    of r, and x, y, u as in Eq 3."""
    x, y, psi, u, r, delta = state
    r_cmd, u_cmd = sanitize_commands(heading_rate, speed, u, auv)
    dt = auv.dt
    k, t_const = gain_and_time_constant(model, auv, u)
    max_step = math.radians(model.rudder_rate_deg_s) * dt
    target = rudder_command(r_cmd, r, model, k)
    delta = delta + min(max(target - delta, -max_step), max_step)
    r_new = k * delta + (r - k * delta) * math.exp(-dt / t_const)
    du = min(max(u_cmd - u, -auv.max_acceleration * dt), auv.max_acceleration * dt)
    cx, cy = water
    return np.array([x + (u * math.cos(psi) + cx) * dt, y + (u * math.sin(psi) + cy) * dt,
                     float(wrap_angle(psi + 0.5 * (r + r_new) * dt)), u + du, r_new, delta])
