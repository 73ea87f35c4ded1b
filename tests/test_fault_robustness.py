"""PGOA under sonar faults: what a faulty scan must not make it do (issue 12)."""

import dataclasses as dc

import numpy as np
from shapely.geometry import box

from pgoa_drake.sensing import sonar
from pgoa_drake.perception import perceive
from pgoa_drake.planners import make_planner
from pgoa_drake.planners.pgoa.modes import Mode
from pgoa_drake.planners.pgoa.planner import PgoaPlannerConfig
from pgoa_drake.experiments.scenario import Scenario, WorldConfig
from pgoa_drake.systems.return_confirmation import ReturnConfirmation
from pgoa_drake.world.obstacles import World

STATE = np.array([0.0, 0.0, 0.0, 2.0])
TARGET = np.array([500.0, 0.0])


def _scenario(**faults) -> Scenario:
    return Scenario(sonar=dc.replace(Scenario().sonar, noise_std_per_m=0.0, **faults),
                    world=WorldConfig([-1000.0, -1000.0, 1000.0, 1000.0]))


def _modes(scenario: Scenario, world: World, pings: int, ranges_of=None) -> set:
    """PGOA's mode at a replan on each of `pings` scans, after the confirmation over pings
    (a fresh memory each time; the first confirm_pings - 1 scans only fill its history)."""
    cfg = scenario.sonar
    offsets, draws = sonar.beam_offsets(cfg), sonar.FaultDraws(1, cfg)
    planner = make_planner(PgoaPlannerConfig(), scenario)
    confirm = ReturnConfirmation(cfg, scenario.perception)
    context = confirm.CreateDefaultContext()
    confirm.GetInputPort("ping_state").FixValue(context, STATE)
    modes = set()
    for k in range(pings):
        ranges, _ = sonar.scan_ping(world, STATE[:3], cfg, offsets, None, draws.ping(k))
        confirm.GetInputPort("ranges").FixValue(context, ranges if ranges_of is None else ranges_of(k, ranges))
        context.SetDiscreteState(confirm.EvalUniquePeriodicDiscreteUpdate(context))
        if k < scenario.perception.confirm_pings - 1:
            continue
        confirmed = confirm.GetOutputPort("ranges").Eval(context)
        result = planner.plan(0.0, STATE, perceive(confirmed, STATE[:3], cfg, scenario.perception), TARGET,
                              planner.initial_memory())
        modes.add(Mode(result.mode))
    return modes


def test_a_20_percent_dropout_on_a_wall_opens_no_gap_it_would_take():
    """A wall 60 m ahead across the whole fan, 20 % of its returns dropped, which breaks it
    into pieces: over 300 pings PGOA never takes a gap between them nor cruises on."""
    modes = _modes(_scenario(dropout_prob=0.2), World([box(60.0, -400.0, 70.0, 400.0)]), 300)
    assert not modes & {Mode.GAP, Mode.CRUISE}


def test_a_single_spurious_return_makes_no_obstacle():
    """Open water, one lone echo in every ping, each somewhere else, and once straight ahead
    at 50 m: PGOA cruises on at every replan."""
    rng = np.random.default_rng(5)

    def one_echo(k, ranges):
        out = np.zeros_like(ranges)
        if k == 10:
            out[40] = 50.0
        else:
            out[rng.integers(len(out))] = rng.uniform(1.0, 150.0)
        return out

    assert _modes(_scenario(), World([]), 30, one_echo) == {Mode.CRUISE}


def test_without_confirmation_the_echo_is_an_obstacle():
    """The same echo with confirm_pings = 1 (the paper: every return is an obstacle) makes
    PGOA leave CRUISE, so the test above is about the confirmation."""
    scenario = _scenario()
    scenario = dc.replace(scenario, perception=dc.replace(scenario.perception, confirm_pings=1))

    def echo_ahead(k, ranges):
        out = np.zeros_like(ranges)
        out[40] = 50.0
        return out

    assert Mode.CRUISE not in _modes(scenario, World([]), 1, echo_ahead)
