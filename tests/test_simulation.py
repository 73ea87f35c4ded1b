"""End to end: diagrams built from scenarios, simulated to an outcome."""

import dataclasses as dc
import math

import numpy as np
import pytest

from pgoa_drake.planners.direct import DirectPlannerConfig
from pgoa_drake.experiments.scenario import (PolygonObstacle, Scenario, StartConfig, Waypoint, load_scenario,
                                 resolve_scenario)
from pgoa_drake.experiments.simulation import build_diagram, run_episode

PAPER = ["paper_simple_convex", "paper_vortex", "paper_dense_convex"]


def empty_world_scenario(target=(1800.0, 1800.0), **kw) -> Scenario:
    """A scenario for the direct (no-avoidance) planner."""
    return Scenario(name="empty", start=StartConfig(position=[180.0, 180.0], psi_deg=90.0),
                    mission=[Waypoint(position=list(target), radius=10.0)],
                    planner=DirectPlannerConfig(), **kw)


def test_direct_planner_reaches_the_target_in_an_empty_world():
    ep = run_episode(empty_world_scenario())
    m = ep.metrics
    assert ep.outcome == "reached"
    final = ep.log["state"][-1]
    assert math.hypot(final[0] - 1800.0, final[1] - 1800.0) <= 10.0
    straight = math.hypot(1620.0, 1620.0)                       # 2291 m
    assert straight - 10.0 <= m["path_length_m"] <= straight + 15.0   # plus the initial 45 deg turn
    assert m["time_s"] == pytest.approx(m["path_length_m"] / 3.5, rel=0.01)
    assert m["min_clearance_m"] == math.inf and m["time_in_danger_frac"] == 0.0


@pytest.mark.parametrize("name", PAPER)
def test_direct_planner_collides_in_each_paper_scenario(name):
    ep = run_episode(load_scenario(f"scenarios/{name}.yaml", planner="direct"))
    assert ep.outcome == "collision"
    # The monitor stops at first contact: the disc of radius l_o / 2 touches, no deeper.
    assert 2.5 - 0.4 <= ep.metrics["min_clearance_m"] <= 2.5


def test_collision_is_detected_at_first_contact():
    s = empty_world_scenario(target=(180.0, 1800.0), obstacles=[PolygonObstacle(vertices=[[170, 300], [190, 300], [190, 320], [170, 320]])],
                             sonar=dc.replace(Scenario().sonar, noise_std_per_m=0.0))
    ep = run_episode(s)
    assert ep.outcome == "collision"
    y = ep.log["state"][-1, 1]
    assert 300 - 2.5 <= y <= 300 - 2.5 + 0.35                        # the first step that touches
    assert ep.metrics["time_s"] == pytest.approx((y - 180.0) / 3.5, abs=0.11)


def test_timeout_and_duration_override():
    ep = run_episode(empty_world_scenario(), duration=30.0)
    assert ep.outcome == "timeout" and ep.metrics["time_s"] == pytest.approx(30.0)


def test_leaving_the_world_ends_the_episode():
    # 20 m below the northern edge, heading north, target to the east: the 25 m turn
    # radius carries the AUV across the edge before it points east.
    s = Scenario(name="edge", world=dc.replace(Scenario().world, bounds=[0.0, 0.0, 2000.0, 400.0]),
                 start=StartConfig(position=[180.0, 380.0], psi_deg=90.0),
                 mission=[Waypoint(position=[1900.0, 390.0])], planner=DirectPlannerConfig())
    ep = run_episode(s)
    assert ep.outcome == "out_of_bounds"
    assert ep.log["state"][-1, 1] > 400.0


def test_same_seed_same_trajectory_bit_for_bit():
    s = load_scenario("scenarios/paper_dense_convex.yaml", seed=4)
    a, b = run_episode(s, duration=60.0), run_episode(s, duration=60.0)
    assert np.array_equal(a.log["state"], b.log["state"])
    assert np.array_equal(a.log["ranges"], b.log["ranges"])


def test_logs_cover_every_port_at_dt():
    ep = run_episode(empty_world_scenario(), duration=5.0)
    n = len(ep.log["t"])
    assert np.allclose(np.diff(ep.log["t"]), 0.1)
    for name, width in [("state", 4), ("heading_rate_cmd", 1), ("speed_cmd", 1), ("guidance", 8),
                        ("ranges", 80), ("ping_state", 4), ("mission_status", 2)]:
        assert ep.log[name].shape == (n, width)


def test_diagram_has_named_systems():
    built = build_diagram(resolve_scenario(load_scenario("scenarios/paper_vortex.yaml")))
    names = {built.diagram.GetSubsystemByName(n).get_name() for n in built.systems}
    assert names == {"auv", "sonar", "confirmation", "mission", "classifier", "planner", "los_guidance"}


def test_confirmation_off_leaves_the_sonar_wired_to_the_classifier():
    scenario = resolve_scenario(load_scenario("scenarios/paper_vortex.yaml"))
    scenario = dc.replace(scenario, perception=dc.replace(scenario.perception, confirm_pings=1))
    built = build_diagram(scenario)
    assert "confirmation" not in built.systems and "returns_rejected" not in built.logged


def test_clutter_is_confirmed_away_and_counted(tmp_path):
    """Open water with 1 % clutter for 60 s: about 0.8 spurious returns a ping reach the
    confirmation, it rejects them (logged), and the classifier never sees an obstacle."""
    scenario = resolve_scenario(load_scenario("scenarios/paper_simple_convex.yaml"))
    scenario = dc.replace(scenario, obstacles=[], duration=60.0,
                          sonar=dc.replace(scenario.sonar, clutter_rate=0.01))
    ep = run_episode(scenario)
    rejected = ep.log["returns_rejected"][:, 0]
    assert rejected.sum() > 0.5 * 0.8 * 600               # logged every step, a ping each
    assert ep.log["perception_summary"][:, 0].max() == 0


def test_perception_summary_is_logged_once_per_replan():
    ep = run_episode(load_scenario("scenarios/paper_simple_convex.yaml", planner="direct"))
    t, summary = ep.log["perception_summary_t"], ep.log["perception_summary"]
    assert np.allclose(np.diff(t), 1.0) and summary.shape == (len(t), 6)
    # Before the collision the obstacle dead ahead is seen: at least one obstacle, nearest < 80 m.
    assert summary[-1, 0] >= 1 and 0 < summary[-1, 5] < 80.0
