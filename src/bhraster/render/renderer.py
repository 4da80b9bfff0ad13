"""Renderer: one frame = projection -> adaptive subdivision -> raster -> readback.

    Renderer(flat=False, tables=None, level_cap=12, memory_budget_mib=1024, cull_px=8.0)
    renderer.render(scene, camera) -> (H, W, 3) float32 linear RGB;  renderer.last_stats: FrameStats

Black-hole mode needs the ray tables of every image order drawn (bhraster.tables.get_tables); flat mode
(straight rays, order 0 only) needs none. Pipelines are built once per Renderer; GPU copies of scene
objects are cached per object, so re-rendering a scene from another viewpoint only re-runs the passes.
"""

from __future__ import annotations

import struct
import sys
import time
from collections import deque
from dataclasses import asdict, dataclass, field

import numpy as np
import wgpu

from ..atomic import atomic_open
from ..colour import RADIANCE_CODES
from ..errors import InputError
from ..scene.objects import DirectionalLight
from ..wgsl_layout import bind_entries, layout_entries, pack_struct
from .gpu import GPUFault, get_device, gpu_fault, max_binding_size
from .projection import (FRAME_BYTES, PROJECT_WGSL, PVERT, ProjectionPass, TableBindings, dispatch_size, frame_uniform,
                         world_line_mode, world_lines)
from .packing import DrawKind, chunks, object_kind, pack_wverts
from .raster import MATERIAL, MESH_WGSL, POINT_STYLE, Draw, DrawPipeline, Raster
from .subdivision import INDIRECT_OFFSETS, Budget, FrameReports, Job, Subdivider
from .timing import GpuTimer

_ALL = wgpu.ShaderStage.COMPUTE | wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
#: Style and material buffers of the draws: bound as read-only storage, not as uniforms. Lavapipe inlines
#: uniform values that steer branches into the shader and compiles a variant per draw, keeping each one
#: (measured: +0.3-1 MiB resident memory and a recompilation per draw and frame).
_STYLE_USAGE = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST


@dataclass
class FrameStats:
    """What one frame did, summed over image orders (a primitive drawn in two orders counts twice).
    vertices_projected: base vertices × orders + vertices made by the subdivision; primitives_in /
    primitives_out: before / after subdivision (points: sprites); primitives_culled: dropped (invalid
    radius, no continuous image); einstein_fans: triangles cut into a fan of sectors about the pierce
    point of a singular half-axis (Einstein-ring fans); levels: deepest subdivision level; budget_hits:
    jobs that stopped early for lack of memory (drawn coarser but connected). paced: the subdivision was
    sized on the host level by level (the first frame of new objects, or after a frame ran out of room)
    instead of recorded whole. times_ms (host clock): host (encoding and submitting), readback (waiting
    for the image), total. gpu_ms: GPU time per stage (projection, subdivision, raster) from timestamp
    queries; empty where the adapter has no timestamp-query. A frame rendered without readback takes its
    counts and gpu_ms from the latest frame whose report came back (one or two frames earlier)."""

    vertices_projected: int = 0
    primitives_in: int = 0
    primitives_out: int = 0
    primitives_culled: int = 0
    einstein_fans: int = 0
    levels: int = 0
    budget_hits: int = 0
    times_ms: dict = field(default_factory=dict)
    gpu_ms: dict = field(default_factory=dict)
    paced: bool = False

    def as_dict(self) -> dict:
        """The stats as a plain dict (JSON-ready)."""
        return asdict(self)

    def summary(self) -> str:
        """One line: counts, then the host and GPU times."""
        gpu = ", ".join(f"{k} {v:.1f} ms" for k, v in self.gpu_ms.items()) or "no timestamp queries"
        if self.paced and self.gpu_ms:
            gpu += " (subdivision paced level by level on the host: not timed)"
        t = ", ".join(f"{k} {v:.1f} ms" for k, v in self.times_ms.items()) + f"; GPU {gpu}"
        return (f"vertices projected {self.vertices_projected}, primitives {self.primitives_in} -> "
                f"{self.primitives_out} (culled {self.primitives_culled}, levels {self.levels}, "
                f"budget hits {self.budget_hits}); {t}")


class _ObjectGPU:
    """GPU copies of one scene object: per image order a list of Jobs (chunks), its style/material bind
    group."""

    def __init__(self, r: "Renderer", obj, orders, line_id: int = 0):
        self.obj = obj
        self.line_id = line_id
        self.style = self.material = self.texture = None
        d = r.device
        kind = object_kind(obj)
        self.kind = kind.draw
        wv, prims = kind.pack(obj, line_id)
        if kind.style is not None:  # points and lines: a style buffer
            self.style = d.create_buffer_with_data(data=kind.style(obj).tobytes(), usage=_STYLE_USAGE)
            self.group1 = r.raster_style_group(self.style)
        else:  # meshes: a Material buffer (update_material) and the texture
            self.material = d.create_buffer(size=MATERIAL.size, usage=_STYLE_USAGE)
            self.texture, view = r.raster.texture(obj.material.texture)
            self.group1 = r.raster_material_group(self.material, view)
        pieces = chunks(wv, prims)
        self.jobs = {k: [Job(d, r.budget, self.kind, k, w, p) for w, p in pieces] for k in orders}
        self._draw_groups = {}
        self._index_buffers = {}

    def release(self):
        """Destroy every GPU buffer and texture of the object (its jobs, index buffers, style/material)."""
        for js in self.jobs.values():
            for j in js:
                j.release()
        for _, (_, buf) in self._index_buffers.values():
            buf.destroy()
        self._index_buffers.clear()
        self._draw_groups.clear()
        for res in (self.style, self.material, self.texture):
            if res is not None:
                res.destroy()
        self.style = self.material = self.texture = None

    def buffer_bytes(self) -> int:
        """Bytes of the GPU buffers of the object: jobs, index buffers, style or material."""
        n = sum(j.gpu_bytes() for js in self.jobs.values() for j in js)
        n += sum(buf.size for _, (_, buf) in self._index_buffers.values())
        return n + sum(b.size for b in (self.style, self.material) if b is not None)

    def update_material(self, device, lights, wire=None):
        """Write the Material buffer (mesh.wgsl); wire: linear RGB of the wireframe overlay, or None."""
        m = self.obj.material
        bb = self.obj.black_body
        light_rows = np.zeros((MATERIAL.field("lights").size // 16, 4), np.float32)  # (direction, colour) pairs
        for i, light in enumerate(lights[: len(light_rows) // 2]):
            light_rows[2 * i, :3] = -np.asarray(light.direction)
            light_rows[2 * i + 1, :3] = np.asarray(light.color) * light.intensity
        device.queue.write_buffer(self.material, 0, pack_struct(
            MATERIAL, MESH_WGSL, color=[*m.color, 1.0 if m.texture is not None else 0.0],
            bb=[RADIANCE_CODES[m.radiance] if bb else 0.0, 1.0 if m.emissive else 0.0, m.shininess,
                0.0 if m.double_sided else 1.0],
            phong=[m.ambient, m.diffuse, m.specular, min(len(lights), len(light_rows) // 2)], lights=light_rows,
            wire=[0.0] * 4 if wire is None else [*wire, 1.0]))

    def index_buffer(self, r: "Renderer", job: Job):
        """(index-pass bind group, index buffer) of a mesh job's indexed draw (raster.py), rebuilt when its
        triangle list or vertex pool was reallocated."""
        done, pverts = job.bufs["done"], job.bufs["pverts"]
        g = self._index_buffers.get(id(job))
        if g is None or g[0][0] is not done or g[0][1] is not pverts:  # (the key keeps the buffers alive)
            if g is not None:
                g[1][1].destroy()
            self._index_buffers[id(job)] = g = ((done, pverts), r.raster.index_buffer(done, job.counters, pverts))
        return g[1]

    def draw_group(self, r: "Renderer", job: Job):
        b = job.bufs
        names = ("wverts", "pverts") if job.kind == DrawKind.POINT else ("wverts", "pverts", "done")
        key = tuple(id(b[n]) for n in names)
        g = self._draw_groups.get(id(job))
        if g is None or g[0] != key:
            layout = r.raster.data2_layout if job.kind == DrawKind.POINT else r.raster.data3_layout
            grp = r.device.create_bind_group(layout=layout, entries=r.raster.draw_entries(
                job.kind, *(b[n] for n in names)))
            self._draw_groups[id(job)] = g = (key, grp)
        return g[1]


class Renderer:
    """GPU renderer of a Scene seen by a Camera near a Schwarzschild black hole (or in flat space).

    flat: straight rays, image order 0 only. tables: a TableSet (default: bhraster.tables.get_tables
    for the orders drawn). level_cap: maximum subdivision levels. memory_budget_mib: GPU memory the
    subdivision may take (every binding also stays <= the device's max binding size). cull_px: at the
    level cap, a primitive whose edge still needs splitting and spans more than this (pixels) has no
    continuous image and is culled. min_capacity: smallest initial length of the GPU lists (they grow
    ×2 on demand within the budget). samples: MSAA samples per pixel (1 or 4). einstein_fans: cut a
    triangle that a singular half-axis crosses into sectors about the pierce point (subdivide_common.wgsl;
    False: the paper's isotropic refinement down to level_cap there). edge_chords: draw a finished mesh
    edge whose midpoint misses its chord by Δ/4 or more as two chords (unbiased outlines; False: one
    chord per edge, fewer triangles).
    Attribute `wireframe` (default False): overlay the edges of the subdivided triangles of meshes in
    `wireframe_color` (linear RGB), as in the paper's Fig. 14.
    """

    def __init__(self, flat: bool = False, tables=None, level_cap: int = 12, memory_budget_mib: float = 1024,
                 cull_px: float = 8.0, device=None, min_capacity: int = 256, samples: int = 1,
                 einstein_fans: bool = True, edge_chords: bool = True):
        self.flat = bool(flat)
        self.device = device or get_device()
        self.level_cap = int(level_cap)
        self.cull_px = float(cull_px)
        self._tables = tables
        self._own_tables = tables is None
        d = self.device
        self.budget = Budget(memory_budget_mib * (1 << 20), max_binding_size(), min_capacity)
        # read-only storage, not uniform (project.wgsl: lavapipe recompiles shaders when inlined uniforms change)
        self.frame_layout = d.create_bind_group_layout(entries=layout_entries(PROJECT_WGSL, ("frame",), _ALL))
        self.frame_buf = d.create_buffer(size=FRAME_BYTES, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
        self.frame_group = d.create_bind_group(layout=self.frame_layout,
                                               entries=bind_entries(PROJECT_WGSL, {"frame": self.frame_buf}))
        self.tables = TableBindings(d, self.flat)
        self.projection = ProjectionPass(d, self.frame_layout, self.tables, self.flat)
        self.subdivider = Subdivider(d, self.frame_layout, self.tables, self.flat, self.level_cap,
                                     fans=einstein_fans, edge_chords=edge_chords)
        if samples not in (1, 4):
            raise InputError(f"samples (MSAA) must be 1 or 4, got {samples}")
        self.raster = Raster(d, self.frame_layout, samples)
        self._objects: dict[int, _ObjectGPU] = {}
        self._timer = GpuTimer(d)
        self._reports = FrameReports(d)
        self._in_flight: deque = deque()  # FrameReports of recorded frames without readback, oldest first
        self._gpu_ms: dict = {}  # GPU milliseconds per stage of the latest frame read back
        self.last_stats = FrameStats()
        #: Draw the edges of the triangles actually rasterized (after subdivision) over meshes.
        self.wireframe = False
        #: Draw meshes indexed (shared vertices shaded once; same pixels as the non-indexed draw, which
        #: the wireframe overlay uses).
        self.indexed_draw = True
        self.wireframe_color = (0.1, 1.0, 0.25)  # linear RGB
        #: Called with one line the first time a frame hits the memory budget (default: standard error).
        self.on_warning = lambda msg: print(f"bhraster: warning: {msg}", file=sys.stderr)
        self._budget_warned = False

    # -- bind groups used by _ObjectGPU ----------------------------------------------------------------
    def raster_style_group(self, buf):
        """(internal) Bind group 1 of a point or line draw: its style buffer (read-only storage) and the black-body LUT."""
        return self.device.create_bind_group(layout=self.raster.style_layout, entries=self.raster.style_entries(buf))

    def raster_material_group(self, buf, texture_view):
        """(internal) Bind group 1 of a mesh draw: material buffer (read-only storage), LUT, texture view,
        sampler."""
        return self.device.create_bind_group(layout=self.raster.material_layout,
                                             entries=self.raster.material_entries(buf, texture_view))

    # -- frame -----------------------------------------------------------------------------------------
    def orders_for(self, scene) -> tuple[int, ...]:
        """The image orders drawn for `scene`: its orders, or (0,) in flat space."""
        return (0,) if self.flat else tuple(scene.orders)

    def _ensure_tables(self, orders):
        if self.flat:
            return
        missing = [k for k in orders if k not in self.tables.groups]
        if missing:
            if self._tables is None or any(k not in self._tables for k in missing):
                if self._own_tables is False:
                    raise InputError(f"the ray tables given to the renderer lack image order(s) "
                                     f"{', '.join(map(str, missing))}")
                from ..tables import get_tables

                have = tuple(self._tables.orders) if self._tables is not None else ()
                self._tables = get_tables(orders=tuple(sorted(set(orders) | set(have))))
            self.tables.load(self._tables, missing)

    def _object(self, obj, orders, line_id: int = 0) -> _ObjectGPU:
        og = self._objects.get(id(obj))
        if og is None or og.obj is not obj or any(k not in og.jobs for k in orders) or og.line_id != line_id:
            if og is not None:
                og.release()
            og = self._objects[id(obj)] = _ObjectGPU(self, obj, orders, line_id)
        return og

    def buffer_bytes(self) -> int:
        """Bytes of the GPU buffers this renderer holds: the scene objects' (vertex pools, work
        lists, index buffers, styles), the frame uniform, the counter readback and the image readback
        (the ray tables and render targets are textures, not counted)."""
        n = sum(og.buffer_bytes() for og in self._objects.values())
        n += self.frame_buf.size + self.raster.buffer_bytes() + self._reports.held
        return n + (0 if self.subdivider._gather is None else self.subdivider._gather.size)

    def release(self) -> None:
        """Destroy the GPU copies of every scene object and the render targets (the pipelines and
        tables stay; the next render uploads the scene again)."""
        self._collect_reports(all_=True)
        for og in self._objects.values():
            og.release()
        self._objects.clear()
        self.raster.release_targets()
        self._reports.release()

    #: Frames without readback whose reports may be outstanding: beyond that many the oldest is waited
    #: for (the host runs at most this far ahead of the GPU).
    IN_FLIGHT = 3

    def _collect_reports(self, all_: bool = False) -> None:
        """Read the reports of earlier frames without readback that have come back (normally one or two
        frames late; all_: every one, waiting) and size the lists for the next frames by them."""
        while self._in_flight and (all_ or self._in_flight[0].ready() or len(self._in_flight) >= self.IN_FLIGHT):
            rep = self._in_flight.popleft()
            self._apply(rep.read(), paced=False)
            self._reports.give_back(rep)

    def _apply(self, result, paced: bool) -> bool:
        """Take a frame's reports (FrameReport.read) into the jobs: their statistics, and more room where
        a recorded frame ran out of it. Returns False when some list had to grow."""
        rows, self._gpu_ms = result
        if paced:  # sized on the host: the report gives the counts it already knows
            return True
        for j, counters, report in rows:
            if not j.released:
                self.subdivider.apply_report(j, report, counters)
        return all(j.sized for j, _, _ in rows if not j.released)

    def _frame_stats(self, ogs, orders, paced: bool) -> FrameStats:
        """The frame's statistics from its jobs (for a recorded frame without readback: as its latest
        report, read one or two frames later, left them)."""
        stats = FrameStats(paced=paced)
        for og in ogs:
            stats.primitives_in += og.obj.n_primitives * len(orders)
            for j in (j for k in orders for j in og.jobs[k]):
                stats.vertices_projected += j.n_base_verts
                if og.kind is DrawKind.POINT:
                    stats.primitives_out += j.n_base_verts
                    continue
                rep = j.reported
                stats.primitives_out += rep["done"]
                stats.primitives_culled += rep["culled"]
                stats.einstein_fans += rep["fans"]
                stats.levels = max(stats.levels, rep["levels"])
                stats.budget_hits += int(rep["budget_hit"])
                stats.vertices_projected += rep["verts"] - j.n_base_verts
        return stats

    def render(self, scene, camera, read_back: bool = True, present=None) -> np.ndarray | None:
        """Draw `scene` from `camera`; returns (H, W, 3) float32 linear RGB. Without read_back the frame is
        submitted and not waited for (None is returned; its statistics come back one or two frames
        later). present: called as present(encoder, frame_view, (width, height)) to encode more passes
        on the frame's linear colour target into the frame's command buffer (a live view's present
        pass, render/present.py). A lost or failing device raises GPUFault (one line; the renderer is
        then unusable). A scene around a spinning hole (scene.spin > 0) raises InputError in curved space:
        the rasterizer's projection is Schwarzschild's (bhraster raytrace draws it)."""
        if scene.spin and not self.flat:
            raise InputError(f"the GPU rasterizer draws the non-spinning hole only and this scene has spin "
                             f"{scene.spin:g}; draw it with bhraster raytrace (or render it with --flat)")
        try:
            image = self._render(scene, camera, read_back, present=present)
        except GPUFault:
            raise
        except wgpu.GPUError as exc:
            raise gpu_fault(exc) from None
        if self.last_stats.budget_hits and not self._budget_warned:
            self._budget_warned = True
            self.on_warning(f"the subdivision reached the GPU memory budget ({self.budget.total / 2**20:.0f} MiB): "
                            f"{self.last_stats.budget_hits} object(s) drawn coarser than {scene.subdivision_px:g} px "
                            f"(said once per renderer; raise memory_budget_mib for finer)")
        return image

    def _render(self, scene, camera, read_back: bool, paced: bool = False, present=None) -> np.ndarray | None:
        d = self.device
        orders = self.orders_for(scene)
        self._ensure_tables(orders)  # (first use: load or build the tables; not counted in the times)
        t0 = time.perf_counter()
        self._collect_reports()
        lights = list(scene.lights) or [DirectionalLight()]
        objs = [o for o in scene.objects if o.n_primitives > 0]
        worldlines, line_ids = world_lines(objs)
        wl_mode = world_line_mode(worldlines)  # the pipeline variant every pass of this frame uses
        d.queue.write_buffer(self.frame_buf, 0, frame_uniform(camera, scene.subdivision_px, self.cull_px, self.flat,
                                                              worldlines, orders))
        ogs = [self._object(o, orders, i) for o, i in zip(objs, line_ids)]
        keep = {id(o) for o in objs}
        for key in [k for k in self._objects if k not in keep]:  # objects of earlier scenes
            self._objects.pop(key).release()
        jobs = [j for og in ogs for k in orders for j in og.jobs[k]]
        sub_jobs = [j for j in jobs if j.kind != DrawKind.POINT]
        # a recorded frame needs lists sized by an earlier frame, and room for level 0 (else: paced)
        paced = paced or not all(j.sized for j in sub_jobs) or not self.subdivider.level0_fits(sub_jobs)
        if not paced:
            self.subdivider.begin(sub_jobs)
        timer = self._timer
        timer.begin_frame()
        # 1. projection of the base vertices, every order
        enc = d.create_command_encoder()
        cp = enc.begin_compute_pass(**timer.writes("projection"))
        cp.set_pipeline(self.projection.pipeline_for(wl_mode))
        for og in ogs:
            if og.kind is DrawKind.POINT:
                d.queue.write_buffer(og.style, POINT_STYLE.offset("size"), struct.pack("f", og.obj.material.size_px) +
                                     struct.pack("f", 1.0 if scene.magnification else 0.0))
        for j in jobs:
            cp.set_bind_group(0, self.frame_group)
            cp.set_bind_group(1, self.tables.group(j.order))
            cp.set_bind_group(2, self._project_group(j))
            cp.dispatch_workgroups(*dispatch_size(j.n_base_verts))
        cp.end()
        # 2. subdivision of lines and triangles: recorded here, or paced level by level
        if paced:
            d.queue.submit([enc.finish()])
            self.subdivider.run_paced(self.frame_group, sub_jobs, wl_mode)
            enc = d.create_command_encoder()
        else:
            cp = enc.begin_compute_pass(**timer.writes("subdivision"))
            self.subdivider.record(cp, self.frame_group, sub_jobs, wl_mode)
            cp.end()
        # 3. raster, all orders into one frame
        draws = []
        for og in ogs:
            if og.kind is DrawKind.TRI:
                og.update_material(d, lights, self.wireframe_color if self.wireframe else None)
            for j in (j for k in orders for j in og.jobs[k]):
                if og.kind is DrawKind.POINT:
                    draws.append(Draw(DrawPipeline(DrawKind.POINT), og.group1, og.draw_group(self, j),
                                      counts=(6, j.n_base_verts)))
                    continue
                single = og.kind is DrawKind.TRI and not og.obj.material.double_sided
                indexed = og.kind is DrawKind.TRI and self.indexed_draw and not self.wireframe
                draws.append(Draw(DrawPipeline(og.kind, indexed, single), og.group1, og.draw_group(self, j),
                                  indirect=j.indirect, offsets=INDIRECT_OFFSETS,
                                  index=og.index_buffer(self, j) if indexed else None))
        self.raster.draw(enc, self.frame_group, draws, camera.width, camera.height, scene.background,
                         **timer.writes("raster"))
        reports = self._reports.encode(enc, sub_jobs, timer)
        if present is not None:
            present(enc, self.raster.targets(camera.width, camera.height)[1], (camera.width, camera.height))
        if read_back:
            self.raster.copy_out(enc, camera.width, camera.height)
        d.queue.submit([enc.finish()])
        t1 = time.perf_counter()
        image = None
        if read_back:
            image = self.raster.read(camera.width, camera.height)
            ok = self._apply(reports.read(), paced)
            self._reports.give_back(reports)
            if not ok:  # a recorded frame ran out of room: this frame again, sized exactly
                return self._render(scene, camera, read_back, paced=True, present=present)
            if scene.exposure != 1.0:
                image *= scene.exposure
        else:
            reports.map()
            self._in_flight.append(reports)
        t2 = time.perf_counter()
        stats = self._frame_stats(ogs, orders, paced)
        stats.times_ms = {"host": 1e3 * (t1 - t0), "readback": 1e3 * (t2 - t1), "total": 1e3 * (t2 - t0)}
        stats.gpu_ms = dict(self._gpu_ms)
        self.last_stats = stats
        return image

    def project_points(self, positions, camera, order: int = 0, motion=None) -> dict:
        """Run only the projection pass on world points (N, 3) for one image order (with `motion`, a
        world line bound to them: the points at t = 0, seen at camera.time); returns float arrays:
        sky (N, 3) unit image directions on the viewer's sky, view (N, 3) directions in which the light
        leaves P towards V, redshift, magnification, length, pixel (N, 2) image pixel coordinates (NaN
        behind the camera) and drawable (bool)."""
        d = self.device
        self._ensure_tables((order,))
        pts = np.asarray(positions, float).reshape(-1, 3)
        lines = [] if motion is None else [motion]
        d.queue.write_buffer(self.frame_buf, 0, frame_uniform(camera, 1.0, self.cull_px, self.flat, lines, (order,)))
        job = Job(d, Budget(1 << 30, max_binding_size(), 16), DrawKind.POINT, order,
                  pack_wverts(pts, line_id=len(lines)), None)
        enc = d.create_command_encoder()
        cp = enc.begin_compute_pass()
        cp.set_pipeline(self.projection.pipeline_for(world_line_mode(lines)))
        cp.set_bind_group(0, self.frame_group)
        cp.set_bind_group(1, self.tables.group(order))
        cp.set_bind_group(2, self._project_group(job))
        cp.dispatch_workgroups(*dispatch_size(len(pts)))
        cp.end()
        d.queue.submit([enc.finish()])
        raw = np.frombuffer(d.queue.read_buffer(job.bufs["pverts"]), np.uint8).reshape(-1, PVERT.size)[: len(pts)]
        job.release()
        q = {name: raw[:, f.offset: f.offset + f.size].copy().view("<f4").astype(float) for name, f in PVERT.fields.items()}
        clip = q["clip"]
        with np.errstate(divide="ignore", invalid="ignore"):
            ndc = clip[:, :2] / clip[:, 3:4]
            pix = np.stack([(1 + ndc[:, 0]) * camera.width / 2, (1 - ndc[:, 1]) * camera.height / 2], -1)
        pix[clip[:, 3] <= 0] = np.nan
        sky, view, extra = q["sky"], q["view"], q["extra"]  # PVert (project.wgsl)
        return {"sky": sky[:, :3], "drawable": sky[:, 3] > 0.5, "view": view[:, :3], "redshift": view[:, 3],
                "magnification": extra[:, 0], "length": extra[:, 1], "angle": extra[:, 3], "pixel": pix}

    def _project_group(self, job: Job):
        key = ("project", id(job.bufs["wverts"]), id(job.bufs["pverts"]))
        g = job.project_group
        if g is None or g[0] != key:
            b = job.bufs
            grp = self.device.create_bind_group(layout=self.projection.layout,
                                                entries=self.projection.group_entries(job.info_project, b["wverts"], b["pverts"]))
            job.project_group = g = (key, grp)
        return g[1]


def encode_srgb(linear: np.ndarray) -> np.ndarray:
    """Linear RGB (clipped to [0, 1]) -> 8-bit sRGB (IEC 61966-2-1 transfer function)."""
    c = np.clip(np.nan_to_num(linear, nan=0.0), 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


def write_png(linear: np.ndarray, path, scene=None) -> None:
    """Write an sRGB-encoded PNG atomically (temporary file in the same folder, then rename); with a
    `scene`, through its tone-map stage first (bhraster.render.tonemap; ordinary scenes: unchanged)."""
    from PIL import Image

    from .tonemap import display_srgb

    with atomic_open(path, suffix=".png") as fh:
        Image.fromarray(display_srgb(linear, scene), "RGB").save(fh, format="PNG")


def render_to_png(scene, camera, path, flat: bool = False, renderer: Renderer | None = None) -> FrameStats:
    """Render one frame to an sRGB PNG at `path` (atomic write); returns the frame stats."""
    r = renderer or Renderer(flat=flat)
    write_png(r.render(scene, camera), path, scene)
    return r.last_stats
