"""ReturnConfirmation: a thin LeafSystem around :mod:`pgoa_drake.perception.confirmation`."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.config import PerceptionConfig, SonarConfig
from pgoa_drake.perception import confirmation
from pgoa_drake.perception.segmentation import grouping_distance
from pgoa_drake.sensing.sonar import beam_offsets, beam_points


class ReturnConfirmation(LeafSystem):
    """Keeps only the returns seen in ``confirm_pings`` consecutive pings.

    Inputs ``ranges`` (n_beams) and ``ping_state`` (4, the pose the ping was taken from, as
    the navigation believes it). Outputs ``ranges`` (the confirmed returns, 0 elsewhere),
    ``ping_state`` (the same ping's pose, held with them) and ``returns_rejected`` (1: the
    held ping's returns that were not confirmed). It updates half a ping period after each
    ping, so it reads the ping just taken: a reader updating with the sonar (the planner)
    sees a confirmed ping exactly as old as it saw the raw one.
    """

    def __init__(self, sonar_config: SonarConfig, config: PerceptionConfig):
        super().__init__()
        n = sonar_config.n_beams
        self._offsets = beam_offsets(sonar_config)
        self._d_b = grouping_distance(sonar_config.range, sonar_config.fov, n, config.lambda_t)
        self.config = config
        self._shape = (config.confirm_pings - 1, n, 2)
        self._ranges_in = self.DeclareVectorInputPort("ranges", n)
        self._pose_in = self.DeclareVectorInputPort("ping_state", 4)
        self._ranges = self.DeclareDiscreteState(n)
        self._pose = self.DeclareDiscreteState(4)
        self._rejected = self.DeclareDiscreteState(1)
        self._history = self.DeclareDiscreteState(np.full(int(np.prod(self._shape)), np.nan))
        self.DeclareStateOutputPort("ranges", self._ranges)
        self.DeclareStateOutputPort("ping_state", self._pose)
        self.DeclareStateOutputPort("returns_rejected", self._rejected)
        period = sonar_config.ping_period
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.5 * period, self._confirm)

    def _confirm(self, context, discrete_state):
        ranges = self._ranges_in.Eval(context)
        pose = self._pose_in.Eval(context)
        history = context.get_discrete_state(self._history).get_value().reshape(self._shape)
        points = beam_points(ranges, pose[:3], self._offsets)
        keep = confirmation.confirmed(points, ranges, history, self._d_b, self.config.confirm_distance,
                                      self.config.confirm_range_fraction,
                                      self.config.confirm_beams)
        discrete_state.set_value(self._ranges, np.where(keep, ranges, 0.0))
        discrete_state.set_value(self._pose, pose)
        discrete_state.set_value(self._rejected, [float(np.count_nonzero(ranges > 0.0) - keep.sum())])
        discrete_state.set_value(self._history, confirmation.pushed(history, points).ravel())
        return EventStatus.Succeeded()
