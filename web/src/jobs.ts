// GPU state of the subdivision (bhraster/render/subdivision.py Budget and Job): per object chunk and image
// order a vertex pool (world + projected), base primitives, two work lists (ping-pong) and the final
// list, grown ×2 within a memory budget and the per-binding limit; for meshes also the unique edges of
// the base mesh and their level-0 decisions (subdivide_edges.wgsl -> subdivide_triangles0.wgsl), and the
// buffers of the level loop's GPU side (subdivide_args.wgsl: Plan, Report, the indirect arguments).
import { structLayout } from "./frame";
import { PROJECT_WGSL, SHADERS } from "./shaders";
import { type Layout, packU32, typeLayout, wgslConst } from "./wgsl_layout";
import type { Piece } from "./scene";

export const WORKGROUP = 64;
export const WVERT_BYTES = structLayout("WVert").size; // 80 (project.wgsl)
export const PVERT_BYTES = structLayout("PVert").size; // 64
if (WVERT_BYTES !== 80) throw new Error("project.wgsl's struct WVert changed size; update scene.ts's packer (renderer._wverts)");
export const PRIM_BYTES = typeLayout("vec4<u32>", PROJECT_WGSL).size; // a work / done list entry
export const STORAGE = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST;
/** Per-pass parameters (PassInfo, Caps): bound as storage or uniform (shaders.ts bind mode). */
export const PARAMS = GPUBufferUsage.UNIFORM | GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST;

/** PassInfo.final_level (project.wgsl): refine further, or the last level (memory budget / level cap). */
export const [LEVEL_CONTINUE, LEVEL_FINAL_BUDGET, LEVEL_FINAL_CAP] =
  ["LEVEL_CONTINUE", "LEVEL_FINAL_BUDGET", "LEVEL_FINAL_CAP"].map((n) => wgslConst(n, PROJECT_WGSL) as number);
/** struct Counters (project.wgsl, storage rules): read back after every paced level, and with each
 * frame's report. */
export const COUNTERS = structLayout("Counters", PROJECT_WGSL, "storage");
/** struct PassInfo and struct Caps (project.wgsl), bound as storage or uniform. */
export const PASS_INFO = structLayout("PassInfo", PROJECT_WGSL), CAPS = structLayout("Caps", PROJECT_WGSL);
const ARGS_WGSL = SHADERS["subdivide_args.wgsl"];
/** subdivide_args.wgsl (subdivision.py PLAN, REPORT, INDIRECT): per job the worst cases, level cap, draw
 * kind and stop level of the args pass; per job and frame what the host needs to size the next frame;
 * per job the indirect dispatch and draw arguments. Storage rules (bound as storage). */
export const PLAN = structLayout("Plan", ARGS_WGSL, "storage");
export const REPORT = structLayout("Report", ARGS_WGSL, "storage");
export const INDIRECT = structLayout("Indirect", ARGS_WGSL, "storage");
/** Plan.kind: the draw kind `finish` writes the draw arguments for (subdivide_args.wgsl). */
export const [KIND_LINE, KIND_TRI] = ["KIND_LINE", "KIND_TRI"].map((n) => wgslConst(n, ARGS_WGSL) as number);
/** Bytes per job in a frame's report buffer: its Counters, then its Report (subdivision.py REPORT_STRIDE). */
export const REPORT_STRIDE = Math.ceil((COUNTERS.size + REPORT.size) / 16) * 16;
export type Kind = "tri" | "line" | "point";

/** Every field of a struct of u32 fields (Counters, Report) in `words` from byte `at` (name -> value). */
export function readU32(layout: Layout, words: Uint32Array, at = 0): Record<string, number> {
  const out: Record<string, number> = {};
  for (const [name, off] of layout.fields!) out[name] = words[(at + off) / 4];
  return out;
}

/** The latest subdivision results of a job that came back (subdivision.py Job.reported): pool
 * vertices, drawn entries, culled, Einstein-ring fans, levels, budget hit. */
export interface Reported { verts: number; done: number; culled: number; fans: number; levels: number; budgetHit: boolean }

/** Workgroups for n invocations (2D beyond 65535 groups; the shaders use i = gid.x + gid.y·65535·64). */
export function dispatchSize(n: number): [number, number] {
  const groups = Math.max(1, Math.ceil(n / WORKGROUP));
  return groups <= 65535 ? [groups, 1] : [65535, Math.ceil(groups / 65535)];
}

export class Budget {
  used = 0;
  constructor(readonly total: number, readonly binding: number, readonly minEntries = 256) {}
  take(n: number, force = false): boolean {
    if (!force && (n > this.binding || this.used + n > this.total)) return false;
    this.used += n;
    return true;
  }
  give(n: number) { this.used -= n; }
}

export type What = "verts" | "work" | "done";
const NAMES: Record<What, [string, number][]> = {
  verts: [["wverts", WVERT_BYTES], ["pverts", PVERT_BYTES]],
  work: [["work_a", PRIM_BYTES], ["work_b", PRIM_BYTES]],
  done: [["done", PRIM_BYTES]],
};

/** Unique undirected edges of a triangle list (subdivision.py unique_edges): `edges` (a < b, sorted by
 * (a, b)) and per triangle the index of its edge e_j = (v_j, v_{j+1}). prims: vec4<u32> per triangle. */
export function uniqueEdges(prims: Uint32Array, nTris: number): { edges: Uint32Array<ArrayBuffer>; triEdges: Uint32Array } {
  let n = 1;
  for (let t = 0; t < nTris; t++) for (let j = 0; j < 3; j++) n = Math.max(n, prims[4 * t + j] + 1);
  const keys = new Float64Array(3 * nTris); // lo·n + hi, exact below 2^53
  for (let t = 0; t < nTris; t++) for (let j = 0; j < 3; j++) {
    const a = prims[4 * t + j], b = prims[4 * t + ((j + 1) % 3)];
    keys[3 * t + j] = Math.min(a, b) * n + Math.max(a, b);
  }
  const sorted = keys.slice().sort();
  const index = new Map<number, number>();
  const edges: number[] = [];
  for (const k of sorted) if (!index.has(k)) { index.set(k, edges.length / 2); edges.push(Math.floor(k / n), k % n); }
  const triEdges = new Uint32Array(3 * nTris);
  for (let i = 0; i < keys.length; i++) triEdges[i] = index.get(keys[i])!;
  return { edges: new Uint32Array(edges), triEdges };
}

/** subdivision.py worst_case: (new vertices, children, drawn entries) at most per primitive in one level.
 * A segment 1, 2, 2 (drawn as two chords); a triangle 3, 4, 4 at level 0 (finished with three two-chord
 * edges: 4 triangles), and 4, 6, 4 after it, where it may become an Einstein-ring fan and a finished
 * sector is drawn as 2 or 3 triangles (subdivide_common.wgsl). */
export function worstCase(kind: Kind, level0: boolean): [number, number, number] {
  if (kind !== "tri") return [1, 2, 2];
  return level0 ? [3, 4, 4] : [4, 6, 4];
}

/** GPU state of one object chunk for one image order (subdivision.py Job). */
export class Job {
  readonly info: GPUBuffer;
  /** The projection pass' PassInfo (level 0's PassInfo, `info`, is written for the same submit). */
  readonly infoProject: GPUBuffer;
  capsBuf: GPUBuffer | null = null; counters: GPUBuffer | null = null; src = "base";
  /** subdivide_args.wgsl's Plan, Report and Indirect (lines and meshes). */
  plan: GPUBuffer | null = null; report: GPUBuffer | null = null; indirect: GPUBuffer | null = null;
  /** The lists were sized by a host-paced frame and no report since asked for more room. */
  sized = false;
  released = false;
  /** The latest subdivision results that came back (a paced frame's, or a recorded frame's report). */
  reported: Reported;
  /** The levels after level 0 a recorded frame records (renderer.ts recordDepth). */
  recordLevels = 0;
  readonly bufs = new Map<string, GPUBuffer>();
  readonly caps: Record<What, number> = { verts: 0, work: 0, done: 0 };
  base: GPUBuffer | null = null;
  edges: GPUBuffer | null = null; edgeMid: GPUBuffer | null = null; nEdges = 0; // meshes: level 0 per edge
  readonly nBaseVerts: number; readonly nBasePrims: number;
  nVerts = 0; nIn = 0; nDone = 0; nCulled = 0; nFans = 0; levels = 0; budgetHit = false;
  version = 0; // bumped when buffers are reallocated (bind groups rebuilt)
  groups = new Map<string, GPUBindGroup>();

  constructor(private device: GPUDevice, private budget: Budget, readonly kind: Kind, readonly order: number, p: Piece) {
    this.nBaseVerts = p.nVerts;
    this.nBasePrims = p.nPrims;
    this.info = device.createBuffer({ size: PASS_INFO.size, usage: PARAMS });
    this.infoProject = device.createBuffer({ size: PASS_INFO.size, usage: PARAMS });
    device.queue.writeBuffer(this.infoProject, 0, packU32(PASS_INFO, { n: p.nVerts, order })); // fixed for the job
    this.reported = { verts: p.nVerts, done: 0, culled: 0, fans: 0, levels: 0, budgetHit: false };
    if (kind !== "point") { // per-level counters (struct Counters) and list capacities, and the args pass' buffers
      this.capsBuf = device.createBuffer({ size: CAPS.size, usage: PARAMS });
      this.counters = device.createBuffer({ size: COUNTERS.size, usage: STORAGE });
      this.plan = device.createBuffer({ size: PLAN.size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      this.report = device.createBuffer({ size: REPORT.size, usage: STORAGE });
      this.indirect = device.createBuffer({ size: INDIRECT.size, usage: STORAGE | GPUBufferUsage.INDIRECT });
    }
    const grow = kind === "point" ? 1 : 4;
    this.alloc("verts", Math.max(p.nVerts * grow, budget.minEntries), 0, true);
    if (this.caps.verts < p.nVerts) throw new Error(`object too large: ${p.nVerts} vertices do not fit one storage binding`);
    device.queue.writeBuffer(this.bufs.get("wverts")!, 0, p.wverts);
    let base: Uint32Array<ArrayBuffer> | null = p.prims;
    if (kind === "tri") { // level 0 per unique edge: base = (v0, v1, v2, flags), (e0, e1, e2, 0) per triangle
      const { edges, triEdges } = uniqueEdges(p.prims!, p.nPrims);
      this.nEdges = edges.length / 2;
      base = new Uint32Array(8 * p.nPrims);
      const uses = new Uint32Array(this.nEdges); // triangles per edge: 1 on the mesh's boundary
      for (const e of triEdges) uses[e]++;
      for (let t = 0; t < p.nPrims; t++) for (let j = 0; j < 3; j++) {
        base[8 * t + j] = p.prims![4 * t + j];
        base[8 * t + 4 + j] = triEdges[3 * t + j];
        // subdivision.py boundary_flags: bit 2 + j for a boundary edge e_j (subdivide_common.wgsl entry_boundary)
        if (uses[triEdges[3 * t + j]] === 1) base[8 * t + 3] |= 1 << (2 + j);
      }
      this.edges = device.createBuffer({ size: Math.max(16, edges.byteLength), usage: STORAGE });
      device.queue.writeBuffer(this.edges, 0, edges);
      this.edgeMid = device.createBuffer({ size: PRIM_BYTES * Math.max(this.nEdges, 1), usage: STORAGE });
    }
    if (kind !== "point") {
      this.base = device.createBuffer({ size: Math.max(16, base!.byteLength), usage: STORAGE });
      device.queue.writeBuffer(this.base, 0, base!);
      this.alloc("work", Math.max(p.nPrims * 4, budget.minEntries), 0, true);
      this.alloc("done", Math.max(p.nPrims * 2, budget.minEntries), 0, true);
    }
    this.reset();
  }

  /** The buffer bound to WGSL variable `name` (subdivide_common.wgsl, subdivide_edges.wgsl,
   * subdivide_triangles0.wgsl, subdivide_args.wgsl) when the pass reads list `src` and writes list `dst`
   * (the projection pass binds `info_project` as its `info`). */
  resource(name: string, src: string, dst: string): GPUBuffer {
    const b = ({ info: this.info, info_project: this.infoProject, caps: this.capsBuf, counters: this.counters,
                 work_in: src === "base" ? this.base : this.bufs.get(src), work_out: this.bufs.get(dst), edges: this.edges,
                 edge_mid: this.edgeMid, plan: this.plan, report: this.report, indirect: this.indirect } as Record<string, GPUBuffer | null | undefined>)[name]
      ?? this.bufs.get(name);
    if (!b) throw new Error(`the subdivision passes bind ${name}, which the page does not know`);
    return b;
  }

  buf(name: string): GPUBuffer { return this.bufs.get(name)!; }

  alloc(what: What, cap: number, keep: number, force = false): boolean {
    const names = NAMES[what];
    for (const [, stride] of names) if (cap * stride > this.budget.binding) cap = Math.min(...names.map(([, s]) => Math.floor(this.budget.binding / s)));
    const old = this.caps[what];
    if (cap <= old) return false;
    const extra = names.reduce((s, [, stride]) => s + (cap - old) * stride, 0);
    if (!this.budget.take(extra, force)) return false;
    const enc = this.device.createCommandEncoder();
    const olds: GPUBuffer[] = [];
    for (const [name, stride] of names) {
      const b = this.device.createBuffer({ size: cap * stride, usage: STORAGE });
      const o = this.bufs.get(name);
      if (o && keep > 0) enc.copyBufferToBuffer(o, 0, b, 0, keep * stride);
      if (o) olds.push(o);
      this.bufs.set(name, b);
    }
    this.device.queue.submit([enc.finish()]);
    for (const o of olds) o.destroy(); // destroyed after the submitted copy completes
    this.caps[what] = cap;
    this.version++;
    this.groups.clear();
    return true;
  }

  ensure(what: What, need: number, keep: number, force = false): boolean {
    if (need <= this.caps[what]) return true;
    if (force) return this.alloc(what, need, keep, true) && need <= this.caps[what];
    return this.alloc(what, Math.max(need, 2 * this.caps[what]), keep) && need <= this.caps[what];
  }

  reset() {
    this.nVerts = this.nBaseVerts; this.nIn = this.nBasePrims; this.nDone = 0; this.nCulled = 0; this.nFans = 0;
    this.levels = 0; this.budgetHit = false; this.src = "base";
  }

  dst(): string { return this.src === "work_a" ? "work_b" : "work_a"; }

  release() {
    const per: Record<What, number> = { verts: WVERT_BYTES + PVERT_BYTES, work: 2 * PRIM_BYTES, done: PRIM_BYTES };
    for (const w of Object.keys(per) as What[]) { this.budget.give(this.caps[w] * per[w]); this.caps[w] = 0; }
    for (const b of this.bufs.values()) b.destroy();
    this.base?.destroy();
    this.edges?.destroy();
    this.edgeMid?.destroy();
    this.capsBuf?.destroy();
    this.counters?.destroy();
    this.info.destroy();
    this.infoProject.destroy();
    this.plan?.destroy();
    this.report?.destroy();
    this.indirect?.destroy();
    this.bufs.clear();
    this.groups.clear();
    this.released = true;
  }
}
