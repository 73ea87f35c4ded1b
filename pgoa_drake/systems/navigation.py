"""NavigationEstimate: a thin LeafSystem around :mod:`pgoa_drake.sensing.navigation`."""

from __future__ import annotations

from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.sensing import navigation
from pgoa_drake.config import NavigationConfig
from pgoa_drake.sensing.sonar import NoiseTable
from pgoa_drake.systems.lifetime import weak_calc


class NavigationEstimate(LeafSystem):
    """Inputs ``state`` (4, the truth) and ``ping_state`` (4, the true pose the held ping was
    taken from). Outputs ``estimate`` (4): the state as the vehicle believes it, and
    ``ping_estimate`` (4): the ping's pose as believed at the ping, so that the perception
    places the returns where the vehicle thought it was. The error (discrete, [ex, ey,
    dpsi]) is stepped every `dt`; its value at each ping is held every `ping_period`, so the
    ping's estimate changes only with the ping. Heading noise for step k is a pure function
    of (seed, k)."""

    def __init__(self, config: NavigationConfig, dt: float, ping_period: float, seed: int = 0):
        super().__init__()
        self.config, self.dt = config, dt
        self._direction = navigation.drift_direction(seed)
        self._noise = NoiseTable(seed ^ navigation.DRIFT_STREAM, 1)
        self._state = self.DeclareVectorInputPort("state", 4)
        self._ping_state = self.DeclareVectorInputPort("ping_state", 4)
        self._error = self.DeclareDiscreteState(3)
        self._ping_error = self.DeclareDiscreteState(3)
        self.DeclareVectorOutputPort("estimate", 4, weak_calc(self._calc_estimate),
                                     prerequisites_of_calc={self.input_port_ticket(self._state.get_index()),
                                                            self.discrete_state_ticket(self._error)})
        self.DeclareVectorOutputPort("ping_estimate", 4, weak_calc(self._calc_ping_estimate),
                                     prerequisites_of_calc={self.input_port_ticket(self._ping_state.get_index()),
                                                            self.discrete_state_ticket(self._ping_error)})
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._step)
        self.DeclarePeriodicDiscreteUpdateEvent(ping_period, 0.0, self._hold_at_ping)

    def _step(self, context, discrete_state):
        error = context.get_discrete_state(self._error).get_value()
        k = int(round(context.get_time() / self.dt))
        u = float(self._state.Eval(context)[3])
        discrete_state.set_value(self._error, navigation.next_error(
            error, u, self.dt, self.config, self._direction, float(self._noise.row(k)[0])))
        return EventStatus.Succeeded()

    def _hold_at_ping(self, context, discrete_state):
        discrete_state.set_value(self._ping_error, context.get_discrete_state(self._error).get_value())
        return EventStatus.Succeeded()

    def _calc_estimate(self, context, output):
        output.SetFromVector(navigation.estimated(self._state.Eval(context),
                                                  context.get_discrete_state(self._error).get_value()))

    def _calc_ping_estimate(self, context, output):
        output.SetFromVector(navigation.estimated(self._ping_state.Eval(context),
                                                  context.get_discrete_state(self._ping_error).get_value()))
