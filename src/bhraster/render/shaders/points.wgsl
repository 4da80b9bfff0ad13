// Render pass: point sprites of one Points object and one image order, drawn additively (depth tested,
// not written). A sprite is an antialiased disc of radius r around the projected point. With
// magnification on, the received flux scales by |dΩ'/dΩ|: the radius by sqrt(magnification) (clamped to
// [0.5 px, 4·r0]) and the surface brightness by what the clamp left, mag·(r0/r)².

struct PointStyle {
  color: vec4<f32>,   // rgb: linear colour (multiplies the black body); w: 1 = black body on
  size: vec4<f32>,    // x: diameter in pixels, y: 1 = magnification on
};

@group(1) @binding(0) var<storage, read> style: PointStyle;
@group(1) @binding(1) var lut: texture_1d<f32>;
@group(2) @binding(0) var<storage, read> wverts: array<WVert>;
@group(2) @binding(1) var<storage, read> pverts: array<PVert>;

struct VOut {
  @builtin(position) pos: vec4<f32>,
  @location(0) center: vec2<f32>,
  @location(1) radius: f32,
  @location(2) rgb: vec3<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VOut {
  let q = pverts[ii];
  var o: VOut;
  if (q.sky.w < 0.5 || q.clip.w <= 1e-4) {
    o.pos = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    return o;
  }
  let r0 = 0.5 * style.size.x;
  var mag = 1.0;
  if (style.size.y > 0.5) { mag = clamp(q.extra.x, 0.0, 1e4); }  // infinite on an Einstein ring
  let r = clamp(r0 * sqrt(mag), 0.5, 4.0 * r0);
  let gain = mag * (r0 * r0) / (r * r);
  let c = pixel_of(q);
  let ext = r + 1.0;
  // Quad corners vi = 0..5: x = −1, 1, 1, −1, 1, −1 and y = −1, −1, 1, −1, 1, 1 (bit vi of 0x16 and 0x34).
  let corner = 2.0 * vec2<f32>(f32((0x16u >> vi) & 1u), f32((0x34u >> vi) & 1u)) - 1.0;
  let px = c + ext * corner;
  o.pos = vec4<f32>(2.0 * px.x / frame.screen.x - 1.0, 1.0 - 2.0 * px.y / frame.screen.y,
                    q.clip.z / q.clip.w, 1.0);
  o.center = c;
  o.radius = r;
  let w = wverts[ii];
  var rgb = style.color.rgb * w.col.rgb;
  if (style.color.w > 0.5) { rgb = rgb * blackbody(w.pos.w, shift_of(w, q)); }
  o.rgb = rgb * gain;
  return o;
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
  // Coverage of the disc by this pixel, approximated by a 1-px ramp across the rim.
  let cover = clamp(in.radius + 0.5 - distance(in.pos.xy, in.center), 0.0, 1.0);
  if (cover <= 0.0) { discard; }
  return vec4<f32>(in.rgb * cover, 1.0);
}
