// Projection of one world point P by one image order k (library, concatenated after rays_*.wgsl).
//
// Frames: world = Cartesian, hole at the origin, lengths in units of a = 2GM/c². The viewer's static
// local frame is identified with world directions at V. The light ray from P to V lies in the
// plane O–V–P; in that plane (basis  -V̂  and  ŵ = unit ⟂ V̂ towards P) the image is seen at angle psi
// from the hole's centre, on P's side (ŵ) for even k and on the opposite side for odd k.
//
// Moving viewer: the viewer moves at β (frame.boost) relative to the static observer at V.
// The static-frame sky direction d is aberrated to the viewer's rest frame, d' = (d + (γ²/(γ+1)(β·d)
// + γ) β) / D with the Doppler factor D = ν_viewer/ν_static = γ (1 + β·d); the camera basis (right, up,
// fwd) is then applied to d'. The frequency ratio f is multiplied by D, and the magnification by the
// aberration's solid-angle factor dΩ'/dΩ = 1/D² (a solid angle ahead, D > 1, shrinks: images ahead
// get smaller and, with T' = f·D·T, brighter). β = 0 reproduces the static viewer bit for bit.
//
// Moving objects: a vertex whose vel.w = i > 0 follows world line frame.lines[i − 1] (a rigid
// motion of its position at t = 0, scene/motion.py). project_vertex finds its emission time t_e with
// t_e + T(P(t_e)) = t_obs (T = length + delay of this order's ray, t_obs = frame.t_obs) by a few
// secant steps (bracketed regula falsi for a fall), projects P(t_e) and multiplies f by the emitter's
// Doppler factor sqrt(1 − β_e²)/(1 − β_e·n), β_e its velocity in the static frame at P(t_e).

struct Frame {
  eye: vec4<f32>,        // xyz: V (world), w: v = |V|
  right: vec4<f32>,      // camera right (world unit vector; axes of the viewer's rest frame, which for a
                         // moving viewer are the static axes boosted by β)
  up: vec4<f32>,         // camera up
  fwd: vec4<f32>,        // camera forward
  screen: vec3<f32>,     // width, height (pixels), 1/tan(fov/2)
  subdivision_px: f32,   // subdivision threshold Δ (pixels): an edge whose midpoint deviates more splits
  params: vec4<f32>,     // depth scale L0, r_min, r_max, cull length (pixels)
  axis_perp: vec4<f32>,  // xyz: a fixed unit vector ⟂ V̂, used for P on the axis O–V (plane undefined);
                         // w: cos of the shadow's angular radius in the static frame (> 1: no shadow)
  boost: vec4<f32>,      // xyz: viewer's 3-velocity β in the static frame at V (world axes, units of c,
                         //      |β| < 1; 0 = static viewer); w: γ = 1/sqrt(1 − β²)
  t_obs: f32,            // Schwarzschild coordinate time of the frame at the viewer
  curved: u32,           // 1: curved space (rays from the tables), 0: flat space (straight rays)
  n_world_lines: u32,    // number of world lines used in `lines`
  orders_drawn: u32,     // the image orders drawn in this frame, bit k for order k (order_drawn)
  lines: array<WorldLine, 8>,  // world lines of moving objects (WVert.vel.w = index + 1)
  keys: array<vec4<f32>, 64>,  // keyframes (t, translation X) of the WORLD_LINE_KEYFRAMES world lines
  shadow_rect: vec4<f32>,      // pixels (x0, y0, x1, y1) of a rectangle holding the shadow's image
                               // (shadow.wgsl draws only there); empty (x1 <= x0): the whole picture
};

// A world line of a rigid moving object (scene/motion.py pack()), positions at t = 0 moved to P(t);
// kind.x holds the kind's code (world_line_kind, the WORLD_LINE_* constants below) as a float:
//   kind.x = 1 orbit:  rotation about +z, kind.y = Ω (rad per unit t): P = Rz(Ω t) P0
//   kind.x = 2 fall:   centroid radius r_c falls along a radial geodesic; kind.y = R (at rest there
//                      before its release; 0: from rest at infinity), kind.z = end radius (gone after),
//                      kind.w = r_c at t = 0; dir.xyz = radial unit vector n̂, dir.w = F(r0) (from
//                      infinity) or G(r0) (from R), see fall_time(); P = P0 + (r_c − r0) n̂
//   kind.x = 3 linear: kind.y, kind.z = t_start, t_end; dir.xyz = U = dP/dt: P = P0 + U clamp(t)
//   kind.x = 4 keyframes: frame.keys[kind.y + i] = (t_i, X_i), i < kind.z: P = P0 + X(t), X linear in t
//                      between keyframes, constant before the first and after the last
//   kind.x = 5 rotation: stationary differentially rotating matter (the accretion disc), Ω(ρ) = kind.y ·
//                      ρ^(−kind.z) about +z at cylindrical radius ρ, or kind.y / (ρ^kind.z + kind.w) when
//                      kind.w ≠ 0 (Kerr's Keplerian law); the vertex is a fixed point of the
//                      pattern the matter streams through: P = P0 at every t, u = Ω(ρ) ẑ × P0
struct WorldLine {
  kind: vec4<f32>,
  dir: vec4<f32>,
};

const WORLD_LINE_ORBIT: u32 = 1u;
const WORLD_LINE_FALL: u32 = 2u;
const WORLD_LINE_LINEAR: u32 = 3u;
const WORLD_LINE_KEYFRAMES: u32 = 4u;
const WORLD_LINE_ROTATION: u32 = 5u;

// The kind of world line m (a WORLD_LINE_* code).
fn world_line_kind(m: WorldLine) -> u32 { return u32(max(m.kind.x, 0.0) + 0.5); }

// Bound as read-only storage, not as a uniform: lavapipe (CPU Vulkan) inlines uniform values that steer
// branches and recompiles the shader whenever they change (here: every frame, every pass).
@group(0) @binding(0) var<storage, read> frame: Frame;

// A world vertex, as uploaded (80 bytes).
struct WVert {
  pos: vec4<f32>,  // xyz: world position (units of a); w: temperature (kelvin, emitter's rest frame)
  nrm: vec4<f32>,  // xyz: world normal (unit or zero); w: unused
  uv: vec4<f32>,   // xy: texture coordinates (v = 0 at the top row of the image)
  col: vec4<f32>,  // rgb: linear colour factor (points: colour × brightness)
  vel: vec4<f32>,  // xyz: 3-velocity of the emitter in the static frame at P, units of c (|β| < 1);
                   // w: 0 = no world line, i = follows frame.lines[i − 1] (then xyz = 0)
};

// Parameters of one compute pass over a job: n primitives (or vertices) in, image order, whether this
// level is the last one (LEVEL_*), and the number of unique edges of a mesh (subdivide_edges.wgsl).
struct PassInfo { n: u32, order: u32, final_level: u32, n_edges: u32 };

// Per-level counters of one subdivision job: pool vertices, work_out and done entries, primitives culled,
// and Einstein-ring fans made (triangles cut into sectors about a pierce point; a statistic only).
struct Counters { verts: atomic<u32>, work: atomic<u32>, done: atomic<u32>, culled: atomic<u32>,
                  fans: atomic<u32> };

// Capacities (entries) of a subdivision job's vertex pool, work lists and final list.
struct Caps { verts: u32, work: u32, done: u32, pad: u32 };

const LEVEL_CONTINUE: u32 = 0u;      // refine further
const LEVEL_FINAL_BUDGET: u32 = 1u;  // last level: the memory budget allows no more
const LEVEL_FINAL_CAP: u32 = 2u;     // last level: the level cap


// A projected vertex, as stored by the compute passes (64 bytes).
struct PVert {
  clip: vec4<f32>,  // clip position (x·c, y·c·W/H, depth·z, z) of the sky direction (x, y, z) in camera
                    // components, c = 1/tan(fov/2), depth = L/(L + L0) in [0, 1) from the ray length L
  sky: vec4<f32>,   // xyz: unit direction of the image on the viewer's sky (world); w: 1 = drawable
  view: vec4<f32>,  // xyz: unit direction in which the light leaves P towards V (world; Phong's view
                    //      vector, static frame at P); w: redshift f = nu_V/nu_P
  extra: vec4<f32>, // x: magnification |dΩ'/dΩ| (viewer's frame), y: ray length L, z: phi (radians),
                    // w: rotation angle about +z of the emitter at emission (orbit world line; else 0)
};

// Static frame at V -> moving viewer's frame: unit sky direction d (towards the source) -> (d', D),
// D = ν_viewer/ν_static = γ (1 + β·d) (relativistic aberration, β = frame.boost.xyz).
fn aberrate(d: vec3<f32>) -> vec4<f32> {
  let b = frame.boost.xyz;
  let g = frame.boost.w;
  let bd = dot(b, d);
  let D = g * (1.0 + bd);
  return vec4<f32>((d + (g * g / (g + 1.0) * bd + g) * b) / D, D);
}

// Moving viewer's frame -> static frame at V (the inverse boost, β -> −β): unit direction d' -> d.
fn to_static(d: vec3<f32>) -> vec3<f32> {
  let b = -frame.boost.xyz;
  let g = frame.boost.w;
  let bd = dot(b, d);
  return (d + (g * g / (g + 1.0) * bd + g) * b) / (g * (1.0 + bd));
}

// v rotated by angle a (radians) about +z.
fn rotz(v: vec3<f32>, a: f32) -> vec3<f32> {
  let c = cos(a);
  let s = sin(a);
  return vec3<f32>(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
}

// Clip position of the viewer's sky direction `sky` (unit, world axes) at normalised depth `depth`: the
// Pinhole camera, px = (1 + x·c/z)·W/2, py = (1 − y·c·W/(z·H))·H/2 with (x, y, z) its camera
// components and c = 1/tan(fov/2); clip.z = depth·z so that the depth test sees `depth`.
fn pinhole_clip(sky: vec3<f32>, depth: f32) -> vec4<f32> {
  let x = dot(sky, frame.right.xyz);
  let y = dot(sky, frame.up.xyz);
  let z = dot(sky, frame.fwd.xyz);
  let c = frame.screen.z;
  return vec4<f32>(x * c, y * c * frame.screen.x / frame.screen.y, depth * z, z);
}

// A world point in the plane O–V–P: radius p = |P|, angle phi = ∠P–O–V (radians), w = unit vector ⟂ V̂
// towards P; singular: P lies on a singular half-axis of the image order (its image is a whole ring).
struct Polar { w: vec3<f32>, p: f32, phi: f32, singular: bool };

// P: world position (units of a), k: image order -> its Polar description.
fn polar_of(P: vec3<f32>, k: u32) -> Polar {
  let V = frame.eye.xyz;
  let v = frame.eye.w;
  let p = length(P);
  let vhat = V / v;
  // phi = angle P–O–V, as atan2(|P×V|, P·V): accurate near 0 and pi.
  let phi = atan2(length(cross(P, V)), dot(P, V));
  // ŵ: unit vector ⟂ V̂ in the plane O–V–P, towards P (fixed fallback on the axis).
  var w = P - dot(P, vhat) * vhat;
  let wl = length(w);
  let on_axis = wl <= 1e-6 * max(p, 1e-30);
  if (on_axis) { w = frame.axis_perp.xyz; } else { w = w / wl; }
  // On a singular half-axis (behind the hole for every order, in front for orders >= 1) the image of
  // P is a whole Einstein ring, not a point: such a vertex is not drawable (its neighbours are).
  return Polar(w, p, phi, on_axis && (phi > 1.5707964 || k >= 1u));
}

// P: world position (units of a), k: image order. Returns the projected vertex; sky.w = 0 when P is
// outside r_min <= |P| <= r_max or the table has no ray.
fn project_point(P: vec3<f32>, k: u32) -> PVert {
  let q = polar_of(P, k);
  return project_polar(q.p, q.phi, q.w, q.singular, k, 0.0, 0.0);
}

// project_point for P given in the plane O–V–P: radius p, angle phi = ∠P–O–V, ŵ = unit vector ⟂ V̂
// towards P; singular: P is on a singular half-axis (not drawable). The image's angle psi from the
// hole's centre is moved by `shift` radians away from psi_ref (0 but for the inner corners of
// Einstein-ring fans, subdivide_common.wgsl).
fn project_polar(p: f32, phi: f32, w: vec3<f32>, singular: bool, k: u32, psi_ref: f32, shift: f32) -> PVert {
  let v = frame.eye.w;
  let vhat = frame.eye.xyz / v;
  let ray = rays(p, phi, v);
  // Odd orders go round the far side of the hole: image on the other side, light leaving P backwards.
  let s = select(1.0, -1.0, (k & 1u) == 1u);
  let psi = ray.psi + select(-shift, shift, ray.psi >= psi_ref);
  let sky_static = cos(psi) * (-vhat) + (s * sin(psi)) * w;
  let ab = aberrate(sky_static);  // the moving viewer's sky (identity for β = 0)
  let sky = ab.xyz;
  // At P: P̂ = cos(phi) V̂ + sin(phi) ŵ, and ê = sin(phi) V̂ − cos(phi) ŵ is ⟂ P̂ in the plane, pointing
  // to V's side. The light leaves P at angle gamma from P̂, towards ê for even k, away from it for odd k.
  let phat = cos(phi) * vhat + sin(phi) * w;
  let ehat = sin(phi) * vhat - cos(phi) * w;
  let view = cos(ray.gamma) * phat + (s * sin(ray.gamma)) * ehat;
  var out: PVert;
  out.clip = pinhole_clip(sky, ray.length / (ray.length + frame.params.x));
  let ok = p >= frame.params.y && p <= frame.params.z && ray.valid > 0.5 && ray.psi == ray.psi && !singular;
  out.sky = vec4<f32>(sky, select(0.0, 1.0, ok));
  out.view = vec4<f32>(view, redshift(p, v) * ab.w);
  out.extra = vec4<f32>(ray.magnification / (ab.w * ab.w), ray.length, phi, 0.0);
  return out;
}

// True when image order k is drawn in this frame (frame.orders_drawn holds one bit per order).
fn order_drawn(k: i32) -> bool {
  if (k < 0 || k > 23) { return false; }
  return (frame.orders_drawn & (1u << u32(k))) != 0u;
}

// Coordinate time T = length + delay of this pass's ray from world point P to V.
fn travel_time(P: vec3<f32>) -> f32 {
  let V = frame.eye.xyz;
  let ray = rays(length(P), atan2(length(cross(P, V)), dot(P, V)), frame.eye.w);
  return ray.length + ray.delay;
}

// 3-velocity (units of c) measured by the static observer at P of the coordinate velocity u = dP/dt:
// radial part / (1 − 1/p) (proper length / proper time), tangential part / sqrt(1 − 1/p); flat: u.
fn static_beta(P: vec3<f32>, u: vec3<f32>) -> vec3<f32> {
  if (frame.curved == 0u) { return u; }
  let n = normalize(P);
  let ur = dot(u, n);
  let l2 = max(1.0 - 1.0 / length(P), 1e-6);
  return (ur / l2) * n + (u - ur * n) / sqrt(l2);
}

// An event on a world line: position P (world), coordinate velocity u = dP/dt, rotation angle about
// +z (orbit), ok = the object exists there.
struct Emission { P: vec3<f32>, u: vec3<f32>, angle: f32, ok: bool };

// Keyframes world line m of the vertex at P0, at coordinate time t.
fn wl_keys(m: WorldLine, P0: vec3<f32>, t: f32) -> Emission {
  let i0 = u32(m.kind.y + 0.5);
  let n = u32(m.kind.z + 0.5);
  let first = frame.keys[i0];
  if (t <= first.x) { return Emission(P0 + first.yzw, vec3<f32>(0.0), 0.0, true); }
  for (var j = 1u; j < n; j++) {
    let a = frame.keys[i0 + j - 1u];
    let b = frame.keys[i0 + j];
    if (t <= b.x) {
      let s = (t - a.x) / (b.x - a.x);
      return Emission(P0 + mix(a.yzw, b.yzw, s), (b.yzw - a.yzw) / (b.x - a.x), 0.0, true);
    }
  }
  return Emission(P0 + frame.keys[i0 + n - 1u].yzw, vec3<f32>(0.0), 0.0, true);
}

// Orbit, linear or keyframes world line m of the vertex at P0 (t = 0), at coordinate time t.
fn wl_at(m: WorldLine, P0: vec3<f32>, t: f32) -> Emission {
  let kind = world_line_kind(m);
  if (kind == WORLD_LINE_KEYFRAMES) { return wl_keys(m, P0, t); }
  if (kind == WORLD_LINE_ORBIT) {
    let a = m.kind.y * t;
    let P = rotz(P0, a);
    return Emission(P, m.kind.y * vec3<f32>(-P.y, P.x, 0.0), a, true);
  }
  let tc = clamp(t, m.kind.y, m.kind.z);
  let moving = t > m.kind.y && t < m.kind.z;
  return Emission(P0 + tc * m.dir.xyz, select(vec3<f32>(0.0), m.dir.xyz, moving), 0.0, true);
}

// Rotating flow m (kind 5) at the pattern point P0: the matter there moves at u = Ω(ρ) ẑ × P0,
// Ω = m.kind.y · ρ^(−m.kind.z) or m.kind.y / (ρ^m.kind.z + m.kind.w) (stationary: the emission event
// is at P0 whatever t_e = t_obs − T(P0)).
fn wl_flow(m: WorldLine, P0: vec3<f32>) -> Emission {
  var om = m.kind.y * pow(length(P0.xy), -m.kind.z);
  if (m.kind.w != 0.0) { om = m.kind.y / (pow(length(P0.xy), m.kind.z) + m.kind.w); }
  return Emission(P0, om * vec3<f32>(-P0.y, P0.x, 0.0), 0.0, true);
}

// Emission on an orbit / linear / keyframes world line: t_e + T(P(t_e)) = t_obs, two fixed-point steps
// t <- t_obs − T(P(t)) then secant steps (d(t + T)/dt > 0 for an emitter slower than light).
fn emit_timed(m: WorldLine, P0: vec3<f32>) -> Emission {
  let tobs = frame.t_obs;
  var t0 = tobs - travel_time(wl_at(m, P0, tobs).P);
  var t1 = tobs - travel_time(wl_at(m, P0, t0).P);
  var g0 = t0 - t1;  // residual g(t0) = t0 + T(P(t0)) − t_obs
  for (var i = 0u; i < 5u; i++) {
    let g1 = t1 + travel_time(wl_at(m, P0, t1).P) - tobs;
    if (abs(g1) <= 1e-6 * max(1.0, abs(tobs))) { break; }
    var t2 = t1 - g1;
    if (abs(g1 - g0) > 0.0) { t2 = t1 - g1 * (t1 - t0) / (g1 - g0); }
    t0 = t1;
    g0 = g1;
    t1 = t2;
  }
  return wl_at(m, P0, t1);
}

// Coordinate time of radial geodesic fall at centroid radius r (t = 0 at r0; units a = 1): from rest
// at infinity t = F(r0) − F(r), F(r) = (2/3) r^(3/2) + 2√r − ln((√r + 1)/(√r − 1)); from rest at R,
// r = (R/2)(1 + cos η): t = G(r) − G(r0), G = ln|(q + tan(η/2))/(q − tan(η/2))| + q (η + (R/2)(η + sin η)),
// q = sqrt(R − 1) (MTW 31.10). m.dir.w holds F(r0) or G(r0).
fn fall_time(m: WorldLine, r: f32) -> f32 {
  let R = m.kind.y;
  if (R <= 0.0) {
    let s = sqrt(r);
    return m.dir.w - ((2.0 / 3.0) * r * s + 2.0 * s - log((s + 1.0) / (s - 1.0)));
  }
  let q = sqrt(R - 1.0);
  let eta = acos(clamp(2.0 * r / R - 1.0, -1.0, 1.0));
  let th = tan(0.5 * eta);
  return log(abs((q + th) / (q - th))) + q * (eta + 0.5 * R * (eta + sin(eta))) - m.dir.w;
}

// Fall world line m of the vertex at P0 at centroid radius r: local fall speed β² = 1/r (from infinity)
// or (1/r − 1/R)/(1 − 1/R), coordinate velocity u = −β (1 − 1/r) n̂ for every vertex (rigid translation).
fn wl_fall(m: WorldLine, P0: vec3<f32>, r: f32) -> Emission {
  let R = m.kind.y;
  var b2 = 1.0 / r;
  if (R > 0.0) { b2 = max((1.0 / r - 1.0 / R) / (1.0 - 1.0 / R), 0.0); }
  let n = m.dir.xyz;
  return Emission(P0 + (r - m.kind.w) * n, -sqrt(b2) * (1.0 - 1.0 / r) * n, 0.0, true);
}

// Emission on a fall world line: g(r) = t(r) + T(P(r)) − t_obs decreases with r (slower than light);
// Illinois regula falsi on [end radius, top] (top = R, or r_max from infinity).
fn emit_fall(m: WorldLine, P0: vec3<f32>) -> Emission {
  let tobs = frame.t_obs;
  var a = m.kind.z;
  var b = select(frame.params.z, m.kind.y, m.kind.y > 0.0);
  var ga = fall_time(m, a) + travel_time(wl_fall(m, P0, a).P) - tobs;
  var gb = fall_time(m, b) + travel_time(wl_fall(m, P0, b).P) - tobs;
  if (ga <= 0.0) {  // the light of t_obs left after the end of the world line: gone into the hole
    var e = wl_fall(m, P0, a);
    e.ok = false;
    return e;
  }
  if (gb >= 0.0) {  // it left before the release: at rest at R (or beyond r_max: not drawn)
    var e = wl_fall(m, P0, b);
    e.u = vec3<f32>(0.0);
    e.ok = m.kind.y > 0.0;
    return e;
  }
  for (var i = 0u; i < 16u; i++) {
    let c = b - gb * (b - a) / (gb - ga);
    let gc = fall_time(m, c) + travel_time(wl_fall(m, P0, c).P) - tobs;
    if (gc * gb < 0.0) { a = b; ga = gb; } else { ga = 0.5 * ga; }
    b = c;
    gb = gc;
    if (abs(b - a) <= 1e-6 * b) { break; }
  }
  return wl_fall(m, P0, b);
}

// Pipeline constant: false in the compute pipelines used for frames without moving objects, so that the
// world-line code below is compiled out (CPU drivers execute a branch's code even when no invocation
// takes it: it made the projection and the subdivision 2-3× slower on lavapipe).
override WORLD_LINES: bool = true;
// Pipeline constant: false where every world line of the frame is a stationary flow (kind 5, the disc),
// so that the retarded-time solvers are compiled out as well and such a scene costs what a static one does.
override MOVING_WORLD_LINES: bool = true;

// Projection of a world vertex: project_point of its position, or for a vertex on a world line, of
// its position at the emission time, with the emitter's Doppler factor folded into f (view.w).
fn project_vertex(w: WVert, k: u32) -> PVert {
  let id = u32(max(w.vel.w, 0.0) + 0.5);
  if (!WORLD_LINES || id == 0u || id > frame.n_world_lines) { return project_point(w.pos.xyz, k); }
  let m = frame.lines[id - 1u];
  var e: Emission;
  if (!MOVING_WORLD_LINES || world_line_kind(m) == WORLD_LINE_ROTATION) {
    e = wl_flow(m, w.pos.xyz);
  } else if (world_line_kind(m) == WORLD_LINE_FALL) {
    e = emit_fall(m, w.pos.xyz);
  } else {
    e = emit_timed(m, w.pos.xyz);
  }
  var q = project_point(e.P, k);
  if (!e.ok) { q.sky.w = 0.0; }
  let b = static_beta(e.P, e.u);
  q.view.w = q.view.w * sqrt(max(1.0 - dot(b, b), 0.0)) / max(1.0 - dot(b, q.view.xyz), 1e-6);
  q.extra.w = e.angle;
  return q;
}

// Frequency ratio nu_V / nu_emitter for the emitter of world vertex w, projected as q: the static
// redshift f times the Doppler factor D = sqrt(1 − β²)/(1 − β·n) of its motion β in the static frame
// at P, n = the direction in which the light leaves P (q.view). A black body at T is seen at (f·D)·T.
fn shift_of(w: WVert, q: PVert) -> f32 {
  let b = w.vel.xyz;
  return q.view.w * sqrt(max(1.0 - dot(b, b), 0.0)) / max(1.0 - dot(b, q.view.xyz), 1e-6);
}

// Pixel coordinates (docs/conventions.md, (0,0) = top-left corner) of a projected vertex with clip.w > 0.
fn pixel_of(q: PVert) -> vec2<f32> {
  let ndc = q.clip.xy / q.clip.w;
  return vec2<f32>((1.0 + ndc.x) * 0.5 * frame.screen.x, (1.0 - ndc.y) * 0.5 * frame.screen.y);
}
