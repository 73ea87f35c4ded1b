"""AuvPlant: the vehicle model (Eq 3 kinematics, Nomoto steering or the REMUS-class 3-DOF model) as a
discrete-time Drake system."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from pgoa_drake.config import AuvConfig
from pgoa_drake.vehicle import models
from pgoa_drake.vehicle.models import STEERING_FIELDS, extra_fields  # noqa: F401 (the plant's layout)
from pgoa_drake.systems.lifetime import weak_calc

STATE_FIELDS = ("x", "y", "psi", "u")


class AuvPlant(LeafSystem):
    """State [x, y, psi, u] and the model's extra state (:func:`extra_fields`: [r, delta] for a
    :class:`~pgoa_drake.config.NomotoModel`, [v, r, delta, rate_integral] for a
    :class:`~pgoa_drake.config.RemusModel`), updated every ``config.dt`` by
    :func:`pgoa_drake.vehicle.kinematics.step`, :func:`pgoa_drake.vehicle.nomoto.step` or
    :func:`pgoa_drake.vehicle.remus.step`.

    Inputs ``heading_rate_cmd`` (1) [rad/s] and ``speed_cmd`` (1) [m/s], and with
    `in_current` ``water_velocity`` (2) [m/s], the water's velocity where the AUV is; output
    ``state`` (4; u is the surge speed through the water), and for a dynamic model
    ``steering`` (its extra state). Without `in_current` the water is still (the paper).
    """

    def __init__(self, config: AuvConfig, initial_state=(0.0, 0.0, 0.0, 0.0), in_current: bool = False):
        super().__init__()
        self.config = config
        self.extra = extra_fields(config)
        self.steered = bool(self.extra)
        self._model_step = models.stepper(config)
        self._heading_rate = self.DeclareVectorInputPort("heading_rate_cmd", 1)
        self._speed = self.DeclareVectorInputPort("speed_cmd", 1)
        self._water = self.DeclareVectorInputPort("water_velocity", 2) if in_current else None
        x0 = np.concatenate([np.asarray(initial_state, float), np.zeros(len(self.extra))])
        self._state_index = self.DeclareDiscreteState(BasicVector(x0))
        if self.steered:
            ticket = {self.discrete_state_ticket(self._state_index)}
            self.DeclareVectorOutputPort("state", 4, weak_calc(self._calc_state),
                                         prerequisites_of_calc=ticket)
            self.DeclareVectorOutputPort("steering", len(self.extra), weak_calc(self._calc_steering),
                                         prerequisites_of_calc=ticket)
        else:
            self.DeclareStateOutputPort("state", self._state_index)
        self.DeclarePeriodicDiscreteUpdateEvent(config.dt, 0.0, self._step)

    def _full(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).get_value()

    def _calc_state(self, context, output) -> None:
        output.SetFromVector(self._full(context)[:4])

    def _calc_steering(self, context, output) -> None:
        output.SetFromVector(self._full(context)[4:])

    def _step(self, context, discrete_state):
        x = self._full(context)
        r = self._heading_rate.Eval(context)[0]
        u_cmd = self._speed.Eval(context)[0]
        water = (0.0, 0.0) if self._water is None else self._water.Eval(context)
        discrete_state.set_value(self._state_index, self._model_step(x, r, u_cmd, water))
        return EventStatus.Succeeded()

    def set_state(self, context, state) -> None:
        """Set [x, y, psi, u] in this system's `context` (a dynamic model's extra state to 0)."""
        x = np.asarray(state, float)
        context.SetDiscreteState(self._state_index, np.concatenate([x, np.zeros(len(self.extra))]))
