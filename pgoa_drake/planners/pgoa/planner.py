"""The PGOA planner (Sec 4): rules pick the environment type, the side and the guidance
point; the predictive program (Eq 28) turns it into a safe predicted trajectory; LOS and
arc guidance (Eq 43-46) follow it.

At each replan:

1. The current scan's returns join the world-frame :class:`ObstacleMemory`, and the
   position joins the track memory D (Sec 4.5.2).
2. One :class:`~pgoa_drake.planners.pgoa.modes.Observation` of named predicates is made from
   the perception and the memory, and :func:`~pgoa_drake.planners.pgoa.modes.next_mode`
   picks the mode (the state machine of ``docs/pgoa_state_machine.md``).
3. The mode's guidance function gives the guidance point: the target itself (CRUISE,
   APPROACH), the rule point past an obstacle's edge (AVOID, Eq 20-21, 30-42), a gap (GAP,
   Eq 48-53), the side the memory leaves open (DETOUR), the wall followed (FOLLOW_WALL,
   Eq 47) or the remembered way back (BACKTRACK, Sec 4.5.2).
4. Except in CRUISE, the program is solved towards that point; its first turn is followed as
   an arc (Eq 45-46) or its predicted point as a line of sight (Eq 43-44). If the solve
   fails: the previous plan, then the rule-based guidance point, then an emergency turn
   (Rule 2), each counted.
"""

import dataclasses as dc
import functools
import math
from typing import ClassVar

import numpy as np

from pgoa_drake.guidance import vector as guidance_vector
from pgoa_drake import limits as lim
from pgoa_drake.tracking.obstacle_memory import ObstacleMemory, TrackMemory, cell_keys
from pgoa_drake.planners.base import EnvironmentType, PlanResult
from pgoa_drake.planners.common import PlannerContext, TrackOptions, predicted_drift, scan_points
from pgoa_drake.tracking import tracker
from pgoa_drake.planners.pgoa import colreg, modes, prediction, program, rules
from pgoa_drake.planners.pgoa.colreg import HEAD_ON_DEG as COLREG_HEAD_ON_DEG
from pgoa_drake.planners.pgoa.memory import Holds, PgoaMemory, Progress, SolveCache, TrapState
from pgoa_drake.planners.pgoa.modes import (TRAP_MODES, TRAP_STRATEGIES,
                                            Mode, Observation, next_mode, starts_backtrack, trap_mode)
from pgoa_drake.planners.pgoa.prediction import CostWeights, HeldCourse, costs_and_clearances, rates_towards, rollout
from pgoa_drake.planners.pgoa.rules import LEFT, RIGHT
from pgoa_drake.planners.route_over_memory import RouteMap, farthest_visible, resample
from pgoa_drake.vehicle.kinematics import wrap_angle

EMERGENCY_RANKS = ("longest_clear", "widest")
"""``PgoaPlannerConfig.emergency_rank`` values."""
CURRENT_MODELS = ("drift", "course")
"""``PgoaPlannerConfig.current_model`` values."""


@dc.dataclass
class PgoaPlannerConfig(TrackOptions):
    # use_tracks, track_sigma, track_margin: TrackOptions (shared with DWA).
    replan_period: float = 1.0
    """Seconds between replans (docs/design.md sec 5: 0.5-1 Hz)."""
    solver: str = "snopt"
    """'snopt' or 'ipopt'."""
    max_iterations: int = 10
    """Major iterations (SNOPT) / iterations (IPOPT) per solve."""
    horizon_steps: int = 10
    """N, the number of predicted heading rates."""
    step_s: float = 3.0
    """How long each predicted heading rate is held [s] (horizon N x step_s)."""
    k_safety: float = 10.0
    """k1 of Eq 22."""
    k_heading: float = 2.0
    """k2 of Eq 23."""
    k_target: float = 1.0
    """k3 of Eq 25."""
    k_area: float = 1.0
    """k5 of Eq 27/29 (k4 of Eq 26 is constant at a fixed speed and left out)."""
    trap_strategy: str = "route"
    """How traps are got out of: 'route' (beyond the paper: whenever the remembered map blocks
    the way and the rules' point is off the route over it, the route's farthest visible
    point) or 'paper' (Sec 4.5.2: follow the wall, then go back along the memory D)."""
    route_cell: float = 10.0
    """Cell of the route strategy's occupancy grid [m]."""
    route_margin: float = 10.0
    """Cells within D_s + route_margin of a return cost route_margin_cost times a free one,
    and the route's guidance point is first looked for keeping D_s + route_margin [m]."""
    route_margin_cost: int = 3
    """Step cost of a margin cell, in free cells."""
    route_edge_room: float | None = 50.0
    """Beyond the paper: with a geofence (``world.geofence_inside``), the route map knows
    the world's edge from the start and no route comes within geofence_inside +
    route_edge_room of the bounds [m] (50 m, 2 R_turn of the default vehicle: one led along
    a wall into the corner where it meets the edge can still turn round once the corner is
    seen). None: the edge is only what the geofence adds within sonar range, as a return."""
    route_lookahead: float = 120.0
    """The route's guidance point lies at most this far along it [m]."""
    route_step: float = 5.0
    """The route is searched for its farthest visible point every this many metres [m]."""
    route_agreement_deg: float = 45.0
    """The rules' point counts as on the route within this of the route point's bearing [deg]."""
    route_astern_deg: float | None = 30.0
    """Beyond the paper: a route that leaves the sonar fan and heads within this of dead
    astern (its first point 2 R_turn away) is turned to on the other side from its first
    step (a 45-degree grid move that falls either way) when that side's turning circle
    keeps D_s + safety_margin from every remembered return and the step's side does not
    [deg]. None: always the route's side (unless that side's circle cannot keep the
    distance)."""
    safety_margin: float = 15.0
    """The safety cost (Eq 22) acts below D_s + safety_margin; nothing remembered that close
    means nothing is close [m]."""
    clear_margin: float = 10.0
    """The way is clear when nothing remembered is within D_s + clear_margin of it [m]."""
    clear_length: float = 120.0
    """How far ahead along the way to the target the clear check looks [m]."""
    solve_cell: float = 4.0
    """Remembered points are thinned to one per solve_cell x solve_cell for a solve [m]."""
    max_solve_points: int = 600
    """At most this many (the nearest) remembered points in a solve."""
    memory_horizon_s: float = 600.0
    """How long a remembered return is kept [s]."""
    side_hold_s: float = 15.0
    """A chosen avoidance side is kept this long unless the way clears [s]."""
    swap_side_hold_s: float = 30.0
    """After a stall, the other side is kept this long [s]."""
    edge_offset: float = 40.0
    """Guidance points are placed this far beyond an obstacle's edge [m] (D_s + margin)."""
    gamma_c: float = 0.5
    """Attenuation factor of the gap selection (Eq 52)."""
    gap_overshoot: float = 20.0
    """The path through a gap is aimed this far beyond the gap's point [m]."""
    gap_margin: float = 2.0
    """Threading a gap, predicted points keep half its width less this [m] (constraint b)."""
    goal_hold_s: float = 8.0
    """A guidance point is kept this long while it stays ahead, so the rules do not flip
    between sides or gaps from one scan to the next [s]."""
    hold_max_bearing_deg: float = 100.0
    """A held guidance point is dropped once it is more than this off the heading [deg]."""
    hold_reached: float = 15.0
    """A held guidance point is dropped once the AUV is this close to it [m]."""
    follow_distance: float = 40.0
    """Distance held from a vortex wall while following it (Eq 47) [m]; breadcrumbs of the way
    back are at least this far ahead."""
    follow_min_ahead: float = 10.0
    """The Eq 47 guidance segment is used only if it reaches this far ahead [m]."""
    follow_sweep_deg: float = 5.0
    """Step of the sweep for a clear direction when the wall segment is not clear [deg]."""
    follow_after_s: float = 60.0
    """Avoiding this long without getting nearer the target: try the other side [s]."""
    progress_step: float = 10.0
    """Getting this much nearer the target than ever before counts as progress [m]."""
    hemmed_fraction: float = 0.6
    """A share of blocked directions within hemmed_radius at least this means a trap (vortex)."""
    hemmed_radius: float = 100.0
    """Radius of the hemmed-in test over the returns near enough for a solve [m]."""
    direction_bins: int = 36
    """Directions the hemmed-in and walled-round tests divide the circle into."""
    trap_radius: float = 200.0
    """Remembered walls in a hemmed_fraction of the directions within this radius mean we
    are walled round: at a new target, the last one was in a trap, so go back the way we
    came (Sec 4.5.2); while going back, keep on until no longer walled round [m]."""
    exit_tolerance_deg: float = 15.0
    """Sec 4.5.2: a trap is left once the target is within this of the heading, way clear."""
    previous_plan_max_age_s: float = 3.0
    """Fallback 1 reuses the previous plan if it is at most this old [s]."""
    reuse_plan_s: float = 2.0
    """Between fresh solves at most this far apart, a plan is reused while it still keeps
    the safety distance from here and aims at the same guidance point (0: solve every
    replan) [s]."""
    reuse_goal_tolerance: float = 10.0
    """A plan counts as aiming at the same guidance point if that moved less than this [m]."""
    min_plan_speed: float = 0.5
    """The program predicts at the current speed, but at least this [m/s]."""
    clearance_relax: float = 1.0
    """Already closer than D_s, constraint (b) asks for the current clearance less this [m]."""
    emergency_turns: int = 9
    """Constant turns over [-bound, bound] tried by the emergency fallback."""
    emergency_reaction: bool = True
    """Beyond the paper (which replans every replan_period only): a scan with a return inside
    l_d when the last replan had none there is replanned at once, at that ping; and with a
    remembered return inside l_d the program may turn at the full rate of the current speed
    (the turning radius R_turn), not the avoidance speed's. False: the paper's behaviour."""
    emergency_rank: str = "longest_clear"
    """How the emergency fallback ranks its manoeuvres: ``longest_clear`` (beyond the paper)
    takes the one that keeps the distance for the most leading steps, the closest approach
    breaking ties, so that in clutter where no plan stays clear over the whole horizon the
    AUV keeps the most replans to find a way; ``widest`` (the earlier reading of Rule 2's
    emergency turn) takes the one whose closest approach is the largest."""
    emergency_cruise_with_vessels: bool = True
    """Beyond the paper: with a MOVING track among the obstacles, the emergency turn's
    manoeuvres are also tried at the cruise speed (at its own turn-rate bound), and the one
    that ranks first, at either speed, is flown at its speed. A vessel catches up with an
    AUV that slows to the avoidance speed and turns beside it; against a static obstacle the
    radius is R_turn at any speed, so static worlds are not affected. False: the solve's
    speed only."""
    turn_steps: list[int] = dc.field(default_factory=lambda: [1, 2, 3, 5])
    """A hard turn for this many steps, then straight: manoeuvres tried as the program's
    starts and by the emergency fallback (each way) [steps of step_s]."""
    predict_current: bool = True
    """Predicted points are carried by the water velocity estimated from the navigation's
    velocity over ground (beyond the paper; false: the paper's still-water prediction). Only
    a scenario with a current has that estimate, so in still water either value gives the
    same episode. On tuning seeds 1-20 of simple, dense and vortex at 0.5 m/s it removed the
    one pass inside D_s - 1 m (vortex 3: 17.1 -> 35.3 m worst clearance) at a cost of 0.6-1.1 %
    of median path ratio (docs/results.md, Currents)."""
    current_model: str = "drift"
    """How a predicted current (``predict_current``) enters the prediction, both beyond the
    paper: 'drift' carries every predicted point by the water, h c (k + 1) after k + 1 steps,
    as if nothing steered the drift out; 'course' holds the planned headings as the course
    over ground, as the guidance flies a plan, the water changing only the speed along it
    (:func:`~pgoa_drake.planners.pgoa.prediction.ground_speed`). On the Nomoto plant at 0.5 m/s
    (tuning vortex seeds 1-60) 'course' reached 59 where 'drift' reached 54, but with closer
    passes (7.9 m against 15.7 m at worst), so 'drift' stays (docs/results.md, Currents)."""
    colreg: bool = False
    """Pass tracked vessels on the COLREG side (Rules 13-15; issue 14, beyond the paper): to
    starboard of one met head-on, astern of one crossing from starboard (the GIVE_WAY mode).
    Off: the side is chosen as for a static obstacle."""
    colreg_head_on_deg: float = COLREG_HEAD_ON_DEG
    """A vessel within this of dead ahead on a course within this of the reciprocal is met
    head-on [deg]."""
    colreg_offset: float = 20.0
    """The give-way point is the vessel's extent plus D_s plus this from it [m]."""
    colreg_course_std: float = 0.25
    """A track's course counts as known once its velocity's standard deviation is below this
    fraction of its speed."""
    colreg_hold_situation: bool = True
    """With ``colreg``: a vessel met head-on or crossing from starboard stays in that
    situation, for its track, until it is past (:func:`colreg.past`: abaft the beam of one
    met head-on, across the wake of one crossing; Rule 8(d), "until the other vessel is
    finally past and clear"). As the AUV turns to starboard to pass astern of a vessel
    crossing from starboard, that vessel draws ahead to port and would be judged crossing
    from port, with no side, at the next replan, and the mode flipped between GIVE_WAY and
    the ordinary avoidance. False: the situation is judged anew at every replan."""
    colreg_in_doubt: bool = True
    """With ``colreg``, Rule 14(c) ("in any doubt ... she shall assume that it does exist"):
    a track not yet MOVING that could be a vessel (``colreg_doubt_updates``,
    ``colreg_doubt_extent``), within ``colreg_head_on_deg`` of dead ahead and near the way
    to the target, is met as head-on, and passed to starboard, from the first ping that
    sees it. A vessel first seen 80 m ahead closes at up to 5.5 m/s, so the side must be
    chosen before the tracker can tell its course. False: such a track is a static obstacle
    until it is MOVING with a known course."""
    colreg_doubt_updates: int = 80
    """A track not yet MOVING is in doubt while it has fewer updates than this [pings]: 8 s
    at the 10 Hz ping, the tracker's longest free-space lag (a 2 m/s vessel met head-on was
    MOVING 3 s after it was first seen, its course known a second later)."""
    colreg_doubt_extent: float = 60.0
    """Only a track at most this large can be a vessel in doubt [m] (issue 14's vessels are
    5-60 m long)."""
    head_on_at_cruise: bool = True
    """With ``colreg``: while giving way to a vessel met head-on whose course is known, and no
    static return is within D_s + safety_margin, keep the cruise speed instead of slowing to
    the avoidance speed (issue 14, beyond the paper). The turning radius is R_turn at any
    speed, so slowing only slows the turn: a vessel 30 m long at 2 m/s first seen 76 m dead
    ahead is passed at 23.4 m at best turning away at 2 m/s, at 35.4 m at 3.5 m/s
    (``benchmarks/head_on_turn_bound.py``). Not for a track in doubt, which may be crossing:
    at cruise speed the AUV closes on it faster (vessel_traffic seed 23 collided). False: the
    avoidance speed, as for any obstacle."""
    overtake_at_cruise: bool = True
    """While a tracked vessel that comes within D_s + safety_margin of the AUV's way is ahead
    of its beam and going its way (:func:`colreg.same_way`: a vessel it overtakes, or has come
    to run beside), and no static return is that near, the plan and its guidance keep the
    cruise speed instead of slowing to the avoidance speed (issue 14, beyond the paper): at
    2 m/s a vessel at 1.9 m/s is followed, never passed. False: the avoidance speed, as for
    any obstacle."""
    same_way_bearing_deg: float = 180.0
    """How far off dead ahead [deg] a vessel going the AUV's way may be for
    ``overtake_at_cruise``: 180, anywhere, so that a vessel on the AUV's quarter as fast as
    its avoidance speed is left at the cruise speed instead of being run beside for ever
    (a vessel crossing at 2 m/s herded the AUV for 300 s); 112.5, only ahead of 22.5 deg
    abaft the beam (Rule 13's line)."""
    escape_check: bool = False
    """Beyond the paper, off by default: a plan must end where a full turning circle (R_turn,
    either side) keeps the distance constraint (b) asks for, so that the AUV does not commit
    to a pocket it cannot turn round in; if the solved plan does not, the cheapest manoeuvre
    that does is flown (fallback 4). On tuning seeds 1-10 of every kind it kept one more
    cluttered map above D_s but timed out in 3 spirals and a gap barrier whose 100 m
    corridors leave no room for that circle (docs/results.md)."""
    passage_band: bool = True
    """Beyond the paper: in ROUTE and GAP modes the Eq 22 safety band (which acts below
    D_s + safety_margin) reaches no further than the clearance the passage ahead offers (the
    route's least clearance within the horizon's reach, half a gap's width), so a passage
    narrower than 2 (D_s + safety_margin) = 80 m is threaded instead of circled before: there
    the full band costs every way in more than circling in open water, and the program
    orbits. False: the paper's fixed band."""
    arc_min_rate_fraction: float = 0.25
    """A first heading rate of at least this share of the bound is flown as an arc (Eq 45-46),
    a smaller one as LOS to the next predicted point (Eq 43-44)."""
    turn_lag_s: float | None = None
    """Time constant of a first-order lag between the commanded and the flown turn rate in
    the prediction, from the rate flown since the last replan (beyond the paper:
    :class:`~pgoa_drake.planners.pgoa.prediction.TurnLag`) [s]; 0: the paper's Eq 3, which
    turns at the commanded rate at once. None (the default): the vehicle model's own
    ``turn_lag_s`` (0 for the paper's kinematics, 3 s for the Nomoto model)."""

    BOUNDS: ClassVar[dict] = TrackOptions.BOUNDS | {
        "replan_period": lim.PERIOD, "solver": lim.OneOf(program.SOLVERS), "max_iterations": lim.count(1, 10_000),
        "horizon_steps": lim.count(1, 100), "step_s": lim.Range(0.01, 600.0, "s"),
        "k_safety": lim.WEIGHT, "k_heading": lim.WEIGHT, "k_target": lim.WEIGHT, "k_area": lim.WEIGHT,
        "trap_strategy": lim.OneOf(TRAP_STRATEGIES), "route_cell": lim.at_least(0.5, 1000.0, "m"),
        "route_margin": lim.MARGIN, "route_margin_cost": lim.count(1, 1000),
        "route_edge_room": lim.Maybe(lim.MARGIN),
        "route_lookahead": lim.positive(5000.0, "m"), "route_step": lim.at_least(0.5, 5000.0, "m"),
        "route_agreement_deg": lim.HALF_TURN, "route_astern_deg": lim.Maybe(lim.HALF_TURN),
        "safety_margin": lim.MARGIN, "clear_margin": lim.MARGIN,
        "clear_length": lim.MARGIN, "solve_cell": lim.at_least(0.1, 1000.0, "m"),
        "max_solve_points": lim.count(1, 10_000), "memory_horizon_s": lim.HOLD, "side_hold_s": lim.HOLD,
        "swap_side_hold_s": lim.HOLD, "edge_offset": lim.MARGIN, "gamma_c": lim.FRACTION,
        "gap_overshoot": lim.MARGIN, "gap_margin": lim.MARGIN, "goal_hold_s": lim.HOLD,
        "hold_max_bearing_deg": lim.HALF_TURN, "hold_reached": lim.MARGIN, "follow_distance": lim.DISTANCE,
        "follow_min_ahead": lim.MARGIN, "follow_sweep_deg": lim.at_least(0.1, 180.0, "deg"),
        "follow_after_s": lim.HOLD, "progress_step": lim.DISTANCE, "hemmed_fraction": lim.FRACTION,
        "hemmed_radius": lim.DISTANCE, "direction_bins": lim.count(4, 3600), "trap_radius": lim.DISTANCE,
        "exit_tolerance_deg": lim.HALF_TURN, "previous_plan_max_age_s": lim.HOLD, "reuse_plan_s": lim.HOLD,
        "reuse_goal_tolerance": lim.MARGIN, "min_plan_speed": lim.SPEED, "clearance_relax": lim.MARGIN,
        "emergency_turns": lim.count(1, 1000), "emergency_rank": lim.OneOf(EMERGENCY_RANKS),
        "emergency_cruise_with_vessels": lim.Flag(),
        "emergency_reaction": lim.Flag(), "turn_steps": lim.Items(lim.count(1, 100), 0, 20, "step counts"),
        "escape_check": lim.Flag(), "predict_current": lim.Flag(),
        "current_model": lim.OneOf(CURRENT_MODELS), "passage_band": lim.Flag(),
        "colreg": lim.Flag(), "colreg_head_on_deg": lim.HALF_TURN, "colreg_offset": lim.MARGIN,
        "colreg_course_std": lim.positive(10.0), "colreg_hold_situation": lim.Flag(), "colreg_in_doubt": lim.Flag(),
        "colreg_doubt_updates": lim.count(0, 1000), "colreg_doubt_extent": lim.DISTANCE, "head_on_at_cruise": lim.Flag(),
        "overtake_at_cruise": lim.Flag(), "same_way_bearing_deg": lim.Range(0.0, 180.0, "deg"),
        "arc_min_rate_fraction": lim.FRACTION, "turn_lag_s": lim.Maybe(lim.at_least(0.0, 600.0, "s"))}
    """Field bounds (:mod:`pgoa_drake.limits`): units as in each field's docstring."""

    def validate(self, scenario) -> None:
        """FieldError if the route strategy's grid over world.bounds has too many cells."""
        if self.trap_strategy == modes.ROUTE:
            lim.check_grid("route_cell", scenario.world.bounds, self.route_cell)


REUSED = -2
"""planner_diagnostics status of a replan that reused the previous solve (-1: nothing to avoid)."""


class Fallback:
    NONE, PREVIOUS_PLAN, RULE_POINT, EMERGENCY_TURN, ESCAPE_MANOEUVRE = 0, 1, 2, 3, 4
    """ESCAPE_MANOEUVRE: the solve succeeded but its plan ended with no room to turn round,
    so a manoeuvre that keeps that room was flown instead (``escape_check``)."""


@dc.dataclass(frozen=True)
class Decision:
    """What a mode's guidance function decided at one replan."""

    env: EnvironmentType
    goal: np.ndarray | None
    side: int
    first_turn_radius: float = math.inf
    """R_max on the chosen side (constraint (c)); inf for none."""
    min_distance: float = math.inf
    """Caps constraint (b) below D_s, e.g. to half a gap's width when threading it."""
    passage_clearance: float = math.inf
    """The clearance the way ahead offers [m]: with ``passage_band``, the Eq 22 band reaches
    no further (inf: the full band)."""


@dc.dataclass(frozen=True)
class Scene:
    """The raw inputs of one replan, as the guidance functions use them."""

    t: float
    pose: np.ndarray
    """(x, y, psi)."""
    target: np.ndarray
    near: np.ndarray
    """The remembered points that can matter this replan (:meth:`PgoaPlanner._relevant_points`)."""
    perception: object
    target_bearing: float
    """Bearing of the target relative to the heading [rad]."""
    distance: float
    """Distance to the target [m]."""
    movers: np.ndarray | None = None
    """(T, N, 3) the moving tracks' predicted centres and radii at the horizon's steps
    (:func:`pgoa_drake.tracking.tracker.predicted_movers`); None without any."""
    tracks: tuple = ()
    """The MOVING tracks `movers` predicts, in its order."""
    n_static: int = 0
    """`near[:n_static]` are remembered (static) returns; the rest, this scan's returns of
    the MOVING tracks."""
    in_doubt: tuple = ()
    """Tracks not yet MOVING that could be vessels (``colreg_in_doubt``)."""

    @property
    def pos(self) -> np.ndarray:
        return self.pose[:2]

    @functools.cached_property
    def nearest(self) -> float:
        """Distance to the nearest of `near` [m] (inf with none); computed once a replan."""
        return float(np.min(np.hypot(*(self.near - self.pos).T))) if len(self.near) else math.inf


class PgoaPlanner:
    needs_perception = True
    sees_tracks = True

    def __init__(self, config: PgoaPlannerConfig, scenario):
        lim.check_fields(config, "planner")   # a config built in code, not loaded: the same bounds
        self.config = config
        self.ctx = PlannerContext.of(scenario)
        self.bounds = tuple(scenario.world.bounds)
        self.auv = scenario.auv
        self.sonar = scenario.sonar
        self.perception_config = scenario.perception
        c, a, p = config, scenario.auv, scenario.perception
        self.weights = CostWeights(safety=c.k_safety, heading_change=c.k_heading, target=c.k_target,
                                   area=c.k_area, safety_distance=a.safety_distance,
                                   safety_margin=c.safety_margin, l_s=p.l_s, l_d=p.l_d, mu=p.mu)
        self._guide = {Mode.CRUISE: self._cruise, Mode.APPROACH: self._approach, Mode.AVOID: self._avoid,
                       Mode.GAP: self._gap, Mode.DETOUR: self._detour, Mode.FOLLOW_WALL: self._follow_wall,
                       Mode.BACKTRACK: self._backtrack, Mode.ROUTE: self._route, Mode.GIVE_WAY: self._give_way}

    def initial_memory(self) -> PgoaMemory:
        c = self.config
        route_map = None
        if c.trap_strategy == modes.ROUTE:
            route_map = RouteMap.empty(self.bounds, c.route_cell, self.auv.safety_distance, c.route_margin,
                                       c.route_margin_cost)
            if c.route_edge_room is not None and self.ctx.geofence_inside is not None:
                route_map = route_map.with_edge(self.ctx.geofence_inside + c.route_edge_room)
        return PgoaMemory(ObstacleMemory(horizon_s=c.memory_horizon_s), TrackMemory(), route_map=route_map)

    @property
    def check_period(self) -> float | None:
        """With the emergency reaction, every sonar ping is looked at (:meth:`urgent`)."""
        return self.sonar.ping_period if self.config.emergency_reaction else None

    def urgent(self, t, state, nearest_return: float, memory: PgoaMemory) -> bool:
        """The emergency reaction's trigger: a return inside l_d (Eq 35's emergency zone)
        while the last replan had none there."""
        l_d = self.perception_config.l_d
        return nearest_return < l_d <= memory.nearest_at_plan

    # -- the replan -------------------------------------------------------------------------
    def plan(self, t, state, perception, target, memory: PgoaMemory, tracks=None) -> PlanResult:
        pos, psi, u = np.asarray(state[:2], float), float(state[2]), float(state[3])
        movers = tracker.moving(tracks) if self.config.use_tracks else []
        # A moving track's returns are where it is now, not a wall: they join this replan's
        # points, not the memory.
        static, now = tracker.split_returns(scan_points(perception), movers, self.config.track_margin)
        returns = np.concatenate([static, self.ctx.fence(pos)])
        obstacles = memory.obstacles.updated(returns, t)
        mem = dc.replace(memory, obstacles=obstacles, track=memory.track.updated(pos, psi),
                         route_map=None if memory.route_map is None else memory.route_map.updated(returns))
        predicted = None
        if movers:
            c = self.config
            times = t + c.step_s * np.arange(1, c.horizon_steps + 1)
            predicted = tracker.predicted_movers(movers, tracks.t, times, c.track_sigma)
        relevant = self._relevant_points(obstacles, pos, u)
        scene = self.scene(t, np.array([pos[0], pos[1], psi]), target, np.concatenate([relevant, now]),
                           perception, predicted, movers, n_static=len(relevant), in_doubt=self._in_doubt(tracks))
        mem = dc.replace(mem, nearest_at_plan=scene.nearest, heading_at_plan=(float(t), psi))
        mode, obs, mem = self.step_mode(scene, mem)
        decision, mem = self.guide(mode, scene, obs, mem)
        n_obs = perception.n_obstacles
        if mode == Mode.CRUISE:
            g = guidance_vector.point(scene.target, pos, self.auv.cruise_speed)
            return PlanResult(g, self._unsolved(mem, g, t), status=-1, env_type=decision.env, n_obstacles=n_obs,
                              mode=int(mode))
        # No velocity over ground (a 4-entry state): still water, the paper's prediction exactly.
        drift = predicted_drift(state, self.config.predict_current)
        if drift is not None and self.config.current_model == "course":
            drift = HeldCourse(drift)
        speed = self.auv.cruise_speed if obs.overtaking or obs.head_on_at_cruise else self.auv.avoidance_speed
        return dc.replace(self._solve(t, scene.pose, u, scene.near, decision, mem, n_obs, drift, scene.movers, speed,
                                      memory.heading_at_plan), mode=int(mode))

    def _static_clear(self, scene: Scene) -> bool:
        """No static return within D_s + safety_margin of the AUV."""
        static = scene.near[:scene.n_static]
        return not len(static) or float(np.hypot(*(static - scene.pos).T).min()) >= \
            self.auv.safety_distance + self.config.safety_margin

    def _overtaking(self, scene: Scene, close: np.ndarray, static_clear: bool) -> bool:
        """With ``overtake_at_cruise``: whether a `close` vessel goes the AUV's way
        (:func:`colreg.same_way`), and no static return is within D_s + safety_margin
        (`static_clear`, :meth:`_static_clear`)."""
        if not self.config.overtake_at_cruise or not close.any() or not static_clear:
            return False
        return any(colreg.same_way(scene.pose, tr.position, tr.velocity, self.config.same_way_bearing_deg)
                   for tr, near in zip(scene.tracks, close) if near)

    def _vessels_close(self, scene: Scene) -> np.ndarray:
        """(M,) bool: which moving tracks' predicted positions come within D_s + safety_margin
        of the straight way to the target at cruise speed, step for step, over the horizon."""
        if scene.movers is None:
            return np.zeros(0, bool)
        c = self.config
        along = rules.unit(scene.pose[2] + scene.target_bearing)
        ahead = np.minimum(self.auv.cruise_speed * c.step_s * np.arange(1, c.horizon_steps + 1), scene.distance)
        points = scene.pos + ahead[:, None] * along
        gaps, _ = tracker.mover_gaps(points, scene.movers)
        return gaps.min(axis=1) < self.auv.safety_distance + c.safety_margin

    def _in_doubt(self, tracks) -> tuple:
        """The tracks of `tracks` (a TrackerState, or None) in doubt (``colreg_in_doubt``)."""
        c = self.config
        if not (c.colreg and c.colreg_in_doubt and c.use_tracks) or tracks is None:
            return ()
        return tuple(tr for tr in tracks.tracks if tr.cls != tracker.TrackClass.MOVING
                     and tr.hits < c.colreg_doubt_updates and tr.extent <= c.colreg_doubt_extent)

    def _course_known(self, tr) -> bool:
        """A young track's velocity can point anywhere: its course is known once the velocity's
        standard deviation is below ``colreg_course_std`` of its speed."""
        return math.sqrt(max(tr.P[2, 2], tr.P[3, 3])) <= self.config.colreg_course_std * float(np.hypot(*tr.velocity))

    @staticmethod
    def _way(scene: Scene) -> np.ndarray:
        """The pose on the way to the target. COLREG situations are judged against it, not the
        momentary heading: turning away from a vessel met head-on must not end the head-on
        situation."""
        return np.array([*scene.pos, scene.pose[2] + scene.target_bearing])

    def _situations(self, scene: Scene, close: np.ndarray, held: tuple) -> tuple:
        """With ``colreg`` and ``colreg_hold_situation``: (track id, Encounter) of each MOVING
        track in a situation the rules give a side for (head-on, crossing from starboard):
        those `held` from earlier replans, and those that close vessels whose course is known
        are in now, each until its vessel is past (:func:`colreg.past`); () otherwise."""
        c = self.config
        if not (c.colreg and c.colreg_hold_situation):
            return ()
        before, way, out = dict(held), self._way(scene), []
        for tr, near in zip(scene.tracks, close):
            kind = before.get(tr.id)
            if kind is None and near and self._course_known(tr):
                kind = colreg.encounter_of(way, tr.position, tr.velocity, c.colreg_head_on_deg)
            if kind in colreg.GIVE_WAY_SITUATIONS and not colreg.past(scene.pose, tr.position, tr.velocity, kind):
                out.append((tr.id, kind))
        return tuple(out)

    def _give_way_target(self, scene: Scene, close: np.ndarray, held: tuple = ()) -> tuple[np.ndarray | None, bool]:
        """With ``colreg``: the COLREG side's point of the nearest close vessel met head-on or
        crossing from starboard (:mod:`pgoa_drake.planners.pgoa.colreg`; in the situation
        `held` for its track, if any: :meth:`_situations`), or of the nearest track in doubt
        ahead on the way, met as head-on (``colreg_in_doubt``); and whether that vessel is met
        head-on with its course known. (None, False) without one."""
        c = self.config
        if not c.colreg:
            return None, False
        offset = self.auv.safety_distance + c.colreg_offset
        way, situation = self._way(scene), dict(held)
        candidates = []
        for tr in (tr for tr, near in zip(scene.tracks, close) if near):
            if tr.id in situation:
                candidates.append((tr, situation[tr.id], True))
            elif self._course_known(tr):
                candidates.append((tr, colreg.encounter_of(way, tr.position, tr.velocity, c.colreg_head_on_deg), True))
        if scene.in_doubt:
            reach = min(scene.distance, self.auv.cruise_speed * c.step_s * c.horizon_steps)
            end = scene.pos + reach * rules.unit(way[2])
            for tr in scene.in_doubt:
                ahead = abs(rules.bearing_of(tr.position, way)) <= math.radians(c.colreg_head_on_deg)
                on_way = rules.segment_clearance(tr.position[None], scene.pos, end) < \
                    tr.extent + self.auv.safety_distance + c.safety_margin
                if ahead and on_way:
                    candidates.append((tr, colreg.Encounter.HEAD_ON, False))
        best = None
        for tr, kind, known in candidates:
            point = colreg.give_way_point(way, tr.position, tr.velocity, kind, tr.extent + offset)
            d = float(np.hypot(*(tr.position - scene.pos)))
            if point is not None and (best is None or d < best[0]):
                best = (d, point, known and kind == colreg.Encounter.HEAD_ON)
        return (None, False) if best is None else best[1:]

    def _give_way(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """COLREG: steer for the give-way point; the program keeps the predicted distances."""
        return Decision(EnvironmentType.SIMPLE, obs.give_way_point, 0), mem

    @staticmethod
    def scene(t, pose, target, near, perception, movers=None, tracks=(), n_static=None, in_doubt=()) -> Scene:
        """A replan's inputs; `near` are the remembered points that matter (world frame), the
        first `n_static` of them static (all, unless given)."""
        pose, target = np.asarray(pose, float), np.asarray(target, float)
        near = np.asarray(near, float).reshape(-1, 2)
        return Scene(t, pose, target, near, perception, rules.bearing_of(target, pose),
                     float(np.hypot(*(target - pose[:2]))), movers, tuple(tracks),
                     len(near) if n_static is None else n_static, tuple(in_doubt))

    def guide(self, mode: Mode, scene: Scene, obs: Observation, mem: PgoaMemory) -> tuple[Decision, PgoaMemory]:
        """The guidance point of `mode` (its held point if it still holds), and the memory in that mode."""
        if mode == obs.held and mem.holds.goal is not None:   # held (a stall has dropped the point)
            h = mem.holds
            decision = Decision(EnvironmentType(h.goal_env), h.goal, h.side if scene.t < h.side_until else 0,
                                min_distance=h.goal_min_distance)
        else:
            decision, mem = self._guide[mode](scene, obs, mem)
        return decision, dc.replace(mem, mode=mode)

    def step_mode(self, scene: Scene, mem: PgoaMemory) -> tuple[Mode, Observation, PgoaMemory]:
        """Observe, take the transition of :func:`next_mode` and apply its actions to the
        memory (whose obstacles and track already hold this replan's scan and position)."""
        had_target = mem.progress.target != ()
        new_target = tuple(scene.target) != mem.progress.target
        if new_target:
            mem = dc.replace(mem, progress=Progress.start(scene.target, scene.distance))
        obs = self.observe(scene, mem, new_target, had_target)
        mode = next_mode(mem.mode, obs, self.config.trap_strategy)
        return mode, obs, dc.replace(self._transition_actions(scene, obs, mem, mode), situations=obs.situations)

    def _relevant_points(self, obstacles: ObstacleMemory, pos, u: float) -> np.ndarray:
        """The remembered points that can matter this replan: within the clear-check length or
        the predicted horizon's reach plus the safety band, thinned to one per solve_cell
        (a wall remembered at 2 m spacing costs the solver 4x more for nothing), at most
        max_solve_points, the nearest first."""
        c = self.config
        reach = max(c.clear_length, max(u, self.auv.avoidance_speed) * c.step_s * c.horizon_steps)
        near = obstacles.near(pos, reach + self.auv.safety_distance + c.safety_margin)
        if len(near) > 1:
            _, first = np.unique(cell_keys(near, c.solve_cell), return_index=True)
            near = near[np.sort(first)]
        if len(near) > c.max_solve_points:
            d2 = ((near - pos) ** 2).sum(axis=1)
            near = near[np.argpartition(d2, c.max_solve_points)[: c.max_solve_points]]
        return near

    # -- observation and transitions ----------------------------------------------------------
    def observe(self, scene: Scene, mem: PgoaMemory, new_target: bool, had_target: bool) -> Observation:
        """This replan's predicates (see :class:`~pgoa_drake.planners.pgoa.modes.Observation`)."""
        c, a = self.config, self.auv
        pos, near, t = scene.pos, scene.near, scene.t
        width = a.safety_distance + c.clear_margin
        blocked = rules.path_blocked(near, pos, scene.target, width, c.clear_length)
        if mem.route_map is not None:   # the remembered map may block the way beyond clear_length
            blocked = blocked or mem.route_map.segment_blocked(pos, scene.target)
        nearest = scene.nearest
        close = self._vessels_close(scene)
        situations = self._situations(scene, close, mem.situations)
        give_way_point, head_on = self._give_way_target(scene, close, situations)
        static_clear = self._static_clear(scene)
        # A target behind needs a U-turn whose circle reaches 2 R_turn aside.
        turn_room = abs(scene.target_bearing) <= 0.5 * math.pi or \
            nearest >= a.safety_distance + c.safety_margin + 2.0 * a.min_turn_radius
        trap = mem.trap
        walled_round = self._walled_round(pos, mem.obstacles)
        obs = dict(new_target=new_target, had_target=had_target, blocked=blocked,
                   blocked_near=rules.path_blocked(near, pos, scene.target, width, self.perception_config.l_s),
                   close=nearest < a.safety_distance + c.safety_margin, turn_room=turn_room,
                   vessel_close=bool(close.any()),
                   aligned=abs(scene.target_bearing) <= math.radians(c.exit_tolerance_deg),
                   hemmed=rules.blocked_bearing_fraction(near, pos, c.hemmed_radius, c.direction_bins)
                   >= c.hemmed_fraction,
                   walled_round=walled_round,
                   nearer_than_wall_start=scene.distance < trap.follow_start_distance,
                   trap_entry_is_start=trap.entry_index == 0,
                   stalled=mem.progress.stalled(t, scene.distance, blocked, c.progress_step, c.follow_after_s),
                   held=self._held_mode(scene, mem.holds))
        in_zone = [o for o in scene.perception.obstacles if o.nearest.distance <= self.perception_config.l_s]
        obs = Observation(**obs, back_at_trap_entry=trap.escape_index <= trap.entry_index,
                          trap_entry_is_here=len(mem.track) - 1 <= trap.entry_index,
                          n_in_zone=len(in_zone), gap=self._choose_gap(scene),
                          give_way_point=give_way_point, situations=situations,
                          overtaking=self._overtaking(scene, close, static_clear),
                          head_on_at_cruise=head_on and self.config.head_on_at_cruise and static_clear)
        if mem.route_map is None or not blocked:
            return obs
        found = self._route_point(scene, mem.route_map, nearest)
        if found is None:
            return obs
        point, passage = found
        rule = self._rule_point(scene, obs, mem)
        agree = (rule is not None and abs(wrap_angle(rules.bearing_of(rule, scene.pose) - rules.bearing_of(
            point, scene.pose))) <= math.radians(c.route_agreement_deg)
            and rules.segment_clearance(near, pos, rule) >= self._allowed_clearance(nearest))
        return dc.replace(obs, route_point=point, rules_on_route=bool(agree), route_clearance=passage)

    def _route_point(self, scene: Scene, route_map: RouteMap, nearest: float) -> tuple[np.ndarray, float] | None:
        """The farthest point of the route over the remembered map that lies in the sonar fan
        (so what is in the way has been seen) and that the AUV reaches in a straight line
        keeping D_s (or, already closer, its clearance less clearance_relax). If the route
        leaves the fan, the fan's edge at l_s on the side it turns to (as the paper's step 5
        does for an obstacle that fills the fan), or on the other side when the route side's
        turning circle would not keep the distance and the other's has more room, or when the
        route heads astern (``route_astern_deg``) and only the other side's circle keeps
        D_s + safety_margin. Returned with the route's passage clearance
        (:meth:`_passage_clearance`); None if there is no route."""
        c = self.config
        route = route_map.route(scene.pos, scene.target)
        if route is None:
            return None
        passage = self._passage_clearance(route, scene.near) if c.passage_band else math.inf
        fan = (scene.pose[2], 0.5 * self.sonar.fov, self.sonar.range)
        for clearance in (self.auv.safety_distance + c.route_margin, self._allowed_clearance(nearest)):
            seen = farthest_visible(route, scene.pos, scene.near, clearance, lookahead=c.route_lookahead,
                                    step=c.route_step, fan=fan)
            if seen is not None:
                return seen[0], passage
        points, _ = resample(route, c.route_step, c.route_lookahead)
        ahead = points[np.hypot(*(points - scene.pos).T) >= c.route_step][:1]
        side = LEFT if len(ahead) and rules.bearing_of(ahead[0], scene.pose) >= 0.0 else RIGHT
        # A route that leaves the fan needs a hard turn: towards the route's side if that
        # side's turning circle keeps the distance, else towards the side with more room
        # (in a pocket the route's side can be the one a turn cannot clear).
        left, right = prediction.turning_circle_clearances(scene.pos, scene.pose[2], self.auv.min_turn_radius,
                                                           scene.near)[0]
        room, other = (left, right) if side == LEFT else (right, left)
        # Where the route heads, from its first point a turn's diameter away (its first
        # steps are 45-degree grid moves). Astern, the other side is taken only when it
        # is clear of the safety band and the route's side is not: between two open (or
        # two close) circles the rooms' order flips with every few degrees of heading.
        away = points[np.hypot(*(points - scene.pos).T) >= 2.0 * self.auv.min_turn_radius][:1]
        astern = (c.route_astern_deg is not None and len(away) > 0 and abs(rules.bearing_of(away[0], scene.pose))
                  >= math.pi - math.radians(c.route_astern_deg))
        band = self.auv.safety_distance + c.safety_margin
        if (room < self._allowed_clearance(nearest) and other > room) or (astern and room < band <= other):
            side = -side
        return rules.fan_edge_point(scene.pose, side, self.sonar.fov, self.perception_config.l_s), passage

    def _passage_clearance(self, route: np.ndarray, near: np.ndarray) -> float:
        """The least clearance from the remembered points of the route's first horizon reach
        (u N step_s at the avoidance speed, plus D_s and the safety margin), leaving out its
        first cell (the AUV's own place, which the route starts from wherever it is)."""
        c, a = self.config, self.auv
        reach = a.avoidance_speed * c.step_s * c.horizon_steps + a.safety_distance + c.safety_margin
        points, at = resample(route, c.route_step, reach)
        d, _ = prediction.nearest_distances(points[at >= c.route_cell], near)
        return float(d.min()) if len(d) else math.inf

    def _allowed_clearance(self, nearest: float) -> float:
        """D_s, or, already closer, the current clearance less clearance_relax (constraint b)."""
        return max(0.0, min(self.auv.safety_distance, nearest - self.config.clearance_relax))

    def _rule_point(self, scene: Scene, obs: Observation, mem: PgoaMemory) -> np.ndarray | None:
        """The guidance point the rules would take this replan: the held one, the gap's, or
        Rule 1 / 2's past the nearest obstacle in the zones; None with only remembered ones."""
        held = modes.local_mode(obs, stalled=obs.stalled)
        if held == obs.held:
            return mem.holds.goal
        if held in (Mode.GAP, Mode.AVOID):
            return self._guide[held](scene, obs, mem)[0].goal
        return None

    def _transition_actions(self, scene: Scene, obs: Observation, mem: PgoaMemory, mode: Mode) -> PgoaMemory:
        """What this replan's transition does to the memory (``docs/pgoa_state_machine.md``):
        a way back starts at the newest breadcrumb; leaving a trap mode frees the side and
        restarts the progress clock; outside a trap the clock runs and a stall swaps the
        side; following a wall starts with the side that turns less and notes where in D
        the trap began."""
        c, t = self.config, scene.t
        before = mem.mode
        starting = starts_backtrack(before, obs)
        if starting:
            mem = dc.replace(mem, trap=dc.replace(mem.trap, escape_index=len(mem.track) - 1))
        if trap_mode(before, obs) is not None:
            return mem
        left_trap = starting or before in TRAP_MODES
        if left_trap:
            mem = dc.replace(mem, holds=dc.replace(mem.holds, side_until=-math.inf),
                             progress=Progress.start(scene.target, scene.distance))
        mem = dc.replace(mem, progress=mem.progress.updated(t, scene.distance, obs.blocked, c.progress_step))
        if mode == Mode.FOLLOW_WALL:
            side, _ = self._memory_side(scene, self.auv.safety_distance + c.clear_margin, 0)
            return dc.replace(mem, holds=mem.holds.without_goal(),
                              trap=dc.replace(mem.trap, follow_side=side, follow_start_distance=scene.distance,
                                              entry_index=len(mem.track) - 1))
        if obs.blocked and obs.stalled and not left_trap:
            # No progress this way round: try the other side for a while.
            h = mem.holds
            side = -h.side if h.side else RIGHT
            mem = dc.replace(mem, holds=dc.replace(h, side=side, side_until=t + c.swap_side_hold_s).without_goal(),
                             progress=dc.replace(mem.progress, avoid_since=t))
        return mem

    def _walled_round(self, pos, obstacles: ObstacleMemory) -> bool:
        c = self.config
        walls = obstacles.near(pos, c.trap_radius)
        return rules.blocked_bearing_fraction(walls, pos, c.trap_radius, c.direction_bins) >= c.hemmed_fraction

    def _held_mode(self, scene: Scene, h: Holds) -> Mode | None:
        """The mode whose guidance point is still held: recent, still ahead and not reached."""
        c = self.config
        if h.goal is None or scene.t >= h.goal_until:
            return None
        if (abs(rules.bearing_of(h.goal, scene.pose)) > math.radians(c.hold_max_bearing_deg)
                or np.hypot(*(h.goal - scene.pos)) < c.hold_reached):
            return None
        return h.goal_mode

    def _hold(self, t, mode: Mode, decision: Decision, holds: Holds) -> Holds:
        return dc.replace(holds, goal=np.asarray(decision.goal, float), goal_until=t + self.config.goal_hold_s,
                          goal_mode=mode, goal_env=int(decision.env), goal_min_distance=decision.min_distance)

    # -- one guidance function per mode ---------------------------------------------------------
    def _cruise(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Sec 4.4(1): straight at the target; every hold is dropped."""
        holds = dc.replace(mem.holds, side_until=-math.inf).without_goal()
        return Decision(EnvironmentType.NONE, None, 0), dc.replace(mem, holds=holds)

    def _approach(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Something close, but not in the way: keep heading for the target, safely."""
        return Decision(EnvironmentType.SIMPLE, scene.target, 0), mem

    def _gap(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Sec 4.5.3: aim beyond the chosen gap; constraint (b) asks for half its width."""
        c, gap = self.config, obs.gap
        through = gap.point + c.gap_overshoot * rules.unit(math.atan2(*(gap.point - scene.pos)[::-1]))
        half = 0.5 * gap.width if math.isfinite(gap.width) else math.inf
        decision = Decision(EnvironmentType.DENSE, through, 0, min_distance=half - c.gap_margin,
                            passage_clearance=half)
        return decision, dc.replace(mem, holds=self._hold(scene.t, Mode.GAP, decision, mem.holds))

    def _avoid(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Sec 4.5.1: Rule 1 / Rule 2 choose the side of the nearest obstacle in the zones
        (unless a side is held), and its guidance point lies past that edge (Eq 37-42) or at
        the fan's edge; a side the memory walls off gives way to the other."""
        a, pos = self.auv, scene.pos
        in_zone = [o for o in scene.perception.obstacles if o.nearest.distance <= self.perception_config.l_s]
        side = self._held_side(scene.t, mem.holds)
        ob = min(in_zone, key=lambda o: o.nearest.distance)
        chosen = bool(side)
        if not side:
            side = self._choose_side(ob, scene.pose, scene.target, scene.target_bearing)
        goal = self._simple_goal(ob, scene.pose, side)
        if not chosen and rules.segment_clearance(scene.near, pos, goal) < a.safety_distance:
            other = self._simple_goal(ob, scene.pose, -side)   # the rule's side is walled off: the other
            if rules.segment_clearance(scene.near, pos, other) >= a.safety_distance:
                side, goal = -side, other
        r_side = ob.r_max_left if side == LEFT else ob.r_max_right
        env = EnvironmentType.DENSE if len(in_zone) >= 2 else EnvironmentType.SIMPLE
        return self._sided(scene, Mode.AVOID, Decision(env, goal, side, r_side), mem)

    def _detour(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Remembered obstacles block the way, none in the zones: round their least-turn side."""
        width = self.auv.safety_distance + self.config.clear_margin
        side, goal = self._memory_side(scene, width, self._held_side(scene.t, mem.holds))
        return self._sided(scene, Mode.DETOUR, Decision(EnvironmentType.SIMPLE, goal, side), mem)

    def _held_side(self, t, h: Holds) -> int:
        return h.side if (h.side and t < h.side_until) else 0

    def _sided(self, scene: Scene, mode: Mode, decision: Decision, mem: PgoaMemory):
        """Keep the side chosen (for side_hold_s from when it changed) and hold the point."""
        h, t, side = mem.holds, scene.t, decision.side
        holds = dc.replace(h, side=side, side_until=t + self.config.side_hold_s
                           if side != h.side or t >= h.side_until else h.side_until)
        return decision, dc.replace(mem, holds=self._hold(t, mode, decision, holds))

    def _route(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Beyond the paper: the farthest visible point of the route over the remembered map."""
        env = (EnvironmentType.VORTEX if obs.walled_round else
               EnvironmentType.DENSE if obs.n_in_zone >= 2 else EnvironmentType.SIMPLE)
        return Decision(env, obs.route_point, 0, passage_clearance=obs.route_clearance), mem

    def _follow_wall(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        side = mem.trap.follow_side
        return Decision(EnvironmentType.VORTEX, self._follow_goal(scene, side), side), mem

    def _backtrack(self, scene: Scene, obs: Observation, mem: PgoaMemory):
        """Sec 4.5.2: back along D. Back where the trap began but still walled round (the trap
        was noticed deep inside it): keep going back, as far as the mission's start."""
        trap = mem.trap
        if trap.escape_index <= trap.entry_index and trap.entry_index > 0 and obs.walled_round:
            trap = dc.replace(trap, entry_index=0)
        goal, index = self._breadcrumb(scene.pos, mem.track, trap)
        return Decision(EnvironmentType.VORTEX, goal, 0), dc.replace(mem, trap=dc.replace(trap, escape_index=index))

    # -- the rules' helpers -------------------------------------------------------------------
    def _choose_gap(self, scene: Scene):
        """Eq 48-53 over this scan's obstacles in the avoidance zones (Sec 4.5.3: two or more
        in view "that suit the range requirements for obstacle avoidance"), or None."""
        a, c = self.auv, self.config
        in_zone = [o for o in scene.perception.obstacles if o.nearest.distance <= self.perception_config.l_s]
        if len(in_zone) < 2:
            return None
        # Eq 51 never takes a gap under 4 l_o; Sec 4.4(2) asks for the safety distance on
        # both sides (constraint (b) then keeps D_s through the gap).
        min_width = max(4.0 * a.length, 2.0 * (a.safety_distance + c.gap_margin))
        return rules.choose_gap(rules.gap_candidates(in_zone, scene.pose, offset=c.edge_offset),
                                scene.target_bearing, a.length, c.gamma_c, 0.5 * self.sonar.fov, min_width)

    def _simple_goal(self, ob, pose, side) -> np.ndarray:
        return rules.simple_guidance_point(ob, pose, side, offset=self.config.edge_offset, fov=self.sonar.fov,
                                           fan_distance=self.perception_config.l_s)[0]

    def _choose_side(self, ob, pose, target, target_bearing) -> int:
        """Rule 1 in the safe zone; Rule 2a (Eq 20-21) for a BO / UBO in the emergency zone."""
        clearance = math.asin(min(1.0, (self.auv.safety_distance + self.config.clear_margin)
                                  / max(ob.nearest.distance, 1e-6)))
        lam_l, lam_r = rules.side_deviations(rules.bearing_of(ob.points[0], pose),
                                             rules.bearing_of(ob.points[-1], pose), target_bearing, clearance)
        if not rules.is_emergency(ob) or ob.obstacle_class in (rules.ObstacleClass.LB, rules.ObstacleClass.RBO):
            return rules.rule1_side(ob.obstacle_class, lam_l, lam_r)
        distance = float(np.hypot(*(np.asarray(target) - pose[:2])))
        return rules.rule2_side(distance, lam_l, lam_r, ob.r_max_right)

    def _memory_side(self, scene: Scene, width, side):
        """Remembered obstacles block the way but none is in view: pass them on the side that
        turns least from the target (Eq 20), aiming past their extreme tangent."""
        pos, near = scene.pos, scene.near
        to_target = math.atan2(*(np.asarray(scene.target) - pos)[::-1])
        d = near - pos
        dist = np.hypot(d[:, 0], d[:, 1])
        ahead = dist <= self.config.clear_length + width
        ang = wrap_angle(np.arctan2(d[ahead, 1], d[ahead, 0]) - to_target)
        spread = np.arcsin(np.minimum(1.0, width / np.maximum(dist[ahead], 1e-6)))
        left_way = float(np.max(ang + spread)) if ahead.any() else 0.0
        right_way = float(np.min(ang - spread)) if ahead.any() else 0.0
        if not side:
            side = LEFT if abs(left_way) <= abs(right_way) else RIGHT
        way = to_target + (left_way if side == LEFT else right_way)
        return side, pos + self.config.clear_length * rules.unit(way)

    def _follow_goal(self, scene: Scene, side) -> np.ndarray:
        """Vortex wall following. The wall (on the far side of the way round, i.e. on the
        right when passing obstacles on their left) is held at follow_distance: Eq 47 maps
        the seen wall to a guidance segment through that offset point; the goal is the
        segment's point furthest along the heading. If that segment is not clear, sweep from
        the wall side for the first clear direction (boundary following)."""
        c = self.config
        pos, psi, near, pose = scene.pos, scene.pose[2], scene.near, scene.pose
        wall_side = -side
        width = self.auv.safety_distance + c.clear_margin
        walls = [o for o in scene.perception.obstacles
                 if wall_side * rules.bearing_of(o.nearest.point, pose) >= 0.0]
        if walls:
            wall = min(walls, key=lambda o: o.nearest.distance)
            anchor = np.asarray(wall.nearest.point, float)
            away = pos - anchor
            p_v = anchor + c.follow_distance * away / max(float(np.hypot(*away)), 1e-6)
            segment = rules.mapped_guidance_segment(wall.boundary, anchor, p_v)
            ahead = (segment - pos) @ rules.unit(psi)
            goal = segment[int(np.argmax(ahead))]
            if ahead.max() > c.follow_min_ahead and rules.segment_clearance(near, pos, goal) >= width:
                return goal
        length = c.follow_distance + width
        steps = int(round(180.0 / c.follow_sweep_deg))
        for k in range(0, steps + 1):   # from the wall side round to the other side
            angle = psi + wall_side * math.radians(90.0 - c.follow_sweep_deg * k)
            end = pos + length * rules.unit(angle)
            if rules.segment_clearance(near, pos, end) >= width:
                return end
        return pos + length * rules.unit(psi - wall_side * math.pi / 2)

    def _breadcrumb(self, pos, track: TrackMemory, trap: TrapState) -> tuple[np.ndarray, int]:
        """Escape: the remembered position, walking back along D, at least follow_distance away."""
        positions = track.positions
        index = min(trap.escape_index, len(positions) - 1)
        while index > trap.entry_index and np.hypot(*(positions[index] - pos)) < self.config.follow_distance:
            index -= 1
        return positions[index], index

    # -- the predictive program and the fallbacks ---------------------------------------------
    def _turn_lag(self, t: float, psi: float, before: tuple, bound: float) -> prediction.TurnLag | None:
        """``turn_lag_s``'s lag from the rate flown since the replan `before` ((t, psi), or
        () at the first), within the rate `bound`; None without a lag."""
        c = self.config
        tau = self.auv.model.turn_lag_s if c.turn_lag_s is None else c.turn_lag_s
        if tau <= 0.0:
            return None
        rate = 0.0
        if before and 0.0 < t - before[0] <= 2.0 * c.replan_period:
            rate = float(wrap_angle(psi - before[1])) / (t - before[0])
        return prediction.TurnLag.of(tau, c.step_s, c.horizon_steps, min(max(rate, -bound), bound))

    def _solve(self, t, pose, u, near, decision: Decision, mem: PgoaMemory, n_obs, drift=None,
               movers=None, speed: float | None = None, before: tuple = ()) -> PlanResult:
        """The program towards `decision`'s point, flown at `speed` [m/s] (the avoidance
        speed unless given), or the fallbacks."""
        c, a = self.config, self.auv
        speed = a.avoidance_speed if speed is None else speed
        pos, psi = pose[:2], pose[2]
        speed_plan = max(u, c.min_plan_speed)
        dist = np.hypot(*(near - pos).T) if len(near) else np.zeros(0)
        current = float(dist.min()) if len(near) else math.inf
        # The plan is flown as arcs of its own radius, so in an emergency the rate bound of
        # the current speed (radius R_turn) is as flyable as the avoidance speed's (wider).
        emergency = c.emergency_reaction and current < self.perception_config.l_d
        bound = a.max_heading_rate(speed_plan if emergency else min(speed_plan, speed))
        # Only points the horizon can come within the safety band of take part in the solve;
        # the end's turning circle reaches 2 R_turn further.
        reach = speed_plan * c.step_s * c.horizon_steps + a.safety_distance + c.safety_margin
        wide = near[dist <= reach + 2.0 * a.min_turn_radius] if c.escape_check else None
        near = near[dist <= reach]
        first_turn = (speed_plan / decision.first_turn_radius
                      if decision.side and 0 < decision.first_turn_radius < math.inf else 0.0)
        weights = self.weights
        if c.passage_band and decision.passage_clearance < a.safety_distance + c.safety_margin:
            weights = dc.replace(weights, safety_margin=max(0.0, decision.passage_clearance - a.safety_distance))
        inputs = program.ProgramInput(
            position=pos, psi=psi, speed=speed_plan, step_s=c.step_s, goal=np.asarray(decision.goal, float),
            obstacles=near, rate_bound=bound, weights=weights,
            min_distance=max(0.0, min(a.safety_distance, current - c.clearance_relax, decision.min_distance)),
            first_turn=first_turn, first_turn_side=decision.side, drift=drift, movers=movers,
            lag=self._turn_lag(t, psi, before, a.max_heading_rate(u)))
        cache = mem.cache
        if (c.reuse_plan_s > 0 and cache.rates is not None and cache.solve_goal is not None
                and t - cache.solve_time < c.reuse_plan_s - 1e-6
                and np.hypot(*(inputs.goal - cache.solve_goal)) < c.reuse_goal_tolerance
                and program.clearance(cache.rates, inputs) >= inputs.min_distance):
            return PlanResult(cache.guidance, mem, status=REUSED, env_type=decision.env, n_obstacles=n_obs)
        n = c.horizon_steps
        guesses = program.manoeuvres(n, bound, c.turn_steps)
        if cache.rates is not None and len(cache.rates) == n:
            guesses.insert(0, np.asarray(cache.rates))
        try:
            result = program.solve(inputs, guesses, solver=c.solver, max_iterations=c.max_iterations)
        except (RuntimeError, ValueError):   # a solver that throws is a failure, not a crash
            result = None
        if result is not None and result.status < 2:
            rates, fallback = result.rates, Fallback.NONE
            if c.escape_check:
                rates, fallback = self._with_room_to_turn(rates, guesses, inputs, wide)
            ro = rollout(inputs.flown(rates), pos, psi, speed_plan, c.step_s, drift)
            g = self._follow_rates(pos, psi, speed_plan, rates, ro.points, decision.goal, bound, speed)
            mem = dc.replace(mem, cache=SolveCache(rates, g, t, t, inputs.goal))
            return PlanResult(g, mem, status=result.status, fallback=fallback, env_type=decision.env,
                              n_obstacles=n_obs, predicted=ro.points)
        return self._fallback(t, pose, speed_plan, bound, near, inputs, decision, mem, n_obs, speed)

    def _with_room_to_turn(self, rates, guesses, inputs, wide) -> tuple[np.ndarray, int]:
        """`rates` if its plan ends with room to turn round keeping the distance (checked
        against `wide`, the remembered points the end's circle can reach); else the cheapest
        of the manoeuvres that keep the distance over the horizon and at their end; else
        `rates` after all (nothing is better)."""
        p = inputs
        needed = p.min_distance - program.FEASIBILITY_TOLERANCE
        radius = self.auv.min_turn_radius
        if prediction.escape_clearances(p.flown(rates), p.position, p.psi, p.speed, p.step_s, radius, wide,
                                        drift=p.drift)[0] >= needed:
            return rates, Fallback.NONE
        options = np.array(guesses)
        flown = p.flown(options)
        costs, clear = costs_and_clearances(flown, p.position, p.psi, p.speed, p.step_s, p.goal, p.obstacles,
                                            p.weights, p.drift, p.movers)
        room = prediction.escape_clearances(flown, p.position, p.psi, p.speed, p.step_s, radius, wide, drift=p.drift)
        ok = (clear >= needed) & (room >= needed)
        if not ok.any():
            return rates, Fallback.NONE
        return options[np.flatnonzero(ok)[np.argmin(costs[ok])]], Fallback.ESCAPE_MANOEUVRE

    def _fallback(self, t, pose, speed, bound, near, inputs, decision: Decision, mem: PgoaMemory, n_obs,
                  speed_cmd: float):
        """After a failed solve, in order: the previous plan if it is recent and still safe
        from here; the line of sight to the rule's guidance point if steering at it (within
        the turn-rate bound) keeps the safety distance over the horizon; and the emergency
        turn (Rule 2): of the manoeuvres (constant turns, a hard turn then straight), the one
        that keeps the most clearance. Each is flown at `speed_cmd` [m/s], the solve's."""
        c, a = self.config, self.auv
        pos, psi = pose[:2], pose[2]
        n = c.horizon_steps
        needed = inputs.min_distance - program.FEASIBILITY_TOLERANCE
        failed = dict(status=2, env_type=decision.env, n_obstacles=n_obs)
        cache = mem.cache
        if (cache.guidance is not None and cache.rates is not None
                and t - cache.guidance_time <= c.previous_plan_max_age_s
                and program.clearance(cache.rates, inputs) >= needed):
            return PlanResult(cache.guidance, mem, fallback=Fallback.PREVIOUS_PLAN, **failed)
        goal = decision.goal
        usable = goal is not None and np.all(np.isfinite(goal))
        if usable and program.clearance(rates_towards(goal, pos, psi, speed, c.step_s, n, bound), inputs) >= needed:
            g = guidance_vector.point(goal, pos, speed_cmd)
            return PlanResult(g, self._unsolved(mem, g, t), fallback=Fallback.RULE_POINT, **failed)
        speeds = [(speed, bound, speed_cmd)]   # (predicted at, rate bound, flown at)
        if c.emergency_cruise_with_vessels and inputs.movers is not None and speed_cmd < a.cruise_speed:
            speeds.append((a.cruise_speed, a.max_heading_rate(a.cruise_speed), a.cruise_speed))
        options, distances = [], []
        for u, rate_bound, u_cmd in speeds:
            turns = [np.full(n, r) for r in np.linspace(-rate_bound, rate_bound, c.emergency_turns)]
            turns += program.turns_then_straight(n, rate_bound, c.turn_steps)
            distances.append(prediction.predicted_distances(inputs.flown(np.array(turns)), pos, psi, u, c.step_s,
                                                            inputs.obstacles, inputs.drift, inputs.movers)[1])
            options += [(rates, u, rate_bound, u_cmd) for rates in turns]
        distances = np.concatenate(distances)
        best, speed, bound, speed_cmd = options[prediction.longest_clear(distances, needed)
                                                if c.emergency_rank == "longest_clear"
                                                else int(np.argmax(distances.min(axis=1)))]
        ro = rollout(inputs.flown(best), pos, psi, speed, c.step_s, inputs.drift)
        g = self._follow_rates(pos, psi, speed, best, ro.points, goal if usable else ro.points[-1], bound,
                               speed_cmd)
        return PlanResult(g, self._unsolved(mem, g, t), fallback=Fallback.EMERGENCY_TURN,
                          predicted=ro.points, **failed)

    @staticmethod
    def _unsolved(mem: PgoaMemory, guidance: np.ndarray, t: float) -> PgoaMemory:
        """The memory after a plan that solved nothing: its guidance, and no rates to reuse."""
        return dc.replace(mem, cache=dc.replace(mem.cache, rates=None, guidance=guidance, guidance_time=t))

    def _follow_rates(self, pos, psi, speed, rates, points, goal, bound, speed_cmd) -> np.ndarray:
        """Step 7 (Eq 45-46): a real first turn is followed as an arc of radius u / |r_0| about
        its centre; a nearly straight one as LOS to the second predicted point (step 6); both
        at `speed_cmd` [m/s]."""
        r0 = float(rates[0])
        if abs(r0) >= self.config.arc_min_rate_fraction * bound:
            radius = speed / abs(r0)
            side = 1 if r0 > 0 else -1
            centre = np.asarray(pos) + radius * rules.unit(psi + side * math.pi / 2)
            return guidance_vector.arc(centre, radius, side, goal, speed_cmd)
        return guidance_vector.point(points[min(1, len(points) - 1)], pos, speed_cmd)
