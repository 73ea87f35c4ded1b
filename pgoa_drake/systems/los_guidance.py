"""LosGuidance: the `guidance` vector to heading-rate and speed commands (Eq 43-46)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.guidance import los as guidance
from pgoa_drake.config import AuvConfig, LosConfig
from pgoa_drake.guidance.vector import GUIDANCE_SIZE, GuidanceMode
from pgoa_drake.systems.lifetime import weak_calc


class LosGuidance(LeafSystem):
    """Inputs ``state`` (4), ``guidance`` (8); outputs ``heading_rate_cmd``, ``speed_cmd``.

    With ``los.law`` 'ilos' the system carries the cross-track integral of integral LOS as
    discrete state [y_int, start x, start y, goal x, goal y], stepped every ``auv.dt`` and
    reset to 0 whenever the guidance leaves POINT or changes its segment: the integral
    belongs to one path.
    """

    def __init__(self, auv: AuvConfig, los: LosConfig):
        super().__init__()
        self.auv, self.los = auv, los
        self._state = self.DeclareVectorInputPort("state", 4)
        self._guidance = self.DeclareVectorInputPort("guidance", GUIDANCE_SIZE)
        self._integral = None
        inputs = {self._state.ticket(), self._guidance.ticket()}
        if los.law == "ilos":
            self._integral = self.DeclareDiscreteState(np.zeros(5))
            inputs.add(self.discrete_state_ticket(self._integral))
            self.DeclarePeriodicDiscreteUpdateEvent(auv.dt, 0.0, self._step_integral)
        self.DeclareVectorOutputPort("heading_rate_cmd", 1, weak_calc(self._calc_heading_rate),
                                     prerequisites_of_calc=inputs)
        # The speed is read off the guidance vector alone: no heading law, no state.
        self.DeclareVectorOutputPort(
            "speed_cmd", 1, weak_calc(self._calc_speed),
            prerequisites_of_calc={self._guidance.ticket()})

    def integral(self, context) -> float:
        """The cross-track integral y_int [m] (0 without integral LOS)."""
        return 0.0 if self._integral is None else float(context.get_discrete_state(self._integral).get_value()[0])

    def _calc_heading_rate(self, context, output) -> None:
        output.SetAtIndex(0, guidance.heading_rate_command(self._state.Eval(context), self._guidance.Eval(context),
                                                           self.auv, self.los, self.integral(context)))

    def _calc_speed(self, context, output) -> None:
        output.SetAtIndex(0, guidance.speed_command(self._guidance.Eval(context), self.auv))

    def _step_integral(self, context, discrete_state):
        g = self._guidance.Eval(context)
        held = context.get_discrete_state(self._integral).get_value()
        segment = np.concatenate([g[3:5], g[1:3]])
        track = (guidance.cross_track(self._state.Eval(context)[:2], g[3:5], g[1:3])
                 if np.all(np.isfinite(g)) and int(g[0]) == GuidanceMode.POINT else None)
        if track is None:
            discrete_state.set_value(self._integral, np.zeros(5))
            return EventStatus.Succeeded()
        y_int = held[0] if np.array_equal(held[1:], segment) else 0.0
        y_int += self.auv.dt * guidance.ilos_integral_rate(track[1], y_int, self.los.lookahead, self.los.integral_gain)
        discrete_state.set_value(self._integral, np.concatenate([[y_int], segment]))
        return EventStatus.Succeeded()
