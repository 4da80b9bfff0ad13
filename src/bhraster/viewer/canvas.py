"""Binding of a LiveView to a rendercanvas canvas (glfw window or Jupyter widget alike): input events
go to the view's controller, draws render a frame into the canvas's texture (its wgpu context; the
bitmap context for scenes tone-mapped on the host, bhraster.render.present.presentable)."""

from __future__ import annotations

from pathlib import Path

from ..render.present import Presenter, presentable

#: The input events a live view listens to.
EVENT_TYPES = ("key_down", "key_up", "pointer_down", "pointer_move", "pointer_up", "wheel")


def next_screenshot_path(folder) -> Path:
    """folder/bhraster-view-NNN.png with the first NNN (from 001) not taken."""
    folder = Path(folder)
    n = 1
    while (folder / f"bhraster-view-{n:03d}.png").exists():
        n += 1
    return folder / f"bhraster-view-{n:03d}.png"


class CanvasBinding:
    """Drives `canvas` (a rendercanvas canvas) from `view` (a LiveView).

    Draws happen on demand: after an input that changes the picture, while a fly key is held, on a
    resize. The screenshot key writes screenshot_dir/bhraster-view-NNN.png after the next frame (so it
    shows every earlier input) and reports the path through `on_message`. frames: close the canvas
    after that many frames, writing the last to `output` (a PNG) if given. quit_closes: whether Esc
    closes the canvas (the window; a notebook widget stays). gpu_present: draw frames into the canvas's
    texture on the GPU (the window); False: as bitmaps (the notebook widget, whose transport sends
    every frame's pixels to the browser from the host anyway). An exception in a callback closes the
    canvas and is kept in `error` (rendercanvas would only log it).
    """

    def __init__(self, canvas, view, screenshot_dir=".", frames: int | None = None, output=None,
                 on_message=print, quit_closes: bool = True, gpu_present: bool = True):
        self.canvas, self.view = canvas, view
        self.screenshot_dir = Path(screenshot_dir)
        self.frames, self.output = frames, output
        self.on_message, self.quit_closes = on_message, quit_closes
        self.error: Exception | None = None
        self.last_bitmap = None  # bitmap path: the last frame shown, (h, w, 4) uint8 with the overlay
        #: frames drawn on the GPU into the canvas texture (else: read back, as bitmaps)
        self.gpu_present = gpu_present and presentable(view.controller.base_scene)
        self.context = canvas.get_context("wgpu") if self.gpu_present else canvas.get_bitmap_context()
        self._presenter = None  # (device, Presenter) the wgpu context is configured for
        self._screenshot = False
        canvas.add_event_handler(self.on_event, *EVENT_TYPES)
        canvas.request_draw(self.draw)

    def _gpu_presenter(self):
        """The Presenter of the view's device, the wgpu context configured for it (again after the view
        recreated its device)."""
        device = self.view._device()
        if self._presenter is None or self._presenter[0] is not device:
            fmt = self.context.get_preferred_format(device.adapter)
            fmt = fmt.removesuffix("-srgb")  # the present pass encodes sRGB itself
            self.context.configure(device=device, format=fmt)
            self._presenter = (device, Presenter(device, fmt))
        return self._presenter[1]

    def _fail(self, exc: Exception) -> None:
        self.error = exc
        self.canvas.close()

    def on_event(self, ev: dict) -> None:
        """Input event handler: apply it to the controller and schedule what follows."""
        if self.error is not None:
            return
        try:
            todo = self.view.controller.handle_event(ev)
            if "quit" in todo and self.quit_closes:
                self.canvas.close()
                return
            if "screenshot" in todo:
                self._screenshot = True
            if todo - {"quit"}:
                self.canvas.request_draw()
        except Exception as exc:
            self._fail(exc)

    def draw(self) -> None:
        """Draw function: render a frame at the canvas's physical size and present it."""
        if self.error is not None:
            return
        try:
            self._draw()
        except Exception as exc:
            self._fail(exc)

    def _draw(self) -> None:
        w, h = self.canvas.get_physical_size()
        if w < 1 or h < 1:
            return
        moving = self.view.controller.tick()
        last = self.frames is not None and self.view.frames + 1 >= self.frames
        if self.gpu_present:
            self.view.present(self._gpu_presenter(), self.context.get_current_texture().create_view(), w, h,
                              read_back=self._screenshot or (last and self.output is not None))
            if self._presenter[0] is not self.view.device:  # recovered from a device fault: drawn again
                self._presenter = None
                self.canvas.request_draw()
                return
        else:
            self.last_bitmap = self.view.frame(w, h)
            self.context.set_bitmap(self.last_bitmap)
        self.canvas.set_title(self.view.title())
        if self._screenshot:
            self._screenshot = False
            path = next_screenshot_path(self.screenshot_dir)
            self.view.screenshot(path)
            self.on_message(f"bhraster view: screenshot {path}")
        if self.frames is not None and self.view.frames >= self.frames:
            if self.output is not None:
                self.view.screenshot(self.output)
            self.canvas.close()
        elif moving or self.frames is not None:
            self.canvas.request_draw()
