// Web page only: copies the linear rgba16float frame to the canvas, times the scene's exposure, clipped
// to [0, 1] and sRGB-encoded (IEC 61966-2-1), as bhraster.render.renderer.encode_srgb does for a PNG.

@group(0) @binding(0) var frame_tex: texture_2d<f32>;
@group(0) @binding(1) var<uniform> exposure: vec4<f32>;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
  let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
  return vec4<f32>(xy, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
  let lin = textureLoad(frame_tex, vec2<i32>(pos.xy), 0).rgb * exposure.x;
  var c = clamp(lin, vec3<f32>(0.0), vec3<f32>(1.0));
  c = select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
  return vec4<f32>(c, 1.0);
}
