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
