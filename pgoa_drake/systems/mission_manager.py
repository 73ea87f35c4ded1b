"""MissionManager: tracks the current waypoint and outputs it as the target."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.guidance import mission

from pgoa_drake.sensing import sonar
from pgoa_drake.config import SonarConfig
from pgoa_drake.systems.lifetime import weak_calc


class MissionManager(LeafSystem):
    """Inputs ``state`` (4), ``ranges`` (n_beams); outputs ``target`` (2) and
    ``mission_status`` = [current waypoint index, all done (0/1)].

    Updated every `period` (the plant's dt) by :func:`pgoa_drake.guidance.mission.advance`. After the
    last waypoint the target stays on it.
    """

    def __init__(self, waypoints, sonar_config: SonarConfig, period: float):
        super().__init__()
        self.waypoints = list(waypoints)
        self.sonar_config = sonar_config
        self._offsets = sonar.beam_offsets(sonar_config)
        self._positions = np.array([w.position for w in self.waypoints], float)
        self._state = self.DeclareVectorInputPort("state", 4)
        self._ranges = self.DeclareVectorInputPort("ranges", sonar_config.n_beams)
        self._index = self.DeclareDiscreteState(1)
        self.DeclareVectorOutputPort("target", 2, weak_calc(self._calc_target),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("mission_status", 2, weak_calc(self._calc_status),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def current_index(self, context) -> int:
        return int(context.get_discrete_state(self._index).GetAtIndex(0))

    def _update(self, context, discrete_state):
        index = self.current_index(context)
        new = mission.advance(index, self._state.Eval(context), self._ranges.Eval(context),
                              self.waypoints, self.sonar_config, self._offsets)
        discrete_state.get_mutable_vector(self._index).SetAtIndex(0, float(new))
        return EventStatus.Succeeded()

    def _calc_target(self, context, output):
        index = min(self.current_index(context), len(self.waypoints) - 1)
        output.SetFromVector(self._positions[index])

    def _calc_status(self, context, output):
        index = self.current_index(context)
        output.SetFromVector([float(index), float(index >= len(self.waypoints))])
