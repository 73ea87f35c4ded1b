"""PGOA under sonar faults: what a faulty scan must not make it do (issue 12)."""

import dataclasses as dc

import numpy as np
import pytest
from shapely.geometry import box

from pgoa_drake import sonar
from pgoa_drake.perception import perceive
from pgoa_drake.planners import make_planner
from pgoa_drake.planners.pgoa.modes import Mode
from pgoa_drake.planners.pgoa.planner import PgoaPlannerConfig
from pgoa_drake.scenario import Scenario, WorldConfig
from pgoa_drake.world import World

STATE = np.array([0.0, 0.0, 0.0, 2.0])
TARGET = np.array([500.0, 0.0])


def _scenario(**faults) -> Scenario:
    return Scenario(sonar=dc.replace(Scenario().sonar, noise_std_per_m=0.0, **faults),
                    world=WorldConfig([-1000.0, -1000.0, 1000.0, 1000.0]))


def _modes(scenario: Scenario, world: World, pings: int, ranges_of=None) -> set:
    """PGOA's mode at a replan on each of `pings` scans (a fresh memory each time)."""
    cfg = scenario.sonar
    offsets, draws = sonar.beam_offsets(cfg), sonar.FaultDraws(1, cfg)
    planner = make_planner(PgoaPlannerConfig(), scenario)
    modes = set()
    for k in range(pings):
        ranges, _ = sonar.scan_ping(world, STATE[:3], cfg, offsets, None, draws.ping(k))
        ranges = ranges if ranges_of is None else ranges_of(ranges)
        result = planner.plan(0.0, STATE, perceive(ranges, STATE[:3], cfg, scenario.perception), TARGET,
                              planner.initial_memory())
        modes.add(Mode(result.mode))
    return modes


def test_a_20_percent_dropout_on_a_wall_opens_no_gap_it_would_take():
    """A wall 60 m ahead across the whole fan, 20 % of its returns dropped, which breaks it
    into pieces: over 300 pings PGOA never takes a gap between them nor cruises on."""
    modes = _modes(_scenario(dropout_prob=0.2), World([box(60.0, -400.0, 70.0, 400.0)]), 300)
    assert not modes & {Mode.GAP, Mode.CRUISE}


@pytest.mark.xfail(strict=True, reason="not yet: a lone return is an obstacle (no confirmation over pings); "
                   "1 % clutter defeats PGOA in the fault sweep (docs/results.md)")
def test_a_single_spurious_return_makes_no_obstacle():
    def one_echo(ranges):
        out = np.zeros_like(ranges)
        out[40] = 50.0            # one return straight ahead, 50 m off, in open water
        return out

    assert _modes(_scenario(), World([]), 1, one_echo) == {Mode.CRUISE}
