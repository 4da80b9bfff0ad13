// The per-frame uniform `struct Frame` of render/shaders/project.wgsl, packed as
// bhraster.render.projection.frame_uniform() packs it: field by name, at the offsets the WGSL declares
// (wgsl_layout.ts, uniform address-space rules), each in its declared scalar type (u32 fields through a
// Uint32Array view), so fields appended to Frame need no change here: unknown ones stay zero. The
// moving-viewer fields (boost: β, γ; t_obs, n_world_lines; lines: world lines; keys: keyframes) are
// filled as frame_uniform() fills them; β = 0, γ = 1 is the static viewer (all-zero would not be: γ = 0).
import { PROJECT_WGSL, SHADERS } from "./shaders";
import { type Layout, type Rules, scalarOf, structLayout as wgslStructLayout, wgslConst } from "./wgsl_layout";

export type Vec3 = [number, number, number];

export interface CameraDesc {
  position: Vec3;
  look_at: Vec3;
  up: Vec3;
  fov_deg: number;
  width: number;
  height: number;
  velocity?: Vec3; // moving viewer: 3-velocity β in the static frame at V (units of c); absent: static
  time?: number;   // coordinate time t of the frame at the viewer (moving objects)
}

export const R_MIN = 1.01; // bhraster.R_MIN / R_MAX: valid radii of viewer and vertices
export const R_MAX = 500.0;

/** Layout of `struct name` in src (default: project.wgsl) under the uniform (default) or storage rules. */
export function structLayout(name: string, src: string = PROJECT_WGSL, rules: Rules = "uniform"): Layout {
  return wgslStructLayout(name, src, rules);
}

export function frameBytes(src: string = PROJECT_WGSL): number { return structLayout("Frame", src).size; }

export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const scale = (a: Vec3, s: number): Vec3 => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: Vec3, b: Vec3): Vec3 =>
  [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const norm = (a: Vec3): number => Math.sqrt(dot(a, a));
export const normalize = (a: Vec3): Vec3 => scale(a, 1 / norm(a));

/** (right, up, forward) world unit vectors of the camera of docs/conventions.md (scene/camera.py _make_basis). */
export function cameraBasis(c: CameraDesc): [Vec3, Vec3, Vec3] {
  const fwd = normalize(sub(c.look_at, c.position));
  const right = normalize(cross(fwd, c.up));
  return [right, cross(right, fwd), fwd];
}

/** cos of the shadow's angular radius for a static viewer at radius v (projection.py shadow_cos). */
export function shadowCos(v: number): number {
  const s = Math.min(1, 1.5 * Math.sqrt(3) * Math.sqrt(1 - 1 / v) / v);
  const c = Math.sqrt(1 - s * s);
  return v >= 1.5 ? c : -c;
}

/** A constant of shadow.wgsl (read when a frame is packed, so that modules bundled without the
 * shaders, as the loaders' fuzz harness bundles them, still load). */
const shadowConst = (name: string) => wgslConst(name, SHADERS["shadow.wgsl"]) as number;

/** Frame.shadow_rect: pixels (x0, y0, x1, y1) holding the shadow's image, [0, 0, 0, 0] for the whole
 * picture (projection.py shadow_rect: the shadow's edge, aberrated, sampled and projected). */
export function shadowRect(cam: CameraDesc, flat: boolean): number[] {
  const whole = [0, 0, 0, 0];
  const V = cam.position;
  const v = norm(V);
  const c = shadowCos(v);
  if (flat) return [0, 0, 0.25, 0.25]; // no shadow: a rectangle of no pixel
  if (c <= 0) return whole;
  const axis = scale(V, -1 / v);
  const e1 = normalize(cross(axis, Math.abs(axis[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0]));
  const e2 = cross(axis, e1);
  const s = Math.sqrt(1 - c * c);
  const [right, up, fwd] = cameraBasis(cam);
  const beta = cam.velocity ?? [0, 0, 0];
  const moving = beta.some((x) => x !== 0);
  const g = 1 / Math.sqrt(1 - dot(beta, beta));
  const boost = (d: Vec3, sign: number): Vec3 => { // static -> viewer (sign 1) or viewer -> static (−1)
    const bd = sign * dot(d, beta);
    const k = sign * (g * g / (g + 1) * bd + g);
    return [0, 1, 2].map((i) => (d[i] + k * beta[i]) / (g * (1 + bd))) as Vec3;
  };
  let back = scale(fwd, -1);
  if (moving) back = boost(back, -1);
  if (dot(normalize(back), axis) >= c) return whole;
  const t = Math.tan((cam.fov_deg * (Math.PI / 180)) / 2);
  const SHADOW_EDGE_SAMPLES = shadowConst("SHADOW_EDGE_SAMPLES"), SHADOW_RECT_MARGIN_PX = shadowConst("SHADOW_RECT_MARGIN_PX");
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i < SHADOW_EDGE_SAMPLES; i++) {
    const a = (2 * Math.PI * i) / SHADOW_EDGE_SAMPLES;
    let d: Vec3 = [0, 1, 2].map((k) => c * axis[k] + s * (Math.cos(a) * e1[k] + Math.sin(a) * e2[k])) as Vec3;
    if (moving) d = boost(d, 1);
    const z = dot(d, fwd);
    if (z < 0.1 * norm(d)) return whole;
    const px = (1 + dot(d, right) / (z * t)) * cam.width / 2;
    const py = (1 - (dot(d, up) / (z * t)) * cam.width / cam.height) * cam.height / 2;
    x0 = Math.min(x0, px); x1 = Math.max(x1, px); y0 = Math.min(y0, py); y1 = Math.max(y1, py);
  }
  x0 = Math.max(x0 - SHADOW_RECT_MARGIN_PX, 0); y0 = Math.max(y0 - SHADOW_RECT_MARGIN_PX, 0);
  x1 = Math.min(x1 + SHADOW_RECT_MARGIN_PX, cam.width); y1 = Math.min(y1 + SHADOW_RECT_MARGIN_PX, cam.height);
  if (x1 <= x0 || y1 <= y0) return [0, 0, 0.25, 0.25]; // outside the picture: a rectangle of no pixel
  return [x0, y0, x1, y1];
}

/** The image orders drawn in a frame as Frame.orders_drawn holds them: bit k for order k. */
export function orderBits(orders: number[]): number {
  return [...new Set(orders)].reduce((bits, k) => bits + 2 ** k, 0);
}

/** struct Frame for a camera and the subdivision / cull thresholds (pixels), as frame_uniform(). */
export function packFrame(cam: CameraDesc, subdivisionPx: number, cullPx: number, flat: boolean,
                          worldlines: number[][] = [], keyframes: number[][] = [], orders: number[] = [],
                          src: string = PROJECT_WGSL): Float32Array<ArrayBuffer> {
  const layout = structLayout("Frame", src);
  const [right, up, fwd] = cameraBasis(cam);
  const V = cam.position;
  const v = norm(V);
  const vhat = scale(V, 1 / v);
  let perp = cross(vhat, cam.up);
  if (norm(perp) < 1e-6) perp = cross(vhat, Math.abs(vhat[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
  perp = normalize(cross(perp, vhat));
  const tanHalf = Math.tan((cam.fov_deg * (Math.PI / 180)) / 2); // as math.radians(fov) / 2
  const a = new Float32Array(layout.size / 4);
  const views = { f32: a, u32: new Uint32Array(a.buffer), i32: new Int32Array(a.buffer) };
  const put = (field: string, values: number[]) => {
    const off = layout.fields!.get(field);
    if (off === undefined) throw new Error(`project.wgsl: struct Frame has no field ${field}`);
    views[scalarOf(layout.types!.get(field)!)].set(values, off / 4);
  };
  put("eye", [...V, v]);
  put("right", [...right, 0]);
  put("up", [...up, 0]);
  put("fwd", [...fwd, 0]);
  put("screen", [cam.width, cam.height, 1 / tanHalf]);
  put("subdivision_px", [subdivisionPx]);
  put("params", [Math.max(v, 1), R_MIN, R_MAX, cullPx]);
  put("axis_perp", [...perp, flat ? 2 : shadowCos(v)]);
  const beta = cam.velocity ?? [0, 0, 0];
  const moving = beta.some((x) => x !== 0) || (cam.time ?? 0) !== 0 || worldlines.length > 0;
  const has = (f: string) => layout.fields!.has(f);
  if (has("boost")) put("boost", [...beta, 1 / Math.sqrt(1 - dot(beta, beta))]);
  put("t_obs", [cam.time ?? 0]);
  put("curved", [flat ? 0 : 1]);
  put("n_world_lines", [worldlines.length]);
  put("orders_drawn", [orderBits(orders)]);
  if (worldlines.length) put("lines", worldlines.flat());
  if (keyframes.length) put("keys", keyframes.flat()); // (t, X) rows of the keyframed world lines
  if (has("shadow_rect")) put("shadow_rect", shadowRect(cam, flat));
  if (moving && !has("boost")) throw new Error("this page's project.wgsl has no moving viewer (struct Frame lacks boost)");
  return a; // every other field (world lines, …) stays 0
}
