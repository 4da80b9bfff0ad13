// Render pass: the hole's shadow, the directions on the viewer's sky whose rays (traced back) fall into
// the horizon. For a static viewer at radius v the shadow is the cone around −V̂ of angular radius
// psi_s with sin(psi_s) = (3√3/2)·sqrt(1 − 1/v)/v (psi_s > 90° inside the photon sphere, v < 1.5).
// Drawn black, behind everything (depth 1 − 1e-6), over a full-screen triangle; the cone's cosine is
// frame.axis_perp.w (> 1: no shadow, flat mode).

struct VOut { @builtin(position) pos: vec4<f32> };

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VOut {
  let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
  return VOut(vec4<f32>(xy, 1.0 - 1e-6, 1.0));
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
  // Pixel -> camera direction (inverse of the BRIEF formula), then its angle from −V̂.
  let c = frame.screen.z;
  let x = (2.0 * in.pos.x / frame.screen.x - 1.0) / c;
  let y = (1.0 - 2.0 * in.pos.y / frame.screen.y) * frame.screen.y / (frame.screen.x * c);
  // A moving viewer's pixel direction is brought back to the static frame at V, where the cone lies.
  let d = normalize(to_static(normalize(x * frame.right.xyz + y * frame.up.xyz + frame.fwd.xyz)));
  if (dot(d, -frame.eye.xyz / frame.eye.w) < frame.axis_perp.w) { discard; }
  return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}
