"""What the baseline planners (APF, PSO, DWA) share, so they are compared on equal terms.

Every baseline sees the same inputs as PGOA: the scan's world returns (from the
perception value, i.e. placed at the pose the ping was taken from), remembered in the same
:class:`~pgoa_drake.tracking.obstacle_memory.ObstacleMemory` with its default cell, horizon and
size; the same vehicle limits and speeds (``scenario.auv``: cruise 3.5 m/s, avoidance
2.0 m/s when something is within ``caution_distance``); the same LOS guidance.
"""


import dataclasses as dc
import math
from typing import ClassVar

import numpy as np

from pgoa_drake import limits as lim
from pgoa_drake.config import AuvConfig, PerceptionConfig, SonarConfig
from pgoa_drake.planners.geometry import point_clearance, segment_clearance  # noqa: F401 (re-exported)
from pgoa_drake.tracking.obstacle_memory import ObstacleMemory


@dc.dataclass
class BaselinePlannerConfig:
    """The options every baseline planner has, with one meaning for all (YAML fields of
    each baseline's config, which derives from this)."""

    caution_distance: float = 60.0
    """Avoidance speed with a return within this distance, cruise speed otherwise [m]."""
    stuck_window_s: float = 0.0
    """Give up ('stuck') after this long without progress toward the target [s]; 0: never."""
    stuck_progress_m: float = 10.0
    """What counts as progress: the distance to the target dropping by this much [m]."""

    BOUNDS: ClassVar[dict] = {"caution_distance": lim.MARGIN, "stuck_window_s": lim.HOLD,
                              "stuck_progress_m": lim.DISTANCE}
    """Field bounds (:mod:`pgoa_drake.limits`); each baseline's table adds its own fields."""


@dc.dataclass
class TrackOptions:
    """How a planner that sees the obstacle tracker's tracks uses them (PGOA, DWA; issue 14,
    beyond the paper). Only a scenario with ``tracking:`` has tracks."""

    use_tracks: bool = True
    """The returns of MOVING tracks stay out of the obstacle memory (and PGOA's route map:
    they would leave a wake of phantom walls), and the planner keeps each predicted point of
    its plan from each such track's predicted position at the same time. False treats every
    return as static, as the paper does (the comparison that shows what the prediction buys)."""
    track_sigma: float = 2.0
    """A moving track's radius is its extent plus this many standard deviations of its
    predicted position."""
    track_margin: float = 5.0
    """A return within a moving track's extent plus this of its centre is the track's [m]."""

    BOUNDS: ClassVar[dict] = {"use_tracks": lim.Flag(), "track_sigma": lim.at_least(0.0, 10.0),
                              "track_margin": lim.MARGIN}


GEOFENCE_SPACING = 4.0
"""Spacing of the geofence's points along the bounds [m] (PGOA's solve_cell)."""


def geofence_points(bounds, inside: float | None, safety_distance: float, position,
                    radius: float) -> np.ndarray:
    """The stretch of the world's bounds within `radius` of `position`, as points every
    GEOFENCE_SPACING metres on the bounds pushed `safety_distance - inside` outwards: a
    planner that keeps D_s from them stays `inside` metres inside the world. None of them
    with `inside` None (no geofence)."""
    if inside is None:
        return np.zeros((0, 2))
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    out = safety_distance - inside
    x0, y0 = float(position[0]), float(position[1])
    parts = []
    for fixed, axis, lo, hi, centre, along in ((xmin - out, 0, ymin - out, ymax + out, x0, y0),
                                               (xmax + out, 0, ymin - out, ymax + out, x0, y0),
                                               (ymin - out, 1, xmin - out, xmax + out, y0, x0),
                                               (ymax + out, 1, xmin - out, xmax + out, y0, x0)):
        gap = abs(fixed - centre)
        if gap > radius:
            continue
        half = math.sqrt(radius * radius - gap * gap)
        s = np.arange(math.ceil(max(lo, along - half) / GEOFENCE_SPACING),
                      math.floor(min(hi, along + half) / GEOFENCE_SPACING) + 1) * GEOFENCE_SPACING
        pts = np.column_stack([np.full(len(s), fixed), s]) if axis == 0 else np.column_stack([s, np.full(len(s), fixed)])
        parts.append(pts)
    return np.concatenate(parts) if parts else np.zeros((0, 2))


@dc.dataclass(frozen=True)
class PlannerContext:
    """The parts of a scenario a planner uses (defaults when built without one)."""

    auv: AuvConfig
    sonar: SonarConfig
    perception: PerceptionConfig
    seed: int
    bounds: tuple = (0.0, 0.0, 2000.0, 2000.0)
    geofence_inside: float | None = None
    """See ``WorldConfig.geofence_inside`` (None: no geofence)."""

    @staticmethod
    def of(scenario) -> "PlannerContext":
        if scenario is None:
            return PlannerContext(AuvConfig(), SonarConfig(), PerceptionConfig(), 0)
        return PlannerContext(scenario.auv, scenario.sonar, scenario.perception, int(scenario.seed),
                              tuple(scenario.world.bounds), scenario.world.geofence_inside)

    def fence(self, position) -> np.ndarray:
        """The geofence's points within sonar range of `position` (:func:`geofence_points`)."""
        return geofence_points(self.bounds, self.geofence_inside, self.auv.safety_distance, position,
                               self.sonar.range)


def water_estimate(state) -> np.ndarray:
    """The water's velocity [m/s] as the vehicle can estimate it: the navigation's velocity
    over ground (a DVL's bottom track, `state` [4:6]) less its velocity through the water
    along its heading, u (cos psi, sin psi). 0 for a 4-entry state (no velocity over ground:
    still water)."""
    s = np.asarray(state, float)
    if len(s) < 6:
        return np.zeros(2)
    return s[4:6] - s[3] * np.array([np.cos(s[2]), np.sin(s[2])])


def predicted_drift(state, predict: bool) -> np.ndarray | None:
    """The water velocity a planner's prediction is carried by: :func:`water_estimate` when
    it `predict`s the current and the state has a velocity over ground, else None (the
    still-water prediction)."""
    return water_estimate(state) if predict and len(state) > 4 else None


def scan_points(perception) -> np.ndarray:
    """(K, 2) world points of this scan's returns: each perceived obstacle's ``points``,
    placed at the ping's pose (none without a perception)."""
    if perception is None:
        return np.zeros((0, 2))
    pts = [ob.points for ob in perception.obstacles]
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def remember(memory: ObstacleMemory, perception, t: float, fence=None) -> ObstacleMemory:
    """`memory` with this scan's returns (and the geofence's points near the AUV, `fence`)
    added (a new value; the old one is unchanged)."""
    points = scan_points(perception)
    if fence is not None and len(fence):
        points = np.concatenate([points, fence])
    return memory.updated(points, t)


def cruise_or_avoid(nearest: float, auv: AuvConfig, caution_distance: float) -> float:
    """The paper's speeds (Sec 5): avoidance speed with an obstacle within
    `caution_distance`, cruise speed otherwise."""
    return auv.avoidance_speed if nearest <= caution_distance else auv.cruise_speed


@dc.dataclass(frozen=True)
class ProgressMonitor:
    """Give-up rule: no net progress toward the target for `window_s` seconds.

    ``best`` is the smallest distance to the current target seen so far; it counts as
    progress only when it drops by at least ``progress_m``, and ``since`` is when that last
    happened. A new target restarts the clock. ``window_s <= 0`` disables it.
    """

    target: tuple[float, float] | None = None
    best: float = math.inf
    since: float = 0.0

    def updated(self, t: float, position, target, progress_m: float) -> "ProgressMonitor":
        tgt = (float(target[0]), float(target[1]))
        d = math.hypot(tgt[0] - position[0], tgt[1] - position[1])
        if self.target != tgt:
            return ProgressMonitor(tgt, d, t)
        if d <= self.best - progress_m:
            return ProgressMonitor(tgt, d, t)
        return self

    def stuck(self, t: float, window_s: float) -> bool:
        return window_s > 0 and t - self.since > window_s

