// WGSL assembly: the project's own shader files (imported raw from ../src/bhraster at build time, one
// source for Python and browser), concatenated in the order of render/projection.py compute_source(),
// render/subdivision.py and render/raster.py render_source().
const found = {
  ...import.meta.glob("../../src/bhraster/render/shaders/*.wgsl", { query: "?raw", import: "default", eager: true }),
  ...import.meta.glob("../../src/bhraster/tables/lookup.wgsl", { query: "?raw", import: "default", eager: true }),
} as Record<string, string>;

/** File name -> WGSL source of every shader of the package. */
export const SHADERS: Record<string, string> = Object.fromEntries(
  Object.entries(found).map(([path, src]) => [path.slice(path.lastIndexOf("/") + 1), src]));

export function has(name: string): boolean { return name in SHADERS; }

export function shader(name: string): string {
  const s = SHADERS[name];
  if (s === undefined) throw new Error(`the page was built without ${name}`);
  return s;
}

export const PROJECT_WGSL = shader("project.wgsl");

/** Which subdivision host design the shaders implement: "gpu-levels" (subdivide_level.wgsl sizes every
 * level on the GPU, one submission per frame) or "host-levels" (the host reads the counters back after
 * each level). */
export const SUBDIVISION: "gpu-levels" | "host-levels" =
  has("subdivide_level.wgsl") && has("subdivide_state.wgsl") ? "gpu-levels" : "host-levels";

/** A compute pass: ray model (tables/lookup.wgsl + rays_table.wgsl, or rays_flat.wgsl) + project.wgsl + passes. */
export function computeSource(passes: string[], flat: boolean): string {
  const head = flat ? shader("rays_flat.wgsl") : shader("lookup.wgsl") + "\n" + shader("rays_table.wgsl");
  return [head, PROJECT_WGSL, ...passes.map(shader)].join("\n");
}

/** A render pass: flat ray stubs + project.wgsl + (black-body constants + blackbody.wgsl) + the pass.
 * tMin/tMax: the colour table's temperature range (bhraster.colour LUT_T_MIN/MAX, from scene.json). */
export function renderSource(pass: string, tMin: number, tMax: number, blackbody = true): string {
  const consts = `const LUT_T_MIN: f32 = ${tMin.toFixed(1)};\nconst LUT_T_MAX: f32 = ${tMax.toFixed(1)};\n`;
  const bb = blackbody ? [consts, shader("blackbody.wgsl")] : [];
  return [shader("rays_flat.wgsl"), PROJECT_WGSL, ...bb, shader(pass)].join("\n");
}

/** Bind-group layout entries of group `group` as declared in a WGSL source: buffers (uniform, storage
 * read / read_write), textures (1d/3d: unfilterable-float, read with textureLoad; 2d: float, sampled)
 * and samplers, so the page's layouts follow the shaders whatever binding types they choose. */
export function declaredEntries(src: string, group: number, visibility: number): GPUBindGroupLayoutEntry[] {
  const code = src.replace(/\/\/.*$/gm, "");
  const re = /@group\((\d+)\)\s*@binding\((\d+)\)\s*var(?:<([^>]*)>)?\s+\w+\s*:\s*([\w<>, ]+?)\s*;/g;
  const out: GPUBindGroupLayoutEntry[] = [];
  for (const m of code.matchAll(re)) {
    if (Number(m[1]) !== group) continue;
    const binding = Number(m[2]);
    const space = (m[3] ?? "").replace(/\s+/g, "");
    const type = m[4].replace(/\s+/g, "");
    if (space === "uniform") out.push({ binding, visibility, buffer: { type: "uniform" } });
    else if (space.startsWith("storage")) out.push({ binding, visibility, buffer: { type: space.endsWith("read_write") ? "storage" : "read-only-storage" } });
    else if (type.startsWith("texture_3d")) out.push({ binding, visibility, texture: { sampleType: "unfilterable-float", viewDimension: "3d" } });
    else if (type.startsWith("texture_1d")) out.push({ binding, visibility, texture: { sampleType: "unfilterable-float", viewDimension: "1d" } });
    else if (type.startsWith("texture_2d")) out.push({ binding, visibility, texture: { sampleType: "float" } });
    else if (type === "sampler") out.push({ binding, visibility, sampler: { type: "filtering" } });
    else throw new Error(`cannot make a bind-group layout entry for @group(${group}) @binding(${binding}) ${space} ${type}`);
  }
  return out.sort((a, b) => a.binding - b.binding);
}

/** Storage buffers per shader stage the compute passes declare (WebGPU's default limit is 8). */
export function storageBuffersNeeded(): number {
  const count = (src: string) => (src.replace(/\/\/.*$/gm, "").match(/var<storage/g) ?? []).length;
  const tables = count(shader("rays_table.wgsl")) + count(PROJECT_WGSL);
  const passes = ["project_vertices.wgsl", "subdivide_common.wgsl"].map((f) => count(shader(f)));
  return tables + Math.max(...passes);
}
