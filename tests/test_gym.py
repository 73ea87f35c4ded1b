"""The Gymnasium environment (pgoa_drake.gym): spaces, rewards, ends, the expert, its systems."""

from __future__ import annotations

import dataclasses as dc
import math

import gymnasium
import numpy as np
import pytest

import pgoa_drake.gym  # noqa: F401  (registers the environment)
from pgoa_drake.experiments.scenario import (PolygonObstacle, Scenario, StartConfig, Waypoint, load_scenario,
                                             resolve_scenario)
from pgoa_drake.experiments.simulation import run_episode
from gymnasium.utils.env_checker import check_env

from pgoa_drake.gym.env import AgentObservation, AuvAvoidEnv, CommandSource, PgoaExpert

OPEN = Scenario(name="open", duration=60.0, start=StartConfig(position=[200.0, 1000.0], psi_deg=0.0, speed=2.0),
                mission=[Waypoint(position=[1800.0, 1000.0])])


def test_make_gives_the_registered_env_with_its_spaces():
    env = gymnasium.make("pgoa_drake/AuvAvoid-v0", kind="dense")
    observation, info = env.reset(seed=3)
    assert env.observation_space.shape == (84,) and env.observation_space.contains(observation)
    assert env.action_space.shape == (2,) and env.action_space.high[1] == 5.0
    assert info["seed"] == 3 and info["outcome"] is None and info["t"] == 0.0
    assert len(info["expert_action"]) == 2
    env.close()


def test_the_expert_flies_the_episode_of_pgoa_run_bit_for_bit():
    scenario = dc.replace(load_scenario("scenarios/paper_simple_convex.yaml"), duration=90.0)
    env = PgoaExpert(AuvAvoidEnv(scenario=scenario))
    env.reset(seed=scenario.seed)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step()
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and info["outcome"] == "timeout" and steps == 900
    u = env.unwrapped
    flown = u.built.loggers["state"].FindLog(u.simulator.get_context()).data().T
    episode = run_episode(scenario)
    np.testing.assert_array_equal(flown, episode.log["state"])
    summary = u.episode().metrics
    assert summary["planner"] == episode.metrics["planner"] == "pgoa"
    for key in ("outcome", "path_length_m", "min_clearance_m", "oracle_length_m"):
        assert summary[key] == episode.metrics[key], key


def test_the_episode_so_far_is_the_agents_and_running_until_it_ends():
    env = AuvAvoidEnv(scenario=dc.replace(OPEN, duration=200.0), time_step=2.0)
    env.reset(seed=1)
    for _ in range(3):
        env.step([0.0, 2.0])
    episode = env.episode()
    assert episode.metrics["outcome"] == "running" and episode.metrics["planner"] == "agent"
    assert episode.log["t"][-1] == pytest.approx(6.0)
    assert episode.metrics["path_length_m"] == pytest.approx(np.hypot(*np.diff(episode.log["state"][[0, -1], :2], axis=0)[0]), rel=1e-9)


def test_flying_at_the_target_at_the_avoidance_speed_earns_one_a_step():
    env = AuvAvoidEnv(scenario=OPEN, time_step=1.0)
    env.reset(seed=1)
    rewards = [env.step(np.array([0.0, 2.0]))[1] for _ in range(10)]
    assert rewards[0] == 0.0                               # no progress measured before the first step
    assert rewards[1:] == pytest.approx([1.0] * 9, abs=1e-6)


def test_a_collision_ends_the_episode_with_the_crash_penalty():
    wall = dc.replace(OPEN, obstacles=[PolygonObstacle(vertices=[[300.0, 900.0], [320.0, 900.0], [320.0, 1100.0],
                                                                  [300.0, 1100.0]])])
    env = AuvAvoidEnv(scenario=wall)
    env.reset(seed=1)
    for _ in range(1000):
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 2.0]))
        if terminated or truncated:
            break
    assert terminated and info["outcome"] == "collision"
    assert reward < -9.0
    assert info["clearance"] <= 2.5                        # the disc of radius l_o / 2 touched it


def test_rgb_array_renders_the_map_from_above():
    env = AuvAvoidEnv(kind="simple", render_mode="rgb_array", image_size=128)
    env.reset(seed=1)
    image = env.render()
    assert image.shape == (128, 128, 3) and image.dtype == np.uint8
    start = np.array([180.0, 180.0]) * 128 / 2000.0           # paper simple: start (180, 180), 2 km world
    row, col = 127 - int(start[1]), int(start[0])
    assert tuple(image[row, col]) == (255, 150, 0)             # the AUV, orange
    assert ((image == (110, 110, 120)).all(axis=2)).sum() > 100    # obstacles, grey


@pytest.mark.parametrize("kwargs,message", [({"render_mode": "human"}, "render_mode"),
                                            ({"time_step": 0.0}, "time_step must be > 0"),
                                            ({"scenario": 3}, "scenario must be a Scenario"),
                                            ({"kind": "nope"}, "unknown kind 'nope' .known: simple, dense")])
def test_bad_arguments_are_refused(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        AuvAvoidEnv(**kwargs)


def test_observation_through_a_context():
    scenario = resolve_scenario(OPEN)
    system = AgentObservation(scenario)
    ctx = system.CreateDefaultContext()
    ranges = np.zeros(scenario.sonar.n_beams)
    ranges[10] = 40.0
    system.GetInputPort("state").FixValue(ctx, [200.0, 1000.0, 0.5 * math.pi, 2.5])
    system.GetInputPort("ranges").FixValue(ctx, ranges)
    system.GetInputPort("target").FixValue(ctx, [200.0, 2000.0])
    system.GetInputPort("heading_rate").FixValue(ctx, [1.0])
    obs = system.GetOutputPort("observation").Eval(ctx)
    assert obs[10] == pytest.approx(40.0 / scenario.sonar.range) and obs[11] == 1.0
    assert obs[-4] == pytest.approx(0.0)                             # the target dead ahead
    assert obs[-3] == pytest.approx(1000.0 / math.hypot(2000.0, 2000.0))
    assert obs[-2] == pytest.approx(0.5)                             # 2.5 of 5 m/s
    bound = scenario.auv.max_heading_rate(2.5) / scenario.auv.max_heading_rate(scenario.auv.max_speed)
    assert obs[-1] == pytest.approx(bound)                           # 1 rad/s clamped to u / R_turn


def test_command_source_through_a_context_takes_the_action_or_the_expert():
    system = CommandSource()
    ctx = system.CreateDefaultContext()
    system.GetInputPort("expert").FixValue(ctx, [0.05, 2.0])
    system.GetInputPort("action").FixValue(ctx, [-0.1, 3.0])
    system.GetInputPort("use_expert").FixValue(ctx, [0.0])
    assert system.GetOutputPort("heading_rate_cmd").Eval(ctx)[0] == -0.1
    assert system.GetOutputPort("speed_cmd").Eval(ctx)[0] == 3.0
    system.GetInputPort("use_expert").FixValue(ctx, [1.0])
    assert system.GetOutputPort("heading_rate_cmd").Eval(ctx)[0] == 0.05
    assert system.GetOutputPort("speed_cmd").Eval(ctx)[0] == 2.0


def test_check_env_passes():
    check_env(AuvAvoidEnv(scenario=OPEN, time_step=1.0), skip_render_check=True)


def test_the_same_seed_gives_the_same_observations():
    runs = []
    for _ in range(2):
        env = AuvAvoidEnv(kind="dense", time_step=1.0)
        env.action_space.seed(7)
        observations = [env.reset(seed=5)[0]]
        observations += [env.step(env.action_space.sample())[0] for _ in range(30)]
        runs.append(np.array(observations))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_a_random_agent_episode_ends_with_an_outcome():
    env = AuvAvoidEnv(scenario=dc.replace(OPEN, duration=200.0), time_step=2.0)
    env.action_space.seed(1)
    env.reset(seed=1)
    for _ in range(200):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    assert info["outcome"] in ("reached", "collision", "timeout", "out_of_bounds", "stuck")


@pytest.mark.parametrize("action", [[math.nan, 2.0], [0.0, math.inf], [1.0]])
def test_a_nan_or_malformed_action_is_refused(action):
    env = AuvAvoidEnv(scenario=OPEN)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action must be 2 finite numbers"):
        env.step(action)


def test_an_action_outside_the_box_is_clipped_to_it():
    env = AuvAvoidEnv(scenario=OPEN, time_step=1.0)
    env.reset(seed=1)
    env.step([0.0, 50.0])
    source = env.built.systems["command_source"]
    ctx = source.GetMyContextFromRoot(env.simulator.get_context())
    assert source.GetOutputPort("speed_cmd").Eval(ctx)[0] == env.action_space.high[1] == 5.0


def test_a_reset_and_close_let_the_last_episodes_systems_go():
    import gc
    import weakref
    env = AuvAvoidEnv(scenario=OPEN)
    env.reset(seed=1)
    env.step(np.array([0.0, 2.0]))
    last = [weakref.ref(s) for s in env.built.systems.values()]
    assert {"observation", "command_source", "image", "planner"} <= set(env.built.systems)
    env.reset(seed=2)
    gc.collect()
    assert [r for r in last if r() is not None] == []
    last = [weakref.ref(s) for s in env.built.systems.values()]
    env.close()
    env.close()                     # twice is harmless
    gc.collect()
    assert [r for r in last if r() is not None] == []
