"""AuvPlant and the Eq 3 step, checked by hand."""

import math

import numpy as np
import pytest

from pgoa_drake.vehicle import kinematics as vehicle
from pgoa_drake.config import AuvConfig
from pgoa_drake.systems.auv_plant import AuvPlant


def test_step_matches_eq3_by_hand():
    cfg = AuvConfig(dt=0.1)
    # psi = 30 deg, u = 2, r = 0.05 rad/s (below u / R = 0.08), speed command 2.
    x = vehicle.step(np.array([10.0, 20.0, math.radians(30), 2.0]), 0.05, 2.0, cfg)
    assert x[0] == pytest.approx(10.0 + 2.0 * math.cos(math.radians(30)) * 0.1)  # 10.173205
    assert x[1] == pytest.approx(20.0 + 2.0 * 0.5 * 0.1)                         # 20.1
    assert x[2] == pytest.approx(math.radians(30) + 0.005)
    assert x[3] == 2.0


def test_heading_rate_is_clamped_to_u_over_r_turn():
    cfg = AuvConfig(min_turn_radius=25.0)
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 3.5]), 1.0, 3.5, cfg)
    assert x[2] == pytest.approx(3.5 / 25.0 * 0.1)   # 0.014 rad, not 0.1
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 3.5]), -1.0, 3.5, cfg)
    assert x[2] == pytest.approx(-0.014)


def test_absolute_turn_rate_limit_applies_when_tighter():
    cfg = AuvConfig(min_turn_radius=1.0, max_turn_rate_deg=35.0)
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 5.0]), 10.0, 5.0, cfg)
    assert x[2] == pytest.approx(math.radians(35.0) * cfg.dt)


def test_speed_follows_command_at_bounded_acceleration():
    cfg = AuvConfig(max_acceleration=0.5, dt=0.1)
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 3.5]), 0.0, 2.0, cfg)
    assert x[3] == pytest.approx(3.45)
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 2.0]), 0.0, 2.02, cfg)
    assert x[3] == pytest.approx(2.02)


def test_current_is_added_to_ground_velocity():
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 1.0]), 0.0, 1.0, AuvConfig(), water=(0.5, -0.2))
    assert x[:2] == pytest.approx([0.15, -0.02])


@pytest.mark.parametrize("rate,speed", [(math.nan, 3.0), (math.inf, 3.0), (0.0, math.nan), (0.0, -4.0)])
def test_non_finite_or_negative_commands_never_reach_the_state(rate, speed):
    cfg = AuvConfig()
    x = vehicle.step(np.array([0.0, 0.0, 0.0, 0.04]), rate, speed, cfg)
    assert np.all(np.isfinite(x))
    assert x[3] >= 0.0
    assert abs(x[2]) <= cfg.max_heading_rate(0.04) * cfg.dt + 1e-15


def test_heading_is_wrapped():
    cfg = AuvConfig()
    x = vehicle.step(np.array([0.0, 0.0, math.pi - 1e-4, 3.5]), 0.14, 3.5, cfg)
    assert -math.pi <= x[2] < math.pi


def test_plant_system_through_context():
    cfg = AuvConfig()
    plant = AuvPlant(cfg, initial_state=(1.0, 2.0, 0.0, 3.0))
    ctx = plant.CreateDefaultContext()
    plant.GetInputPort("heading_rate_cmd").FixValue(ctx, [0.05])
    plant.GetInputPort("speed_cmd").FixValue(ctx, [3.0])
    assert plant.GetOutputPort("state").Eval(ctx) == pytest.approx([1.0, 2.0, 0.0, 3.0])
    update = plant.EvalUniquePeriodicDiscreteUpdate(ctx)
    assert update.get_vector(0).CopyToVector() == pytest.approx([1.3, 2.0, 0.005, 3.0])
