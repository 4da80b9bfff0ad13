"""Adaptive subdivision on the GPU: per (object, image order) a worklist of primitives, refined level by
level with atomics (subdivide_triangles.wgsl / subdivide_lines.wgsl) until no edge splits.

Level 0 of a mesh runs per unique edge (subdivide_edges.wgsl: each shared midpoint projected once, the
split decision taken once) and then per triangle from those decisions (subdivide_triangles0.wgsl); the
levels after it run per triangle. A triangle whose image lies outside the picture by more than its
edges' midpoint deviation (+ 2 Δ) is culled at any level instead of being refined and drawn.

The level loop runs on the GPU: before each level L ≥ 1 an args pass (subdivide_args.wgsl) takes the
level's input count from the counters the level before left, decides whether the level may refine (its
worst case — worst_case(): 3 new vertices, 4 children and 4 drawn triangles per triangle at level 0, 4,
6 and 4 after it, where a triangle may become an Einstein-ring fan — fits every list) or is the last one,
and writes the level's indirect dispatch; after the last level it writes the indirect draw arguments.
A frame is recorded whole (Subdivider.record): its levels in one compute pass — as deep as the job's
frame before went and one level deeper — nothing read back, the lists at the capacity earlier frames
left them. A level that finds no room is the last one —
everything left is drawn as is, coarser but connected, since the split decision is per edge — and the
job's Report says how much room it wanted; the report comes back with the image, or one or two frames
later through mappable buffers (FrameReport), and the lists grow for the next frame. A frame is paced
(Subdivider.run_paced: one submit per level, the counters read back after each) when its jobs are
new or a report asked for room: the host then grows the lists (×2, contents copied) as each level
needs, up to the per-binding limit (device max binding size, ≤ 128 MiB) and the renderer's memory
budget; where that is impossible, or at the level cap, the level is the last one and the budget hit is
counted. A frame with readback whose recorded subdivision ran out of room is drawn again paced, so
every picture read back is the exactly sized one.

Lavapipe (CPU Vulkan) notes, measured: what cost milliseconds per level was (1) uniform buffers whose values steer branches — lavapipe inlines
them and recompiles the shader whenever they change, i.e. at every level and every switch between jobs
or image orders — so the per-pass parameters (PassInfo, Caps), the frame and the table map are bound as
read-only storage; (2) workgroupBarrier(), run as coroutine switches: slots are reserved with one
atomicAdd per invocation; (3) code in a branch that no invocation takes after an early return (the
moving-object projection): the passes are specialised with the WORLD_LINES pipeline constant.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..wgsl_layout import (bind_entries, layout_entries, pack_struct, shader_const, shader_text, struct_layout,
                           type_layout)
from .projection import FLOW, PVERT_BYTES, WVERT_BYTES, compute_source, dispatch_size, pass_info, pipeline_constants
from .timing import GpuTimer

_COMMON_WGSL = shader_text("subdivide_common.wgsl")
PRIM_BYTES = type_layout("vec4<u32>", _COMMON_WGSL).size  # a primitive of the work and done lists
_PROJECT_WGSL = shader_text("project.wgsl")
COUNTERS = struct_layout("Counters", _PROJECT_WGSL)  # the atomics a pass bumps
CAPS = struct_layout("Caps", _PROJECT_WGSL)          # capacities (entries) of the lists
_ARGS_WGSL = shader_text("subdivide_args.wgsl")
PLAN = struct_layout("Plan", _ARGS_WGSL)          # per job: worst cases, level cap, kind (the args pass)
REPORT = struct_layout("Report", _ARGS_WGSL)      # per job and frame: levels, room wanted, overflow
INDIRECT = struct_layout("Indirect", _ARGS_WGSL)  # per job: indirect dispatch and draw arguments
#: byte offsets of the indirect arguments in a job's Indirect buffer
INDIRECT_OFFSETS = {name: INDIRECT.offset(name) for name in ("dispatch", "draw", "indexed", "index_dispatch")}
KIND_LINE, KIND_TRI = (int(shader_const("subdivide_args.wgsl", n)) for n in ("KIND_LINE", "KIND_TRI"))
_USAGE = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST
#: Per-pass parameters (PassInfo, Caps): bound as read-only storage, not as uniforms. Lavapipe inlines
#: uniform values that steer branches into the shader and recompiles it (milliseconds for these shaders)
#: whenever they change: with uniforms, every level of every job cost one shader compilation.
_PARAMS = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST

#: PassInfo.final_level: refine further, or the last level (memory budget / level cap), project.wgsl
LEVEL_CONTINUE, LEVEL_FINAL_BUDGET, LEVEL_FINAL_CAP = (
    shader_const("project.wgsl", n) for n in ("LEVEL_CONTINUE", "LEVEL_FINAL_BUDGET", "LEVEL_FINAL_CAP"))


def worst_case(kind: str, level0: bool) -> tuple[int, int, int]:
    """(new vertices, children, drawn entries) at most per primitive in one level. A segment: 1, 2, 2
    (drawn as two chords). A triangle: 3, 4, 4 (all edges split, or finished with three two-chord edges,
    edge_bends in subdivide_common.wgsl: 4 triangles); after level 0 a triangle may become an
    Einstein-ring fan (4 vertices, 6 sectors), and a finished sector is drawn as 2 triangles with 2 new
    vertices, 3 with 3 when its outer edge bends: 4, 6, 4."""
    if kind != "tri":
        return 1, 2, 2
    return (3, 4, 4) if level0 else (4, 6, 4)


class Budget:
    """Bytes of GPU memory the subdivision buffers may take, and the per-binding limit."""

    def __init__(self, total_bytes: int, binding_bytes: int, min_entries: int = 256):
        self.min_entries = int(min_entries)  # smallest initial capacity of a list
        self.total = int(total_bytes)
        self.binding = int(binding_bytes)
        self.used = 0

    def take(self, nbytes: int, force: bool = False) -> bool:
        if not force and (nbytes > self.binding or self.used + nbytes > self.total):
            return False
        self.used += nbytes
        return True

    def give(self, nbytes: int):
        self.used -= nbytes


def unique_edges(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges of a triangle list: (edges (E, 2) uint32 with a < b, tri_edges (T, 3) with the
    index of edge e_j = (v_j, v_{j+1}) of every triangle)."""
    f = np.asarray(faces, np.int64)
    a = np.stack([f[:, 0], f[:, 1], f[:, 2]], 1)
    b = np.stack([f[:, 1], f[:, 2], f[:, 0]], 1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo * (int(f.max(initial=0)) + 1) + hi
    uniq, inverse = np.unique(key.ravel(), return_inverse=True)
    n = int(f.max(initial=0)) + 1
    edges = np.stack([uniq // n, uniq % n], 1).astype(np.uint32)
    return edges, inverse.reshape(-1, 3).astype(np.uint32)


def boundary_flags(tri_edges: np.ndarray, n_edges: int) -> np.ndarray:
    """(T,) uint32 w of base triangle entries (subdivide_common.wgsl entry_boundary): bit 2 + j set when
    edge e_j of the triangle belongs to no other triangle (the mesh's boundary)."""
    te = np.asarray(tri_edges, np.int64)
    alone = np.bincount(te.ravel(), minlength=n_edges)[te] == 1
    return (alone.astype(np.uint32) << np.array([2, 3, 4], np.uint32)).sum(axis=1).astype(np.uint32)


class Job:
    """GPU state of one object for one image order: vertex pool (world + projected), base primitives,
    two work lists (ping-pong) and the final list `done`. kind: 'tri', 'line' or 'point'."""

    def __init__(self, device, budget: Budget, kind: str, order: int, wverts: np.ndarray,
                 prims: np.ndarray | None):
        self.device, self.budget, self.kind, self.order = device, budget, kind, order
        self.n_base_verts = len(wverts)
        self.n_base_prims = 0 if prims is None else len(prims)
        self.info = device.create_buffer(size=len(pass_info(0, 0)), usage=_PARAMS)
        # the projection's PassInfo: fixed for the job (level 0's is written in the same submit)
        self.info_project = device.create_buffer(size=len(pass_info(0, 0)), usage=_PARAMS)
        device.queue.write_buffer(self.info_project, 0, pass_info(self.n_base_verts, order))
        self.caps_buf = device.create_buffer(size=CAPS.size, usage=_PARAMS)
        self.counters = device.create_buffer(size=COUNTERS.size, usage=_USAGE)
        self.plan = self.report = self.indirect = None
        if kind != "point":  # the GPU side of the level loop (subdivide_args.wgsl)
            self.plan = device.create_buffer(size=PLAN.size, usage=_PARAMS)
            self.report = device.create_buffer(size=REPORT.size, usage=_USAGE)
            self.indirect = device.create_buffer(size=INDIRECT.size, usage=_USAGE | wgpu.BufferUsage.INDIRECT)
        self.args_group = None
        #: the lists were sized by a host-paced frame and no report since asked for more room
        self.sized = False
        self.released = False
        self.record_levels = 0  # the levels after level 0 a recorded frame records (Subdivider.record_depth)
        self.bufs: dict[str, object] = {}
        self.caps = {"verts": 0, "work": 0, "done": 0}
        self.project_group = None  # (buffer key, bind group) of the projection pass (Renderer._project_group)
        # initial capacities: room for about one level of growth when the budget allows it, else only
        # what a frame drawn unsubdivided needs (taken beyond the budget; the level loop forces the rest)
        grow_v = 1 if kind == "point" else 4
        self._initial("verts", self.n_base_verts * grow_v, self.n_base_verts)
        if self.caps["verts"] < self.n_base_verts:
            from ..errors import InputError

            raise InputError(f"object too large: {self.n_base_verts} vertices, at most {self.caps['verts']} "
                             f"fit one storage binding on this device")
        device.queue.write_buffer(self.bufs["wverts"], 0, np.ascontiguousarray(wverts, np.float32).tobytes())
        self.n_edges = 0
        if kind == "tri":  # level 0 per unique edge: base = (v0, v1, v2, flags), (e0, e1, e2, 0) per triangle
            edges, tri_edges = unique_edges(prims)
            self.n_edges = len(edges)
            p = np.zeros((self.n_base_prims, 2, 4), np.uint32)
            p[:, 0, :3] = prims
            p[:, 0, 3] = boundary_flags(tri_edges, len(edges))
            p[:, 1, :3] = tri_edges
            self.base = device.create_buffer_with_data(data=p.tobytes(), usage=_USAGE)
            self.edges = device.create_buffer_with_data(data=np.ascontiguousarray(edges, np.uint32).tobytes(),
                                                        usage=_USAGE)
            self.edge_mid = device.create_buffer(size=_EDGE_MID_BYTES * max(self.n_edges, 1), usage=_USAGE)
        elif kind != "point":
            p = np.zeros((self.n_base_prims, 4), np.uint32)
            p[:, : prims.shape[1]] = prims
            self.base = device.create_buffer_with_data(data=p.tobytes(), usage=_USAGE)
        if kind != "point":
            self._initial("work", self.n_base_prims * 4, 0)
            self._initial("done", self.n_base_prims * 2, self.n_base_prims * (2 if kind == "line" else 1))
        self.groups = None
        self.reset()
        #: the latest subdivision results that came back: verts, done, culled, fans, levels, budget_hit
        self.keep_results()

    # -- buffers -----------------------------------------------------------------------------------
    def _initial(self, what: str, wanted: int, needed: int) -> None:
        """First allocation of `what`: `wanted` entries within the budget, else `needed` (at least
        budget.min_entries) beyond it."""
        floor = self.budget.min_entries
        if not self._alloc(what, max(wanted, floor), keep=0):
            self._alloc(what, max(needed, floor), keep=0, force=True)
    def _alloc(self, what: str, cap: int, keep: int, force: bool = False) -> bool:
        """(Re)allocate the buffers of `what` with capacity `cap`, copying the first `keep` entries
        (force: the initial allocation, taken even beyond the budget)."""
        names = {"verts": (("wverts", WVERT_BYTES), ("pverts", PVERT_BYTES)),
                 "work": (("work_a", PRIM_BYTES), ("work_b", PRIM_BYTES)),
                 "done": (("done", PRIM_BYTES),)}[what]
        if any(cap * stride > self.budget.binding for _, stride in names):
            cap = min(self.budget.binding // stride for _, stride in names)
        old_cap = self.caps[what]
        if cap <= old_cap:
            return False
        extra = sum((cap - old_cap) * stride for _, stride in names)
        if not self.budget.take(extra, force):
            return False
        made = []
        try:  # a device out of memory below the budget: this level is the last one (drawn coarser)
            for _, stride in names:
                made.append(self.device.create_buffer(size=cap * stride, usage=_USAGE))
        except wgpu.GPUError:
            for b in made:
                b.destroy()
            self.budget.give(extra)
            if force:
                raise
            return False
        enc = self.device.create_command_encoder()
        replaced = []
        for (name, stride), buf in zip(names, made):
            old = self.bufs.get(name)
            if old is not None:
                if keep > 0:
                    enc.copy_buffer_to_buffer(old, 0, buf, 0, keep * stride)
                replaced.append(old)
            self.bufs[name] = buf
        self.device.queue.submit([enc.finish()])
        for old in replaced:  # freed once the copy has run (wgpu keeps a destroyed buffer alive until then)
            old.destroy()
        self.caps[what] = cap
        self.groups = None
        return True

    def ensure(self, what: str, need: int, keep: int, force: bool = False) -> bool:
        """Capacity for `need` entries of `what` (growing ×2 at least), or False if the budget says no
        (force: exactly `need`, beyond the budget, still within one binding)."""
        if need <= self.caps[what]:
            return True
        if force:
            return self._alloc(what, need, keep, force=True) and need <= self.caps[what]
        return self._alloc(what, max(need, 2 * self.caps[what]), keep) and need <= self.caps[what]

    def _fixed_buffers(self) -> list:
        """The buffers of fixed size: parameters, counters, base primitives and edges."""
        return [b for b in (self.info, self.info_project, self.caps_buf, self.counters, self.plan, self.report, self.indirect,
                            getattr(self, "base", None), getattr(self, "edges", None), getattr(self, "edge_mid", None))
                if b is not None]

    def gpu_bytes(self) -> int:
        """Bytes of GPU buffers this job holds (vertex pool, lists, parameters, base primitives)."""
        return sum(b.size for b in self.bufs.values()) + sum(b.size for b in self._fixed_buffers())

    def release(self):
        """Destroy every GPU buffer of the job and return its share of the budget."""
        for what, per in (("verts", WVERT_BYTES + PVERT_BYTES), ("work", 2 * PRIM_BYTES), ("done", PRIM_BYTES)):
            self.budget.give(self.caps[what] * per)
            self.caps[what] = 0
        for b in [*self.bufs.values(), *self._fixed_buffers()]:
            b.destroy()
        self.bufs.clear()
        self.groups = self.project_group = self.args_group = None
        self.released = True

    # -- per frame ---------------------------------------------------------------------------------
    def reset(self):
        """Start of a frame: only the base vertices and primitives."""
        self.n_verts = self.n_base_verts
        self.n_in = self.n_base_prims
        self.n_done = 0
        self.n_culled = 0
        self.n_fans = 0  # Einstein-ring fans made (triangles cut into sectors), all levels
        self.levels = 0
        self.budget_hit = False
        self.src = "base"  # current input list: 'base', 'work_a' or 'work_b'

    def keep_results(self) -> None:
        """Keep this frame's subdivision results (`reported`: what the frame statistics show)."""
        self.reported = {"verts": self.n_verts, "done": self.n_done, "culled": self.n_culled, "fans": self.n_fans,
                         "levels": self.levels, "budget_hit": self.budget_hit}

    def dst(self) -> str:
        return "work_b" if self.src == "work_a" else "work_a"


_EDGE_MID_BYTES = type_layout("vec4<u32>", _COMMON_WGSL).size  # subdivide_edges.wgsl edge_mid entries
#: Group 2 of each pass: the resource variables it binds (binding numbers from the WGSL); 'work_in' and
#: 'work_out' are the ping-pong lists of a level, 'edges' / 'edge_mid' the unique edges of level 0.
_PASS_VARS = {
    "tri": ("info", "wverts", "pverts", "work_in", "work_out", "done", "counters", "caps"),
    "line": ("info", "wverts", "pverts", "work_in", "work_out", "done", "counters", "caps"),
    "edge": ("info", "wverts", "pverts", "counters", "caps", "edges", "edge_mid"),
    "tri0": ("info", "pverts", "work_in", "work_out", "done", "counters", "caps", "edge_mid"),
    "args": ("info", "counters", "caps", "plan", "report", "indirect"),
}


def counters_bytes(verts: int, work: int, done: int, culled: int, fans: int) -> bytes:
    """struct Counters (subdivide_common.wgsl) at the start of a level."""
    return pack_struct(COUNTERS, _PROJECT_WGSL, verts=verts, work=work, done=done, culled=culled, fans=fans)


def read_counters(data: bytes) -> dict:
    """Every field of one struct Counters read back (name -> int)."""
    words = np.frombuffer(bytes(data), "<u4")
    return {name: int(words[f.offset // 4]) for name, f in COUNTERS.fields.items()}


class Subdivider:
    """Compute pipelines of the subdivision passes and of the level loop's GPU side, and the level loop.

    A frame records level 0 of every job directly (its sizes are the base counts), then levels 1 .. K
    (record_depth: as deep as the job's last frame went and one more, at most level_cap) as an args pass (subdivide_args.wgsl `level`: sizes the level from the counters, or ends
    the job) and the level pass dispatched indirectly, then `finish` (the draw arguments). Two pacings of
    the same passes: `record` puts the levels into the caller's compute pass — nothing is read back,
    the lists keep their capacity for the frame, and a level that finds no room, or the last one
    recorded while work is left, stops the job (drawn coarser, reported for the next frame); `run_paced` submits level by level and reads the counters
    back after each, growing the lists exactly as needed (the first frame of new jobs, and whenever a
    report asked for more room)."""

    def __init__(self, device, frame_layout, tables, flat: bool, level_cap: int = 12, fans: bool = True,
                 edge_chords: bool = True):
        self.device = device
        self.tables = tables
        self.level_cap = int(level_cap)
        self.fans = bool(fans)  # Einstein-ring fans (EINSTEIN_FANS in subdivide_common.wgsl)
        self.edge_chords = bool(edge_chords)  # two-chord finished edges (EDGE_CHORDS, edge_bends)
        # tri/line: one level; level 0 of meshes: per unique edge (edge), then per triangle (tri0)
        passes = {"tri": "subdivide_triangles.wgsl", "line": "subdivide_lines.wgsl",
                  "edge": "subdivide_edges.wgsl", "tri0": "subdivide_triangles0.wgsl",
                  "args": "subdivide_args.wgsl"}
        self._sources = {kind: compute_source((name,) if kind == "args" else ("subdivide_common.wgsl", name), flat)
                         for kind, name in passes.items()}
        cs = wgpu.ShaderStage.COMPUTE
        self.layout = device.create_bind_group_layout(entries=layout_entries(self._sources["tri"], _PASS_VARS["tri"], cs))
        self._playout = device.create_pipeline_layout(bind_group_layouts=[frame_layout, tables.layout, self.layout])
        self._modules = {kind: device.create_shader_module(code=src) for kind, src in self._sources.items()}
        self.edge_layout = device.create_bind_group_layout(entries=layout_entries(
            self._sources["edge"], _PASS_VARS["edge"], cs))
        self.tri0_layout = device.create_bind_group_layout(entries=layout_entries(
            self._sources["tri0"], _PASS_VARS["tri0"], cs))
        self.args_layout = device.create_bind_group_layout(entries=layout_entries(
            self._sources["args"], _PASS_VARS["args"], cs))
        self._empty = device.create_bind_group_layout(entries=[])
        self._empty_group = device.create_bind_group(layout=self._empty, entries=[])
        self._layouts = {
            "edge": device.create_pipeline_layout(bind_group_layouts=[frame_layout, tables.layout, self.edge_layout]),
            "tri0": device.create_pipeline_layout(bind_group_layouts=[frame_layout, self._empty, self.tri0_layout])}
        args_layout = device.create_pipeline_layout(bind_group_layouts=[frame_layout, self._empty, self.args_layout])
        self._args = {ep: device.create_compute_pipeline(layout=args_layout, compute={
            "module": self._modules["args"], "entry_point": ep}) for ep in ("level", "finish")}
        self._pipelines = {}
        self._gather = None  # readback of every active job's counters after a paced level (grown on demand)

    def pipeline(self, kind: str, world_lines: bool):
        """Pipeline of one pass ('tri', 'line', or level 0 of meshes: 'edge', 'tri0'), with or without the
        moving-object code (built on first use)."""
        key = (kind, world_lines if world_lines == FLOW else bool(world_lines))
        if key not in self._pipelines:
            layout = self._layouts.get(kind, self._playout)
            self._pipelines[key] = self.device.create_compute_pipeline(layout=layout, compute={
                "module": self._modules[kind], "entry_point": "main",
                "constants": pipeline_constants(key[1]) | ({} if self.fans else {"EINSTEIN_FANS": 0})
                             | ({} if self.edge_chords else {"EDGE_CHORDS": 0})})
        return self._pipelines[key]

    def _group(self, job: Job, src: str, dst: str):
        key = (src, dst)
        if job.groups is None:
            job.groups = {}
        if key not in job.groups:
            b = job.bufs
            src_buf = job.base if src == "base" else b[src]
            res = {"info": job.info, "wverts": b["wverts"], "pverts": b["pverts"], "work_in": src_buf,
                   "work_out": b[dst], "done": b["done"], "counters": job.counters, "caps": job.caps_buf}
            job.groups[key] = self.device.create_bind_group(layout=self.layout,
                                                            entries=bind_entries(self._sources[job.kind], res))
        return job.groups[key]

    def _level0_groups(self, job: Job):
        """Bind groups of the two level-0 passes of a mesh job (edges, then triangles)."""
        if job.groups is None:
            job.groups = {}
        if "level0" not in job.groups:
            b = job.bufs

            def group(kind, layout, res):
                return self.device.create_bind_group(layout=layout, entries=bind_entries(self._sources[kind], res))

            job.groups["level0"] = (
                group("edge", self.edge_layout, {"info": job.info, "wverts": b["wverts"], "pverts": b["pverts"],
                                                 "counters": job.counters, "caps": job.caps_buf, "edges": job.edges,
                                                 "edge_mid": job.edge_mid}),
                group("tri0", self.tri0_layout, {"info": job.info, "pverts": b["pverts"], "work_in": job.base,
                                                 "work_out": b["work_a"], "done": b["done"], "counters": job.counters,
                                                 "caps": job.caps_buf, "edge_mid": job.edge_mid}))
        return job.groups["level0"]

    def _args_group(self, job: Job):
        if job.args_group is None:
            job.args_group = self.device.create_bind_group(layout=self.args_layout, entries=bind_entries(
                self._sources["args"], {"info": job.info, "counters": job.counters, "caps": job.caps_buf,
                                        "plan": job.plan, "report": job.report, "indirect": job.indirect}))
        return job.args_group

    # -- the level loop --------------------------------------------------------------------------------
    def _write_lists(self, j: Job) -> None:
        """The job's list capacities (Caps) as the passes see them."""
        self.device.queue.write_buffer(j.caps_buf, 0, pack_struct(CAPS, _PROJECT_WGSL, verts=j.caps["verts"],
                                                                  work=j.caps["work"], done=j.caps["done"]))

    def level0_fits(self, jobs: list[Job]) -> bool:
        """Whether level 0 (its input: the base list) refines every job within the lists' present capacity,
        as a recorded frame needs (else a paced frame must size it)."""
        def fits(j: Job) -> bool:
            new_verts, children, drawn = worst_case(j.kind, True)
            n = j.n_base_prims
            return (j.n_base_verts + new_verts * n <= j.caps["verts"] and children * n <= j.caps["work"]
                    and drawn * n <= j.caps["done"])

        return self.level_cap > 0 and all(fits(j) for j in jobs)

    def begin(self, jobs: list[Job], stop_level: int | None = None) -> None:
        """Start of a frame's subdivision: every job at its base counts, level 0 sized on the host (its
        input is the base list). stop_level: levels from this one on are the last one (paced frames
        decide it on the host); None: a recorded frame, whose jobs record the levels their latest frame
        needed and one more (record_depth), the last of them ending the job."""
        for j in jobs:
            j.reset()
            j.record_levels = self.record_depth(j)
            nv, nc, nd = worst_case(j.kind, False)
            self.device.queue.write_buffer(j.plan, 0, pack_struct(
                PLAN, _ARGS_WGSL, new_verts=nv, children=nc, drawn=nd, level_cap=self.level_cap,
                kind=KIND_TRI if j.kind == "tri" else KIND_LINE,
                stop_level=j.record_levels if stop_level is None else stop_level))
            self.device.queue.write_buffer(j.report, 0, pack_struct(REPORT, _ARGS_WGSL, levels=int(j.n_in > 0)))
            self.device.queue.write_buffer(j.info, 0, pass_info(j.n_in, j.order, LEVEL_CONTINUE, j.n_edges))
            self.device.queue.write_buffer(j.counters, 0, counters_bytes(j.n_verts, 0, 0, 0, 0))
            self._write_lists(j)

    def _dispatch_level0(self, cp, frame_group, j: Job, world_lines) -> None:
        cp.set_bind_group(0, frame_group)
        if j.kind == "tri":  # level 0 of a mesh: edges, then triangles
            g_edge, g_tri = self._level0_groups(j)
            cp.set_pipeline(self.pipeline("edge", world_lines))
            cp.set_bind_group(1, self.tables.group(j.order))
            cp.set_bind_group(2, g_edge)
            cp.dispatch_workgroups(*dispatch_size(j.n_edges))
            cp.set_pipeline(self.pipeline("tri0", world_lines))
            cp.set_bind_group(1, self._empty_group)
            cp.set_bind_group(2, g_tri)
            cp.dispatch_workgroups(*dispatch_size(j.n_in))
        else:
            cp.set_pipeline(self.pipeline(j.kind, world_lines))
            cp.set_bind_group(1, self.tables.group(j.order))
            cp.set_bind_group(2, self._group(j, "base", "work_a"))
            cp.dispatch_workgroups(*dispatch_size(j.n_in))

    def _dispatch_level(self, cp, frame_group, j: Job, level: int, world_lines) -> None:
        """Level ≥ 1 of a job: the args pass, then the level pass over the list the level before wrote."""
        cp.set_bind_group(0, frame_group)
        cp.set_pipeline(self._args["level"])
        cp.set_bind_group(1, self._empty_group)
        cp.set_bind_group(2, self._args_group(j))
        cp.dispatch_workgroups(1)
        src = "work_a" if level % 2 == 1 else "work_b"
        cp.set_pipeline(self.pipeline(j.kind, world_lines))
        cp.set_bind_group(1, self.tables.group(j.order))
        cp.set_bind_group(2, self._group(j, src, "work_b" if src == "work_a" else "work_a"))
        cp.dispatch_workgroups_indirect(j.indirect, INDIRECT_OFFSETS["dispatch"])

    def _dispatch_finish(self, cp, frame_group, j: Job) -> None:
        cp.set_bind_group(0, frame_group)
        cp.set_pipeline(self._args["finish"])
        cp.set_bind_group(1, self._empty_group)
        cp.set_bind_group(2, self._args_group(j))
        cp.dispatch_workgroups(1)

    def record_depth(self, j: Job) -> int:
        """The levels after level 0 a recorded frame records for job j: as deep as its latest frame went
        and one level deeper (input at levels 0 .. L − 1: levels 1 .. L + 1), at most the level cap; the
        last one recorded ends the job. A frame with input there (two levels deeper than the one before)
        is limited, and its report says so."""
        return min(self.level_cap, j.reported["levels"] + 1)

    def record(self, cp, frame_group, jobs: list[Job], world_lines=True) -> None:
        """The levels of every job into the compute pass cp (after level0_fits() and begin(); record_depth
        of them): nothing is read back; a level that finds no room, or the last one recorded while work
        is left, ends its job, and the job's Report says so."""
        for j in jobs:
            self._dispatch_level0(cp, frame_group, j, world_lines)
        for level in range(1, max((j.record_levels for j in jobs), default=0) + 1):
            for j in jobs:
                if level <= j.record_levels:
                    self._dispatch_level(cp, frame_group, j, level, world_lines)
        for j in jobs:
            self._dispatch_finish(cp, frame_group, j)

    def run_paced(self, frame_group, jobs: list[Job], world_lines=True) -> None:
        """Subdivide every job level by level, reading the counters back after each level and growing
        the lists as the next level needs (within the memory budget; a level that does not fit is the
        last one, drawn coarser but connected, and counted as a budget hit). Ends with `finish`."""
        self.begin(jobs, stop_level=self.level_cap + 1)
        for level in range(self.level_cap + 1):
            active = [j for j in jobs if j.n_in > 0]
            if not active:
                break
            again = self._paced_level(frame_group, active, level, world_lines, sized=())
            if again:  # level 0 again for the meshes whose bending edges were only counted
                self._paced_level(frame_group, again, level, world_lines, sized=again)
        enc = self.device.create_command_encoder()
        cp = enc.begin_compute_pass()
        for j in jobs:
            self._dispatch_finish(cp, frame_group, j)
            j.sized = True
            j.keep_results()
        cp.end()
        self.device.queue.submit([enc.finish()])

    def _paced_level(self, frame_group, active: list[Job], level: int, world_lines, sized) -> list[Job]:
        """One level of the active jobs, sized on the host: list sizes, passes, counters read back. Returns
        the meshes whose final level 0 must run again: their bending edges did not fit the budget, so this
        run only counted them (the edge pass writes no vertex beyond the list's capacity), and their vertex
        list is now sized to that count, beyond the budget. sized: jobs whose vertex list was so sized."""
        device = self.device
        finals, counted = [], []
        for j in active:
            final = LEVEL_FINAL_CAP if level == self.level_cap else LEVEL_CONTINUE
            new_verts, children, drawn = worst_case(j.kind, j.src == "base")
            if final == LEVEL_CONTINUE:
                keep_work = j.n_in if j.src != "base" else 0
                ok = (j.ensure("verts", j.n_verts + new_verts * j.n_in, j.n_verts)
                      and j.ensure("work", children * j.n_in, keep_work)
                      and j.ensure("done", j.n_done + drawn * j.n_in, j.n_done))
                if not ok:
                    final = LEVEL_FINAL_BUDGET
                    j.budget_hit = True
            if final != LEVEL_CONTINUE:  # the last level must fit whatever is left (beyond the budget)
                if j.kind == "tri" and j.src == "base":
                    # a final level 0 adds the midpoint of each edge that bends (subdivide_edges.wgsl):
                    # room for every edge within the budget, else a first run counts them
                    if j not in sized and not j.ensure("verts", j.n_verts + j.n_edges, j.n_verts):
                        counted.append(j)
                else:
                    j.ensure("verts", j.n_verts + new_verts * j.n_in, j.n_verts, force=True)
                j.ensure("done", j.n_done + drawn * j.n_in, j.n_done, force=True)
            finals.append(final)
            self._write_lists(j)
            if level == 0:
                device.queue.write_buffer(j.info, 0, pass_info(j.n_in, j.order, final, j.n_edges))
                device.queue.write_buffer(j.counters, 0, counters_bytes(j.n_verts, 0, j.n_done, j.n_culled, j.n_fans))
            elif final == LEVEL_FINAL_BUDGET:  # the args pass makes this level the last one
                device.queue.write_buffer(j.plan, PLAN.offset("stop_level"), np.uint32(level).tobytes())
        stride = COUNTERS.size
        size = stride * len(active)
        gather = self._gather
        if gather is None or gather.size < size:
            if gather is not None:
                gather.destroy()
            gather = self._gather = device.create_buffer(
                size=max(2 * size, 256), usage=wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST)
        enc = device.create_command_encoder()
        cp = enc.begin_compute_pass()
        for j in active:
            if level == 0:
                self._dispatch_level0(cp, frame_group, j, world_lines)
            else:
                self._dispatch_level(cp, frame_group, j, level, world_lines)
        cp.end()
        for i, j in enumerate(active):
            enc.copy_buffer_to_buffer(j.counters, 0, gather, stride * i, stride)
        device.queue.submit([enc.finish()])
        raw = device.queue.read_buffer(gather, 0, size)
        again = []
        for i, (j, final) in enumerate(zip(active, finals)):
            c = read_counters(raw[stride * i: stride * (i + 1)])
            if j in counted:  # only counted: size the vertex list, and run level 0 again
                j.ensure("verts", c["verts"], j.n_verts, force=True)
                self._write_lists(j)
                device.queue.write_buffer(j.counters, 0, counters_bytes(j.n_verts, 0, j.n_done, j.n_culled, j.n_fans))
                again.append(j)
                continue
            j.levels = level + 1
            j.n_verts = min(c["verts"], j.caps["verts"])
            j.n_done = min(c["done"], j.caps["done"])
            j.n_culled = c["culled"]
            j.n_fans = c["fans"]
            if final != LEVEL_CONTINUE:
                j.n_in = 0
            else:
                j.n_in = min(c["work"], j.caps["work"])
                j.src = j.dst()
        return again

    def apply_report(self, j: Job, report: dict, counters: dict) -> None:
        """What a recorded frame's Report (read back later) asks of job j: room for a level that stopped
        for lack of it (within the budget; a refusal is a budget hit, as in a paced frame) or for entries
        dropped past a capacity (beyond the budget, as the last level of a paced frame takes it). Any
        growth makes the next frame paced. Also the job's frame statistics."""
        j.levels = report["levels"]
        j.n_verts = min(counters["verts"], j.caps["verts"])
        j.n_done = min(counters["done"], j.caps["done"])
        j.n_culled, j.n_fans = counters["culled"], counters["fans"]
        j.budget_hit = False
        want = {"verts": report["want_verts"], "work": report["want_work"], "done": report["want_done"]}
        if report["limited"] or report["overflow"]:
            j.sized = False
            for what in ("verts", "work", "done"):
                keep = j.n_base_verts if what == "verts" else 0  # the base vertices stay
                if want[what] > j.caps[what] and not j.ensure(what, want[what], keep):
                    j.budget_hit = True
                    if report["overflow"]:
                        j.ensure(what, want[what], keep, force=True)
        j.keep_results()


def read_report(data: bytes) -> dict:
    """Every field of one struct Report (subdivide_args.wgsl) read back (name -> int)."""
    words = np.frombuffer(bytes(data), "<u4")
    return {name: int(words[f.offset // 4]) for name, f in REPORT.fields.items()}


#: bytes per job in a frame's report buffer: its Counters, then its Report
REPORT_STRIDE = -(-(COUNTERS.size + REPORT.size) // 16) * 16


class FrameReport:
    """One frame's subdivision results on their way back to the host: every job's Counters and Report,
    and the frame's GPU timestamps, copied into one mappable buffer at the end of the frame's commands.
    A frame with image readback reads it at once (read); the others map it without waiting (map) and
    are read a few frames later (FrameReports)."""

    def __init__(self, buf, jobs: list[Job], stages: tuple[int, ...]):
        self.buf, self.jobs, self.stages = buf, jobs, stages
        self.promise = None

    def map(self) -> None:
        """Start mapping (returns at once; the buffer is read when its frame is long finished)."""
        self.promise = self.buf.map_async(wgpu.MapMode.READ)

    def ready(self) -> bool:
        """Whether the mapping has completed, so that read() does not wait. (wgpu-py's promises have no
        public state: their thread event is set by the device's poller when the map completes.)"""
        event = getattr(self.promise, "_thread_event", None)
        return event is None or event.is_set()

    def read(self) -> tuple[list, dict]:
        """([(job, counters, report)], GPU milliseconds per stage); waits for the frame if it runs still."""
        if self.promise is None:
            self.buf.map_sync(wgpu.MapMode.READ)
        else:
            self.promise.sync_wait()
        raw = bytes(self.buf.read_mapped())
        self.buf.unmap()
        out = []
        for i, j in enumerate(self.jobs):
            at = i * REPORT_STRIDE
            out.append((j, read_counters(raw[at: at + COUNTERS.size]),
                        read_report(raw[at + COUNTERS.size: at + COUNTERS.size + REPORT.size])))
        return out, GpuTimer.milliseconds(raw[len(self.jobs) * REPORT_STRIDE:], self.stages)


class FrameReports:
    """The mappable buffers of the frames' reports (reused; one in use per frame in flight)."""

    def __init__(self, device):
        self.device = device
        self._free: list = []
        self.held = 0  # bytes of the buffers made

    def encode(self, enc, jobs: list[Job], timer) -> FrameReport:
        """Copy the jobs' Counters and Reports and the timestamps into a free buffer (in `enc`)."""
        size = max(len(jobs) * REPORT_STRIDE + timer.nbytes, 16)
        buf = next((b for b in self._free if b.size >= size), None)
        if buf is None:
            buf = self.device.create_buffer(size=max(size, 256), usage=wgpu.BufferUsage.COPY_DST
                                            | wgpu.BufferUsage.MAP_READ)
            self.held += buf.size
        else:
            self._free.remove(buf)
        for i, j in enumerate(jobs):
            enc.copy_buffer_to_buffer(j.counters, 0, buf, i * REPORT_STRIDE, COUNTERS.size)
            enc.copy_buffer_to_buffer(j.report, 0, buf, i * REPORT_STRIDE + COUNTERS.size, REPORT.size)
        return FrameReport(buf, jobs, timer.copy(enc, buf, len(jobs) * REPORT_STRIDE))

    def give_back(self, report: FrameReport) -> None:
        self._free.append(report.buf)

    def release(self) -> None:
        for b in self._free:
            b.destroy()
        self._free.clear()
        self.held = 0
