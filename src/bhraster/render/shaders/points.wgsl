// Render pass: point sprites of one Points object and one image order, drawn additively (depth tested,
// not written). Two kinds of sprite:
// - colour-only (style.color.w <= 1): an antialiased disc of radius r around the projected point. With
//   magnification on, the received flux scales by |dΩ'/dΩ|: the radius by sqrt(magnification) (clamped
//   to [0.5 px, 4·r0]) and the surface brightness by what the clamp left, mag·(r0/r)².
// - stars by flux (style.color.w = 2): a point source whose flux at rest is brightness × colour, times
//   the magnification and the band factor Y(f·T)/Y(T) of its black body (blackbody(), unit luminance at
//   rest), spread over a pixel-integrated Gaussian point-spread function of σ = PSF_SIGMA_PER_SIZE ×
//   size_px: the weights are products of differences of the normal CDF across each pixel's edges, so
//   they sum to 1 at any sub-pixel position and the sprite's pixel sum is its flux.

struct PointStyle {
  color: vec4<f32>,   // rgb: linear colour (multiplies the black body); w: 1 = black body on (colour
                      // only), 2 = stars by flux (physical; PSF sprite)
  size: vec4<f32>,    // x: diameter in pixels, y: 1 = magnification on
};

@group(1) @binding(0) var<storage, read> style: PointStyle;
@group(1) @binding(1) var lut: texture_1d<f32>;
@group(2) @binding(0) var<storage, read> wverts: array<WVert>;
@group(2) @binding(1) var<storage, read> pverts: array<PVert>;

const PSF_SIGMA_PER_SIZE: f32 = 0.25;
const STARS_BY_FLUX: f32 = 1.5;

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
  var r = clamp(r0 * sqrt(mag), 0.5, 4.0 * r0);
  var gain = mag * (r0 * r0) / (r * r);
  var ext = r + 1.0;
  if (style.color.w > STARS_BY_FLUX) {  // radius = σ of the PSF; the quad reaches 4σ + 1 px
    r = max(PSF_SIGMA_PER_SIZE * style.size.x, 0.3);
    gain = mag;
    ext = 4.0 * r + 1.0;
  }
  let c = pixel_of(q);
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

// Normal CDF Φ(u) = (1 + erf(u/√2))/2, erf after Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7).
fn normal_cdf(u: f32) -> f32 {
  let x = abs(u) * 0.70710678;
  let t = 1.0 / (1.0 + 0.3275911 * x);
  let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
  let e = 1.0 - poly * exp(-x * x);
  return 0.5 + 0.5 * select(-e, e, u >= 0.0);
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
  if (style.color.w > STARS_BY_FLUX) {  // share of a Gaussian of σ = in.radius falling into this pixel
    let lo = (floor(in.pos.xy) - in.center) / in.radius;
    let hi = (floor(in.pos.xy) + 1.0 - in.center) / in.radius;
    let wx = normal_cdf(hi.x) - normal_cdf(lo.x);
    let wy = normal_cdf(hi.y) - normal_cdf(lo.y);
    return vec4<f32>(in.rgb * (wx * wy), 1.0);
  }
  // Coverage of the disc by this pixel, approximated by a 1-px ramp across the rim.
  let cover = clamp(in.radius + 0.5 - distance(in.pos.xy, in.center), 0.0, 1.0);
  if (cover <= 0.0) { discard; }
  return vec4<f32>(in.rgb * cover, 1.0);
}
