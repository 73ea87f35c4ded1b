"""PGOA's decision layer as a state machine: the modes, what is observed at each replan, and
the one transition function (diagram and readings: ``docs/pgoa_state_machine.md``).

At each replan the planner builds one :class:`Observation` of named predicates from the
perception and its memory, then :func:`next_mode` maps (mode, observation, config) to the
mode of this replan. Each mode has one guidance function in
:class:`~pgoa_drake.planners.pgoa.planner.PgoaPlanner` that returns its guidance point.
Nothing here imports Drake.
"""

from __future__ import annotations

import dataclasses as dc
import enum

import numpy as np

from pgoa_drake.planners.pgoa.rules import GapCandidate


class Mode(enum.IntEnum):
    """What PGOA is doing; logged at every replan (``planner_diagnostics`` field ``mode``)."""

    CRUISE = 0
    """Sec 4.4(1): the way to the target is clear and nothing is close: straight at it at the
    cruise speed, nothing solved."""
    APPROACH = 1
    """The way is clear but something is close (or a U-turn needs room): the program is
    solved towards the target itself."""
    AVOID = 2
    """Sec 4.5.1: an obstacle in the avoidance zones blocks the way: Rule 1 / Rule 2 pick the
    side, Eq 37-42 the guidance point."""
    GAP = 3
    """Sec 4.5.3: two or more obstacles: through the gap Eq 48-53 pick."""
    DETOUR = 4
    """Remembered obstacles block the way but none is in the zones: round them on the side
    that turns less from the target (Eq 20 over the memory; a reading, see paper_map.md)."""
    FOLLOW_WALL = 5
    """Sec 4.5.2, Eq 47: hemmed in (a trap): follow its wall."""
    BACKTRACK = 6
    """Sec 4.5.2, memory D: the target inside a trap is found: go back the way we came."""
    ROUTE = 7
    """Beyond the paper (the ``route`` trap strategy): the remembered map blocks the way and
    the rules' point is off the route over it: the route's farthest visible point."""
    GIVE_WAY = 8
    """Beyond the paper (``colreg``, off by default): a tracked vessel met head-on or crossing
    from starboard is predicted near the way: pass it on the COLREG side, to starboard of
    it head-on, astern of it crossing (:mod:`pgoa_drake.planners.pgoa.colreg`)."""


LOCAL_MODES = (Mode.CRUISE, Mode.APPROACH, Mode.AVOID, Mode.GAP, Mode.DETOUR, Mode.ROUTE, Mode.GIVE_WAY)
"""The modes chosen afresh at every replan (no trap state)."""
TRAP_MODES = (Mode.FOLLOW_WALL, Mode.BACKTRACK)
"""The modes of the paper's trap handling (Sec 4.5.2), kept until their exit condition."""
HOLDABLE_MODES = (Mode.AVOID, Mode.GAP, Mode.DETOUR)
"""The modes whose guidance point is held for ``goal_hold_s`` (hysteresis)."""

PAPER = "paper"
ROUTE = "route"
TRAP_STRATEGIES = (ROUTE, PAPER)
"""``PgoaPlannerConfig.trap_strategy`` values: ``route`` follows a route over the remembered
map whenever the rules' point is off it (:mod:`pgoa_drake.planners.route_over_memory`);
``paper`` is Sec 4.5.2 (wall following, then back along the memory D)."""


@dc.dataclass(frozen=True)
class Observation:
    """Everything the transition function looks at, computed once per replan."""

    new_target: bool
    """The mission has moved on to a new target since the last replan."""
    had_target: bool
    """There was a target before this one (it is not the mission's first)."""
    blocked: bool
    """Sec 4.4(1): the next ``clear_length`` of the straight way to the target comes within
    D_s + ``clear_margin`` of a remembered return (route strategy: or the straight line to the
    target crosses the remembered map's blocked cells anywhere)."""
    blocked_near: bool
    """The same check over the next l_s only."""
    close: bool
    """A remembered return is within D_s + ``safety_margin``."""
    vessel_close: bool
    """A moving track's predicted position comes within D_s + ``safety_margin`` of the
    straight way to the target at cruise speed over the horizon (issue 14, beyond the paper;
    always false without tracking)."""
    turn_room: bool
    """The target is ahead, or there is room for the U-turn towards it (nothing remembered
    within D_s + ``safety_margin`` + 2 R_turn)."""
    aligned: bool
    """The target lies within ``exit_tolerance_deg`` of the heading (Sec 4.5.2)."""
    hemmed: bool
    """Remembered returns within ``hemmed_radius`` cover ``hemmed_fraction`` of the directions."""
    walled_round: bool
    """The same over the whole memory within ``trap_radius``."""
    nearer_than_wall_start: bool
    """Nearer the target than where the wall following began."""
    back_at_trap_entry: bool
    """The way back has come back to where the trap began (its breadcrumb in D is at or
    before the trap's entry)."""
    trap_entry_is_here: bool
    """The trap began where the AUV is now (the newest breadcrumb is at or before its entry)."""
    trap_entry_is_start: bool
    """That place is the start of the mission's track."""
    stalled: bool
    """The way has been blocked for ``follow_after_s`` without getting ``progress_step_m``
    nearer the target."""
    held: Mode | None
    """The mode whose guidance point is still held (recent, ahead, not reached), or None."""
    n_in_zone: int
    """Obstacles of this scan within l_s (the avoidance zones, Eq 35)."""
    gap: GapCandidate | None
    """The gap Eq 48-53 choose among the obstacles of this scan, if there is a usable one."""
    route_point: np.ndarray | None = None
    """Route strategy, way blocked: the farthest visible point of the route over the
    remembered map; None with no route (or the paper strategy)."""
    rules_on_route: bool = False
    """The point the rules would take (held, gap or Rule 1 / 2) lies within
    ``route_agreement_deg`` of the route point's bearing, and the straight way to it keeps
    the safety distance (constraint b's) from the remembered returns."""
    route_clearance: float = float("inf")
    """The route's least clearance from the remembered returns within the horizon's reach
    (its passage) [m]; inf with no route."""
    give_way_point: np.ndarray | None = None
    """With ``colreg``: the COLREG side's point of the nearest tracked vessel met head-on or
    crossing from starboard and predicted near the way, or of a track in doubt ahead on the
    way (Rule 14(c), ``colreg_in_doubt``); None otherwise."""
    situations: tuple = ()
    """With ``colreg`` and ``colreg_hold_situation``: (track id, Encounter) of the vessels in
    a situation the rules give a side for, held until each is past; carried in the memory."""
    head_on_at_cruise: bool = False
    """With ``colreg`` and ``head_on_at_cruise``: the give-way point is a vessel's met head-on
    whose course is known, and no static return is within D_s + ``safety_margin``. Sets the
    speed, not the mode."""
    overtaking: bool = False
    """With ``overtake_at_cruise``: a vessel predicted near the way goes the AUV's way
    (:func:`~pgoa_drake.planners.pgoa.colreg.same_way`) and no static return is within D_s +
    ``safety_margin``. Sets the speed, not the mode."""


def starts_backtrack(mode: Mode, obs: Observation) -> bool:
    """Sec 4.5.2: a new target found while following a wall, or while walled round (a trap
    entered without ever being hemmed in), starts the way back."""
    return obs.new_target and (mode == Mode.FOLLOW_WALL or (obs.had_target and obs.walled_round))


def trap_mode(mode: Mode, obs: Observation, strategy: str = PAPER) -> Mode | None:
    """The trap mode (Sec 4.5.2) this replan stays in, or None when the mode is chosen afresh.

    The way back ends once the way is clear and either the target is ahead or we are no
    longer walled round, or when it is back where the trap began, unless that is still
    walled round (then it goes on back to the mission's start). The wall is left once the
    target is ahead and either the whole way is clear, or the next l_s is and we are nearer
    than where the following began.
    """
    if strategy not in TRAP_STRATEGIES:
        raise ValueError(f"unknown trap strategy '{strategy}' (known: {', '.join(TRAP_STRATEGIES)})")
    if strategy == ROUTE:
        return None
    starting = starts_backtrack(mode, obs)
    if starting or mode == Mode.BACKTRACK:
        out = not obs.blocked and (obs.aligned or not obs.walled_round)
        if not out and (obs.trap_entry_is_here if starting else obs.back_at_trap_entry):
            out = obs.trap_entry_is_start or not obs.walled_round
        return None if out else Mode.BACKTRACK
    if mode == Mode.FOLLOW_WALL:
        leave = obs.aligned and (not obs.blocked or (not obs.blocked_near and obs.nearer_than_wall_start))
        return None if leave else Mode.FOLLOW_WALL
    return None


def next_mode(mode: Mode, obs: Observation, strategy: str = PAPER) -> Mode:
    """The mode of this replan, from the last replan's `mode` and this replan's observation.

    Route strategy: the local choice of :func:`local_mode`, unless the way is blocked, there
    is a route over the remembered map, and the rules' choice is not AVOID or GAP with its
    point on that route: then ROUTE. DETOUR is left for when there is no route.

    Paper strategy: a trap mode that holds (:func:`trap_mode`); else, hemmed in with the way
    blocked, follow the wall (Sec 4.5.2); else the local choice (a stall counts only outside
    a trap: leaving one restarts the progress clock).
    """
    if obs.give_way_point is not None:   # a vessel to give way to comes before the map's traps
        return Mode.GIVE_WAY
    kept = trap_mode(mode, obs, strategy)
    if kept is not None:
        return kept
    if strategy == ROUTE:
        local = local_mode(obs, stalled=obs.stalled)
        if not obs.blocked or obs.route_point is None:
            return local
        return local if local in (Mode.AVOID, Mode.GAP) and obs.rules_on_route else Mode.ROUTE
    if obs.blocked and obs.hemmed:
        return Mode.FOLLOW_WALL
    from_trap = mode in TRAP_MODES or starts_backtrack(mode, obs)
    return local_mode(obs, stalled=obs.stalled and not from_trap)


def local_mode(obs: Observation, *, stalled: bool = False) -> Mode:
    """Sec 4.4-4.5 outside a trap: clear -> CRUISE (or APPROACH if something is close, a
    vessel's predicted track comes close, or a U-turn needs room); blocked -> the held mode if its point still holds (not when
    `stalled`: then the other side is tried afresh), else GAP with a usable gap, AVOID with
    an obstacle in the zones, DETOUR with only remembered ones."""
    if not obs.blocked:
        return Mode.CRUISE if not obs.close and not obs.vessel_close and obs.turn_room else Mode.APPROACH
    if obs.held is not None and not stalled:
        return obs.held
    if obs.gap is not None:
        return Mode.GAP
    if obs.n_in_zone:
        return Mode.AVOID
    return Mode.DETOUR
