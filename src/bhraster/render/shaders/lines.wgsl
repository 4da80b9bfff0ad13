// Render pass: segments of one Lines object and one image order, each expanded in the vertex stage to
// a screen-space quad of width_px (>= 1 px) around S_a S_b, extended by half the width at both ends
// so consecutive segments overlap (a polyline at least 1 px wide is drawn continuous).
// Colour: black body at T' = f·T (f, T per vertex), or a fixed colour.

struct LineStyle {
  color: vec4<f32>,   // rgb: linear colour (multiplies the black body); w: 1 = black body (colour only),
                      // 2 = physical black body (blackbody.wgsl)
  size: vec4<f32>,    // x: width in pixels
};

@group(1) @binding(0) var<storage, read> style: LineStyle;
@group(1) @binding(1) var lut: texture_1d<f32>;
@group(2) @binding(0) var<storage, read> wverts: array<WVert>;
@group(2) @binding(1) var<storage, read> pverts: array<PVert>;
@group(2) @binding(2) var<storage, read> segs: array<vec4<u32>>;

struct VOut {
  @builtin(position) pos: vec4<f32>,
  @location(0) t_rest: f32,
  @location(1) f: f32,
  @location(2) col: vec3<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VOut {
  let s = segs[ii];
  let a = pverts[s.x];
  let b = pverts[s.y];
  var o: VOut;
  if (min(a.clip.w, b.clip.w) <= 1e-4) {  // a point behind the camera: no straight image on screen
    o.pos = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    return o;
  }
  let sa = pixel_of(a);
  let sb = pixel_of(b);
  var dir = vec2<f32>(1.0, 0.0);
  if (distance(sa, sb) > 1e-6) { dir = normalize(sb - sa); }
  let nrm = vec2<f32>(-dir.y, dir.x);
  let hw = 0.5 * max(style.size.x, 1.0) + 0.01;
  // Quad corners vi = 0..5 of the two triangles: end e = 0, 1, 1, 0, 1, 0 and side −1, −1, 1, −1, 1, 1
  // (bit vi of 0x16 and 0x34; bit masks rather than a local array, which lavapipe indexes through memory).
  let e = f32((0x16u >> vi) & 1u);
  let side = 2.0 * f32((0x34u >> vi) & 1u) - 1.0;
  let px = mix(sa - dir * hw, sb + dir * hw, e) + side * hw * nrm;
  let depth = mix(a.clip.z / a.clip.w, b.clip.z / b.clip.w, e);
  o.pos = vec4<f32>(2.0 * px.x / frame.screen.x - 1.0, 1.0 - 2.0 * px.y / frame.screen.y, depth, 1.0);
  let i = select(s.x, s.y, e > 0.5);
  o.t_rest = wverts[i].pos.w;
  o.f = shift_of(wverts[i], pverts[i]);
  o.col = wverts[i].col.rgb;
  return o;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
  var rgb = style.color.rgb * in.col;
  if (style.color.w > 0.5) { rgb = rgb * blackbody_mode(in.t_rest, in.f, style.color.w); }
  return vec4<f32>(rgb, 1.0);
}
