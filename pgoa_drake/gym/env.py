"""``pgoa_drake/AuvAvoid-v0``: the episode's Diagram as a Gymnasium environment (``pydrake.gym``).

The Diagram is the one ``pgoa run`` simulates (:func:`~pgoa_drake.experiments.simulation.build_diagram`),
with the plant's commands taken from the agent's action instead of the LOS guidance. The
planner and the guidance still run, so every step also reports what PGOA would command
there (``info["expert_action"]``: labels for imitation on the agent's own states), and
:class:`PgoaExpert` (a wrapper) lets PGOA fly every step (the episode of ``pgoa run``, bit
for bit).

- **Action** (``Box``, 2): [heading-rate command (rad/s), speed command (m/s)] within
  +-max_heading_rate(max_speed) and [0, max_speed]; the plant clamps the rate further to
  u / R_turn at the speed it has. An action outside the box is clipped to it; NaN or
  infinity is a ValueError and never reaches the plant.
- **Observation** (``Box``, n_beams + 4, each in [-1, 1] or [0, 1]): the sonar ranges over
  the sonar's range (1 where a beam returns nothing), the target's bearing from the heading
  over pi, the target's distance over the world's diagonal, the speed over max_speed, and
  the heading rate applied over its bound at max_speed.
- **Reward** per step: the progress toward the current target over the distance the AUV
  covers in a step at the avoidance speed (about +1 flying straight at it), less
  ``clearance_weight`` x (D_s - clearance) / D_s while the true clearance is under D_s;
  at the end +``arrival_reward`` for reaching the last target, -``crash_penalty`` for a
  collision and -``crash_penalty`` / 2 for leaving the world or getting stuck.
- **End**: ``terminated`` on the episode monitor's outcomes (reached, collision,
  out_of_bounds, stuck; ``info["outcome"]``), ``truncated`` at the scenario's duration
  (outcome timeout).
- ``render_mode="rgb_array"``: a top-down image (``image_size`` square) of the obstacles, the
  path so far, the AUV and the target.

The scenario is chosen in ``gymnasium.make``'s kwargs (``kind``: a bench kind, or
``scenario``: a Scenario or a YAML path) and the episode's seed through ``reset(seed=...)``:
the same (kind, seed) is the bench's episode.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time

import gymnasium
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.gym import DrakeGymEnv
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus, LeafSystem
from pydrake.systems.primitives import Multiplexer
from pydrake.systems.sensors import ImageRgba8U

from pgoa_drake.experiments.signals import AuvState
from pgoa_drake.vehicle.kinematics import sanitize_commands, wrap_angle
from pgoa_drake.systems.lifetime import release, weak_calc

ARRIVAL_REWARD = 10.0
"""Default reward for reaching the last target (about ten steps of full progress)."""
CRASH_PENALTY = 10.0
"""Default penalty for a collision (half of it for leaving the world or getting stuck)."""
CLEARANCE_WEIGHT = 1.0
"""Default weight of the per-step penalty (D_s - clearance) / D_s inside the safety distance."""


class AgentObservation(LeafSystem):
    """The observation vector of the module docstring, from the true state, the sonar's
    ranges, the mission's target and the heading-rate command applied."""

    def __init__(self, scenario):
        super().__init__()
        self._auv, self._sonar = scenario.auv, scenario.sonar
        xmin, ymin, xmax, ymax = scenario.world.bounds
        self._diagonal = math.hypot(xmax - xmin, ymax - ymin)
        self._rate_bound = scenario.auv.max_heading_rate(scenario.auv.max_speed)
        n = scenario.sonar.n_beams
        self.DeclareVectorInputPort("state", 4)
        self.DeclareVectorInputPort("ranges", n)
        self.DeclareVectorInputPort("target", 2)
        self.DeclareVectorInputPort("heading_rate", 1)
        self.DeclareVectorOutputPort("observation", n + 4, weak_calc(self._calc))

    def _calc(self, context, output):
        s = AuvState(self.get_input_port(0).Eval(context))
        ranges = np.asarray(self.get_input_port(1).Eval(context), float)
        target = self.get_input_port(2).Eval(context)
        rate = self.get_input_port(3).Eval(context)[0]
        seen = np.where(ranges > 0.0, np.minimum(ranges / self._sonar.range, 1.0), 1.0)
        dx, dy = target[0] - s.x, target[1] - s.y
        bearing = float(wrap_angle(math.atan2(dy, dx) - s.psi))
        applied = sanitize_commands(rate, s.u, s.u, self._auv)[0]       # the rate the plant flies
        output.SetFromVector(np.concatenate([seen, [bearing / math.pi, min(math.hypot(dx, dy) / self._diagonal, 1.0),
                                                    min(s.u / self._auv.max_speed, 1.0),
                                                    applied / self._rate_bound]]))


class CommandSource(LeafSystem):
    """The plant's [heading-rate, speed] command: the agent's ``action``, or, with
    ``use_expert`` > 0.5, PGOA's ``expert`` command (the LOS guidance's), evaluated as the
    plant updates."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("action", 2)
        self.DeclareVectorInputPort("expert", 2)
        self.DeclareVectorInputPort("use_expert", 1)
        self.DeclareVectorOutputPort("heading_rate_cmd", 1, weak_calc(self._calc_heading_rate))
        self.DeclareVectorOutputPort("speed_cmd", 1, weak_calc(self._calc_speed))

    def _calc_heading_rate(self, context, output):
        output.SetFromVector(self._pick(context)[:1])

    def _calc_speed(self, context, output):
        output.SetFromVector(self._pick(context)[1:])

    def _pick(self, context) -> np.ndarray:
        use_expert = self.get_input_port(2).Eval(context)[0] > 0.5
        return self.get_input_port(1 if use_expert else 0).Eval(context)


class TopDownImage(LeafSystem):
    """An ``ImageRgba8U`` of the world from above: obstacles (grey, rasterised once), the
    path so far (blue), the target (red) and the AUV (orange)."""

    def __init__(self, scenario, world, size: int):
        super().__init__()
        from matplotlib.path import Path as MplPath

        self._size = int(size)
        xmin, ymin, xmax, ymax = scenario.world.bounds
        self._origin = np.array([xmin, ymin])
        self._scale = self._size / max(xmax - xmin, ymax - ymin)
        centres = (np.stack(np.meshgrid(np.arange(self._size), np.arange(self._size)), axis=-1).reshape(-1, 2)
                   + 0.5) / self._scale + self._origin
        occupied = np.zeros(len(centres), bool)
        for polygon in world.polygons:
            occupied |= MplPath(np.asarray(polygon.exterior.coords)).contains_points(centres)
        base = np.full((self._size, self._size, 4), 255, np.uint8)
        base[occupied.reshape(self._size, self._size)] = (110, 110, 120, 255)
        self._base = base
        self._state = self.DeclareVectorInputPort("state", 4)
        self._target = self.DeclareVectorInputPort("target", 2)
        self._trail = self.DeclareAbstractState(AbstractValue.Make(np.zeros((0, 2), np.int32)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0, 0.0, self._remember)
        size = self._size       # not self in the allocator: it would keep this system alive
        self.DeclareAbstractOutputPort("image", lambda: AbstractValue.Make(ImageRgba8U(size, size)),
                                       weak_calc(self._draw))

    def _pixel(self, xy) -> np.ndarray:
        ij = np.floor((np.asarray(xy, float)[..., :2] - self._origin) * self._scale).astype(np.int32)
        return np.clip(ij, 0, self._size - 1)

    def _remember(self, context, state):
        trail = context.get_abstract_state(self._trail).get_value()
        here = self._pixel(self._state.Eval(context))[None]
        state.get_mutable_abstract_state(self._trail).set_value(np.concatenate([trail, here]))
        return EventStatus.Succeeded()

    def _disc(self, image, centre, radius, colour):
        r = int(radius)
        i0, j0 = centre
        ii, jj = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1))
        keep = ii * ii + jj * jj <= r * r
        cols, rows = np.clip(i0 + ii[keep], 0, self._size - 1), np.clip(j0 + jj[keep], 0, self._size - 1)
        image[self._size - 1 - rows, cols] = colour

    def _draw(self, context, output):
        image = self._base.copy()
        trail = context.get_abstract_state(self._trail).get_value()
        if len(trail):
            image[self._size - 1 - trail[:, 1], trail[:, 0]] = (40, 80, 220, 255)
        self._disc(image, self._pixel(self._target.Eval(context)), max(2, self._size // 100), (220, 30, 30, 255))
        self._disc(image, self._pixel(self._state.Eval(context)), max(2, self._size // 80), (255, 150, 0, 255))
        output.get_mutable_value().mutable_data[:] = image


def _agent_wiring(scenario, world, image_size: int):
    """build_diagram's `extend` hook: the plant's commands from an exported ``action`` input,
    LOS's commands exported as ``expert_command``, the observation and the image exported."""

    def extend(builder, systems):
        plant, los = systems["auv"], systems["los_guidance"]
        for name in ("heading_rate_cmd", "speed_cmd"):
            builder.Disconnect(los.GetOutputPort(name), plant.GetInputPort(name))
        source = builder.AddNamedSystem("command_source", CommandSource())
        builder.ExportInput(source.GetInputPort("action"), "action")
        builder.ExportInput(source.GetInputPort("use_expert"), "use_expert")
        builder.Connect(source.GetOutputPort("heading_rate_cmd"), plant.GetInputPort("heading_rate_cmd"))
        builder.Connect(source.GetOutputPort("speed_cmd"), plant.GetInputPort("speed_cmd"))
        expert = builder.AddNamedSystem("expert_command", Multiplexer(2))
        builder.Connect(los.GetOutputPort("heading_rate_cmd"), expert.get_input_port(0))
        builder.Connect(los.GetOutputPort("speed_cmd"), expert.get_input_port(1))
        builder.Connect(expert.get_output_port(0), source.GetInputPort("expert"))
        builder.ExportOutput(expert.get_output_port(0), "expert_command")
        observe = builder.AddNamedSystem("observation", AgentObservation(scenario))
        builder.Connect(plant.GetOutputPort("state"), observe.GetInputPort("state"))
        builder.Connect(systems["sonar"].GetOutputPort("ranges"), observe.GetInputPort("ranges"))
        builder.Connect(systems["mission"].GetOutputPort("target"), observe.GetInputPort("target"))
        builder.Connect(source.GetOutputPort("heading_rate_cmd"), observe.GetInputPort("heading_rate"))
        builder.ExportOutput(observe.GetOutputPort("observation"), "observation")
        image = builder.AddNamedSystem("image", TopDownImage(scenario, world, image_size))
        builder.Connect(plant.GetOutputPort("state"), image.GetInputPort("state"))
        builder.Connect(systems["mission"].GetOutputPort("target"), image.GetInputPort("target"))
        builder.ExportOutput(image.GetOutputPort("image"), "image")
        systems.update(command_source=source, expert_command=expert, observation=observe, image=image)

    return extend


class AuvAvoidEnv(DrakeGymEnv):
    """See the module docstring. `kind` (a bench kind, default ``simple``) or `scenario` (a
    Scenario or a YAML path) picks the map; `time_step` [s] is how long each action is
    held (default the plant's dt, so that :class:`PgoaExpert` flies exactly PGOA's episode)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, kind: str = "simple", scenario=None, *, time_step: float | None = None,
                 render_mode: str | None = None, image_size: int = 256,
                 arrival_reward: float = ARRIVAL_REWARD, crash_penalty: float = CRASH_PENALTY,
                 clearance_weight: float = CLEARANCE_WEIGHT):
        from pgoa_drake.experiments import bench
        from pgoa_drake.experiments.scenario import Scenario, load_scenario

        if scenario is None and kind not in bench.all_kinds():
            raise ValueError(f"unknown kind '{kind}' (known: {', '.join(bench.all_kinds())})")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if isinstance(scenario, str):
            scenario = load_scenario(scenario)
        if scenario is not None and not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a Scenario or a YAML path, got {type(scenario).__name__}")
        self._kind, self._fixed = kind, scenario
        probe = self._scenario(1)
        self._time_step = float(probe.auv.dt if time_step is None else time_step)
        if not self._time_step > 0.0:
            raise ValueError(f"time_step must be > 0, got {time_step}")
        self._image_size = int(image_size)
        self._weights = (float(arrival_reward), float(crash_penalty), float(clearance_weight))
        self._seed = 1
        self.built = self.monitor = None
        a, n = probe.auv, probe.sonar.n_beams
        r = a.max_heading_rate(a.max_speed)
        action_space = gymnasium.spaces.Box(np.array([-r, 0.0]), np.array([r, a.max_speed]), dtype=np.float64)
        low = np.concatenate([np.zeros(n), [-1.0, 0.0, 0.0, -1.0]])
        observation_space = gymnasium.spaces.Box(low, np.ones(n + 4), dtype=np.float64)
        super().__init__(self._make_simulator, self._time_step, action_space, observation_space, self._reward,
                         action_port_id="action", observation_port_id="observation",
                         render_rgb_port_id="image" if render_mode == "rgb_array" else None,
                         render_mode=render_mode or "rgb_array", reset_handler=self._hold_course,
                         info_handler=self._info)
        self.info_handler = self._info   # DrakeGymEnv 1.51 drops a callable info_handler (`is callable(...)`)
        self.render_mode = render_mode
        self.metadata = dict(type(self).metadata)

    def _scenario(self, seed: int):
        from pgoa_drake.experiments import bench
        from pgoa_drake.experiments.scenario import resolve_scenario

        if self._fixed is not None:
            return resolve_scenario(dc.replace(self._fixed, seed=int(seed)))
        job = bench.make_jobs([self._kind], [None], [int(seed)],
                              bench.scenarios_dir(None) if self._kind in bench.KINDS else None)[0]
        return resolve_scenario(bench.job_scenario(job))

    def _make_simulator(self, generator) -> Simulator:
        from pgoa_drake.experiments.simulation import EpisodeMonitor, build_diagram, world_from_scenario

        scenario = self._scenario(self._seed)
        world = world_from_scenario(scenario)
        if self.built is not None:      # the last episode's simulator is being replaced
            release(self.built.systems.values())
        self.built = build_diagram(scenario, world, extend=_agent_wiring(scenario, world, self._image_size))
        simulator = Simulator(self.built.diagram)
        self.monitor = EpisodeMonitor(self.built, simulator.get_mutable_context())
        simulator.set_monitor(self.monitor)
        self._last = None
        self._outcome, self._agent_flew, self._wall_start = None, False, time.perf_counter()
        return simulator

    def _hold_course(self, simulator, context, seed):
        """The scenario's start (the default context, nothing random); no action yet."""
        system = simulator.get_system()
        system.GetInputPort("action").FixValue(context, [0.0, 0.0])
        system.GetInputPort("use_expert").FixValue(context, [0.0])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """A new episode of the kind's map for `seed` (the bench's seed; default: one more
        than the last)."""
        self._seed = self._seed + 1 if seed is None and self.built is not None else (1 if seed is None else int(seed))
        observation, info = super().reset(seed=seed, options=options)
        return observation, info

    def _target_distance(self, context) -> tuple[np.ndarray, float]:
        s = self.built.systems
        target = s["mission"].GetOutputPort("target").Eval(s["mission"].GetMyContextFromRoot(context))
        state = s["auv"].GetOutputPort("state").Eval(s["auv"].GetMyContextFromRoot(context))
        return np.array(target), float(math.hypot(target[0] - state[0], target[1] - state[1]))

    def _reward(self, system, context) -> float:
        arrival, crash, weight = self._weights
        sc = self.built.scenario
        target, distance = self._target_distance(context)
        reward = 0.0
        if self._last is not None and np.array_equal(self._last[0], target):
            reward += (self._last[1] - distance) / (sc.auv.avoidance_speed * self._time_step)
        self._last = (target, distance)
        state = self.built.systems["auv"].GetOutputPort("state").Eval(
            self.built.systems["auv"].GetMyContextFromRoot(context))
        clearance = self.built.world.clearance_at(state[0], state[1], context.get_time())
        d_s = sc.auv.safety_distance
        if clearance < d_s:
            reward -= weight * (d_s - clearance) / d_s
        outcome = self.monitor.outcome
        if outcome == "reached":
            reward += arrival
        elif outcome == "collision":
            reward -= crash
        elif outcome is not None:
            reward -= 0.5 * crash
        return float(reward)

    def _info(self, simulator) -> dict:
        context = simulator.get_context()
        state = self.built.systems["auv"].GetOutputPort("state").Eval(
            self.built.systems["auv"].GetMyContextFromRoot(context))
        return {"outcome": self.monitor.outcome, "t": context.get_time(), "seed": self._seed,
                "expert_action": self.expert_action(),
                "clearance": float(self.built.world.clearance_at(state[0], state[1], context.get_time()))}

    def episode(self):
        """The episode so far as ``pgoa run`` reports it: an
        :class:`~pgoa_drake.experiments.simulation.Episode` with the same metrics
        (``outcome``, ``path_length_m``, ``min_clearance_m``, ``path_length_ratio``, ...) and
        log. Its outcome is the last step's (``running`` before the episode ends), its planner
        the scenario's when PGOA flew every step, else ``agent``."""
        from pgoa_drake.experiments.simulation import episode_so_far
        from pgoa_drake.planners import planner_name

        assert self.simulator, "You must call reset() first"
        planner = "agent" if self._agent_flew else planner_name(self.built.scenario.planner)
        return episode_so_far(self.built, self.simulator.get_context(), self._outcome or "running",
                              wall_s=time.perf_counter() - self._wall_start, planner=planner)

    def close(self):
        """Let the last episode's systems go (pydrake would keep them for the life of the
        process: :mod:`pgoa_drake.systems.lifetime`); the environment is not used again."""
        super().close()
        if self.built is not None:
            release(self.built.systems.values())
            # The simulator and DrakeGymEnv's port handles hold the Diagram, which holds its systems.
            self.built = self.monitor = self.simulator = None
            self.action_port = self.observation_port = self.render_rgb_port = None

    def expert_action(self) -> np.ndarray:
        """What PGOA (the scenario's planner and the LOS guidance) commands in the current state."""
        context = self.simulator.get_context()
        return np.array(self.built.diagram.GetOutputPort("expert_command").Eval(context))

    def step(self, action):
        """Hold `action` for time_step: clipped to the action space; NaN or infinite is a
        ValueError (it never reaches the plant)."""
        action = np.asarray(action, float).reshape(-1)
        if action.shape != (2,) or not np.isfinite(action).all():
            raise ValueError(f"action must be 2 finite numbers [heading rate, speed], got {action.tolist()}")
        return self._advance(np.clip(action, self.action_space.low, self.action_space.high), expert=False)

    def expert_step(self):
        """One time_step flown by PGOA itself (its planner and LOS guidance command the plant
        as it updates, as in ``pgoa run``); the same return as :meth:`step`."""
        return self._advance(np.zeros(2), expert=True)

    def _advance(self, action: np.ndarray, expert: bool):
        """DrakeGymEnv's step, to an exact multiple of time_step (a sum of time_steps drifts
        off the plant's update times, and a step ending just after one would act on the
        state after it), and truncated at the scenario's duration (outcome timeout)."""
        from pydrake.systems.analysis import SimulatorStatus

        assert self.simulator, "You must call reset() first"
        context = self.simulator.get_context()
        self.action_port.FixValue(context, action)
        self.simulator.get_system().GetInputPort("use_expert").FixValue(context, [1.0 if expert else 0.0])
        steps = int(round(context.get_time() / self._time_step)) + 1
        status = self.simulator.AdvanceTo(steps * self._time_step)
        observation = self.observation_port.Eval(context)
        reward = self._reward(self.simulator.get_system(), context)
        terminated = status.reason() == SimulatorStatus.ReturnReason.kReachedTerminationCondition
        info = self._info(self.simulator)
        truncated = not terminated and context.get_time() >= self.built.scenario.duration - 1e-9
        if truncated:
            info["outcome"] = "timeout"
        self._outcome = info["outcome"]
        self._agent_flew = self._agent_flew or not expert
        return observation, reward, terminated, truncated, info


class PgoaExpert(gymnasium.Wrapper):
    """An :class:`AuvAvoidEnv` flown by PGOA: ``step()`` takes no action (one given is
    ignored) and lets the scenario's planner and LOS guidance command the plant as they do in
    ``pgoa run``, bit for bit (PGOA sees the whole sonar and its memory, not the
    observation). The command it gave at the start of each step is ``info["expert_action"]``."""

    def step(self, action=None):
        return self.env.unwrapped.expert_step()

