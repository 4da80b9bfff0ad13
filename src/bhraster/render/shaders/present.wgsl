// The present pass: the linear rgba16float frame through the scene's tone-map stage into a canvas
// texture (the window, the notebook widget, the web page), as bhraster.render.tonemap does for a PNG:
// times the exposure, then the tone curve (tone.y: 0 = "clip" to [0, 1]; 1 = "aces", the fitted ACES
// filmic curve x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14) of x clamped to [0, 1e4], then clipped),
// then the sRGB transfer function (IEC 61966-2-1); last, an sRGB overlay image (text) composited over
// it with its alpha. The frame may be smaller than the canvas (rendered at 1/scale): each canvas pixel
// shows the frame pixel under it. Auto exposure and bloom (image statistics) are left to the host.

struct PresentParams {
  tone: vec4<f32>,  // x: exposure, y: tone curve (TONE_*), z: 1 = composite the overlay, w: unused
  size: vec4<f32>,  // frame width and height, canvas width and height (pixels)
};

@group(0) @binding(0) var frame_tex: texture_2d<f32>;
@group(0) @binding(1) var<storage, read> params: PresentParams;
@group(0) @binding(2) var overlay_tex: texture_2d<f32>;  // rgba8unorm, canvas size (sRGB values, alpha)

const TONE_CLIP: f32 = 0.0;
const TONE_ACES: f32 = 1.0;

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
  let frame_px = min(vec2<i32>(floor(pos.xy * params.size.xy / params.size.zw)), vec2<i32>(params.size.xy) - 1);
  let lin = textureLoad(frame_tex, frame_px, 0).rgb * params.tone.x;
  var c = clamp(lin, vec3<f32>(0.0), vec3<f32>(1.0));
  if (params.tone.y > 0.5 * (TONE_CLIP + TONE_ACES)) { c = aces_fitted(lin); }
  c = select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
  if (params.tone.z > 0.5) {
    let o = textureLoad(overlay_tex, vec2<i32>(pos.xy), 0);
    c = mix(c, o.rgb, o.a);
  }
  return vec4<f32>(c, 1.0);
}
