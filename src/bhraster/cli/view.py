"""`bhraster view [SCENE] [--width W --height H] [--scale N] [--tables default|test]
[--screenshot-dir DIR] [--frames N -o OUT.png]`: an interactive window on a scene.

SCENE is a TOML scene file or a built-in scene name (default: `default`). Needs a display: a desktop,
or Xvfb (`xvfb-run bhraster view`). No display / no glfw: one line on standard error, exit status 1.
Bad input: `bhraster: error: <message>`, exit status 2.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError


def add_parser(sub) -> argparse.ArgumentParser:
    from ..viewer.controller import bindings_text

    p = sub.add_parser("view", help="open an interactive window: fly around the hole (needs a display or Xvfb)",
                       description="Open a window showing the live render of a scene near the black hole: orbit\n"
                                   "and fly the viewer, switch image orders, the subdivision wireframe, flat\n"
                                   "space and magnification, zoom, take screenshots. Headless: xvfb-run bhraster view",
                       epilog="keys and mouse:\n" + bindings_text(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", default="default",
                   help="scene file (.toml) or built-in scene name (default: default)")
    p.add_argument("--width", type=int, default=800, help="window width in pixels (default 800)")
    p.add_argument("--height", type=int, default=450, help="window height in pixels (default 450)")
    p.add_argument("--scale", type=int, default=1,
                   help="render at 1/N of the window's resolution, stretched (faster on a CPU; default 1)")
    p.add_argument("--tables", default="default", choices=("default", "test"),
                   help="ray tables: default, or the small quick 'test' set (default: default)")
    p.add_argument("--screenshot-dir", default=".", help="where P writes bhraster-view-NNN.png (default: .)")
    p.add_argument("--frames", type=int, help="close after N frames (non-interactive run)")
    p.add_argument("-o", "--output", help="with --frames: write the last frame to this PNG")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from .render import load, png_output

    for name, lo, hi in (("width", 16, 16384), ("height", 16, 16384), ("scale", 1, 16)):
        v = getattr(args, name)
        if not lo <= v <= hi:
            raise InputError(f"--{name.replace('_', '-')} must be between {lo} and {hi}, got {v}")
    if args.frames is not None and args.frames < 1:
        raise InputError(f"--frames must be at least 1, got {args.frames}")
    if args.output is not None and args.frames is None:
        raise InputError("-o/--output needs --frames N (it writes the last frame of a non-interactive run)")
    out = png_output(args.output) if args.output else None
    scene, camera = load(args.scene)

    from pathlib import Path

    import wgpu

    from ..render.gpu import NoAdapterError
    from ..viewer import DisplayError, LiveView, bindings_text, run_window
    from ..viewer.window import check_display

    view = LiveView(scene, camera, tables_size=args.tables, scale=args.scale, name=Path(args.scene).name)
    try:
        check_display()
        view.renderer()  # the GPU and the ray tables (built on first use) before the window opens
        if args.frames is None:
            print("bhraster view: keys and mouse\n" + bindings_text(), file=sys.stderr)
        run_window(view, args.width, args.height, args.screenshot_dir, args.frames, out,
                   on_message=lambda m: print(m, file=sys.stderr, flush=True))
    except DisplayError as e:
        print(f"bhraster: error: {e}", file=sys.stderr)
        return 1
    except (NoAdapterError, wgpu.GPUError) as e:
        first = str(e).strip().splitlines()
        print(f"bhraster: error: GPU: {first[0] if first else type(e).__name__}", file=sys.stderr)
        return 1
    return 0
