"""Moving obstacles: vessels and other vehicles whose polygon moves on a known schedule (issue 14).

Beyond the paper, whose closing section names dynamic obstacles as the next step. A
scenario's ``moving_obstacles:`` section lists :class:`MovingObstacle` entries: a polygon in
the obstacle's own frame (x along its heading, y to its port side) and one motion:

- :class:`ConstantVelocity`: a straight line at a constant speed;
- :class:`ConstantTurn`: a circle at a constant speed and turn rate;
- :class:`WaypointPath`: along a polyline at a constant speed, once (then it stops at the
  last point) or in a loop (back to the first point, and round again).

Every motion is a pure, vectorised function of time (:func:`poses`), so the sonar sees each
obstacle where it is at the ping, the collision check and the clearance use the true
geometry at each step, and the logs and figures can draw the obstacles' tracks. The world's
obstacles do not react to the AUV.

Pure numpy and shapely; no Drake.
"""

# No "from __future__ import annotations": yaml_load_typed reads the fields' types.
import dataclasses as dc
import math
from typing import ClassVar, Union

import numpy as np
import shapely

from pgoa_drake import limits as lim

SPEED = lim.at_least(0.0, lim.MAX_SPEED, "m/s")
TURN_RATE = lim.Range(-90.0, 90.0, "deg/s")
DEFAULT_HULL = [[-15.0, -4.0], [12.0, -4.0], [15.0, 0.0], [12.0, 4.0], [-15.0, 4.0]]
"""A 30 m x 8 m hull with a pointed bow along +x [m]."""


@dc.dataclass
class ConstantVelocity:
    """A straight line from ``position`` along ``heading_deg`` at ``speed``."""

    position: list[float] = dc.field(default_factory=lambda: [1000.0, 1000.0])
    """Where the obstacle's own origin is at t = 0 [m]."""
    heading_deg: float = 0.0
    """Heading, counter-clockwise from +x [deg]."""
    speed: float = 1.0
    """[m/s]; 0 holds the obstacle still."""

    BOUNDS: ClassVar[dict] = {"position": lim.POINT, "heading_deg": lim.ANGLE, "speed": SPEED}

    def poses(self, t: np.ndarray) -> np.ndarray:
        h = math.radians(self.heading_deg)
        s = self.speed * t
        return np.column_stack([self.position[0] + s * math.cos(h), self.position[1] + s * math.sin(h),
                                np.full(len(t), h)])


@dc.dataclass
class ConstantTurn:
    """A circle from ``position``, starting along ``heading_deg``, at ``speed`` and
    ``turn_rate_deg_s`` (positive: counter-clockwise, to port)."""

    position: list[float] = dc.field(default_factory=lambda: [1000.0, 1000.0])
    """Where the obstacle's own origin is at t = 0 [m]."""
    heading_deg: float = 0.0
    """Heading at t = 0, counter-clockwise from +x [deg]."""
    speed: float = 1.0
    """[m/s]."""
    turn_rate_deg_s: float = 1.0
    """[deg/s]; 0 is a straight line."""

    BOUNDS: ClassVar[dict] = {"position": lim.POINT, "heading_deg": lim.ANGLE, "speed": SPEED,
                              "turn_rate_deg_s": TURN_RATE}

    def poses(self, t: np.ndarray) -> np.ndarray:
        h0, w = math.radians(self.heading_deg), math.radians(self.turn_rate_deg_s)
        h = h0 + w * t
        if w == 0.0:
            return ConstantVelocity(self.position, self.heading_deg, self.speed).poses(t)
        r = self.speed / w
        return np.column_stack([self.position[0] + r * (np.sin(h) - math.sin(h0)),
                                self.position[1] - r * (np.cos(h) - math.cos(h0)), h])


@dc.dataclass
class WaypointPath:
    """Along ``points`` at ``speed``, heading along each leg: once, stopping at the last
    point, or in a ``loop`` back to the first and round again."""

    points: list[list[float]] = dc.field(default_factory=lambda: [[800.0, 1000.0], [1200.0, 1000.0]])
    """At least two points; the obstacle starts at the first [m]."""
    speed: float = 1.0
    """[m/s]."""
    loop: bool = False
    """Round and round (closing the last point to the first) rather than once."""

    BOUNDS: ClassVar[dict] = {"points": lim.Items(lim.POINT, 2, lim.MAX_WAYPOINTS, "[x, y] points"),
                              "speed": SPEED, "loop": lim.Flag()}

    def poses(self, t: np.ndarray) -> np.ndarray:
        p = np.asarray(self.points, float)
        if self.loop:
            p = np.vstack([p, p[:1]])
        leg = np.diff(p, axis=0)
        length = np.hypot(leg[:, 0], leg[:, 1])
        keep = length > 0.0
        leg, length = leg[keep], length[keep]
        if not len(leg):   # every point the same: it stays there
            return np.column_stack([np.full((len(t), 2), p[0]), np.zeros(len(t))])
        starts = np.concatenate([[0.0], np.cumsum(length)])
        s = self.speed * np.asarray(t, float)
        s = np.mod(s, starts[-1]) if self.loop else np.minimum(s, starts[-1])
        k = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(leg) - 1)
        origin = p[:-1][keep]
        xy = origin[k] + ((s - starts[k]) / length[k])[:, None] * leg[k]
        return np.column_stack([xy, np.arctan2(leg[k, 1], leg[k, 0])])


Motion = Union[ConstantVelocity, ConstantTurn, WaypointPath]


@dc.dataclass
class MovingObstacle:
    """A polygon that moves: ``shape`` in its own frame, carried by ``motion``."""

    shape: list[list[float]] = dc.field(default_factory=lambda: [list(v) for v in DEFAULT_HULL])
    """Vertices in the obstacle's own frame, x along its heading, y to port [m]; a simple
    polygon (vessels are 5-60 m)."""
    motion: Motion = dc.field(default_factory=ConstantVelocity)

    BOUNDS: ClassVar[dict] = {"shape": lim.Items(lim.POINT, 3, lim.MAX_POLYGON_VERTICES, "[x, y] vertices"),
                              "motion": lim.Nested()}


def poses(motion: Motion, t) -> np.ndarray:
    """(N, 3) x, y [m] and heading [rad] of a motion's origin at times `t` (N,) [s]."""
    return motion.poses(np.atleast_1d(np.asarray(t, float)))


def to_body(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """World `points` (N, 2) in the frames of `pose` (N, 3) or of one pose (3,)."""
    pose = np.asarray(pose, float)
    d = np.asarray(points, float) - pose[..., :2]
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def to_world(points: np.ndarray, pose) -> np.ndarray:
    """Body-frame `points` (K, 2) placed at one `pose` (3,)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    p = np.asarray(points, float)
    return np.column_stack([pose[0] + c * p[:, 0] - s * p[:, 1], pose[1] + s * p[:, 0] + c * p[:, 1]])


class MovingBody:
    """One moving obstacle's geometry: its body-frame polygon and edges, and its motion."""

    def __init__(self, shape, motion: Motion):
        self.motion = motion
        self.polygon = shapely.Polygon(np.asarray(shape, float))
        xy = np.asarray(self.polygon.exterior.coords)
        self.edge_start = xy[:-1]
        self.edge_vec = xy[1:] - xy[:-1]
        self.radius = float(np.hypot(*xy.T).max())
        """The farthest vertex from the body's origin [m]."""
        self.top_speed = float(motion.speed)   # every motion keeps one speed

    @staticmethod
    def of(spec: MovingObstacle) -> "MovingBody":
        return MovingBody(spec.shape, spec.motion)

    def poses(self, t) -> np.ndarray:
        return poses(self.motion, t)

    def polygon_at(self, t: float) -> shapely.Polygon:
        """The obstacle's world polygon at time `t` [s]."""
        return shapely.Polygon(to_world(np.asarray(self.polygon.exterior.coords)[:-1], self.poses(t)[0]))

    def distance(self, points: np.ndarray, t) -> np.ndarray:
        """Distance from each of `points` (N, 2) to the polygon at the matching time of `t`
        (N,) or at one time [m]; 0 inside."""
        pts = np.atleast_2d(np.asarray(points, float))
        times = np.broadcast_to(np.asarray(t, float), (len(pts),))
        body = to_body(pts, self.poses(times))
        return shapely.distance(shapely.points(body), self.polygon)
