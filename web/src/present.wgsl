// Web page only: copies the linear rgba16float frame to the canvas through the scene's tone-map stage,
// as bhraster.render.tonemap does for a PNG: times the scene's exposure, then the tone curve
// (params.y: 0 = "clip" to [0, 1]; 1 = "aces", the fitted ACES filmic curve
// x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14) of x clamped to [0, 1e4], then clipped), then the sRGB
// transfer function (IEC 61966-2-1). Auto exposure and bloom are left to the Python side.

@group(0) @binding(0) var frame_tex: texture_2d<f32>;
@group(0) @binding(1) var<uniform> params: vec4<f32>;  // x: exposure, y: tone curve

const TONE_ACES: f32 = 0.5;

fn aces_fitted(x: vec3<f32>) -> vec3<f32> {
  let c = clamp(x, vec3<f32>(0.0), vec3<f32>(1e4));  // (an overflowed, infinite pixel: white)
  return clamp(c * (2.51 * c + 0.03) / (c * (2.43 * c + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0));
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
  let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
  return vec4<f32>(xy, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
  let lin = textureLoad(frame_tex, vec2<i32>(pos.xy), 0).rgb * params.x;
  var c = clamp(lin, vec3<f32>(0.0), vec3<f32>(1.0));
  if (params.y > TONE_ACES) { c = aces_fitted(lin); }
  c = select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
  return vec4<f32>(c, 1.0);
}
