"""The planner contract: what every planner is (:class:`Planner`), what it returns
(:class:`PlanResult`), and the `planner_diagnostics` vector layout."""

from __future__ import annotations

import dataclasses as dc
import enum
from typing import Any, Protocol, runtime_checkable

import numpy as np


class EnvironmentType(enum.IntEnum):
    """What the planner decided it is facing at a replan (Sec 4.4)."""

    NONE = 0
    SIMPLE = 1
    DENSE = 2
    VORTEX = 3


@dc.dataclass(frozen=True)
class PlanResult:
    """One replan's output: the guidance vector plus what it cost and how it was reached."""

    guidance: np.ndarray
    memory: Any = None
    """Planner-private state carried to the next replan (treated as immutable)."""
    status: int = 0
    """Solver status code (0 = success or no solve)."""
    fallback: int = 0
    """Which fallback produced the guidance (0 = none)."""
    env_type: int = EnvironmentType.NONE
    n_obstacles: int = 0
    stuck: bool = False
    """The planner gives up (e.g. APF trapped in a local minimum): ends the episode as 'stuck'."""
    predicted: np.ndarray | None = None
    """(K, 2) predicted trajectory points, K <= MAX_PREDICTED (the paper's orange/pink marks)."""
    mode: int = 0
    """The planner's behaviour at this replan (PGOA: its ``Mode``; 0 for planners without modes)."""


@runtime_checkable
class PlannerConfig(Protocol):
    """What :class:`~pgoa_drake.systems.planner_system.PlannerSystem` reads of any planner's config."""

    replan_period: float
    """Seconds between replans (> 0)."""


@runtime_checkable
class Planner(Protocol):
    """The contract every planner satisfies (PGOA, APF, PSO, DWA, route, direct), pure Python.

    :class:`~pgoa_drake.systems.planner_system.PlannerSystem` wraps one as a LeafSystem: every
    ``config.replan_period`` it calls ``plan`` with the time, the state [x, y, psi, u] (in a
    current [x, y, psi, u, vx, vy], with the velocity over ground: read the current with
    :func:`pgoa_drake.planners.common.water_estimate`, and the first four entries by index), this
    scan's perception (None when ``needs_perception`` is false) and the current target, and
    the memory the previous call returned (``initial_memory()`` the first time). Planners
    get the scan through the perception alone: its obstacles' ``points`` are the returns,
    placed at the ping's pose, so no planner reads the raw ranges.
    """

    config: PlannerConfig
    needs_perception: bool

    def initial_memory(self) -> Any:
        """What the first call to :meth:`plan` is given (immutable, or never modified)."""
        ...

    def plan(self, t: float, state: np.ndarray, perception: Any, target: np.ndarray,
             memory: Any) -> "PlanResult":
        """One replan: the guidance and the memory for the next call."""
        ...


@runtime_checkable
class ReactsBetweenReplans(Protocol):
    """A planner that may need to replan before its next periodic replan (PGOA's emergency
    reaction). :class:`~pgoa_drake.systems.planner_system.PlannerSystem` then looks every
    ``check_period`` seconds (the sonar's ping period) and replans at once when ``urgent``
    says so; the periodic replans keep their times."""

    check_period: float | None
    """Seconds between checks; None: no checks (replans at ``config.replan_period`` only)."""

    def urgent(self, t: float, state: np.ndarray, nearest_return: float, memory: Any) -> bool:
        """Whether the latest ping, whose nearest return is `nearest_return` metres off (inf
        with none), calls for a replan now (cheap: it runs at every ping)."""
        ...


MAX_PREDICTED = 20
"""Length of the `predicted_path` output: up to this many (x, y) points, NaN-padded."""

DIAGNOSTIC_FIELDS = ("plan_ms", "replans", "status", "fallback", "env_type", "n_obstacles", "stuck", "mode")
DIAGNOSTIC_SIZE = len(DIAGNOSTIC_FIELDS)


def diagnostics_vector(result: PlanResult, plan_ms: float, replans: int) -> np.ndarray:
    return np.array([plan_ms, replans, result.status, result.fallback, int(result.env_type),
                     result.n_obstacles, float(result.stuck), int(result.mode)])


def predicted_vector(result: PlanResult) -> np.ndarray:
    """The `predicted_path` output: [x0, y0, x1, y1, ...], NaN where there is no point."""
    out = np.full(2 * MAX_PREDICTED, np.nan)
    if result.predicted is not None and len(result.predicted):
        pts = np.asarray(result.predicted, float)[:MAX_PREDICTED]
        out[: 2 * len(pts)] = pts.ravel()
    return out
