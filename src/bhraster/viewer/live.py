"""Frames of a live view: a ViewController's state rendered by bhraster.render.Renderer, tone-mapped
to sRGB, with a text overlay (help table, status line, frame time).

How frames reach the screen. The window: each frame is rendered and tone-mapped on the GPU straight
into the canvas's texture (rendercanvas's wgpu context; the present pass of bhraster.render.present
composites the overlay, drawn with Pillow and uploaded each frame), so nothing is read back but a frame
that is saved (a screenshot, `--frames N -o`). The notebook widget, and scenes whose tone-map stage
needs image statistics (auto exposure, bloom): the frame is read back, tone-mapped and overlaid on the
host, and the bitmap (`frame`) goes to the canvas's bitmap context — jupyter_rfb sends every frame's
pixels from the kernel to the browser in any case.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..render.gpu import GPUFault
from .controller import ViewController


class LiveView:
    """Renders what a ViewController shows.

    scene, camera: the start (bhraster.scene.Scene, Camera); tables_size: "default" or "test" (the
    ray tables, loaded or built on first use, orders 2-3 only when switched on); scale: render at
    1/scale of the canvas's resolution (the canvas stretches the bitmap); device: a wgpu device
    (default: bhraster.render.gpu.get_device()); name: shown in the title.
    """

    def __init__(self, scene, camera, tables_size: str = "default", scale: int = 1, device=None,
                 name: str = "scene", log=None):
        self.controller = ViewController(scene, camera)
        self.tables_size = tables_size
        self.scale = max(1, int(scale))
        self.device = device
        self.name = name
        self.log = log or (lambda msg: print(f"bhraster view: {msg}", file=sys.stderr))
        self._bh = None          # black-hole Renderer
        self._bh_orders = ()     # the image orders its tables hold
        self._flat = None        # flat-space Renderer
        self.last_image = None   # the last rendered frame, (H, W, 3) float32 linear RGB (with exposure)
        self.frame_ms = None     # its render time (projection → read-back), milliseconds
        self.frames = 0

    # -- renderers --------------------------------------------------------------------------------
    def _device(self):
        if self.device is None:
            from ..render.gpu import get_device

            self.device = get_device()
        return self.device

    def renderer(self):
        """The Renderer for the current mode: flat, or black hole with tables holding every visible
        order (a new table set — and Renderer — when an order 2 or 3 is first switched on)."""
        from ..render import Renderer

        c = self.controller
        if c.flat:
            if self._flat is None:
                self._flat = Renderer(flat=True, device=self._device())
            r = self._flat
        else:
            need = set(c.scene().orders)
            if self._bh is None or not need <= set(self._bh_orders):
                from ..tables import get_tables

                if need - {0, 1}:
                    self.log("loading the ray tables of orders 0-3 (built once, then cached) ...")
                tables = get_tables(orders=tuple(sorted(need | {0, 1})), size=self.tables_size)
                if self._bh is not None:  # its GPU copies of the scene, freed at once, not by the collector
                    self._bh.release()
                self._bh = Renderer(tables=tables, device=self._device())
                self._bh_orders = tables.orders
            r = self._bh
        r.wireframe = c.wireframe
        return r

    # -- frames -----------------------------------------------------------------------------------
    def render(self, width: int, height: int, read_back: bool = True, present=None) -> np.ndarray | None:
        """Render the current state at (width, height) / scale; returns and keeps the linear image (None
        without read_back). present: passes encoded after the frame's raster (Renderer.render)."""
        w, h = max(1, int(width) // self.scale), max(1, int(height) // self.scale)
        c = self.controller
        t0 = time.perf_counter()
        try:
            image = self.renderer().render(c.scene(), c.camera(w, h), read_back=read_back, present=present)
        except GPUFault as exc:
            image = self._recover(exc, w, h)
        self.frame_ms = 1e3 * (time.perf_counter() - t0)
        if image is not None:
            self.last_image = image
        self.frames += 1
        return image

    def _recover(self, fault, w: int, h: int) -> np.ndarray:
        """After a GPUFault: one attempt to recreate the device (and the renderers: pipelines, scene and
        tables uploaded again) and render the frame; a second failure raises GPUFault saying both."""
        import wgpu

        from ..render.gpu import NoAdapterError, replace_device

        self.log(f"GPU: {fault}; recreating the device ...")
        try:
            self.device = replace_device(self.device)
            self._bh = self._flat = None
            image = self.renderer().render(self.controller.scene(), self.controller.camera(w, h))
        except (wgpu.GPUError, NoAdapterError) as again:
            why = str(again).strip().splitlines()[-1].strip() if str(again).strip() else type(again).__name__
            raise GPUFault(f"{fault}; recreating the device failed: {why}") from None
        self.log("the GPU device was recreated; the view goes on")
        return image

    def present(self, presenter, target_view, width: int, height: int, read_back: bool = False,
                overlay: bool = True) -> None:
        """Render the current state at (width, height) / scale and draw it, tone-mapped, with the overlay,
        into `target_view` (a canvas texture of width × height) through `presenter` (a
        bhraster.render.present.Presenter), in the frame's one command buffer. read_back: also keep the
        linear frame (last_image), for a screenshot."""
        scene = self.controller.base_scene
        presenter.set_overlay(overlay_image(int(width), int(height), self.overlay_lines()) if overlay else None)

        def encode(enc, frame_view, size):
            presenter.encode(enc, frame_view, size, target_view, (int(width), int(height)), scene.exposure,
                             scene.tonemap)

        self.render(width, height, read_back=read_back, present=encode)

    def frame(self, width: int, height: int, overlay: bool = True) -> np.ndarray:
        """Render and compose one bitmap: (h, w, 4) uint8 sRGB with the overlay drawn in (the linear
        image through the scene's tone-map stage, bhraster.render.tonemap, as `bhraster render`)."""
        from ..render.tonemap import display_srgb

        rgb = display_srgb(self.render(width, height), self.controller.base_scene)
        rgba = np.empty(rgb.shape[:2] + (4,), np.uint8)
        rgba[..., :3] = rgb
        rgba[..., 3] = 255
        return draw_overlay(rgba, self.overlay_lines()) if overlay else rgba

    def fps_text(self) -> str:
        """The last frame's render time and the frame rate it allows (the first frame: warm-up)."""
        if not self.frame_ms:
            return ""
        if self.frames <= 1:
            return f"{self.frame_ms:.0f} ms/frame (first frame, warm-up)"
        return f"{self.frame_ms:.0f} ms/frame ({1e3 / self.frame_ms:.1f} fps)"

    def title(self) -> str:
        """Window title: bhraster, the scene, the frame time."""
        return f"bhraster view: {self.name}  {self.fps_text()}".rstrip()

    def overlay_lines(self) -> tuple[list, list[str]]:
        """(help rows (keys, what they do) for the top left — empty once hidden, status lines for the
        bottom left)."""
        from .controller import BINDINGS

        top = [("keys", "(H hides this)")] + list(BINDINGS) if self.controller.show_help else []
        return top, [self.controller.status(), self.fps_text()]

    def screenshot(self, path) -> None:
        """Write the last rendered frame (no overlay) to `path` as an sRGB PNG (atomic), through the
        scene's tone-map stage."""
        from ..render import write_png

        if self.last_image is None:
            raise RuntimeError("no frame rendered yet")
        write_png(self.last_image, path, self.controller.base_scene)


def overlay_image(width: int, height: int, lines: tuple[list, list[str]]) -> np.ndarray:
    """The overlay alone: (height, width, 4) uint8, transparent but for the text boxes of draw_overlay
    (composited over a frame by the present pass, it gives draw_overlay's picture)."""
    return draw_overlay(np.zeros((height, width, 4), np.uint8), lines)


def draw_overlay(rgba: np.ndarray, lines: tuple[list, list[str]]) -> np.ndarray:
    """Draw a two-column table (top left: rows of (key, text)) and text lines (bottom left) on an
    RGBA uint8 image, white on translucent black boxes; returns a new array."""
    from PIL import Image, ImageDraw, ImageFont

    rows, bottom = lines
    img = Image.fromarray(rgba, "RGBA")
    box = Image.new("RGBA", img.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(box)
    font = ImageFont.load_default()
    line_h = draw.textbbox((0, 0), "Ag", font=font)[3] + 2
    white, shade = (255, 255, 255, 255), (0, 0, 0, 150)
    if rows:
        col = 8 + max(draw.textlength(k, font=font) for k, _ in rows)
        width = col + max(draw.textlength(t, font=font) for _, t in rows)
        draw.rectangle((2, 2, 6 + width, 6 + line_h * len(rows)), fill=shade)
        for i, (k, t) in enumerate(rows):
            draw.text((4, 4 + i * line_h), k, font=font, fill=white)
            draw.text((4 + col, 4 + i * line_h), t, font=font, fill=white)
    bottom = [s for s in bottom if s]
    if bottom:
        y0 = img.size[1] - 4 - line_h * len(bottom)
        width = max(draw.textlength(t, font=font) for t in bottom)
        draw.rectangle((2, y0 - 2, 6 + width, img.size[1] - 2), fill=shade)
        for i, t in enumerate(bottom):
            draw.text((4, y0 + i * line_h), t, font=font, fill=white)
    return np.asarray(Image.alpha_composite(img, box))
