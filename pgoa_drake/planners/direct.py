"""The direct planner: steer straight at the current target, ignoring the sonar.

It proves the planner port contract and is the "no avoidance" reference.
"""


import dataclasses as dc
from typing import ClassVar

import numpy as np

from pgoa_drake.guidance import vector as guidance_vector
from pgoa_drake import limits as lim
from pgoa_drake.planners.base import PlanResult


@dc.dataclass
class DirectPlannerConfig:
    replan_period: float = 1.0
    """Seconds between replans."""
    speed: float = 3.5
    """Commanded speed [m/s] (the paper's cruise speed); at most auv.max_speed."""

    BOUNDS: ClassVar[dict] = {"replan_period": lim.PERIOD, "speed": lim.SPEED}

    def validate(self, scenario) -> None:
        """FieldError unless the speed is within the vehicle's."""
        if self.speed > scenario.auv.max_speed:
            raise lim.FieldError("speed", f"exceeds auv.max_speed ({scenario.auv.max_speed:g} m/s), got {self.speed:g}")


class DirectPlanner:
    """LOS along the line from the current position to the target; no sonar, no memory."""

    needs_perception = False

    def __init__(self, config: DirectPlannerConfig, scenario=None):
        self.config = config

    def initial_memory(self):
        return None

    def plan(self, t: float, state: np.ndarray, perception, target: np.ndarray,
             memory) -> PlanResult:
        return PlanResult(guidance_vector.point(target, state[:2], self.config.speed))
