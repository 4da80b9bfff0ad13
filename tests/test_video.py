"""Videos (bhraster.video, `bhraster video`): camera paths, keyframe files, the MP4 writer and the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bhraster.errors import InputError
from bhraster.scene import Camera
from bhraster.video import (FALL_END_RADIUS, camera_path, even_size, fall, keyframes_from_dict, load_keyframes,
                            orbit, render_video)

SRC = Path(__file__).resolve().parents[1] / "src"


def _cam(position=(30.0, 0.0, 2.5), look_at=(0.0, 0.0, 0.0)):
    return Camera(position=position, look_at=look_at, up=(0, 0, 1), fov_deg=60, width=96, height=54)


# -- paths ---------------------------------------------------------------------------------------------

def test_orbit_keeps_radius_and_height_and_turns_once():
    cam = _cam((20.0, 10.0, 3.0))
    path = orbit(cam, seconds=4.0)
    assert path.closed and path.duration == 4.0
    rho0 = np.hypot(20.0, 10.0)
    ts = np.linspace(0.0, 4.0, 33)
    pos = np.array([path(t).position for t in ts])
    np.testing.assert_allclose(np.hypot(pos[:, 0], pos[:, 1]), rho0, rtol=1e-12)
    np.testing.assert_allclose(pos[:, 2], 3.0, atol=1e-12)
    np.testing.assert_allclose(pos[0], cam.position, atol=1e-12)
    np.testing.assert_allclose(pos[-1], cam.position, atol=1e-9)  # one full revolution
    np.testing.assert_allclose(path(1.0).position, [-10.0, 20.0, 3.0], atol=1e-9)  # a quarter turn, counter-clockwise
    for t in ts:
        c = path(t)
        np.testing.assert_array_equal(c.look_at, cam.look_at)
        assert (c.width, c.height, c.fov_deg) == (96, 54, 60.0)
    assert len(path.frame_times(4)) == 16 and path.frame_times(4)[-1] < 4.0  # loops without a repeated frame


def test_orbit_needs_a_camera_off_the_axis():
    cam = Camera(position=(0, 0, 30), look_at=(0, 0, 0), up=(0, 1, 0))
    with pytest.raises(InputError, match="z axis"):
        orbit(cam, 2.0)


def test_fall_ends_at_1_05_and_never_below_1_01():
    cam = _cam((30.0, 0.0, 2.5))
    path = fall(cam, seconds=3.0)
    r0 = float(np.linalg.norm(cam.position))
    ts = np.linspace(0.0, 3.0, 301)
    cams = [path(t) for t in ts]
    r = np.array([np.linalg.norm(c.position) for c in cams])
    assert r[0] == pytest.approx(r0, rel=1e-12)
    assert r[-1] == pytest.approx(FALL_END_RADIUS, abs=1e-12)
    assert r.min() >= 1.01 and np.all(np.diff(r) < 0)
    assert np.linalg.norm(path(10.0).position) == pytest.approx(1.05)  # clamped after the end
    d = np.array([c.position / np.linalg.norm(c.position) for c in cams])
    np.testing.assert_allclose(d, np.tile(cam.position / r0, (len(ts), 1)), atol=1e-12)  # radial
    assert all(np.all(c.look_at == 0.0) for c in cams)  # looking at the hole
    times = path.frame_times(4)
    assert times[0] == 0.0 and times[-1] == 3.0 and len(times) == 12


def test_fall_starts_at_30_from_a_camera_too_close():
    cam = Camera(position=(1.02, 0, 0), look_at=(0, 0, 0))
    path = fall(cam, 2.0)
    assert np.linalg.norm(path(0).position) == pytest.approx(30.0)
    assert np.linalg.norm(path(2).position) == pytest.approx(1.05)


def _kf(*frames):
    return {"keyframe": [dict(f) for f in frames]}


def test_keyframes_interpolate_linearly():
    cam = _cam()
    doc = _kf({"t": 1.0, "position": [30, 0, 0], "look_at": [0, 0, 0]},
              {"t": 3.0, "position": [0, 30, 0], "look_at": [0, 0, 2], "fov_deg": 40},
              {"t": 4.0, "position": [0, 20, 0], "look_at": [0, 0, 2], "up": [1, 0, 1]})
    path = keyframes_from_dict(doc, cam)
    assert path.duration == 3.0 and not path.closed
    mid = path(1.0)  # video time 1 s = keyframe time 2 s, half way between keyframes 1 and 2
    np.testing.assert_allclose(mid.position, [15, 15, 0])
    np.testing.assert_allclose(mid.look_at, [0, 0, 1])
    assert mid.fov_deg == pytest.approx(50.0)
    np.testing.assert_allclose(path(3.0).position, [0, 20, 0])
    np.testing.assert_allclose(path(3.0).up, [1, 0, 1])
    assert path(0.0).fov_deg == 60.0 and path(2.5).fov_deg == 40.0  # fov_deg carries on until changed
    times = path.frame_times(2)
    assert times[0] == 0 and times[-1] == 3.0


@pytest.mark.parametrize("doc, problem", [
    ({}, "no \\[\\[keyframe\\]\\]"),
    (_kf({"t": 0, "position": [30, 0, 0], "look_at": [0, 0, 0]}), "at least two"),
    (_kf({"t": 0, "position": [30, 0, 0], "look_at": [0, 0, 0]},
         {"t": 0, "position": [20, 0, 0], "look_at": [0, 0, 0]}), "keyframe 2: t = 0 s must be greater"),
    (_kf({"t": 0, "position": [30, 0, 0], "look_at": [0, 0, 0]},
         {"t": 1, "position": [1.0, 0, 0], "look_at": [0, 0, 5]}), "keyframe 2: position has r = 1"),
    (_kf({"t": 0, "position": [30, 0, 0], "look_at": [0, 0, 0]},
         {"t": 1, "position": [600, 0, 0], "look_at": [0, 0, 0]}), "outside the valid range"),
    (_kf({"t": 0, "position": [30, 0, 0], "look_at": [0, 0, 5]},
         {"t": 1, "position": [-30, 0, 0], "look_at": [0, 0, 5]}), "passes r = 0"),
    (_kf({"t": 0, "look_at": [0, 0, 0]}, {"t": 1, "position": [20, 0, 0], "look_at": [0, 0, 0]}),
     "keyframe 1: missing 'position'"),
    (_kf({"t": 0, "position": [30, 0], "look_at": [0, 0, 0]},
         {"t": 1, "position": [20, 0, 0], "look_at": [0, 0, 0]}), "position must be 3"),
    (_kf({"t": 0, "position": [30, 0, 0], "look_at": [0, 0, 0], "speed": 2},
         {"t": 1, "position": [20, 0, 0], "look_at": [0, 0, 0]}), "unknown key 'speed'"),
    (_kf({"t": "soon", "position": [30, 0, 0], "look_at": [0, 0, 0]},
         {"t": 1, "position": [20, 0, 0], "look_at": [0, 0, 0]}), "t must be a number"),
])
def test_keyframe_errors_name_the_problem(doc, problem):
    with pytest.raises(InputError, match=problem) as e:
        keyframes_from_dict(doc, _cam())
    assert "\n" not in str(e.value)


def test_keyframe_file_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[[keyframe]]\nt = 0\nposition = [30, 0, 0\n")
    with pytest.raises(InputError, match="bad.toml: TOML syntax error"):
        load_keyframes(bad, _cam())
    with pytest.raises(InputError, match="not found"):
        camera_path(str(tmp_path / "missing.toml"), _cam())
    with pytest.raises(InputError, match="unknown camera path 'spiral'"):
        camera_path("spiral", _cam())
    good = tmp_path / "good.toml"
    good.write_text("[[keyframe]]\nt = 0\nposition = [30, 0, 0]\nlook_at = [0, 0, 0]\n"
                    "[[keyframe]]\nt = 2\nposition = [10, 0, 0]\nlook_at = [0, 0, 0]\n")
    assert camera_path(str(good), _cam()).duration == 2.0
    assert camera_path(str(good), _cam(), seconds=4.0)(2.0).position[0] == pytest.approx(20.0)  # rescaled


def test_even_size():
    assert even_size(97, 55) == (96, 54) and even_size(96, 54) == (96, 54) and even_size(1, 1) == (2, 2)


# -- the video itself ----------------------------------------------------------------------------------

@pytest.mark.gpu
def test_orbit_video_of_the_default_scene(bh_renderer, tmp_path):
    import imageio.v3 as iio

    from bhraster.scene.builtin import BUILTIN

    scene, cam = BUILTIN["default"](96, 54)
    out = tmp_path / "orbit.mp4"
    info = render_video(scene, orbit(cam, 0.5), out, fps=4, renderer=bh_renderer, progress=False)
    assert info["frames"] == 2 and out.stat().st_size > 0
    assert not [p for p in tmp_path.iterdir() if p.name != "orbit.mp4"]  # no temporary file left behind
    frames = iio.imread(out, plugin="FFMPEG", index=None)
    assert frames.shape == (2, 54, 96, 3)
    assert frames.max() > 100  # the lattice, spheres and stars are there


def test_cli_bad_path_name_exits_2_with_one_line(tmp_path):
    env = dict(os.environ, PYTHONPATH=f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    out = tmp_path / "x.mp4"
    p = subprocess.run([sys.executable, "-m", "bhraster.cli.main", "video", "default", "--path", "spiral",
                        "--seconds", "1", "--fps", "4", "-o", str(out)], capture_output=True, text=True, env=env,
                       timeout=300)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "spiral" in lines[0] and lines[0].startswith("bhraster: error:")
    assert p.stdout == "" and not out.exists()


def test_cli_bad_keyframe_file_exits_2(tmp_path):
    kf = tmp_path / "path.toml"
    kf.write_text("[[keyframe]]\nt = 0\nposition = [30, 0, 0]\nlook_at = [0, 0, 0]\n")
    env = dict(os.environ, PYTHONPATH=f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    p = subprocess.run([sys.executable, "-m", "bhraster.cli.main", "video", "default", "--path", str(kf),
                        "-o", str(tmp_path / "x.mp4")], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 2 and "at least two" in p.stderr and len(p.stderr.strip().splitlines()) == 1
