// Render pass: triangles of one mesh and one image order (after rays_flat.wgsl, project.wgsl and
// blackbody.wgsl; the vertex stage reads the subdivided vertex pool and the final triangle list, or is
// drawn indexed from that list: vs_indexed, see triangle_indices.wgsl).
//
// Depth = ray length (normalised, in clip.z) so all image orders share one depth test. Shading: base
// colour = material colour × texture (at the UV) × black body at T' = f·T; Phong with parallel lights
// at infinity, in the static frame at P: N = surface normal, L = direction towards the light (its
// bending by the hole is ignored), and the view vector is the direction in which the ray to the viewer
// leaves P (at angle gamma from P̂, project.wgsl), not the straight line to V.
// Wireframe overlay (mat.wire.w = 1): the edges of the triangles drawn, i.e. of the subdivision, in
// mat.wire.rgb, about one pixel wide (distance to the nearest edge from barycentrics and fwidth).

// Pipeline constant: false compiles the single-sided test (and its `discard`) out. A fragment shader
// that may discard makes CPU rasterizers (llvmpipe) test depth after shading instead of before, so the
// renderer draws double-sided materials with SINGLE_SIDED = false (teapot on lavapipe: raster −11 %).
override SINGLE_SIDED: bool = true;

struct Material {
  color: vec4<f32>,              // rgb: linear base colour; w: 1 = multiply by the texture
  bb: vec4<f32>,                 // x: 1 = black body at the vertex temperatures (colour only), 2 = physical
                                 // black body (blackbody.wgsl), y: emissive, z: shininess,
                                 // w: 1 = single-sided (only the side the normals point to is seen)
  phong: vec4<f32>,              // ambient, diffuse, specular, number of lights (<= 4)
  lights: array<vec4<f32>, 8>,   // [2i].xyz: unit direction towards light i (world); [2i+1].rgb: its colour
  wire: vec4<f32>,               // rgb: wireframe colour (linear); w: 1 = draw the triangles' edges
};

@group(1) @binding(0) var<storage, read> mat: Material;
@group(1) @binding(1) var lut: texture_1d<f32>;
@group(1) @binding(2) var tex: texture_2d<f32>;
@group(1) @binding(3) var samp: sampler;
@group(2) @binding(0) var<storage, read> wverts: array<WVert>;
@group(2) @binding(1) var<storage, read> pverts: array<PVert>;
@group(2) @binding(2) var<storage, read> tris: array<vec4<u32>>;

struct VOut {
  @builtin(position) pos: vec4<f32>,
  @location(0) nrm: vec3<f32>,
  @location(1) view: vec3<f32>,
  @location(2) uv: vec2<f32>,
  @location(3) f: f32,       // frequency ratio (redshift × Doppler)
  @location(4) t_rest: f32,  // rest temperature (kelvin)
  @location(5) col: vec3<f32>,
  @location(6) bary: vec3<f32>,  // barycentric coordinates in the drawn (subdivided) triangle
};

// Vertex i of the pool as the fragment stage needs it; bary: barycentric coordinates of the corner.
fn mesh_vertex(i: u32, bary: vec3<f32>) -> VOut {
  let w = wverts[i];
  let q = pverts[i];
  var o: VOut;
  o.pos = q.clip;
  o.nrm = rotz(w.nrm.xyz, q.extra.w);  // an orbiting mesh's normal, turned to its emission time
  o.view = q.view.xyz;
  o.uv = w.uv.xy;
  o.f = shift_of(w, q);
  o.t_rest = w.pos.w;
  o.col = w.col.rgb;
  o.bary = bary;
  return o;
}

// Non-indexed draw of 3 vertices per triangle of `tris` (wireframe overlay: each corner knows its
// barycentric coordinates).
@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VOut {
  let t = tris[vi / 3u];
  let c = vi % 3u;
  let i = select(select(t.z, t.y, c == 1u), t.x, c == 0u);
  return mesh_vertex(i, vec3<f32>(select(0.0, 1.0, c == 0u), select(0.0, 1.0, c == 1u), select(0.0, 1.0, c == 2u)));
}

// Indexed draw (index buffer from `tris`, triangle_indices.wgsl): vertex_index is the pool index, so a
// vertex shared by several triangles is shaded once (vertex cache) instead of once per corner. No
// wireframe (bary unused).
@vertex
fn vs_indexed(@builtin(vertex_index) i: u32) -> VOut {
  return mesh_vertex(i, vec3<f32>(1.0));
}

// Weight of the surface colour against the wireframe colour: 0 within half a pixel of an edge of the
// drawn triangle, 1 from 1.5 pixels on (edge distance in pixels = barycentric / its screen derivative).
fn surface_weight(bary: vec3<f32>) -> f32 {
  let d = bary / max(fwidth(bary), vec3<f32>(1e-6));
  return clamp(min(d.x, min(d.y, d.z)) - 0.5, 0.0, 1.0);
}

@fragment
fn fs_main(in: VOut) -> @location(0) vec4<f32> {
  // Texture and wireframe only where the material asks for them (uniform branches: derivatives stay in
  // uniform control flow; CPU drivers otherwise pay the sampling and fwidth for every fragment).
  var texel = vec4<f32>(1.0);
  if (mat.color.w > 0.5) { texel = textureSample(tex, samp, in.uv); }
  var keep = 1.0;
  if (mat.wire.w > 0.5) { keep = surface_weight(in.bary); }
  // Single-sided: the surface is seen from its front iff the ray to the viewer leaves P on the side
  // of the normal (exact in curved space, whatever the image's parity; no winding assumed).
  if (SINGLE_SIDED && mat.bb.w > 0.5 && dot(in.nrm, in.view) < 0.0) { discard; }
  var base = mat.color.rgb * in.col;
  if (mat.color.w > 0.5) { base = base * texel.rgb; }
  if (mat.bb.x > 0.5) { base = base * blackbody_mode(in.t_rest, in.f, mat.bb.x); }
  if (mat.bb.y > 0.5) { return vec4<f32>(mix(mat.wire.rgb, base, keep), 1.0); }
  let vd = normalize(in.view);
  var n = vd;
  if (dot(in.nrm, in.nrm) > 1e-12) { n = normalize(in.nrm); }
  if (dot(n, vd) < 0.0) { n = -n; }  // two-sided
  var rgb = vec3<f32>(0.0);
  for (var j = 0u; j < u32(mat.phong.w); j++) {
    let l = mat.lights[2u * j].xyz;
    let col = mat.lights[2u * j + 1u].rgb;
    let diff = max(dot(n, l), 0.0);
    let spec = select(0.0, pow(max(dot(reflect(-l, n), vd), 0.0), mat.bb.z), diff > 0.0);
    rgb += col * (base * (mat.phong.x + mat.phong.y * diff) + mat.phong.z * spec);
  }
  return vec4<f32>(mix(mat.wire.rgb, rgb, keep), 1.0);
}
