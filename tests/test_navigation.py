"""The navigation estimate: drift at its rate, heading noise at its spread, the truth judged."""

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.sensing import navigation
from pgoa_drake.config import NavigationConfig
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.systems.navigation import NavigationEstimate


def test_next_error_by_hand():
    # 1 % drift, 2 m/s for 0.1 s along 90 deg: 0.002 m north; 2 deg of heading noise, zeta 0.5: 1 deg.
    cfg = NavigationConfig(drift_fraction=0.01, heading_noise_std_deg=2.0)
    e = navigation.next_error(np.array([1.0, 1.0, 0.3]), 2.0, 0.1, cfg, 0.5 * math.pi, 0.5)
    assert e == pytest.approx([1.0, 1.002, math.radians(1.0)])
    assert navigation.estimated(np.array([10.0, 20.0, math.pi - 0.01, 2.0]), np.array([1.0, -1.0, 0.02])) == \
        pytest.approx([11.0, 19.0, -math.pi + 0.01, 2.0])                       # the heading wraps
    assert navigation.drift_direction(7) == navigation.drift_direction(7) != navigation.drift_direction(8)


def test_system_through_context_steps_the_error_and_holds_it_at_the_ping():
    cfg = NavigationConfig(drift_fraction=0.01)
    system = NavigationEstimate(cfg, 0.1, 0.1, seed=3)
    ctx = system.CreateDefaultContext()
    system.GetInputPort("state").FixValue(ctx, [0.0, 0.0, 0.0, 2.0])
    system.GetInputPort("ping_state").FixValue(ctx, [5.0, 5.0, 0.0, 2.0])
    assert system.GetOutputPort("estimate").Eval(ctx) == pytest.approx([0.0, 0.0, 0.0, 2.0])
    from pydrake.systems.analysis import Simulator

    sim = Simulator(system, ctx)
    sim.AdvanceTo(0.05)                              # the updates at t = 0: one step, one ping
    ctx = sim.get_context()
    d = navigation.drift_direction(3)
    expected = 0.01 * 2.0 * 0.1 * np.array([math.cos(d), math.sin(d)])
    assert system.GetOutputPort("estimate").Eval(ctx)[:2] == pytest.approx(expected)
    assert system.GetOutputPort("ping_estimate").Eval(ctx)[:2] == pytest.approx([5.0, 5.0])  # held at the ping before


def test_drift_and_heading_noise_at_their_rates_end_to_end():
    """The paper's simple scenario with 0.5 % drift and 1 deg heading noise: the estimate's
    position error is 0.5 % of the distance covered, the heading error's spread is 1 deg,
    and clearance and collisions are judged on the true track."""
    sc = load_scenario("scenarios/paper_simple_convex.yaml")
    nav = NavigationConfig(drift_fraction=0.005, heading_noise_std_deg=1.0)
    ep = run_episode(dc.replace(sc, navigation=nav), duration=300.0)
    truth, est = ep.log["state"], ep.log["navigation_estimate"]
    covered = np.concatenate([[0.0], np.cumsum(truth[1:, 3] * np.diff(ep.log["t"]))])  # through the water
    error = np.hypot(*(est[:, :2] - truth[:, :2]).T)
    assert error[-1] == pytest.approx(0.005 * covered[-1], rel=0.01)
    dpsi = np.degrees((est[1:, 2] - truth[1:, 2] + np.pi) % (2 * np.pi) - np.pi)
    n = len(dpsi)                                # the sample std of n normal draws: within 5 sigma
    assert abs(dpsi.std() - 1.0) < 5.0 / math.sqrt(2 * n)
    assert ep.metrics["min_clearance_m"] == pytest.approx(ep.world.clearance(truth[:, :2]).min())


def test_no_navigation_error_adds_no_system():
    ep = run_episode(load_scenario("scenarios/paper_simple_convex.yaml"), duration=5.0)
    assert "navigation_estimate" not in ep.log
