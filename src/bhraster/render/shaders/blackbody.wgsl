// Black-body colour from the 1D table of bhraster.colour (texels (r, g, b, Y) uniform in ln T over
// [LUT_T_MIN, LUT_T_MAX]; rgb has unit luminance, Y = luminance relative to 6500 K). Read with
// textureLoad and an explicit linear interpolation (rgba32float is not filterable everywhere).

fn lut_texel(t: f32) -> vec4<f32> {
  let n = f32(textureDimensions(lut));
  let x = clamp(log(max(t, 1.0) / LUT_T_MIN) / log(LUT_T_MAX / LUT_T_MIN), 0.0, 1.0) * (n - 1.0);
  let i = min(u32(floor(x)), u32(n) - 2u);
  let w = x - f32(i);
  return mix(textureLoad(lut, i32(i), 0), textureLoad(lut, i32(i) + 1, 0), w);
}

// Linear sRGB of a static black body at rest temperature t_rest (kelvin) observed with frequency
// ratio f: its spectrum is a black body at T' = f·t_rest, drawn as rgb(T')·Y(T')/Y(t_rest) (unit
// luminance when f = 1).
fn blackbody(t_rest: f32, f: f32) -> vec3<f32> {
  if (t_rest <= 0.0 || f * t_rest < LUT_T_MIN) { return vec3<f32>(0.0); }  // too cold to see
  let seen = lut_texel(f * t_rest);
  let rest = lut_texel(t_rest);
  return seen.rgb * (seen.a / max(rest.a, 1e-30));
}

// Radiance modes of a material (mesh.wgsl Material.bb.x, lines.wgsl / points.wgsl style.color.w):
// 1 = colour only (blackbody() above: unit luminance at rest), 2 = physical black body: the observed
// specific intensity is B_nu(f*T) (I_nu/nu^3 is invariant), drawn as rgb(T')*Y(T') with T' = f*T, i.e.
// linear RGB whose luminance is that of a black body at T' relative to a 6500 K black body at rest.
const RADIANCE_PHYSICAL: f32 = 1.5;

fn blackbody_physical(t_rest: f32, f: f32) -> vec3<f32> {
  if (t_rest <= 0.0 || f * t_rest < LUT_T_MIN) { return vec3<f32>(0.0); }
  let seen = lut_texel(f * t_rest);
  return seen.rgb * seen.a;
}

// Black body of radiance mode `mode` (1: colour only, 2: physical), rest temperature t_rest (kelvin),
// frequency ratio f.
fn blackbody_mode(t_rest: f32, f: f32, mode: f32) -> vec3<f32> {
  if (mode > RADIANCE_PHYSICAL) { return blackbody_physical(t_rest, f); }
  return blackbody(t_rest, f);
}
