"""ObstacleClassifier: a thin LeafSystem around :func:`pgoa_drake.perception.perceive`."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from pgoa_drake.config import SonarConfig
from pgoa_drake.perception import SUMMARY_FIELDS, PerceptionConfig, perceive
from pgoa_drake.systems.lifetime import weak_calc


class ObstacleClassifier(LeafSystem):
    """Sec 3.3-3.4, Eq 7-19, 27-36 on each scan.

    Inputs ``state`` (4: x, y, psi, u; connect the pose the scan was taken from) and
    ``ranges`` (n_beams). Outputs ``perception`` (abstract ``Perception``, immutable, so
    sharing one object between readers is safe) and ``perception_summary``
    (``Perception.summary_vector()``, fields ``SUMMARY_FIELDS``). Both are cached by
    Drake and recomputed only when an input changes. Output ``nearest_return`` (1) is the
    nearest return's range [m] (inf with none), from the ranges alone, so a reader that
    looks at every ping (PGOA's emergency reaction) does not make it perceive every ping.
    """

    def __init__(self, sonar_config: SonarConfig, perception_config: PerceptionConfig):
        super().__init__()
        self.sonar_config = sonar_config
        self.perception_config = perception_config
        self._state = self.DeclareVectorInputPort("state", 4)
        self._ranges = self.DeclareVectorInputPort("ranges", sonar_config.n_beams)
        inputs = {self.input_port_ticket(self._state.get_index()),
                  self.input_port_ticket(self._ranges.get_index())}
        empty = perceive(np.zeros(sonar_config.n_beams), np.zeros(3), sonar_config,
                         perception_config)
        self._perception = self.DeclareAbstractOutputPort(
            "perception", alloc=lambda: AbstractValue.Make(empty),
            calc=weak_calc(self._calc_perception), prerequisites_of_calc=inputs)
        self.DeclareVectorOutputPort("nearest_return", 1, weak_calc(self._calc_nearest),
                                     prerequisites_of_calc={self.input_port_ticket(self._ranges.get_index())})
        self.DeclareVectorOutputPort(
            "perception_summary", len(SUMMARY_FIELDS), weak_calc(self._calc_summary),
            prerequisites_of_calc={self._perception.cache_entry().ticket()})

    def _calc_perception(self, context, output) -> None:
        pose = self._state.Eval(context)[:3]
        output.set_value(perceive(self._ranges.Eval(context), pose, self.sonar_config,
                                  self.perception_config))

    def _calc_summary(self, context, output) -> None:
        output.SetFromVector(self._perception.Eval(context).summary_vector())

    def _calc_nearest(self, context, output) -> None:
        ranges = self._ranges.Eval(context)
        hits = ranges[ranges > 0.0]
        output.SetAtIndex(0, float(hits.min()) if len(hits) else np.inf)
