// Adaptive subdivision, shared by subdivide_triangles.wgsl and subdivide_lines.wgsl (after project.wgsl).
//
// The paper's criterion (§4.2, Fig. 10): an edge P_a P_b is split when the projection S_m of its world
// midpoint lies Δ pixels or more from the midpoint of the projected end points (S_a + S_b)/2. It is
// decided from the edge's own end points only, with commutative arithmetic, so the two primitives that
// share an edge always agree (crack-free, notes pitfall 12).

struct Counters { verts: atomic<u32>, work: atomic<u32>, done: atomic<u32>, culled: atomic<u32> };

struct Caps { verts: u32, work: u32, done: u32, pad: u32 };

@group(2) @binding(0) var<storage, read> info: PassInfo;      // n = primitives in, order, final_level
@group(2) @binding(1) var<storage, read_write> wverts: array<WVert>;
@group(2) @binding(2) var<storage, read_write> pverts: array<PVert>;
@group(2) @binding(3) var<storage, read> work_in: array<vec4<u32>>;
@group(2) @binding(4) var<storage, read_write> work_out: array<vec4<u32>>;
@group(2) @binding(5) var<storage, read_write> done: array<vec4<u32>>;
@group(2) @binding(6) var<storage, read_write> counters: Counters;
@group(2) @binding(7) var<storage, read> caps: Caps;

// Distance in pixels between two sky directions (projected when both are well in front of the camera,
// else their angle times the pixels per radian at the image centre).
fn sky_distance(a: PVert, b: PVert) -> f32 {
  if (min(a.clip.w, b.clip.w) > 0.05) { return length(pixel_of(a) - pixel_of(b)); }
  return acos(clamp(dot(a.sky.xyz, b.sky.xyz), -1.0, 1.0)) * 0.5 * frame.screen.x * frame.screen.z;
}

// delta of Fig. 10 in pixels: |S_m − (S_a + S_b)/2| when a, b, m are well in front of the camera, unless
// all three lie beyond one side of the picture by more than that plus 2 Δ; else (and there) the angle
// between S_m and the chord's middle direction times the pixels per radian at the image centre.
// (Pixel coordinates blow up as 1/z near the camera plane: there a sky direction's rounding error,
// ~1e-4 rad on some GPUs, moves S by more than Δ, and an off-screen edge would split at every level.
// The angle is atan2(|m × c|, m · c): acos(m · c) resolves only ~3.5e-4 rad in f32.)
fn edge_delta(a: PVert, b: PVert, m: PVert) -> f32 {
  if (min(min(a.clip.w, b.clip.w), m.clip.w) > 0.05) {
    let pa = pixel_of(a);
    let pb = pixel_of(b);
    let pm = pixel_of(m);
    let d = length(pm - 0.5 * (pa + pb));
    let lo = min(pm, min(pa, pb)) - frame.screen.xy;
    let hi = max(pm, max(pa, pb));
    if (max(max(lo.x, lo.y), -min(hi.x, hi.y)) <= d + 2.0 * frame.screen.w) { return d; }
  }
  let c = normalize(a.sky.xyz + b.sky.xyz);
  return atan2(length(cross(m.sky.xyz, c)), dot(m.sky.xyz, c)) * 0.5 * frame.screen.x * frame.screen.z;
}

// Split decision for edge a–b with projected midpoint m. An edge with one drawable end point is split
// too, so that the drawable part approaches the boundary of the valid region; none: dropped.
fn edge_splits(a: PVert, b: PVert, m: PVert) -> bool {
  let oa = a.sky.w > 0.5;
  let ob = b.sky.w > 0.5;
  if (!oa && !ob) { return false; }
  if (oa != ob || m.sky.w < 0.5) { return true; }
  return edge_delta(a, b, m) >= frame.screen.w;
}

// Side of the plane O–V–P of the emission point P of projected vertex q: the part ⟂ V̂ of its image's
// static-frame sky direction (to_static(sky)), s·sin ψ·ŵ with s = ±1 for the order's parity (the same
// for both ends of an edge, so signs of dot products are those of the plane normals V×P); 0 on the axis
// O–V (sin φ <= 1e-6, as project_point's on_axis); NaN where P has no ray.
fn plane_side(q: PVert) -> vec3<f32> {
  if (abs(sin(q.extra.z)) <= 1e-6) { return vec3<f32>(0.0); }
  let vh = frame.eye.xyz / frame.eye.w;
  let d = to_static(q.sky.xyz);
  return d - dot(d, vh) * vh;
}

// True when edge Pa–Pb crosses a singular half-axis of order k, where the image has no continuous
// course (Einstein ring: the plane O–V–P flips): behind the hole (phi -> pi) for every order, in front
// (phi -> 0) for orders >= 1. Test: the plane normals V×Pa and V×Pb point to opposite sides.
// With moving objects the vertices are tested where they were at emission: their planes O–V–P(t_e) are
// read off their images (plane_side). (A vertex without an image falls back to its position at t = 0,
// turned by its orbit angle extra.w.)
fn straddles_axis(Pa: vec3<f32>, Pb: vec3<f32>, a: PVert, b: PVert, k: u32) -> bool {
  let V = frame.eye.xyz;
  if (WORLD_LINES && MOVING_WORLD_LINES) {
    let side = dot(plane_side(a), plane_side(b));
    if (side == side) {
      if (side >= 0.0) { return false; }
    } else if (dot(cross(V, rotz(Pa, a.extra.w)), cross(V, rotz(Pb, b.extra.w))) >= 0.0) { return false; }
  } else if (dot(cross(V, Pa), cross(V, Pb)) >= 0.0) { return false; }
  let behind = a.extra.z > 1.5707964 && b.extra.z > 1.5707964;
  let front = a.extra.z < 1.5707964 && b.extra.z < 1.5707964;
  return behind || (front && k >= 1u);
}

// At the last level an edge still asking to be split and longer than the cull length on the sky has no
// continuous image we can draw (or its primitive would smear across the image): the primitive is culled.
fn edge_culls(Pa: vec3<f32>, Pb: vec3<f32>, a: PVert, b: PVert, m: PVert, k: u32) -> bool {
  if (straddles_axis(Pa, Pb, a, b, k)) { return true; }
  return info.final_level == 2u && edge_splits(a, b, m) && sky_distance(a, b) > frame.params.w;
}

// World midpoint of two vertices: positions, temperatures, normals, UVs, colours and velocities
// interpolated linearly (normals renormalised).
fn mid_vertex(a: WVert, b: WVert) -> WVert {
  var m: WVert;
  m.pos = 0.5 * (a.pos + b.pos);
  let n = a.nrm.xyz + b.nrm.xyz;
  m.nrm = vec4<f32>(select(vec3<f32>(0.0), normalize(n), dot(n, n) > 0.0), 0.5 * (a.nrm.w + b.nrm.w));
  m.uv = 0.5 * (a.uv + b.uv);
  m.col = 0.5 * (a.col + b.col);
  m.vel = 0.5 * (a.vel + b.vel);
  return m;
}

// Output slots are reserved with one global atomicAdd per invocation and list. (Summing a workgroup's
// requests first needs workgroupBarrier(), which CPU Vulkan drivers run as coroutine switches: the
// two-step scheme made a level about 1.5× slower on lavapipe.)

// Writes vertex i (world + projected) if it fits (the host sizes the lists so that it always does).
fn put_vertex(i: u32, w: WVert, q: PVert) {
  if (i < caps.verts) { wverts[i] = w; pverts[i] = q; }
}

fn put_done(i: u32, t: vec4<u32>) {
  if (i < caps.done) { done[i] = t; }
}

fn put_work(i: u32, t: vec4<u32>) {
  if (i < caps.work) { work_out[i] = t; }
}

fn all_drawable3(a: PVert, b: PVert, c: PVert) -> bool {
  return a.sky.w > 0.5 && b.sky.w > 0.5 && c.sky.w > 0.5;
}

// True when the image of a triangle lies entirely outside the picture, so that neither it nor its
// subdivisions can cover a pixel: its three projected vertices (all well in front of the camera) are
// beyond one side of the image by more than `margin` pixels. The caller takes margin = the largest
// midpoint deviation delta of its edges (how far an edge's curved image strays from its chord) + 2 Δ.
fn off_screen3(a: PVert, b: PVert, c: PVert, margin: f32) -> bool {
  if (min(a.clip.w, min(b.clip.w, c.clip.w)) <= 0.05) { return false; }
  let pa = pixel_of(a);
  let pb = pixel_of(b);
  let pc = pixel_of(c);
  let lo = min(pa, min(pb, pc));
  let hi = max(pa, max(pb, pc));
  return hi.x < -margin || hi.y < -margin || lo.x > frame.screen.x + margin || lo.y > frame.screen.y + margin;
}

// (v_s, v_{s+1}, v_{s+2}) of a triangle's three values v = (v_0, v_1, v_2), s = 0, 1 or 2. (Vectors and
// swizzles, not arrays: lavapipe lowers dynamic indexing of a function's local arrays to per-lane
// memory traffic, which made a level of subdivide_triangles.wgsl about 1.5× slower.)
fn rotate3(v: vec3<u32>, s: u32) -> vec3<u32> {
  return select(select(v, v.yzx, s == 1u), v.zxy, s == 2u);
}

// Children of a triangle (vertex ids id.xyz) whose edges e_j = (v_j, v_{j+1}) are split where split[j]
// at the midpoint vertex m[j] (n_split of them, 1–3): 2, 3 or 4 triangles into work_out, decided per
// edge so that neighbours sharing an edge agree (no T-junctions).
fn put_children(id: vec3<u32>, m: vec3<u32>, split: vec3<bool>, n_split: u32) {
  let w0 = atomicAdd(&counters.work, n_split + 1u);  // 1, 2, 3 splits -> 2, 3, 4 children
  if (n_split == 3u) {
    put_work(w0, vec4<u32>(id.x, m.x, m.z, 0u));
    put_work(w0 + 1u, vec4<u32>(m.x, id.y, m.y, 0u));
    put_work(w0 + 2u, vec4<u32>(m.z, m.y, id.z, 0u));
    put_work(w0 + 3u, vec4<u32>(m.x, m.y, m.z, 0u));
  } else if (n_split == 1u) {
    // The split edge e_s = (v_s, v_{s+1}) at midpoint m_s: (a, m_s, c) and (m_s, b, c).
    let s = select(select(0u, 1u, split.y), 2u, split.z);
    let v = rotate3(id, s);
    let ms = rotate3(m, s).x;
    put_work(w0, vec4<u32>(v.x, ms, v.z, 0u));
    put_work(w0 + 1u, vec4<u32>(ms, v.y, v.z, 0u));
  } else {
    // Two split edges e_{u+1}, e_{u+2}; the unsplit one is e_u = (v_u, v_{u+1}) = (a, b).
    let u = select(select(0u, 1u, !split.y), 2u, !split.z);
    let v = rotate3(id, u);
    let mu = rotate3(m, u);  // mu.y on b–c, mu.z on c–a
    put_work(w0, vec4<u32>(mu.y, v.z, mu.z, 0u));
    put_work(w0 + 1u, vec4<u32>(v.x, v.y, mu.y, 0u));
    put_work(w0 + 2u, vec4<u32>(v.x, mu.y, mu.z, 0u));
  }
}
