"""`bhraster render` command line: errors are one line with exit status 2 and write nothing."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

SRC = str(Path(__file__).resolve().parents[1] / "src")


def _run(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=SRC, XDG_RUNTIME_DIR="/tmp")
    return subprocess.run([sys.executable, "-m", "bhraster.cli.main", "render", *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=300)


SCENE = """
[camera]
position = [{x}, 0.0, 0.0]
look_at  = [0.0, 0.0, 0.0]
up       = [0.0, 0.0, 1.0]
fov_deg  = 60.0
width    = 64
height   = 36

[render]
orders = [0]

[[points]]
positions = [[-5.0, 3.0, 1.0]]
temperature = 6500.0
size_px = 3.0
"""


def _one_line_error(res):
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("bhraster: error: ")
    assert "Traceback" not in res.stderr
    assert res.stdout == ""
    return lines[0]


def test_viewer_inside_minimum_radius_exits_2_and_writes_nothing(tmp_path):
    scene = tmp_path / "inside.toml"
    scene.write_text(SCENE.format(x=1.005))
    out = tmp_path / "out.png"
    msg = _one_line_error(_run(str(scene), "-o", str(out), "--flat"))
    assert "1.01" in msg
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["inside.toml"]


@pytest.mark.parametrize("body, needle", [
    ("[camera]\nposition = [30.0, 0.0, 0.0]\nzoom = 2\n", "zoom"),
    ("[[mesh]]\nfile = \"missing.obj\"\n", "missing.obj"),
    ("[[points]]\npositions = [[1.0, \"x\", 3.0]]\n", "array of numbers"),
    ("[camera\n", "TOML"),
])
def test_bad_scene_files_give_one_line_errors(tmp_path, body, needle):
    scene = tmp_path / "bad.toml"
    scene.write_text(body)
    out = tmp_path / "out.png"
    msg = _one_line_error(_run(str(scene), "-o", str(out)))
    assert needle in msg
    assert not out.exists()


def test_unknown_builtin_scene(tmp_path):
    out = tmp_path / "o.png"
    msg = _one_line_error(_run("no-such-scene", "-o", str(out)))
    assert "default" in msg
    assert not out.exists()


@pytest.mark.gpu
def test_flat_render_writes_png(tmp_path, gpu_device):
    from PIL import Image

    scene = tmp_path / "ok.toml"
    scene.write_text(SCENE.format(x=30.0))
    out = tmp_path / "ok.png"
    res = _run(str(scene), "-o", str(out), "--flat", "--stats", "--width", "80", "--height", "40")
    assert res.returncode == 0, res.stderr
    assert "primitives" in res.stderr
    img = np.asarray(Image.open(out))
    assert img.shape == (40, 80, 3)
    assert img.max() > 100  # the sprite is there
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp file left


def test_orders_override_keeps_every_other_scene_setting():
    """--orders replaces the image orders only: spin, tone map, exposure and the rest stay the scene's
    (negative control: the scene as built has other orders, so the override did take effect)."""
    import dataclasses

    from bhraster.cli.render import load, load_sized

    base, _ = load("kerr-disc")
    scene, camera = load_sized("kerr-disc", 64, 36, "0")
    assert scene.orders == (0,) and base.orders != (0,)
    assert (camera.width, camera.height) == (64, 36)
    for f in dataclasses.fields(base):
        if f.name not in ("orders", "objects", "lights"):
            assert getattr(scene, f.name) == getattr(base, f.name), f.name
    assert scene.spin == 0.9 and scene.tonemap == "aces"
