"""Build the PGOA diagram from a scenario, simulate one episode, collect logs and metrics.

::

    AuvPlant -state-> ForwardLookingSonar -ranges, ping_state-> [ReturnConfirmation ->] ObstacleClassifier -perception-> planner
       ^                   MissionManager -target-> planner -guidance-> LosGuidance --+
       +------------------------- heading_rate_cmd, speed_cmd -----------------------+

An episode ends through a Simulator monitor (:class:`EpisodeMonitor`) as ``reached``,
``collision``, ``stuck`` or ``out_of_bounds``, or as ``timeout`` at the scenario's duration.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from pgoa_drake.experiments import metrics

from pgoa_drake.experiments import oracle
from pgoa_drake.sensing.sonar import beam_offsets
from pgoa_drake.planners import make_planner, planner_name
from pgoa_drake.experiments.signals import AuvState, MissionStatus, PlannerDiagnostics, log_view
from pgoa_drake.experiments.scenario import Scenario, obstacle_polygon, resolve_scenario
from pgoa_drake.systems import lifetime
from pgoa_drake.systems.auv_plant import AuvPlant
from pgoa_drake.systems.dvl import DopplerVelocityLog
from pgoa_drake.systems.forward_looking_sonar import ForwardLookingSonar
from pgoa_drake.systems.navigation import NavigationEstimate
from pgoa_drake.systems.los_guidance import LosGuidance
from pgoa_drake.systems.mission_manager import MissionManager
from pgoa_drake.systems.obstacle_classifier import ObstacleClassifier
from pgoa_drake.systems.obstacle_tracker import ObstacleTracker
from pgoa_drake.systems.ocean_current import OceanCurrent
from pgoa_drake.systems.return_confirmation import ReturnConfirmation
from pgoa_drake.world import currents
from pgoa_drake.systems.planner_system import PlannerSystem
from pgoa_drake.world.moving import MovingBody
from pgoa_drake.world.obstacles import World

LOGGED_PORTS = {
    # log name: (system name, output port name)
    "state": ("auv", "state"),
    "heading_rate_cmd": ("los_guidance", "heading_rate_cmd"),
    "speed_cmd": ("los_guidance", "speed_cmd"),
    "guidance": ("planner", "guidance"),
    "ranges": ("sonar", "ranges"),
    "ping_state": ("sonar", "ping_state"),
    "planner_diagnostics": ("planner", "planner_diagnostics"),
    "mission_status": ("mission", "mission_status"),
    "sonar_faults": ("sonar", "sonar_faults"),
}
# Logged once per replan, not every step: each sample runs perceive() (~0.4 ms).
SLOW_LOGGED_PORTS = {"perception_summary": ("classifier", "perception_summary"),
                     "predicted_path": ("planner", "predicted_path")}


def world_from_scenario(scenario: Scenario) -> World:
    """The true geometry of a resolved scenario."""
    return World([obstacle_polygon(o) for o in scenario.obstacles], scenario.world.bounds,
                 tuple(MovingBody.of(m) for m in scenario.moving_obstacles))


def initial_state(scenario: Scenario) -> np.ndarray:
    s = scenario.start
    speed = scenario.auv.cruise_speed if s.speed is None else s.speed
    return np.array([s.position[0], s.position[1], math.radians(s.psi_deg), speed])


@dc.dataclass
class EpisodeDiagram:
    """A built diagram and handles to its parts."""

    diagram: object
    systems: dict
    loggers: dict
    """name -> VectorLogSink sampled every dt (LOGGED_PORTS)."""
    slow_loggers: dict
    """name -> VectorLogSink sampled every replan period (SLOW_LOGGED_PORTS)."""
    world: World
    scenario: Scenario
    logged: dict = dc.field(default_factory=lambda: dict(LOGGED_PORTS))
    """name -> (system name, output port name) of every logger in `loggers`."""


def build_diagram(scenario: Scenario, world: World | None = None,
                  planner_system=None, extend=None) -> EpisodeDiagram:
    """Wire plant, sonar, mission, planner and guidance for a *resolved* scenario.

    `planner_system` swaps in any LeafSystem with the planner port contract; by default
    the scenario's planner is built. `extend(builder, systems)`, if given, is called before
    the diagram is built, with the systems by name, to rewire or add to it (the Gymnasium
    environment takes the plant's commands from an exported action port so).
    """
    world = world or world_from_scenario(scenario)
    builder = DiagramBuilder()
    auv_cfg, sonar_cfg = scenario.auv, scenario.sonar
    plant = builder.AddNamedSystem("auv", AuvPlant(auv_cfg, initial_state(scenario), in_current=bool(scenario.current)))
    sonar = builder.AddNamedSystem("sonar", ForwardLookingSonar(world, sonar_cfg, seed=scenario.seed))
    mission = builder.AddNamedSystem("mission", MissionManager(scenario.mission, sonar_cfg, auv_cfg.dt))
    classifier = builder.AddNamedSystem("classifier", ObstacleClassifier(sonar_cfg, scenario.perception))
    if planner_system is None:
        planner_system = PlannerSystem(make_planner(scenario.planner, scenario), initial_state(scenario)[3],
                                       ground_velocity=bool(scenario.current), tracks=scenario.tracking is not None)
    planner = builder.AddNamedSystem("planner", planner_system)
    los = builder.AddNamedSystem("los_guidance", LosGuidance(auv_cfg, scenario.guidance))

    truth = plant.GetOutputPort("state")
    builder.Connect(truth, sonar.GetInputPort("state"))   # the sonar pings from where the AUV is
    # The classifier places returns where they were measured: at the ping's pose, as the
    # navigation believed it. Everything downstream sees the estimate; the monitor and the
    # metrics judge the truth.
    ping_pose, state = sonar.GetOutputPort("ping_state"), truth
    systems = {}
    if scenario.current:
        water = builder.AddNamedSystem("current", OceanCurrent(scenario.current))
        builder.Connect(truth, water.GetInputPort("state"))
        builder.Connect(water.GetOutputPort("water_velocity"), plant.GetInputPort("water_velocity"))
        systems["current"] = water
        if planner.HasInputPort("ground_velocity"):
            dvl = builder.AddNamedSystem("dvl", DopplerVelocityLog())
            builder.Connect(truth, dvl.GetInputPort("state"))
            builder.Connect(water.GetOutputPort("water_velocity"), dvl.GetInputPort("water_velocity"))
            builder.Connect(dvl.GetOutputPort("ground_velocity"), planner.GetInputPort("ground_velocity"))
            systems["dvl"] = dvl
    if scenario.navigation.faulty:
        nav = builder.AddNamedSystem("navigation", NavigationEstimate(
            scenario.navigation, auv_cfg.dt, sonar_cfg.ping_period, seed=scenario.seed))
        builder.Connect(truth, nav.GetInputPort("state"))
        builder.Connect(ping_pose, nav.GetInputPort("ping_state"))
        ping_pose, state = nav.GetOutputPort("ping_estimate"), nav.GetOutputPort("estimate")
        systems["navigation"] = nav
    builder.Connect(state, mission.GetInputPort("state"))
    builder.Connect(sonar.GetOutputPort("ranges"), mission.GetInputPort("ranges"))
    ranges = sonar.GetOutputPort("ranges")
    if scenario.perception.confirm_pings > 1:
        confirm = builder.AddNamedSystem("confirmation", ReturnConfirmation(sonar_cfg, scenario.perception))
        builder.Connect(ranges, confirm.GetInputPort("ranges"))
        builder.Connect(ping_pose, confirm.GetInputPort("ping_state"))
        ranges, ping_pose = confirm.GetOutputPort("ranges"), confirm.GetOutputPort("ping_state")
        systems["confirmation"] = confirm
    builder.Connect(ping_pose, classifier.GetInputPort("state"))
    builder.Connect(ranges, classifier.GetInputPort("ranges"))
    if scenario.tracking is not None:
        tracks = builder.AddNamedSystem("tracker", ObstacleTracker(sonar_cfg, scenario.perception, scenario.tracking))
        builder.Connect(ranges, tracks.GetInputPort("ranges"))
        builder.Connect(ping_pose, tracks.GetInputPort("ping_state"))
        builder.Connect(sonar.GetOutputPort("sonar_faults"), tracks.GetInputPort("sonar_faults"))
        if planner.HasInputPort("tracks"):
            builder.Connect(tracks.GetOutputPort("tracks"), planner.GetInputPort("tracks"))
        systems["tracker"] = tracks
    builder.Connect(classifier.GetOutputPort("perception"), planner.GetInputPort("perception"))
    if planner.HasInputPort("nearest_return"):
        builder.Connect(classifier.GetOutputPort("nearest_return"), planner.GetInputPort("nearest_return"))
    builder.Connect(state, planner.GetInputPort("state"))
    builder.Connect(mission.GetOutputPort("target"), planner.GetInputPort("target"))
    builder.Connect(state, los.GetInputPort("state"))
    builder.Connect(planner.GetOutputPort("guidance"), los.GetInputPort("guidance"))
    builder.Connect(los.GetOutputPort("heading_rate_cmd"), plant.GetInputPort("heading_rate_cmd"))
    builder.Connect(los.GetOutputPort("speed_cmd"), plant.GetInputPort("speed_cmd"))

    systems.update({"auv": plant, "sonar": sonar, "mission": mission, "classifier": classifier,
                    "planner": planner, "los_guidance": los})
    logged = dict(LOGGED_PORTS)
    if "navigation" in systems:
        logged["navigation_estimate"] = ("navigation", "estimate")
    if "current" in systems:
        logged["water_velocity"] = ("current", "water_velocity")
    if plant.steered:
        logged["steering"] = ("auv", "steering")
    if "confirmation" in systems:
        logged["returns_rejected"] = ("confirmation", "returns_rejected")
    loggers = {name: LogVectorOutput(systems[sys].GetOutputPort(port), builder, auv_cfg.dt)
               for name, (sys, port) in logged.items()}
    slow = planner_system.replan_period if isinstance(planner_system, PlannerSystem) else \
        scenario.planner.replan_period
    slow_logged = dict(SLOW_LOGGED_PORTS)
    if "tracker" in systems:
        slow_logged["tracks"] = ("tracker", "tracks_vector")
    slow_loggers = {name: LogVectorOutput(systems[sys].GetOutputPort(port), builder, slow)
                    for name, (sys, port) in slow_logged.items()}
    if extend is not None:
        extend(builder, systems)
    return EpisodeDiagram(builder.Build(), systems, loggers, slow_loggers, world, scenario, logged)


class EpisodeMonitor:
    """Simulator monitor: ends the episode on collision, mission done, stuck or leaving the world.

    Collision: the AUV disc (radius l_o / 2) touches the true geometry, moving obstacles
    where they are at that time. Checked after every step, so the recorded outcome is the
    first that happened; the distance to the nearest obstacle is only recomputed once the
    gap could have closed (at most max_speed plus the current's speed plus the fastest
    moving obstacle's), which gives the same outcome at a fraction of the cost in open water.
    """

    def __init__(self, built: EpisodeDiagram, root_context):
        self.built = built
        s = built.systems
        self._auv_ctx = s["auv"].GetMyContextFromRoot(root_context)
        self._mission_ctx = s["mission"].GetMyContextFromRoot(root_context)
        self._planner_ctx = s["planner"].GetMyContextFromRoot(root_context)
        # Looked up once: by name, the three ports cost as much as the rest of a call.
        self._state_port = s["auv"].GetOutputPort("state")
        self._status_port = s["mission"].GetOutputPort("mission_status")
        self._diagnostics_port = s["planner"].GetOutputPort("planner_diagnostics")
        auv = built.scenario.auv
        self._radius = 0.5 * auv.length
        self._top_speed = (auv.max_speed + currents.peak_speed(built.scenario.current, built.scenario.world.bounds)
                           + built.world.moving_top_speed)
        self._next_clearance_t = -math.inf
        self.outcome: str | None = None

    def _collided(self, t: float, x: float, y: float) -> bool:
        if t < self._next_clearance_t:
            return False
        gap = self.built.world.clearance_at(x, y, t) - self._radius
        if gap <= 0.0:
            return True
        # No contact before the AUV has covered the gap at its top speed (a step's margin).
        self._next_clearance_t = t + gap / self._top_speed - self.built.scenario.auv.dt
        return False

    def __call__(self, root_context):
        state = AuvState(self._state_port.Eval(self._auv_ctx))
        if self._collided(root_context.get_time(), state.x, state.y):
            self.outcome = "collision"
        elif MissionStatus(self._status_port.Eval(self._mission_ctx)).done > 0.5:
            self.outcome = "reached"
        elif not self.built.world.in_bounds(state.x, state.y):
            self.outcome = "out_of_bounds"
        elif PlannerDiagnostics(self._diagnostics_port.Eval(self._planner_ctx)).stuck > 0.5:
            self.outcome = "stuck"
        if self.outcome is not None:
            return EventStatus.ReachedTermination(self.built.systems["auv"], self.outcome)
        return EventStatus.DidNothing()


@dc.dataclass
class Episode:
    """The result of one simulated episode: outcome, metrics and the logged signals."""

    scenario: Scenario
    world: World
    outcome: str
    metrics: dict
    log: dict
    """name -> array (N, k) sampled at log['t'] (N,); the slow logs (perception_summary)
    are sampled at log['<name>_t']."""
    oracle: oracle.OraclePath | None = None
    """The known-map shortest D_s-clear path (None when undefined: see metrics['oracle_error'])."""
    encounters: list = dc.field(default_factory=list)
    """One :class:`~pgoa_drake.experiments.metrics.Encounter` per moving obstacle (its closest
    point of approach); empty in a static world. log['moving_obstacles'] (N, 3 M) holds
    their poses x, y, heading at log['t']."""


def run_episode(scenario: Scenario, *, duration: float | None = None, planner_system=None,
                scenario_name: str | None = None) -> Episode:
    """Resolve `scenario`, build its diagram, simulate until it ends, return the Episode.

    The systems it built are released once the episode is read (pydrake would otherwise keep
    them, 3.2 MB an episode, for the life of the process: :mod:`pgoa_drake.systems.lifetime`).
    A `planner_system` passed in is not: it stays the caller's, and keeps its Diagram alive.
    """
    wall_start = time.perf_counter()
    resolved = resolve_scenario(scenario)
    built = build_diagram(resolved, planner_system=planner_system)
    simulator = Simulator(built.diagram)
    root = simulator.get_mutable_context()
    monitor = EpisodeMonitor(built, root)
    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(resolved.duration if duration is None else duration)
    episode = episode_so_far(built, root, monitor.outcome or "timeout", wall_s=time.perf_counter() - wall_start,
                             planner=_planner_label(planner_system, resolved), scenario_name=scenario_name)
    lifetime.release(s for s in built.systems.values() if s is not planner_system)
    return episode


def episode_so_far(built: EpisodeDiagram, root_context, outcome: str, *, wall_s: float, planner: str,
                   scenario_name: str | None = None) -> Episode:
    """The Episode of `built`'s simulation up to `root_context`'s time, ended by `outcome`:
    its log, metrics, oracle and encounters (for :func:`run_episode` and the Gymnasium
    environment, which steps the same diagram itself)."""
    resolved = built.scenario
    log = collect_log(built, root_context)
    diag = log_view(PlannerDiagnostics, log, "planner_diagnostics")
    plan_ms = metrics.replan_times_ms(diag.replans, diag.plan_ms)
    clearance, per_moving = built.world.clearances(log["state"][:, :2], log["t"])
    result = metrics.episode_metrics(log["t"], log["state"], clearance, plan_ms, outcome=outcome,
                                     safety_distance=resolved.auv.safety_distance, wall_s=wall_s)
    encounters = []
    if built.world.moving:
        log["moving_obstacles"] = np.hstack([b.poses(log["t"]) for b in built.world.moving])
        encounters = metrics.encounters(log["t"], per_moving, log["state"], log["moving_obstacles"],
                                        sight=resolved.sonar.range)
        result.update(metrics.moving_summary(encounters, resolved.auv.safety_distance))
    # The known-map oracle (docs/design.md sec 4): oracle_length_m, path_length_ratio, and
    # oracle_error (None, or why the oracle is undefined, e.g. a start within D_s).
    oracle_result, oracle_path = oracle.episode_oracle_metrics(
        resolved, built.world.polygons, result["path_length_m"])
    result.update(oracle_result)
    result.update(collision_first_seen_m=float("nan"), collision_unavoidable=None)
    if outcome == "collision" and built.world.moving:
        # Which obstacle was hit: a moving one is not where its first sighting saw it, so
        # the avoidability below (a static question) is left undefined for it.
        result["collision_with"] = metrics.collision_with(clearance[-1], encounters)
    if outcome == "collision" and result.get("collision_with", "static") == "static":
        result.update(metrics.collision_when_seen(
            log["ranges"], log["ping_state"], beam_offsets(resolved.sonar), built.world.polygons,
            log["state"][-1, :2], turn_radius=resolved.auv.min_turn_radius, reach=resolved.sonar.range,
            body_radius=0.5 * resolved.auv.length))
    result.update(scenario=scenario_name or resolved.name,
                  planner=planner,
                  seed=resolved.seed)
    return Episode(resolved, built.world, outcome, result, log, oracle_path, encounters)


def _planner_label(planner_system, scenario: Scenario) -> str:
    """The registry name of the planner that ran, or the class name of a foreign system."""
    if planner_system is None:
        return planner_name(scenario.planner)
    if isinstance(planner_system, PlannerSystem):
        try:
            return planner_name(planner_system.planner.config)
        except TypeError:
            return type(planner_system.planner).__name__
    return type(planner_system).__name__


def collect_log(built: EpisodeDiagram, root_context) -> dict:
    """Logged signals as arrays (N, k), plus the final state appended as the last sample."""
    log = {}
    t = None
    for name, logger in built.loggers.items():
        data = logger.FindLog(root_context)
        t = data.sample_times() if t is None else t
        log[name] = data.data().T.copy()
    # The sink publishes at the start of each step; add the state the episode ended in.
    final_t = root_context.get_time()
    if len(t) == 0 or final_t > t[-1] + 1e-9:
        t = np.append(t, final_t)
        for name, (sys, port) in built.logged.items():
            ctx = built.systems[sys].GetMyContextFromRoot(root_context)
            value = built.systems[sys].GetOutputPort(port).Eval(ctx)
            log[name] = np.vstack([log[name], np.asarray(value)[None, :]])
    log["t"] = np.asarray(t)
    for name, logger in built.slow_loggers.items():
        data = logger.FindLog(root_context)
        log[f"{name}_t"] = data.sample_times().copy()
        log[name] = data.data().T.copy()
    return log
