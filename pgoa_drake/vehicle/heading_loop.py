"""A vehicle model's heading loop under the guidance's proportional heading controller
(:func:`pgoa_drake.guidance.los.heading_rate_command`): the step response that each
model's ``heading_gain`` is chosen by (beyond the paper, whose vehicle turns at its
command at once).

The controller commands r = clip(k (psi_d - psi), +-u / R_turn) (the guidance's HEADING law). On a vehicle whose rate
lags its command (a rate-limited rudder), too high a gain k overshoots and, at the
avoidance speed, limit-cycles.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from pgoa_drake.config import AuvConfig, LosConfig
from pgoa_drake.guidance import los, vector
from pgoa_drake.vehicle import models


@dc.dataclass(frozen=True)
class StepResponse:
    """A heading step's response, from straight ahead at a steady speed."""

    overshoot_deg: float
    """Largest heading past the new heading [deg] (<= 0: none)."""
    settle_s: float
    """Time after which the heading stays within ``band_deg`` of the new heading [s]."""
    swing_deg: float
    """Peak-to-peak heading over the response's second half [deg]: a sustained swing (a
    limit cycle) when it does not die out."""


def step_response(auv: AuvConfig, gain: float, speed: float, step_deg: float, seconds: float = 120.0,
                  band_deg: float = 2.0) -> StepResponse:
    """The heading held at 0 and then commanded to `step_deg` [deg] with `gain` [1/s], at
    `speed` [m/s] (settled first, straight ahead) on `auv`'s model, for `seconds`."""
    model_step = models.stepper(auv)
    step = lambda s, r, u: model_step(s, r, u, (0.0, 0.0))   # noqa: E731 (still water)
    s = np.concatenate([[0.0, 0.0, 0.0, speed], np.zeros(len(models.extra_fields(auv)))])
    for _ in range(int(round(30.0 / auv.dt))):        # settle the speed (and any sway) first
        s = step(s, 0.0, speed)
    s[2] = 0.0
    # The guidance's own law, asked to hold the new heading at this speed.
    command, gains = vector.heading(math.radians(step_deg), speed), LosConfig(heading_gain=gain)
    psi = np.empty(int(round(seconds / auv.dt)))
    for k in range(len(psi)):
        s = step(s, los.heading_rate_command(s[:4], command, auv, gains), speed)
        psi[k] = s[2]
    psi = np.degrees(np.unwrap(psi))
    outside = np.flatnonzero(np.abs(psi - step_deg) > band_deg)
    return StepResponse(overshoot_deg=float(psi.max() - step_deg),
                        settle_s=float((outside[-1] + 1) * auv.dt if len(outside) else 0.0),
                        swing_deg=float(np.ptp(psi[len(psi) // 2:])))
