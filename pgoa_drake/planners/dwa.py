"""Dynamic window approach (DWA) baseline (Fox, Burgard and Thrun 1997), for a vehicle that
can neither stop nor turn in place.

At each replan DWA samples constant-speed, constant-heading-rate arcs over the window of
commands the AUV can actually reach: heading rates r in [-u / R_turn, +u / R_turn] (the
heading rate has no dynamics in Eq 3, so the whole turn-rate range is reachable at once)
at the avoidance and the cruise speed (only the avoidance speed with a return within
``caution_distance``, the speed rule every planner here shares), never zero: the AUV cannot
stop. The plant follows a speed command at ``max_acceleration``; since r_max(u) = u / R_turn
every speed sweeps the same curvatures, so the arcs' geometry does not depend on it. Each arc is rolled out over a
horizon of ``horizon_m`` metres, at least half a minimum turning circle (pi R_turn = 78.5 m)
so that a full-rate turn can swing the AUV round before it reaches what it turns from, and
scored as in Fox et al.::

    G = alpha * heading + beta * clearance + gamma * speed

- heading = 1 - |angle between the heading and the bearing to the target| / pi, both at
  the point the arc reaches after one replan period (Fox et al. judge the heading "after
  the next time interval"; judged at the end of an 80 m arc instead, every arc overshoots a
  near target and the AUV circles it for ever);
- clearance = min(c, clearance_cap) / clearance_cap, c the arc's smallest distance to a
  remembered sonar return (this scan and the shared ObstacleMemory); an arc whose c is below
  ``admissible_clearance`` is not admissible (the AUV cannot brake, so "admissible" is "stays
  clear for the whole horizon");
- speed = u / cruise speed.

With a scenario's ``tracking:`` (issue 14, beyond Fox et al.; ``use_tracks``), each arc's points
are also kept from each MOVING track's predicted position at the time the arc reaches them
(s / u), its extent plus ``track_sigma`` standard deviations: DWA's velocity obstacle of
a tracked vessel. The tracks' returns stay out of the memory (they are where the vessel
was) and count where they are now, in this scan.

The best admissible arc is followed as ARC guidance (centre, radius u / |r|, direction), a
straight one as POINT guidance to its end. If no arc is admissible, the one with the largest
clearance is taken (``fallback`` = 1). Everything is vectorised over the samples.

Tuning (how the defaults were chosen). Criterion: no collision, clearance >= D_s, then the
shortest mean path / oracle ratio, on the six convex paper episodes (simple and dense,
seeds 1-3), then the vortex (seeds 1-3). One change at a time from (alpha, beta) = (1, 0.5):
alpha in {0.5, 2}, beta in {0.2, 1}, horizon_m in {100, 120}, admissible_clearance 15,
n_rates 15. Every setting reached all six convex targets, mean ratios 1.047-1.053.
On the vortex (1, 0.5) reached 2 of 3, (1, 0.2) and (2, 0.5) 3 of 3; (2, 0.5) kept >= 27 m
clearance everywhere (1, 0.2 came to 25.1 m) and had the shorter worst vortex path (ratio
1.40 against 1.53): the defaults. 31 heading rates x 2 speeds, 20 points per arc,
horizon 80 m (just over half a turning circle; longer ones changed nothing here), D_s as
the admissible clearance (15 m changed nothing: the clearance term already keeps away),
cap 2 D_s; replanning every 0.5 s (1.75 m at cruise speed).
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
from pgoa_drake.planners.common import (BaselinePlannerConfig, PlannerContext, ProgressMonitor, TrackOptions,
                                        point_clearance, predicted_drift, scan_points)
from pgoa_drake.tracking import tracker
from pgoa_drake.vehicle.kinematics import wrap_angle


@dc.dataclass
class DwaPlannerConfig(BaselinePlannerConfig, TrackOptions):
    replan_period: float = 0.5
    """Seconds between replans."""
    n_rates: int = 31
    """Heading-rate samples over [-u / R_turn, u / R_turn] (odd: includes straight ahead)."""
    horizon_m: float = 80.0
    """Arc length of each rollout [m]; must be >= pi R_turn (half a minimum turning circle)."""
    n_points: int = 20
    """Points per rollout checked for clearance."""
    alpha: float = 2.0
    """Weight of the heading score."""
    beta: float = 0.5
    """Weight of the clearance score."""
    gamma: float = 0.1
    """Weight of the speed score."""
    admissible_clearance: float = 25.0
    """Arcs closer than this to a remembered return are not admissible [m] (default D_s)."""
    clearance_cap: float = 50.0
    """Clearance beyond this scores the same [m] (default 2 D_s)."""
    predict_current: bool = False
    """Arcs are carried by the current estimated from the velocity over ground (beyond Fox et
    al.; off by default, as PGOA's ``predict_current``)."""

    BOUNDS: ClassVar[dict] = BaselinePlannerConfig.BOUNDS | TrackOptions.BOUNDS | {
        "replan_period": lim.PERIOD, "n_rates": lim.count(1, 1001), "horizon_m": lim.DISTANCE,
        "n_points": lim.count(1, 1000), "alpha": lim.WEIGHT, "beta": lim.WEIGHT, "gamma": lim.WEIGHT,
        "admissible_clearance": lim.MARGIN, "clearance_cap": lim.DISTANCE, "predict_current": lim.Flag()}

    def validate(self, scenario) -> None:
        """FieldError unless horizon_m >= pi R_turn (half a minimum turning circle)."""
        half_circle = math.pi * scenario.auv.min_turn_radius
        if self.horizon_m < half_circle - 1e-9:
            raise lim.FieldError("horizon_m", f"is shorter than half a minimum turning circle "
                                 f"(pi auv.min_turn_radius = {half_circle:.1f} m), got {self.horizon_m:g}")


@dc.dataclass(frozen=True)
class DwaMemory(Immutable):
    obstacles: ObstacleMemory
    progress: ProgressMonitor


def arc_fractions(n_points: int) -> np.ndarray:
    """(n_points,) where along a rollout its points lie, as fractions of its length (the last at the end)."""
    return np.linspace(1.0 / n_points, 1.0, n_points)


def rollouts(position, psi: float, speeds: np.ndarray, rates: np.ndarray, horizon_m: float,
             n_points: int, drift=None) -> tuple[np.ndarray, np.ndarray]:
    """Constant (u, r) arcs from the pose: points (S, n_points, 2) and final headings (S,).

    Sample k is (speeds[k], rates[k]); each covers `horizon_m` metres through the water (a
    scalar or one per sample), ending at the last point; with the water velocity `drift`
    [m/s] each point is carried by it for the time taken to reach it (beyond Fox et al.).
    """
    horizon = np.broadcast_to(np.asarray(horizon_m, float), np.shape(speeds))
    s = horizon[:, None] * arc_fractions(n_points)[None, :]                      # arc length (S, n)
    kappa = rates / speeds                                               # curvature (S,)
    dpsi = kappa[:, None] * s
    small = np.abs(kappa) < 1e-9
    safe = np.where(small, 1.0, kappa)[:, None]
    # x = (sin(psi + k s) - sin psi) / k, y = -(cos(psi + k s) - cos psi) / k; straight if k = 0.
    dx = np.where(small[:, None], s * math.cos(psi), (np.sin(psi + dpsi) - math.sin(psi)) / safe)
    dy = np.where(small[:, None], s * math.sin(psi), -(np.cos(psi + dpsi) - math.cos(psi)) / safe)
    pts = np.asarray(position, float)[:2] + np.stack([dx, dy], axis=-1)
    if drift is not None:
        pts = pts + (s / speeds[:, None])[..., None] * np.asarray(drift, float)[:2]
    return pts, psi + dpsi[:, -1]


class DwaPlanner:
    """Dynamic window over constant arcs; see the module docstring."""

    needs_perception = True
    sees_tracks = True

    def __init__(self, config: DwaPlannerConfig, scenario=None):
        self.config = config
        self.ctx = PlannerContext.of(scenario)
        half_circle = math.pi * self.ctx.auv.min_turn_radius
        if config.horizon_m < half_circle - 1e-9:
            raise ValueError(f"DWA horizon_m = {config.horizon_m:g} m is shorter than half a "
                             f"minimum turning circle (pi R_turn = {half_circle:.1f} m)")

    def initial_memory(self) -> DwaMemory:
        return DwaMemory(ObstacleMemory(), ProgressMonitor())

    def window(self, nearest: float) -> tuple[np.ndarray, np.ndarray]:
        """The sampled (speeds, rates), one pair per sample (S,), (S,)."""
        cfg, auv = self.config, self.ctx.auv
        speeds = [auv.avoidance_speed] if nearest <= cfg.caution_distance else [
            auv.avoidance_speed, auv.cruise_speed]
        unit = np.linspace(-1.0, 1.0, cfg.n_rates) if cfg.n_rates > 1 else np.zeros(1)
        # r_max(u) = u / R_turn (Sec 4.1): every speed sweeps the same curvatures.
        rates = np.concatenate([unit * auv.max_heading_rate(v) for v in speeds])
        return np.repeat(np.array(speeds, float), len(unit)), rates

    def score(self, position, psi: float, target, speeds, rates, obstacles, drift=None, movers=None):
        """(G, clearance, admissible, rollout points) for each sample. `movers` (the MOVING
        tracks and the tracker's time, and the replan's time) count at the time each point
        is reached."""
        cfg, auv = self.config, self.ctx.auv
        pts, _ = rollouts(position, psi, speeds, rates, cfg.horizon_m, cfg.n_points, drift)
        clear = point_clearance(pts, obstacles).min(axis=1)
        if movers is not None:
            clear = np.minimum(clear, self._mover_clearance(pts, speeds, *movers))
        # Heading is judged where the arc is after one replan period (Fox et al.: after the
        # next time interval), clearance over the whole horizon.
        first, psi_1 = rollouts(position, psi, speeds, rates, 1e-9 + speeds * cfg.replan_period, 1, drift)
        tgt = np.asarray(target, float)[:2]
        end = first[:, 0]
        to_t = np.arctan2(tgt[1] - end[:, 1], tgt[0] - end[:, 0])
        heading = 1.0 - np.abs(wrap_angle(to_t - psi_1)) / math.pi
        clearance = np.minimum(clear, cfg.clearance_cap) / cfg.clearance_cap
        g = cfg.alpha * heading + cfg.beta * clearance + cfg.gamma * speeds / auv.cruise_speed
        return g, clear, clear >= cfg.admissible_clearance, pts

    def _mover_clearance(self, pts: np.ndarray, speeds: np.ndarray, tracks: list, t_tracks: float,
                         t: float) -> np.ndarray:
        """(S,) each arc's least distance to the MOVING `tracks`' predicted discs, each point
        at the time the arc reaches it."""
        cfg = self.config
        s = cfg.horizon_m * arc_fractions(cfg.n_points)                      # as rollouts places them
        out = np.full(len(pts), np.inf)
        for u in np.unique(speeds):   # one set of times per speed
            rows = speeds == u
            movers = tracker.predicted_movers(tracks, t_tracks, t + s / u, cfg.track_sigma)
            gaps, _ = tracker.mover_gaps(pts[rows], movers)                 # (G, M, n)
            out[rows] = gaps.min(axis=(1, 2))
        return out

    def plan(self, t: float, state: np.ndarray, perception, target: np.ndarray,
             memory: DwaMemory, tracks=None) -> PlanResult:
        cfg, auv = self.config, self.ctx.auv
        x, y, psi = (float(v) for v in state[:3])
        p = np.array([x, y])
        moving = tracker.moving(tracks) if cfg.use_tracks else []
        # A MOVING track's returns are where it is now: this scan's points, not the memory's.
        static, now = tracker.split_returns(scan_points(perception), moving, cfg.track_margin)
        obstacles = memory.obstacles.updated(np.concatenate([static, self.ctx.fence(state)]), t)
        near = np.concatenate([obstacles.near(p, cfg.horizon_m + cfg.clearance_cap), now])
        movers = (moving, tracks.t, t) if moving else None
        nearest = float(np.hypot(*(near - p).T).min()) if len(near) else math.inf
        speeds, rates = self.window(nearest)
        # The same current estimate as PGOA's (none without a velocity over ground).
        drift = predicted_drift(state, cfg.predict_current)
        g, clear, ok, pts = self.score(p, psi, target, speeds, rates, near, drift, movers)
        fallback = 0
        if ok.any():
            k = int(np.argmax(np.where(ok, g, -np.inf)))
        else:
            k = int(np.argmax(clear + 1e-6 * g))
            fallback = 1
        speed, rate = float(speeds[k]), float(rates[k])
        end = pts[k, -1]
        if abs(rate) * auv.min_turn_radius < 1e-6 * speed:
            guidance = guidance_vector.point(end, p, speed)
        else:
            radius = speed / abs(rate)
            direction = 1.0 if rate > 0 else -1.0
            centre = p + direction * radius * np.array([-math.sin(psi), math.cos(psi)])
            guidance = guidance_vector.arc(centre, radius, direction, end, speed)
        progress = memory.progress.updated(t, p, target, cfg.stuck_progress_m)
        idx = np.linspace(0, cfg.n_points - 1, min(cfg.n_points, 20)).astype(int)
        return PlanResult(guidance, memory=DwaMemory(obstacles, progress), fallback=fallback,
                          n_obstacles=len(near), stuck=progress.stuck(t, cfg.stuck_window_s),
                          predicted=pts[k, idx])
