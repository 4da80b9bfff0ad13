// Compute pass: one level of adaptive triangle subdivision for one image order
// (after project.wgsl and subdivide_common.wgsl).
//
// Each triangle (v0, v1, v2) of work_in tests its three edges e_j = (v_j, v_{j+1}). With no edge to
// split it goes to `done` (drawn); otherwise it is split into 2, 3 or 4 triangles according to which
// edges split (orientation kept), whose new midpoint vertices are interpolated in world space and
// projected at once; the children go to work_out for the next level. At the last level
// (final_level != 0) every triangle goes to `done` unless edge_culls() finds it has no continuous image.
// A triangle whose image is outside the picture (off_screen3) is culled at any level. (Level 0 of a base
// mesh runs in subdivide_edges.wgsl + subdivide_triangles0.wgsl instead.)

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let t = gid.x + gid.y * 65535u * 64u;
  if (t >= info.n) { return; }
  let tri = work_in[t];
  let id = array<u32, 3>(tri.x, tri.y, tri.z);
  var W: array<WVert, 3>;
  var Q: array<PVert, 3>;
  for (var j = 0u; j < 3u; j++) { W[j] = wverts[id[j]]; Q[j] = pverts[id[j]]; }

  var MW: array<WVert, 3>;
  var MQ: array<PVert, 3>;
  var split = array<bool, 3>(false, false, false);
  var n_split = 0u;
  var cull = false;
  var deviation = 0.0;  // largest edge_delta (pixels)
  for (var j = 0u; j < 3u; j++) {
    let a = j;
    let b = (j + 1u) % 3u;
    MW[j] = mid_vertex(W[a], W[b]);
    MQ[j] = project_vertex(MW[j], info.order);
    split[j] = edge_splits(Q[a], Q[b], MQ[j]);
    if (split[j]) { n_split++; }
    deviation = max(deviation, edge_delta(Q[a], Q[b], MQ[j]));
    if (info.final_level != 0u) {
      cull = cull || edge_culls(W[a].pos.xyz, W[b].pos.xyz, Q[a], Q[b], MQ[j], info.order);
    }
  }
  let drawable = all_drawable3(Q[0], Q[1], Q[2]);
  // Entirely outside the picture (edge midpoints drawable too, so that the deviations are meaningful):
  // culled now instead of being refined and drawn.
  let margin = deviation + 2.0 * frame.screen.w;
  if (drawable && all_drawable3(MQ[0], MQ[1], MQ[2]) && off_screen3(Q[0], Q[1], Q[2], margin)) {
    atomicAdd(&counters.culled, 1u);
    return;
  }
  if (info.final_level != 0u || n_split == 0u) {  // finished: drawn, or culled
    if (drawable && !cull) { put_done(atomicAdd(&counters.done, 1u), tri); } else { atomicAdd(&counters.culled, 1u); }
    return;
  }

  var m = array<u32, 3>(0u, 0u, 0u);
  var k = atomicAdd(&counters.verts, n_split);
  for (var j = 0u; j < 3u; j++) {
    if (split[j]) { m[j] = k; put_vertex(k, MW[j], MQ[j]); k++; }
  }
  put_children(id, m, split, n_split);
}
