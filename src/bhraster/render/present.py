"""The present pass (present.wgsl): a renderer's linear frame tone-mapped into a canvas texture on the
GPU — exposure, the scene's tone curve, the sRGB transfer function, and an overlay image of text — so
that a live view shows each frame without reading it back. Scenes whose tone-map stage needs image
statistics (auto exposure, bloom: bhraster.render.tonemap) are tone-mapped on the host instead.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..wgsl_layout import bind_entries, layout_entries, pack_struct, shader_const, struct_layout
from .projection import _read

PRESENT_WGSL = _read("present.wgsl")
PARAMS = struct_layout("PresentParams", PRESENT_WGSL)
#: present.wgsl's codes of the tone curves, by the scene's `tonemap`
TONE_CODES = {"clip": float(shader_const("present.wgsl", "TONE_CLIP")),
              "aces": float(shader_const("present.wgsl", "TONE_ACES"))}
_OVERLAY_FORMAT = wgpu.TextureFormat.rgba8unorm


def presentable(scene) -> bool:
    """Whether the scene's tone-map stage runs in the present pass (no auto exposure, no bloom)."""
    return not getattr(scene, "auto_exposure", False) and not getattr(scene, "bloom", 0.0)


class Presenter:
    """Draws frames into textures of `target_format` (a canvas's). Its overlay is an (H, W, 4) uint8
    sRGB image with alpha at the canvas's size, composited over the frame (set_overlay)."""

    def __init__(self, device, target_format):
        self.device = device
        self.format = target_format
        module = device.create_shader_module(code=PRESENT_WGSL)
        vis = wgpu.ShaderStage.FRAGMENT
        self.layout = device.create_bind_group_layout(entries=layout_entries(
            PRESENT_WGSL, ("frame_tex", "params", "overlay_tex"), vis))
        self.pipeline = device.create_render_pipeline(
            layout=device.create_pipeline_layout(bind_group_layouts=[self.layout]),
            vertex={"module": module, "entry_point": "vs_main"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main", "targets": [{"format": target_format}]})
        self.params = device.create_buffer(size=PARAMS.size,
                                           usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
        self._overlay = None  # (texture, view, (w, h))
        self._empty = self._texture(1, 1)
        self._has_overlay = False
        self._groups: dict = {}

    def _texture(self, w: int, h: int):
        tex = self.device.create_texture(size=(w, h, 1), format=_OVERLAY_FORMAT,
                                         usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        return tex, tex.create_view(), (w, h)

    def set_overlay(self, rgba: np.ndarray | None) -> None:
        """The overlay of the next frames: (H, W, 4) uint8 (sRGB, straight alpha), or None for none."""
        if rgba is None:
            self._has_overlay = False
            return
        h, w = rgba.shape[:2]
        if self._overlay is None or self._overlay[2] != (w, h):
            if self._overlay is not None:
                self._overlay[0].destroy()
            self._overlay = self._texture(w, h)
            self._groups.clear()
        self.device.queue.write_texture({"texture": self._overlay[0]}, np.ascontiguousarray(rgba, np.uint8),
                                        {"bytes_per_row": 4 * w}, (w, h, 1))
        self._has_overlay = True

    def encode(self, enc, frame_view, frame_size: tuple[int, int], target_view, target_size: tuple[int, int],
               exposure: float = 1.0, tonemap: str = "clip") -> None:
        """Encode the present pass: the linear frame (view of frame_size pixels) into target_view."""
        overlay = self._overlay if self._has_overlay and self._overlay is not None else self._empty
        self.device.queue.write_buffer(self.params, 0, pack_struct(
            PARAMS, PRESENT_WGSL, tone=[exposure, TONE_CODES[tonemap], 1.0 if overlay is not self._empty else 0.0, 0.0],
            size=[*frame_size, *target_size]))
        key = (id(frame_view), id(overlay[1]))
        group = self._groups.get(key)
        if group is None:
            if len(self._groups) > 8:
                self._groups.clear()
            group = self._groups[key] = (frame_view, self.device.create_bind_group(
                layout=self.layout, entries=bind_entries(PRESENT_WGSL, {"frame_tex": frame_view, "params": self.params,
                                                                        "overlay_tex": overlay[1]})))
        rp = enc.begin_render_pass(color_attachments=[{"view": target_view, "load_op": "clear", "store_op": "store",
                                                        "clear_value": (0.0, 0.0, 0.0, 1.0)}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, group[1])
        rp.draw(3, 1)
        rp.end()
