"""ForwardLookingSonar: sample-and-hold pings of :func:`pgoa_drake.sensing.sonar.scan_ping`."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.sensing import sonar
from pgoa_drake.config import SonarConfig
from pgoa_drake.world.obstacles import World


class ForwardLookingSonar(LeafSystem):
    """Pings the true `world` every ``config.ping_period`` (Eq 4-6, and the sensor faults),
    with its moving obstacles where they are at the ping.

    Input ``state`` (4). Outputs ``ranges`` (n_beams; 0 = no return, beam 0 leftmost),
    ``ping_state`` (4): the AUV state the held ping was taken from, so downstream geometry
    puts returns where they were measured, and ``sonar_faults``
    (:data:`pgoa_drake.sensing.sonar.FAULT_FIELDS`: the held ping's index, -1 before the first, and
    what the faults did to it). Noise and fault draws for ping k are a pure function of
    (seed, k), so a run is reproducible whatever else the process did.
    """

    def __init__(self, world: World, config: SonarConfig, seed: int = 0):
        super().__init__()
        self.world = world
        self.config = config
        self.offsets = sonar.beam_offsets(config)
        self._noise = sonar.NoiseTable(seed, config.n_beams)
        self._draws = sonar.FaultDraws(seed, config)
        self._state_in = self.DeclareVectorInputPort("state", 4)
        self._ranges_index = self.DeclareDiscreteState(config.n_beams)
        self._pose_index = self.DeclareDiscreteState(4)
        no_ping = np.zeros(len(sonar.FAULT_FIELDS))
        no_ping[0] = -1.0
        self._faults_index = self.DeclareDiscreteState(no_ping)
        self.DeclareStateOutputPort("ranges", self._ranges_index)
        self.DeclareStateOutputPort("ping_state", self._pose_index)
        self.DeclareStateOutputPort("sonar_faults", self._faults_index)
        self.DeclarePeriodicDiscreteUpdateEvent(config.ping_period, 0.0, self._ping)

    def _ping(self, context, discrete_state):
        x = self._state_in.Eval(context)
        t = context.get_time()
        ping = int(round(t / self.config.ping_period))
        ranges, counts = sonar.scan_ping(self.world, x, self.config, self.offsets, self._noise.row(ping),
                                         self._draws.ping(ping), t)
        discrete_state.set_value(self._ranges_index, ranges)
        discrete_state.set_value(self._pose_index, x)
        discrete_state.set_value(self._faults_index, [ping, *counts])
        return EventStatus.Succeeded()
