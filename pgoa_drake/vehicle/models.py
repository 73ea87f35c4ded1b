"""One step of whichever vehicle model an ``AuvConfig`` names: the Eq 1-3 kinematics,
Nomoto steering or the REMUS-class model (for the plant and for the heading loop's
step responses alike)."""

from __future__ import annotations

from typing import Callable

import numpy as np

from pgoa_drake.config import AuvConfig, NomotoModel, RemusModel
from pgoa_drake.vehicle import kinematics, nomoto, remus

STEERING_FIELDS = ("r", "delta")
"""The extra state of the Nomoto model: heading rate [rad/s], rudder angle [rad]."""


def extra_fields(auv: AuvConfig) -> tuple[str, ...]:
    """The state `auv.model` has beyond [x, y, psi, u] (the plant's ``steering`` output)."""
    if isinstance(auv.model, NomotoModel):
        return STEERING_FIELDS
    if isinstance(auv.model, RemusModel):
        return remus.EXTRA_FIELDS
    return ()


Step = Callable[[np.ndarray, float, float, object], np.ndarray]
"""step(state, heading_rate_cmd, speed_cmd, water) -> the state one dt later."""


def stepper(auv: AuvConfig) -> Step:
    """`auv.model`'s step over ``auv.dt`` (a REMUS model's scaled dynamics built once)."""
    model = auv.model
    if isinstance(model, RemusModel):
        dyn = remus.RemusDynamics.of(auv, model)
        return lambda s, r, u, water: remus.step(s, r, u, dyn, water)
    if isinstance(model, NomotoModel):
        return lambda s, r, u, water: nomoto.step(s, r, u, auv, model, water)
    return lambda s, r, u, water: kinematics.step(s, r, u, auv, water)
