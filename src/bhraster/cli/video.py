"""`bhraster video SCENE --path orbit|fall|FILE.toml --seconds S --fps F -o OUT.mp4 [--width W --height H]`.

SCENE is a TOML scene file or a built-in scene name; its camera is where the path starts (orbit,
fall) or gives the image size (keyframe files). Frames are drawn by one Renderer and written as
H.264 (yuv420p) with imageio-ffmpeg; odd sizes are rounded down to even. A progress bar over frames
goes to standard error. Bad input: one line `bhraster: error: <message>`, exit status 2, nothing
written.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("video", help="render a video of a camera moving through a scene (MP4)",
                       description="Render a video (H.264 MP4) of a scene seen by a camera moving along a path: "
                                   "'orbit' (one revolution about the z axis), 'fall' (radial approach to "
                                   "r = 1.05) or a TOML file of [[keyframe]] tables.")
    p.add_argument("scene", help="scene file (.toml) or built-in scene name (default)")
    p.add_argument("--path", default="orbit", help="orbit, fall or a keyframe .toml file (default orbit)")
    p.add_argument("--seconds", type=float, default=None,
                   help="video length in seconds (default 10; a keyframe file: its own span, else rescaled)")
    p.add_argument("--fps", type=float, default=24.0, help="frames per second (default 24)")
    p.add_argument("-o", "--output", required=True, help="output video path (.mp4)")
    p.add_argument("--width", type=int, help="image width in pixels (overrides the scene; rounded down to even)")
    p.add_argument("--height", type=int, help="image height in pixels (overrides the scene; rounded down to even)")
    p.add_argument("--flat", action="store_true", help="flat space: straight rays, one image")
    p.add_argument("--samples", type=int, default=1, choices=(1, 4), help="MSAA samples per pixel (default 1)")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    import math

    from pathlib import Path

    from ..video.paths import PATH_NAMES, camera_path
    from ..video.writer import check_output, even_size
    from .render import load

    out = check_output(args.output)
    if args.seconds is not None and not (math.isfinite(args.seconds) and args.seconds > 0):
        raise InputError(f"--seconds must be a positive number, got {args.seconds:g}")
    if not (math.isfinite(args.fps) and 0 < args.fps <= 240):
        raise InputError(f"--fps must be in (0, 240], got {args.fps:g}")
    for name in ("width", "height"):
        v = getattr(args, name)
        if v is not None and not 2 <= v <= 16384:
            raise InputError(f"--{name} must be between 2 and 16384 pixels, got {v}")
    if args.path not in PATH_NAMES:  # a bad path name fails before the scene is loaded
        if not args.path.lower().endswith(".toml") and not Path(args.path).is_file():
            raise InputError(f"unknown camera path {args.path!r} (use orbit, fall or a keyframe .toml file)")
        if not Path(args.path).is_file():
            raise InputError(f"keyframe file not found: {args.path}")
    scene, camera = load(args.scene)
    w, h = even_size(args.width or camera.width, args.height or camera.height)
    camera = camera.with_size(w, h)
    path = camera_path(args.path, camera, args.seconds)
    n = path.frame_count(args.fps)
    if n > 100_000:
        raise InputError(f"{n} frames is too many (at most 100000: lower --seconds or --fps)")

    from ..render.gpu import NoAdapterError
    from ..render.renderer import Renderer
    from ..video.writer import render_video

    import wgpu

    try:
        renderer = Renderer(flat=args.flat, samples=args.samples)
        info = render_video(scene, path, out, fps=args.fps, renderer=renderer, size=(w, h))
    except (NoAdapterError, wgpu.GPUError) as e:  # the machine, not the input: exit status 1
        first = str(e).strip().splitlines()
        print(f"bhraster: error: GPU: {first[0] if first else type(e).__name__}", file=sys.stderr)
        return 1
    except OSError as e:
        raise InputError(f"cannot write {out}: {e.strerror or e}") from None
    print(f"bhraster: {info['frames']} frames, {w}x{h}, {args.fps:g} fps, {path.duration:g} s -> {out}",
          file=sys.stderr)
    return 0
