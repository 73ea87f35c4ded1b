"""The route-over-memory planner alone: the reference for what planning on the remembered map
can do, without PGOA's rules or predictive program.

At each replan the scan's returns join the shared :class:`ObstacleMemory` and an occupancy
grid (:class:`~pgoa_drake.planners.route_over_memory.RouteMap`, cells within D_s of a return
blocked, unknown water free); an A* route is planned from the AUV to the target, and the
AUV is steered by LOS (Eq 43-44) at the farthest point of that route it sees in a straight
line keeping D_s from every remembered return (the first route point if it sees none). It
knows nothing of its turning circle, so it may swing closer than D_s in a tight corner;
the bench reports its clearance like every other planner's.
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
                                        cruise_or_avoid, scan_points)
from pgoa_drake.planners.route_over_memory import RouteMap, farthest_visible


@dc.dataclass
class RoutePlannerConfig(BaselinePlannerConfig):
    replan_period: float = 1.0
    """Seconds between replans."""
    cell: float = 10.0
    """Cell of the occupancy grid [m]."""
    lookahead: float = 120.0
    """The guidance point lies at most this far along the route [m]."""
    step: float = 5.0
    """The route is searched for its farthest visible point every this many metres [m]."""

    BOUNDS: ClassVar[dict] = BaselinePlannerConfig.BOUNDS | {
        "replan_period": lim.PERIOD, "cell": lim.at_least(0.5, 1000.0, "m"),
        "lookahead": lim.positive(5000.0, "m"), "step": lim.at_least(0.5, 5000.0, "m")}

    def validate(self, scenario) -> None:
        """FieldError if the grid over world.bounds has more than limits.MAX_GRID_CELLS cells."""
        lim.check_grid("cell", scenario.world.bounds, self.cell)


@dc.dataclass(frozen=True, eq=False)
class RouteMemory(Immutable):
    obstacles: ObstacleMemory
    route_map: RouteMap
    progress: ProgressMonitor


class RoutePlanner:
    """LOS to the farthest visible point of an A* route over the remembered map."""

    needs_perception = True

    def __init__(self, config: RoutePlannerConfig, scenario=None):
        self.config = config
        self.ctx = PlannerContext.of(scenario)
        self.bounds = tuple(scenario.world.bounds) if scenario is not None else (0.0, 0.0, 2000.0, 2000.0)

    def initial_memory(self) -> RouteMemory:
        return RouteMemory(ObstacleMemory(), RouteMap.empty(self.bounds, self.config.cell,
                                                            self.ctx.auv.safety_distance), ProgressMonitor())

    def plan(self, t: float, state: np.ndarray, perception, target: np.ndarray,
             memory: RouteMemory) -> PlanResult:
        cfg, auv = self.config, self.ctx.auv
        pos = np.asarray(state[:2], float)
        returns = np.concatenate([scan_points(perception), self.ctx.fence(pos)])
        obstacles = memory.obstacles.updated(returns, t)
        route_map = memory.route_map.updated(returns)
        near = obstacles.near(pos, cfg.lookahead + auv.safety_distance)
        nearest = float(np.hypot(*(near - pos).T).min()) if len(near) else math.inf
        route = route_map.route(pos, target)
        if route is None:   # walled in on the map: head for the target and let the memory grow
            goal = np.asarray(target, float)
        else:
            seen = farthest_visible(route, pos, near, min(auv.safety_distance, nearest), lookahead=cfg.lookahead,
                                    step=cfg.step)
            goal = route[1] if seen is None else seen[0]
        progress = memory.progress.updated(t, pos, target, cfg.stuck_progress_m)
        speed = cruise_or_avoid(nearest, auv, cfg.caution_distance)
        return PlanResult(guidance_vector.point(goal, pos, speed), RouteMemory(obstacles, route_map, progress),
                          fallback=int(route is None), n_obstacles=perception.n_obstacles if perception else 0,
                          stuck=progress.stuck(t, cfg.stuck_window_s))
