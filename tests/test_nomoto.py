"""The Nomoto steering model (vehicle.nomoto) against the paper's Sec 4.2 figures, and its plant."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.config import AuvConfig, NomotoModel
from pgoa_drake.experiments.scenario import parse_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.systems.auv_plant import AuvPlant
from pgoa_drake.vehicle import nomoto

AUV = dc.replace(AuvConfig(), model=NomotoModel())
MODEL = AUV.model


def _full_turn(seconds: float, u: float = 2.0, model: NomotoModel = MODEL):
    """States of a full left turn commanded from straight ahead at speed u, every dt."""
    s, out = np.array([0.0, 0.0, 0.0, u, 0.0, 0.0]), []
    for _ in range(int(round(seconds / AUV.dt))):
        s = nomoto.step(s, 10.0, u, AUV, model)
        out.append(s)
    return np.array(out)


def test_the_rudder_takes_3_5_s_from_0_to_35_deg():
    states = _full_turn(5.0)
    delta = np.degrees(states[:, 5])
    assert delta[int(3.4 / AUV.dt) - 1] < 35.0 - 0.5
    assert delta[int(3.5 / AUV.dt) - 1] == pytest.approx(35.0)


@pytest.mark.parametrize("u", [1.0, 2.0, 3.5])
def test_full_rudder_turns_on_5_lengths_at_any_speed(u):
    states = _full_turn(120.0, u)
    late = states[-300:]
    assert late[:, 4] == pytest.approx(u / AUV.min_turn_radius, rel=1e-3)        # steady r = u / R
    # The circle through the late positions (least squares: x^2 + y^2 = 2 a x + 2 b y + c).
    x, y = late[:, 0], late[:, 1]
    (a, b, c), *_ = np.linalg.lstsq(np.column_stack([2 * x, 2 * y, np.ones_like(x)]), x * x + y * y, rcond=None)
    assert math.sqrt(c + a * a + b * b) == pytest.approx(5.0 * AUV.length, rel=0.01)


def test_deviation_from_the_ideal_arc_at_the_end_of_the_rudder_travel():
    """The paper reports 1-1.5 m; under no T' does this model exceed 0.97 m (the ideal arc's
    own lateral offset at 3.5 s), and at the default T' it is 0.85 +- 0.05 m. A documented
    misfit (NomotoModel's docstring), asserted so that it is seen if the model changes."""
    p = _full_turn(3.5)[-1, :2]
    r = AUV.min_turn_radius
    theta = 2.0 * 3.5 / r
    ideal = np.array([r * math.sin(theta), r * (1.0 - math.cos(theta))])
    assert np.hypot(*(p - ideal)) == pytest.approx(0.85, abs=0.05)
    assert ideal[1] == pytest.approx(0.97, abs=0.01)


def test_rate_answers_as_first_order_with_time_constant_t_over_1_plus_g():
    """A small rate command (rudder unsaturated, not rate limited after its first steps):
    the closed loop is first order with T / (1 + g)."""
    model = dc.replace(MODEL, rudder_rate_deg_s=1000.0)
    k, t = nomoto.gain_and_time_constant(model, AUV, 2.0)
    r_cmd = 0.01
    s, rates = np.array([0.0, 0.0, 0.0, 2.0, 0.0, 0.0]), []
    for _ in range(100):
        s = nomoto.step(s, r_cmd, 2.0, AUV, model)
        rates.append(s[4])
    tau = t / (1.0 + model.rate_gain)
    i = int(round(tau / AUV.dt)) - 1
    assert rates[i] == pytest.approx(r_cmd * (1.0 - math.exp(-1.0)), rel=0.1)
    assert rates[-1] == pytest.approx(r_cmd, rel=1e-3)


def test_plant_through_context_reports_state_and_steering():
    plant = AuvPlant(AUV, initial_state=(1.0, 2.0, 0.0, 2.0))
    ctx = plant.CreateDefaultContext()
    plant.GetInputPort("heading_rate_cmd").FixValue(ctx, [1.0])
    plant.GetInputPort("speed_cmd").FixValue(ctx, [2.0])
    for _ in range(10):
        ctx.SetDiscreteState(plant.EvalUniquePeriodicDiscreteUpdate(ctx))
    expected = _full_turn(1.0)[-1]
    np.testing.assert_allclose(plant.GetOutputPort("state").Eval(ctx), expected[:4] + [1.0, 2.0, 0.0, 0.0])
    np.testing.assert_allclose(plant.GetOutputPort("steering").Eval(ctx), expected[4:])
    assert math.degrees(expected[5]) == pytest.approx(10.0)                       # 1 s of rudder travel


def test_an_episode_on_the_nomoto_plant_logs_its_steering_within_the_rudder_limits():
    text = """
start: {position: [500.0, 500.0], psi_deg: 0.0}
mission:
  - {position: [1500.0, 500.0]}
duration: 60.0
auv: {model: !NomotoModel {}}
obstacles:
  - !PolygonObstacle {vertices: [[700.0, 400.0], [760.0, 400.0], [760.0, 600.0], [700.0, 600.0]]}
"""
    ep = run_episode(parse_scenario(text))
    assert ep.log["steering"].shape[1] == 2
    assert np.abs(np.degrees(ep.log["steering"][:, 1])).max() <= 35.0 + 1e-9
    assert np.abs(np.diff(np.degrees(ep.log["steering"][:, 1]))).max() <= 10.0 * AUV.dt + 1e-9
    assert ep.outcome != "collision"


@pytest.mark.parametrize("name", ["paper_simple_convex", "paper_dense_convex", "paper_vortex"])
def test_the_paper_scenarios_are_reached_on_the_nomoto_plant(name):
    """PGOA plans with arcs and the kinematic bound; the steering lag must not cost it D_s - 1 m."""
    from pgoa_drake.experiments.scenario import load_scenario

    scenario = load_scenario(f"scenarios/{name}.yaml")
    ep = run_episode(dc.replace(scenario, auv=dc.replace(scenario.auv, model=NomotoModel())))
    assert ep.outcome == "reached"
    assert ep.metrics["min_clearance_m"] >= scenario.auv.safety_distance - 1.0
    # No limit cycle in the heading loop: at the kinematic vehicle's gain of 1.0 these
    # episodes swung the command from a hard turn one way to the other 41-93 times.
    assert _hard_reversals(ep.log["t"], ep.log["heading_rate_cmd"][:, 0], 0.04) <= 5


def _hard_reversals(t, rate, level: float, within_s: float = 3.0) -> int:
    """How often the command goes from beyond `level` [rad/s] one way to beyond it the other
    way within `within_s` seconds."""
    hard = np.flatnonzero(np.abs(rate) > level)
    turned = np.sign(rate[hard])
    return int(np.sum((turned[1:] != turned[:-1]) & (np.diff(t[hard]) < within_s)))


# -- the heading loop under the guidance's heading controller --------------------------

@pytest.mark.parametrize("speed", [AUV.cruise_speed, AUV.avoidance_speed])
@pytest.mark.parametrize("step_deg", [10.0, 30.0, 90.0])
def test_the_models_heading_gain_settles_heading_steps_without_overshoot(speed, step_deg):
    from pgoa_drake.vehicle.heading_loop import step_response

    r = step_response(AUV, MODEL.heading_gain, speed, step_deg)
    assert r.overshoot_deg <= 0.1 and r.swing_deg <= 0.1
    assert r.settle_s <= 25.0


def test_the_kinematic_vehicles_gain_limit_cycles_on_the_rudder():
    """The family behind NomotoModel.heading_gain: at the kinematic vehicle's 1.0 the rudder's
    lag keeps the heading swinging (16.8 deg peak to peak at 2 m/s), and it overshoots at
    cruise speed; 0.4 still overshoots by more than 1 deg."""
    from pgoa_drake.vehicle.heading_loop import step_response

    assert step_response(AUV, 1.0, AUV.avoidance_speed, 10.0).swing_deg > 10.0
    assert step_response(AUV, 1.0, AUV.cruise_speed, 30.0).overshoot_deg > 10.0
    assert step_response(AUV, 0.4, AUV.avoidance_speed, 30.0).overshoot_deg > 1.0
