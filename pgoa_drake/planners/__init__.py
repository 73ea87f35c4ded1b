"""Planners behind the common port contract, and their scenario configs.

Each planner has a config dataclass (chosen in YAML by tag, e.g.
``planner: !DirectPlannerConfig {}``; an untagged mapping is PGOA's) and a pure planner
object; its Drake wrapper is :class:`pgoa_drake.systems.planner_system.PlannerSystem`.
"""

from __future__ import annotations

import dataclasses as dc
from typing import Union

from pgoa_drake.planners.direct import DirectPlanner, DirectPlannerConfig
from pgoa_drake.planners.apf import ApfPlanner, ApfPlannerConfig
from pgoa_drake.planners.pso import PsoPlanner, PsoPlannerConfig
from pgoa_drake.planners.dwa import DwaPlanner, DwaPlannerConfig
from pgoa_drake.planners.pgoa.planner import PgoaPlanner, PgoaPlannerConfig
from pgoa_drake.planners.route import RoutePlanner, RoutePlannerConfig


@dc.dataclass(frozen=True)
class PlannerInfo:
    name: str
    config_type: type
    planner_type: type
    description: str
    settings: tuple = ()
    """(field, value) pairs that make this entry a variant of its config's defaults."""

    def matches(self, config) -> bool:
        """`config` is of this entry's type with its settings, and they are not the type's
        defaults (a default config is the plain entry's)."""
        defaults = self.config_type()
        return isinstance(config, self.config_type) and all(
            getattr(config, k) == v and getattr(defaults, k) != v for k, v in self.settings)


PLANNERS: dict[str, PlannerInfo] = {
    "pgoa": PlannerInfo("pgoa", PgoaPlannerConfig, PgoaPlanner,
                        "predictive guidance obstacle avoidance (the paper's algorithm, Sec 4), with "
                        "its default trap strategy"),
    "pgoa_route": PlannerInfo("pgoa_route", PgoaPlannerConfig, PgoaPlanner,
                              "PGOA with trap_strategy: route (a route over the remembered map "
                              "where the rules' point is off it)", (("trap_strategy", "route"),)),
    "pgoa_paper": PlannerInfo("pgoa_paper", PgoaPlannerConfig, PgoaPlanner,
                              "PGOA with trap_strategy: paper (Sec 4.5.2: wall following, then "
                              "back along the memory D)", (("trap_strategy", "paper"),)),
    "pgoa_no_tracks": PlannerInfo("pgoa_no_tracks", PgoaPlannerConfig, PgoaPlanner,
                                  "PGOA with use_tracks: false (every return static, as in the paper; "
                                  "the same as pgoa where nothing is tracked)", (("use_tracks", False),)),
    "pgoa_colreg": PlannerInfo("pgoa_colreg", PgoaPlannerConfig, PgoaPlanner,
                               "PGOA with colreg: true (give way on the COLREG side: to starboard "
                               "head-on, astern of a vessel crossing from starboard)", (("colreg", True),)),
    "direct": PlannerInfo("direct", DirectPlannerConfig, DirectPlanner,
                          "steers straight at the current target and ignores the sonar "
                          "(the no-avoidance reference)"),
    "apf": PlannerInfo("apf", ApfPlannerConfig, ApfPlanner,
                       "artificial potential field: attraction to the target, repulsion from "
                       "remembered sonar returns, followed as a desired heading"),
    "pso": PlannerInfo("pso", PsoPlannerConfig, PsoPlanner,
                       "particle swarm search for a temporary waypoint in the sonar sector "
                       "(Yan et al., Sensors 2019), followed by LOS"),
    "dwa": PlannerInfo("dwa", DwaPlannerConfig, DwaPlanner,
                       "dynamic window: best-scoring constant-speed arc over the reachable "
                       "heading rates (heading, clearance, speed)"),
    "dwa_no_tracks": PlannerInfo("dwa_no_tracks", DwaPlannerConfig, DwaPlanner,
                                 "DWA with use_tracks: false (every return static)", (("use_tracks", False),)),
    "route": PlannerInfo("route", RoutePlannerConfig, RoutePlanner,
                         "the route over the remembered map alone (A*, unknown water free), "
                         "followed by LOS: the reference for what map planning can do"),
}

# The first member is what an untagged `planner:` mapping reads as.
PlannerConfig = Union[PgoaPlannerConfig, DirectPlannerConfig, ApfPlannerConfig,
                      PsoPlannerConfig, DwaPlannerConfig, RoutePlannerConfig]


def planner_name(config) -> str:
    """The registry name of a planner config instance: a variant whose settings it has, else
    the plain entry of its type."""
    ordered = sorted(PLANNERS.values(), key=lambda info: -len(info.settings))
    for info in ordered:
        if info.matches(config):
            return info.name
    raise TypeError(f"unknown planner config {type(config).__name__}")


def default_planner_config(name: str):
    """A default config for the planner called `name`; ValueError lists the known names."""
    try:
        info = PLANNERS[name]
    except KeyError:
        raise ValueError(f"unknown planner '{name}' (known: {', '.join(PLANNERS)})") from None
    return info.config_type(**dict(info.settings))


def make_planner(config, scenario):
    """The pure planner object for a planner config.

    Every planner type is constructed as ``planner_type(config, scenario)``: the scenario
    gives the vehicle (``scenario.auv``), sonar, perception settings and ``scenario.seed``.
    """
    return PLANNERS[planner_name(config)].planner_type(config, scenario)
