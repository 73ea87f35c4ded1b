"""Artificial potential field (APF) baseline (Khatib 1986, as commonly used for AUVs).

At each replan the AUV is pulled toward the current target by a unit attraction and pushed
away from the sonar returns within ``influence_distance`` (this scan and the shared
:class:`~pgoa_drake.tracking.obstacle_memory.ObstacleMemory`). The resulting force's direction is
the desired heading (guidance HEADING mode), which the rate-limited AUV follows at the
vehicle's turn-rate limit: it cannot turn in place or stop, so a force pointing backwards
makes it turn round on its minimum turning circle.

Repulsion. Returns are binned by bearing from the AUV into ``sector_deg`` sectors and only
the nearest return of each sector pushes, so the force does not depend on how densely
the memory samples a surface (a raw sum over points would). Each sector's push has
Khatib's profile, scaled to ``k_rep`` at the safety distance D_s::

    g(rho) = (1/rho - 1/rho_0) / (1/D_s - 1/rho_0) * (D_s / rho)^2,   rho < rho_0

so ``g(D_s) = 1`` and ``g(rho_0) = 0``. A tangential component ``k_tan * g(rho)``
perpendicular to each push, on the side of the target (kept for the whole encounter
so it cannot flip), is the usual remedy for the head-on case, where attraction and
repulsion are collinear and a pure APF stops turning.

Give-up. APF is trapped by concave obstacles (local minima, or a limit cycle of turning
round); the episode ends as ``stuck`` (``PlanResult.stuck``) when the distance to the
target has not dropped by ``stuck_progress_m`` for ``stuck_window_s`` seconds.

Tuning (how the defaults were chosen). Criterion: no collision, clearance >= D_s, then
the shortest mean path / oracle ratio, over the six convex paper episodes (simple and
dense, seeds 1-3). k_rep in {1, 2, 4} x k_tan in {0, 0.5, 1} at rho_0 = 60 m, then rho_0 in
{50, 60, 80} m and a 0.5 s replan period: every setting reached all six targets. Plain APF
(k_tan = 0) had mean ratios 1.07-1.08; with circulation 1.056-1.067, but a clearance down
to 12-18 m on dense seed 2 for most settings. rho_0 = 80 m (the sonar range), k_rep = 2,
k_tan = 1 was the only setting that kept >= D_s in all six (min 29 m), mean ratio 1.059
(the best, 1.057, came within 22.9 m). The replan period made no difference (0.2 s kept:
APF is cheap). The give-up window, 150 s (525 m at cruise speed), is longer than any
detour round the paper's convex obstacles took, so only a real trap ends as ``stuck``; in
the vortex APF ends stuck on every seed.
"""


import dataclasses as dc
import math
from typing import ClassVar

import numpy as np

from pgoa_drake.guidance import vector as guidance_vector
from pgoa_drake import limits as lim
from pgoa_drake.immutable import Immutable
from pgoa_drake.tracking.obstacle_memory import ObstacleMemory
from pgoa_drake.planners.base import PlanResult
from pgoa_drake.planners.common import (BaselinePlannerConfig, PlannerContext, ProgressMonitor,
                                        cruise_or_avoid, remember)


@dc.dataclass
class ApfPlannerConfig(BaselinePlannerConfig):
    replan_period: float = 0.2
    """Seconds between replans."""
    k_att: float = 1.0
    """Magnitude of the attraction toward the target (constant: a conic potential)."""
    k_rep: float = 2.0
    """Repulsion of one sector's nearest return at the safety distance D_s, relative to
    the attraction."""
    k_tan: float = 1.0
    """Tangential (circulating) component relative to the repulsion; 0 for plain APF."""
    influence_distance: float = 80.0
    """rho_0 [m]: returns farther away do not push."""
    sector_deg: float = 5.0
    """Bearing sectors [deg]: only the nearest return of each pushes."""
    stuck_window_s: float = 150.0
    """Give up ('stuck') after this long without progress toward the target [s]; APF's
    default gives up, as the others do not, because a potential-field minimum never clears."""

    BOUNDS: ClassVar[dict] = BaselinePlannerConfig.BOUNDS | {
        "replan_period": lim.PERIOD, "k_att": lim.positive(lim.MAX_WEIGHT), "k_rep": lim.WEIGHT,
        "k_tan": lim.WEIGHT, "influence_distance": lim.DISTANCE, "sector_deg": lim.positive(360.0, "deg")}

    def validate(self, scenario) -> None:
        """FieldError unless rho_0 > D_s (Khatib's profile divides by 1/D_s - 1/rho_0)."""
        ds = scenario.auv.safety_distance
        if not self.influence_distance > ds:
            raise lim.FieldError("influence_distance", f"must exceed auv.safety_distance ({ds:g} m), "
                                 f"got {self.influence_distance:g}")


@dc.dataclass(frozen=True)
class ApfMemory(Immutable):
    obstacles: ObstacleMemory
    progress: ProgressMonitor
    side: float = 0.0
    """+1 / -1: the side the tangential force circulates to in the current encounter; 0: none."""


def sector_nearest(position, points: np.ndarray, sector: float) -> np.ndarray:
    """The nearest of `points` (M, 2) in each bearing sector of width `sector` [rad] about `position`."""
    if not len(points):
        return points
    rel = points - np.asarray(position, float)[:2]
    dist = np.hypot(rel[:, 0], rel[:, 1])
    order = np.argsort(dist, kind="stable")
    bins = np.floor((np.arctan2(rel[order, 1], rel[order, 0]) + math.pi) / sector).astype(np.int64)
    _, first = np.unique(bins, return_index=True)
    return points[order[first]]


def apf_force(position, target, obstacles: np.ndarray, config: ApfPlannerConfig,
              safety_distance: float, side: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(attraction + repulsion + tangential, the repulsion alone) at `position`.

    `obstacles` (M, 2) are the pushing returns (one per sector). The tangential component
    of each is its push rotated by +90 deg (`side` = +1: the AUV circulates
    counter-clockwise about the return) or -90 deg (`side` = -1), or none (`side` = 0).
    """
    p = np.asarray(position, float)[:2]
    to_target = np.asarray(target, float)[:2] - p
    dist = math.hypot(*to_target)
    att = config.k_att * to_target / dist if dist > 1e-9 else np.zeros(2)
    rep = np.zeros(2)
    tan = np.zeros(2)
    if len(obstacles):
        away = p - obstacles
        rho = np.maximum(np.hypot(away[:, 0], away[:, 1]), 1e-6)
        rho0, ds = config.influence_distance, safety_distance
        g = np.where(rho < rho0, (1 / rho - 1 / rho0) / (1 / ds - 1 / rho0) * (ds / rho) ** 2, 0.0)
        unit = away / rho[:, None]
        rep = config.k_rep * (g[:, None] * unit).sum(axis=0)
        if side:
            perp = side * np.column_stack([-unit[:, 1], unit[:, 0]])
            tan = config.k_tan * config.k_rep * (g[:, None] * perp).sum(axis=0)
    return att + rep + tan, rep


class ApfPlanner:
    """Potential-field steering; see the module docstring."""

    needs_perception = True

    def __init__(self, config: ApfPlannerConfig, scenario=None):
        self.config = config
        self.ctx = PlannerContext.of(scenario)

    def initial_memory(self) -> ApfMemory:
        return ApfMemory(ObstacleMemory(), ProgressMonitor())

    def plan(self, t: float, state: np.ndarray, perception, target: np.ndarray,
             memory: ApfMemory) -> PlanResult:
        cfg, auv = self.config, self.ctx.auv
        x, y, psi = (float(v) for v in state[:3])
        obstacles = remember(memory.obstacles, perception, t, self.ctx.fence(state))
        near = obstacles.near((x, y), cfg.influence_distance)
        pushing = sector_nearest((x, y), near, math.radians(cfg.sector_deg))
        side = memory.side if len(pushing) else 0.0
        if len(pushing) and not side and cfg.k_tan:
            # Circulate toward the target's side of the repulsion (left if the target lies
            # left of the push-away direction), kept until nothing pushes any more.
            _, rep = apf_force((x, y), target, pushing, cfg, auv.safety_distance)
            to_t = np.asarray(target, float)[:2] - (x, y)
            cross = rep[0] * to_t[1] - rep[1] * to_t[0]
            if abs(cross) < 1e-9 * math.hypot(*rep) * math.hypot(*to_t):
                # Exactly head-on: circulate the way the AUV already points.
                cross = rep[0] * math.sin(psi) - rep[1] * math.cos(psi)
            side = 1.0 if cross > 0 else -1.0
        force, _ = apf_force((x, y), target, pushing, cfg, auv.safety_distance, side)
        psi_d = math.atan2(force[1], force[0]) if math.hypot(*force) > 1e-9 else psi
        nearest = float(np.hypot(*(near - (x, y)).T).min()) if len(near) else math.inf
        speed = cruise_or_avoid(nearest, auv, cfg.caution_distance)
        progress = memory.progress.updated(t, (x, y), target, cfg.stuck_progress_m)
        stuck = progress.stuck(t, cfg.stuck_window_s)
        return PlanResult(guidance_vector.heading(psi_d, speed),
                          memory=ApfMemory(obstacles, progress, side),
                          n_obstacles=len(pushing), stuck=stuck)
