"""Seeded variants of a scenario: the perturbed vortex layouts of the bench's ``vortex`` kind."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np


def vortex_variant(scenario, seed: int, *, max_tries: int = 50):
    """The vortex scenario perturbed by `seed` (pure: same input, same output).

    Seed 0 returns `scenario` unchanged (the paper's layout). Otherwise, from a numpy rng
    seeded with (seed, 'vortex'): every VortexObstacle's mouth turns by U(-30, 30) deg, its
    centre moves by U(-40, 40) m in x and y (the 'detect' waypoints inside it, i.e. within
    inner_radius of the centre, move with it), inner_radius and pitch scale by U(0.9, 1.1)
    each, and the start moves by U(-40, 40) m in x and y. Positions are clipped 20 m inside
    the world bounds. A draw that :func:`validate_scenario` rejects (e.g. the start inside
    the wall) is redrawn from the same rng, up to `max_tries` times (then ScenarioError).
    """
    from pgoa_drake.experiments.scenario import ScenarioError, VortexObstacle, validate_scenario

    if seed == 0:
        return scenario
    rng = np.random.default_rng([int(seed), 0x766F7274])  # 'vort'
    xmin, ymin, xmax, ymax = scenario.world.bounds
    margin = 20.0

    def clip(p):
        return [float(np.clip(p[0], xmin + margin, xmax - margin)),
                float(np.clip(p[1], ymin + margin, ymax - margin))]

    last_error = None
    for _ in range(max_tries):
        mission = list(scenario.mission)
        obstacles = []
        for ob in scenario.obstacles:
            if not isinstance(ob, VortexObstacle):
                obstacles.append(ob)
                continue
            shift = rng.uniform(-40.0, 40.0, 2)
            centre = clip(np.asarray(ob.centre) + shift)
            delta = np.asarray(centre) - np.asarray(ob.centre)
            for i, wp in enumerate(mission):
                if math.dist(wp.position, ob.centre) < ob.inner_radius:
                    mission[i] = dc.replace(wp, position=clip(np.asarray(wp.position) + delta))
            obstacles.append(dc.replace(
                ob, centre=centre,
                mouth_deg=float(ob.mouth_deg + rng.uniform(-30.0, 30.0)),
                inner_radius=float(ob.inner_radius * rng.uniform(0.9, 1.1)),
                pitch=float(ob.pitch * rng.uniform(0.9, 1.1))))
        start = dc.replace(scenario.start,
                           position=clip(np.asarray(scenario.start.position) + rng.uniform(-40.0, 40.0, 2)))
        variant = dc.replace(scenario, obstacles=obstacles, mission=mission, start=start)
        try:
            validate_scenario(variant)
            return variant
        except ScenarioError as e:
            last_error = e
    raise ScenarioError("obstacles", f"no valid vortex variant for seed {seed} in {max_tries} draws ({last_error})")
