"""The Meshcat replay (visualisation.replay) and `pgoa run --html`."""

from __future__ import annotations

import io
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import shapely

from pgoa_drake.cli import main
from pgoa_drake.experiments.scenario import load_scenario
from pgoa_drake.experiments.simulation import run_episode
from pgoa_drake.visualisation import replay


def test_a_prism_has_the_polygons_area_on_top_and_a_wall_per_edge():
    """An L of area 3 (three unit squares) extruded to 2 m: its top triangles add up to 3 m^2,
    and its six edges give 12 side triangles."""
    ell = shapely.Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
    verts, faces = replay.prism(ell, 2.0)
    assert verts.shape[0] == 3 and faces.shape[0] == 3 and faces.max() < verts.shape[1]
    tri = verts[:, faces].transpose(2, 1, 0)                     # (F, 3 corners, xyz)
    top = tri[(tri[:, :, 2] == 2.0).all(axis=1)]
    u, v = top[:, 1, :2] - top[:, 0, :2], top[:, 2, :2] - top[:, 0, :2]
    area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum()
    assert area == pytest.approx(3.0)
    sides = tri[~((tri[:, :, 2] == 2.0).all(axis=1) | (tri[:, :, 2] == 0.0).all(axis=1))]
    assert len(sides) == 12


@pytest.fixture(scope="module")
def short_episode():
    return run_episode(load_scenario("scenarios/paper_simple_convex.yaml"), duration=120.0)


def test_the_replay_holds_the_episode_and_its_page_is_self_contained(short_episode):
    from pydrake.geometry import Meshcat

    meshcat = Meshcat()
    replay.animate(short_episode, meshcat, frame_s=2.0, speed=4.0)
    n = len(short_episode.world.polygons)
    for path in [f"/pgoa/obstacles/{i}" for i in range(n)] + [
            "/pgoa/auv/hull", "/pgoa/auv/marker", "/pgoa/auv/sonar_fan", "/pgoa/targets/0", "/pgoa/guidance",
            "/pgoa/path/0", "/pgoa/path/57"]:      # the path in 5 s pieces: frames 0, 3, ..., 57
        assert meshcat.HasPath(path), path
    # The first obstacle comes into view after about a minute: returns and remembered points then.
    assert any(meshcat.HasPath(f"/pgoa/returns/{f}") for f in range(60))
    assert any(meshcat.HasPath(f"/pgoa/memory/{f}") for f in range(60))
    assert not meshcat.HasPath(f"/pgoa/obstacles/{n}") and not meshcat.HasPath("/pgoa/path/58")
    recording = meshcat.get_mutable_recording()
    assert recording.autoplay() and recording.repetitions() == 1 and recording.clamp_when_finished()
    assert recording.frame(120.0 / 4.0) == 300          # 120 s played 4 times faster, at 10 frames a second
    html = meshcat.StaticHtml()
    blank = Meshcat().StaticHtml()
    assert html.lstrip().lower().startswith("<!doctype html") and len(html) > len(blank) + 100_000
    # No script, style or image is fetched: the viewer is inlined.
    assert not re.findall(r'<(?:script|link|img)[^>]+(?:src|href)\s*=\s*["\']?https?:', html, re.I)


def test_the_replay_moves_each_vessel_with_its_logged_pose():
    from pydrake.geometry import Meshcat

    from pgoa_drake.experiments.families import generate

    class Spy:
        """A Meshcat that records the transforms it is given."""

        def __init__(self, meshcat):
            self.meshcat, self.moves = meshcat, {}

        def __getattr__(self, name):
            return getattr(self.meshcat, name)

        def SetTransform(self, path, X, *when):
            self.moves.setdefault(path, []).append((when[0] if when else None, X.translation()[:2].copy()))
            return self.meshcat.SetTransform(path, X, *when)

    episode = run_episode(generate("vessel_head_on", 1), duration=60.0)
    spy = Spy(Meshcat())
    replay.animate(episode, spy, frame_s=5.0)
    assert spy.HasPath("/pgoa/moving/0") and not spy.HasPath("/pgoa/moving/1")
    moves = spy.moves["/pgoa/moving/0"]
    t, poses = episode.log["t"], episode.log["moving_obstacles"]
    assert len(moves) > 10
    for when, xy in moves:   # each keyframe puts the vessel where the log has it then
        assert np.allclose(xy, poses[int(np.argmin(np.abs(t - when))), :2], atol=1e-6)
    assert np.hypot(*(moves[-1][1] - moves[0][1])) == pytest.approx(
        60.0 * episode.scenario.moving_obstacles[0].motion.speed, rel=0.01)


def test_write_html_returns_the_pages_size(short_episode):
    out = io.StringIO()
    assert replay.write_html(short_episode, out, frame_s=5.0) == len(out.getvalue()) > 0


def test_replay_speed_and_frame_must_be_positive(short_episode):
    from pydrake.geometry import Meshcat

    meshcat = Meshcat()
    with pytest.raises(ValueError, match="speed must be > 0"):
        replay.animate(short_episode, meshcat, speed=0.0)
    with pytest.raises(ValueError, match="frame_s must be > 0"):
        replay.animate(short_episode, meshcat, frame_s=float("nan"))


def test_run_writes_the_replay_page(tmp_path, capsys):
    out = tmp_path / "replay.html"
    assert main(["run", "scenarios/paper_simple_convex.yaml", "--duration", "60", "--html", str(out)]) == 0
    assert f"wrote replay: {out}" in capsys.readouterr().out
    assert out.read_text(encoding="utf-8").lstrip().lower().startswith("<!doctype html")
    assert [p.name for p in tmp_path.iterdir()] == ["replay.html"]      # no temporary file left


@pytest.mark.parametrize("name,message", [
    ("replay.png", "--html: unknown extension '.png' (can write: htm, html)"),
    ("missing/replay.html", "--html: no such directory"),
    ("same.html", "--html: is the --log path too"),
])
def test_a_bad_html_path_is_refused_before_the_run(name, message, tmp_path, capsys):
    args = ["run", "scenarios/paper_simple_convex.yaml", "--html", str(tmp_path / name)]
    if name == "same.html":
        args += ["--log", str(tmp_path / name)]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and err.startswith("error: ") and "\n" not in err
    assert not list(tmp_path.iterdir())


def test_bench_writes_a_replay_of_every_episode_that_did_not_arrive(tmp_path, capsys):
    """60 s is too short for the paper's simple map: both episodes time out, and each gets
    its page; a bench without the option writes none."""
    scenarios = str(__import__("pathlib").Path(__file__).resolve().parents[1] / "scenarios")
    args = ["bench", "--kinds", "simple", "--planners", "direct", "--seeds", "1-2", "--duration", "60",
            "--scenarios", scenarios, "--workers", "1"]
    assert main(args + ["--out", str(tmp_path / "plain")]) == 0
    assert not (tmp_path / "plain" / "replays").exists()
    assert main(args + ["--out", str(tmp_path / "b"), "--html-failures"]) == 0
    pages = sorted(p.name for p in (tmp_path / "b" / "replays").iterdir())
    assert pages == ["simple_direct_1.html", "simple_direct_2.html"]
    rows = (tmp_path / "b" / "episodes.csv").read_text()
    assert rows.count("timeout") == 2


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
BROWSER_OWN_HOSTS = ("google.com", "gvt1.com", "googleapis.com", "gstatic.com")
"""Hosts of Chromium's own background services (sign-in, time, spelling): not the page's."""


def _screenshot(page: Path, out: Path, virtual_ms: int, net_log: Path | None = None) -> np.ndarray:
    args = [CHROMIUM, "--headless=new", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
            "--disable-background-networking", "--no-first-run", "--window-size=600,600",
            f"--virtual-time-budget={virtual_ms}", f"--screenshot={out}", page.as_uri()]
    if net_log is not None:
        args.insert(1, f"--log-net-log={net_log}")
    subprocess.run(args, check=True, capture_output=True, timeout=180)
    import matplotlib.image

    return (matplotlib.image.imread(out)[..., :3] * 255).astype(np.uint8)


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (.ci/run installs it with apt-get)")
def test_the_vortex_replay_renders_in_a_headless_browser_moves_and_fetches_nothing(tmp_path):
    episode = run_episode(load_scenario("scenarios/paper_vortex.yaml"))
    page = tmp_path / "vortex.html"
    replay.write_html(episode, page, speed=100.0)          # 100 s of the episode a second of the page
    early = _screenshot(page, tmp_path / "early.png", 1500, net_log=tmp_path / "net.json")
    late = _screenshot(page, tmp_path / "late.png", 6000)
    for image in (early, late):
        assert (image.min(axis=2) < 240).mean() > 0.01     # not blank: the obstacles at least
    assert (np.abs(early.astype(int) - late.astype(int)).max(axis=2) > 30).sum() > 50   # the AUV moved
    urls = re.findall(r'"url":"(https?://[^"/]+)', (tmp_path / "net.json").read_text())
    assert [u for u in urls if not u.endswith(BROWSER_OWN_HOSTS)] == []
