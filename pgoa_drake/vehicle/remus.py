"""A REMUS-class 3-DOF (surge, sway, yaw) manoeuvring model with a fin autopilot (beyond the paper).

The equations are Prestero's (MS thesis, MIT/WHOI 2001) in the horizontal plane, with the
centre of gravity on the centre of buoyancy (x_g = y_g = 0) and the fin force written
u^2 delta:

    (m - X_u.) du/dt = X_u|u| u|u| + (X_vr + m) v r + X_rr r^2 + T
    (m - Y_v.) dv/dt - Y_r. dr/dt = Y_v|v| v|v| + Y_r|r| r|r| + Y_uv u v + (Y_ur - m) u r + Y_uud u^2 delta
    -N_v. dv/dt + (I_zz - N_r.) dr/dt = N_v|v| v|v| + N_r|r| r|r| + N_uv u v + N_ur u r + N_uud u^2 delta

The coefficients (:class:`~pgoa_drake.config.RemusModel`) are Froude-scaled from the source's
1.33 m vehicle to ``AuvConfig.length``. The vehicle state is [x, y, psi, u, v, r, delta, e]:
position, heading, surge and sway speed through the water, heading rate, fin angle and the
autopilot's integral of the rate error. ``u`` is what the planners see as the speed.

Pure numpy and math; no Drake.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from pgoa_drake.config import AuvConfig, RemusModel
from pgoa_drake.vehicle.kinematics import sanitize_commands, wrap_angle

EXTRA_FIELDS = ("v", "r", "delta", "rate_integral")
"""The state a REMUS-class vehicle has beyond [x, y, psi, u]."""
MIN_SPEED = 0.1
"""Below this surge speed [m/s] the autopilot scales its gains as at this speed."""

# The metre exponent k of each coefficient's unit (kg m^k): under Froude scaling by lambda
# it is multiplied by lambda^(3 + k).
METRE_EXPONENTS = {
    "mass": 0, "izz": 2, "x_uu": -1, "x_udot": 0, "x_vr": 0, "x_rr": 1, "y_vdot": 0, "y_rdot": 1,
    "n_vdot": 1, "n_rdot": 2, "y_vv": -1, "y_rr": 1, "n_vv": 0, "n_rr": 2, "y_uv": -1, "y_ur": 0,
    "n_uv": 0, "n_ur": 1, "y_uu_fin": -1, "n_uu_fin": 0,
}


def scaled_coefficients(model: RemusModel, length: float) -> dict[str, float]:
    """The model's coefficients for a vehicle of `length` [m]: each one in kg m^k times
    (length / reference_length)^(3 + k) (Froude scaling, the same water)."""
    ratio = length / model.reference_length
    return {name: getattr(model, name) * ratio ** (3 + k) for name, k in METRE_EXPONENTS.items()}


@dc.dataclass(frozen=True)
class RemusDynamics:
    """The scaled model, ready to step: coefficients, the inverse sway-yaw mass matrix, and
    the autopilot's sign (the fin's effect on the yaw rate)."""

    auv: AuvConfig
    model: RemusModel
    c: dict
    inverse_mass: np.ndarray
    """(2, 2) inverse of [[m - Y_v., -Y_r.], [-N_v., I_zz - N_r.]]."""
    fin_sign: float
    """+1 if a positive fin turns the vehicle to positive r at first, else -1."""
    terms: tuple = ()
    """The coefficients of :meth:`accelerations` as floats, in its order."""

    @staticmethod
    def of(auv: AuvConfig, model: RemusModel) -> "RemusDynamics":
        c = scaled_coefficients(model, auv.length)
        mass = np.array([[c["mass"] - c["y_vdot"], -c["y_rdot"]], [-c["n_vdot"], c["izz"] - c["n_rdot"]]])
        inverse = np.linalg.inv(mass)
        fin_yaw = float(inverse[1] @ [c["y_uu_fin"], c["n_uu_fin"]])
        terms = tuple(float(t) for t in (
            c["x_uu"], c["x_vr"] + c["mass"], c["x_rr"], c["mass"] - c["x_udot"], c["y_vv"], c["y_rr"], c["y_uv"],
            c["y_ur"] - c["mass"], c["y_uu_fin"], c["n_vv"], c["n_rr"], c["n_uv"], c["n_ur"], c["n_uu_fin"],
            *inverse.ravel()))
        return RemusDynamics(auv, model, c, inverse, 1.0 if fin_yaw >= 0.0 else -1.0, terms)

    def accelerations(self, u: float, v: float, r: float, delta: float, thrust: float) -> tuple[float, float, float]:
        """(du/dt, dv/dt, dr/dt) of the three equations above."""
        (xuu, xvr_m, xrr, surge_mass, yvv, yrr, yuv, yur_m, yfin, nvv, nrr, nuv, nur, nfin,
         m00, m01, m10, m11) = self.terms
        du = (xuu * u * abs(u) + xvr_m * v * r + xrr * r * r + thrust) / surge_mass
        uu = u * u * delta
        y = yvv * v * abs(v) + yrr * r * abs(r) + yuv * u * v + yur_m * u * r + yfin * uu
        n = nvv * v * abs(v) + nrr * r * abs(r) + nuv * u * v + nur * u * r + nfin * uu
        return du, m00 * y + m01 * n, m10 * y + m11 * n

    def linear_sway_yaw(self, u: float = 1.0) -> np.ndarray:
        """(3, 3) Jacobian at straight running at surge `u` of [v, r, e] with the autopilot's
        loop closed (the fin unsaturated and without rate limit)."""
        c, m, md = self.c, self.inverse_mass, self.model
        scale = self.auv.length / u        # the autopilot's unit of rate, and of time
        damping = m @ np.array([[c["y_uv"] * u, (c["y_ur"] - c["mass"]) * u], [c["n_uv"] * u, c["n_ur"] * u]])
        fin = m @ np.array([c["y_uu_fin"], c["n_uu_fin"]]) * u * u
        # delta = -sign (k_p e_r l/u + k_i E), dE/dt = e_r (u/l) (l/u) = e_r: E integrates r l/u over t u/l.
        gain_r = -self.fin_sign * md.rate_gain * scale
        gain_e = -self.fin_sign * md.rate_integral_gain
        jac = np.zeros((3, 3))
        jac[:2, :2] = damping
        jac[:2, 1] += fin * gain_r
        jac[:2, 2] = fin * gain_e
        jac[2, 1] = 1.0
        return jac

    def fin_command(self, r_cmd: float, r: float, integral: float, u: float) -> float:
        """The autopilot: delta_cmd = -sign (k_p (r - r_cmd) l_o/u + k_i e), unsaturated [rad]."""
        scale = self.auv.length / max(abs(u), MIN_SPEED)
        md = self.model
        return -self.fin_sign * (md.rate_gain * (r - r_cmd) * scale + md.rate_integral_gain * integral)

    def thrust(self, u_cmd: float, u: float) -> float:
        """The speed loop: the drag at u_cmd plus the (bounded) acceleration towards it [N]."""
        c, a = self.c, self.auv
        accel = min(max((u_cmd - u) / self.model.speed_time_constant_s, -a.max_acceleration), a.max_acceleration)
        return -c["x_uu"] * u_cmd * abs(u_cmd) + (c["mass"] - c["x_udot"]) * accel


RK4_STEP_LIMIT = 2.5
"""The largest |eigenvalue| dt the Runge-Kutta step is trusted with (its stability region
reaches 2.78 on the real axis)."""


def full_fin_turn_radius(dyn: RemusDynamics, seconds: float = 300.0) -> float:
    """Radius [m] of the steady turn with the fin held at its limit, at 1 m/s of surge (the
    same at every speed: every term of the sway and yaw equations goes with u^2 at a given
    v / u and r l / u), by stepping the two equations from straight running for `seconds`."""
    delta, dt = math.radians(dyn.model.max_fin_deg), 0.05
    v = r = 0.0
    for _ in range(int(seconds / dt)):
        k1 = dyn.accelerations(1.0, v, r, delta, 0.0)
        k2 = dyn.accelerations(1.0, v + 0.5 * dt * k1[1], r + 0.5 * dt * k1[2], delta, 0.0)
        k3 = dyn.accelerations(1.0, v + 0.5 * dt * k2[1], r + 0.5 * dt * k2[2], delta, 0.0)
        k4 = dyn.accelerations(1.0, v + dt * k3[1], r + dt * k3[2], delta, 0.0)
        v += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        r += dt / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    return math.hypot(1.0, v) / abs(r) if r else math.inf


def unflyable_reason(auv: AuvConfig, model: RemusModel) -> str | None:
    """Why this model cannot be flown, or None: a mass that is not positive, a closed-loop
    eigenvalue with a non-negative real part (the autopilot does not hold it straight; the
    eigenvalues scale with the speed, so one speed decides for all), a loop too fast for
    auv.dt at max_speed, or a full-fin turn wider than auv.min_turn_radius (the planners
    would plan turns the vehicle cannot fly). The cross-flow drags' signs are the fields'
    bounds."""
    c = scaled_coefficients(model, auv.length)
    mass = np.array([[c["mass"] - c["y_vdot"], -c["y_rdot"]], [-c["n_vdot"], c["izz"] - c["n_rdot"]]])
    if not (c["mass"] - c["x_udot"] > 0.0 and np.all(np.linalg.eigvalsh(0.5 * (mass + mass.T)) > 0.0)):
        return "its mass with added mass (m - X_u., and m - Y_v., I_zz - N_r., Y_r., N_v.) is not positive"
    dyn = RemusDynamics.of(auv, model)
    eig = np.linalg.eigvals(dyn.linear_sway_yaw())
    worst = float(np.max(eig.real))
    if not worst < 0.0:
        return (f"the autopilot does not make it stable: its straight-running loop has an eigenvalue "
                f"with real part {worst:.3g} 1/s at 1 m/s (raise rate_gain or change the coefficients)")
    fastest = float(np.max(np.abs(eig))) * auv.max_speed
    if fastest * auv.dt > RK4_STEP_LIMIT:
        return (f"its loop is too fast for auv.dt: an eigenvalue of {fastest:.3g} 1/s at max_speed needs "
                f"dt <= {RK4_STEP_LIMIT / fastest:.3g} s")
    radius = full_fin_turn_radius(dyn)
    if not radius <= auv.min_turn_radius:
        return (f"at full fin ({model.max_fin_deg:g} deg) it turns on {radius:.3g} m, wider than "
                f"auv.min_turn_radius ({auv.min_turn_radius:g} m), the turn the planners plan with: raise "
                f"max_fin_deg or min_turn_radius")
    return None


def _rates(dyn: RemusDynamics, psi: float, u: float, v: float, r: float, delta: float, thrust: float,
           water) -> tuple:
    """d/dt of (x, y, psi, u, v, r), in floats (this runs four times a step)."""
    du, dv, dr = dyn.accelerations(u, v, r, delta, thrust)
    cos, sin = math.cos(psi), math.sin(psi)
    return u * cos - v * sin + water[0], u * sin + v * cos + water[1], r, du, dv, dr


def step(state: np.ndarray, heading_rate: float, speed: float, dyn: RemusDynamics, water=(0.0, 0.0)) -> np.ndarray:
    """One step of dt: the fin moves towards the autopilot's command at its rate limit and
    saturates, the rate error's integral grows (not while the fin is saturated the same way:
    anti-windup), and [x, y, psi, u, v, r] advance by classic Runge-Kutta with fin and
    thrust held."""
    auv, md = dyn.auv, dyn.model
    x, y, psi, u, v, r, delta, integral = (float(q) for q in state)
    r_cmd, u_cmd = sanitize_commands(heading_rate, speed, u, auv)
    dt = auv.dt
    limit = math.radians(md.max_fin_deg)
    wanted = dyn.fin_command(r_cmd, r, integral, u)
    target = min(max(wanted, -limit), limit)
    max_step = math.radians(md.fin_rate_deg_s) * dt
    delta = delta + min(max(target - delta, -max_step), max_step)
    pushing = -dyn.fin_sign * (r - r_cmd)      # the way the rate error moves the fin
    if wanted == target or pushing * wanted < 0.0:
        integral += (r - r_cmd) * dt      # e: the error r l/u integrated over time u/l
    thrust = dyn.thrust(u_cmd, u)
    w = (float(water[0]), float(water[1]))
    s0 = (x, y, psi, u, v, r)
    k1 = _rates(dyn, psi, u, v, r, delta, thrust, w)
    s1 = [a + 0.5 * dt * b for a, b in zip(s0, k1)]
    k2 = _rates(dyn, *s1[2:], delta, thrust, w)
    s2 = [a + 0.5 * dt * b for a, b in zip(s0, k2)]
    k3 = _rates(dyn, *s2[2:], delta, thrust, w)
    s3 = [a + dt * b for a, b in zip(s0, k3)]
    k4 = _rates(dyn, *s3[2:], delta, thrust, w)
    x, y, psi, u, v, r = (a + dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(s0, k1, k2, k3, k4))
    return np.array([x, y, float(wrap_angle(psi)), u, v, r, delta, integral])
