// WGSL assembly: the project's own shader files (imported raw from ../src/bhraster at build time, one
// source for Python and browser), concatenated in the order of render/projection.py compute_source(),
// render/subdivision.py (the subdivision passes and the args pass subdivide_args.wgsl) and
// render/raster.py render_source().
//
// Binding of the small read-only parameter structs. The package binds `frame` (Frame), `table_map`
// (TableMap), `info` (PassInfo) and `caps` (Caps) as `var<storage, read>` (lavapipe recompiles a shader
// whenever a uniform that steers branches changes); the subdivision passes then use 10 storage buffers
// per stage, more than WebGPU's default 8 (many tablets stop there). In "uniform" mode the page rewrites
// exactly those four declarations to `var<uniform>` (6 storage buffers at most per stage); the layouts
// follow automatically (declaredEntries), and uniformSafe() checks that the structs read the same bytes
// under the uniform address space's layout rules (16-byte array strides, 16-aligned nested structs).
import { structLayout } from "./wgsl_layout";

const found = {
  ...import.meta.glob("../../src/bhraster/render/shaders/*.wgsl", { query: "?raw", import: "default", eager: true }),
  ...import.meta.glob("../../src/bhraster/tables/lookup.wgsl", { query: "?raw", import: "default", eager: true }),
} as Record<string, string>;

/** File name -> WGSL source of every shader of the package (as the package ships it). */
export const SHADERS: Record<string, string> = Object.fromEntries(
  Object.entries(found).map(([path, src]) => [path.slice(path.lastIndexOf("/") + 1), src]));

/** The read-only parameter structs the "uniform" mode binds as uniforms: variable name -> struct. */
export const PARAM_VARS: Record<string, string> = { frame: "Frame", table_map: "TableMap", info: "PassInfo", caps: "Caps" };

export type BindMode = "storage" | "uniform";
let mode: BindMode = "storage";
/** Choose how the parameter structs are bound (before any pipeline is built). */
export function setBindMode(m: BindMode) { mode = m; }
export function bindMode(): BindMode { return mode; }

const PARAM_RE = new RegExp(`var<storage,\\s*read>(\\s+(?:${Object.keys(PARAM_VARS).join("|")})\\s*:)`, "g");

/** A shader file as the page compiles it: the package's source, with the parameter structs turned into
 * uniforms in "uniform" mode. */
export function shader(name: string): string {
  const s = SHADERS[name];
  if (s === undefined) throw new Error(`the page was built without ${name}`);
  return mode === "uniform" ? s.replace(PARAM_RE, "var<uniform>$1") : s;
}

/** project.wgsl as shipped (struct layouts: Frame, WVert, PVert…, the same in both modes). */
export const PROJECT_WGSL = SHADERS["project.wgsl"];

/** All WGSL of the package, for struct look-ups. */
const ALL_WGSL = Object.values(SHADERS).join("\n");

/** Throw unless every parameter struct has the same layout under uniform and storage rules (WGSL
 * would reject a uniform array with a stride that is not a multiple of 16, and the host packs the bytes
 * of the storage layout) and fits a uniform binding (64 KiB by default). */
export function uniformSafe(maxUniformBytes = 65536) {
  for (const [v, s] of Object.entries(PARAM_VARS)) {
    const u = structLayout(s, ALL_WGSL, "uniform"), st = structLayout(s, ALL_WGSL, "storage");
    const same = [...u.fields!].every(([f, o]) => st.fields!.get(f) === o);
    if (!same) throw new Error(`struct ${s} (${v}) does not have the same layout as a uniform; the page cannot bind it as one`);
    if (u.size > maxUniformBytes) throw new Error(`struct ${s} (${v}) is ${u.size} bytes, more than a uniform binding holds (${maxUniformBytes})`);
  }
}

export function projectWgsl(): string { return shader("project.wgsl"); }

/** A compute pass: ray model (tables/lookup.wgsl + rays_table.wgsl, or rays_flat.wgsl) + project.wgsl + passes. */
export function computeSource(passes: string[], flat: boolean): string {
  const head = flat ? shader("rays_flat.wgsl") : shader("lookup.wgsl") + "\n" + shader("rays_table.wgsl");
  return [head, projectWgsl(), ...passes.map(shader)].join("\n");
}

/** The compute passes of a frame (projection.py, subdivision.py), as file lists for computeSource. */
export const COMPUTE_PASSES: Record<string, string[]> = {
  project: ["project_vertices.wgsl"],
  tri: ["subdivide_common.wgsl", "subdivide_triangles.wgsl"],
  line: ["subdivide_common.wgsl", "subdivide_lines.wgsl"],
  edge: ["subdivide_common.wgsl", "subdivide_edges.wgsl"],   // level 0 of meshes, per unique edge
  tri0: ["subdivide_common.wgsl", "subdivide_triangles0.wgsl"], // then per triangle
  args: ["subdivide_args.wgsl"], // the level loop's GPU side (subdivision.py Subdivider._args): no subdivide_common.wgsl
};

/** Entry points of each compute pass (one bind-group layout holds what any of them uses): `main`,
 * except the args pass, `level` (before each level ≥ 1) and `finish` (after the last level). */
export const ENTRY_POINTS: Record<string, string[]> = { args: ["level", "finish"] };
export const entryPoints = (kind: string): string[] => ENTRY_POINTS[kind] ?? ["main"];

/** The identifiers used by any of the entry points (usedNames). */
export function usedByAny(src: string, entries: string[]): Set<string> {
  const out = new Set<string>();
  for (const e of entries) for (const n of usedNames(src, e)) out.add(n);
  return out;
}

/** A render pass: flat ray stubs + project.wgsl + (black-body constants + blackbody.wgsl) + the pass.
 * tMin/tMax: the colour table's temperature range (bhraster.colour LUT_T_MIN/MAX, from scene.json). */
export function renderSource(pass: string, tMin: number, tMax: number, blackbody = true): string {
  const consts = `const LUT_T_MIN: f32 = ${tMin.toFixed(1)};\nconst LUT_T_MAX: f32 = ${tMax.toFixed(1)};\n`;
  const bb = blackbody ? [consts, shader("blackbody.wgsl")] : [];
  return [shader("rays_flat.wgsl"), projectWgsl(), ...bb, shader(pass)].join("\n");
}

const stripComments = (src: string) => src.replace(/\/\/.*$/gm, "");

/** Identifiers referenced by the entry point `entry` and the functions it calls (transitively): what
 * WGSL calls the statically used module-scope variables, among others. */
export function usedNames(src: string, entry = "main"): Set<string> {
  const code = stripComments(src);
  const bodies = new Map<string, string>();
  for (const m of code.matchAll(/\bfn\s+(\w+)\s*\(/g)) {
    const open = code.indexOf("{", m.index!);
    let depth = 0, i = open;
    for (; i < code.length; i++) {
      if (code[i] === "{") depth++;
      else if (code[i] === "}" && --depth === 0) break;
    }
    bodies.set(m[1], code.slice(m.index!, i + 1));
  }
  if (!bodies.has(entry)) throw new Error(`no entry point ${entry}`);
  const seen = new Set<string>([entry]), names = new Set<string>(), todo = [entry];
  while (todo.length) {
    for (const id of bodies.get(todo.pop()!)!.match(/\b[A-Za-z_]\w*\b/g) ?? []) {
      names.add(id);
      if (bodies.has(id) && !seen.has(id)) { seen.add(id); todo.push(id); }
    }
  }
  return names;
}

export interface Declared { name: string; entry: GPUBindGroupLayoutEntry }

/** Bindings of group `group` as declared in a WGSL source, with their variable names: buffers (uniform,
 * storage read / read_write), textures (1d/3d: unfilterable-float, read with textureLoad; 2d: float,
 * sampled) and samplers, so the page's layouts follow the shaders whatever binding types they choose.
 * With `used`, only the variables the entry point uses (as the Python renderer's explicit layouts). */
export function declared(src: string, group: number, visibility: number, used?: Set<string>): Declared[] {
  const code = stripComments(src);
  const re = /@group\((\d+)\)\s*@binding\((\d+)\)\s*var(?:<([^>]*)>)?\s+(\w+)\s*:\s*([\w<>, ]+?)\s*;/g;
  const out: Declared[] = [];
  for (const m of code.matchAll(re)) {
    if (Number(m[1]) !== group) continue;
    const binding = Number(m[2]);
    const space = (m[3] ?? "").replace(/\s+/g, "");
    const name = m[4];
    const type = m[5].replace(/\s+/g, "");
    if (used && !used.has(name)) continue;
    let entry: GPUBindGroupLayoutEntry;
    if (space === "uniform") entry = { binding, visibility, buffer: { type: "uniform" } };
    else if (space.startsWith("storage")) entry = { binding, visibility, buffer: { type: space.endsWith("read_write") ? "storage" : "read-only-storage" } };
    else if (type.startsWith("texture_3d")) entry = { binding, visibility, texture: { sampleType: "unfilterable-float", viewDimension: "3d" } };
    else if (type.startsWith("texture_1d")) entry = { binding, visibility, texture: { sampleType: "unfilterable-float", viewDimension: "1d" } };
    else if (type.startsWith("texture_2d")) entry = { binding, visibility, texture: { sampleType: "float" } };
    else if (type === "sampler") entry = { binding, visibility, sampler: { type: "filtering" } };
    else throw new Error(`cannot make a bind-group layout entry for @group(${group}) @binding(${binding}) ${space} ${type}`);
    out.push({ name, entry });
  }
  return out.sort((a, b) => a.entry.binding - b.entry.binding);
}

export function declaredEntries(src: string, group: number, visibility: number, used?: Set<string>): GPUBindGroupLayoutEntry[] {
  return declared(src, group, visibility, used).map((d) => d.entry);
}

/** Storage buffers per shader stage the compute passes use in the current mode (WebGPU's default limit
 * is 8): the largest count over the passes, every group, used bindings only. */
export function storageBuffersNeeded(): number {
  let most = 0;
  for (const [kind, files] of Object.entries(COMPUTE_PASSES)) {
    const src = computeSource(files, false);
    const used = usedByAny(src, entryPoints(kind));
    let n = 0;
    for (const g of [0, 1, 2, 3]) n += declared(src, g, 0, used).filter((d) => d.entry.buffer && d.entry.buffer.type !== "uniform").length;
    most = Math.max(most, n);
  }
  return most;
}
