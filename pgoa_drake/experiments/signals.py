"""The layouts of the vectors the diagram logs, as pydrake ``namedview`` classes.

Wrap one sample (a vector) or a whole log (transposed: one row per field) and read it by
name: ``AuvState(log["state"].T).psi``, ``MissionStatus(v).done``. The field tuples are
the ports' own (:data:`pgoa_drake.guidance.vector.GUIDANCE_FIELDS`,
:data:`pgoa_drake.planners.base.DIAGNOSTIC_FIELDS`, :data:`pgoa_drake.sensing.sonar.FAULT_FIELDS`),
so a view cannot drift from its port.
"""

from __future__ import annotations

from pydrake.common.containers import namedview

from pgoa_drake.guidance.vector import GUIDANCE_FIELDS
from pgoa_drake.planners.base import DIAGNOSTIC_FIELDS
from pgoa_drake.sensing.sonar import FAULT_FIELDS

AuvState = namedview("AuvState", ["x", "y", "psi", "u"])
"""``state`` of :class:`~pgoa_drake.systems.auv_plant.AuvPlant`: position [m], heading
(counter-clockwise from +x) [rad], speed [m/s]."""
Guidance = namedview("Guidance", list(GUIDANCE_FIELDS))
"""``guidance`` of every planner (:mod:`pgoa_drake.guidance.vector`)."""
PlannerDiagnostics = namedview("PlannerDiagnostics", list(DIAGNOSTIC_FIELDS))
"""``planner_diagnostics`` (:data:`pgoa_drake.planners.base.DIAGNOSTIC_FIELDS`)."""
MissionStatus = namedview("MissionStatus", ["index", "done"])
"""``mission_status`` of :class:`~pgoa_drake.systems.mission_manager.MissionManager`: the
current waypoint's index and 1 once every waypoint is done."""
SonarFaults = namedview("SonarFaults", list(FAULT_FIELDS))
"""``sonar_faults`` of :class:`~pgoa_drake.systems.forward_looking_sonar.ForwardLookingSonar`:
the held ping's index (-1 before the first ping), 1 if it was lost, and its beams dropped,
cluttered and pushed out of range by the bias (:class:`pgoa_drake.sensing.sonar.FaultCounts`)."""


def log_view(view, log, name: str):
    """The view of a whole logged signal (N, k), each field an (N,) array."""
    return view(log[name].T)
