"""The example programs (examples/*.py) run with --small and write non-empty pictures and videos."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: example -> the files it writes into --out
OUTPUTS = {
    "01_sphere.py": ["01_sphere.png"],
    "02_obj_model.py": ["02_obj_model.png", "teapot.obj"],
    "03_stars.py": ["03_stars.png"],
    "04_move_camera.py": ["04_frame_00.png", "04_frame_01.png", "04_frame_02.png"],
    "05_video.py": ["05_orbit.mp4"],
    "06_spinning_hole.py": ["06_spinning_hole.png"],
}
#: pictures wider than one frame: the example writes frames side by side
WIDTH = {"06_spinning_hole.png": 2 * 96}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("[0-9]*.py")) == sorted(OUTPUTS)


def _pixels(path: Path) -> np.ndarray:
    """uint8 RGB pixels of a PNG (H, W, 3) or of every frame of a video (N, H, W, 3)."""
    if path.suffix == ".png":
        from PIL import Image

        with Image.open(path) as im:
            return np.asarray(im.convert("RGB"))
    import imageio.v3 as iio

    return iio.imread(path, plugin="FFMPEG", index=None)


@pytest.mark.gpu
@pytest.mark.parametrize("name", sorted(OUTPUTS))
def test_example_runs_small(name, tmp_path, gpu_device, test_tables):
    # gpu_device / test_tables: skip without an adapter, and build the small tables once for all examples
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    p = subprocess.run([sys.executable, str(EXAMPLES / name), "--out", str(tmp_path), "--small"],
                       capture_output=True, text=True, env=env, timeout=120, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-2000:]
    for fname in OUTPUTS[name]:
        f = tmp_path / fname
        assert f.is_file() and f.stat().st_size > 0, f"{name} did not write {fname}"
        if f.suffix in (".png", ".mp4"):
            px = _pixels(f)
            assert px.shape[-3:] == (54, WIDTH.get(fname, 96), 3)
            # not all background (black): some pixels are clearly lit, in every frame of a video
            lit = (px.max(axis=-1) > 40).reshape(-1, 54 * WIDTH.get(fname, 96)).sum(axis=1)
            assert np.all(lit >= 20), f"{fname}: only {lit.min()} lit pixels"
    if name == "05_video.py":
        assert _pixels(tmp_path / "05_orbit.mp4").shape[0] == 2  # 0.5 s at 4 fps
