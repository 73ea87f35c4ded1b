"""AuvPlant: the Eq 3 kinematics as a discrete-time Drake system."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from pgoa_drake.vehicle import kinematics as vehicle
from pgoa_drake.config import AuvConfig

STATE_FIELDS = ("x", "y", "psi", "u")


class AuvPlant(LeafSystem):
    """State [x, y, psi, u], updated every ``config.dt`` by :func:`pgoa_drake.vehicle.kinematics.step`.

    Inputs ``heading_rate_cmd`` (1) [rad/s] and ``speed_cmd`` (1) [m/s], and with
    `in_current` ``water_velocity`` (2) [m/s], the water's velocity where the AUV is; output
    ``state`` (4). Without `in_current` the water is still (the paper).
    """

    def __init__(self, config: AuvConfig, initial_state=(0.0, 0.0, 0.0, 0.0), in_current: bool = False):
        super().__init__()
        self.config = config
        self._heading_rate = self.DeclareVectorInputPort("heading_rate_cmd", 1)
        self._speed = self.DeclareVectorInputPort("speed_cmd", 1)
        self._water = self.DeclareVectorInputPort("water_velocity", 2) if in_current else None
        self._state_index = self.DeclareDiscreteState(BasicVector(np.asarray(initial_state, float)))
        self.DeclareStateOutputPort("state", self._state_index)
        self.DeclarePeriodicDiscreteUpdateEvent(config.dt, 0.0, self._step)

    def _step(self, context, discrete_state):
        x = context.get_discrete_state(self._state_index).get_value()
        r = self._heading_rate.Eval(context)[0]
        u_cmd = self._speed.Eval(context)[0]
        water = (0.0, 0.0) if self._water is None else self._water.Eval(context)
        discrete_state.set_value(self._state_index, vehicle.step(x, r, u_cmd, self.config, water))
        return EventStatus.Succeeded()

    def set_state(self, context, state) -> None:
        """Set [x, y, psi, u] in this system's `context`."""
        context.SetDiscreteState(self._state_index, np.asarray(state, float))
