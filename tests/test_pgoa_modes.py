"""PGOA's state machine: every transition of next_mode from a hand-made observation
(the diagram is docs/pgoa_state_machine.md)."""

import dataclasses as dc

import numpy as np
import pytest

from pgoa_drake.planners.pgoa.modes import (LOCAL_MODES, TRAP_MODES, Mode, Observation, local_mode,
                                            next_mode, starts_backtrack, trap_mode)
from pgoa_drake.planners.pgoa.rules import GapCandidate

CLEAR = Observation(new_target=False, had_target=False, blocked=False, blocked_near=False, close=False,
                    vessel_close=False, turn_room=True, aligned=False, hemmed=False, walled_round=False,
                    nearer_than_wall_start=False, back_at_trap_entry=False, trap_entry_is_here=False,
                    trap_entry_is_start=False, stalled=False, held=None, n_in_zone=0, gap=None)
"""Open water: the way to the target is clear and nothing is near."""
BLOCKED = dc.replace(CLEAR, blocked=True, blocked_near=True)
GAP = GapCandidate(np.array([50.0, 0.0]), 40.0, 0.0, 50.0)


def obs(base=CLEAR, **changes) -> Observation:
    return dc.replace(base, **changes)


# -- the local choice (Sec 4.4-4.5) -------------------------------------------------------------
@pytest.mark.parametrize("o, mode", [
    (CLEAR, Mode.CRUISE),
    (obs(close=True), Mode.APPROACH),
    (obs(turn_room=False), Mode.APPROACH),
    (BLOCKED, Mode.DETOUR),
    (obs(BLOCKED, n_in_zone=1), Mode.AVOID),
    (obs(BLOCKED, n_in_zone=2, gap=GAP), Mode.GAP),
    (obs(BLOCKED, n_in_zone=2, gap=GAP, held=Mode.AVOID), Mode.AVOID),
    (obs(held=Mode.AVOID), Mode.CRUISE),
], ids=["clear", "close", "u_turn_needs_room", "only_remembered", "one_in_zone", "gap", "held_wins",
        "clear_beats_held"])
def test_local_choice(o, mode):
    for before in LOCAL_MODES:
        assert next_mode(before, o) == mode


def test_a_stall_drops_the_held_point():
    o = obs(BLOCKED, n_in_zone=1, gap=GAP, held=Mode.DETOUR, stalled=True)
    assert next_mode(Mode.DETOUR, o) == Mode.GAP
    assert local_mode(o, stalled=False) == Mode.DETOUR


# -- into a trap mode ----------------------------------------------------------------------------
def test_hemmed_in_with_the_way_blocked_follows_the_wall():
    assert next_mode(Mode.AVOID, obs(BLOCKED, hemmed=True, n_in_zone=1)) == Mode.FOLLOW_WALL
    assert next_mode(Mode.AVOID, obs(hemmed=True)) == Mode.CRUISE          # hemmed but the way is clear


@pytest.mark.parametrize("before, o, starts", [
    (Mode.FOLLOW_WALL, obs(BLOCKED, new_target=True), True),
    (Mode.AVOID, obs(BLOCKED, new_target=True, had_target=True, walled_round=True), True),
    (Mode.AVOID, obs(BLOCKED, new_target=True, walled_round=True), False),     # the mission's first target
    (Mode.AVOID, obs(BLOCKED, new_target=True, had_target=True), False),       # not walled round
    (Mode.FOLLOW_WALL, obs(BLOCKED, walled_round=True), False),                # same target
], ids=["target_found_following", "target_found_walled_round", "first_target", "open", "same_target"])
def test_a_new_target_in_a_trap_starts_the_way_back(before, o, starts):
    assert starts_backtrack(before, o) == starts
    assert (next_mode(before, o) == Mode.BACKTRACK) == starts


# -- out of a trap mode --------------------------------------------------------------------------
@pytest.mark.parametrize("o, stays", [
    (obs(BLOCKED, aligned=True, walled_round=True), True),                     # way blocked
    (obs(aligned=True, walled_round=True), False),                              # clear, target ahead
    (obs(walled_round=True), True),                                             # clear, behind, walled round
    (obs(), False),                                                             # clear, no longer walled round
    (obs(BLOCKED, back_at_trap_entry=True), False),                             # at the entry, open there
    (obs(BLOCKED, back_at_trap_entry=True, walled_round=True), True),           # at the entry, walled round
    (obs(BLOCKED, back_at_trap_entry=True, walled_round=True, trap_entry_is_start=True), False),
], ids=["blocked", "clear_ahead", "clear_behind_walled", "clear_open", "entry_open", "entry_walled",
        "mission_start"])
def test_the_way_back_ends_once_out(o, stays):
    assert (trap_mode(Mode.BACKTRACK, o) == Mode.BACKTRACK) == stays
    assert (next_mode(Mode.BACKTRACK, o) == Mode.BACKTRACK) == stays


def test_a_fresh_way_back_looks_at_the_newest_breadcrumb():
    start = obs(BLOCKED, new_target=True, had_target=True, walled_round=False)
    assert trap_mode(Mode.FOLLOW_WALL, obs(start, trap_entry_is_here=True)) is None       # began right here
    assert trap_mode(Mode.FOLLOW_WALL, obs(start, back_at_trap_entry=True)) == Mode.BACKTRACK


@pytest.mark.parametrize("o, stays", [
    (obs(BLOCKED, aligned=True), True),                                          # blocked within l_s
    (obs(BLOCKED, aligned=True, blocked_near=False), True),                      # farther than at the start
    (obs(BLOCKED, aligned=True, blocked_near=False, nearer_than_wall_start=True), False),
    (obs(aligned=True), False),                                                  # the whole way clear
    (obs(), True),                                                               # clear but target not ahead
], ids=["blocked", "near_clear_farther", "near_clear_nearer", "clear", "not_aligned"])
def test_the_wall_is_left_when_the_target_is_ahead_and_the_way_opens(o, stays):
    assert (next_mode(Mode.FOLLOW_WALL, o) == Mode.FOLLOW_WALL) == stays


def test_leaving_a_trap_mode_can_go_straight_back_to_the_wall():
    o = obs(BLOCKED, aligned=True, blocked_near=False, nearer_than_wall_start=True, hemmed=True)
    assert trap_mode(Mode.FOLLOW_WALL, o) is None and next_mode(Mode.FOLLOW_WALL, o) == Mode.FOLLOW_WALL


def test_a_stall_does_not_count_on_leaving_a_trap():
    o = obs(BLOCKED, aligned=True, back_at_trap_entry=True, stalled=True, n_in_zone=1, held=Mode.DETOUR)
    assert next_mode(Mode.BACKTRACK, o) == Mode.DETOUR                # the held point, not a fresh side
    assert next_mode(Mode.DETOUR, o) == Mode.AVOID


def test_every_mode_is_local_or_trap_and_unknown_strategies_are_refused():
    assert set(LOCAL_MODES) | set(TRAP_MODES) == set(Mode)
    with pytest.raises(ValueError, match="trap strategy"):
        next_mode(Mode.CRUISE, CLEAR, "wander")


# -- the route strategy ---------------------------------------------------------------------------
ROUTE_POINT = np.array([0.0, 100.0])


@pytest.mark.parametrize("o, mode", [
    (CLEAR, Mode.CRUISE),                                                         # clear: as the paper
    (obs(close=True, route_point=ROUTE_POINT), Mode.APPROACH),
    (obs(BLOCKED, route_point=ROUTE_POINT), Mode.ROUTE),                          # only remembered returns
    (obs(BLOCKED), Mode.DETOUR),                                                   # no route on the map
    (obs(BLOCKED, n_in_zone=1, route_point=ROUTE_POINT, rules_on_route=True), Mode.AVOID),
    (obs(BLOCKED, n_in_zone=1, route_point=ROUTE_POINT), Mode.ROUTE),             # the rule's side is off the route
    (obs(BLOCKED, n_in_zone=2, gap=GAP, route_point=ROUTE_POINT, rules_on_route=True), Mode.GAP),
    (obs(BLOCKED, n_in_zone=2, gap=GAP, route_point=ROUTE_POINT), Mode.ROUTE),
    (obs(BLOCKED, held=Mode.DETOUR, route_point=ROUTE_POINT, rules_on_route=True), Mode.ROUTE),
    (obs(BLOCKED, n_in_zone=1, hemmed=True, route_point=ROUTE_POINT, rules_on_route=True), Mode.AVOID),
], ids=["clear", "close", "remembered_only", "no_route", "rules_on_route", "rules_off_route", "gap_on_route",
        "gap_off_route", "held_detour", "hemmed_is_no_trap"])
def test_route_strategy(o, mode):
    for before in Mode:
        assert next_mode(before, o, "route") == mode


def test_the_route_strategy_never_enters_a_trap_mode():
    for o in (obs(BLOCKED, new_target=True, had_target=True, walled_round=True, route_point=ROUTE_POINT),
              obs(BLOCKED, hemmed=True, route_point=ROUTE_POINT)):
        assert trap_mode(Mode.FOLLOW_WALL, o, "route") is None
        assert next_mode(Mode.FOLLOW_WALL, o, "route") == Mode.ROUTE


def test_a_vessel_predicted_near_the_way_leaves_cruise_for_approach():
    for strategy in ("route", "paper"):
        assert next_mode(Mode.CRUISE, CLEAR, strategy) == Mode.CRUISE
        assert next_mode(Mode.CRUISE, dc.replace(CLEAR, vessel_close=True), strategy) == Mode.APPROACH
