"""ObstacleTracker: a thin LeafSystem around :func:`pgoa_drake.tracking.tracker.step`."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from pgoa_drake.config import PerceptionConfig, SonarConfig
from pgoa_drake.perception.segmentation import grouping_distance
from pgoa_drake.sensing.sonar import FAULT_FIELDS, beam_offsets
from pgoa_drake.tracking import tracker
from pgoa_drake.systems.lifetime import weak_calc


class ObstacleTracker(LeafSystem):
    """Tracks the obstacles of every ping (issue 14; beyond the paper).

    Inputs ``ranges`` (n_beams), ``ping_state`` (4: the pose the ping was taken from) and
    ``sonar_faults`` (its first entry the held ping's index, -1 before the first), as the
    sonar outputs them. Every ``ping_period`` the held ping, if it is new, steps the tracker
    (time-stamped with its own ping time: an event at the ping's time sees the ping before,
    since unrestricted updates run before discrete ones). Outputs ``tracks`` (abstract
    :class:`~pgoa_drake.tracking.tracker.TrackerState`) and ``tracks_vector``
    (:func:`~pgoa_drake.tracking.tracker.tracks_vector`, ``max_tracks`` rows of TRACK_FIELDS).
    """

    def __init__(self, sonar_config: SonarConfig, perception_config: PerceptionConfig,
                 config: tracker.TrackerConfig, max_tracks: int = 10):
        super().__init__()
        self.config, self.sonar_config, self.max_tracks = config, sonar_config, max_tracks
        self._offsets = beam_offsets(sonar_config)
        self._d_b = grouping_distance(sonar_config.range, sonar_config.fov, sonar_config.n_beams,
                                      perception_config.lambda_t)
        self._ranges = self.DeclareVectorInputPort("ranges", sonar_config.n_beams)
        self._pose = self.DeclareVectorInputPort("ping_state", 4)
        self._faults = self.DeclareVectorInputPort("sonar_faults", len(FAULT_FIELDS))
        self._index = self.DeclareAbstractState(AbstractValue.Make((tracker.TrackerState(), -1)))
        self.DeclareAbstractOutputPort("tracks", alloc=lambda: AbstractValue.Make(tracker.TrackerState()),
                                       calc=weak_calc(self._calc_tracks),
                                       prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort("tracks_vector", max_tracks * len(tracker.TRACK_FIELDS),
                                     weak_calc(self._calc_tracks_vector),
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(sonar_config.ping_period, 0.0, self._step)
        self.DeclareForcedUnrestrictedUpdateEvent(self._step)

    def tracker_state(self, context) -> tracker.TrackerState:
        return context.get_abstract_state(self._index).get_value()[0]

    def _calc_tracks(self, context, output):
        output.set_value(self.tracker_state(context))

    def _calc_tracks_vector(self, context, output):
        output.SetFromVector(tracker.tracks_vector(self.tracker_state(context), self.max_tracks))

    def _step(self, context, state):
        previous, last_ping = context.get_abstract_state(self._index).get_value()
        ping = int(self._faults.Eval(context)[0])
        if ping < 0 or ping == last_ping:
            return EventStatus.DidNothing()
        t = ping * self.sonar_config.ping_period
        ranges, pose = self._ranges.Eval(context), self._pose.Eval(context)
        found = tracker.detections_from_ranges(ranges, pose, self._offsets, self._d_b, self.sonar_config.range,
                                               self.config)
        new = tracker.step(previous, found, t, self.config, tracker.ping_of(t, pose, ranges, self.sonar_config.range),
                           self._offsets, self.sonar_config.range)
        state.get_mutable_abstract_state(self._index).set_value((new, ping))
        return EventStatus.Succeeded()
