"""Raster: one render pass draws every job (all image orders) into one colour + depth target.

Depth is the normalised ray length written by the projection (clip.z = depth·w), so images of every
order share one depth test (`less`). Meshes and lines write depth; point sprites are added on top
(depth tested, not written, additive blending). Colour target rgba16float, linear; read back to numpy.

Each draw names its pipeline with a DrawPipeline (draw kind, indexed, single-sided).
Meshes are drawn indexed (DrawPipeline(TRI, indexed=True)): a compute pass in the same command buffer turns each job's
finished triangle list into a 32-bit index buffer (triangle_indices.wgsl), so the vertex stage shades
each pool vertex once rather than once per triangle corner, and turns triangles that cover no pixel
centre into zero-area ones (lavapipe, teapot at 1280×720: the raster stage −30 % CPU time from the
indexing; pixel-identical). The wireframe overlay needs per-corner barycentrics and keeps the
non-indexed draw (DrawPipeline(TRI): 3 vertices per triangle pulled from the list).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import wgpu

from ..colour import LUT_T_MAX, LUT_T_MIN, blackbody_lut
from ..wgsl_layout import bind_entries, layout_entries, struct_layout
from .packing import DrawKind
from .projection import _read

COLOR_FORMAT = wgpu.TextureFormat.rgba16float
DEPTH_FORMAT = wgpu.TextureFormat.depth32float
_VS = wgpu.ShaderStage.VERTEX
_VF = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT


#: Group 2 of the draws: world vertices, projected vertices and the drawn list, by variable name.
_DRAW_WGSL = {DrawKind.POINT: _read("points.wgsl"), DrawKind.LINE: _read("lines.wgsl"), DrawKind.TRI: _read("mesh.wgsl")}
_DRAW_VARS = {DrawKind.POINT: ("wverts", "pverts"), DrawKind.LINE: ("wverts", "pverts", "segs"),
              DrawKind.TRI: ("wverts", "pverts", "tris")}
#: Group 1 of the draws: a mesh's struct Material, a point sprite's struct PointStyle.
MESH_WGSL = _DRAW_WGSL[DrawKind.TRI]
MATERIAL = struct_layout("Material", MESH_WGSL)
POINT_STYLE = struct_layout("PointStyle", _DRAW_WGSL[DrawKind.POINT])


class Draw(NamedTuple):
    """One draw of the render pass: its pipeline, bind groups 1 (style or material) and 2 (vertices and
    drawn list), and its counts: `counts` (vertex count, instances) for a direct draw (point sprites),
    else the arguments the subdivision wrote on the GPU — `indirect`, a job's Indirect buffer
    (subdivide_args.wgsl) with its field `offsets` — and for an indexed mesh draw `index` = (index-pass
    bind group, index buffer)."""

    pipeline: "DrawPipeline"
    group1: object
    group2: object
    counts: tuple | None = None
    indirect: object = None
    offsets: dict | None = None
    index: tuple | None = None


class DrawPipeline(NamedTuple):
    """The raster pipeline of a draw: its draw kind, and for meshes whether it is drawn through an index
    buffer (indexed) and culls back faces (single_sided: mesh.wgsl SINGLE_SIDED)."""

    kind: DrawKind
    indexed: bool = False
    single_sided: bool = False


#: The order of the draws in the render pass: meshes, then lines, then point sprites.
DRAW_ORDER = {DrawKind.TRI: 0, DrawKind.LINE: 1, DrawKind.POINT: 2}


def render_source(name: str, blackbody: bool = True) -> str:
    """WGSL of a render pass: flat ray stubs (never called) + projection structs + black body + pass."""
    consts = f"const LUT_T_MIN: f32 = {LUT_T_MIN:.1f};\nconst LUT_T_MAX: f32 = {LUT_T_MAX:.1f};\n"
    bb = [consts, _read("blackbody.wgsl")] if blackbody else []
    return "\n".join([_read("rays_flat.wgsl"), _read("project.wgsl"), *bb, _read(name)])


class Raster:
    """Render pipelines (mesh, lines, points), the black-body LUT texture and the render targets.
    shadow_mask: the shadow is drawn after the meshes, black over the background and over every mesh
    fragment behind the horizon crossing of its ray (shadow.wgsl fs_mask); False: before everything,
    behind everything (fs_main)."""

    def __init__(self, device, frame_layout, samples: int = 1, shadow_mask: bool = True):
        self.device = device
        self.shadow_mask = bool(shadow_mask)
        self.samples = int(samples)  # MSAA samples per pixel (1 or 4), resolved before readback
        lut = blackbody_lut()
        self.lut = device.create_texture(size=(len(lut), 1, 1), dimension="1d", format="rgba32float",
                                         usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        device.queue.write_texture({"texture": self.lut}, lut.astype(np.float32),
                                   {"bytes_per_row": len(lut) * 16}, (len(lut), 1, 1))
        self.lut_view = self.lut.create_view()
        # group 1: style (points, lines) or material (meshes) and the black-body LUT; group 2: the vertices
        # and the drawn list, at the bindings points.wgsl / lines.wgsl / mesh.wgsl declare
        self.style_layout = device.create_bind_group_layout(entries=layout_entries(
            _read("points.wgsl"), ("style", "lut"), _VF))
        _FS = wgpu.ShaderStage.FRAGMENT
        self.material_layout = device.create_bind_group_layout(entries=layout_entries(
            _read("mesh.wgsl"), ("mat", "lut", "tex", "samp"), {"mat": _VF, "lut": _VF, "tex": _FS, "samp": _FS}))
        self.data3_layout = device.create_bind_group_layout(entries=layout_entries(
            _read("mesh.wgsl"), _DRAW_VARS[DrawKind.TRI], _VS))
        self.data2_layout = device.create_bind_group_layout(entries=layout_entries(
            _read("points.wgsl"), _DRAW_VARS[DrawKind.POINT], _VS))
        self.sampler = device.create_sampler(mag_filter="linear", min_filter="linear",
                                             address_mode_u="repeat", address_mode_v="clamp-to-edge")
        white = device.create_texture(size=(1, 1, 1), format="rgba8unorm-srgb",
                                      usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        device.queue.write_texture({"texture": white}, bytes([255] * 4), {"bytes_per_row": 4}, (1, 1, 1))
        self.white_view = white.create_view()
        add = {"operation": "add", "src_factor": "one", "dst_factor": "one"}
        # meshes: indexed or not, double- or single-sided (mesh.wgsl SINGLE_SIDED: a shader that may
        # discard loses the early depth test on llvmpipe)
        mesh = {DrawPipeline(DrawKind.TRI, indexed, single): self._pipeline(
                    "mesh.wgsl", self.material_layout, self.data3_layout, True, None, frame_layout,
                    vertex_entry="vs_indexed" if indexed else "vs_main", constants={"SINGLE_SIDED": single})
                for indexed in (False, True) for single in (False, True)}
        self.pipelines = {
            **mesh,
            DrawPipeline(DrawKind.LINE): self._pipeline("lines.wgsl", self.style_layout, self.data3_layout, True,
                                                        None, frame_layout),
            DrawPipeline(DrawKind.POINT): self._pipeline("points.wgsl", self.style_layout, self.data2_layout, False,
                                                         {"color": add, "alpha": add}, frame_layout),
        }
        module = device.create_shader_module(code=render_source("shadow.wgsl", blackbody=False))
        shadow_layout = device.create_pipeline_layout(bind_group_layouts=[frame_layout])

        def fullscreen(entry: str, depth_write: bool):  # two triangles over the shadow (shadow.wgsl)
            return device.create_render_pipeline(
                layout=shadow_layout, vertex={"module": module, "entry_point": "vs_main", "buffers": []},
                primitive={"topology": "triangle-list", "cull_mode": "none"},
                depth_stencil={"format": DEPTH_FORMAT, "depth_write_enabled": depth_write, "depth_compare": "less"},
                multisample={"count": self.samples},
                fragment={"module": module, "entry_point": entry, "targets": [{"format": COLOR_FORMAT}]})

        self.shadow = fullscreen("fs_main", True)  # behind everything, drawn first
        self.mask = fullscreen("fs_mask", False)  # the exact mask, after the meshes
        # triangle list -> index buffer (triangle_indices.wgsl), run before the render pass; triangles
        # covering no pixel centre become zero-area ones (only with one sample per pixel)
        self.index_layout = device.create_bind_group_layout(entries=layout_entries(
            _read("triangle_indices.wgsl"), ("tris", "counters", "indices", "pverts"), wgpu.ShaderStage.COMPUTE))
        index_src = "\n".join([_read("rays_flat.wgsl"), _read("project.wgsl"),
                               f"const CULL_EMPTY: bool = {'true' if self.samples == 1 else 'false'};",
                               _read("triangle_indices.wgsl")])
        self.index_pipeline = device.create_compute_pipeline(
            layout=device.create_pipeline_layout(bind_group_layouts=[frame_layout, self.index_layout]),
            compute={"module": device.create_shader_module(code=index_src), "entry_point": "main"})
        self._targets = {}
        self._staging = None  # readback buffer of the colour target (kept while the frame size stays)

    def _pipeline(self, name, group1, group2, depth_write, blend, frame_layout, vertex_entry="vs_main",
                  constants=None):
        d = self.device
        module = d.create_shader_module(code=render_source(name))
        fragment = {"module": module, "entry_point": "fs_main",
                    "targets": [{"format": COLOR_FORMAT, "blend": blend}]}
        if constants:
            fragment["constants"] = constants
        return d.create_render_pipeline(
            layout=d.create_pipeline_layout(bind_group_layouts=[frame_layout, group1, group2]),
            vertex={"module": module, "entry_point": vertex_entry, "buffers": []},
            primitive={"topology": "triangle-list", "cull_mode": "none"},
            depth_stencil={"format": DEPTH_FORMAT, "depth_write_enabled": depth_write,
                           "depth_compare": "less" if depth_write else "less-equal"},
            multisample={"count": self.samples},
            fragment=fragment,
        )

    def texture(self, image: np.ndarray | None):
        """(texture, view) of a sampled sRGB texture for an H×W×3/4 uint8 image (None: (None, the shared
        1×1 white view)); the caller destroys the texture when its object goes."""
        if image is None:
            return None, self.white_view
        h, w = image.shape[:2]
        rgba = np.empty((h, w, 4), np.uint8)
        rgba[..., :3] = image[..., :3]
        rgba[..., 3] = image[..., 3] if image.shape[2] == 4 else 255
        tex = self.device.create_texture(size=(w, h, 1), format="rgba8unorm-srgb",
                                         usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        self.device.queue.write_texture({"texture": tex}, rgba, {"bytes_per_row": w * 4}, (w, h, 1))
        return tex, tex.create_view()

    def targets(self, width: int, height: int):
        key = (width, height)
        if key not in self._targets:
            self.release_targets()
            # (sampled by the present pass of a live view, render/present.py)
            usage = wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC | wgpu.TextureUsage.TEXTURE_BINDING
            n = self.samples
            color = self.device.create_texture(size=(width, height, 1), format=COLOR_FORMAT, usage=usage)
            depth = self.device.create_texture(size=(width, height, 1), format=DEPTH_FORMAT, sample_count=n,
                                               usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
            msaa = None
            if n > 1:
                msaa = self.device.create_texture(size=(width, height, 1), format=COLOR_FORMAT, sample_count=n,
                                                  usage=wgpu.TextureUsage.RENDER_ATTACHMENT).create_view()
            self._targets[key] = (color, color.create_view(), depth.create_view(), msaa)
        return self._targets[key]

    def release_targets(self) -> None:
        """Destroy the render targets and the readback buffer (recreated at the next frame's size)."""
        for color, _, _, _ in self._targets.values():
            color.destroy()
        self._targets.clear()
        if self._staging is not None:
            self._staging.destroy()
            self._staging = None

    def buffer_bytes(self) -> int:
        """Bytes of the GPU buffers the raster holds across frames (the readback buffer)."""
        return 0 if self._staging is None else self._staging.size

    def index_buffer(self, done, counters, pverts):
        """(bind group of the index pass, index buffer) for a mesh job's triangle list `done` (vec4<u32> per
        triangle), its counters (the final `done` count is read on the GPU) and projected vertices."""
        buf = self.device.create_buffer(size=max(12 * (done.size // 16), 12), usage=wgpu.BufferUsage.STORAGE |
                                        wgpu.BufferUsage.INDEX | wgpu.BufferUsage.COPY_SRC)
        group = self.device.create_bind_group(layout=self.index_layout, entries=bind_entries(
            _read("triangle_indices.wgsl"), {"tris": done, "counters": counters, "indices": buf, "pverts": pverts}))
        return group, buf

    def style_entries(self, style) -> list[dict]:
        """Bind-group entries of group 1 of a point or line draw: its style buffer and the black-body LUT."""
        return bind_entries(_read("points.wgsl"), {"style": style, "lut": self.lut_view})

    def material_entries(self, material, texture_view) -> list[dict]:
        """Bind-group entries of group 1 of a mesh draw: material buffer, LUT, texture view, sampler."""
        return bind_entries(_read("mesh.wgsl"), {"mat": material, "lut": self.lut_view, "tex": texture_view,
                                                 "samp": self.sampler})

    def draw_entries(self, kind: DrawKind, wverts, pverts, drawn=None) -> list[dict]:
        """Bind-group entries of group 2 of a draw of `kind`: world and projected
        vertices and (lines, meshes) the list of drawn primitives."""
        names = _DRAW_VARS[kind]
        return bind_entries(_DRAW_WGSL[kind], dict(zip(names, (wverts, pverts, drawn))))

    def draw(self, enc, frame_group, draws: list[Draw], width: int, height: int, background,
             timestamp_writes=None) -> None:
        """Encode the frame's draws into `enc` (the caller submits): the index passes of indexed mesh draws,
        then one render pass with the draws in DRAW_ORDER (meshes and lines before points) and the
        shadow. timestamp_writes: of the render pass (GPU timing), or None."""
        color, cview, dview, msaa = self.targets(width, height)
        indexed = [d for d in draws if d.pipeline.indexed]
        if indexed:  # index buffers from the triangle lists, before the render pass
            cp = enc.begin_compute_pass()
            cp.set_pipeline(self.index_pipeline)
            cp.set_bind_group(0, frame_group)
            for d in indexed:
                cp.set_bind_group(1, d.index[0])
                cp.dispatch_workgroups_indirect(d.indirect, d.offsets["index_dispatch"])
            cp.end()
        attachment = {"view": cview, "load_op": "clear", "store_op": "store", "clear_value": (*background, 1.0)}
        if msaa is not None:
            attachment.update(view=msaa, resolve_target=cview, store_op="discard")
        extra = {} if timestamp_writes is None else {"timestamp_writes": timestamp_writes}
        rp = enc.begin_render_pass(
            color_attachments=[attachment],
            depth_stencil_attachment={"view": dview, "depth_load_op": "clear", "depth_store_op": "store",
                                      "depth_clear_value": 1.0}, **extra)
        if not self.shadow_mask:
            self._draw_fullscreen(rp, self.shadow, frame_group)
        masked = not self.shadow_mask  # the mask goes between the meshes and the lines and points
        for d in sorted(draws, key=lambda d: DRAW_ORDER[d.pipeline.kind]):
            if not masked and DRAW_ORDER[d.pipeline.kind] > 0:
                self._draw_fullscreen(rp, self.mask, frame_group)
                masked = True
            if d.counts is not None and 0 in d.counts:
                continue
            rp.set_pipeline(self.pipelines[d.pipeline])
            rp.set_bind_group(0, frame_group)
            rp.set_bind_group(1, d.group1)
            rp.set_bind_group(2, d.group2)
            if d.counts is not None:
                rp.draw(*d.counts)
            elif d.index is not None:
                rp.set_index_buffer(d.index[1], wgpu.IndexFormat.uint32)
                rp.draw_indexed_indirect(d.indirect, d.offsets["indexed"])
            else:
                rp.draw_indirect(d.indirect, d.offsets["draw"])
        if not masked:
            self._draw_fullscreen(rp, self.mask, frame_group)
        rp.end()

    @staticmethod
    def _draw_fullscreen(rp, pipeline, frame_group) -> None:
        """One pass of shadow.wgsl over the shadow's rectangle (Frame.shadow_rect): the shadow behind
        everything, or the exact mask."""
        rp.set_pipeline(pipeline)
        rp.set_bind_group(0, frame_group)
        rp.draw(6, 1)

    def copy_out(self, enc, width: int, height: int) -> None:
        """Encode the copy of the colour target into the readback buffer (read with read())."""
        color = self.targets(width, height)[0]
        padded = -(-width * 8 // 256) * 256
        if self._staging is None or self._staging.size != padded * height:
            if self._staging is not None:
                self._staging.destroy()
            self._staging = self.device.create_buffer(size=padded * height,
                                                      usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)
        enc.copy_texture_to_buffer({"texture": color}, {"buffer": self._staging, "offset": 0, "bytes_per_row": padded,
                                                        "rows_per_image": height}, (width, height, 1))

    def read(self, width: int, height: int) -> np.ndarray:
        """The colour target as float32 (height, width, 3), linear RGB, from the readback buffer (after
        copy_out was submitted; waits for it)."""
        row = width * 8
        padded = -(-row // 256) * 256
        buf = self._staging
        buf.map_sync(wgpu.MapMode.READ)
        data = np.frombuffer(buf.read_mapped(), np.uint8).reshape(height, padded)[:, :row].copy()
        buf.unmap()
        return data.view(np.float16).reshape(height, width, 4)[..., :3].astype(np.float32)
