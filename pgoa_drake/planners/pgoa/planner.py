"""The PGOA planner (Sec 4): rules pick the environment type, the side and the guidance
point; the predictive program (Eq 28) turns it into a safe predicted trajectory; LOS and
arc guidance (Eq 43-46) follow it.

At each replan:

1. The current scan's returns join the world-frame :class:`ObstacleMemory`, and the
   position joins the track memory D (Sec 4.5.2).
2. If the straight way to the target is clear and nothing is close, move toward the target
   at cruise speed; no solve (Sec 4.4(1)).
3. Otherwise, at the avoidance speed (Sec 5): with two or more obstacles in the avoidance
   zones, pick a gap (dense, Eq 48-53); with one, apply Rule 1 / Rule 2 (Eq 20-21) and take
   its guidance point (simple, Eq 30-42); in a trap, follow the wall (vortex, Eq 47); once
   the target inside a trap is found, go back along the remembered way until the target
   lies within +-15 deg ahead and the way is clear (Sec 4.5.2).
4. Solve the program towards the guidance point; follow its first turn as an arc (Eq 45-46)
   or its predicted point as a line of sight (Eq 43-44). If the solve fails: the previous
   plan, then the rule-based guidance point, then an emergency turn (Rule 2), each counted.
"""

import dataclasses as dc
import math

import numpy as np

from pgoa_drake import guidance_vector
from pgoa_drake.immutable import Immutable
from pgoa_drake.obstacle_memory import ObstacleMemory, TrackMemory, cell_keys
from pgoa_drake.planners.base import EnvironmentType, PlanResult
from pgoa_drake.planners.pgoa import program, rules
from pgoa_drake.planners.pgoa.prediction import CostWeights, rollout
from pgoa_drake.planners.pgoa.rules import LEFT, RIGHT
from pgoa_drake.vehicle import wrap_angle


@dc.dataclass
class PgoaPlannerConfig:
    replan_period: float = 1.0
    """Seconds between replans (DESIGN.md sec 5: 0.5-1 Hz)."""
    solver: str = "snopt"
    """'snopt' or 'ipopt'."""
    max_iterations: int = 20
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
    safety_margin: float = 15.0
    """The safety cost (Eq 22) acts below D_s + safety_margin [m]."""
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
    edge_offset: float = 40.0
    """Guidance points are placed this far beyond an obstacle's edge [m] (D_s + margin)."""
    gamma_c: float = 0.5
    """Attenuation factor of the gap selection (Eq 52)."""
    goal_hold_s: float = 8.0
    """A guidance point is kept this long while it stays ahead, so the rules do not flip
    between sides or gaps from one scan to the next [s]."""
    follow_distance: float = 40.0
    """Distance held from a vortex wall while following it (Eq 47) [m]."""
    follow_after_s: float = 60.0
    """Avoiding this long without getting nearer the target: try the other side [s]."""
    hemmed_fraction: float = 0.6
    """A share of blocked directions within hemmed_radius at least this means a trap (vortex)."""
    hemmed_radius: float = 100.0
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


REUSED = -2
"""planner_diagnostics status of a replan that reused the previous solve (-1: nothing to avoid)."""


class Fallback:
    NONE, PREVIOUS_PLAN, RULE_POINT, EMERGENCY_TURN = 0, 1, 2, 3


class Mode:
    NORMAL, FOLLOW, ESCAPE = 0, 1, 2


@dc.dataclass(frozen=True, eq=False)
class PgoaMemory(Immutable):
    """Everything PGOA carries from one replan to the next; replaced, never modified."""

    obstacles: ObstacleMemory
    track: TrackMemory
    mode: int = Mode.NORMAL
    side: int = 0
    side_until: float = -math.inf
    avoid_since: float = math.nan
    best_distance: float = math.inf
    follow_side: int = 0
    follow_start_distance: float = math.inf
    entry_index: int = 0
    escape_index: int = 0
    target: tuple = ()
    goal: np.ndarray | None = None
    """The guidance point in use, kept until goal_until while it stays ahead (hysteresis)."""
    goal_until: float = -math.inf
    goal_env: int = EnvironmentType.NONE
    goal_min_distance: float = math.inf
    rates: np.ndarray | None = None
    guidance: np.ndarray | None = None
    guidance_time: float = -math.inf
    solve_time: float = -math.inf
    solve_goal: np.ndarray | None = None


@dc.dataclass(frozen=True)
class Decision:
    """What the rules decided at one replan."""

    env: EnvironmentType
    goal: np.ndarray | None
    side: int
    first_turn_radius: float = math.inf
    """R_max on the chosen side (constraint (c)); inf for none."""
    min_distance: float = math.inf
    """Caps constraint (b) below D_s, e.g. to half a gap's width when threading it."""


class PgoaPlanner:
    needs_perception = True

    def __init__(self, config: PgoaPlannerConfig, scenario):
        if config.solver not in program.SOLVERS:
            raise ValueError(f"planner.solver: must be one of {', '.join(program.SOLVERS)}, got '{config.solver}'")
        self.config = config
        self.auv = scenario.auv
        self.sonar = scenario.sonar
        self.perception_config = scenario.perception
        c, a, p = config, scenario.auv, scenario.perception
        self.weights = CostWeights(safety=c.k_safety, heading_change=c.k_heading, target=c.k_target,
                                   area=c.k_area, safety_distance=a.safety_distance,
                                   safety_margin=c.safety_margin, l_s=p.l_s, l_d=p.l_d, mu=p.mu)

    def initial_memory(self) -> PgoaMemory:
        return PgoaMemory(ObstacleMemory(horizon_s=self.config.memory_horizon_s), TrackMemory())

    # -- the replan -------------------------------------------------------------------------
    def plan(self, t, state, perception, ranges, target, memory: PgoaMemory) -> PlanResult:
        c, a = self.config, self.auv
        pos, psi, u = np.asarray(state[:2], float), float(state[2]), float(state[3])
        pose = np.array([pos[0], pos[1], psi])
        returns = [o.points for o in perception.obstacles]
        obstacles = memory.obstacles.updated(np.concatenate(returns) if returns else np.zeros((0, 2)), t)
        mem = dc.replace(memory, obstacles=obstacles, track=memory.track.updated(pos, psi))
        target = np.asarray(target, float)
        near = self._relevant_points(obstacles, pos, u)
        mem = self._update_mode(t, pos, psi, target, near, mem)
        decision, mem = self._decide(t, pose, target, near, perception, mem)
        n_obs = perception.n_obstacles
        if decision.env == EnvironmentType.NONE:
            g = guidance_vector.point(target, pos, a.cruise_speed)
            return PlanResult(g, dc.replace(mem, rates=None, guidance=g, guidance_time=t),
                              status=-1, env_type=decision.env, n_obstacles=n_obs)
        return self._solve(t, pose, u, near, decision, mem, n_obs)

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

    # -- modes: normal / follow the wall / escape along the remembered way (Sec 4.5.2) ------
    def _update_mode(self, t, pos, psi, target, near, mem: PgoaMemory) -> PgoaMemory:
        c = self.config
        width = self.auv.safety_distance + c.clear_margin
        blocked = rules.path_blocked(near, pos, target, width, c.clear_length)
        distance = float(np.hypot(*(target - pos)))
        target_bearing = float(wrap_angle(math.atan2(*(target - pos)[::-1]) - psi))
        aligned = abs(target_bearing) <= math.radians(c.exit_tolerance_deg)
        new_target = tuple(target) != mem.target
        if new_target:
            # The target in the trap is found: go back the way we came. Inside a trap entered
            # without ever feeling hemmed in (a wide spiral), the whole memory shows it.
            if mem.mode == Mode.FOLLOW or (mem.target and self._in_trap(pos, mem.obstacles)):
                mem = dc.replace(mem, mode=Mode.ESCAPE, escape_index=len(mem.track) - 1)
            mem = dc.replace(mem, target=tuple(target), best_distance=distance, avoid_since=math.nan)
        if mem.mode == Mode.ESCAPE:
            # Out once the way is clear and the target ahead, or the way is clear and we are
            # no longer walled round. Back where the trap began but still walled round (the
            # trap was noticed deep inside it): keep going back, as far as the mission's start.
            walled_round = self._in_trap(pos, mem.obstacles)
            out = not blocked and (aligned or not walled_round)
            if not out and mem.escape_index <= mem.entry_index:
                if mem.entry_index > 0 and walled_round:
                    mem = dc.replace(mem, entry_index=0)
                else:
                    out = True
            if out:
                mem = dc.replace(mem, mode=Mode.NORMAL, side_until=-math.inf, avoid_since=math.nan,
                                 best_distance=distance)
        clear_near = not rules.path_blocked(near, pos, target, width, self.perception_config.l_s)
        # Leave the wall when the target is ahead and either the whole way to it is clear, or
        # the next l_s is and it is nearer than where the following began (a trap entered
        # deep inside would otherwise never be left: it is never nearer than that again).
        if mem.mode == Mode.FOLLOW and aligned and (
                not blocked or (clear_near and distance < mem.follow_start_distance)):
            mem = dc.replace(mem, mode=Mode.NORMAL, side_until=-math.inf, avoid_since=math.nan,
                             best_distance=distance)
        if mem.mode == Mode.NORMAL:
            if not blocked:
                mem = dc.replace(mem, avoid_since=math.nan, best_distance=min(mem.best_distance, distance))
            else:
                if math.isnan(mem.avoid_since) or distance < mem.best_distance - 10.0:
                    mem = dc.replace(mem, avoid_since=t, best_distance=min(mem.best_distance, distance))
                hemmed = rules.blocked_bearing_fraction(near, pos, c.hemmed_radius) >= c.hemmed_fraction
                if hemmed:   # a trap (Sec 4.5.2): follow its wall, round the way that turns less (Eq 20)
                    side, _ = self._memory_side(np.array([pos[0], pos[1], psi]), target, near,
                                                self.auv.safety_distance + c.clear_margin, 0)
                    mem = dc.replace(mem, mode=Mode.FOLLOW, follow_side=side, follow_start_distance=distance,
                                     entry_index=len(mem.track) - 1, goal=None, goal_until=-math.inf)
                elif t - mem.avoid_since >= c.follow_after_s:
                    # No progress this way round: try the other side for a while.
                    side = -mem.side if mem.side else RIGHT
                    mem = dc.replace(mem, side=side, side_until=t + 2 * c.side_hold_s, avoid_since=t,
                                     goal=None, goal_until=-math.inf)
        return mem

    def _in_trap(self, pos, obstacles: ObstacleMemory) -> bool:
        c = self.config
        walls = obstacles.near(pos, c.trap_radius)
        return rules.blocked_bearing_fraction(walls, pos, c.trap_radius) >= c.hemmed_fraction

    def _decide(self, t, pose, target, near, perception, mem: PgoaMemory) -> tuple[Decision, PgoaMemory]:
        c, a = self.config, self.auv
        pos = pose[:2]
        if mem.mode == Mode.ESCAPE:
            goal, index = self._breadcrumb(pos, mem)
            return Decision(EnvironmentType.VORTEX, goal, 0), dc.replace(mem, escape_index=index)
        if mem.mode == Mode.FOLLOW:
            return Decision(EnvironmentType.VORTEX, self._follow_goal(pose, near, perception, mem.follow_side),
                            mem.follow_side), mem
        width = a.safety_distance + c.clear_margin
        blocked = rules.path_blocked(near, pos, target, width, c.clear_length)
        nearest = float(np.min(np.hypot(*(near - pos).T))) if len(near) else math.inf
        target_bearing = rules.bearing_of(target, pose)
        # A target behind needs a U-turn whose circle reaches 2 R_turn aside: only cruise
        # into it unsolved with nothing remembered that close.
        turn_room = abs(target_bearing) <= 0.5 * math.pi or \
            nearest >= a.safety_distance + c.safety_margin + 2.0 * a.min_turn_radius
        if not blocked and nearest >= a.safety_distance + c.safety_margin and turn_room:
            return Decision(EnvironmentType.NONE, None, 0), dc.replace(mem, side_until=-math.inf,
                                                                       goal=None, goal_until=-math.inf)
        if not blocked:   # something close, but not in the way: keep heading for the target, safely
            return Decision(EnvironmentType.SIMPLE, target, 0), mem
        held = self._held_goal(t, pose, mem)
        if held is not None:
            return held, mem
        in_zone = [o for o in perception.obstacles if o.nearest.distance <= self.perception_config.l_s]
        in_view = list(perception.obstacles)
        if len(in_view) >= 2:
            # Room for half the safety distance on each side plus the hull, or it is not a gap.
            min_width = max(4.0 * a.length, a.safety_distance + 2.0 * a.length)
            gap = rules.choose_gap(rules.gap_candidates(in_view, pose, offset=c.edge_offset), target_bearing,
                                   a.length, c.gamma_c, 0.5 * self.sonar.fov, min_width)
            if gap is not None:
                through = gap.point + 20.0 * rules.unit(math.atan2(*(gap.point - pos)[::-1]))
                decision = Decision(EnvironmentType.DENSE, through, 0,
                                    min_distance=0.5 * gap.width - 2.0 if math.isfinite(gap.width) else math.inf)
                return decision, self._hold(t, decision, mem)
        side = mem.side if (mem.side and t < mem.side_until) else 0
        if in_zone:
            ob = min(in_zone, key=lambda o: o.nearest.distance)
            chosen = bool(side)
            if not side:
                side = self._choose_side(ob, pose, target, target_bearing)
            goal = self._simple_goal(ob, pose, side)
            if not chosen and rules.segment_clearance(near, pos, goal) < a.safety_distance:
                other = self._simple_goal(ob, pose, -side)   # the rule's side is walled off: the other
                if rules.segment_clearance(near, pos, other) >= a.safety_distance:
                    side, goal = -side, other
            r_side = ob.r_max_left if side == LEFT else ob.r_max_right
            env = EnvironmentType.DENSE if len(in_zone) >= 2 else EnvironmentType.SIMPLE
            decision = Decision(env, goal, side, r_side)
        else:
            side, goal = self._memory_side(pose, target, near, width, side)
            decision = Decision(EnvironmentType.SIMPLE, goal, side)
        mem = dc.replace(mem, side=side, side_until=t + c.side_hold_s if side != mem.side
                         or t >= mem.side_until else mem.side_until)
        return decision, self._hold(t, decision, mem)

    def _simple_goal(self, ob, pose, side) -> np.ndarray:
        return rules.simple_guidance_point(ob, pose, side, offset=self.config.edge_offset, fov=self.sonar.fov,
                                           fan_distance=self.perception_config.l_s)[0]

    def _hold(self, t, decision: Decision, mem: PgoaMemory) -> PgoaMemory:
        return dc.replace(mem, goal=np.asarray(decision.goal, float), goal_until=t + self.config.goal_hold_s,
                          goal_env=int(decision.env), goal_min_distance=decision.min_distance)

    def _held_goal(self, t, pose, mem: PgoaMemory) -> Decision | None:
        """The previous guidance point, if it is recent, still ahead and not yet reached."""
        if mem.goal is None or t >= mem.goal_until:
            return None
        if abs(rules.bearing_of(mem.goal, pose)) > math.radians(100.0) or np.hypot(*(mem.goal - pose[:2])) < 15.0:
            return None
        return Decision(EnvironmentType(mem.goal_env), mem.goal, mem.side if t < mem.side_until else 0,
                        min_distance=mem.goal_min_distance)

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

    def _memory_side(self, pose, target, near, width, side):
        """Remembered obstacles block the way but none is in view: pass them on the side that
        turns least from the target (Eq 20), aiming past their extreme tangent."""
        pos = pose[:2]
        to_target = math.atan2(*(np.asarray(target) - pos)[::-1])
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

    def _follow_goal(self, pose, near, perception, side) -> np.ndarray:
        """Vortex wall following. The wall (on the far side of the way round, i.e. on the
        right when passing obstacles on their left) is held at follow_distance: Eq 47 maps
        the seen wall to a guidance segment through that offset point; the goal is the
        segment's point furthest along the heading. If that segment is not clear, sweep from
        the wall side for the first clear direction (boundary following)."""
        c = self.config
        pos, psi = pose[:2], pose[2]
        wall_side = -side
        width = self.auv.safety_distance + c.clear_margin
        walls = [o for o in perception.obstacles
                 if wall_side * rules.bearing_of(o.nearest.point, pose) >= 0.0]
        if walls:
            wall = min(walls, key=lambda o: o.nearest.distance)
            anchor = np.asarray(wall.nearest.point, float)
            away = pos - anchor
            p_v = anchor + c.follow_distance * away / max(float(np.hypot(*away)), 1e-6)
            segment = rules.mapped_guidance_segment(wall.boundary, anchor, p_v)
            ahead = (segment - pos) @ rules.unit(psi)
            goal = segment[int(np.argmax(ahead))]
            if ahead.max() > 10.0 and rules.segment_clearance(near, pos, goal) >= width:
                return goal
        length = c.follow_distance + width
        for k in range(0, 37):   # from the wall side round to the other side, 5 deg steps
            angle = psi + wall_side * math.radians(90.0 - 5.0 * k)
            end = pos + length * rules.unit(angle)
            if rules.segment_clearance(near, pos, end) >= width:
                return end
        return pos + length * rules.unit(psi - wall_side * math.pi / 2)

    def _breadcrumb(self, pos, mem: PgoaMemory) -> tuple[np.ndarray, int]:
        """Escape: the remembered position, walking back along D, at least follow_distance away."""
        track = mem.track.positions
        index = min(mem.escape_index, len(track) - 1)
        while index > mem.entry_index and np.hypot(*(track[index] - pos)) < self.config.follow_distance:
            index -= 1
        return track[index], index

    # -- the predictive program and the fallbacks ---------------------------------------------
    def _solve(self, t, pose, u, near, decision: Decision, mem: PgoaMemory, n_obs) -> PlanResult:
        c, a = self.config, self.auv
        pos, psi = pose[:2], pose[2]
        speed_plan = max(u, 0.5)
        bound = a.max_heading_rate(min(speed_plan, a.avoidance_speed))
        dist = np.hypot(*(near - pos).T) if len(near) else np.zeros(0)
        current = float(dist.min()) if len(near) else math.inf
        # Only points the horizon can come within the safety band of take part in the solve.
        near = near[dist <= speed_plan * c.step_s * c.horizon_steps + a.safety_distance + c.safety_margin]
        first_turn = (speed_plan / decision.first_turn_radius
                      if decision.side and 0 < decision.first_turn_radius < math.inf else 0.0)
        inputs = program.ProgramInput(
            position=pos, psi=psi, speed=speed_plan, step_s=c.step_s, goal=np.asarray(decision.goal, float),
            obstacles=near, rate_bound=bound, weights=self.weights,
            min_distance=max(0.0, min(a.safety_distance, current - 1.0, decision.min_distance)),
            first_turn=first_turn, first_turn_side=decision.side)
        if (c.reuse_plan_s > 0 and mem.rates is not None and mem.solve_goal is not None
                and t - mem.solve_time < c.reuse_plan_s - 1e-6
                and np.hypot(*(inputs.goal - mem.solve_goal)) < 10.0
                and program.clearance(mem.rates, inputs) >= inputs.min_distance):
            return PlanResult(mem.guidance, mem, status=REUSED, env_type=decision.env, n_obstacles=n_obs)
        n = c.horizon_steps
        guesses = [np.zeros(n), np.full(n, bound), np.full(n, -bound)]
        if mem.rates is not None and len(mem.rates) == n:
            guesses.insert(0, np.asarray(mem.rates))
        try:
            result = program.solve(inputs, guesses, solver=c.solver, max_iterations=c.max_iterations)
        except (RuntimeError, ValueError):   # a solver that throws is a failure, not a crash
            result = None
        if result is not None and result.status < 2:
            ro = rollout(result.rates, pos, psi, speed_plan, c.step_s)
            g = self._follow_rates(pos, psi, speed_plan, result.rates, ro.points, decision.goal, bound)
            mem = dc.replace(mem, rates=result.rates, guidance=g, guidance_time=t, solve_time=t,
                             solve_goal=inputs.goal)
            return PlanResult(g, mem, status=result.status, env_type=decision.env, n_obstacles=n_obs,
                              predicted=ro.points)
        return self._fallback(t, pose, speed_plan, bound, near, inputs, decision, mem, n_obs)

    def _fallback(self, t, pose, speed, bound, near, inputs, decision: Decision, mem: PgoaMemory, n_obs):
        """After a failed solve, in order: the previous plan if it is recent and still safe
        from here, the rule-based guidance point if the straight way to it is clear, and the
        emergency turn (Rule 2): the constant turn that keeps the most clearance."""
        c, a = self.config, self.auv
        pos, psi = pose[:2], pose[2]
        needed = inputs.min_distance - program.FEASIBILITY_TOLERANCE
        failed = dict(status=2, env_type=decision.env, n_obstacles=n_obs)
        if (mem.guidance is not None and mem.rates is not None and t - mem.guidance_time <= c.previous_plan_max_age_s
                and program.clearance(mem.rates, inputs) >= needed):
            return PlanResult(mem.guidance, mem, fallback=Fallback.PREVIOUS_PLAN, **failed)
        goal = decision.goal
        if (goal is not None and np.all(np.isfinite(goal))
                and rules.segment_clearance(near, pos, goal) >= a.safety_distance):
            g = guidance_vector.point(goal, pos, a.avoidance_speed)
            return PlanResult(g, dc.replace(mem, rates=None, guidance=g, guidance_time=t),
                              fallback=Fallback.RULE_POINT, **failed)
        turns = np.linspace(-bound, bound, 9)
        n = c.horizon_steps
        margins = [program.clearance(np.full(n, r), inputs) for r in turns]
        best = float(turns[int(np.argmax(margins))])
        ro = rollout(np.full(n, best), pos, psi, speed, c.step_s)
        g = self._follow_rates(pos, psi, speed, np.full(n, best), ro.points,
                               goal if goal is not None and np.all(np.isfinite(goal)) else ro.points[-1], bound)
        return PlanResult(g, dc.replace(mem, rates=None, guidance=g, guidance_time=t),
                          fallback=Fallback.EMERGENCY_TURN, predicted=ro.points, **failed)

    def _follow_rates(self, pos, psi, speed, rates, points, goal, bound) -> np.ndarray:
        """Step 7 (Eq 45-46): a real first turn is followed as an arc of radius u / |r_0| about
        its centre; a nearly straight one as LOS to the second predicted point (step 6)."""
        r0 = float(rates[0])
        speed_cmd = self.auv.avoidance_speed
        if abs(r0) >= 0.25 * bound:
            radius = speed / abs(r0)
            side = 1 if r0 > 0 else -1
            centre = np.asarray(pos) + radius * rules.unit(psi + side * math.pi / 2)
            return guidance_vector.arc(centre, radius, side, goal, speed_cmd)
        return guidance_vector.point(points[min(1, len(points) - 1)], pos, speed_cmd)
