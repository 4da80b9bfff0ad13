"""The viewer window: a rendercanvas glfw canvas showing a LiveView, redrawn on demand.

Frames are drawn only when something changes (input, a held fly key, a resize), so an idle viewer
costs nothing; the status line gives the last frame's render time. Works under Xvfb (lavapipe).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from ..errors import InputError
from .canvas import CanvasBinding


class DisplayError(Exception):
    """The window cannot open on this machine (no display, no glfw); the message is one line."""


def check_display():
    """rendercanvas's glfw canvas class and loop, after checking that glfw can reach a display;
    raises DisplayError (one line: what is missing and what to do) otherwise."""
    try:
        import glfw
    except ImportError as e:  # not installed, or its shared library (or the X11 libraries) not loadable
        why = str(e).strip().splitlines()[0] if str(e).strip() else "not installed"
        raise DisplayError(f"the viewer needs glfw ({why}): pip install glfw; on Linux also the X11 "
                           f"libraries (apt-get install xvfb brings them)") from None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ok = glfw.init()
    if not ok:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise DisplayError("no display: set DISPLAY, or run headless under Xvfb "
                               "(xvfb-run -s '-screen 0 1280x800x24' bhraster view ...)")
        raise DisplayError(f"cannot open the display {os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY')!r}"
                           f" (is the X server running? try xvfb-run bhraster view ...)")
    try:
        from rendercanvas.glfw import RenderCanvas, loop
    except ImportError:
        raise DisplayError("the viewer needs the rendercanvas package: pip install rendercanvas") from None
    return RenderCanvas, loop


def run_window(view, width: int = 800, height: int = 450, screenshot_dir=".", frames: int | None = None,
               output=None, on_message=print) -> int:
    """Open the window and run until it is closed (Esc or the window's close button).

    view: a LiveView. screenshot_dir: where P writes bhraster-view-NNN.png. frames: close after this
    many frames (a non-interactive run), writing the last one to `output` (a PNG) if given.
    on_message: called with one line per screenshot written. Returns the number of frames drawn.
    """
    folder = Path(screenshot_dir)
    if not folder.is_dir():
        raise InputError(f"screenshot folder does not exist: {folder}")
    RenderCanvas, loop = check_display()
    canvas = RenderCanvas(size=(width, height), title=view.title(), update_mode="ondemand", max_fps=60)
    binding = CanvasBinding(canvas, view, folder, frames, output, on_message)
    loop.run()
    if binding.error is not None:
        raise binding.error
    return view.frames
