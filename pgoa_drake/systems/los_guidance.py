"""LosGuidance: the `guidance` vector to heading-rate and speed commands (Eq 43-46)."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from pgoa_drake.guidance import los as guidance
from pgoa_drake.config import AuvConfig, LosConfig
from pgoa_drake.guidance.vector import GUIDANCE_SIZE


class LosGuidance(LeafSystem):
    """Inputs ``state`` (4), ``guidance`` (8); outputs ``heading_rate_cmd``, ``speed_cmd``."""

    def __init__(self, auv: AuvConfig, los: LosConfig):
        super().__init__()
        self.auv, self.los = auv, los
        self._state = self.DeclareVectorInputPort("state", 4)
        self._guidance = self.DeclareVectorInputPort("guidance", GUIDANCE_SIZE)
        self.DeclareVectorOutputPort(
            "heading_rate_cmd", 1, lambda c, o: o.SetAtIndex(0, guidance.heading_rate_command(
                self._state.Eval(c), self._guidance.Eval(c), self.auv, self.los)),
            prerequisites_of_calc={self._state.ticket(), self._guidance.ticket()})
        # The speed is read off the guidance vector alone: no heading law, no state.
        self.DeclareVectorOutputPort(
            "speed_cmd", 1, lambda c, o: o.SetAtIndex(0, guidance.speed_command(self._guidance.Eval(c), self.auv)),
            prerequisites_of_calc={self._guidance.ticket()})
