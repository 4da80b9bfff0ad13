// Compute pass: one level of adaptive line subdivision for one image order
// (after project.wgsl and subdivide_common.wgsl). A segment (a, b) either goes to `done` or, when the
// criterion splits it, becomes (a, m) and (m, b) with the world midpoint m projected at once; a finished
// segment is drawn as the two chords (a, m), (m, b) through that midpoint. Segments
// are only ever split at shared midpoints, so a polyline stays connected at every level (no Fig. 13
// break-up); at the last level a segment is culled only when it has no continuous image.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let t = gid.x + gid.y * 65535u * 64u;
  if (t >= info.n) { return; }
  let seg = work_in[t];
  let wa = wverts[seg.x];
  let wb = wverts[seg.y];
  let qa = pverts[seg.x];
  let qb = pverts[seg.y];
  let wm = mid_vertex(wa, wb);
  let qm = project_vertex(wm, info.order);
  let drawable = qa.sky.w > 0.5 && qb.sky.w > 0.5;
  var finish = true;
  var cull = false;
  if (info.final_level != LEVEL_CONTINUE) {
    cull = edge_culls(wa.pos.xyz, wb.pos.xyz, qa, qb, qm, info.order);
  } else {
    finish = !edge_splits(qa, qb, qm);
  }
  if (finish) {  // drawn, or culled
    if (drawable && !cull && info.final_level == LEVEL_CONTINUE && qm.sky.w > 0.5) {
      // Drawn as two chords through the midpoint, projected for the test anyway: they lie within about
      // Δ/4 of the exact image instead of Δ, so a 1-px line is off by less than a quarter pixel.
      let m = atomicAdd(&counters.verts, 1u);
      put_vertex(m, wm, qm);
      let d0 = atomicAdd(&counters.done, 2u);
      put_done(d0, vec4<u32>(seg.x, m, seg.z, seg.w));
      put_done(d0 + 1u, vec4<u32>(m, seg.y, seg.z, seg.w));
    } else if (drawable && !cull) {
      put_done(atomicAdd(&counters.done, 1u), seg);
    } else {
      atomicAdd(&counters.culled, 1u);
    }
  } else {
    let m = atomicAdd(&counters.verts, 1u);
    put_vertex(m, wm, qm);
    let w0 = atomicAdd(&counters.work, 2u);
    put_work(w0, vec4<u32>(seg.x, m, 0u, 0u));
    put_work(w0 + 1u, vec4<u32>(m, seg.y, 0u, 0u));
  }
}
