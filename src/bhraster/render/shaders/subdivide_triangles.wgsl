// Compute pass: one level of adaptive triangle subdivision for one image order
// (after project.wgsl and subdivide_common.wgsl).
//
// Each triangle (v0, v1, v2) of work_in tests its three edges e_j = (v_j, v_{j+1}). With no edge to
// split it goes to `done` (drawn); otherwise it is split into 2, 3 or 4 triangles according to which
// edges split (orientation kept), whose new midpoint vertices are interpolated in world space and
// projected at once; the children go to work_out for the next level. At the last level
// (final_level != 0) every triangle goes to `done` unless edge_culls() finds it has no continuous image.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
  reserve_begin(li);
  let t_raw = gid.x + gid.y * 65535u * 64u;
  let live = t_raw < info.n;
  let t = min(t_raw, info.n - 1u);  // idle invocations compute on a valid triangle, write nothing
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
  for (var j = 0u; j < 3u; j++) {
    let a = j;
    let b = (j + 1u) % 3u;
    MW[j] = mid_vertex(W[a], W[b]);
    MQ[j] = project_point(MW[j].pos.xyz, info.order);
    split[j] = edge_splits(Q[a], Q[b], MQ[j]);
    if (split[j]) { n_split++; }
    if (info.final_level != 0u) {
      cull = cull || edge_culls(W[a].pos.xyz, W[b].pos.xyz, Q[a], Q[b], MQ[j], info.order);
    }
  }
  let drawable = all_drawable3(Q[0], Q[1], Q[2]);
  let finish = info.final_level != 0u || n_split == 0u;
  let keep = live && finish && drawable && !cull;
  let culled = live && finish && !keep;
  let refine = live && !finish;

  // Reserve output slots: local offsets now, global bases after the barrier.
  let off_done = reserve_local(SLOT_DONE, select(0u, 1u, keep));
  let off_cull = reserve_local(SLOT_CULLED, select(0u, 1u, culled));
  let n_children = select(0u, n_split + 1u, refine);  // 1, 2, 3 splits -> 2, 3, 4 children
  let off_work = reserve_local(SLOT_WORK, n_children);
  let off_vert = reserve_local(SLOT_VERTS, select(0u, n_split, refine));
  reserve_global(li);
  if (keep) { put_done(wg_base[SLOT_DONE] + off_done, tri); }
  if (!refine) { return; }

  var m = array<u32, 3>(0u, 0u, 0u);
  var k = wg_base[SLOT_VERTS] + off_vert;
  for (var j = 0u; j < 3u; j++) {
    if (split[j]) { m[j] = k; put_vertex(k, MW[j], MQ[j]); k++; }
  }
  let w0 = wg_base[SLOT_WORK] + off_work;
  if (n_split == 3u) {
    put_work(w0, vec4<u32>(id[0], m[0], m[2], 0u));
    put_work(w0 + 1u, vec4<u32>(m[0], id[1], m[1], 0u));
    put_work(w0 + 2u, vec4<u32>(m[2], m[1], id[2], 0u));
    put_work(w0 + 3u, vec4<u32>(m[0], m[1], m[2], 0u));
  } else if (n_split == 1u) {
    var s = 0u;
    if (split[1]) { s = 1u; } else if (split[2]) { s = 2u; }
    let a = id[s];
    let b = id[(s + 1u) % 3u];
    let c = id[(s + 2u) % 3u];
    put_work(w0, vec4<u32>(a, m[s], c, 0u));
    put_work(w0 + 1u, vec4<u32>(m[s], b, c, 0u));
  } else {
    // Two split edges e_{u+1}, e_{u+2}; the unsplit one is e_u = (v_u, v_{u+1}).
    var u = 0u;
    if (!split[1]) { u = 1u; } else if (!split[2]) { u = 2u; }
    let a = id[u];
    let b = id[(u + 1u) % 3u];
    let c = id[(u + 2u) % 3u];
    let m1 = m[(u + 1u) % 3u];  // on b–c
    let m2 = m[(u + 2u) % 3u];  // on c–a
    put_work(w0, vec4<u32>(m1, c, m2, 0u));
    put_work(w0 + 1u, vec4<u32>(a, b, m1, 0u));
    put_work(w0 + 2u, vec4<u32>(a, m1, m2, 0u));
  }
}
