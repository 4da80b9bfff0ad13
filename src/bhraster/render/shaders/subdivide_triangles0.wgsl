// Compute pass: level 0 of triangle subdivision from the per-edge decisions of subdivide_edges.wgsl (after
// project.wgsl and subdivide_common.wgsl): work_in holds two entries per base triangle, its vertices
// (v0, v1, v2) and the indices of its edges e_j = (v_j, v_{j+1}) in edge_mid. No projection here: the
// children are those of subdivide_triangles.wgsl, with the shared midpoint vertices.

@group(2) @binding(9) var<storage, read> edge_mid: array<vec4<u32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let t = gid.x + gid.y * 65535u * 64u;
  if (t >= info.n) { return; }
  let tri = work_in[2u * t];
  let eid = work_in[2u * t + 1u];
  let id = array<u32, 3>(tri.x, tri.y, tri.z);
  let em = array<vec4<u32>, 3>(edge_mid[eid.x], edge_mid[eid.y], edge_mid[eid.z]);
  var split = array<bool, 3>(false, false, false);
  var m = array<u32, 3>(0u, 0u, 0u);
  var n_split = 0u;
  var cull = false;
  var deviation = 0.0;       // largest edge_delta (pixels)
  var mids_drawable = true;
  for (var j = 0u; j < 3u; j++) {
    deviation = max(deviation, bitcast<f32>(em[j].z));
    mids_drawable = mids_drawable && (em[j].y & 4u) != 0u;
    split[j] = (em[j].y & 1u) != 0u;
    m[j] = em[j].x;
    if (split[j]) { n_split++; }
    cull = cull || (em[j].y & 2u) != 0u;
  }
  let q0 = pverts[id[0]];
  let q1 = pverts[id[1]];
  let q2 = pverts[id[2]];
  let drawable = all_drawable3(q0, q1, q2);
  // entirely outside the picture: culled (as in subdivide_triangles.wgsl)
  if (drawable && mids_drawable && off_screen3(q0, q1, q2, deviation + 2.0 * frame.screen.w)) {
    atomicAdd(&counters.culled, 1u);
    return;
  }
  if (info.final_level != 0u || n_split == 0u) {  // finished: drawn, or culled
    if (drawable && !cull) { put_done(atomicAdd(&counters.done, 1u), tri); } else { atomicAdd(&counters.culled, 1u); }
    return;
  }

  put_children(id, m, split, n_split);
}
