// Compute pass: one level of adaptive line subdivision for one image order
// (after project.wgsl and subdivide_common.wgsl). A segment (a, b) either goes to `done` or, when the
// criterion splits it, becomes (a, m) and (m, b) with the world midpoint m projected at once. Segments
// are only ever split at shared midpoints, so a polyline stays connected at every level (no Fig. 13
// break-up); at the last level a segment is culled only when it has no continuous image.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
  reserve_begin(li);
  let t_raw = gid.x + gid.y * 65535u * 64u;
  let live = t_raw < info.n;
  let seg = work_in[min(t_raw, info.n - 1u)];
  let wa = wverts[seg.x];
  let wb = wverts[seg.y];
  let qa = pverts[seg.x];
  let qb = pverts[seg.y];
  let wm = mid_vertex(wa, wb);
  let qm = project_point(wm.pos.xyz, info.order);
  let drawable = qa.sky.w > 0.5 && qb.sky.w > 0.5;
  var finish = true;
  var cull = false;
  if (info.final_level != 0u) {
    cull = edge_culls(wa.pos.xyz, wb.pos.xyz, qa, qb, qm, info.order);
  } else {
    finish = !edge_splits(qa, qb, qm);
  }
  let keep = live && finish && drawable && !cull;
  let culled = live && finish && !keep;
  let refine = live && !finish;
  let off_done = reserve_local(SLOT_DONE, select(0u, 1u, keep));
  let off_cull = reserve_local(SLOT_CULLED, select(0u, 1u, culled));
  let off_work = reserve_local(SLOT_WORK, select(0u, 2u, refine));
  let off_vert = reserve_local(SLOT_VERTS, select(0u, 1u, refine));
  reserve_global(li);
  if (keep) { put_done(wg_base[SLOT_DONE] + off_done, seg); }
  if (refine) {
    let m = wg_base[SLOT_VERTS] + off_vert;
    put_vertex(m, wm, qm);
    let w0 = wg_base[SLOT_WORK] + off_work;
    put_work(w0, vec4<u32>(seg.x, m, 0u, 0u));
    put_work(w0 + 1u, vec4<u32>(m, seg.y, 0u, 0u));
  }
}
