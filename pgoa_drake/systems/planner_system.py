"""PlannerSystem: the planner port contract, around any pure planner object.

Inputs ``state`` (4), ``perception`` (abstract), ``target`` (2);
outputs ``guidance`` (8), ``planner_diagnostics`` (see
:data:`pgoa_drake.planners.base.DIAGNOSTIC_FIELDS`) and ``predicted_path``
(2 x MAX_PREDICTED, NaN-padded; all NaN for planners that predict nothing). The plan is kept in abstract state
and recomputed by a periodic unrestricted update every ``replan_period``, never in an
output calc (which may run many times per step).
"""

from __future__ import annotations

import dataclasses as dc
import time
from typing import Any

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake import guidance_vector
from pgoa_drake.immutable import Immutable, frozen
from pgoa_drake.guidance_vector import GUIDANCE_SIZE
from pgoa_drake.planners.base import (DIAGNOSTIC_SIZE, MAX_PREDICTED, Planner, PlanResult,
                                      diagnostics_vector, predicted_vector)


@dc.dataclass(frozen=True, eq=False)
class PlannerState(Immutable):
    """The plan kept in abstract state; never modified (Drake's clones of it are free)."""

    guidance: np.ndarray
    diagnostics: np.ndarray
    predicted: np.ndarray
    memory: Any
    replans: int = 0


class PlannerSystem(LeafSystem):
    def __init__(self, planner: Planner, initial_speed: float):
        super().__init__()
        if not isinstance(planner, Planner):
            raise TypeError(f"{type(planner).__name__} does not satisfy the Planner contract (planners.base)")
        self.planner = planner
        self._state = self.DeclareVectorInputPort("state", 4)
        self._perception = self.DeclareAbstractInputPort("perception", AbstractValue.Make(None))
        self._target = self.DeclareVectorInputPort("target", 2)
        initial = PlannerState(frozen(guidance_vector.hold(initial_speed)), frozen(np.zeros(DIAGNOSTIC_SIZE)),
                               frozen(np.full(2 * MAX_PREDICTED, np.nan)), planner.initial_memory())
        self._plan_index = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclareVectorOutputPort("guidance", GUIDANCE_SIZE, self._calc_guidance,
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort("planner_diagnostics", DIAGNOSTIC_SIZE, self._calc_diagnostics,
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort("predicted_path", 2 * MAX_PREDICTED, self._calc_predicted,
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(planner.config.replan_period, 0.0, self._replan)
        # Forced too, so tests and tools can replan on demand (CalcForcedUnrestrictedUpdate).
        self.DeclareForcedUnrestrictedUpdateEvent(self._replan)

    @property
    def replan_period(self) -> float:
        return self.planner.config.replan_period

    def plan_state(self, context) -> PlannerState:
        return context.get_abstract_state(self._plan_index).get_value()

    def _replan(self, context, state):
        previous = self.plan_state(context)
        perception = self._perception.Eval(context) if self.planner.needs_perception else None
        start = time.perf_counter()
        result: PlanResult = self.planner.plan(
            context.get_time(), self._state.Eval(context), perception, self._target.Eval(context),
            previous.memory)
        plan_ms = 1e3 * (time.perf_counter() - start)
        replans = previous.replans + 1
        new = PlannerState(frozen(np.array(result.guidance, float)),
                           frozen(diagnostics_vector(result, plan_ms, replans)),
                           frozen(predicted_vector(result)), result.memory, replans)
        state.get_mutable_abstract_state(self._plan_index).set_value(new)
        return EventStatus.Succeeded()

    def _calc_guidance(self, context, output):
        output.SetFromVector(self.plan_state(context).guidance)

    def _calc_diagnostics(self, context, output):
        output.SetFromVector(self.plan_state(context).diagnostics)

    def _calc_predicted(self, context, output):
        output.SetFromVector(self.plan_state(context).predicted)
