// Render pass: the hole's shadow, the directions on the viewer's sky whose rays (traced back) fall into
// the horizon. For a static viewer at radius v the shadow is the cone around −V̂ of angular radius
// psi_s with sin(psi_s) = (3√3/2)·sqrt(1 − 1/v)/v (psi_s > 90° inside the photon sphere, v < 1.5); the
// cone's cosine is frame.axis_perp.w (> 1: no shadow, flat mode).
//
// fs_mask (raster.py's default): the exact mask, drawn after the meshes (before lines and points,
// without writing depth). A ray of the cone ends on the horizon after the affine length L_h(b) from V
// (impact parameter b = v sin psi / sqrt(1 − 1/v)), so nothing farther along it can be seen: the mask's
// fragments have the depth of that horizon crossing, L_h / (L_h + L0) (the projection's depth of a ray
// length), and paint black over the background and over a mesh fragment behind it (a chord of a ring
// image that cuts inside the cone while the true curve does not), never over an object in front of the
// horizon on the same ray. For psi_s >= 90° (inside the photon sphere rays of the cone first turn
// outwards) its depth is 1 − 1e-6: behind everything.
// fs_main: the shadow drawn black before everything, behind everything (depth 1 − 1e-6; no mask).

// Midpoint-rule nodes of the horizon length integral (its log peak at r = 1.5 as b -> b_c is reached
// only within about a pixel of the shadow's edge, where L_h exceeds any image behind it anyway).
const HORIZON_NODES: u32 = 48u;

struct VOut { @builtin(position) pos: vec4<f32> };
struct FOut { @location(0) colour: vec4<f32>, @builtin(frag_depth) depth: f32 };

// Frame.shadow_rect (both hosts: projection.py shadow_rect, frame.ts shadowRect): the bounding box of
// SHADOW_EDGE_SAMPLES directions on the shadow's edge, projected, plus SHADOW_RECT_MARGIN_PX.
const SHADOW_EDGE_SAMPLES: u32 = 128u;
const SHADOW_RECT_MARGIN_PX: f32 = 2.0;

// Two triangles (6 vertices) over frame.shadow_rect, or over the whole picture when it is empty: the
// fragments outside the shadow's image would all be discarded.
@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VOut {
  var r = frame.shadow_rect;
  if (r.z <= r.x || r.w <= r.y) { r = vec4<f32>(0.0, 0.0, frame.screen.x, frame.screen.y); }
  // corners vi = 0..5: (x0, y0), (x1, y0), (x0, y1), (x0, y1), (x1, y0), (x1, y1) (bit vi of 0x32, 0x2c)
  let px = mix(r.x, r.z, f32((0x32u >> vi) & 1u));
  let py = mix(r.y, r.w, f32((0x2cu >> vi) & 1u));
  let xy = vec2<f32>(2.0 * px / frame.screen.x - 1.0, 1.0 - 2.0 * py / frame.screen.y);
  return VOut(vec4<f32>(xy, 1.0 - 1e-6, 1.0));
}

// Affine length (units of a, photon energy at infinity 1) of the inward ray from radius v to the horizon
// r = 1 with impact parameter b < b_c = 3√3/2: L = ∫_1^v dr / sqrt(1 − b²(1 − 1/r)/r²)
// = (v − 1) + ∫_{1/v}^1 b²(1 − u) / (s (1 + s)) du, u = 1/r, s = sqrt(1 − b² u² (1 − u))
// (the second form has no cancellation at small u).
fn horizon_length(v: f32, b: f32) -> f32 {
  let u0 = 1.0 / v;
  let h = (1.0 - u0) / f32(HORIZON_NODES);
  var sum = 0.0;
  for (var i = 0u; i < HORIZON_NODES; i++) {
    let u = u0 + (f32(i) + 0.5) * h;
    let s = sqrt(max(1.0 - b * b * u * u * (1.0 - u), 1e-12));
    sum += b * b * (1.0 - u) / (s * (1.0 + s));
  }
  return (v - 1.0) + sum * h;
}

// Static-frame direction of the pixel at in.pos (inverse of the camera's pixel formula; a moving viewer's pixel
// direction is brought back to the static frame at V, where the cone lies) and its cosine from −V̂.
fn pixel_cos_psi(pos: vec4<f32>) -> f32 {
  let c = frame.screen.z;
  let x = (2.0 * pos.x / frame.screen.x - 1.0) / c;
  let y = (1.0 - 2.0 * pos.y / frame.screen.y) * frame.screen.y / (frame.screen.x * c);
  let d = normalize(to_static(normalize(x * frame.right.xyz + y * frame.up.xyz + frame.fwd.xyz)));
  return dot(d, -frame.eye.xyz / frame.eye.w);
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
  if (pixel_cos_psi(in.pos) < frame.axis_perp.w) { discard; }
  return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

@fragment
fn fs_mask(in: VOut) -> FOut {
  let cos_psi = pixel_cos_psi(in.pos);
  if (cos_psi < frame.axis_perp.w) { discard; }
  if (frame.axis_perp.w <= 0.0) { return FOut(vec4<f32>(0.0, 0.0, 0.0, 1.0), 1.0 - 1e-6); }
  let v = frame.eye.w;
  let sin_psi = sqrt(max(1.0 - cos_psi * cos_psi, 0.0));
  let b = min(v * sin_psi / sqrt(1.0 - 1.0 / v), 2.598076);  // (b_c = 3√3/2)
  let l = horizon_length(v, b);
  return FOut(vec4<f32>(0.0, 0.0, 0.0, 1.0), min(l / (l + frame.params.x), 1.0 - 1e-6));
}
