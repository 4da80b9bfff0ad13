// Projection of one world point P by one image order k (library, concatenated after rays_*.wgsl).
//
// Frames: world = Cartesian, hole at the origin, lengths in units of a = 2GM/c². The viewer's static
// local frame is identified with world directions at V (BRIEF). The light ray from P to V lies in the
// plane O–V–P; in that plane (basis  -V̂  and  ŵ = unit ⟂ V̂ towards P) the image is seen at angle psi
// from the hole's centre, on P's side (ŵ) for even k and on the opposite side for odd k.

struct Frame {
  eye: vec4<f32>,        // xyz: V (world), w: v = |V|
  right: vec4<f32>,      // camera right (world unit vector)
  up: vec4<f32>,         // camera up
  fwd: vec4<f32>,        // camera forward
  screen: vec4<f32>,     // width, height (pixels), 1/tan(fov/2), subdivision threshold Δ (pixels)
  params: vec4<f32>,     // depth scale L0, r_min, r_max, cull length (pixels)
  axis_perp: vec4<f32>,  // xyz: a fixed unit vector ⟂ V̂, used for P on the axis O–V (plane undefined);
                         // w: cos of the shadow's angular radius (> 1: no shadow)
};

@group(0) @binding(0) var<uniform> frame: Frame;

// A world vertex, as uploaded (80 bytes).
struct WVert {
  pos: vec4<f32>,  // xyz: world position (units of a); w: temperature (kelvin, emitter's rest frame)
  nrm: vec4<f32>,  // xyz: world normal (unit or zero); w: unused
  uv: vec4<f32>,   // xy: texture coordinates (v = 0 at the top row of the image)
  col: vec4<f32>,  // rgb: linear colour factor (points: colour × brightness)
  vel: vec4<f32>,  // xyz: 3-velocity of the emitter in the static frame at P, units of c (|β| < 1)
};

struct PassInfo { n: u32, order: u32, final_level: u32, pad: u32 };


// A projected vertex, as stored by the compute passes (64 bytes).
struct PVert {
  clip: vec4<f32>,  // clip position (x·c, y·c·W/H, depth·z, z) of the sky direction (x, y, z) in camera
                    // components, c = 1/tan(fov/2), depth = L/(L + L0) in [0, 1) from the ray length L
  sky: vec4<f32>,   // xyz: unit direction of the image on the viewer's sky (world); w: 1 = drawable
  view: vec4<f32>,  // xyz: unit direction in which the light leaves P towards V (world; Phong's view
                    //      vector, static frame at P); w: redshift f = nu_V/nu_P
  extra: vec4<f32>, // x: magnification |dΩ'/dΩ|, y: ray length L, z: phi (radians), w: unused
};

// P: world position (units of a), k: image order. Returns the projected vertex; sky.w = 0 when P is
// outside r_min <= |P| <= r_max or the table has no ray.
fn project_point(P: vec3<f32>, k: u32) -> PVert {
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
  let singular = on_axis && (phi > 1.5707964 || k >= 1u);
  let ray = rays(p, phi, v);
  // Odd orders go round the far side of the hole: image on the other side, light leaving P backwards.
  let s = select(1.0, -1.0, (k & 1u) == 1u);
  let sky = cos(ray.psi) * (-vhat) + (s * sin(ray.psi)) * w;
  // At P: P̂ = cos(phi) V̂ + sin(phi) ŵ, and ê = sin(phi) V̂ − cos(phi) ŵ is ⟂ P̂ in the plane, pointing
  // to V's side. The light leaves P at angle gamma from P̂, towards ê for even k, away from it for odd k.
  let phat = cos(phi) * vhat + sin(phi) * w;
  let ehat = sin(phi) * vhat - cos(phi) * w;
  let view = cos(ray.gamma) * phat + (s * sin(ray.gamma)) * ehat;
  // BRIEF pinhole camera, in clip space: px = (1 + x·c/z)·W/2, py = (1 − y·c·W/(z·H))·H/2.
  let x = dot(sky, frame.right.xyz);
  let y = dot(sky, frame.up.xyz);
  let z = dot(sky, frame.fwd.xyz);
  let c = frame.screen.z;
  let depth = ray.length / (ray.length + frame.params.x);
  var out: PVert;
  out.clip = vec4<f32>(x * c, y * c * frame.screen.x / frame.screen.y, depth * z, z);
  let ok = p >= frame.params.y && p <= frame.params.z && ray.valid > 0.5 && ray.psi == ray.psi && !singular;
  out.sky = vec4<f32>(sky, select(0.0, 1.0, ok));
  out.view = vec4<f32>(view, redshift(p, v));
  out.extra = vec4<f32>(ray.magnification, ray.length, phi, 0.0);
  return out;
}

// Frequency ratio nu_V / nu_emitter for the emitter of world vertex w, projected as q: the static
// redshift f times the Doppler factor D = sqrt(1 − β²)/(1 − β·n) of its motion β in the static frame
// at P, n = the direction in which the light leaves P (q.view). A black body at T is seen at (f·D)·T.
fn shift_of(w: WVert, q: PVert) -> f32 {
  let b = w.vel.xyz;
  return q.view.w * sqrt(max(1.0 - dot(b, b), 0.0)) / max(1.0 - dot(b, q.view.xyz), 1e-6);
}

// Pixel coordinates (BRIEF convention, (0,0) = top-left corner) of a projected vertex with clip.w > 0.
fn pixel_of(q: PVert) -> vec2<f32> {
  let ndc = q.clip.xy / q.clip.w;
  return vec2<f32>((1.0 + ndc.x) * 0.5 * frame.screen.x, (1.0 - ndc.y) * 0.5 * frame.screen.y);
}
