"""Frame-time measurement: the viewer moves slowly around the hole (0.5° of azimuth per frame about the
z axis, same radius, height and look-at), warm-up frames excluded."""

from __future__ import annotations

import math
import time

import numpy as np


def _orbit(camera, angle_rad: float):
    from ..scene import Camera

    c, s = math.cos(angle_rad), math.sin(angle_rad)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return Camera(rot @ np.asarray(camera.position), rot @ np.asarray(camera.look_at), rot @ np.asarray(camera.up),
                  camera.fov_deg, camera.width, camera.height)


def frame_times(scene, n_frames: int, flat: bool = False, camera=None, warmup: int = 2, renderer=None,
                step_deg: float = 0.5, read_back: bool = True, stats: list | None = None) -> list[float]:
    """Seconds per frame for `n_frames` frames after `warmup` unmeasured ones.

    scene: a Scene (then `camera` is required), a (Scene, Camera) pair or a built-in scene name.
    Each frame is complete: projection, subdivision, raster and (if read_back) the readback of the image.
    The renderer (built here unless given) keeps pipelines and scene buffers across frames.
    stats: if given, each measured frame's FrameStats is appended to it.
    """
    from .renderer import Renderer

    if isinstance(scene, str):
        from ..scene.builtin import BUILTIN

        scene, cam0 = BUILTIN[scene]()
    elif isinstance(scene, tuple):
        scene, cam0 = scene
    else:
        cam0 = None
    camera = camera or cam0
    if camera is None:
        raise ValueError("frame_times needs a camera")
    r = renderer or Renderer(flat=flat)
    times = []
    step = math.radians(step_deg)
    for i in range(warmup + n_frames):
        cam = _orbit(camera, i * step)
        t0 = time.perf_counter()
        r.render(scene, cam, read_back=read_back)
        if i >= warmup:
            times.append(time.perf_counter() - t0)
            if stats is not None:
                stats.append(r.last_stats)
    return times
