"""Frames -> MP4 (H.264 / yuv420p) with imageio-ffmpeg, written atomically.

    from bhraster.video import orbit, render_video
    scene, camera = BUILTIN["default"](640, 360)
    render_video(scene, orbit(camera, seconds=8), "orbit.mp4", fps=24)

One Renderer draws every frame (its pipelines and GPU buffers are reused); each frame goes through the
scene's tone-map stage (bhraster.render.tonemap, as `bhraster render`), is encoded to sRGB
(`encode_srgb`) and piped to the ffmpeg that the imageio-ffmpeg wheel carries. The file is
written under a temporary name in the output folder and renamed when complete, so a reader never
sees half a video.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from .. import interrupt
from ..errors import InputError
from ..render.tonemap import display_srgb
from ..scene.camera import Camera
from .paths import CameraPath

VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv")


def even_size(width: int, height: int) -> tuple[int, int]:
    """(width, height) rounded down to even numbers (at least 2): yuv420p needs both even."""
    return max(2, int(width) // 2 * 2), max(2, int(height) // 2 * 2)


def check_output(path) -> Path:
    """The output path, or InputError if its suffix or folder is wrong."""
    out = Path(path)
    if out.suffix.lower() not in VIDEO_SUFFIXES:
        raise InputError(f"video output must end in {', '.join(VIDEO_SUFFIXES)}, got {os.fspath(path)!r}")
    if not out.parent.resolve().is_dir():
        raise InputError(f"output folder does not exist: {out.parent}")
    return out


class VideoWriter:
    """Context manager writing RGB uint8 frames (H, W, 3) to an H.264 video, atomically:

        with VideoWriter("out.mp4", 96, 54, fps=24) as w:
            w.write(frame)

    On an exception inside the block the temporary file is removed and `path` is left untouched."""

    def __init__(self, path, width: int, height: int, fps: float, quality: float = 7.0):
        self.path = check_output(path)
        if width % 2 or height % 2:
            raise InputError(f"video width and height must be even (yuv420p), got {width}x{height}")
        if not (math.isfinite(fps) and 0 < fps <= 240):
            raise InputError(f"fps must be in (0, 240], got {fps}")
        self.width, self.height, self.fps, self.quality = int(width), int(height), float(fps), quality
        self.frames = 0
        self._gen = None
        self._tmp = None

    def __enter__(self) -> "VideoWriter":
        import imageio_ffmpeg

        folder = self.path.resolve().parent
        fd, self._tmp = tempfile.mkstemp(prefix=f".{self.path.stem}-", suffix=self.path.suffix, dir=folder)
        os.close(fd)
        try:
            self._gen = imageio_ffmpeg.write_frames(
                self._tmp, (self.width, self.height), fps=self.fps, codec="libx264", pix_fmt_in="rgb24",
                pix_fmt_out="yuv420p", quality=self.quality, macro_block_size=2, ffmpeg_log_level="error",
                output_params=["-movflags", "+faststart"] if self.path.suffix.lower() in (".mp4", ".mov") else None)
            self._gen.send(None)  # starts ffmpeg
        except BaseException:  # an error or a signal while ffmpeg starts: __exit__ will not run
            self.__exit__(*sys.exc_info())
            raise
        return self

    def write(self, frame: np.ndarray) -> None:
        """Append one frame: (height, width, 3) uint8 sRGB."""
        frame = np.ascontiguousarray(frame, dtype=np.uint8)
        if frame.shape != (self.height, self.width, 3):
            raise ValueError(f"frame shape {frame.shape} != {(self.height, self.width, 3)}")
        self._gen.send(frame)
        self.frames += 1

    def __exit__(self, exc_type, exc, tb):
        gen, tmp = self._gen, self._tmp
        self._gen = self._tmp = None
        try:
            if gen is not None:
                gen.close()  # flushes and waits for ffmpeg
        except BaseException:
            if exc_type is None:
                _unlink(tmp)
                raise
        if exc_type is not None or self.frames == 0:
            _unlink(tmp)
            return False
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the file the usual mode
        os.replace(tmp, self.path)
        return False


def _unlink(path):
    if path and os.path.exists(path):
        os.unlink(path)


def render_video(scene, path: CameraPath, output, fps: float = 24.0, renderer=None, size=None,
                 progress: bool = True) -> dict:
    """Render `scene` along the camera `path` (a CameraPath: time in seconds -> Camera) at `fps` frames
    per second and write an H.264 yuv420p video to `output` (.mp4, atomically). `size`: (width, height)
    overriding the path's cameras; odd sizes are rounded down to even. `renderer`: a Renderer to reuse
    (default: a new one). Shows a tqdm progress bar on standard error if `progress`.
    Returns {"frames", "width", "height", "fps", "seconds", "path"}."""
    from ..render.renderer import Renderer

    out = check_output(output)
    fps = float(fps)
    if not (math.isfinite(fps) and 0 < fps <= 240):
        raise InputError(f"fps must be in (0, 240], got {fps:g}")
    times = path.frame_times(fps)
    first = path(times[0])
    w, h = even_size(*(size if size is not None else (first.width, first.height)))
    cameras = []  # every camera first: a bad one (e.g. look_at = position on the way) fails before drawing
    for t in times:
        c = path(t)
        cameras.append(c if (c.width, c.height) == (w, h) else Camera(c.position, c.look_at, c.up, c.fov_deg, w, h))
    renderer = renderer or Renderer()
    from tqdm import tqdm

    first_frame = display_srgb(renderer.render(scene, cameras[0]), scene)  # before the bar: may build the ray tables
    with VideoWriter(out, w, h, fps) as writer:
        writer.write(first_frame)
        with tqdm(total=len(cameras), initial=1, desc=f"video {path.name}", unit="frame", file=sys.stderr,
                  disable=not progress) as bar:
            for cam in cameras[1:]:
                interrupt.check()  # a SIGINT/SIGTERM that a callback swallowed still stops the video
                writer.write(display_srgb(renderer.render(scene, cam), scene))
                bar.update(1)
    return {"frames": writer.frames, "width": w, "height": h, "fps": fps, "seconds": path.duration,
            "path": str(out)}
