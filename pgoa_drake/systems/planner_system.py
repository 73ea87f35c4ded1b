"""PlannerSystem: the planner port contract, around any pure planner object.

Inputs ``state`` (4), ``perception`` (abstract), ``target`` (2), and for a planner that
reacts between replans ``nearest_return`` (1, the latest ping's nearest range [m]);
outputs ``guidance`` (8), ``planner_diagnostics`` (see
:data:`pgoa_drake.planners.base.DIAGNOSTIC_FIELDS`) and ``predicted_path``
(2 x MAX_PREDICTED, NaN-padded; all NaN for planners that predict nothing). The plan is kept in abstract state
and recomputed by a periodic unrestricted update every ``replan_period``, never in an
output calc (which may run many times per step). A planner that reacts between replans
(:class:`~pgoa_drake.planners.base.ReactsBetweenReplans`) is instead looked at every
``check_period``: it replans when a periodic replan is due or when it says the scan is
urgent.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time
from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.guidance import vector as guidance_vector
from pgoa_drake.immutable import Immutable, frozen
from pgoa_drake.guidance.vector import GUIDANCE_SIZE
from pgoa_drake.planners.base import (DIAGNOSTIC_SIZE, MAX_PREDICTED, Planner, PlanResult, ReactsBetweenReplans,
                                      diagnostics_vector, predicted_vector)
from pgoa_drake.systems.lifetime import weak_calc


@dc.dataclass(frozen=True, eq=False)
class PlannerState(Immutable):
    """The plan kept in abstract state; never modified (Drake's clones of it are free)."""

    guidance: np.ndarray
    diagnostics: np.ndarray
    predicted: np.ndarray
    memory: Any
    replans: int = 0
    urgent_replans: int = 0
    """Replans made between the periodic ones because the planner said a scan was urgent."""
    next_replan: float = 0.0
    """When the next periodic replan is due [s] (used with per-ping checks only)."""
    urgent_pending: bool = False
    """An urgent replan was made since the last periodic one."""


class PlannerSystem(LeafSystem):
    """With `ground_velocity`, an input ``ground_velocity`` (2: the velocity over ground [m/s],
    a DVL's) is appended to the state the planner is given: [x, y, psi, u, vx, vy]
    (:func:`pgoa_drake.planners.common.water_estimate` reads the current off it). With
    `tracks`, and a planner that ``sees_tracks``, an abstract input ``tracks`` (the
    :class:`~pgoa_drake.tracking.tracker.TrackerState` of an ObstacleTracker) is handed to
    its ``plan`` as ``tracks=``."""

    def __init__(self, planner: Planner, initial_speed: float, ground_velocity: bool = False,
                 tracks: bool = False):
        super().__init__()
        if not isinstance(planner, Planner):
            raise TypeError(f"{type(planner).__name__} does not satisfy the Planner contract (planners.base)")
        self.planner = planner
        self._state = self.DeclareVectorInputPort("state", 4)
        self._perception = self.DeclareAbstractInputPort("perception", AbstractValue.Make(None))
        self._target = self.DeclareVectorInputPort("target", 2)
        self._ground = self.DeclareVectorInputPort("ground_velocity", 2) if ground_velocity else None
        self._tracks = (self.DeclareAbstractInputPort("tracks", AbstractValue.Make(None))
                        if tracks and getattr(planner, "sees_tracks", False) else None)
        initial = PlannerState(frozen(guidance_vector.hold(initial_speed)), frozen(np.zeros(DIAGNOSTIC_SIZE)),
                               frozen(np.full(2 * MAX_PREDICTED, np.nan)), planner.initial_memory())
        self._plan_index = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclareVectorOutputPort("guidance", GUIDANCE_SIZE, weak_calc(self._calc_guidance),
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort("planner_diagnostics", DIAGNOSTIC_SIZE, weak_calc(self._calc_diagnostics),
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort("predicted_path", 2 * MAX_PREDICTED, weak_calc(self._calc_predicted),
                                     prerequisites_of_calc={self.all_state_ticket()})
        check = planner.check_period if isinstance(planner, ReactsBetweenReplans) else None
        if check:
            self._nearest = self.DeclareVectorInputPort("nearest_return", 1)
            self.DeclarePeriodicUnrestrictedUpdateEvent(check, 0.0, self._check)
        else:
            self.DeclarePeriodicUnrestrictedUpdateEvent(planner.config.replan_period, 0.0, self._replan)
        # Forced too, so tests and tools can replan on demand (CalcForcedUnrestrictedUpdate).
        self.DeclareForcedUnrestrictedUpdateEvent(self._replan)

    @property
    def replan_period(self) -> float:
        return self.planner.config.replan_period

    def plan_state(self, context) -> PlannerState:
        return context.get_abstract_state(self._plan_index).get_value()

    def _check(self, context, state):
        """At a check: the periodic replan if it is due, else a replan only if the scan is urgent."""
        previous = self.plan_state(context)
        t = context.get_time()
        # Due within a thousandth of a check period: k checks of 0.1 s add up to k / 10 s
        # only to rounding.
        if t >= previous.next_replan - 1e-3 * self.planner.check_period:
            return self._replan(context, state)
        # At most one urgent replan between two periodic ones: a planner whose urgency its
        # own replan does not clear must not solve at every ping.
        if previous.urgent_pending:
            return EventStatus.DidNothing()
        nearest = float(self._nearest.Eval(context)[0])
        if not self.planner.urgent(t, self._navigation(context), nearest, previous.memory):
            return EventStatus.DidNothing()
        return self._replan(context, state, urgent=True)

    def _replan(self, context, state, urgent: bool = False):
        previous = self.plan_state(context)
        perception = self._perception.Eval(context) if self.planner.needs_perception else None
        start = time.perf_counter()
        extra = {} if self._tracks is None else {"tracks": self._tracks.Eval(context)}
        result: PlanResult = self.planner.plan(
            context.get_time(), self._navigation(context), perception, self._target.Eval(context),
            previous.memory, **extra)
        plan_ms = 1e3 * (time.perf_counter() - start)
        replans = previous.replans + 1
        period = self.replan_period
        next_replan = (previous.next_replan if urgent
                       else period * (math.floor(context.get_time() / period + 0.5) + 1))
        new = PlannerState(frozen(np.array(result.guidance, float)),
                           frozen(diagnostics_vector(result, plan_ms, replans)),
                           frozen(predicted_vector(result)), result.memory, replans,
                           previous.urgent_replans + urgent, next_replan, urgent)
        state.get_mutable_abstract_state(self._plan_index).set_value(new)
        return EventStatus.Succeeded()

    def _navigation(self, context) -> np.ndarray:
        """The state the planner is given: [x, y, psi, u], and [vx, vy] over ground if wired."""
        state = self._state.Eval(context)
        return state if self._ground is None else np.concatenate([state, self._ground.Eval(context)])

    def _calc_guidance(self, context, output):
        output.SetFromVector(self.plan_state(context).guidance)

    def _calc_diagnostics(self, context, output):
        output.SetFromVector(self.plan_state(context).diagnostics)

    def _calc_predicted(self, context, output):
        output.SetFromVector(self.plan_state(context).predicted)
