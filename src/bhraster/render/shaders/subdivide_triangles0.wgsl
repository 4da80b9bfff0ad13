// Compute pass: level 0 of triangle subdivision from the per-edge decisions of subdivide_edges.wgsl (after
// project.wgsl and subdivide_common.wgsl): work_in holds two entries per base triangle, its vertices
// (v0, v1, v2, boundary flags in w: entry_boundary) and the indices of its edges e_j = (v_j, v_{j+1}) in
// edge_mid. No projection here: the
// children are those of subdivide_triangles.wgsl, with the shared midpoint vertices.

@group(2) @binding(9) var<storage, read> edge_mid: array<vec4<u32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let t = gid.x + gid.y * 65535u * 64u;
  if (t >= info.n) { return; }
  let tri = work_in[2u * t];
  let eid = work_in[2u * t + 1u];
  // edge_mid entries of the edges e_j = (v_j, v_{j+1}): (midpoint vertex, flags, delta bits, 0)
  let e0 = edge_mid[eid.x];
  let e1 = edge_mid[eid.y];
  let e2 = edge_mid[eid.z];
  let flags = vec3<u32>(e0.y, e1.y, e2.y);
  let split = (flags & vec3<u32>(1u)) != vec3<u32>(0u);
  let m = vec3<u32>(e0.x, e1.x, e2.x);
  let n_split = dot(select(vec3<u32>(0u), vec3<u32>(1u), split), vec3<u32>(1u));
  let cull = any((flags & vec3<u32>(2u)) != vec3<u32>(0u));
  let mids_drawable = all((flags & vec3<u32>(4u)) != vec3<u32>(0u));
  let deviation = max(bitcast<f32>(e0.z), max(bitcast<f32>(e1.z), bitcast<f32>(e2.z)));  // largest edge_delta (px)
  let q0 = pverts[tri.x];
  let q1 = pverts[tri.y];
  let q2 = pverts[tri.z];
  let drawable = all_drawable3(q0, q1, q2);
  // entirely outside the picture: culled (as in subdivide_triangles.wgsl)
  if (drawable && mids_drawable && off_screen3(q0, q1, q2, deviation + 2.0 * frame.subdivision_px)) {
    atomicAdd(&counters.culled, 1u);
    return;
  }
  if (info.final_level != LEVEL_CONTINUE || n_split == 0u) {  // finished: drawn, or culled
    if (!drawable || cull) { atomicAdd(&counters.culled, 1u); return; }
    // edges that bend are drawn as two chords through their midpoint vertices (edge_bends)
    let bend = (flags & vec3<u32>(8u)) != vec3<u32>(0u);
    let n_bend = dot(select(vec3<u32>(0u), vec3<u32>(1u), bend), vec3<u32>(1u));
    if (n_bend == 0u) {
      put_done(atomicAdd(&counters.done, 1u), tri);
    } else {
      put_pieces(tri.xyz, m, bend, n_bend, entry_boundary(tri.w), true);
    }
    return;
  }

  put_children(tri.xyz, m, split, n_split, entry_boundary(tri.w));
}
