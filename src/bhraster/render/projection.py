"""Projection: world vertices -> sky directions / clip positions, one compute pass per image order.

The per-frame uniform `Frame` (camera, thresholds) and the ray tables of each order (group 1) are built
here, as is the WGSL assembly shared by every pass:

    [tables/lookup.wgsl + rays_table.wgsl | rays_flat.wgsl] + project.wgsl + <pass>.wgsl

In black-hole mode the table lookup is tables/lookup.wgsl's `ray_lookup`, which interpolates with an
explicit fp32 8-tap trilinear scheme over textureLoad (no sampler, no float32-filterable feature):
hardware filtering quantises the weights to 8 bits (docs/tables.md).
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import wgpu

from .. import R_MAX, R_MIN
from ..errors import InputError
from ..scene.motion import MAX_KEYFRAMES, MAX_WORLDLINES

SHADERS = Path(__file__).with_name("shaders")
WORKGROUP = 64
FRAME_BYTES = 9 * 16 + 8 * 32 + 64 * 16  # struct Frame (project.wgsl): 9 vec4 + 8 WorldLine + 64 keys
PASSINFO_BYTES = 16
WVERT_BYTES = 80   # struct WVert (project.wgsl)
PVERT_BYTES = 64   # struct PVert (project.wgsl)


@lru_cache(maxsize=None)
def _read(name: str) -> str:
    return (SHADERS / name).read_text()


def lookup_source() -> str:
    """The WGSL source of tables/lookup.wgsl (the table lookup of the black-hole passes)."""
    from ..tables import lookup_wgsl

    return lookup_wgsl()


def compute_source(pass_files: tuple[str, ...], flat: bool) -> str:
    """WGSL of a compute pass: ray model + projection library + the pass files."""
    head = _read("rays_flat.wgsl") if flat else lookup_source() + "\n" + _read("rays_table.wgsl")
    return "\n".join([head, _read("project.wgsl"), *(_read(f) for f in pass_files)])


def dispatch_size(n: int) -> tuple[int, int, int]:
    """Workgroups for n invocations of workgroup_size 64 (2D beyond 65535 groups; shaders use
    i = gid.x + gid.y·65535·64)."""
    groups = max(1, -(-n // WORKGROUP))
    if groups <= 65535:
        return groups, 1, 1
    return 65535, -(-groups // 65535), 1


def shadow_cos(v: float) -> float:
    """cos of the shadow's angular radius for a static viewer at radius v: sin psi_s = (3√3/2)·
    sqrt(1 − 1/v)/v, with psi_s > 90° inside the photon sphere (v < 1.5)."""
    s = min(1.0, 1.5 * math.sqrt(3.0) * math.sqrt(1.0 - 1.0 / v) / v)
    c = math.sqrt(1.0 - s * s)
    return c if v >= 1.5 else -c


def frame_uniform(camera, subdivision_px: float, cull_px: float, flat: bool = False, worldlines=(),
                  orders=()) -> bytes:
    """Pack struct Frame (project.wgsl) for a camera and the subdivision thresholds (pixels),
    1424 bytes = 89 vec4<f32>, little-endian float32:

        0 eye        xyz V (world), w v = |V|
        1 right      camera right (world unit vector; the moving viewer's rest frame)
        2 up         camera up
        3 fwd        camera forward
        4 screen     width, height (px), 1/tan(fov/2), subdivision threshold Δ (px)
        5 params     depth scale L0 = max(v, 1), r_min, r_max, cull length (px)
        6 axis_perp  xyz fixed unit vector ⟂ V̂; w cos of the shadow's radius, static frame (2: none, flat)
        7 boost      xyz viewer's 3-velocity β in the static frame at V (units of c; 0 static), w γ
        8 clock      x t_obs (coordinate time of the frame at V = camera.time), y 1 curved / 0 flat,
                     z number of world lines, w the image orders drawn (bit k: order k)
        9..24 lines  8 × WorldLine {kind, dir} (2 vec4 each): scene/motion.py pack(), zeros unused
        25..88 keys  64 keyframes (t, X) shared by the Keyframes world lines (kind.y = first, z = count)

    `worldlines`: at most 8 bound world lines (Orbit / Fall / Linear); a vertex with WVert.vel.w = i
    follows worldlines[i − 1]. `orders`: the image orders this frame draws (0..23)."""
    right, up, fwd = camera.basis
    V = np.asarray(camera.position, float)
    v = float(np.linalg.norm(V))
    vhat = V / v
    # A fixed perpendicular to V̂ for points on the axis O–V (any consistent choice works).
    ref = np.asarray(camera.up, float)
    perp = np.cross(vhat, ref)
    if np.linalg.norm(perp) < 1e-6:
        perp = np.cross(vhat, [1.0, 0.0, 0.0] if abs(vhat[0]) < 0.9 else [0.0, 1.0, 0.0])
    perp = np.cross(perp, vhat)
    perp /= np.linalg.norm(perp)
    packed, keys = pack_world_lines(worldlines)
    a = np.zeros((9 + 2 * MAX_WORLDLINES + MAX_KEYFRAMES, 4), np.float32)
    a[0, :3], a[0, 3] = V, v
    a[1, :3], a[2, :3], a[3, :3] = right, up, fwd
    a[4] = (camera.width, camera.height, 1.0 / camera.tan_half_fov, subdivision_px)
    a[5] = (max(v, 1.0), R_MIN, R_MAX, cull_px)
    a[6, :3] = perp
    a[6, 3] = 2.0 if flat else shadow_cos(v)
    a[7, :3] = camera.velocity
    a[7, 3] = camera.gamma
    a[8] = (camera.time, 0.0 if flat else 1.0, len(worldlines), float(sum(1 << int(k) for k in set(orders))))
    a[9: 9 + 2 * len(packed)] = packed.reshape(-1, 4)
    a[9 + 2 * MAX_WORLDLINES: 9 + 2 * MAX_WORLDLINES + len(keys)] = keys
    return a.tobytes()


def world_lines(objs) -> tuple[list, list[int]]:
    """World lines of the moving objects among `objs` (in scene order) and each object's line id as
    WVert.vel.w holds it (0: none, i: worldlines[i − 1])."""
    lines, ids = [], []
    for o in objs:
        if o.motion is not None:
            lines.append(o.motion)
        ids.append(0 if o.motion is None else len(lines))
    return lines, ids


def pack_world_lines(worldlines) -> tuple[np.ndarray, np.ndarray]:
    """(N, 8) float32 world lines and (M, 4) float32 keyframe pool as the Frame holds them (keyframed
    lines index the pool); InputError beyond the Frame's room."""
    if len(worldlines) > MAX_WORLDLINES:
        raise InputError(f"a scene may have at most {MAX_WORLDLINES} moving objects, got {len(worldlines)}")
    packed, keys = np.zeros((len(worldlines), 8), np.float32), []
    for i, wl in enumerate(worldlines):
        packed[i] = wl.pack(len(keys))
        if wl.keys is not None:
            keys.extend(wl.keys)
    if len(keys) > MAX_KEYFRAMES:
        raise InputError(f"the moving objects of a scene may have at most {MAX_KEYFRAMES} keyframes in all")
    return packed, np.asarray(keys, np.float32).reshape(-1, 4)


class TableBindings:
    """Group 1 of the compute passes for each image order: TableMap uniform, psi and aux 3D textures
    (uploaded once). In flat mode the group is empty."""

    def __init__(self, device, flat: bool):
        self.device = device
        self.flat = flat
        entries = []
        if not flat:
            tex = {"sample_type": wgpu.TextureSampleType.unfilterable_float, "view_dimension": "3d"}
            entries = [
                {"binding": 0, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "read-only-storage"}},
                {"binding": 1, "visibility": wgpu.ShaderStage.COMPUTE, "texture": tex},
                {"binding": 2, "visibility": wgpu.ShaderStage.COMPUTE, "texture": tex},
            ]
        self.layout = device.create_bind_group_layout(entries=entries)
        self.groups = {}
        if flat:
            self.groups[0] = device.create_bind_group(layout=self.layout, entries=[])

    def load(self, tables, orders) -> None:
        """Upload the tables of `orders` not loaded yet (tables[k]: .psi, .aux, .map_uniform())."""
        for k in orders:
            if self.flat or k in self.groups:
                continue
            t = tables[k]
            m = bytes(t.map_uniform())
            ubuf = self.device.create_buffer_with_data(data=m, usage=wgpu.BufferUsage.STORAGE)  # see rays_table.wgsl
            psi = self._texture3d(np.ascontiguousarray(t.psi, np.float32), "r32float", 4)
            aux = self._texture3d(np.ascontiguousarray(t.aux, np.float32), "rgba32float", 16)
            self.groups[k] = self.device.create_bind_group(layout=self.layout, entries=[
                {"binding": 0, "resource": {"buffer": ubuf, "offset": 0, "size": len(m)}},
                {"binding": 1, "resource": psi.create_view()},
                {"binding": 2, "resource": aux.create_view()},
            ])

    def _texture3d(self, data: np.ndarray, fmt: str, texel_bytes: int):
        d, h, w = data.shape[:3]
        tex = self.device.create_texture(size=(w, h, d), dimension="3d", format=fmt,
                                         usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        self.device.queue.write_texture({"texture": tex}, data, {"bytes_per_row": w * texel_bytes,
                                                                  "rows_per_image": h}, (w, h, d))
        return tex

    def group(self, order: int):
        return self.groups[0] if self.flat else self.groups[order]


def storage_entry(binding: int, read_only: bool, visibility=wgpu.ShaderStage.COMPUTE) -> dict:
    kind = "read-only-storage" if read_only else "storage"
    return {"binding": binding, "visibility": visibility, "buffer": {"type": kind}}


def uniform_entry(binding: int, visibility=wgpu.ShaderStage.COMPUTE) -> dict:
    return {"binding": binding, "visibility": visibility, "buffer": {"type": "uniform"}}


#: world_lines mode of frames whose world lines are all stationary flows (scene.motion.Rotation: the disc)
FLOW = "flow"


def world_line_mode(worldlines):
    """Pipeline variant a frame needs: False (no world lines), FLOW (only stationary flows) or True."""
    if not worldlines:
        return False
    return FLOW if all(m.stationary for m in worldlines) else True


def pipeline_constants(world_lines) -> dict:
    """Override constants of a compute pass (every one is built on project.wgsl, compute_source): world_lines
    False compiles the moving-object code out (frames without world lines), FLOW keeps only the
    stationary flows' velocity field (MOVING_WORLD_LINES = False), True keeps everything."""
    if world_lines is True:
        return {}
    return {"MOVING_WORLD_LINES": 0} if world_lines == FLOW else {"WORLD_LINES": 0}


class ProjectionPass:
    """Compute pipeline of project_vertices.wgsl: pverts[i] = project_vertex(wverts[i], order);
    pipeline_for(world_lines) gives the variant with or without the moving-object code."""

    def __init__(self, device, frame_layout, tables: TableBindings, flat: bool):
        self.device = device
        self.layout = device.create_bind_group_layout(entries=[
            storage_entry(0, True), storage_entry(1, True), storage_entry(2, False)])
        self._module = device.create_shader_module(code=compute_source(("project_vertices.wgsl",), flat))
        self._playout = device.create_pipeline_layout(bind_group_layouts=[frame_layout, tables.layout, self.layout])
        self._pipelines = {}

    def pipeline_for(self, world_lines):
        key = world_lines if world_lines == FLOW else bool(world_lines)
        if key not in self._pipelines:
            self._pipelines[key] = self.device.create_compute_pipeline(layout=self._playout, compute={
                "module": self._module, "entry_point": "main",
                "constants": pipeline_constants(key)})
        return self._pipelines[key]

    @property
    def pipeline(self):
        """The variant that handles every vertex (with the moving-object code)."""
        return self.pipeline_for(True)
