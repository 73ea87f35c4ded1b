"""The predictive model and the weighted cost of PGOA (Eq 22-29), with analytic gradients.

Decision variables are the predicted heading rates r_0 .. r_{N-1}, each held for `h`
seconds at the avoidance speed u. We chose heading rates over (R, guidance-point)
parameters because the turn-rate and turning-radius constraints of Sec 4.3.2 then become
simple bounds (|r| <= u / R_min), the model is the plant's own Eq 3, and every cost term is
a smooth function of them with a cheap exact gradient.

Prediction (Eq 3 with a midpoint heading, second-order accurate for large h):
    psi_k = psi_0 + h sum_{j<k} r_j,   psibar_k = psi_k + h r_k / 2,
    p_{k+1} = p_k + u h (cos psibar_k, sin psibar_k) + h c,   k = 0 .. N-1,
with c the estimated water velocity (`drift`, beyond the paper; 0 in still water). The
current does not depend on the rates, so it shifts the points and leaves every gradient
as it is.

A second reading of the current (:class:`HeldCourse`, beyond the paper): the guidance flies
the plan over ground (an arc about a fixed centre, or LOS to a predicted point), so it
steers the drift out and holds the planned heading sequence as the course over ground.
The water then changes only the speed along it, :func:`ground_speed` v(psibar_k):
    p_{k+1} = p_k + v(psibar_k) h (cos psibar_k, sin psibar_k),
and d step_k / d psibar_k gains v'(psibar_k) h (cos, sin). In still water v = u: the
paper's prediction.

Moving obstacles (issue 14, beyond the paper) enter the distance d_k of every term and
of constraint (b) at the same time as the predicted point: `movers` (T, N, 3) holds, for
each tracked moving obstacle, its predicted centre c_tk and radius rho_tk at the time of
p_k, and d_k = min(static distance, min_t |p_k - c_tk| - rho_tk). The centres do not
depend on the rates either, so the gradient is the unit vector from the nearer of the two,
as for a static point.
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np

from pgoa_drake.tracking import tracker


@functools.lru_cache(maxsize=8)
def _lower_triangle(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.tril_indices(n)


@dc.dataclass(frozen=True)
class Rollout:
    psi_bar: np.ndarray
    """(N,) midpoint headings."""
    points: np.ndarray
    """(N, 2) predicted positions p_1 .. p_N."""
    heading_end: float
    """psi_N."""
    perp: np.ndarray
    """(N, 2) d step_k / d psibar_k, the derivative every gradient is built from."""


@dc.dataclass(frozen=True)
class HeldCourse:
    """The estimated water velocity for the held-course reading of the current (module
    docstring): passed as `drift`, it sets the speed over ground along the predicted course
    instead of carrying the points."""

    velocity: np.ndarray
    """(2,) water velocity [m/s]."""


def ground_speed(course, u: float, water) -> tuple[np.ndarray, np.ndarray]:
    """Speed over ground [m/s] along `course` [rad] of a vehicle at `u` [m/s] through the
    `water` (velocity (2,) [m/s]) that crabs into the water's cross component c_perp to
    hold that course, and its derivative in the course:
        v = sqrt(u^2 - c_perp^2) + c_par,   dv/dcourse = c_perp (1 + c_par / sqrt(u^2 - c_perp^2)),
    with c_par = c . (cos, sin), c_perp = c . (-sin, cos). A cross component above 0.995 u,
    which no heading can hold, is taken as 0.995 u (and its derivative as 0)."""
    wx, wy = float(water[0]), float(water[1])
    cos, sin = np.cos(course), np.sin(course)
    along, cross = wx * cos + wy * sin, -wx * sin + wy * cos
    room = u * u - cross * cross
    floor = (0.1 * u) ** 2
    root = np.sqrt(np.maximum(room, floor))
    return root + along, cross + np.where(room > floor, cross * along / root, 0.0)


@dc.dataclass(frozen=True)
class TurnLag:
    """A vehicle whose turn rate follows its command with a first-order lag (beyond the
    paper, whose Eq 3 turns at the commanded rate at once). With time constant tau and the
    rate rho_0 flown now, the rate at the start of step k is
        rho_{k+1} = a rho_k + (1 - a) r_k,   a = exp(-h / tau),
    and the rate flown over step k, on average,
        rbar_k = r_k + beta (rho_k - r_k),   beta = (tau / h)(1 - a),
    which is linear in the commanded rates: rbar = M r + b. The rollout and every cost term
    then take rbar where the paper takes r, and each gradient in r is M^T times the one in
    rbar (a Jacobian's rows times M); bounds (a) and (c) stay on the commanded rates."""

    matrix: np.ndarray
    """(N, N) M, lower triangular."""
    offset: np.ndarray
    """(N,) b = M's response to rho_0."""

    @staticmethod
    def of(tau: float, h: float, n: int, rate_now: float) -> "TurnLag":
        """The lag of time constant `tau` [s] > 0 over `n` steps of `h` [s] from `rate_now` [rad/s]."""
        a = math.exp(-h / tau)
        beta = tau / h * (1.0 - a)
        k, j = np.indices((n, n))
        matrix = np.where(j < k, beta * (1.0 - a) * a ** np.maximum(k - 1 - j, 0), 0.0)
        matrix[np.diag_indices(n)] = 1.0 - beta
        return TurnLag(matrix, beta * a ** np.arange(n) * rate_now)

    def flown(self, rates: np.ndarray) -> np.ndarray:
        """rbar of commanded `rates` (N,) or of each row of (G, N)."""
        return np.asarray(rates, float) @ self.matrix.T + self.offset


def flown_rates(rates: np.ndarray, lag: TurnLag | None) -> np.ndarray:
    """The rates a vehicle with `lag` flies for the commanded `rates` (`rates` with none)."""
    return np.asarray(rates, float) if lag is None else lag.flown(rates)


def drift_offsets(n: int, h: float, drift) -> np.ndarray | float:
    """(n, 2) displacement by the water after each of n steps of h seconds: h c (k + 1);
    0.0 when `drift` is None (still water) or a :class:`HeldCourse` (no displacement)."""
    if drift is None or isinstance(drift, HeldCourse):
        return 0.0
    return h * np.arange(1, n + 1)[:, None] * np.asarray(drift, float)[None, :2]


def step_speeds(psi_bar: np.ndarray, u: float, drift) -> tuple[np.ndarray, np.ndarray] | None:
    """With a :class:`HeldCourse`, :func:`ground_speed` at each midpoint heading (any
    shape); None otherwise (every step at u, the paper's)."""
    return ground_speed(psi_bar, u, drift.velocity) if isinstance(drift, HeldCourse) else None


def rollout(rates: np.ndarray, position, psi0: float, u: float, h: float, drift=None) -> Rollout:
    """Predicted positions for heading rates `rates` (Eq 3, midpoint heading), carried by
    the water velocity `drift` [m/s] (None: still water; a :class:`HeldCourse`: along the
    held course at the speed over ground)."""
    r = np.asarray(rates, float)
    psi = psi0 + h * np.concatenate([[0.0], np.cumsum(r)])
    psi_bar = psi[:-1] + 0.5 * h * r
    cos, sin = np.cos(psi_bar), np.sin(psi_bar)
    held = step_speeds(psi_bar, u, drift)
    if held is None:
        steps = u * h * np.column_stack([cos, sin])
        perp = u * h * np.column_stack([-sin, cos])
    else:
        v, dv = held
        steps = h * v[:, None] * np.column_stack([cos, sin])
        perp = h * np.column_stack([dv * cos - v * sin, dv * sin + v * cos])
    points = np.asarray(position, float)[:2] + np.cumsum(steps, axis=0) + drift_offsets(len(r), h, drift)
    return Rollout(psi_bar, points, float(psi[-1]), perp)


def rates_towards(goal, position, psi0: float, u: float, h: float, n: int, bound: float) -> np.ndarray:
    """The (n,) heading rates of steering at `goal`: each step turns by the heading error to
    the goal seen from where the step starts, within the rate bound (the line of sight
    the fallback's guidance flies, as a rate sequence :func:`rollout` can check)."""
    p, psi = np.asarray(position, float)[:2].copy(), float(psi0)
    rates = np.zeros(n)
    for k in range(n):
        error = math.atan2(goal[1] - p[1], goal[0] - p[0]) - psi
        error = (error + math.pi) % (2.0 * math.pi) - math.pi
        rates[k] = min(bound, max(-bound, error / h))
        mid = psi + 0.5 * h * rates[k]
        p += u * h * np.array([math.cos(mid), math.sin(mid)])
        psi += h * rates[k]
    return rates


def point_jacobian(ro: Rollout, h: float) -> np.ndarray:
    """d p_k / d r_j as an (N, N, 2) array [k, j, xy], zero for j > k. The reference for
    :func:`contract_points` and :func:`row_jacobian`, which the solver uses instead.

    p_{k+1} depends on r_j for j <= k: through psibar_j (weight h/2) and psibar_i, j < i <= k
    (weight h). Index k here is the 0-based row of `ro.points` (p_{k+1}).
    """
    n = len(ro.psi_bar)
    perp = ro.perp                                                              # d step_i / d psibar_i
    jac = np.zeros((n, n, 2))
    # Inclusive cumulative sums of perp over i, so sum_{j < i <= k} perp_i = C_k - C_j.
    c = np.cumsum(perp, axis=0)
    k_idx, j_idx = _lower_triangle(n)
    jac[k_idx, j_idx] = h * (c[k_idx] - c[j_idx]) + 0.5 * h * perp[j_idx]
    return jac


def _perp_and_cumsum(ro: Rollout):
    """perp_i = d step_i / d psibar_i and its inclusive cumulative sum C (both (N, 2))."""
    return ro.perp, np.cumsum(ro.perp, axis=0)


def contract_points(g: np.ndarray, ro: Rollout, h: float) -> np.ndarray:
    """sum_k g_k . d p_k / d r_j for all j, in O(N) without the (N, N, 2) Jacobian.

    With G_j = sum_{k>=j} g_k and H_j = sum_{k>=j} g_k . C_k (reverse cumulative sums),
    the sum is h (H_j - G_j . C_j) + (h / 2) perp_j . G_j.
    """
    perp, c = _perp_and_cumsum(ro)
    G = np.cumsum(g[::-1], axis=0)[::-1]
    H = np.cumsum(np.einsum("kd,kd->k", g, c)[::-1])[::-1]
    return h * (H - np.einsum("jd,jd->j", G, c)) + 0.5 * h * np.einsum("jd,jd->j", perp, G)


def row_jacobian(g: np.ndarray, ro: Rollout, h: float) -> np.ndarray:
    """The (N, N) matrix [k, j] = g_k . d p_k / d r_j (lower triangular), by outer products."""
    perp, c = _perp_and_cumsum(ro)
    jac = h * (np.einsum("kd,kd->k", g, c)[:, None] - g @ c.T) + 0.5 * h * (g @ perp.T)
    return np.tril(jac)


def nearest_distances(points: np.ndarray, obstacles: np.ndarray):
    """Distance from each point to its nearest obstacle point and the unit gradient.

    Returns (d (N,), grad (N, 2)); d = inf and grad = 0 with no obstacle points.
    """
    if len(obstacles) == 0:
        return np.full(len(points), np.inf), np.zeros_like(points)
    dx = points[:, 0:1] - obstacles[None, :, 0]                 # (N, M)
    dy = points[:, 1:2] - obstacles[None, :, 1]
    d2 = dx * dx + dy * dy
    j = np.argmin(d2, axis=1)
    rows = np.arange(len(points))
    d = np.sqrt(d2[rows, j])
    grad = np.column_stack([dx[rows, j], dy[rows, j]]) / np.maximum(d, 1e-9)[:, None]
    return d, grad


def with_movers(d: np.ndarray, points: np.ndarray, movers) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distances `d` (..., N) of `points` (..., N, 2) lowered to the `movers` (T, N, 3)
    where those are nearer: (d, the unit vector from the nearer obstacle (..., N, 2), which
    entries are the movers' (..., N) bool)."""
    if movers is None or not len(movers):
        return d, None, np.zeros(d.shape, bool)
    gaps, off = tracker.mover_gaps(points, movers)                            # (..., T, N), (..., T, N, 2)
    t = np.argmin(gaps, axis=-2)                                        # (..., N)
    dm = np.take_along_axis(gaps, t[..., None, :], axis=-2)[..., 0, :]
    nearest = np.take_along_axis(off, t[..., None, :, None], axis=-3)[..., 0, :, :]
    unit = nearest / np.maximum(np.hypot(nearest[..., 0], nearest[..., 1]), 1e-9)[..., None]
    closer = dm < d
    return np.where(closer, dm, d), unit, closer


@dc.dataclass(frozen=True)
class CostWeights:
    """k1 .. k5 of Eq 22-27 and the distances they use."""

    safety: float = 10.0          # k1, Eq 22
    heading_change: float = 2.0   # k2, Eq 23
    target: float = 1.0           # k3, Eq 25
    path: float = 0.0             # k4, Eq 26 (constant at a fixed speed: see docs/paper_map.md)
    area: float = 1.0             # k5, Eq 27 / 29
    safety_distance: float = 25.0     # D_s
    safety_margin: float = 15.0       # the safety term acts below D_s + margin
    l_s: float = 60.0
    l_d: float = 40.0
    mu: float = 0.2                   # slope of the tanh relaxation (Eq 29)


def safety_term(d: np.ndarray, w: CostWeights):
    """Eq 22 (one-sided reading): gamma_s = max(0, D_s + margin - d) / D_s and d/dd."""
    gap = w.safety_distance + w.safety_margin - d
    active = gap > 0
    return np.where(active, gap, 0.0) / w.safety_distance, np.where(active, -1.0 / w.safety_distance, 0.0)


def area_term(d: np.ndarray, w: CostWeights):
    """Eq 27 relaxed by Eq 29, read as a cost: (1 - f'_a) / 2, i.e. ~0 in the non-avoidance
    zone, ~1/2 in SOA and ~1 in EOA; returns the value and its derivative in d (0 at d = inf,
    as tanh gives)."""
    t1, t2 = np.tanh(w.mu * (d - w.l_d)), np.tanh(w.mu * (d - w.l_s))
    return 0.5 * (1.0 - 0.5 * (t1 + t2)), -0.25 * w.mu * ((1 - t1 * t1) + (1 - t2 * t2))


def cost_and_gradient(rates: np.ndarray, position, psi0: float, u: float, h: float,
                      goal: np.ndarray, obstacles: np.ndarray, w: CostWeights, drift=None, movers=None):
    """Eq 28: sum over the horizon of the squared weight functions, and its gradient.

    f_s (Eq 22) keeps predicted points off the obstacles, f_z (Eq 23) penalises heading
    change h r_k, f_l (Eq 25) pulls predicted points to the guidance point `goal`
    (normalised by the horizon length), f_a (Eq 27/29) prices the avoidance zone each
    predicted point is in. Returns (J, dJ/dr).
    """
    return cost_constraint_and_gradients(rates, position, psi0, u, h, goal, obstacles, w, drift, movers)[0]


def cost_constraint_and_gradients(rates: np.ndarray, position, psi0: float, u: float, h: float,
                                  goal: np.ndarray, obstacles: np.ndarray, w: CostWeights, drift=None, movers=None):
    """((J, dJ/dr), (d, dd/dr)): the cost of :func:`cost_and_gradient` and the distances of
    :func:`distance_constraint` from one rollout and one distance computation.

    The solver's hot path (100-150 calls a hard solve, on 10 rates and a hundred or so
    points, where numpy's cost is per call, not per element), so it does in one pass what
    :func:`rollout`, :func:`nearest_distances`, :func:`contract_points` and
    :func:`row_jacobian` do (the tests check it against them): the x and y parts apart, the
    perpendiculars and their cumulative sums once, and the ufuncs called directly
    (``add.accumulate`` for ``cumsum``, broadcasting for ``outer``, a cached mask for
    ``tril``: the same operations in the same order, so the same bits).
    """
    r = np.asarray(rates, float)
    n = len(r)
    uh = u * h
    psi_bar = psi0 + h * (_accumulate(r) - 0.5 * r)
    cos, sin = np.cos(psi_bar), np.sin(psi_bar)
    held = step_speeds(psi_bar, u, drift)
    if held is None:
        px = position[0] + uh * _accumulate(cos)
        py = position[1] + uh * _accumulate(sin)
    else:
        v, dv = held
        px = position[0] + h * _accumulate(v * cos)
        py = position[1] + h * _accumulate(v * sin)
    if drift is not None and held is None:
        carried = drift_offsets(n, h, drift)
        px, py = px + carried[:, 0], py + carried[:, 1]
    if len(obstacles):
        dx = px[:, None] - obstacles[:, 0]
        dy = py[:, None] - obstacles[:, 1]
        d2 = dx * dx + dy * dy
        rows, j = _rows(n), d2.argmin(axis=1)
        d = np.sqrt(d2[rows, j])
        inv = 1.0 / np.maximum(d, 1e-9)
        nx, ny = dx[rows, j] * inv, dy[rows, j] * inv
    else:
        d, nx, ny = np.full(n, np.inf), np.zeros(n), np.zeros(n)
    if movers is not None and len(movers):
        d, unit, closer = with_movers(d, np.column_stack([px, py]), movers)
        nx, ny = np.where(closer, unit[:, 0], nx), np.where(closer, unit[:, 1], ny)
    s, ds = safety_term(d, w)
    a, da = area_term(d, w)
    scale2 = max(uh * n, 1e-6) ** 2
    tx, ty = px - goal[0], py - goal[1]
    J = (w.safety ** 2 * np.dot(s, s) + w.heading_change ** 2 * h * h * np.dot(r, r)
         + w.target ** 2 * (np.dot(tx, tx) + np.dot(ty, ty)) / scale2 + w.area ** 2 * np.dot(a, a))
    # dJ / dp_k, then through the rollout (contract_points); dd_k / dr_j (row_jacobian).
    k_d = 2 * w.safety ** 2 * s * ds + 2 * w.area ** 2 * a * da
    gx = (2 * w.target ** 2 / scale2) * tx + k_d * nx
    gy = (2 * w.target ** 2 / scale2) * ty + k_d * ny
    if held is None:
        perp_x, perp_y = -uh * sin, uh * cos
    else:
        perp_x, perp_y = h * (dv * cos - v * sin), h * (dv * sin + v * cos)
    cx, cy = _accumulate(perp_x), _accumulate(perp_y)
    big_gx, big_gy = _accumulate(gx[::-1])[::-1], _accumulate(gy[::-1])[::-1]
    big_h = _accumulate((gx * cx + gy * cy)[::-1])[::-1]
    grad = (h * (big_h - big_gx * cx - big_gy * cy) + 0.5 * h * (perp_x * big_gx + perp_y * big_gy)
            + 2 * w.heading_change ** 2 * h * h * r)
    nx_col, ny_col = nx[:, None], ny[:, None]
    jac = h * ((nx * cx + ny * cy)[:, None] - nx_col * cx - ny_col * cy) \
        + 0.5 * h * (nx_col * perp_x + ny_col * perp_y)
    return (float(J), grad), (d, np.where(_lower_mask(n), jac, 0.0))


_accumulate = np.add.accumulate
"""``np.cumsum`` of a 1-D array without its dispatch (cumsum is this accumulate)."""


@functools.lru_cache(maxsize=8)
def _rows(n: int) -> np.ndarray:
    rows = np.arange(n)
    rows.flags.writeable = False
    return rows


@functools.lru_cache(maxsize=8)
def _lower_mask(n: int) -> np.ndarray:
    """np.tril's own mask (``np.tri(n, dtype=bool)``), made once per horizon length."""
    mask = np.tri(n, dtype=bool)
    mask.flags.writeable = False
    return mask


def batch_rollout(rates: np.ndarray, position, psi0: float, u: float, h: float,
                  drift=None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`rollout` of each row of `rates` (G, N) at once: the headings psi_0 .. psi_N
    (G, N + 1) and the predicted points (G, N, 2)."""
    g = rates.shape[0]
    psi = psi0 + h * np.concatenate([np.zeros((g, 1)), np.cumsum(rates, axis=1)], axis=1)
    psi_bar = psi[:, :-1] + 0.5 * h * rates
    held = step_speeds(psi_bar, u, drift)
    if held is None:
        steps = u * h * np.stack([np.cos(psi_bar), np.sin(psi_bar)], axis=-1)
    else:
        steps = h * held[0][..., None] * np.stack([np.cos(psi_bar), np.sin(psi_bar)], axis=-1)
    return psi, np.asarray(position, float)[:2] + np.cumsum(steps, axis=1) + drift_offsets(rates.shape[1], h, drift)


def predicted_distances(rates: np.ndarray, position, psi0: float, u: float, h: float,
                        obstacles: np.ndarray, drift=None, movers=None) -> tuple[np.ndarray, np.ndarray]:
    """For each row of `rates` (G, N): the predicted points (G, N, 2) and each one's distance
    to the nearest obstacle point or mover (G, N; inf with none)."""
    r = np.atleast_2d(np.asarray(rates, float))
    _, points = batch_rollout(r, position, psi0, u, h, drift)
    d, _ = nearest_distances(points.reshape(-1, 2), obstacles)
    return points, with_movers(d.reshape(r.shape), points, movers)[0]


def longest_clear(distances: np.ndarray, needed: float) -> int:
    """The row of `distances` (G, N) that keeps `needed` for the most leading steps, the
    larger smallest distance breaking ties: in clutter where no plan keeps the distance over
    the whole horizon, the one that keeps it longest leaves the most replans to find a way
    (a time-to-violation choice, beyond the paper)."""
    d = np.atleast_2d(distances)
    short = d < needed
    kept = np.where(short.any(axis=1), np.argmax(short, axis=1), d.shape[1])
    return int(np.lexsort((d.min(axis=1), kept))[-1])


def costs_and_clearances(rates: np.ndarray, position, psi0: float, u: float, h: float,
                         goal: np.ndarray, obstacles: np.ndarray, w: CostWeights,
                         drift=None, movers=None) -> tuple[np.ndarray, np.ndarray]:
    """Eq 28's cost (as :func:`cost_and_gradient`, without the gradient) and the smallest
    predicted distance to an obstacle, for each row of `rates` (G, N) at once: (G,), (G,)."""
    r = np.atleast_2d(np.asarray(rates, float))
    n = r.shape[1]
    points, d = predicted_distances(r, position, psi0, u, h, obstacles, drift, movers)
    s, _ = safety_term(d, w)
    a, _ = area_term(d, w)
    scale = max(u * h * n, 1e-6)
    to_goal = points - np.asarray(goal, float)
    costs = (w.safety ** 2 * (s * s).sum(axis=1) + w.heading_change ** 2 * ((h * r) ** 2).sum(axis=1)
             + w.target ** 2 * (to_goal * to_goal).sum(axis=(1, 2)) / scale ** 2 + w.area ** 2 * (a * a).sum(axis=1))
    return costs, d.min(axis=1)


def turning_circle_clearances(positions, headings, radius: float, obstacles: np.ndarray,
                              n_points: int = 16) -> np.ndarray:
    """For each pose (G positions (G, 2), headings (G,)): the smallest distance from the full
    turning circle of `radius` tangent to it on the left (column 0) and on the right
    (column 1) to an obstacle point: (G, 2), inf with none."""
    end = np.atleast_2d(np.asarray(positions, float))
    psi = np.atleast_1d(np.asarray(headings, float))
    g = len(end)
    if not len(obstacles):
        return np.full((g, 2), np.inf)
    normal = np.stack([-np.sin(psi), np.cos(psi)], axis=-1)                           # (G, 2), to the left
    theta = np.linspace(0.0, 2.0 * math.pi, n_points, endpoint=False)
    ring = radius * np.stack([np.cos(theta), np.sin(theta)], axis=-1)                  # (P, 2)
    out = np.empty((g, 2))
    for column, side in enumerate((1.0, -1.0)):
        centres = end + side * radius * normal                                         # (G, 2)
        points = (centres[:, None, :] + ring[None, :, :]).reshape(-1, 2)
        d, _ = nearest_distances(points, obstacles)
        out[:, column] = d.reshape(g, n_points).min(axis=1)
    return out


def escape_clearances(rates: np.ndarray, position, psi0: float, u: float, h: float, radius: float,
                      obstacles: np.ndarray, n_points: int = 16, drift=None) -> np.ndarray:
    """For each row of `rates` (G, N): the larger, over the two sides, of the smallest
    distance from a full turning circle of `radius`, tangent to the predicted pose at the
    end of the horizon, to an obstacle point (inf with none). A plan whose end keeps the
    safety distance on such a circle leaves the AUV a way to turn round and loiter."""
    r = np.atleast_2d(np.asarray(rates, float))
    psi, points = batch_rollout(r, position, psi0, u, h, drift)
    return turning_circle_clearances(points[:, -1], psi[:, -1], radius, obstacles, n_points).max(axis=1)


def distance_constraint(rates: np.ndarray, position, psi0: float, u: float, h: float,
                        obstacles: np.ndarray, drift=None, movers=None):
    """Sec 4.3.2b: distance of each predicted point to the nearest obstacle (or mover), and d d / d r."""
    ro = rollout(rates, position, psi0, u, h, drift)
    d, dgrad = nearest_distances(ro.points, obstacles)
    if movers is not None and len(movers):
        d, unit, closer = with_movers(d, ro.points, movers)
        dgrad = np.where(closer[:, None], unit, dgrad)
    return d, row_jacobian(dgrad, ro, h)
