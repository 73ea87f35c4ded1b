"""OceanCurrent: a thin LeafSystem around :func:`pgoa_drake.world.currents.water_velocity`."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from pgoa_drake.world import currents
from pgoa_drake.systems.lifetime import weak_calc


class OceanCurrent(LeafSystem):
    """The water's velocity where the AUV is, now.

    Input ``state`` (4: x, y, psi, u; the true state). Output ``water_velocity`` (2) [m/s]:
    the sum of `fields` (:data:`pgoa_drake.world.currents.CurrentField`) at (x, y) and the
    context's time.
    """

    def __init__(self, fields):
        super().__init__()
        self.fields = tuple(fields)
        self._state = self.DeclareVectorInputPort("state", 4)
        self.DeclareVectorOutputPort("water_velocity", 2, weak_calc(self._calc),
                                     prerequisites_of_calc={self.time_ticket(),
                                                            self.input_port_ticket(self._state.get_index())})

    def _calc(self, context, output) -> None:
        xy = np.asarray(self._state.Eval(context)[:2], float)
        output.SetFromVector(currents.water_velocity(self.fields, xy, context.get_time()))
