// Scenes in the format of `bhraster export-scene` (bhraster/web/export.py): scene.json + scene.glb
// (glTF 2.0, one glTF mesh per renderer chunk) + textures/*.png + blackbody.bin. Vertices are packed
// into struct WVert of project.wgsl (20 float32), as bhraster.render.renderer._wverts packs them.
import type { CameraDesc, Vec3 } from "./frame";
import { checkSceneDoc } from "./scenedoc";
import { fetchChecked } from "./tables";
import { Fields, LoadError, parseJson, show } from "./validate";

export interface MaterialDesc {
  color: Vec3; texture: string | null; blackbody: boolean; radiance?: string; emissive: boolean;
  ambient: number; diffuse: number; specular: number; shininess: number; double_sided: boolean;
}
export interface ObjectDesc {
  kind: "mesh" | "lines" | "points"; pieces: number[]; vertices: number; primitives: number; worldline?: number;
  material?: MaterialDesc; color?: Vec3; size_px?: number; width_px?: number;
  radiance?: string; // lines and points: "color" or "blackbody" (meshes: material.radiance)
}
export interface SceneDoc {
  format: string; version: number; name: string; camera: CameraDesc;
  render: { orders: number[]; subdivision_px: number; background: Vec3; magnification: boolean; exposure: number;
            tonemap?: string; auto_exposure?: boolean; bloom?: number };
  radiance_codes?: Record<string, number>; // radiance mode -> the value the shaders read (colour.RADIANCE_CODES)
  lights: { direction: Vec3; color: Vec3; intensity: number }[];
  objects: ObjectDesc[]; glb: string;
  worldlines?: number[][]; // moving objects: 8 float32 per world line (scene/motion.py pack())
  worldline_stationary?: boolean[]; // per world line: a stationary flow (motion.py `stationary`)
  keyframes?: number[][];  // (t, X) rows shared by keyframed world lines
  blackbody: { file: string; t_min: number; t_max: number; size: number };
  files: Record<string, { bytes: number; sha256: string }>;
}

/** One chunk of an object: packed WVerts and (for lines / triangles) its primitives as vec4<u32>. */
export interface Piece { wverts: Float32Array<ArrayBuffer>; nVerts: number; prims: Uint32Array<ArrayBuffer> | null; nPrims: number; }
/** radiance: the code the shaders read for the object's radiance mode (Material.bb.x, style.color.w). */
export interface SceneObject { desc: ObjectDesc; kind: "tri" | "line" | "point"; pieces: Piece[]; texture: ImageBitmap | null; radiance: number; }
export interface LoadedScene { doc: SceneDoc; objects: SceneObject[]; lut: Float32Array<ArrayBuffer>; }

interface Gltf {
  meshes: { primitives: { attributes: Record<string, number>; indices?: number; mode?: number }[] }[];
  accessors: { bufferView: number; byteOffset?: number; componentType: number; count: number; type: string }[];
  bufferViews: { byteOffset?: number; byteLength: number }[];
}

const WIDTH: Record<string, number> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
const FLOAT = 5126, UINT = 5125; // glTF componentType of float32 and uint32
/** Each vertex attribute the page reads: its glTF type and WVert column (renderer._wverts). */
const ATTRIBUTES: Record<string, { type: string; col: number }> = {
  POSITION: { type: "VEC3", col: 0 }, _TEMPERATURE: { type: "SCALAR", col: 3 }, NORMAL: { type: "VEC3", col: 4 },
  TEXCOORD_0: { type: "VEC2", col: 8 }, COLOR_0: { type: "VEC3", col: 12 }, _BRIGHTNESS: { type: "SCALAR", col: 12 },
  _VELOCITY: { type: "VEC3", col: 16 }, _WORLDLINE: { type: "SCALAR", col: 19 },
};
/** glTF primitive mode of each piece kind (points 0, lines 1, triangles 4). */
const MODE: Record<string, number> = { point: 0, line: 1, tri: 4 };

interface Glb { json: Gltf; bin: Uint8Array; file: string; f: Fields }

/** Split a .glb (file: its url, for messages) into its JSON and binary chunks (glTF 2.0 §4.4), the
 * header, chunk lengths and the JSON's meshes / accessors / bufferViews lists checked. */
export function parseGlb(buf: ArrayBuffer, file = "scene.glb"): Glb {
  const dv = new DataView(buf);
  if (buf.byteLength < 20 || dv.getUint32(0, true) !== 0x46546c67 || dv.getUint32(4, true) !== 2) {
    throw new LoadError(file, "not a glTF 2.0 binary file");
  }
  const jsonLen = dv.getUint32(12, true);
  if (dv.getUint32(16, true) !== 0x4e4f534a || jsonLen > buf.byteLength - 20) throw new LoadError(file, "its JSON chunk is missing or truncated");
  const raw = parseJson(file, new Uint8Array(buf, 20, jsonLen));
  const binStart = 20 + jsonLen;
  if (binStart + 8 > buf.byteLength || dv.getUint32(binStart + 4, true) !== 0x004e4942) throw new LoadError(file, "its binary chunk is missing");
  const binLen = dv.getUint32(binStart, true);
  if (binLen > buf.byteLength - binStart - 8) throw new LoadError(file, `its binary chunk holds ${buf.byteLength - binStart - 8} bytes, not ${binLen}`);
  const f = new Fields(file);
  const json = f.object(raw, "the glTF JSON");
  for (const k of ["meshes", "accessors", "bufferViews"]) f.array(json[k], k);
  return { json: json as unknown as Gltf, bin: new Uint8Array(buf, binStart + 8, binLen), file, f };
}

/** Accessor `index` of the glb as float32 or uint32 values (an aligned copy), checked: its type
 * (`type`), component type (`component`), count (`count`, when given) and byte range within its
 * bufferView and the binary chunk; float values finite. */
function accessor(g: Glb, index: unknown, type: string, component: number, count?: number): { data: Float32Array | Uint32Array; width: number; count: number } {
  const f = g.f;
  const i = f.integer(index, "an accessor index", 0, g.json.accessors.length - 1);
  const at = `accessors[${i}]`;
  const a = f.object(g.json.accessors[i], at);
  const v = f.integer(a.bufferView, `${at}.bufferView`, 0, g.json.bufferViews.length - 1);
  const view = f.object(g.json.bufferViews[v], `bufferViews[${v}]`);
  if (a.type !== type) f.fail(`${at}.type`, `must be ${type}, not ${show(a.type)}`);
  if (a.componentType !== component) f.fail(`${at}.componentType`, `must be ${component}, not ${show(a.componentType)}`);
  const n = f.integer(a.count, `${at}.count`);
  if (count !== undefined && n !== count) f.fail(`${at}.count`, `must be ${count} (the vertex count), not ${n}`);
  const width = WIDTH[type];
  if (view.byteStride !== undefined && view.byteStride !== 4 * width) f.fail(`bufferViews[${v}].byteStride`, `must be ${4 * width} (tightly packed), not ${show(view.byteStride)}`);
  const viewStart = f.integer(view.byteOffset ?? 0, `bufferViews[${v}].byteOffset`);
  const viewLen = f.integer(view.byteLength, `bufferViews[${v}].byteLength`);
  if (viewStart + viewLen > g.bin.length) f.fail(`bufferViews[${v}]`, `ends at byte ${viewStart + viewLen}, past the binary chunk's ${g.bin.length}`);
  const off = f.integer(a.byteOffset ?? 0, `${at}.byteOffset`);
  if (off % 4) f.fail(`${at}.byteOffset`, `must be a multiple of 4, not ${off}`);
  const len = n * width * 4;
  if (off + len > viewLen) f.fail(at, `needs ${off + len} bytes of bufferViews[${v}], which holds ${viewLen}`);
  const start = viewStart + off;
  const bytes = g.bin.slice(start, start + len).buffer; // aligned copy
  const data = component === UINT ? new Uint32Array(bytes) : new Float32Array(bytes);
  if (component === FLOAT) for (let k = 0; k < data.length; k++) if (!Number.isFinite(data[k])) f.fail(at, `value ${k} is not a finite number`);
  return { data, width, count: n };
}

/** One glb mesh as a Piece: its vertices packed as WVerts (20 float32), its primitives as vec4<u32>,
 * every index below the vertex count and (worldLines: the scene's count) every 1-based world line
 * index of _WORLDLINE an integer in 0..worldLines. */
function piece(g: Glb, meshIndex: number, kind: string, worldLines: number): Piece {
  const f = g.f;
  const at = `meshes[${meshIndex}]`;
  const mesh = f.object(g.json.meshes[meshIndex], at);
  const prim = f.object(f.array(mesh.primitives, `${at}.primitives`, { min: 1 })[0], `${at}.primitives[0]`);
  const attrs = f.object(prim.attributes, `${at}.primitives[0].attributes`);
  if (prim.mode !== undefined && prim.mode !== MODE[kind]) f.fail(`${at}.primitives[0].mode`, `must be ${MODE[kind]} for ${kind} pieces, not ${show(prim.mode)}`);
  if (attrs.POSITION === undefined) f.fail(`${at}.primitives[0].attributes`, "have no POSITION");
  const n = accessor(g, attrs.POSITION, "VEC3", FLOAT).count;
  const w = new Float32Array(n * 20);
  const read = (name: string) => attrs[name] === undefined ? null : accessor(g, attrs[name], ATTRIBUTES[name].type, FLOAT, n).data;
  const put = (name: string) => {
    const a = read(name);
    if (!a) return false;
    const { col } = ATTRIBUTES[name], width = WIDTH[ATTRIBUTES[name].type];
    for (let i = 0; i < n; i++) for (let j = 0; j < width; j++) w[i * 20 + col + j] = a[i * width + j];
    return true;
  };
  put("POSITION");
  put("_TEMPERATURE");
  put("NORMAL");
  put("TEXCOORD_0");
  if (!put("COLOR_0")) {
    // colour factor: points' brightness on every channel, else 1 (renderer._wverts)
    const b = read("_BRIGHTNESS");
    for (let i = 0; i < n; i++) { const x = b ? b[i] : 1; w[i * 20 + 12] = x; w[i * 20 + 13] = x; w[i * 20 + 14] = x; }
  }
  put("_VELOCITY");
  const wl = read("_WORLDLINE"); // WVert.vel.w: 1-based world line of a moving object
  if (wl) {
    for (let i = 0; i < n; i++) {
      if (!Number.isInteger(wl[i]) || wl[i] < 0 || wl[i] > worldLines) {
        f.fail(`${at} _WORLDLINE`, `vertex ${i} names world line ${show(wl[i])} of ${worldLines}`);
      }
      w[i * 20 + 19] = wl[i];
    }
  }
  let prims: Uint32Array<ArrayBuffer> | null = null;
  let nPrims = 0;
  if (kind !== "point") {
    if (prim.indices === undefined) f.fail(`${at}.primitives[0]`, `is a ${kind === "tri" ? "triangle" : "line"} piece without indices`);
    const per = kind === "tri" ? 3 : 2;
    const idx = accessor(g, prim.indices, "SCALAR", UINT).data;
    if (idx.length % per) f.fail(`${at}.primitives[0].indices`, `hold ${idx.length} indices, not a multiple of ${per}`);
    nPrims = idx.length / per;
    prims = new Uint32Array(nPrims * 4);
    for (let t = 0; t < nPrims; t++) for (let j = 0; j < per; j++) {
      const k = idx[t * per + j];
      if (k >= n) f.fail(`${at}.primitives[0].indices`, `name vertex ${k} in primitive ${t}, of ${n} vertices`);
      prims[t * 4 + j] = k;
    }
  }
  return { wverts: w, nVerts: n, prims, nPrims };
}

/** The shaders' code of an object's radiance mode (scene.json radiance_codes; scenes without the field:
 * colour only, 1). An unknown mode is an error naming it. */
function radianceCode(doc: SceneDoc, desc: ObjectDesc): number {
  const mode = (desc.kind === "mesh" ? desc.material?.radiance : desc.radiance) ?? "color";
  const codes: unknown = doc.radiance_codes ?? { color: 1 };
  if (typeof codes !== "object" || codes === null || Array.isArray(codes)) {
    throw new LoadError("scene.json", "radiance_codes is not a table of mode names");
  }
  const code = typeof mode === "string" && Object.hasOwn(codes, mode) ? (codes as Record<string, unknown>)[mode] : undefined;
  if (typeof code !== "number" || !Number.isFinite(code)) {
    throw new LoadError("scene.json", `unknown radiance mode ${show(mode)} of a ${desc.kind} object`);
  }
  return code;
}

/** The scene exported at baseUrl (scene.json, its glb, textures and blackbody table), every file
 * checked before use: any problem is one LoadError naming the file. */
export async function loadScene(baseUrl: string, progress?: (m: string) => void): Promise<LoadedScene> {
  const base = baseUrl.endsWith("/") ? baseUrl : baseUrl + "/";
  const file = base + "scene.json";
  let res: Response;
  try { res = await fetch(file); } catch (e) {
    throw new LoadError(file, `cannot load the scene (${e instanceof Error ? e.message : String(e)})`);
  }
  if (!res.ok) throw new LoadError(file, `no scene here (HTTP ${res.status}); write it with \`bhraster export-scene NAME -o DIR\``);
  const doc = checkSceneDoc(parseJson(file, await res.arrayBuffer()), file);
  progress?.(`loading scene ${doc.name}…`);
  const sha = (f: string) => doc.files?.[f]?.sha256;
  const [glbBuf, lutBuf] = await Promise.all([fetchChecked(base + doc.glb, sha(doc.glb)),
                                              fetchChecked(base + doc.blackbody.file, sha(doc.blackbody.file))]);
  const g = parseGlb(glbBuf, base + doc.glb);
  // blackbody.bin: `size` rgba float32 rows, finite
  const lutFile = base + doc.blackbody.file;
  if (lutBuf.byteLength !== 16 * doc.blackbody.size) throw new LoadError(lutFile, `${lutBuf.byteLength} bytes, expected ${16 * doc.blackbody.size} (${doc.blackbody.size} rgba float32 rows)`);
  const lut = new Float32Array(lutBuf);
  for (let i = 0; i < lut.length; i++) if (!Number.isFinite(lut[i])) throw new LoadError(lutFile, `value ${i} is not a finite number`);
  const worldLines = (doc.worldlines ?? []).length;
  const textures = new Map<string, ImageBitmap>();
  const objects: SceneObject[] = [];
  for (const [i, desc] of doc.objects.entries()) {
    const kind = desc.kind === "mesh" ? "tri" : desc.kind === "lines" ? "line" : "point";
    let texture: ImageBitmap | null = null;
    const uri = desc.material?.texture;
    if (uri) {
      if (!textures.has(uri)) {
        const blob = new Blob([await fetchChecked(base + uri, sha(uri))], { type: "image/png" });
        let image: ImageBitmap;
        try { image = await createImageBitmap(blob, { colorSpaceConversion: "none", premultiplyAlpha: "none" }); } catch (e) {
          throw new LoadError(base + uri, `not a decodable PNG image (${e instanceof Error ? e.message : String(e)})`);
        }
        textures.set(uri, image);
      }
      texture = textures.get(uri)!;
    }
    const pieces = desc.pieces.map((m, j) => {
      if (m >= g.json.meshes.length) throw new LoadError(file, `objects[${i}].pieces[${j}] names glb mesh ${m}, of ${g.json.meshes.length}`);
      return piece(g, m, kind, worldLines);
    });
    // the counts the renderer sizes its buffers by must be those of the glb
    const nVerts = pieces.reduce((s, p) => s + p.nVerts, 0);
    const nPrims = kind === "point" ? nVerts : pieces.reduce((s, p) => s + p.nPrims, 0);
    if (nVerts !== desc.vertices || nPrims !== desc.primitives) {
      throw new LoadError(file, `objects[${i}] declares ${desc.vertices} vertices and ${desc.primitives} primitives; its glb meshes hold ${nVerts} and ${nPrims}`);
    }
    objects.push({ desc, kind, pieces, texture, radiance: radianceCode(doc, desc) });
  }
  return { doc, objects, lut };
}
