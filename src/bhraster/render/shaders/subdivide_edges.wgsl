// Compute pass: level 0 of triangle subdivision, per unique edge of the base mesh (after project.wgsl and
// subdivide_common.wgsl). Each edge (a, b) of the base mesh is shared by up to two triangles; its world
// midpoint is projected here once (instead of once per triangle), the split decision of Fig. 10 is taken
// and, when it splits, the midpoint vertex is added to the pool. edge_mid[e] = (midpoint vertex or NONE,
// flags: bit 0 split, bit 1 culls at a last level, bit 2 midpoint drawable, bit 3 bends (edge_bends: a
// finished triangle whose edge it is draws it as two chords through the midpoint vertex, which is then
// chord_middle's); the midpoint deviation delta in pixels as f32 bits, 0); subdivide_triangles0.wgsl
// then builds the children.
// info.n_edges = number of unique edges.

const NO_VERTEX: u32 = 0xffffffffu;

@group(2) @binding(8) var<storage, read> edges: array<vec2<u32>>;
@group(2) @binding(9) var<storage, read_write> edge_mid: array<vec4<u32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let e = gid.x + gid.y * 65535u * 64u;
  if (e >= info.n_edges) { return; }
  let ab = edges[e];
  let wa = wverts[ab.x];
  let wb = wverts[ab.y];
  let qa = pverts[ab.x];
  let qb = pverts[ab.y];
  let wm = mid_vertex(wa, wb);
  let qm = project_vertex(wm, info.order);
  let delta = edge_delta(qa, qb, qm);
  var flags = select(0u, 1u, edge_splits(qa, qb, qm)) | select(0u, 4u, qm.sky.w > 0.5)
            | select(0u, 8u, edge_bends(qa, qb, qm, delta));
  var mid = NO_VERTEX;
  if (info.final_level != LEVEL_CONTINUE) {
    if (edge_culls(wa.pos.xyz, wb.pos.xyz, qa, qb, qm, info.order)) { flags = flags | 2u; }
  }
  if ((info.final_level == LEVEL_CONTINUE && flags != 0u) || (flags & 8u) != 0u) {
    mid = atomicAdd(&counters.verts, 1u);
    // (an edge that bends does not split: its midpoint vertex is the two-chord outline's, chord_middle)
    var qv = qm;
    if ((flags & 9u) == 8u) { qv = chord_middle(qm, qa, qb); }
    put_vertex(mid, wm, qv);
  }
  edge_mid[e] = vec4<u32>(mid, flags, bitcast<u32>(delta), 0u);
}
