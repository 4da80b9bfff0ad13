// Compute pass: one level of adaptive triangle subdivision for one image order
// (after project.wgsl and subdivide_common.wgsl).
//
// Each triangle (v0, v1, v2) of work_in tests its three edges e_j = (v_j, v_{j+1}). With no edge to
// split it goes to `done` (drawn); otherwise it is split into 2, 3 or 4 triangles according to which
// edges split (orientation kept), whose new midpoint vertices are interpolated in world space and
// projected at once; the children go to work_out for the next level. At the last level
// (final_level != LEVEL_CONTINUE) every triangle goes to `done` unless edge_culls() finds it has no continuous image.
// A finished triangle's edges that bend are drawn as two chords (edge_bends, put_triangle_done).
// A triangle whose image is outside the picture (off_screen3) is culled at any level. A triangle that a
// singular half-axis crosses becomes a fan of sectors instead (Einstein-ring fans, subdivide_common.wgsl).
// (Level 0 of a base mesh runs in subdivide_edges.wgsl + subdivide_triangles0.wgsl instead.)

// Edge e_j = (a, b) of a triangle with projected end points qa, qb, its world midpoint mw projected as
// mq: the split decision and its deviation delta (pixels).
struct Edge { mw: WVert, mq: PVert, split: bool, delta: f32 };

fn test_edge(mw: WVert, mq: PVert, qa: PVert, qb: PVert) -> Edge {
  return Edge(mw, mq, edge_splits(qa, qb, mq), edge_delta(qa, qb, mq));
}

// Midpoint of side (x, v); for a sector (apex x, mode SECTOR) its inner corner X_v on that radial side.
fn side_vertex(x: WVert, v: WVert, mode: u32) -> WVert {
  if (mode == SECTOR) { return inner_vertex(x, v); }
  return mid_vertex(x, v);
}

// Projection of side_vertex(x, v, mode) = mw (one projection whichever it is: CPU drivers run both
// sides of a branch); on a sector's radial side by polar_radial; qv: v projected. A sector's inner
// corner is moved fan_overlap() across the ring, away from the image of v (psi decreasing from v to
// X_v: decreased further).
fn side_projection(x: WVert, v: WVert, mw: WVert, qv: PVert, mode: u32) -> PVert {
  if (WORLD_LINES) { return project_vertex(mw, info.order); }  // (no sectors with world lines)
  var q = polar_of(mw.pos.xyz, info.order);
  var psi_v = 0.0;  // psi of v's image: the shift goes from there beyond X_v
  var shift = 0.0;
  if (mode == SECTOR) {
    q = polar_radial(x, v, inner_t(x, v));
    psi_v = acos(clamp(dot(to_static(qv.sky.xyz), -frame.eye.xyz / frame.eye.w), -1.0, 1.0));
    shift = select(0.0, fan_overlap(), order_drawn(ring_partner(x, info.order)));
  } else if (mode == SECTOR_INWARD) {
    q = polar_radial(x, v, 0.5);
  }
  return project_polar(q.p, q.phi, q.w, q.singular, info.order, psi_v, shift);
}

// Two new pool vertices: the side points of a sector's edges e0 and e2 (inner corners X_v1, X_v2, or the
// midpoints a', b' of its radial sides); returns the first one's id.
fn put_side_points(e0: Edge, e2: Edge) -> u32 {
  let k = atomicAdd(&counters.verts, 2u);
  put_vertex(k, e0.mw, e0.mq);
  put_vertex(k + 1u, e2.mw, e2.mq);
  return k;
}

// Draws the quad (k, v1, v2, k + 1) of sector `tri` (k, k + 1 from put_side_points, projected as e0.mq,
// e2.mq) with its inner side, a chord of the ring, through the ring arc's middle M (ring_arc_middle,
// when its arc is less than a half turn) and its outer edge e1 through e1's projected midpoint m when it
// bends (edge_bends): the polygon (k, v1, [m], v2, k + 1, [M]) as a fan of 2 to 4 triangles about M
// (or k).
fn put_quad_done(k: u32, tri: vec4<u32>, e0: Edge, e1: Edge, e2: Edge, q1: PVert, q2: PVert) {
  let bend = edge_bends(q1, q2, e1.mq, e1.delta);
  let arc = ring_arc_middle(e0.mq, e2.mq);
  let mid_arc = arc.sky.w > 0.5;
  let n_new = select(0u, 1u, bend) + select(0u, 1u, mid_arc);
  var v = atomicAdd(&counters.verts, n_new);
  var m = tri.z;  // the outer side: v1, (m,) v2
  if (bend) { m = v; put_vertex(v, e1.mw, chord_middle(e1.mq, q1, q2)); v++; }
  if (mid_arc) {
    put_vertex(v, mid_vertex(e0.mw, e2.mw), chord_middle(arc, e0.mq, e2.mq));
    let d = atomicAdd(&counters.done, select(3u, 4u, bend));
    put_done(d, vec4<u32>(v, k, tri.y, 0u));
    put_done(d + 1u, vec4<u32>(v, tri.y, m, 0u));
    put_done(d + 2u, vec4<u32>(v, tri.z, k + 1u, 0u));
    if (bend) { put_done(d + 3u, vec4<u32>(v, m, tri.z, 0u)); }
    return;
  }
  let d = atomicAdd(&counters.done, select(2u, 3u, bend));
  put_done(d, vec4<u32>(k, tri.y, m, 0u));
  put_done(d + 1u, vec4<u32>(k, m, k + 1u, 0u));
  if (bend) { put_done(d + 2u, vec4<u32>(k + 1u, m, tri.z, 0u)); }
}

// Draws finished triangle `tri` (boundary flags bnd), its edges that bend (edge_bends) as two chords
// through their projected midpoints (put_pieces).
fn put_triangle_done(tri: vec4<u32>, bnd: vec3<bool>, e0: Edge, e1: Edge, e2: Edge, q0: PVert, q1: PVert, q2: PVert) {
  let bend = vec3<bool>(edge_bends(q0, q1, e0.mq, e0.delta), edge_bends(q1, q2, e1.mq, e1.delta),
                        edge_bends(q2, q0, e2.mq, e2.delta));
  let n_bend = dot(select(vec3<u32>(0u), vec3<u32>(1u), bend), vec3<u32>(1u));
  if (n_bend == 0u) {
    put_done(atomicAdd(&counters.done, 1u), tri);
    return;
  }
  var m = vec3<u32>(0u);
  var k = atomicAdd(&counters.verts, n_bend);
  if (bend.x) { m.x = k; put_vertex(k, e0.mw, chord_middle(e0.mq, q0, q1)); k++; }
  if (bend.y) { m.y = k; put_vertex(k, e1.mw, chord_middle(e1.mq, q1, q2)); k++; }
  if (bend.z) { m.z = k; put_vertex(k, e2.mw, chord_middle(e2.mq, q2, q0)); }
  put_pieces(tri.xyz, m, bend, n_bend, bnd, true);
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
  // A sector (apex X = v0, SECTOR or SECTOR_INWARD in w; subdivide_common.wgsl) tests only its outer
  // edge e1; the places of e0 and e2 project its inner corners X_v1, X_v2 (SECTOR) or the midpoints
  // a', b' of its radial sides (SECTOR_INWARD) instead.
  let mode = entry_kind(tri.w);
  let bnd = entry_boundary(tri.w);
  let sector = mode != 0u;
  let last = info.final_level != LEVEL_CONTINUE;
  // the three edges e_j = (v_j, v_{j+1}), written out (no local arrays: see rotate3)
  let m0 = side_vertex(w0, w1, mode);
  let m1 = mid_vertex(w1, w2);
  let m2 = side_vertex(w0, w2, mode);
  let e0 = test_edge(m0, side_projection(w0, w1, m0, q1, mode), q0, q1);
  let e1 = test_edge(m1, project_vertex(m1, info.order), q1, q2);
  let e2 = test_edge(m2, side_projection(w0, w2, m2, q2, mode), q2, q0);
  let split = vec3<bool>(e0.split && !sector, e1.split, e2.split && !sector);
  let n_split = dot(select(vec3<u32>(0u), vec3<u32>(1u), split), vec3<u32>(1u));
  let deviation = max(e0.delta, max(e1.delta, e2.delta));  // largest edge_delta (px)
  var cull = false;
  if (last) {
    cull = edge_culls(w1.pos.xyz, w2.pos.xyz, q1, q2, e1.mq, info.order)
        || (!sector && (edge_culls(w0.pos.xyz, w1.pos.xyz, q0, q1, e0.mq, info.order)
                        || edge_culls(w2.pos.xyz, w0.pos.xyz, q2, q0, e2.mq, info.order)));
  }
  // drawn corners: v0, v1, v2, or for a sector v1, v2 and e0.mq, e2.mq
  let drawable = select(all_drawable3(q0, q1, q2), all_drawable3(e0.mq, q1, q2) && e2.mq.sky.w > 0.5, sector);
  // Entirely outside the picture (edge midpoints drawable too, so that the deviations are meaningful):
  // culled now instead of being refined and drawn. (Not sectors: their inner arc may bulge far.)
  let margin = deviation + 2.0 * frame.subdivision_px;
  if (!sector && drawable && all_drawable3(e0.mq, e1.mq, e2.mq) && off_screen3(q0, q1, q2, margin)) {
    atomicAdd(&counters.culled, 1u);
    return;
  }
  // a sector whose outer edge does not split but whose inner arc is far from its chord: cut inwards
  let inward = mode == SECTOR && !e1.split && !last && ring_arc_delta(e0.mq, e2.mq) >= FAN_ARC_MAX * frame.subdivision_px;
  if (inward) {
    put_work(atomicAdd(&counters.work, 1u), vec4<u32>(tri.xyz, entry_w(SECTOR_INWARD, bnd)));
    return;
  }
  if (mode == SECTOR_INWARD && !e1.split) {
    // (X, a', b') and the triangles (a', v1, v2), (a', v2, b'); at the last level only the latter
    if (!drawable || cull) { atomicAdd(&counters.culled, 1u); return; }
    let k = put_side_points(e0, e2);
    if (last) {
      put_quad_done(k, tri, e0, e1, e2, q1, q2);
    } else {
      let w = atomicAdd(&counters.work, 3u);
      put_work(w, vec4<u32>(tri.x, k, k + 1u, entry_w(SECTOR, vec3<bool>(false))));
      put_work(w + 1u, tri_entry(k, tri.y, tri.z, vec3<bool>(false, bnd.y, false)));
      put_work(w + 2u, tri_entry(k, tri.z, k + 1u, vec3<bool>(false)));
    }
    return;
  }
  if (last || n_split == 0u) {  // finished: drawn, or culled
    if (!drawable || cull) {
      atomicAdd(&counters.culled, 1u);
    } else if (!sector) {
      put_triangle_done(tri, bnd, e0, e1, e2, q0, q1, q2);
    } else {  // the quad (X_v1, v1, v2, X_v2)
      put_quad_done(put_side_points(e0, e2), tri, e0, e1, e2, q1, q2);
    }
    return;
  }

  // A triangle crossed by a singular half-axis becomes a fan of sectors about the pierce point X (one
  // more vertex, up to 3 + n_split sectors).
  var pierce = vec4<f32>(0.0);
  if (!sector && !WORLD_LINES) {
    pierce = axis_pierce(w0.pos.xyz, w1.pos.xyz, w2.pos.xyz, info.order, bnd);
  }
  let fan = pierce.w > 0.0;
  var m = vec3<u32>(0u);
  var k = atomicAdd(&counters.verts, n_split + select(0u, 1u, fan));
  if (split.x) { m.x = k; put_vertex(k, e0.mw, e0.mq); k++; }
  if (split.y) { m.y = k; put_vertex(k, e1.mw, e1.mq); k++; }
  if (split.z) { m.z = k; put_vertex(k, e2.mw, e2.mq); k++; }
  if (sector) {  // outer edge split at m.y: (X, v1, m), (X, m, v2)
    put_sectors(atomicAdd(&counters.work, 2u), tri.x, tri.y, tri.z, m.y, true, 1.0, bnd.y);
  } else if (fan) {
    var apex = q0;  // X has no image point of its own: never drawn, only interpolated from (inner_vertex)
    apex.sky.w = 0.0;
    put_vertex(k, bary_vertex(w0, w1, w2, pierce.xyz), apex);
    atomicAdd(&counters.fans, 1u);
    // area: the barycentric coordinate of X opposite each edge e_j (sector_count)
    let area = pierce.zxy;
    var w = atomicAdd(&counters.work, sector_count(split.x, area.x) + sector_count(split.y, area.y)
                                      + sector_count(split.z, area.z));
    w += put_sectors(w, k, tri.x, tri.y, m.x, split.x, area.x, bnd.x);
    w += put_sectors(w, k, tri.y, tri.z, m.y, split.y, area.y, bnd.y);
    put_sectors(w, k, tri.z, tri.x, m.z, split.z, area.z, bnd.z);
  } else {
    put_children(tri.xyz, m, split, n_split, bnd);
  }
}
