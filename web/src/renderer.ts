// One frame = projection -> adaptive subdivision -> raster, with the project's WGSL passes, as
// bhraster/render/renderer.py, subdivision.py and raster.py do it (same passes, same host side). Level 0
// of a mesh runs per unique edge (subdivide_edges.wgsl) and then per triangle (subdivide_triangles0.wgsl),
// the levels after it per triangle (subdivide_triangles.wgsl), lines per segment (subdivide_lines.wgsl).
// The level loop runs on the GPU: before each level ≥ 1 the args pass (subdivide_args.wgsl `level`)
// sizes the level from the counters the level before left and writes its indirect dispatch; after the
// last level `finish` writes the indirect draw arguments. A steady frame (objects sized by an earlier
// frame) is recorded whole — projection, every level, raster, present — into one command buffer and one
// submit, and waits for nothing: its report (Counters, Report, timestamps) comes back through a ring of
// MAP_READ buffers one or two frames later (reports.ts) and grows the lists where a level ran out of
// room (the next frame is then paced). The first frame of new objects, and a frame after a report asked
// for room, is paced on the host: one submit per level, the counters read back after each, the lists
// grown exactly as needed (the same passes, levels ≥ 1 through the args pass too).
// Compute pipelines are specialised with WORLD_LINES = false for scenes without moving objects.
// Bind-group layouts of the compute passes hold the bindings each pass uses (shaders.ts usedNames), as
// the Python renderer's explicit layouts do.
// Device: WebGPU default limits (128 MiB storage bindings, 8 storage buffers per stage in the "uniform"
// bind mode, 3D textures up to 2048); the optional feature timestamp-query where the adapter has it
// (GPU time per stage, else the stats say "unsupported").
import { frameBytes, packFrame, structLayout, type CameraDesc } from "./frame";
import { Budget, CAPS, COUNTERS, dispatchSize, INDIRECT, Job, type Kind, KIND_LINE, KIND_TRI, LEVEL_CONTINUE, LEVEL_FINAL_BUDGET,
         LEVEL_FINAL_CAP, PASS_INFO, PLAN, PVERT_BYTES, readU32, REPORT, type What, worstCase } from "./jobs";
import { FrameReport, FrameReports, GpuTimer, type ReportRow, type Stage } from "./reports";
import { COMPUTE_PASSES, computeSource, declared, declaredEntries, entryPoints, projectWgsl, renderSource, shader, SHADERS, usedByAny } from "./shaders";
import type { LoadedScene, SceneObject } from "./scene";
import type { Tables } from "./tables";
import { packU32, wgslConst } from "./wgsl_layout";

const COLOR_FORMAT: GPUTextureFormat = "rgba16float";
const DEPTH_FORMAT: GPUTextureFormat = "depth32float";
/** The present pass (present.wgsl, shared with the Python window: render/present.py). */
const PRESENT_WGSL = SHADERS["present.wgsl"];
/** Tone curves of the present pass (present.wgsl TONE_*, its params.tone.y), by the scene's `tonemap`. */
const TONE_CURVES: Record<string, number> = { clip: Number(wgslConst("TONE_CLIP", PRESENT_WGSL)),
                                               aces: Number(wgslConst("TONE_ACES", PRESENT_WGSL)) };
/** struct PresentParams (present.wgsl): tone (exposure, curve, overlay on), size (frame and canvas px). */
const PRESENT_PARAMS = structLayout("PresentParams", PRESENT_WGSL, "storage");

/** present.wgsl's code of the scene's tone curve (scenes without the field: "clip"). */
function toneCurve(name: string | undefined): number {
  const code = TONE_CURVES[name ?? "clip"];
  if (code === undefined) throw new Error(`scene.json: unknown tone curve ${JSON.stringify(name)} (clip or aces)`);
  return code;
}


/** One frame's statistics (renderer.py FrameStats). The counts of a recorded frame are those of the
 * latest report that came back (one or two frames earlier); a paced frame's are its own. */
export interface FrameStats {
  primitivesIn: number; primitivesOut: number; culled: number; einsteinFans: number; levels: number; budgetHits: number;
  verticesProjected: number;
  /** The subdivision was sized on the host level by level (new objects, or a report asked for room)
   * instead of recorded whole. */
  paced: boolean;
  /** Host clock: host = encoding and submitting (and a paced frame's waits for its levels), total =
   * until render() returned. A steady frame does not wait for the GPU: these are not its GPU time. */
  ms: { host: number; total: number };
  /** GPU milliseconds per stage (projection, subdivision — recorded frames only —, raster) from
   * timestamp queries, of the latest frame whose report came back; {} where unsupported. */
  gpuMs: Partial<Record<Stage, number>>;
  gpuTiming: "timestamp-query" | "unsupported";
  jobs?: (string | number)[][]; // per job: kind, order, base primitives, drawn, culled, levels, budget hit
}


/** GPU copies of one scene object: per image order its jobs, and its style / material bind group. */
class ObjectGPU {
  jobs = new Map<number, Job[]>();
  group1: GPUBindGroup;
  style: GPUBuffer | null = null;
  material: GPUBuffer | null = null;

  constructor(r: Renderer, readonly obj: SceneObject, orders: number[]) {
    const d = r.device;
    const desc = obj.desc;
    if (obj.kind === "tri") {
      this.material = d.createBuffer({ size: r.materialStruct.size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      this.group1 = r.materialGroup(this.material, obj.texture);
    } else {
      const size = obj.kind === "point" ? desc.size_px! : desc.width_px!;
      const lay = obj.kind === "point" ? r.pointStyleStruct : r.lineStyleStruct;
      const style = new Float32Array(lay.size / 4); // PointStyle / LineStyle: colour + radiance code, size
      style.set([...desc.color!, obj.radiance], lay.fields!.get("color")! / 4);
      style.set([size], lay.fields!.get("size")! / 4);
      this.style = d.createBuffer({ size: lay.size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      d.queue.writeBuffer(this.style, 0, style);
      this.group1 = r.styleGroup(this.style);
    }
    this.addOrders(r, orders);
  }

  addOrders(r: Renderer, orders: number[]) {
    for (const k of orders) {
      if (!this.jobs.has(k)) this.jobs.set(k, this.obj.pieces.map((p) => new Job(r.device, r.budget, this.obj.kind, k, p)));
    }
  }

  /** The Material buffer of mesh.wgsl (read-only storage) (fields after `lights` zero: e.g. wire.w = 0, no wireframe). */
  updateMaterial(device: GPUDevice, lights: LoadedScene["doc"]["lights"], layout: ReturnType<typeof structLayout>, wire: number[] | null) {
    const m = this.obj.desc.material!;
    const a = new Float32Array(layout.size / 4);
    const at = (f: string) => { const o = layout.fields!.get(f); if (o === undefined) throw new Error(`mesh.wgsl: Material has no ${f}`); return o / 4; };
    a.set([...m.color, m.texture ? 1 : 0], at("color"));
    a.set([m.blackbody ? this.obj.radiance : 0, m.emissive ? 1 : 0, m.shininess, m.double_sided ? 0 : 1], at("bb"));
    a.set([m.ambient, m.diffuse, m.specular, Math.min(lights.length, 4)], at("phong"));
    lights.slice(0, 4).forEach((l, i) => {
      a.set(l.direction.map((x) => -x), at("lights") + 8 * i);
      a.set(l.color.map((x) => x * l.intensity), at("lights") + 4 + 8 * i);
    });
    const w = layout.fields!.get("wire");
    if (wire && w !== undefined) a.set([...wire, 1], w / 4);
    device.queue.writeBuffer(this.material!, 0, a);
  }

  release() { for (const js of this.jobs.values()) for (const j of js) j.release(); }
}

const VS = GPUShaderStage.VERTEX, VF = GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT, CS = GPUShaderStage.COMPUTE;

export type WorldLineMode = boolean | "flow";

/** Pipeline variant a scene needs (projection.py world_line_mode): false (no world lines), "flow" (only
 * stationary flows, e.g. the rotating disc) or true. */
export function worldLineMode(doc: LoadedScene["doc"]): WorldLineMode {
  const n = (doc.worldlines ?? []).length;
  if (!n) return false;
  const st = doc.worldline_stationary ?? [];
  return st.length === n && st.every((x) => x) ? "flow" : true;
}

/** One compute pass of a ray model (projection.py ProjectionPass, subdivision.py Subdivider pipelines):
 * its WGSL, the bindings its entry point uses in groups 1 and 2, and its pipelines with and without the
 * moving-object code (WORLD_LINES). */
class ComputePass {
  readonly src: string;
  readonly g1Layout: GPUBindGroupLayout;
  readonly g2: ReturnType<typeof declared>;
  readonly g2Layout: GPUBindGroupLayout;
  private module: GPUShaderModule;
  private layout: GPUPipelineLayout;
  private pipelines = new Map<string, GPUComputePipeline>();

  constructor(r: Renderer, readonly kind: string, readonly flat: boolean) {
    const d = r.device;
    this.src = computeSource(COMPUTE_PASSES[kind], flat);
    const used = usedByAny(this.src, entryPoints(kind)); // (the args pass: `level` and `finish` share one layout)
    this.g1Layout = r.group1Layout(declared(this.src, 1, CS, used).map((x) => x.name), flat);
    this.g2 = declared(this.src, 2, CS, used);
    this.g2Layout = d.createBindGroupLayout({ label: kind, entries: this.g2.map((x) => x.entry) });
    this.module = d.createShaderModule({ label: kind, code: this.src });
    this.layout = d.createPipelineLayout({ bindGroupLayouts: [r.frameLayout, this.g1Layout, this.g2Layout] });
  }

  /** The pipeline of entry point `entry` for frames without world lines (false), with only stationary
   * flows ("flow") or with moving objects (true): projection.py pipeline_constants. (The args pass is
   * built with true: no constants, as subdivision.py builds it.) */
  pipeline(d: GPUDevice, worldLines: WorldLineMode, entry = "main"): GPUComputePipeline {
    const key = `${entry}:${worldLines}`;
    let p = this.pipelines.get(key);
    if (!p) {
      const has = (name: string) => new RegExp(`override\\s+${name}\\b`).test(this.src);
      let constants: Record<string, number> | undefined;
      if (has("WORLD_LINES") && worldLines === false) constants = { WORLD_LINES: 0 };
      else if (worldLines === "flow" && has("MOVING_WORLD_LINES")) constants = { MOVING_WORLD_LINES: 0 };
      p = d.createComputePipeline({ label: `${this.kind}.${entry}`, layout: this.layout, compute: { module: this.module, entryPoint: entry, constants } });
      this.pipelines.set(key, p);
    }
    return p;
  }
}

export class Renderer {
  readonly budget: Budget;
  readonly frameLayout: GPUBindGroupLayout;
  readonly frameBuf: GPUBuffer;
  readonly frameGroup: GPUBindGroup;
  readonly frameBytes = frameBytes();
  /** Compute passes of each ray model (curved: tables, group 1 per order; flat: rays_flat.wgsl), built
   * on first use: per pass its source, group-1/2 layouts (used bindings) and pipelines by WORLD_LINES. */
  private passes = new Map<string, ComputePass>();
  /** Flat space (straight rays, image order 0 only), for comparison. */
  flat = false;
  /** The image orders of the last frame drawn (packFrame's `orders`). */
  lastOrders: number[] = [];
  private emptyLayout: GPUBindGroupLayout;
  private emptyGroup: GPUBindGroup;
  private styleLayout: GPUBindGroupLayout;
  private materialLayout: GPUBindGroupLayout;
  readonly materialStruct = structLayout("Material", shader("mesh.wgsl"));
  readonly pointStyleStruct = structLayout("PointStyle", shader("points.wgsl"));
  readonly lineStyleStruct = structLayout("LineStyle", shader("lines.wgsl"));
  /** Overlay the edges of the drawn (subdivided) triangles, when mesh.wgsl offers it (Material.wire). */
  wireframe = false;
  readonly hasWireframe = this.materialStruct.fields!.has("wire");
  private data3Layout: GPUBindGroupLayout;
  private data2Layout: GPUBindGroupLayout;
  private rasterPipelines: Record<Kind, GPURenderPipeline>;
  /** The hole's exact shadow mask (shadow.wgsl fs_mask), drawn after the meshes, before lines and points. */
  private maskPipeline: GPURenderPipeline;
  private presentPipeline: GPURenderPipeline;
  private presentLayout: GPUBindGroupLayout;
  private exposureBuf: GPUBuffer;  // struct PresentParams
  private noOverlay: GPUTexture;
  private lutView: GPUTextureView;
  private sampler: GPUSampler;
  private whiteView: GPUTextureView;
  private textureViews = new Map<ImageBitmap, GPUTextureView>();
  private objects = new Map<SceneObject, ObjectGPU>();
  private targets: { w: number; h: number; color: GPUTexture; depth: GPUTexture; present: GPUBindGroup } | null = null;
  private gather: GPUBuffer | null = null;
  levelCap = 12;
  cullPx = 8.0;
  lastStats: FrameStats | null = null;
  private lastJobs: Job[] = [];
  private timer: GpuTimer;
  private reports: FrameReports;
  /** Reports of recorded and paced frames not read yet, oldest first. */
  private inFlight: FrameReport[] = [];
  /** GPU milliseconds per stage of the latest frame whose report was read. */
  private gpuMs: Partial<Record<Stage, number>> = {};
  /** Frames whose reports may be outstanding: beyond that many the oldest is waited for (the host runs
   * at most this far ahead of the GPU; renderer.py Renderer.IN_FLIGHT). */
  static readonly IN_FLIGHT = 3;

  constructor(readonly device: GPUDevice, readonly tables: Tables, lut: Float32Array<ArrayBuffer>, tMin: number, tMax: number,
              readonly canvasFormat: GPUTextureFormat, budgetMiB = 512) {
    const d = device;
    const binding = Math.min(d.limits.maxStorageBufferBindingSize, d.limits.maxBufferSize);
    this.budget = new Budget(budgetMiB * 2 ** 20, binding);
    const ALL = CS | VS | GPUShaderStage.FRAGMENT;
    // group 0: struct Frame, bound as project.wgsl declares it (uniform or read-only storage)
    this.frameLayout = d.createBindGroupLayout({ label: "frame", entries: declaredEntries(projectWgsl(), 0, ALL) });
    this.frameBuf = d.createBuffer({ size: this.frameBytes, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
    this.frameGroup = d.createBindGroup({ layout: this.frameLayout, entries: [{ binding: 0, resource: { buffer: this.frameBuf } }] });
    this.emptyLayout = d.createBindGroupLayout({ label: "empty", entries: [] });
    this.emptyGroup = d.createBindGroup({ layout: this.emptyLayout, entries: [] });
    // raster (raster.py Raster)
    const lutTex = d.createTexture({ size: [lut.length / 4, 1, 1], dimension: "1d", format: "rgba32float",
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST });
    d.queue.writeTexture({ texture: lutTex }, lut, { bytesPerRow: lut.byteLength }, [lut.length / 4, 1, 1]);
    this.lutView = lutTex.createView();
    // groups 1 (style / material) and 2 (vertex data) of the render passes, as their WGSL declares them
    const same = (a: string, b: string, g: number) => {
      const [x, y] = [a, b].map((f) => JSON.stringify(declaredEntries(shader(f), g, VF)));
      if (x !== y) throw new Error(`${a} and ${b} declare different bindings in group ${g}; the page shares one layout`);
    };
    same("lines.wgsl", "points.wgsl", 1);
    same("lines.wgsl", "mesh.wgsl", 2);
    this.styleLayout = d.createBindGroupLayout({ label: "style", entries: declaredEntries(shader("lines.wgsl"), 1, VF) });
    this.materialLayout = d.createBindGroupLayout({ label: "material", entries: declaredEntries(shader("mesh.wgsl"), 1, VF) });
    this.data3Layout = d.createBindGroupLayout({ label: "data3", entries: declaredEntries(shader("mesh.wgsl"), 2, VS) });
    this.data2Layout = d.createBindGroupLayout({ label: "data2", entries: declaredEntries(shader("points.wgsl"), 2, VS) });
    this.sampler = d.createSampler({ magFilter: "linear", minFilter: "linear", addressModeU: "repeat", addressModeV: "clamp-to-edge" });
    const white = d.createTexture({ size: [1, 1, 1], format: "rgba8unorm-srgb", usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST });
    d.queue.writeTexture({ texture: white }, new Uint8Array([255, 255, 255, 255]), { bytesPerRow: 4 }, [1, 1, 1]);
    this.whiteView = white.createView();
    const add: GPUBlendComponent = { operation: "add", srcFactor: "one", dstFactor: "one" };
    const raster = (file: string, g1: GPUBindGroupLayout, g2: GPUBindGroupLayout, depthWrite: boolean, blend: GPUBlendState | undefined, label: string) => {
      const module = d.createShaderModule({ label, code: renderSource(file, tMin, tMax) });
      return d.createRenderPipeline({
        label, layout: d.createPipelineLayout({ bindGroupLayouts: [this.frameLayout, g1, g2] }),
        vertex: { module, entryPoint: "vs_main" },
        primitive: { topology: "triangle-list", cullMode: "none" },
        depthStencil: { format: DEPTH_FORMAT, depthWriteEnabled: depthWrite, depthCompare: depthWrite ? "less" : "less-equal" },
        fragment: { module, entryPoint: "fs_main", targets: [{ format: COLOR_FORMAT, blend }] },
      });
    };
    this.rasterPipelines = {
      tri: raster("mesh.wgsl", this.materialLayout, this.data3Layout, true, undefined, "mesh"),
      line: raster("lines.wgsl", this.styleLayout, this.data3Layout, true, undefined, "lines"),
      point: raster("points.wgsl", this.styleLayout, this.data2Layout, false, { color: add, alpha: add }, "points"),
    };
    const smod = d.createShaderModule({ label: "shadow", code: renderSource("shadow.wgsl", tMin, tMax, false) });
    // raster.py Raster.mask: each shadow pixel at the depth where its ray reaches the horizon, tested
    // against the meshes' depth without writing its own, painting black (no blend) whatever lies behind
    this.maskPipeline = d.createRenderPipeline({
      label: "shadow mask", layout: d.createPipelineLayout({ bindGroupLayouts: [this.frameLayout] }),
      vertex: { module: smod, entryPoint: "vs_main" }, primitive: { topology: "triangle-list", cullMode: "none" },
      depthStencil: { format: DEPTH_FORMAT, depthWriteEnabled: false, depthCompare: "less" },
      fragment: { module: smod, entryPoint: "fs_mask", targets: [{ format: COLOR_FORMAT }] },
    });
    // the last step: linear frame -> sRGB canvas (no overlay on the page: its text is HTML)
    this.presentLayout = d.createBindGroupLayout({ label: "present", entries: [
      { binding: 0, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: "unfilterable-float" } },
      { binding: 1, visibility: GPUShaderStage.FRAGMENT, buffer: { type: "read-only-storage" } },
      { binding: 2, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: "unfilterable-float" } }] });
    const pmod = d.createShaderModule({ label: "present", code: PRESENT_WGSL });
    this.presentPipeline = d.createRenderPipeline({
      label: "present", layout: d.createPipelineLayout({ bindGroupLayouts: [this.presentLayout] }),
      vertex: { module: pmod, entryPoint: "vs_main" }, primitive: { topology: "triangle-list" },
      fragment: { module: pmod, entryPoint: "fs_main", targets: [{ format: canvasFormat }] },
    });
    this.exposureBuf = d.createBuffer({ size: PRESENT_PARAMS.size, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
    this.noOverlay = d.createTexture({ size: [1, 1, 1], format: "rgba8unorm", usage: GPUTextureUsage.TEXTURE_BINDING });
    this.timer = new GpuTimer(d);
    this.reports = new FrameReports(d);
  }

  /** Compute pass `kind` (shaders.ts COMPUTE_PASSES) of the current ray model. */
  private pass(kind: string): ComputePass {
    const key = `${kind}:${this.flat}`;
    let p = this.passes.get(key);
    if (!p) { p = new ComputePass(this, kind, this.flat); this.passes.set(key, p); }
    return p;
  }

  /** Group 1 of a compute pass: the ray tables of `order` (or nothing: flat space, or a pass that reads
   * no table, as subdivide_triangles0.wgsl). */
  group1Layout(names: string[], flat: boolean): GPUBindGroupLayout {
    if (!names.length) return this.emptyLayout;
    if (flat) throw new Error(`rays_flat.wgsl's passes use group-1 bindings (${names.join(", ")}); the page binds none in flat space`);
    const all = declared(shader("rays_table.wgsl"), 1, GPUShaderStage.COMPUTE).map((x) => x.name);
    if (all.join() !== names.join()) throw new Error(`a compute pass uses only ${names.join(", ")} of the ray tables' bindings; the page binds all or none`);
    return this.tables.layout;
  }

  group1(p: ComputePass, order: number): GPUBindGroup { return p.g1Layout === this.emptyLayout ? this.emptyGroup : this.tables.group(order); }

  styleGroup(buf: GPUBuffer): GPUBindGroup {
    return this.device.createBindGroup({ layout: this.styleLayout, entries: [
      { binding: 0, resource: { buffer: buf } }, { binding: 1, resource: this.lutView }] });
  }

  materialGroup(buf: GPUBuffer, image: ImageBitmap | null): GPUBindGroup {
    return this.device.createBindGroup({ layout: this.materialLayout, entries: [
      { binding: 0, resource: { buffer: buf } }, { binding: 1, resource: this.lutView },
      { binding: 2, resource: this.textureView(image) }, { binding: 3, resource: this.sampler }] });
  }

  /** An sRGB texture of a PNG (rgba8unorm-srgb, one level, as raster.py texture_view). */
  private textureView(image: ImageBitmap | null): GPUTextureView {
    if (!image) return this.whiteView;
    let v = this.textureViews.get(image);
    if (!v) {
      const lim = this.device.limits.maxTextureDimension2D;
      if (image.width > lim || image.height > lim) throw new Error(`texture ${image.width}×${image.height} exceeds this device's limit ${lim}`);
      const tex = this.device.createTexture({ size: [image.width, image.height, 1], format: "rgba8unorm-srgb",
        usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST | GPUTextureUsage.RENDER_ATTACHMENT });
      this.device.queue.copyExternalImageToTexture({ source: image }, { texture: tex }, [image.width, image.height]);
      v = tex.createView();
      this.textureViews.set(image, v);
    }
    return v;
  }

  private object(obj: SceneObject, orders: number[]): ObjectGPU {
    let og = this.objects.get(obj);
    if (!og) { og = new ObjectGPU(this, obj, orders); this.objects.set(obj, og); }
    else og.addOrders(this, orders);
    return og;
  }

  /** Free the GPU copies of objects not in `keep` (objects of an earlier scene). */
  retain(keep: SceneObject[]) {
    for (const [o, og] of this.objects) if (!keep.includes(o)) { og.release(); this.objects.delete(o); }
  }

  /** Group 2 of compute pass p for job j reading list src and writing dst (projection: wverts -> pverts,
   * with the job's projection PassInfo as `info`; the args pass: info, counters, caps, plan, report,
   * indirect). */
  private group2(p: ComputePass, j: Job, src = "base", dst = "work_a"): GPUBindGroup {
    const key = `${p.kind}:${p.flat}:${src}:${dst}`;
    let g = j.groups.get(key);
    if (!g) {
      const name = (n: string) => (p.kind === "project" && n === "info" ? "info_project" : n);
      g = this.device.createBindGroup({ label: p.kind, layout: p.g2Layout,
        entries: p.g2.map((x) => ({ binding: x.entry.binding, resource: { buffer: j.resource(name(x.name), src, dst) } })) });
      j.groups.set(key, g);
    }
    return g;
  }

  private drawGroup(j: Job): GPUBindGroup {
    const key = "d";
    let g = j.groups.get(key);
    if (!g) {
      const names = j.kind === "point" ? ["wverts", "pverts"] : ["wverts", "pverts", "done"];
      g = this.device.createBindGroup({ layout: j.kind === "point" ? this.data2Layout : this.data3Layout,
        entries: names.map((n, i) => ({ binding: i, resource: { buffer: j.buf(n) } })) });
      j.groups.set(key, g);
    }
    return g;
  }

  private targetsFor(w: number, h: number) {
    if (!this.targets || this.targets.w !== w || this.targets.h !== h) {
      this.targets?.color.destroy(); this.targets?.depth.destroy();
      const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC | GPUTextureUsage.TEXTURE_BINDING;
      const color = this.device.createTexture({ size: [w, h, 1], format: COLOR_FORMAT, usage });
      const depth = this.device.createTexture({ size: [w, h, 1], format: DEPTH_FORMAT, usage: GPUTextureUsage.RENDER_ATTACHMENT });
      const present = this.device.createBindGroup({ layout: this.presentLayout, entries: [
        { binding: 0, resource: color.createView() }, { binding: 1, resource: { buffer: this.exposureBuf } },
        { binding: 2, resource: this.noOverlay.createView() }] });
      this.targets = { w, h, color, depth, present };
    }
    return this.targets;
  }

  /** Draw the scene from `camera` with image `orders` into the canvas texture `out()` (taken in the task
   * that submits to it, after a paced frame's read-backs) — renderer.py Renderer._render. A steady frame
   * (every job sized, level 0 fits) is one command buffer and one submit: projection, every subdivision
   * level (record), raster, present and the copy of the jobs' reports into a ring buffer, mapped without
   * waiting. Otherwise the subdivision is paced (runPaced). Nothing here waits for the GPU in a steady
   * frame, except when the host runs IN_FLIGHT frames ahead of it. */
  async render(scene: LoadedScene, camera: CameraDesc, orders: number[], out: () => GPUTexture): Promise<FrameStats> {
    const d = this.device;
    const r = scene.doc.render;
    const t0 = performance.now();
    // reports of earlier frames that came back (the oldest waited for only IN_FLIGHT frames ahead)
    while (this.inFlight.length >= Renderer.IN_FLIGHT) await this.inFlight[0].done().then(() => this.collectReports());
    this.collectReports();
    this.lastOrders = [...orders];
    d.queue.writeBuffer(this.frameBuf, 0, packFrame(camera, r.subdivision_px, this.cullPx, this.flat, scene.doc.worldlines ?? [],
                                                   scene.doc.keyframes ?? [], orders));
    const objs = scene.objects.filter((o) => o.desc.primitives > 0 && o.desc.vertices > 0);
    const ogs = objs.map((o) => this.object(o, orders));
    const jobs = ogs.flatMap((og) => orders.flatMap((k) => og.jobs.get(k)!));
    const subJobs = jobs.filter((j) => j.kind !== "point");
    const worldLines = worldLineMode(scene.doc);
    // a recorded frame needs lists sized by an earlier frame, and room for level 0 (else: paced)
    const paced = !subJobs.every((j) => j.sized) || !this.level0Fits(subJobs);
    if (!paced) this.begin(subJobs);
    const timer = this.timer;
    timer.beginFrame();
    // 1. projection of the base vertices, every order
    let enc = d.createCommandEncoder();
    const cp = enc.beginComputePass({ timestampWrites: timer.writes("projection") });
    const project = this.pass("project");
    cp.setPipeline(project.pipeline(d, worldLines));
    for (const og of ogs) {
      if (og.obj.kind === "point") d.queue.writeBuffer(og.style!, this.pointStyleStruct.fields!.get("size")!, new Float32Array([og.obj.desc.size_px!, r.magnification ? 1 : 0]));
    }
    for (const j of jobs) {
      cp.setBindGroup(0, this.frameGroup);
      cp.setBindGroup(1, this.group1(project, j.order));
      cp.setBindGroup(2, this.group2(project, j));
      cp.dispatchWorkgroups(...dispatchSize(j.nBaseVerts));
    }
    cp.end();
    // 2. subdivision of lines and triangles: recorded here, or paced level by level
    if (paced) {
      d.queue.submit([enc.finish()]);
      await this.runPaced(subJobs, worldLines);
      enc = d.createCommandEncoder();
    } else {
      const sp = enc.beginComputePass({ timestampWrites: timer.writes("subdivision") });
      this.record(sp, subJobs, worldLines);
      sp.end();
    }
    // 3. raster, all orders into one frame (draw arguments from `finish`), then the sRGB canvas
    const lights = scene.doc.lights;
    const draws: [Kind, GPUBindGroup, GPUBindGroup, Job][] = [];
    for (const og of ogs) {
      if (og.obj.kind === "tri") og.updateMaterial(d, lights, this.materialStruct, this.wireframe ? [0.1, 1.0, 0.25] : null);
      for (const k of orders) for (const j of og.jobs.get(k)!) draws.push([j.kind, og.group1, this.drawGroup(j), j]);
    }
    const tg = this.targetsFor(camera.width, camera.height);
    d.queue.writeBuffer(this.exposureBuf, 0, new Float32Array([r.exposure, toneCurve(r.tonemap), 0, 0,
                                                               camera.width, camera.height, camera.width, camera.height]));
    const bg = r.background;
    const rp = enc.beginRenderPass({
      colorAttachments: [{ view: tg.color.createView(), loadOp: "clear", storeOp: "store", clearValue: { r: bg[0], g: bg[1], b: bg[2], a: 1 } }],
      depthStencilAttachment: { view: tg.depth.createView(), depthLoadOp: "clear", depthStoreOp: "store", depthClearValue: 1 },
      timestampWrites: timer.writes("raster"),
    });
    // raster.py Raster.draw: meshes, then the shadow mask over them, then lines and points
    const drawMask = () => { rp.setPipeline(this.maskPipeline); rp.setBindGroup(0, this.frameGroup); rp.draw(6, 1); };
    const rank = { tri: 0, line: 1, point: 2 };
    let masked = false;
    for (const [kind, g1, g2, j] of draws.sort((a, b) => rank[a[0]] - rank[b[0]])) {
      if (!masked && rank[kind] > 0) { drawMask(); masked = true; }
      if (kind === "point" && j.nBaseVerts === 0) continue;
      rp.setPipeline(this.rasterPipelines[kind]);
      rp.setBindGroup(0, this.frameGroup);
      rp.setBindGroup(1, g1);
      rp.setBindGroup(2, g2);
      if (kind === "point") rp.draw(6, j.nBaseVerts);
      else rp.drawIndirect(j.indirect!, INDIRECT.fields!.get("draw")!); // tri: 3·done vertices; line: 6 × done
    }
    if (!masked) drawMask();
    rp.end();
    const pp = enc.beginRenderPass({ colorAttachments: [{ view: out().createView(), loadOp: "clear", storeOp: "store", clearValue: { r: 0, g: 0, b: 0, a: 1 } }] });
    pp.setPipeline(this.presentPipeline);
    pp.setBindGroup(0, tg.present);
    pp.draw(3, 1);
    pp.end();
    const report = this.reports.encode(enc, subJobs, timer, paced);
    d.queue.submit([enc.finish()]);
    report.map(); // read by a later frame, once mapped
    this.inFlight.push(report);
    const t1 = performance.now();
    this.lastJobs = jobs;
    const stats = this.frameStats(ogs, orders, paced);
    stats.ms = { host: t1 - t0, total: performance.now() - t0 };
    this.lastStats = stats;
    return stats;
  }

  /** Read the reports of earlier frames that have come back, oldest first (renderer.py
   * _collect_reports; none is waited for here), and size the lists for the next frames by them. */
  private collectReports() {
    while (this.inFlight.length && this.inFlight[0].ready()) {
      const rep = this.inFlight.shift()!;
      const result = rep.read();
      if (result) {
        this.apply(result.rows, rep.paced);
        this.gpuMs = result.gpuMs;
      }
      this.reports.giveBack(rep);
    }
  }

  /** Frames whose reports have not been read yet. */
  get reportsInFlight(): number { return this.inFlight.length; }

  /** Between frames: read the reports that came back; true when one says that a frame ran out of room
   * (it is on the canvas drawn coarser: draw it again, paced) — renderer.py draws such a frame again
   * at once when it reads the image back. */
  poll(): boolean {
    this.collectReports();
    return this.lastJobs.some((j) => j.kind !== "point" && !j.released && !j.sized);
  }

  /** Take a frame's report rows into the jobs (renderer.py _apply): the statistics, and more room where
   * a recorded frame ran out of it. (A paced frame's rows tell nothing new: it was sized on the host.) */
  private apply(rows: ReportRow[], paced: boolean) {
    if (paced) return;
    for (const [j, counters, report] of rows) if (!j.released) this.applyReport(j, report, counters);
  }

  /** What a recorded frame's Report asks of job j (subdivision.py Subdivider.apply_report): room for a
   * level that stopped for lack of it (within the budget; a refusal is a budget hit, as in a paced frame)
   * or for entries dropped past a capacity (beyond the budget, as a paced frame's last level takes it).
   * Any growth makes the next frame paced. Also the job's frame statistics. */
  private applyReport(j: Job, report: Record<string, number>, counters: Record<string, number>) {
    j.levels = report.levels;
    j.nVerts = Math.min(counters.verts, j.caps.verts);
    j.nDone = Math.min(counters.done, j.caps.done);
    j.nCulled = counters.culled; j.nFans = counters.fans;
    j.budgetHit = false;
    const want: Record<What, number> = { verts: report.want_verts, work: report.want_work, done: report.want_done };
    if (report.limited || report.overflow) {
      j.sized = false;
      for (const what of ["verts", "work", "done"] as What[]) {
        const keep = what === "verts" ? j.nBaseVerts : 0; // the base vertices stay
        if (want[what] > j.caps[what] && !j.ensure(what, want[what], keep)) {
          j.budgetHit = true;
          if (report.overflow) j.ensure(what, want[what], keep, true);
        }
      }
    }
    j.reported = { verts: j.nVerts, done: j.nDone, culled: j.nCulled, fans: j.nFans, levels: j.levels, budgetHit: j.budgetHit };
  }

  /** The frame's statistics from its jobs (renderer.py _frame_stats; a recorded frame: as its latest
   * report, read one or two frames later, left them). */
  private frameStats(ogs: ObjectGPU[], orders: number[], paced: boolean): FrameStats {
    const stats: FrameStats = { primitivesIn: 0, primitivesOut: 0, culled: 0, einsteinFans: 0, levels: 0, budgetHits: 0, verticesProjected: 0,
                                paced, ms: { host: 0, total: 0 }, gpuMs: { ...this.gpuMs },
                                gpuTiming: this.timer.supported ? "timestamp-query" : "unsupported", jobs: [] };
    for (const og of ogs) {
      stats.primitivesIn += og.obj.desc.primitives * orders.length;
      for (const k of orders) for (const j of og.jobs.get(k)!) {
        stats.verticesProjected += j.nBaseVerts;
        const rep = j.reported;
        stats.jobs!.push([j.kind, j.order, j.nBasePrims, rep.done, rep.culled, rep.levels, rep.budgetHit ? 1 : 0]);
        if (j.kind === "point") { stats.primitivesOut += j.nBaseVerts; continue; }
        stats.primitivesOut += rep.done; stats.culled += rep.culled; stats.einsteinFans += rep.fans;
        stats.levels = Math.max(stats.levels, rep.levels); stats.budgetHits += rep.budgetHit ? 1 : 0;
        stats.verticesProjected += rep.verts - j.nBaseVerts;
      }
    }
    return stats;
  }

  // -- the level loop (subdivision.py Subdivider) -------------------------------------------------------

  /** The job's list capacities (Caps) as the passes see them (subdivision.py _write_lists). */
  private writeLists(j: Job) {
    this.device.queue.writeBuffer(j.capsBuf!, 0, packU32(CAPS, { verts: j.caps.verts, work: j.caps.work, done: j.caps.done }));
  }

  /** Start of a frame's subdivision (subdivision.py Subdivider.begin): every job at its base counts,
   * level 0 sized on the host (its input is the base list); Plan, Report, PassInfo, Counters and Caps
   * written. stopLevel: levels from this one on are the last one (paced frames decide it on the host); undefined: a recorded frame, whose jobs record recordDepth() levels, the last of
   * them ending the job. */
  private begin(jobs: Job[], stopLevel?: number) {
    const d = this.device;
    for (const j of jobs) {
      j.reset();
      j.recordLevels = this.recordDepth(j);
      const [nv, nc, nd] = worstCase(j.kind, false);
      d.queue.writeBuffer(j.plan!, 0, packU32(PLAN, { new_verts: nv, children: nc, drawn: nd, level_cap: this.levelCap,
        kind: j.kind === "tri" ? KIND_TRI : KIND_LINE, stop_level: stopLevel ?? j.recordLevels }));
      d.queue.writeBuffer(j.report!, 0, packU32(REPORT, { levels: j.nIn > 0 ? 1 : 0 }));
      d.queue.writeBuffer(j.info, 0, packU32(PASS_INFO, { n: j.nIn, order: j.order, final_level: LEVEL_CONTINUE, n_edges: j.nEdges }));
      d.queue.writeBuffer(j.counters!, 0, packU32(COUNTERS, { verts: j.nVerts }));
      this.writeLists(j);
    }
  }

  /** Whether level 0 (its input: the base list) refines every job within the lists' present capacity, as
   * a recorded frame needs (subdivision.py level0_fits; else a paced frame must size it). */
  private level0Fits(jobs: Job[]): boolean {
    return this.levelCap > 0 && jobs.every((j) => {
      const [nv, nc, nd] = worstCase(j.kind, true), n = j.nBasePrims;
      return j.nBaseVerts + nv * n <= j.caps.verts && nc * n <= j.caps.work && nd * n <= j.caps.done;
    });
  }

  /** The levels after level 0 a recorded frame records for job j (subdivision.py record_depth): as deep
   * as its latest frame went and one level deeper, at most the level cap; the last one ends the job (a
   * frame with input there is limited, and its report says so). */
  private recordDepth(j: Job): number { return Math.min(this.levelCap, j.reported.levels + 1); }

  /** One direct dispatch of compute pass `kind` over n invocations for job j (lists src -> dst). */
  private run(cp: GPUComputePassEncoder, kind: string, j: Job, n: number, worldLines: WorldLineMode, src?: string, dst?: string) {
    const p = this.pass(kind);
    cp.setPipeline(p.pipeline(this.device, worldLines));
    cp.setBindGroup(0, this.frameGroup);
    cp.setBindGroup(1, this.group1(p, j.order));
    cp.setBindGroup(2, this.group2(p, j, src, dst));
    cp.dispatchWorkgroups(...dispatchSize(n));
  }

  /** Level 0 of a job (subdivision.py _dispatch_level0): sized on the host, from the base list. */
  private dispatchLevel0(cp: GPUComputePassEncoder, j: Job, worldLines: WorldLineMode) {
    if (j.kind === "tri") { // level 0 of a mesh: edges, then triangles
      this.run(cp, "edge", j, j.nEdges, worldLines);
      this.run(cp, "tri0", j, j.nIn, worldLines, "base", "work_a");
    } else this.run(cp, j.kind, j, j.nIn, worldLines, "base", "work_a");
  }

  /** The args pass' entry point `entry` (level / finish) for job j: one invocation. */
  private dispatchArgs(cp: GPUComputePassEncoder, j: Job, entry: "level" | "finish") {
    const a = this.pass("args");
    cp.setPipeline(a.pipeline(this.device, true, entry));
    cp.setBindGroup(0, this.frameGroup);
    cp.setBindGroup(1, this.group1(a, j.order));
    cp.setBindGroup(2, this.group2(a, j));
    cp.dispatchWorkgroups(1);
  }

  /** Level ≥ 1 of a job (subdivision.py _dispatch_level): the args pass, then the level pass over the
   * list the level before wrote (level L reads work_a if L is odd, else work_b), dispatched indirectly. */
  private dispatchLevel(cp: GPUComputePassEncoder, j: Job, level: number, worldLines: WorldLineMode) {
    this.dispatchArgs(cp, j, "level");
    const [src, dst] = level % 2 === 1 ? ["work_a", "work_b"] : ["work_b", "work_a"];
    const p = this.pass(j.kind);
    cp.setPipeline(p.pipeline(this.device, worldLines));
    cp.setBindGroup(0, this.frameGroup);
    cp.setBindGroup(1, this.group1(p, j.order));
    cp.setBindGroup(2, this.group2(p, j, src, dst));
    cp.dispatchWorkgroupsIndirect(j.indirect!, INDIRECT.fields!.get("dispatch")!);
  }

  /** Every level of every job into the compute pass cp (subdivision.py record; after begin() returned
   * true): nothing is read back; a level that finds no room ends its job, and the job's Report says so. */
  private record(cp: GPUComputePassEncoder, jobs: Job[], worldLines: WorldLineMode) {
    for (const j of jobs) this.dispatchLevel0(cp, j, worldLines);
    const depth = Math.max(0, ...jobs.map((j) => j.recordLevels));
    for (let level = 1; level <= depth; level++) {
      for (const j of jobs) if (level <= j.recordLevels) this.dispatchLevel(cp, j, level, worldLines);
    }
    for (const j of jobs) this.dispatchArgs(cp, j, "finish");
  }

  /** subdivision.py Subdivider.run_paced: every job one level per submission, its counters read back to
   * size the next level (worst case: worstCase()), the lists grown as it needs (within the memory
   * budget; a level that does not fit is the last one, drawn coarser but connected, and counted as a
   * budget hit). Ends with `finish` (the draw arguments); the jobs are then sized. */
  private async runPaced(jobs: Job[], worldLines: WorldLineMode) {
    const d = this.device;
    this.begin(jobs, this.levelCap + 1);
    for (let level = 0; level <= this.levelCap; level++) {
      const active = jobs.filter((j) => j.nIn > 0);
      if (!active.length) break;
      await this.pacedLevel(active, level, worldLines);
    }
    const enc = d.createCommandEncoder();
    const cp = enc.beginComputePass();
    for (const j of jobs) {
      this.dispatchArgs(cp, j, "finish");
      j.sized = true;
      j.reported = { verts: j.nVerts, done: j.nDone, culled: j.nCulled, fans: j.nFans, levels: j.levels, budgetHit: j.budgetHit };
    }
    cp.end();
    d.queue.submit([enc.finish()]);
  }

  /** One level of the active jobs, sized on the host (subdivision.py _paced_level): list sizes, passes
   * (level 0 direct; levels ≥ 1 the args pass and the indirect level pass, as recorded), counters read
   * back. The host's decision to end a job for lack of memory reaches the args pass as Plan.stop_level. */
  private async pacedLevel(active: Job[], level: number, worldLines: WorldLineMode) {
    const d = this.device;
    const finals: number[] = [];
    for (const j of active) {
      let final = level === this.levelCap ? LEVEL_FINAL_CAP : LEVEL_CONTINUE;
      const [newVerts, children, drawn] = worstCase(j.kind, j.src === "base");
      if (final === LEVEL_CONTINUE) {
        const keepWork = j.src !== "base" ? j.nIn : 0;
        const ok = j.ensure("verts", j.nVerts + newVerts * j.nIn, j.nVerts) && j.ensure("work", children * j.nIn, keepWork)
          && j.ensure("done", j.nDone + drawn * j.nIn, j.nDone);
        if (!ok) { final = LEVEL_FINAL_BUDGET; j.budgetHit = true; }
      }
      if (final !== LEVEL_CONTINUE) { // the last level must fit
        j.ensure("verts", j.nVerts + newVerts * j.nIn, j.nVerts, true);
        j.ensure("done", j.nDone + drawn * j.nIn, j.nDone, true);
      }
      finals.push(final);
      this.writeLists(j);
      if (level === 0) {
        d.queue.writeBuffer(j.info, 0, packU32(PASS_INFO, { n: j.nIn, order: j.order, final_level: final, n_edges: j.nEdges }));
        d.queue.writeBuffer(j.counters!, 0, packU32(COUNTERS, { verts: j.nVerts, work: 0, done: j.nDone, culled: j.nCulled, fans: j.nFans }));
      } else if (final === LEVEL_FINAL_BUDGET) { // the args pass makes this level the last one
        d.queue.writeBuffer(j.plan!, PLAN.fields!.get("stop_level")!, new Uint32Array([level]));
      }
    }
    const stride = COUNTERS.size, size = stride * active.length;
    if (!this.gather || this.gather.size < size) {
      this.gather?.destroy();
      this.gather = d.createBuffer({ size: Math.max(2 * size, 256), usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    }
    const enc = d.createCommandEncoder();
    const cp = enc.beginComputePass();
    for (const j of active) {
      if (level === 0) this.dispatchLevel0(cp, j, worldLines);
      else this.dispatchLevel(cp, j, level, worldLines);
    }
    cp.end();
    active.forEach((j, i) => enc.copyBufferToBuffer(j.counters!, 0, this.gather!, stride * i, stride));
    d.queue.submit([enc.finish()]);
    await this.gather.mapAsync(GPUMapMode.READ, 0, size);
    const words = new Uint32Array(this.gather.getMappedRange(0, size).slice(0));
    this.gather.unmap();
    active.forEach((j, i) => {
      const c = readU32(COUNTERS, words, stride * i);
      j.levels = level + 1;
      j.nVerts = Math.min(c.verts, j.caps.verts);
      j.nDone = Math.min(c.done, j.caps.done);
      j.nCulled = c.culled; j.nFans = c.fans;
      if (finals[i] !== LEVEL_CONTINUE) j.nIn = 0;
      else { j.nIn = Math.min(c.work, j.caps.work); j.src = j.dst(); }
    });
  }

  /** Projected vertices (PVert, 16 float32 each) of job `index` of the last frame, for tests. */
  async readPverts(index: number, count: number): Promise<Float32Array> {
    const j = this.lastJobs[index];
    const size = Math.min(count, j.caps.verts) * PVERT_BYTES;
    const buf = this.device.createBuffer({ size, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const enc = this.device.createCommandEncoder();
    enc.copyBufferToBuffer(j.buf("pverts"), 0, buf, 0, size);
    this.device.queue.submit([enc.finish()]);
    await buf.mapAsync(GPUMapMode.READ);
    const out = new Float32Array(buf.getMappedRange().slice(0));
    buf.unmap(); buf.destroy();
    return out;
  }

  /** The linear frame of the last render as float16 → float32 (H, W, 4) values (for tests). */
  async readLinear(): Promise<{ width: number; height: number; data: Float32Array }> {
    const t = this.targets!;
    const row = t.w * 8, padded = Math.ceil(row / 256) * 256;
    const buf = this.device.createBuffer({ size: padded * t.h, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const enc = this.device.createCommandEncoder();
    enc.copyTextureToBuffer({ texture: t.color }, { buffer: buf, bytesPerRow: padded, rowsPerImage: t.h }, [t.w, t.h, 1]);
    this.device.queue.submit([enc.finish()]);
    await buf.mapAsync(GPUMapMode.READ);
    const raw = new Uint16Array(buf.getMappedRange().slice(0));
    buf.unmap(); buf.destroy();
    const out = new Float32Array(t.w * t.h * 4);
    for (let y = 0; y < t.h; y++) for (let x = 0; x < t.w * 4; x++) out[y * t.w * 4 + x] = half(raw[(y * padded) / 2 + x]);
    return { width: t.w, height: t.h, data: out };
  }
}

function half(h: number): number {
  const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 0x1f, f = h & 0x3ff;
  if (e === 0) return s * 2 ** -14 * (f / 1024);
  if (e === 31) return f ? NaN : s * Infinity;
  return s * 2 ** (e - 15) * (1 + f / 1024);
}
