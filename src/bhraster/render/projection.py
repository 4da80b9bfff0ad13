"""Projection: world vertices -> sky directions / clip positions, one compute pass per image order.

The per-frame uniform `Frame` (camera, thresholds) and the ray tables of each order (group 1) are built
here, as is the WGSL assembly shared by every pass:

    [tables/lookup.wgsl + rays_table.wgsl | rays_flat.wgsl] + project.wgsl + <pass>.wgsl

In black-hole mode the table lookup is tables/lookup.wgsl's `ray_lookup`, which interpolates with an
explicit fp32 8-tap trilinear scheme over textureLoad (no sampler, no float32-filterable feature):
hardware filtering quantises the weights to 8 bits (docs/tables.md).

Struct sizes, field offsets and binding numbers are read from the WGSL (bhraster.wgsl_layout): the
host packs Frame and PassInfo by field name and binds resources by their variable names.
"""

from __future__ import annotations

import math

import numpy as np
import wgpu

from .. import R_MAX, R_MIN
from ..errors import InputError
from ..scene.motion import MAX_KEYFRAMES, MAX_WORLDLINES
from ..wgsl_layout import bind_entries, layout_entries, pack_struct, shader_const, shader_text, struct_layout

WORKGROUP = 64
PROJECT_WGSL = shader_text("project.wgsl")
FRAME = struct_layout("Frame", PROJECT_WGSL)        # the per-frame parameters (group 0, `frame`)
PASS_INFO = struct_layout("PassInfo", PROJECT_WGSL)  # per-pass parameters of a job (`info`)
FRAME_BYTES = FRAME.size
WVERT_BYTES = struct_layout("WVert", PROJECT_WGSL).size
PVERT = struct_layout("PVert", PROJECT_WGSL)         # a projected vertex
PVERT_BYTES = PVERT.size
_read = shader_text


def pass_info(n: int, order: int, final_level: int = 0, n_edges: int = 0) -> bytes:
    """struct PassInfo (project.wgsl) of one pass over a job: n primitives (or vertices) in, image
    order, final_level (LEVEL_* of subdivision.py), unique edges of a mesh (its level 0)."""
    return pack_struct(PASS_INFO, PROJECT_WGSL, n=n, order=order, final_level=final_level, n_edges=n_edges)


def lookup_source() -> str:
    """The WGSL source of tables/lookup.wgsl (the table lookup of the black-hole passes)."""
    return shader_text("lookup.wgsl")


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


#: directions sampled on the shadow's edge for its rectangle, and the margin (px) added round them
SHADOW_EDGE_SAMPLES = int(shader_const("shadow.wgsl", "SHADOW_EDGE_SAMPLES"))
SHADOW_RECT_MARGIN_PX = float(shader_const("shadow.wgsl", "SHADOW_RECT_MARGIN_PX"))


def shadow_rect(camera, flat: bool = False) -> list[float]:
    """Frame.shadow_rect: pixels (x0, y0, x1, y1) of a rectangle that holds every pixel centre whose
    direction lies in the hole's shadow (shadow.wgsl), or [0, 0, 0, 0] (the whole picture) where no
    small rectangle is sure to ([0, 0, 0.25, 0.25]: no pixel, flat space or a shadow out of the picture).

    The shadow is the cone of angular radius psi_s round −V̂ in the static frame at V (shadow_cos).
    For psi_s < 90° its edge, aberrated into the viewer's frame (a circle on the sky again), is
    sampled at SHADOW_EDGE_SAMPLES directions and projected by the pixel formula; the rectangle is
    their bounding box plus SHADOW_RECT_MARGIN_PX (the chords between the samples cut inside the
    edge's image by about R (1 − cos(π/128)) = 3·10⁻⁴ R for an image of radius R px: 0.3 px at R =
    1000). The whole picture: psi_s ≥ 90° (v ≤ 1.5), an edge direction within 0.1 rad of
    the camera plane or behind it, or a shadow that holds the backward direction."""
    if flat:  # no shadow: a rectangle of no pixel
        return [0.0, 0.0, 0.25, 0.25]
    V = np.asarray(camera.position, float)
    v = float(np.linalg.norm(V))
    c = shadow_cos(v)
    if c <= 0.0:
        return [0.0, 0.0, 0.0, 0.0]
    axis = -V / v
    e1 = np.cross(axis, [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    t = np.linspace(0.0, 2.0 * np.pi, SHADOW_EDGE_SAMPLES, endpoint=False)[:, None]
    s = math.sqrt(1.0 - c * c)
    edge = c * axis + s * (np.cos(t) * e1 + np.sin(t) * e2)  # static frame
    fwd = camera.basis[2]
    edge = camera.from_static(edge)  # as the moving viewer sees it (aberration)
    back = camera.to_static(-fwd)  # the backward direction, in the static frame
    if back @ axis >= c or np.any(edge @ fwd < 0.1):
        return [0.0, 0.0, 0.0, 0.0]
    px = camera.pixel_of_direction(edge)
    x0, y0 = px.min(axis=0) - SHADOW_RECT_MARGIN_PX
    x1, y1 = px.max(axis=0) + SHADOW_RECT_MARGIN_PX
    x0, y0 = max(x0, 0.0), max(y0, 0.0)
    x1, y1 = min(x1, float(camera.width)), min(y1, float(camera.height))
    if x1 <= x0 or y1 <= y0:  # the shadow lies outside the picture: a rectangle of no pixel
        return [0.0, 0.0, 0.25, 0.25]
    return [float(x0), float(y0), float(x1), float(y1)]


def frame_uniform(camera, subdivision_px: float, cull_px: float, flat: bool = False, worldlines=(),
                  orders=()) -> bytes:
    """Pack struct Frame (project.wgsl) for a camera and the subdivision thresholds (pixels), field by
    field at the offsets the WGSL declares (little-endian, each field in its declared scalar type):

        eye            xyz V (world), w v = |V|
        right, up, fwd camera right, up, forward (world unit vectors; the moving viewer's rest frame)
        screen         width, height (px), 1/tan(fov/2)
        subdivision_px the subdivision threshold Δ (px)
        params         depth scale L0 = max(v, 1), r_min, r_max, cull length (px)
        axis_perp      xyz fixed unit vector ⟂ V̂; w cos of the shadow's radius, static frame (2: none, flat)
        boost          xyz viewer's 3-velocity β in the static frame at V (units of c; 0 static), w γ
        t_obs          coordinate time of the frame at V (camera.time)
        curved         1 curved space, 0 flat
        n_world_lines  number of world lines
        orders_drawn   the image orders drawn (bit k: order k)
        lines          WorldLine {kind, dir} each: scene/motion.py pack(), zeros unused
        keys           keyframes (t, X) shared by the Keyframes world lines (kind.y = first, z = count)
        shadow_rect    pixels (x0, y0, x1, y1) holding the shadow's image (shadow_rect; 0: whole picture)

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
    return pack_struct(
        FRAME, PROJECT_WGSL, eye=[*V, v], right=[*right, 0.0], up=[*up, 0.0], fwd=[*fwd, 0.0],
        screen=[camera.width, camera.height, 1.0 / camera.tan_half_fov], subdivision_px=subdivision_px,
        params=[max(v, 1.0), R_MIN, R_MAX, cull_px], axis_perp=[*perp, 2.0 if flat else shadow_cos(v)],
        boost=[*camera.velocity, camera.gamma], t_obs=camera.time, curved=0 if flat else 1,
        n_world_lines=len(worldlines), orders_drawn=sum(1 << int(k) for k in set(orders)),
        lines=packed, keys=keys, shadow_rect=shadow_rect(camera, flat))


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


_TABLES_WGSL = shader_text("lookup.wgsl") + "\n" + shader_text("rays_table.wgsl")
_TABLE_MAP = struct_layout("TableMap", _TABLES_WGSL)
_TABLE_VARS = ("table_map", "psi_tex", "aux_tex")  # group 1: TableMap, ψ and auxiliary 3D textures


class TableBindings:
    """Group 1 of the compute passes for each image order: TableMap uniform, psi and aux 3D textures
    (uploaded once). In flat mode the group is empty."""

    def __init__(self, device, flat: bool):
        self.device = device
        self.flat = flat
        entries = [] if flat else layout_entries(_TABLES_WGSL, _TABLE_VARS, wgpu.ShaderStage.COMPUTE)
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
            if len(m) != _TABLE_MAP.size:
                raise InputError(f"a ray table's TableMap has {len(m)} bytes, the shaders declare {_TABLE_MAP.size}")
            ubuf = self.device.create_buffer_with_data(data=m, usage=wgpu.BufferUsage.STORAGE)  # see rays_table.wgsl
            psi = self._texture3d(np.ascontiguousarray(t.psi, np.float32), "r32float", 4)
            aux = self._texture3d(np.ascontiguousarray(t.aux, np.float32), "rgba32float", 16)
            self.groups[k] = self.device.create_bind_group(layout=self.layout, entries=bind_entries(
                _TABLES_WGSL, {"table_map": ubuf, "psi_tex": psi.create_view(), "aux_tex": aux.create_view()}))

    def _texture3d(self, data: np.ndarray, fmt: str, texel_bytes: int):
        d, h, w = data.shape[:3]
        tex = self.device.create_texture(size=(w, h, d), dimension="3d", format=fmt,
                                         usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
        self.device.queue.write_texture({"texture": tex}, data, {"bytes_per_row": w * texel_bytes,
                                                                  "rows_per_image": h}, (w, h, d))
        return tex

    def group(self, order: int):
        return self.groups[0] if self.flat else self.groups[order]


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

    VARS = ("info", "wverts", "pverts")  # group 2: pass parameters, world and projected vertices

    def __init__(self, device, frame_layout, tables: TableBindings, flat: bool):
        self.device = device
        self.source = compute_source(("project_vertices.wgsl",), flat)
        self.layout = device.create_bind_group_layout(entries=layout_entries(
            self.source, self.VARS, wgpu.ShaderStage.COMPUTE))
        self._module = device.create_shader_module(code=self.source)
        self._playout = device.create_pipeline_layout(bind_group_layouts=[frame_layout, tables.layout, self.layout])
        self._pipelines = {}

    def group_entries(self, info, wverts, pverts) -> list[dict]:
        """Bind-group entries of group 2 for a job's PassInfo, WVert and PVert buffers."""
        return bind_entries(self.source, {"info": info, "wverts": wverts, "pverts": pverts})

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
