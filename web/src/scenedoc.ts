// scene.json checked field by field before the page uses it (the layout `bhraster export-scene` writes,
// bhraster/web/export.py scene_document): types, ranges, lengths and cross references; the first problem
// is a LoadError naming the file and the field. Unknown extra fields are accepted and kept.
import { R_MAX, R_MIN } from "./frame";
import type { SceneDoc } from "./scene";
import { PROJECT_WGSL } from "./shaders";
import { Fields, LoadError, show } from "./validate";

/** Entries of `field: array<T, N>` in struct Frame of project.wgsl (its world lines `lines` and
 * keyframes `keys`): N, or Infinity where the source does not declare the field. */
function frameCapacity(field: string, src: string = PROJECT_WGSL ?? ""): number {
  const m = new RegExp(`struct\\s+Frame\\s*\\{[\\s\\S]*?\\b${field}\\s*:\\s*array<[^,]+,\\s*(\\d+)u?\\s*>`).exec(src);
  return m ? Number(m[1]) : Infinity;
}

const cross = (a: number[], b: number[]) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a: number[]) => Math.hypot(a[0], a[1], a[2]);

/** The checked scene document of `file` (its url, for messages), or a LoadError. Positions are in
 * units of the Schwarzschild radius a (r = |position|), velocities in units of c, times in a/c. The
 * glb mesh indices of objects[i].pieces are checked against the glb by the loader (scene.ts). */
export function checkSceneDoc(raw: unknown, file: string): SceneDoc {
  const f = new Fields(file);
  const d = f.object(raw, "the scene");
  if (d.format !== "bhraster-web-scene" || d.version !== 1) throw new LoadError(file, "not a bhraster web scene (v1)");
  if (d.name !== undefined) f.string(d.name, "name");

  // camera: a static or moving viewer at R_MIN ≤ r ≤ R_MAX with a proper view direction
  const c = f.object(d.camera, "camera");
  const pos = f.vec3(c.position, "camera.position"), at = f.vec3(c.look_at, "camera.look_at"), up = f.vec3(c.up, "camera.up");
  const r = norm(pos);
  if (!(r >= R_MIN && r <= R_MAX)) f.fail("camera.position", `has r = ${show(r)}, outside ${R_MIN} ≤ r ≤ ${R_MAX}`);
  const fwd = [at[0] - pos[0], at[1] - pos[1], at[2] - pos[2]];
  if (!(norm(fwd) > 0) || !Number.isFinite(norm(fwd))) f.fail("camera.look_at", "must differ from camera.position");
  const side = cross(fwd, up);
  if (!(norm(side) > 1e-9 * norm(fwd) * norm(up))) f.fail("camera.up", "must not be zero or along the view direction");
  f.number(c.fov_deg, "camera.fov_deg", { above: 0 });
  if (!((c.fov_deg as number) < 180)) f.fail("camera.fov_deg", `must be < 180, not ${show(c.fov_deg)}`);
  f.integer(c.width, "camera.width", 1, 16384);
  f.integer(c.height, "camera.height", 1, 16384);
  if (c.velocity !== undefined) {
    const beta = norm(f.vec3(c.velocity, "camera.velocity"));
    if (!(beta < 1)) f.fail("camera.velocity", `has |β| = ${show(beta)}, must be < 1 (units of c)`);
  }
  if (c.time !== undefined) f.number(c.time, "camera.time");

  // world lines (8 float32 each) and keyframes ((t, X) rows), within struct Frame's arrays
  const nLines = d.worldlines === undefined ? 0 :
    f.array(d.worldlines, "worldlines", { max: frameCapacity("lines") }).map((w, i) => f.numbers(w, `worldlines[${i}]`, 8)).length;
  if (d.worldline_stationary !== undefined) {
    f.array(d.worldline_stationary, "worldline_stationary").forEach((x, i) => f.boolean(x, `worldline_stationary[${i}]`));
  }
  if (d.keyframes !== undefined) {
    f.array(d.keyframes, "keyframes", { max: frameCapacity("keys") }).forEach((k, i) => f.numbers(k, `keyframes[${i}]`, 4));
  }

  const rd = f.object(d.render, "render");
  f.array(rd.orders, "render.orders").forEach((k, i) => f.integer(k, `render.orders[${i}]`));
  f.number(rd.subdivision_px, "render.subdivision_px", { above: 0 });
  f.vec3(rd.background, "render.background");
  f.boolean(rd.magnification, "render.magnification");
  f.number(rd.exposure, "render.exposure", { above: 0 });

  f.array(d.lights, "lights").forEach((x, i) => {
    const l = f.object(x, `lights[${i}]`);
    if (!(norm(f.vec3(l.direction, `lights[${i}].direction`)) > 0)) f.fail(`lights[${i}].direction`, "must not be zero");
    f.vec3(l.color, `lights[${i}].color`);
    f.number(l.intensity, `lights[${i}].intensity`, { min: 0 });
  });

  f.fileName(d.glb, "glb");
  const bb = f.object(d.blackbody, "blackbody");
  f.fileName(bb.file, "blackbody.file");
  const tMin = f.number(bb.t_min, "blackbody.t_min", { above: 0 });
  f.number(bb.t_max, "blackbody.t_max", { above: tMin });
  f.integer(bb.size, "blackbody.size", 2);
  const files = d.files === undefined ? {} : f.object(d.files, "files");
  for (const [name, e] of Object.entries(files)) {
    const entry = f.object(e, `files[${show(name)}]`);
    if (entry.sha256 !== undefined) f.sha256(entry.sha256, `files[${show(name)}].sha256`);
  }

  f.array(d.objects, "objects").forEach((x, i) => {
    const at = `objects[${i}]`;
    const o = f.object(x, at);
    const kind = f.oneOf(o.kind, `${at}.kind`, ["mesh", "lines", "points"] as const);
    f.array(o.pieces, `${at}.pieces`).forEach((m, j) => f.integer(m, `${at}.pieces[${j}]`));
    f.integer(o.vertices, `${at}.vertices`);
    f.integer(o.primitives, `${at}.primitives`);
    if (o.worldline !== undefined) f.integer(o.worldline, `${at}.worldline`, 0, nLines);
    if (kind === "mesh") {
      const m = f.object(o.material, `${at}.material`);
      f.vec3(m.color, `${at}.material.color`);
      if (m.texture !== null && m.texture !== undefined) f.fileName(m.texture, `${at}.material.texture`);
      for (const b of ["blackbody", "emissive", "double_sided"]) f.boolean(m[b], `${at}.material.${b}`);
      for (const n of ["ambient", "diffuse", "specular", "shininess"]) f.number(m[n], `${at}.material.${n}`, { min: 0 });
    } else {
      f.vec3(o.color, `${at}.color`);
      const size = kind === "points" ? "size_px" : "width_px";
      f.number(o[size], `${at}.${size}`, { above: 0 });
    }
  });
  return d as unknown as SceneDoc;
}
