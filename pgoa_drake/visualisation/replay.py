"""An animated Meshcat replay of an episode, seen from above, written from its logs.

:func:`animate` puts an :class:`~pgoa_drake.experiments.simulation.Episode` on a Meshcat
(one of ``pydrake.geometry.StartMeshcat()`` in a notebook, or a headless one) as a
recording: obstacles as extruded polygons (moving ones moved with their logged poses), the
mission's targets, the AUV's hull (true size,
with a marker of R_turn length so that it can be found on a 2 km map) and its sonar fan, the
returns of each ping, the obstacle points remembered so far, the planner's predicted
trajectory and guidance point at each replan, and the path so far. :func:`write_html`
saves that recording as one self-contained HTML page (Meshcat's ``StaticHtml``: the viewer's
code is inlined, nothing is fetched) with a time slider, play and a time scale.

The replay is driven by the logs rather than by a LeafSystem in the Diagram: the Diagram
stays what the bench runs, the replay costs nothing unless asked for, and a finished
episode (a bench failure, say) can be replayed without simulating it again. What the
planner remembers is not logged; the replay shows the returns seen so far, which is what
the obstacle memory holds up to its thinning and its horizon.

A Meshcat recording animates transforms and properties, not geometry, so everything that
changes shape (returns, predicted trajectory, the path so far) is drawn once per
``frame_s`` as its own object and shown only over its own interval.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from pgoa_drake.experiments.signals import Guidance, log_view
from pgoa_drake.sensing import sonar
from pgoa_drake.visualisation.plotting import episode_extent

FRAME_S = 1.0
"""Default interval [s] of the replay's changing objects (returns, predicted path)."""
PATH_CHUNK_S = 5.0
"""The path so far grows in pieces of this many seconds, each shown once flown."""
MEMORY_CHUNK_S = 10.0
"""Remembered points are added in chunks of this many seconds of returns."""
KEYFRAME_S = 0.5
"""The vehicle's and the guidance point's pose is recorded every this many seconds of the
episode (the viewer interpolates between)."""
OBSTACLE_HEIGHT = 5.0
"""Height [m] the obstacles are extruded to."""
FPS = 10.0
"""Frames per second of the recording (of simulated time)."""
ROOT = "/pgoa"
"""Every object of the replay is under this Meshcat path."""


def _rgba(r, g, b, a=1.0):
    from pydrake.geometry import Rgba

    return Rgba(r, g, b, a)


def _xyz(points: np.ndarray, z: float) -> np.ndarray:
    """(3, n) Fortran-ordered vertices of (n, 2) points at height z, as Meshcat wants them."""
    p = np.asarray(points, float).reshape(-1, 2)
    return np.asfortranarray(np.vstack([p.T, np.full(len(p), z)]))


def prism(polygon: shapely.Polygon, height: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (3, V), faces (3, F)) of `polygon` extruded from 0 to `height`: its
    constrained Delaunay triangles on top and bottom and a quad (two triangles) per edge."""
    tris = shapely.constrained_delaunay_triangles(polygon)
    verts, faces = [], []
    for tri in getattr(tris, "geoms", []):
        corners = np.asarray(tri.exterior.coords)[:3]
        for z in (0.0, height):
            base = len(verts)
            verts.extend((x, y, z) for x, y in corners)
            faces.append((base, base + 1, base + 2))
    ring = np.asarray(polygon.exterior.coords)[:-1]
    n = len(ring)
    base = len(verts)
    verts.extend((x, y, 0.0) for x, y in ring)
    verts.extend((x, y, height) for x, y in ring)
    for i in range(n):
        j = (i + 1) % n
        faces.append((base + i, base + j, base + n + j))
        faces.append((base + i, base + n + j, base + n + i))
    return np.asfortranarray(np.array(verts, float).T), np.asfortranarray(np.array(faces, np.int32).T)


def _fan(fov: float, reach: float, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A flat triangle fan (the sonar's field of view) in the AUV's frame."""
    angles = np.linspace(-0.5 * fov, 0.5 * fov, n)
    pts = np.vstack([[0.0, 0.0], np.column_stack([reach * np.cos(angles), reach * np.sin(angles)])])
    faces = np.array([(0, i, i + 1) for i in range(1, n)], np.int32).T
    return _xyz(pts, 0.5), np.asfortranarray(faces)


def _show_during(meshcat, path: str, start: float, end: float | None, speed: float) -> None:
    """Hidden before episode time `start` and from `end` on (None: to the end), in a
    recording `speed` times faster than the episode."""
    meshcat.SetProperty(path, "visible", False, 0.0)
    meshcat.SetProperty(path, "visible", True, max(start, 0.0) / speed)
    if end is not None:
        meshcat.SetProperty(path, "visible", False, end / speed)


def _point_cloud(points: np.ndarray, z: float):
    from pydrake.perception import PointCloud

    cloud = PointCloud(len(points))
    cloud.mutable_xyzs()[:] = _xyz(points, z)
    return cloud


def animate(episode, meshcat, *, frame_s: float = FRAME_S, speed: float = 1.0) -> None:
    """Record `episode` on `meshcat` (its scene is cleared first) and publish the recording,
    which plays `speed` times faster than the episode ran (Meshcat's controls can scale its
    time again)."""
    from pydrake.geometry import Box, Cylinder, Sphere
    from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

    if not (frame_s > 0.0 and math.isfinite(frame_s)):
        raise ValueError(f"frame_s must be > 0, got {frame_s}")
    if not (speed > 0.0 and math.isfinite(speed)):
        raise ValueError(f"speed must be > 0, got {speed}")
    sc, log = episode.scenario, episode.log
    t, state = log["t"], log["state"]
    meshcat.Delete()
    meshcat.DeleteRecording()
    # The square the --plot figure shows: the path, start and targets with a margin.
    xmin, ymin, xmax, ymax = episode_extent([episode])
    centre = np.array([0.5 * (xmin + xmax), 0.5 * (ymin + ymax)])
    half = 0.5 * max(xmax - xmin, ymax - ymin)
    # Drake's 2-D mode draws the x-z plane seen along +y; the scene goes under ROOT, turned so
    # that the world's y is Meshcat's z and the obstacles' height points at the camera.
    # The picture's limits are the world's own coordinates; a full ambient light shows every
    # face in its own colour, as a map.
    meshcat.Set2dRenderMode(RigidTransform([0.0, -1000.0, 0.0]), centre[0] - half, centre[0] + half,
                            centre[1] - half, centre[1] + half)
    meshcat.SetTransform(ROOT, RigidTransform(RotationMatrix.MakeXRotation(0.5 * math.pi), [0.0, 0.0, 0.0]))
    meshcat.SetProperty("/Lights/AmbientLight/<object>", "intensity", 1.0)
    for light in ("FillLight", "PointLightNegativeX", "PointLightPositiveX"):
        meshcat.SetProperty(f"/Lights/{light}/<object>", "intensity", 0.0)
    for i, polygon in enumerate(episode.world.polygons):
        verts, faces = prism(polygon, OBSTACLE_HEIGHT)
        meshcat.SetTriangleMesh(f"{ROOT}/obstacles/{i}", verts, faces, _rgba(0.55, 0.55, 0.6))
    for i, body in enumerate(episode.world.moving):   # in its own frame, moved with its logged pose
        verts, faces = prism(body.polygon, OBSTACLE_HEIGHT)
        meshcat.SetTriangleMesh(f"{ROOT}/moving/{i}", verts, faces, _rgba(0.6, 0.35, 0.15))
    for i, wp in enumerate(sc.mission):
        meshcat.SetObject(f"{ROOT}/targets/{i}", Cylinder(wp.radius, 1.0), _rgba(0.85, 0.1, 0.1, 0.8))
        meshcat.SetTransform(f"{ROOT}/targets/{i}", RigidTransform([*wp.position, 0.5]))
    auv = sc.auv
    meshcat.SetObject(f"{ROOT}/auv/hull", Box(auv.length, 0.25 * auv.length, 1.0), _rgba(1.0, 0.6, 0.0))
    marker = np.array([[auv.min_turn_radius, 0.0], [-0.4 * auv.min_turn_radius, 0.35 * auv.min_turn_radius],
                       [-0.4 * auv.min_turn_radius, -0.35 * auv.min_turn_radius]])
    meshcat.SetTriangleMesh(f"{ROOT}/auv/marker", _xyz(marker, 1.0), np.asfortranarray(np.array([[0], [1], [2]], np.int32)),
                            _rgba(1.0, 0.6, 0.0, 0.5))
    verts, faces = _fan(math.radians(sc.sonar.fov_deg), sc.sonar.range)
    meshcat.SetTriangleMesh(f"{ROOT}/auv/sonar_fan", verts, faces, _rgba(0.2, 0.6, 1.0, 0.15))
    meshcat.SetObject(f"{ROOT}/guidance", Sphere(max(3.0, half / 150.0)), _rgba(0.8, 0.0, 0.8))   # seen on the map

    offsets = sonar.beam_offsets(sc.sonar)
    guidance = log_view(Guidance, log, "guidance")
    frames = np.arange(0.0, t[-1] + 1e-9, frame_s)
    rows = np.minimum(np.searchsorted(t, frames), len(t) - 1)
    pred_t = log.get("predicted_path_t", np.zeros(0))
    pred = log.get("predicted_path", np.zeros((0, 0)))
    meshcat.StartRecording(frames_per_second=FPS, set_visualizations_while_recording=False)
    stride = max(1, int(round(KEYFRAME_S / auv.dt)))
    vessels = log["moving_obstacles"].reshape(len(t), -1, 3) if episode.world.moving else np.zeros((len(t), 0, 3))
    for k in [*range(0, len(t), stride), len(t) - 1]:   # the vehicle, the vessels and the guidance point
        x, y, psi = state[k, :3]
        meshcat.SetTransform(f"{ROOT}/auv", RigidTransform(RollPitchYaw(0.0, 0.0, psi), [x, y, 2.0]), t[k] / speed)
        for i, (vx, vy, vpsi) in enumerate(vessels[k]):
            meshcat.SetTransform(f"{ROOT}/moving/{i}", RigidTransform(RollPitchYaw(0.0, 0.0, vpsi), [vx, vy, 0.0]),
                                 t[k] / speed)
        meshcat.SetTransform(f"{ROOT}/guidance", RigidTransform([guidance.px[k], guidance.py[k], 3.0]),
                             t[k] / speed)
    memory_from = path_from = 0
    for f, (start, row) in enumerate(zip(frames, rows)):
        end = frames[f + 1] if f + 1 < len(frames) else None
        upto = rows[f + 1] if f + 1 < len(rows) else len(t)
        pts = sonar.beam_points(log["ranges"][row], log["ping_state"][row, :3], offsets)
        pts = pts[np.isfinite(pts[:, 0])]
        if len(pts):
            meshcat.SetObject(f"{ROOT}/returns/{f}", _point_cloud(pts, 4.0), 3.0, _rgba(1.0, 0.9, 0.0))
            _show_during(meshcat, f"{ROOT}/returns/{f}", start, end, speed)
        if end is None or end - frames[path_from] >= PATH_CHUNK_S - 1e-9:
            path = state[rows[path_from]:upto + 1, :2]
            if len(path) >= 2:
                meshcat.SetLine(f"{ROOT}/path/{path_from}", _xyz(path, 1.5), 2.0, _rgba(0.1, 0.3, 0.9))
                _show_during(meshcat, f"{ROOT}/path/{path_from}", end if end is not None else start, None, speed)
            path_from = f + 1
        j = np.searchsorted(pred_t, start, side="right") - 1
        if len(pred_t) and j >= 0:
            p = pred[j].reshape(-1, 2)
            p = p[np.isfinite(p[:, 0])]
            if len(p) >= 2:
                meshcat.SetLine(f"{ROOT}/predicted/{f}", _xyz(p, 2.5), 2.0, _rgba(1.0, 0.5, 0.1))
                _show_during(meshcat, f"{ROOT}/predicted/{f}", start, end, speed)
        if end is None or end - frames[memory_from] >= MEMORY_CHUNK_S - 1e-9:
            lo, hi = rows[memory_from], upto
            seen = [sonar.beam_points(log["ranges"][i], log["ping_state"][i, :3], offsets) for i in range(lo, hi)]
            seen = np.concatenate(seen) if seen else np.zeros((0, 2))
            seen = seen[np.isfinite(seen[:, 0])]
            if len(seen):
                seen = np.unique(np.round(seen / 2.0), axis=0) * 2.0     # the memory's 2 m thinning
                meshcat.SetObject(f"{ROOT}/memory/{memory_from}", _point_cloud(seen, 0.2), 2.0, _rgba(0.3, 0.3, 1.0, 0.6))
                _show_during(meshcat, f"{ROOT}/memory/{memory_from}", end if end is not None else start, None, speed)
            memory_from = f + 1
    meshcat.StopRecording()
    recording = meshcat.get_mutable_recording()
    recording.set_autoplay(True)                 # plays once and stays on the end
    recording.set_repetitions(1)
    recording.set_clamp_when_finished(True)
    meshcat.PublishRecording()


def write_html(episode, path_or_file, *, frame_s: float = FRAME_S, speed: float = 1.0, meshcat=None) -> int:
    """Write `episode`'s replay as one self-contained HTML page to a path or an open text
    file; returns its size in characters. A headless Meshcat is made unless one is given."""
    from pydrake.geometry import Meshcat

    own = meshcat is None
    meshcat = Meshcat() if own else meshcat
    animate(episode, meshcat, frame_s=frame_s, speed=speed)
    html = meshcat.StaticHtml()
    if hasattr(path_or_file, "write"):
        path_or_file.write(html)
    else:
        with open(path_or_file, "w", encoding="utf-8") as f:
            f.write(html)
    return len(html)
