// Compute pass before the raster (after rays_flat.wgsl and project.wgsl: frame, PVert, pixel_of): the
// finished triangle list of a mesh job, `tris` (vec4<u32>: pool indices v0, v1, v2 and 0 per triangle,
// written by the subdivision), as a 32-bit index buffer of 3 indices per triangle for an indexed draw
// (mesh.wgsl vs_indexed). Its length is the job's final `done` counter (subdivide_common.wgsl
// Counters), clamped to the list's capacity like the writes.
//
// A triangle that covers no pixel centre of the picture cannot produce a fragment (one sample per pixel,
// at its centre): it is written as (v0, v0, v0), zero area, which the rasterizer drops after the vertex
// stage. (Ring images behind the hole are drawn with thousands of sub-pixel slivers, many of which
// fall between pixel centres.) The test is conservative (covers_no_centre) and off with MSAA
// (CULL_EMPTY false, set by raster.py).

struct DoneCount { verts: u32, work: u32, done: u32, culled: u32 };

@group(1) @binding(0) var<storage, read> tris: array<vec4<u32>>;
@group(1) @binding(1) var<storage, read> counters: DoneCount;
@group(1) @binding(2) var<storage, read_write> indices: array<u32>;
@group(1) @binding(3) var<storage, read> pverts: array<PVert>;

// A pixel centre counts as possibly covered when it lies within EDGE_EPS pixels of the triangle: margin
// for the rasterizer's snapping of the vertices to its sub-pixel grid (8 bits, as on lavapipe and
// D3D11-class GPUs: at most 1/512 px per coordinate) and for float rounding here (under 2e-3 px for
// coordinates below COORD_MAX).
const EDGE_EPS: f32 = 0.015625;
const COORD_MAX: f32 = 8192.0;
const MAX_LINES: f32 = 16.0;  // more scan lines than this: not tested (kept)

// Row interval iv = (xa, xb) of x on the scan line y narrowed to the points within EDGE_EPS of the inner
// side of the edge from a along d (s: the triangle's orientation, inside is s·cross(d, x − a) >= 0):
// s·(d.x (y − a.y) − d.y (x − a.x)) >= −EDGE_EPS |d|  <=>  A x + B >= 0.
fn narrow_row(iv: vec2<f32>, a: vec2<f32>, d: vec2<f32>, y: f32, s: f32) -> vec2<f32> {
  let A = -s * d.y;
  let B = s * (d.x * (y - a.y) + d.y * a.x) + EDGE_EPS * length(d);
  if (A > 0.0) { return vec2<f32>(max(iv.x, -B / A), iv.y); }
  if (A < 0.0) { return vec2<f32>(iv.x, min(iv.y, -B / A)); }
  if (B < 0.0) { return vec2<f32>(iv.x, iv.x - 1.0); }
  return iv;
}

// True when the triangle with pixel coordinates ((0, 0) = top-left corner, pixel centres at
// i + ½) p0, p1, p2 covers no pixel centre of the picture: on every line of pixel centres across its
// shorter extent, the triangle widened by EDGE_EPS holds no centre. False when unsure. (Written without
// local arrays, which lavapipe indexes per lane through memory.)
fn covers_no_centre(p0: vec2<f32>, p1: vec2<f32>, p2: vec2<f32>) -> bool {
  let e = max(p0, max(p1, p2)) - min(p0, min(p1, p2));
  let swap = e.x < e.y;  // scan lines along the shorter extent: swap the axes so that they are rows
  let a = select(p0, p0.yx, swap);
  let b = select(p1, p1.yx, swap);
  let c = select(p2, p2.yx, swap);
  let size = select(frame.screen.xy, frame.screen.yx, swap);
  let lo = min(a, min(b, c));
  let hi = max(a, max(b, c));
  if (!(all(abs(lo) < vec2<f32>(COORD_MAX)) && all(abs(hi) < vec2<f32>(COORD_MAX)))) { return false; }
  // candidate centres (i + ½, j + ½): within EDGE_EPS of the bounding box, inside the picture
  let j0 = max(ceil(lo.y - EDGE_EPS - 0.5), 0.0);
  let j1 = min(floor(hi.y + EDGE_EPS - 0.5), size.y - 1.0);
  let i0 = max(ceil(lo.x - EDGE_EPS - 0.5), 0.0);
  let i1 = min(floor(hi.x + EDGE_EPS - 0.5), size.x - 1.0);
  if (j1 < j0 || i1 < i0) { return true; }
  if (j1 - j0 >= MAX_LINES) { return false; }
  let u = b - a;
  let v = c - a;
  let s = select(-1.0, 1.0, u.x * v.y - u.y * v.x >= 0.0);  // orientation
  for (var j = j0; j <= j1; j += 1.0) {
    let y = j + 0.5;
    // interval of x on this row, within EDGE_EPS of every edge's inner side
    var iv = narrow_row(vec2<f32>(i0 + 0.5, i1 + 0.5), a, b - a, y, s);
    iv = narrow_row(iv, b, c - b, y, s);
    iv = narrow_row(iv, c, a - c, y, s);
    if (ceil(iv.x - 0.5) <= floor(iv.y - 0.5)) { return false; }  // a centre i + ½ in [xa, xb]
  }
  return true;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let t = gid.x + gid.y * 65535u * 64u;
  if (t >= min(counters.done, arrayLength(&tris))) { return; }
  var v = tris[t];
  if (CULL_EMPTY) {
    let a = pverts[v.x];
    let b = pverts[v.y];
    let c = pverts[v.z];
    if (min(a.clip.w, min(b.clip.w, c.clip.w)) > 0.05 && covers_no_centre(pixel_of(a), pixel_of(b), pixel_of(c))) {
      v = vec4<u32>(v.x, v.x, v.x, 0u);
    }
  }
  indices[3u * t] = v.x;
  indices[3u * t + 1u] = v.y;
  indices[3u * t + 2u] = v.z;
}
