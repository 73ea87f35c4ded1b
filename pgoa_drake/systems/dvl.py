"""DopplerVelocityLog: the velocity over ground a DVL's bottom track gives (beyond the paper)."""

from __future__ import annotations

import math

from pydrake.systems.framework import LeafSystem
from pgoa_drake.systems.lifetime import weak_calc


class DopplerVelocityLog(LeafSystem):
    """Inputs ``state`` (4, the truth) and ``water_velocity`` (2, the water's velocity where
    the AUV is). Output ``ground_velocity`` (2) [m/s]: u (cos psi, sin psi) plus the water's
    velocity, the velocity over ground (exact: the navigation errors are those of
    :class:`~pgoa_drake.systems.navigation.NavigationEstimate`)."""

    def __init__(self):
        super().__init__()
        self._state = self.DeclareVectorInputPort("state", 4)
        self._water = self.DeclareVectorInputPort("water_velocity", 2)
        self.DeclareVectorOutputPort("ground_velocity", 2, weak_calc(self._calc),
                                     prerequisites_of_calc={self._state.ticket(), self._water.ticket()})

    def _calc(self, context, output) -> None:
        _, _, psi, u = self._state.Eval(context)
        wx, wy = self._water.Eval(context)
        output.SetFromVector([u * math.cos(psi) + wx, u * math.sin(psi) + wy])
