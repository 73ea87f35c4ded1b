"""Replay export and Gymnasium environment speed (issue 15).

Prints the time to write the Meshcat replay page of the paper's three scenarios (from an
episode already run) and the page's size (target: <= 1 s and <= 5 MB for a paper episode),
then the environment's steps per second under a random policy (time_step 0.1 s and 1 s) and
under the PGOA expert, on the paper's simple map.
Run: python benchmarks/bench_replay_gym.py
"""

from __future__ import annotations

import io
import time

import numpy as np

from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.gym.env import AuvAvoidEnv, PgoaExpert
from pgoa_drake.visualisation import replay


def export() -> None:
    for name in ("paper_simple_convex", "paper_dense_convex", "paper_vortex"):
        episode = run_episode(load_scenario(f"scenarios/{name}.yaml"))
        times, size = [], 0
        for _ in range(3):
            out = io.StringIO()
            start = time.perf_counter()
            size = replay.write_html(episode, out)
            times.append(time.perf_counter() - start)
        wall = float(np.median(times))
        print(f"replay {name:20s} {episode.log['t'][-1]:6.0f} s simulated: export {wall:.2f} s (median of 3), "
              f"{size / 1e6:.2f} MB  [target <= 1 s, <= 5 MB: {'ok' if wall <= 1.0 and size <= 5e6 else 'OVER'}]")


def steps_per_second(env, policy, steps: int) -> float:
    env.reset(seed=1)
    start = time.perf_counter()
    done = 0
    for _ in range(steps):
        _, _, terminated, truncated, _ = policy(env)
        done += 1
        if terminated or truncated:
            env.reset(seed=1)
    return done / (time.perf_counter() - start)


def main() -> None:
    export()
    for time_step in (0.1, 1.0):
        env = AuvAvoidEnv(kind="simple", time_step=time_step)
        env.action_space.seed(1)
        rate = steps_per_second(env, lambda e: e.step(e.action_space.sample()), 2000 if time_step < 1 else 300)
        print(f"env, random policy, time_step {time_step:g} s: {rate:6.0f} steps/s ({rate * time_step:5.0f} x real time)")
    expert = PgoaExpert(AuvAvoidEnv(kind="simple"))
    rate = steps_per_second(expert, lambda e: e.step(), 2000)
    print(f"env, PGOA expert, time_step 0.1 s:    {rate:6.0f} steps/s ({rate * 0.1:5.0f} x real time)")


if __name__ == "__main__":
    main()
