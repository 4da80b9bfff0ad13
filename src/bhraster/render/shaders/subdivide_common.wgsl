// Adaptive subdivision, shared by subdivide_triangles.wgsl and subdivide_lines.wgsl (after project.wgsl).
//
// The paper's criterion (§4.2, Fig. 10): an edge P_a P_b is split when the projection S_m of its world
// midpoint lies Δ pixels or more from the midpoint of the projected end points (S_a + S_b)/2. It is
// decided from the edge's own end points only, with commutative arithmetic, so the two primitives that
// share an edge always agree (crack-free).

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
    if (max(max(lo.x, lo.y), -min(hi.x, hi.y)) <= d + 2.0 * frame.subdivision_px) { return d; }
  }
  let c = normalize(a.sky.xyz + b.sky.xyz);
  return atan2(length(cross(m.sky.xyz, c)), dot(m.sky.xyz, c)) * 0.5 * frame.screen.x * frame.screen.z;
}

// Two-chord edges. A finished edge is a chord of its curved image, within delta (< Δ) of it but always
// on the inner side of the bend. Wherever the edge's image is part of an outline (the mesh's boundary,
// a fold where the surface turns away from the ray, the ring-hugging edges next to an Einstein ring's
// fan) the picture would be biased by up to delta that way, one-sidedly. So every finished edge whose
// delta is between EDGE_BEND Δ and Δ is drawn as the two chords through its projected midpoint m, moved
// on by chord_middle (within about delta/3 of the curve, with no mean offset): its triangle is cut there
// when drawn (put_pieces). The decision and the moved midpoint depend on the edge alone (its end points'
// projections, in either order), so the two triangles sharing an interior edge cut it at the same
// vertex. (An edge left at Δ or more by the last level keeps its one chord.) Pipeline constant: false
// draws every finished edge as one chord.
override EDGE_CHORDS: bool = true;
const EDGE_BEND: f32 = 0.25;

// The middle vertex of a two-chord outline a–m–b, m on the curve (the projected midpoint of an edge, or
// the middle of a fan's ring arc), moved on from the chord a–b by CHORD_BULGE times its deviation
// d = m − (a + b)/2 (screen space). The two chords through m itself lie on the curve's concave side
// by up to |d|/4 (mean |d|/6: the edge one-sidedly inside a convex outline, outside a concave one);
// through the moved point they enclose the curve's own area (parabolic arc: (2/3)|d| per unit chord
// = ½ (1 + 1/3)|d|), so the outline deviates by −|d|/12 to +|d|/3 about it, with no mean offset.
const CHORD_BULGE: f32 = 1.0 / 3.0;
fn chord_middle(m: PVert, a: PVert, b: PVert) -> PVert {
  if (min(min(a.clip.w, b.clip.w), m.clip.w) <= 0.05) { return m; }  // (near the camera plane: m itself)
  let c = 0.5 * (a.clip.xy / a.clip.w + b.clip.xy / b.clip.w);
  let nm = m.clip.xy / m.clip.w;
  var out = m;
  out.clip = vec4<f32>((nm + CHORD_BULGE * (nm - c)) * m.clip.w, m.clip.zw);
  return out;
}

// Edge a–b (projected end points a, b; midpoint m, deviation delta) drawn as two chords.
fn edge_bends(a: PVert, b: PVert, m: PVert, delta: f32) -> bool {
  if (!EDGE_CHORDS || delta < EDGE_BEND * frame.subdivision_px || delta >= frame.subdivision_px) { return false; }
  return a.sky.w > 0.5 && b.sky.w > 0.5 && m.sky.w > 0.5;
}

// Split decision for edge a–b with projected midpoint m. An edge with one drawable end point is split
// too, so that the drawable part approaches the boundary of the valid region; none: dropped.
fn edge_splits(a: PVert, b: PVert, m: PVert) -> bool {
  let oa = a.sky.w > 0.5;
  let ob = b.sky.w > 0.5;
  if (!oa && !ob) { return false; }
  if (oa != ob || m.sky.w < 0.5) { return true; }
  return edge_delta(a, b, m) >= frame.subdivision_px;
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
  return info.final_level == LEVEL_FINAL_CAP && edge_splits(a, b, m) && sky_distance(a, b) > frame.params.w;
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

// Einstein-ring fans. A surface that crosses a singular half-axis of order k (behind the hole for every
// order, in front for orders >= 1) at X is seen as a whole ring: near X its image is X's surroundings in
// polar form (azimuth about X -> azimuth about the shadow's centre, distance from X -> radius). Halving
// triangles about X refines that ring isotropically: the triangles at distance d from X must be smaller
// than about d·sqrt(8Δ/R) for a ring of R pixels, a few hundred more per level and pierce point for a
// dozen levels, and the innermost part is never drawn. Instead the triangle containing X is cut into
// sectors (X, a, b), one per edge (two where the edge splits): a segment from X outwards lies in a plane
// through the axis, whose image is a straight line through the shadow's centre, so a sector's radial
// sides never need splitting. Its outer edge a–b is tested like any edge and split into sectors
// (X, a, m), (X, m, b). A finished sector is drawn as the quad (X_a, a, b, X_b), X_v = X + ε (v − X) on
// its radial sides next to X (X itself has no image point: it is the whole ring); its inner side
// X_a–X_b, an arc of the ring, as the two chords through the arc's middle (FAN_ARC below). Should that chord be far from the arc while
// a–b is not, the sector is cut radially instead (SECTOR_INWARD, next level): the sector (X, a', b') and
// the triangles (a', a, b), (a', b, b') with a', b' the midpoints of its radial sides. Work entries of
// sectors carry SECTOR or SECTOR_INWARD in their kind bits (entry_kind), the apex X first. Only in
// passes without world lines (WORLD_LINES false: wverts holds positions at t = 0 only; frames with
// moving objects or the disc's flow keep the isotropic refinement for every object).
// Pipeline constant: false turns the fans off (the paper's isotropic refinement about X).
override EINSTEIN_FANS: bool = true;
const SECTOR: u32 = 1u;
const SECTOR_INWARD: u32 = 2u;
// |X_v − X| / |X| (polar_radial keeps X_v's azimuth exact): the undrawn core of a fan is ~1e-6 |X| across
const FAN_OFFSET: f32 = 1e-6;
// A sector's inner side X_a–X_b is drawn as the two chords of the ring through the arc's middle M
// (ring_arc_middle; put_quad_done in subdivide_triangles.wgsl). The outer edge's test bounds the
// single chord's deviation: the outer edge spans the same azimuths about the shadow's centre, at a
// larger radius for the image order whose pictures lie outside the ring (more curved), at a slightly
// smaller one for the order inside it, where one chord would fall short of the ring by up to about that
// edge's deviation, the two chords by a quarter of it. The tables' ring radius also differs between
// image orders by up to their error (~0.01°). So the inner corners' images are moved across the ring by
// FAN_ARC Δ + FAN_MARGIN pixels (fan_overlap): the fans of the two orders about X overlap on the ring
// instead of leaving a hairline gap (each ring image reaches that far beyond its exact edge). A sector whose inner side is still more
// than FAN_ARC_MAX Δ from the ring (ring_arc_delta) although its outer edge does not split is cut
// inwards (SECTOR_INWARD); rare, as that needs an outer edge with a nearly straight image spanning a
// wide angle about the axis (its new vertices lie on radial sides that the neighbouring sector may keep
// whole: a T-junction, exact only up to rounding).
const FAN_ARC: f32 = 0.0625;
const FAN_ARC_MAX: f32 = 2.0;
const FAN_MARGIN: f32 = 0.15;

// fan_overlap in radians on the sky (pixels per radian at the image centre: W/2 · 1/tan(fov/2)).
fn fan_overlap() -> f32 {
  return (FAN_ARC * frame.subdivision_px + FAN_MARGIN) / (0.5 * frame.screen.x * frame.screen.z);
}

// The image order whose fan about apex x shares order k's ring (the ring's rays sweep the same angle
// n π about the hole; order k sweeps phi + k π for even k, (k + 1) π − phi for odd k): behind the hole
// (phi = π) k ^ 1, in front of it (phi = 0) ((k + 1) ^ 1) − 1. The fan's inner corners overlap the
// ring (fan_overlap) only when that order is drawn too; otherwise the ring is the image's edge, drawn
// unshifted (overlap would widen the image by fan_overlap: a one-sided offset of the edge).
fn ring_partner(x: WVert, k: u32) -> i32 {
  let behind = dot(x.pos.xyz, frame.eye.xyz) < 0.0;
  return select(i32((k + 1u) ^ 1u) - 1, i32(k ^ 1u), behind);
}
// A fan is made when X lies inside the triangle, or beyond one edge by at most FAN_INSIDE (barycentric)
// and FAN_EXTEND |X| (world): a pierce point next to an edge (a symmetry plane through the axis) then
// fans the triangles on both sides, instead of leaving one of them to the isotropic refinement down to
// the level cap. The sectors of the triangle that X lies beyond reach over that edge by the sliver
// between it and X (the same surface continued by at most FAN_EXTEND |X|); a sector whose edge X lies
// on or beyond (barycentric coordinate opposite it <= FAN_EDGE) is not made.
const FAN_INSIDE: f32 = 0.3;
const FAN_EXTEND: f32 = 1e-2;
const FAN_EDGE: f32 = 1e-6;

// Pierce point of the singular half-axis of order k through triangle (a, b, c) (world positions;
// boundary: which of its edges e_j lie on the mesh's boundary): its barycentric coordinates (w = 1),
// or w = 0 for none, within r_min of the hole, or X beyond the triangle otherwise than FAN_INSIDE says.
fn axis_pierce(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, k: u32, boundary: vec3<bool>) -> vec4<f32> {
  let none = vec4<f32>(0.0);
  if (!EINSTEIN_FANS || frame.curved == 0u) { return none; }  // (flat space: no rings)
  let n = cross(b - a, c - a);
  let vhat = frame.eye.xyz / frame.eye.w;
  let dn = dot(n, vhat);
  if (abs(dn) <= 1e-6 * length(n)) { return none; }  // plane (nearly) containing the axis
  let s = dot(n, a) / dn;  // X = s V̂: s < 0 behind the hole (φ = π), s > 0 in front (φ = 0)
  if (!(s < 0.0 || k >= 1u) || abs(s) < frame.params.y) { return none; }
  let X = s * vhat;
  let l = vec3<f32>(dot(n, cross(c - b, X - b)), dot(n, cross(a - c, X - c)), dot(n, cross(b - a, X - a))) / dot(n, n);
  // inside, or beyond one edge only, by little: (l_j < 0 for at most one j; |l_j| <= FAN_EDGE counts as on
  // edge e_{j+1}, so that X at a vertex or on an edge, the mesh's boundary included, fans every triangle
  // about it whatever the rounding: a vertex on the axis, the seam of a UV sphere through it)
  let beyond = l < vec3<f32>(-FAN_EDGE);
  let n_beyond = dot(select(vec3<u32>(0u), vec3<u32>(1u), beyond), vec3<u32>(1u));
  let lo = min(l.x, min(l.y, l.z));
  if (n_beyond > 1u || lo < -FAN_INSIDE) { return none; }
  if (n_beyond == 1u) {
    // not over the mesh's boundary (l_j < 0: X beyond the edge opposite v_j, e_{j+1})
    if (any(beyond & boundary.yzx)) { return none; }
    // distance from X to that edge's line: -l_j times the triangle's height over it
    let e = select(select(b - a, a - c, beyond.y), c - b, beyond.x);
    if (-lo * length(n) / length(e) > FAN_EXTEND * abs(s)) { return none; }
  }
  return vec4<f32>(l, 1.0);
}

// Apex X of a fan: the vertex at barycentric coordinates l of triangle (a, b, c) (attributes linear,
// normals renormalised, as mid_vertex).
fn bary_vertex(a: WVert, b: WVert, c: WVert, l: vec3<f32>) -> WVert {
  var m: WVert;
  m.pos = l.x * a.pos + l.y * b.pos + l.z * c.pos;
  let n = l.x * a.nrm.xyz + l.y * b.nrm.xyz + l.z * c.nrm.xyz;
  m.nrm = vec4<f32>(select(vec3<f32>(0.0), normalize(n), dot(n, n) > 0.0), l.x * a.nrm.w + l.y * b.nrm.w + l.z * c.nrm.w);
  m.uv = l.x * a.uv + l.y * b.uv + l.z * c.uv;
  m.col = l.x * a.col + l.y * b.col + l.z * c.col;
  m.vel = l.x * a.vel + l.y * b.vel + l.z * c.vel;
  return m;
}

// Fraction ε of the way from the apex x to v of a sector's inner corner X_v = X + ε (v − X) on its
// radial side towards v: |X_v − X| = FAN_OFFSET |X| (ε at most ½); the same for both sectors sharing
// that side.
fn inner_t(x: WVert, v: WVert) -> f32 {
  return min(FAN_OFFSET * length(x.pos.xyz) / max(distance(v.pos.xyz, x.pos.xyz), 1e-30), 0.5);
}

// The inner corner X_v of a sector with apex x: its attributes at fraction inner_t from x to v.
fn inner_vertex(x: WVert, v: WVert) -> WVert {
  let t = inner_t(x, v);
  return bary_vertex(x, v, x, vec3<f32>(1.0 - t, t, 0.0));
}

// Polar description of the point X + t (v − X) on a sector's radial side (apex x, t: inner_t for its
// inner corner X_v, ½ for the midpoint a' of SECTOR_INWARD), computed from the apex's foot X = (x·V̂) V̂
// on the axis and the offset d = t (v − X) rather than from the point's rounded position: it then lies
// exactly in the plane O–V–v, on v's straight radial image (polar_of would put it ~1e-7 |X| / |d|
// radians off: cracks between sectors that split a shared radial side and those that do not).
fn polar_radial(x: WVert, v: WVert, t: f32) -> Polar {
  let vhat = frame.eye.xyz / frame.eye.w;
  let s = dot(x.pos.xyz, vhat);
  let d = t * (v.pos.xyz - s * vhat);
  let along = s + dot(d, vhat);
  let perp = d - dot(d, vhat) * vhat;
  let rho = length(perp);
  return Polar(perp / max(rho, 1e-30), sqrt(along * along + rho * rho), atan2(rho, along), false);
}

// Middle of the ring arc between the images qa, qb of a sector's inner corners: the direction at their
// mean angle psi from the hole's centre, on the bisector of their azimuths about it (static frame); its
// depth, view vector, redshift and magnification the mean of qa's and qb's. Not drawable (sky.w = 0)
// for a half turn or more (no bisector).
fn ring_arc_middle(qa: PVert, qb: PVert) -> PVert {
  let u = -frame.eye.xyz / frame.eye.w;
  let da = to_static(qa.sky.xyz);
  let db = to_static(qb.sky.xyz);
  let pa = da - dot(da, u) * u;
  let pb = db - dot(db, u) * u;
  let bis = pa / max(length(pa), 1e-30) + pb / max(length(pb), 1e-30);
  let psi = 0.5 * (acos(clamp(dot(da, u), -1.0, 1.0)) + acos(clamp(dot(db, u), -1.0, 1.0)));
  let sky = aberrate(cos(psi) * u + sin(psi) * bis / max(length(bis), 1e-30)).xyz;
  var m: PVert;
  m.clip = pinhole_clip(sky, 0.5 * (qa.clip.z / qa.clip.w + qb.clip.z / qb.clip.w));
  m.sky = vec4<f32>(sky, select(0.0, 1.0, length(bis) >= 1e-3));
  let n = qa.view.xyz + qb.view.xyz;
  m.view = vec4<f32>(select(qa.view.xyz, normalize(n), dot(n, n) > 0.0), 0.5 * (qa.view.w + qb.view.w));
  m.extra = 0.5 * (qa.extra + qb.extra);
  return m;
}

// Deviation (pixels, as edge_delta) of the ring arc between the images qa, qb of a sector's inner
// corners from its chord (ring_arc_middle). Huge for a half turn or more.
fn ring_arc_delta(qa: PVert, qb: PVert) -> f32 {
  let m = ring_arc_middle(qa, qb);
  if (m.sky.w < 0.5) { return 1e6; }
  return edge_delta(qa, qb, m);
}

// Sectors of a fan on an edge split or not, area: the barycentric coordinate of X opposite that edge:
// none where X lies on or beyond it (area within FAN_EDGE of 0 or below), else 1, or 2 if it splits.
fn sector_count(split: bool, area: f32) -> u32 {
  return select(0u, select(1u, 2u, split), area > FAN_EDGE);
}

// The sectors of a fan with apex x on edge e_j = (a, b) (on the mesh's boundary or not), split at m or
// not, from work slot w; returns how many (1 or 2).
fn put_sectors(w: u32, x: u32, a: u32, b: u32, m: u32, split: bool, area: f32, boundary: bool) -> u32 {
  if (sector_count(split, area) == 0u) { return 0u; }
  let kind = entry_w(SECTOR, vec3<bool>(false, boundary, false));  // (radial sides: inside the mesh)
  if (!split) {
    put_work(w, vec4<u32>(x, a, b, kind));
    return 1u;
  }
  put_work(w, vec4<u32>(x, a, m, kind));
  put_work(w + 1u, vec4<u32>(x, m, b, kind));
  return 2u;
}

// Output slots are reserved with one global atomicAdd per invocation and list. (Summing a workgroup's
// requests first needs workgroupBarrier(), which CPU Vulkan drivers run as coroutine switches: the
// two-step scheme made a level about 1.5× slower on lavapipe.)

// Writes vertex i (world + projected) if it fits; entries past a capacity are dropped, and the counts
// that ran past it are reported (subdivide_args.wgsl).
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

fn rotate3b(v: vec3<bool>, s: u32) -> vec3<bool> {
  return select(select(v, v.yzx, s == 1u), v.zxy, s == 2u);
}

// Work and base entries (vec4<u32>): vertex ids in xyz; in w, bits 0-1 the kind (0 triangle, SECTOR,
// SECTOR_INWARD) and bits 2-4 whether edge e_j = (v_j, v_{j+1}) lies on the mesh's boundary (an edge of
// one base triangle only; its halves inherit it): an Einstein-ring fan may reach over an edge only where
// a neighbour lies beyond it (axis_pierce).
fn entry_kind(w: u32) -> u32 { return w & 3u; }
fn entry_boundary(w: u32) -> vec3<bool> { return (vec3<u32>(w >> 2u, w >> 3u, w >> 4u) & vec3<u32>(1u)) != vec3<u32>(0u); }
fn entry_w(kind: u32, boundary: vec3<bool>) -> u32 {
  return kind | dot(select(vec3<u32>(0u), vec3<u32>(4u, 8u, 16u), boundary), vec3<u32>(1u));
}
fn tri_entry(a: u32, b: u32, c: u32, boundary: vec3<bool>) -> vec4<u32> {
  return vec4<u32>(a, b, c, entry_w(0u, boundary));
}

// Children of a triangle (vertex ids id.xyz, boundary flags bnd of its edges) whose edges e_j =
// (v_j, v_{j+1}) are split where split[j] at the midpoint vertex m[j] (n_split of them, 1–3): 2, 3 or 4
// triangles into work_out, decided per edge so that neighbours sharing an edge agree (no T-junctions).
fn put_children(id: vec3<u32>, m: vec3<u32>, split: vec3<bool>, n_split: u32, bnd: vec3<bool>) {
  put_pieces(id, m, split, n_split, bnd, false);
}

// Entry i of work_out, or of `done` when finished.
fn put_piece(finished: bool, i: u32, t: vec4<u32>) {
  if (finished) { put_done(i, t); } else { put_work(i, t); }
}

// The 2, 3 or 4 triangles of triangle id cut at the midpoints m[j] of its edges where split[j]
// (n_split of them, 1–3): into work_out (children, put_children) or, finished, into `done` (a triangle
// with two-chord edges, edge_bends).
fn put_pieces(id: vec3<u32>, m: vec3<u32>, split: vec3<bool>, n_split: u32, bnd: vec3<bool>, finished: bool) {
  var w0 = 0u;  // 1, 2, 3 cuts -> 2, 3, 4 triangles
  if (finished) { w0 = atomicAdd(&counters.done, n_split + 1u); } else { w0 = atomicAdd(&counters.work, n_split + 1u); }
  let f = finished;
  let no = false;
  if (n_split == 3u) {
    put_piece(f, w0, tri_entry(id.x, m.x, m.z, vec3<bool>(bnd.x, no, bnd.z)));
    put_piece(f, w0 + 1u, tri_entry(m.x, id.y, m.y, vec3<bool>(bnd.x, bnd.y, no)));
    put_piece(f, w0 + 2u, tri_entry(m.z, m.y, id.z, vec3<bool>(no, bnd.y, bnd.z)));
    put_piece(f, w0 + 3u, tri_entry(m.x, m.y, m.z, vec3<bool>(no)));
  } else if (n_split == 1u) {
    // The split edge e_s = (v_s, v_{s+1}) = (a, b) at midpoint m_s: (a, m_s, c) and (m_s, b, c).
    let s = select(select(0u, 1u, split.y), 2u, split.z);
    let v = rotate3(id, s);
    let b = rotate3b(bnd, s);  // a–b, b–c, c–a
    let ms = rotate3(m, s).x;
    put_piece(f, w0, tri_entry(v.x, ms, v.z, vec3<bool>(b.x, no, b.z)));
    put_piece(f, w0 + 1u, tri_entry(ms, v.y, v.z, vec3<bool>(b.x, b.y, no)));
  } else {
    // Two split edges e_{u+1}, e_{u+2}; the unsplit one is e_u = (v_u, v_{u+1}) = (a, b).
    let u = select(select(0u, 1u, !split.y), 2u, !split.z);
    let v = rotate3(id, u);
    let b = rotate3b(bnd, u);  // a–b, b–c, c–a
    let mu = rotate3(m, u);  // mu.y on b–c, mu.z on c–a
    put_piece(f, w0, tri_entry(mu.y, v.z, mu.z, vec3<bool>(b.y, b.z, no)));
    put_piece(f, w0 + 1u, tri_entry(v.x, v.y, mu.y, vec3<bool>(b.x, b.y, no)));
    put_piece(f, w0 + 2u, tri_entry(v.x, mu.y, mu.z, vec3<bool>(no, no, b.z)));
  }
}
