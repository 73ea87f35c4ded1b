"""What PGOA carries from one replan to the next, as small immutable records.

:class:`PgoaMemory` holds the world-frame obstacle memory and the track memory D
(:mod:`pgoa_drake.tracking.obstacle_memory`), the mode, and one record per concern: the holds that
keep a decision for a while (:class:`Holds`), the progress toward the target
(:class:`Progress`), the trap state of Sec 4.5.2 (:class:`TrapState`), the last solve
(:class:`SolveCache`) and, for the route strategy, the remembered map as an occupancy grid
(:class:`~pgoa_drake.planners.route_over_memory.RouteMap`). Every record is replaced, never modified.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from pgoa_drake.immutable import Immutable
from pgoa_drake.tracking.obstacle_memory import ObstacleMemory, TrackMemory
from pgoa_drake.planners.base import EnvironmentType
from pgoa_drake.planners.pgoa.modes import Mode
from pgoa_drake.planners.route_over_memory import RouteMap


@dc.dataclass(frozen=True, eq=False)
class Holds(Immutable):
    """Hysteresis: a chosen side and a guidance point, kept for a while."""

    side: int = 0
    """The avoidance side last chosen (+1 left, -1 right, 0 none)."""
    side_until: float = -math.inf
    """It is kept until this time [s] unless the way clears."""
    goal: np.ndarray | None = None
    """The guidance point in use, kept until goal_until while it stays ahead."""
    goal_until: float = -math.inf
    goal_mode: Mode = Mode.AVOID
    """The mode that chose the held point."""
    goal_env: int = EnvironmentType.NONE
    goal_min_distance: float = math.inf

    def without_goal(self) -> "Holds":
        return dc.replace(self, goal=None, goal_until=-math.inf)


@dc.dataclass(frozen=True, eq=False)
class Progress(Immutable):
    """Progress toward the current target while its way is blocked."""

    target: tuple = ()
    """The current target (empty before the first replan)."""
    best_distance: float = math.inf
    """The nearest the AUV has been to it [m]."""
    avoid_since: float = math.nan
    """Since when the way has been blocked without progress (NaN: not blocked) [s]."""

    @staticmethod
    def start(target, distance: float) -> "Progress":
        """A new target, or a fresh start after a trap mode."""
        return Progress(tuple(target), distance, math.nan)

    def updated(self, t: float, distance: float, blocked: bool, step: float) -> "Progress":
        """Clear way: not avoiding. Blocked: the clock starts, and restarts whenever the AUV
        gets `step` metres nearer than ever before."""
        if not blocked:
            return dc.replace(self, avoid_since=math.nan, best_distance=min(self.best_distance, distance))
        if math.isnan(self.avoid_since) or distance < self.best_distance - step:
            return dc.replace(self, avoid_since=t, best_distance=min(self.best_distance, distance))
        return self

    def stalled(self, t: float, distance: float, blocked: bool, step: float, window: float) -> bool:
        """Whether :meth:`updated` would leave the clock at least `window` seconds old."""
        p = self.updated(t, distance, blocked, step)
        return blocked and t - p.avoid_since >= window


@dc.dataclass(frozen=True, eq=False)
class TrapState(Immutable):
    """Sec 4.5.2: the wall being followed and the place in D where the trap began."""

    follow_side: int = 0
    """The way round the wall (+1 left, -1 right)."""
    follow_start_distance: float = math.inf
    """Distance to the target where the following began [m]."""
    entry_index: int = 0
    """Index in the track memory D where the trap began (0: the mission's start)."""
    escape_index: int = 0
    """Index in D of the breadcrumb the way back is heading for."""


@dc.dataclass(frozen=True, eq=False)
class SolveCache(Immutable):
    """The last plan: reused between solves and by the fallbacks."""

    rates: np.ndarray | None = None
    """Heading rates of the last successful solve (None after a plan that solved nothing)."""
    guidance: np.ndarray | None = None
    guidance_time: float = -math.inf
    solve_time: float = -math.inf
    solve_goal: np.ndarray | None = None


@dc.dataclass(frozen=True, eq=False)
class PgoaMemory(Immutable):
    """Everything PGOA carries from one replan to the next; replaced, never modified."""

    obstacles: ObstacleMemory
    track: TrackMemory
    mode: Mode = Mode.CRUISE
    holds: Holds = Holds()
    progress: Progress = Progress()
    trap: TrapState = TrapState()
    cache: SolveCache = SolveCache()
    route_map: RouteMap | None = None
    """The remembered map the route strategy plans over (None for the paper strategy)."""
    nearest_at_plan: float = math.inf
    """The nearest remembered return at the last replan [m]: a scan whose nearest return is
    inside l_d when this was not is urgent (the emergency reaction)."""
    situations: tuple = ()
    """(track id, Encounter) of the vessels in a COLREG situation held until each is past
    (``colreg_hold_situation``; :meth:`PgoaPlanner._situations`)."""
    heading_at_plan: tuple = ()
    """(t [s], psi [rad]) at the last replan (empty before the first): the turn rate flown
    since, which ``turn_lag_s``'s prediction starts from."""
