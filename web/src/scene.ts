// Scenes in the format of `bhraster export-scene` (bhraster/web/export.py): scene.json + scene.glb
// (glTF 2.0, one glTF mesh per renderer chunk) + textures/*.png + blackbody.bin. Vertices are packed
// into struct WVert of project.wgsl (20 float32), as bhraster.render.renderer._wverts packs them.
import type { CameraDesc, Vec3 } from "./frame";
import { fetchChecked } from "./tables";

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

/** Split a .glb into its JSON and binary chunks (glTF 2.0 §4.4). */
export function parseGlb(buf: ArrayBuffer): { json: Gltf; bin: Uint8Array } {
  const dv = new DataView(buf);
  if (dv.getUint32(0, true) !== 0x46546c67 || dv.getUint32(4, true) !== 2) throw new Error("not a glTF 2.0 binary file");
  const jsonLen = dv.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 20, jsonLen))) as Gltf;
  const binStart = 20 + jsonLen;
  const binLen = dv.getUint32(binStart, true);
  return { json, bin: new Uint8Array(buf, binStart + 8, binLen) };
}

function accessor(g: { json: Gltf; bin: Uint8Array }, index: number): { data: Float32Array | Uint32Array; width: number; count: number } {
  const a = g.json.accessors[index];
  const view = g.json.bufferViews[a.bufferView];
  const width = WIDTH[a.type];
  const start = (view.byteOffset ?? 0) + (a.byteOffset ?? 0);
  const bytes = g.bin.slice(start, start + a.count * width * 4).buffer; // aligned copy
  const data = a.componentType === 5125 ? new Uint32Array(bytes) : new Float32Array(bytes);
  return { data, width, count: a.count };
}

function piece(g: { json: Gltf; bin: Uint8Array }, meshIndex: number, kind: string): Piece {
  const prim = g.json.meshes[meshIndex].primitives[0];
  const pos = accessor(g, prim.attributes.POSITION);
  const n = pos.count;
  const w = new Float32Array(n * 20);
  const put = (name: string, col: number, width: number) => {
    const idx = prim.attributes[name];
    if (idx === undefined) return false;
    const a = accessor(g, idx).data;
    for (let i = 0; i < n; i++) for (let j = 0; j < width; j++) w[i * 20 + col + j] = a[i * width + j];
    return true;
  };
  put("POSITION", 0, 3);
  put("_TEMPERATURE", 3, 1);
  put("NORMAL", 4, 3);
  put("TEXCOORD_0", 8, 2);
  if (!put("COLOR_0", 12, 3)) {
    // colour factor: points' brightness on every channel, else 1 (renderer._wverts)
    const b = prim.attributes._BRIGHTNESS !== undefined ? accessor(g, prim.attributes._BRIGHTNESS).data : null;
    for (let i = 0; i < n; i++) { const f = b ? b[i] : 1; w[i * 20 + 12] = f; w[i * 20 + 13] = f; w[i * 20 + 14] = f; }
  }
  put("_VELOCITY", 16, 3);
  put("_WORLDLINE", 19, 1); // WVert.vel.w: 1-based world line of a moving object
  let prims: Uint32Array<ArrayBuffer> | null = null;
  let nPrims = 0;
  if (kind !== "point") {
    if (prim.indices === undefined) throw new Error("a line or triangle piece without indices");
    const idx = accessor(g, prim.indices).data;
    const per = kind === "tri" ? 3 : 2;
    nPrims = idx.length / per;
    prims = new Uint32Array(nPrims * 4);
    for (let t = 0; t < nPrims; t++) for (let j = 0; j < per; j++) prims[t * 4 + j] = idx[t * per + j];
  }
  return { wverts: w, nVerts: n, prims, nPrims };
}

/** The shaders' code of an object's radiance mode (scene.json radiance_codes; scenes without the field:
 * colour only, 1). An unknown mode is an error naming it. */
function radianceCode(doc: SceneDoc, desc: ObjectDesc): number {
  const mode = (desc.kind === "mesh" ? desc.material?.radiance : desc.radiance) ?? "color";
  const codes = doc.radiance_codes ?? { color: 1 };
  if (!(mode in codes)) throw new Error(`scene.json: unknown radiance mode ${JSON.stringify(mode)} of a ${desc.kind} object`);
  return codes[mode];
}

export async function loadScene(baseUrl: string, progress?: (m: string) => void): Promise<LoadedScene> {
  const base = baseUrl.endsWith("/") ? baseUrl : baseUrl + "/";
  const res = await fetch(base + "scene.json");
  if (!res.ok) throw new Error(`no scene at ${base}scene.json (HTTP ${res.status}); write it with \`bhraster export-scene NAME -o DIR\``);
  const doc = (await res.json()) as SceneDoc;
  if (doc.format !== "bhraster-web-scene" || doc.version !== 1) throw new Error(`${base}scene.json: not a bhraster web scene (v1)`);
  progress?.(`loading scene ${doc.name}…`);
  const sha = (f: string) => doc.files?.[f]?.sha256;
  const [glbBuf, lutBuf] = await Promise.all([fetchChecked(base + doc.glb, sha(doc.glb)),
                                              fetchChecked(base + doc.blackbody.file, sha(doc.blackbody.file))]);
  const g = parseGlb(glbBuf);
  const textures = new Map<string, ImageBitmap>();
  const objects: SceneObject[] = [];
  for (const desc of doc.objects) {
    const kind = desc.kind === "mesh" ? "tri" : desc.kind === "lines" ? "line" : "point";
    let texture: ImageBitmap | null = null;
    const uri = desc.material?.texture;
    if (uri) {
      if (!textures.has(uri)) {
        const blob = new Blob([await fetchChecked(base + uri, sha(uri))], { type: "image/png" });
        textures.set(uri, await createImageBitmap(blob, { colorSpaceConversion: "none", premultiplyAlpha: "none" }));
      }
      texture = textures.get(uri)!;
    }
    objects.push({ desc, kind, pieces: desc.pieces.map((m) => piece(g, m, kind)), texture, radiance: radianceCode(doc, desc) });
  }
  return { doc, objects, lut: new Float32Array(lutBuf) };
}
