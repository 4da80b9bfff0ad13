// GPU state of the subdivision (bhraster/render/subdivision.py Budget and Job): per object chunk and image
// order a vertex pool (world + projected), base primitives, two work lists (ping-pong) and the final
// list, grown ×2 within a memory budget and the per-binding limit; plus the per-job level-loop state of
// the design the shaders implement (shaders.ts SUBDIVISION).
import { structLayout } from "./frame";
import type { Piece } from "./scene";
import { shader, SUBDIVISION } from "./shaders";

export const WORKGROUP = 64;
export const WVERT_BYTES = structLayout("WVert").size; // 80 (project.wgsl)
export const PVERT_BYTES = structLayout("PVert").size; // 64
if (WVERT_BYTES !== 80) throw new Error("project.wgsl's struct WVert changed size; update scene.ts's packer (renderer._wverts)");
export const PRIM_BYTES = 16;
export const STORAGE = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST;

export const GPU_LEVELS = SUBDIVISION === "gpu-levels";
export const LEVEL_CONTINUE = 0, LEVEL_FINAL_BUDGET = 1, LEVEL_FINAL_CAP = 2; // host-levels: PassInfo.final_level
// gpu-levels: struct SubState (subdivide_state.wgsl), its fields found by name in the WGSL source
function subState() {
  const L = structLayout("SubState", shader("subdivide_state.wgsl"));
  const W = (field: string): number => {
    const off = L.fields!.get(field);
    if (off === undefined) throw new Error(`subdivide_state.wgsl: struct SubState has no field ${field}`);
    return off / 4;
  };
  return { words: L.size / 4, verts: W("verts"), done: W("done"), culled: W("culled"), levels: W("levels"),
    capVerts: W("cap_verts"), capWork: W("cap_work"), capDone: W("cap_done"), levelCap: W("level_cap"),
    nBase: W("n_base"), flags: W("flags"), needVerts: W("need_verts"), needWork: W("need_work"), needDone: W("need_done") };
}
export const S = GPU_LEVELS ? subState() : null!;
export const STATE_WORDS = GPU_LEVELS ? S.words : 0;
export const FLAG_BUDGET = 1, FLAG_DONE_OVERFLOW = 2;
export const MAX_RUNS = 64; // safety bound: each repeated run at least doubles a list, within the budget
export type Kind = "tri" | "line" | "point";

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

/** GPU state of one object chunk for one image order (subdivision.py Job). */
export class Job {
  readonly info: GPUBuffer; state: GPUBuffer | null = null; dispatch: GPUBuffer | null = null;
  levelGroup: GPUBindGroup | null = null;
  capsBuf: GPUBuffer | null = null; counters: GPUBuffer | null = null; src = "base"; // host-levels
  readonly bufs = new Map<string, GPUBuffer>();
  readonly caps: Record<What, number> = { verts: 0, work: 0, done: 0 };
  base: GPUBuffer | null = null;
  readonly nBaseVerts: number; readonly nBasePrims: number;
  nVerts = 0; nIn = 0; nDone = 0; nCulled = 0; levels = 0; budgetHit = false;
  version = 0; // bumped when buffers are reallocated (bind groups rebuilt)
  groups = new Map<string, GPUBindGroup>();

  constructor(private device: GPUDevice, private budget: Budget, readonly kind: Kind, readonly order: number, p: Piece) {
    this.nBaseVerts = p.nVerts;
    this.nBasePrims = p.nPrims;
    const U = GPUBufferUsage.UNIFORM | GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST; // as the WGSL binds it
    this.info = device.createBuffer({ size: 16, usage: U });
    if (kind !== "point" && GPU_LEVELS) { // level-loop state (SubState) and each level's indirect dispatch size
      this.state = device.createBuffer({ size: 4 * STATE_WORDS, usage: STORAGE });
      this.dispatch = device.createBuffer({ size: 16, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.INDIRECT });
    } else if (kind !== "point") { // per-level counters (verts, work, done, culled) and list capacities
      this.capsBuf = device.createBuffer({ size: 16, usage: U });
      this.counters = device.createBuffer({ size: 16, usage: STORAGE });
    }
    const grow = kind === "point" ? 1 : 4;
    this.alloc("verts", Math.max(p.nVerts * grow, budget.minEntries), 0, true);
    if (this.caps.verts < p.nVerts) throw new Error(`object too large: ${p.nVerts} vertices do not fit one storage binding`);
    device.queue.writeBuffer(this.bufs.get("wverts")!, 0, p.wverts);
    if (kind !== "point") {
      this.base = device.createBuffer({ size: Math.max(16, p.prims!.byteLength), usage: STORAGE });
      device.queue.writeBuffer(this.base, 0, p.prims!);
      this.alloc("work", Math.max(p.nPrims * 4, budget.minEntries), 0, true);
      this.alloc("done", Math.max(p.nPrims * 2, budget.minEntries), 0, true);
    }
    this.reset();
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
    this.levelGroup = null;
    return true;
  }

  ensure(what: What, need: number, keep: number, force = false): boolean {
    if (need <= this.caps[what]) return true;
    if (force) return this.alloc(what, need, keep, true) && need <= this.caps[what];
    return this.alloc(what, Math.max(need, 2 * this.caps[what]), keep) && need <= this.caps[what];
  }

  reset() {
    this.nVerts = this.nBaseVerts; this.nIn = this.nBasePrims; this.nDone = 0; this.nCulled = 0;
    this.levels = 0; this.budgetHit = false; this.src = "base";
  }

  dst(): string { return this.src === "work_a" ? "work_b" : "work_a"; }

  /** Initial SubState of a frame: base vertices only, nothing done, level 0 next. */
  stateWords(levelCap: number): Uint32Array<ArrayBuffer> {
    const st = new Uint32Array(STATE_WORDS);
    st[S.verts] = this.nBaseVerts;
    st[S.capVerts] = this.caps.verts; st[S.capWork] = this.caps.work; st[S.capDone] = this.caps.done;
    st[S.levelCap] = levelCap; st[S.nBase] = this.nBasePrims;
    return st;
  }

  /** Take the frame's results from the SubState read back. */
  readState(st: Uint32Array) {
    this.nVerts = Math.min(st[S.verts], this.caps.verts);
    this.nDone = Math.min(st[S.done], this.caps.done);
    this.nCulled = st[S.culled];
    this.levels = st[S.levels];
    this.nIn = 0;
    this.budgetHit = (st[S.flags] & FLAG_BUDGET) !== 0;
  }

  /** After a run whose SubState flags a shortfall: grow the lists (×2 at least, within the budget;
   * `done` beyond it when the last level overflowed it). True if the run must be repeated. */
  grow(st: Uint32Array): boolean {
    const flags = st[S.flags], needV = st[S.needVerts], needW = st[S.needWork], needD = st[S.needDone];
    let grown = false;
    if (flags & FLAG_BUDGET) {
      let ok = true;
      for (const [what, need, keep] of [["verts", needV, this.nBaseVerts], ["work", needW, 0], ["done", needD, 0]] as [What, number, number][]) {
        if (need > this.caps[what]) ok = ok && (this.ensure(what, 2 * need, keep) || this.ensure(what, need, keep));
      }
      grown = ok;
    }
    if ((flags & FLAG_DONE_OVERFLOW) && needD > this.caps.done) grown = this.ensure("done", needD, 0, true) || grown;
    return grown;
  }

  release() {
    const per: Record<What, number> = { verts: WVERT_BYTES + PVERT_BYTES, work: 2 * PRIM_BYTES, done: PRIM_BYTES };
    for (const w of Object.keys(per) as What[]) { this.budget.give(this.caps[w] * per[w]); this.caps[w] = 0; }
    for (const b of this.bufs.values()) b.destroy();
    this.base?.destroy();
    this.state?.destroy();
    this.dispatch?.destroy();
    this.capsBuf?.destroy();
    this.counters?.destroy();
    this.bufs.clear();
  }
}
