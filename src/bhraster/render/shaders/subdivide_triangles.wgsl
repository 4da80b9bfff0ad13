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

// Edge e_j = (a, b) of a triangle with world and projected end points: its world midpoint, projected.
struct Edge { mw: WVert, mq: PVert, split: bool, delta: f32 };

fn test_edge(wa: WVert, wb: WVert, qa: PVert, qb: PVert) -> Edge {
  var e: Edge;
  e.mw = mid_vertex(wa, wb);
  e.mq = project_vertex(e.mw, info.order);
  e.split = edge_splits(qa, qb, e.mq);
  e.delta = edge_delta(qa, qb, e.mq);
  return e;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let t = gid.x + gid.y * 65535u * 64u;
  if (t >= info.n) { return; }
  let tri = work_in[t];
  let w0 = wverts[tri.x];
  let w1 = wverts[tri.y];
  let w2 = wverts[tri.z];
  let q0 = pverts[tri.x];
  let q1 = pverts[tri.y];
  let q2 = pverts[tri.z];
  // the three edges e_j = (v_j, v_{j+1}), written out (no local arrays: see rotate3)
  let e0 = test_edge(w0, w1, q0, q1);
  let e1 = test_edge(w1, w2, q1, q2);
  let e2 = test_edge(w2, w0, q2, q0);
  let split = vec3<bool>(e0.split, e1.split, e2.split);
  let n_split = dot(select(vec3<u32>(0u), vec3<u32>(1u), split), vec3<u32>(1u));
  let deviation = max(e0.delta, max(e1.delta, e2.delta));  // largest edge_delta (pixels)
  var cull = false;
  if (info.final_level != 0u) {
    cull = edge_culls(w0.pos.xyz, w1.pos.xyz, q0, q1, e0.mq, info.order)
        || edge_culls(w1.pos.xyz, w2.pos.xyz, q1, q2, e1.mq, info.order)
        || edge_culls(w2.pos.xyz, w0.pos.xyz, q2, q0, e2.mq, info.order);
  }
  let drawable = all_drawable3(q0, q1, q2);
  // Entirely outside the picture (edge midpoints drawable too, so that the deviations are meaningful):
  // culled now instead of being refined and drawn.
  let margin = deviation + 2.0 * frame.screen.w;
  if (drawable && all_drawable3(e0.mq, e1.mq, e2.mq) && off_screen3(q0, q1, q2, margin)) {
    atomicAdd(&counters.culled, 1u);
    return;
  }
  if (info.final_level != 0u || n_split == 0u) {  // finished: drawn, or culled
    if (drawable && !cull) { put_done(atomicAdd(&counters.done, 1u), tri); } else { atomicAdd(&counters.culled, 1u); }
    return;
  }

  var m = vec3<u32>(0u);
  var k = atomicAdd(&counters.verts, n_split);
  if (e0.split) { m.x = k; put_vertex(k, e0.mw, e0.mq); k++; }
  if (e1.split) { m.y = k; put_vertex(k, e1.mw, e1.mq); k++; }
  if (e2.split) { m.z = k; put_vertex(k, e2.mw, e2.mq); }
  put_children(tri.xyz, m, split, n_split);
}
