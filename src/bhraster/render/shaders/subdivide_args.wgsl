// The GPU side of the subdivision's level loop (after project.wgsl; one invocation per job): sizes each
// level from the counters the level before it left, so that every level of a frame is recorded in one
// command buffer without the host reading anything back.
//
// `level` runs before level L ≥ 1 of one job: it takes the level's input count n from the counters
// (work entries written by level L − 1, clipped to the list's capacity), decides whether level L may
// refine (its worst case — Plan, per primitive — fits every list) or must be the last one (the level cap,
// or a list too small: drawn coarser but connected), writes the job's PassInfo and the level's indirect
// dispatch arguments (no workgroups once the job is finished), and resets the counters for the level.
// `finish` runs after the last level: the indirect draw and index-pass arguments from the final counts.
// Report gathers what the host needs to size the next frame: a level that had to stop for lack of room
// (limited), counts beyond a list's capacity (overflow: entries dropped), and the room wanted.

// Per job, for the levels after level 0: the worst case per input primitive (new vertices, children,
// drawn entries; subdivision.worst_case), the level cap, the draw kind (KIND_TRI or KIND_LINE), and the
// level from which on a level is the last one: the host's decision for lack of memory in paced frames,
// the last level recorded in a recorded frame.
struct Plan { new_verts: u32, children: u32, drawn: u32, level_cap: u32, kind: u32, stop_level: u32,
              pad0: u32, pad1: u32 };

// Per job and frame: the last level recorded so far, the levels that had input, whether a level stopped
// for lack of room (limited) or counts ran past a capacity (overflow), and the entries wanted.
struct Report { level: u32, levels: u32, limited: u32, overflow: u32, want_verts: u32, want_work: u32,
                want_done: u32, pad: u32 };

// Indirect arguments of one job: the level's dispatch, the draw (non-indexed: vertex count, instances,
// first vertex, first instance), the indexed draw (index count, instances, first index, base vertex,
// first instance) and the index pass' dispatch (triangle_indices.wgsl).
struct Indirect { dispatch: vec4<u32>, draw: vec4<u32>, indexed: array<u32, 5>, pad: array<u32, 3>,
                  index_dispatch: vec4<u32> };

const KIND_LINE: u32 = 0u;
const KIND_TRI: u32 = 1u;

@group(2) @binding(0) var<storage, read_write> info: PassInfo;
@group(2) @binding(1) var<storage, read_write> counters: Counters;
@group(2) @binding(2) var<storage, read> caps: Caps;
@group(2) @binding(3) var<storage, read> plan: Plan;
@group(2) @binding(4) var<storage, read_write> report: Report;
@group(2) @binding(5) var<storage, read_write> indirect: Indirect;

// Workgroups of 64 for n invocations, 2D beyond 65,535 (the shaders take i = gid.x + gid.y·65535·64);
// none for n = 0.
fn groups_for(n: u32) -> vec4<u32> {
  let g = (n + 63u) / 64u;
  if (g <= 65535u) { return vec4<u32>(g, 1u, 1u, 0u); }
  return vec4<u32>(65535u, (g + 65534u) / 65535u, 1u, 0u);
}

// Counts past the lists' capacities (their entries were dropped) are recorded, and clipped.
fn clip_counts() -> vec3<u32> {
  let v = atomicLoad(&counters.verts);
  let w = atomicLoad(&counters.work);
  let d = atomicLoad(&counters.done);
  if (v > caps.verts || w > caps.work || d > caps.done) {
    report.overflow = 1u;
    report.want_verts = max(report.want_verts, v);
    report.want_work = max(report.want_work, w);
    report.want_done = max(report.want_done, d);
  }
  return vec3<u32>(min(v, caps.verts), min(w, caps.work), min(d, caps.done));
}

@compute @workgroup_size(1)
fn level() {
  let c = clip_counts();
  let was_last = info.final_level != LEVEL_CONTINUE;
  let n = select(c.y, 0u, was_last);
  let lvl = report.level + 1u;
  report.level = lvl;
  var last = select(LEVEL_CONTINUE, LEVEL_FINAL_CAP, lvl >= plan.level_cap);
  if (last == LEVEL_CONTINUE && lvl >= plan.stop_level) {  // (a recorded frame that needs more levels: limited)
    last = LEVEL_FINAL_BUDGET;
    if (n > 0u) { report.limited = 1u; }
  }
  let want_v = c.x + plan.new_verts * n;
  let want_d = c.z + plan.drawn * n;
  if (n > 0u && last == LEVEL_CONTINUE
      && (want_v > caps.verts || plan.children * n > caps.work || want_d > caps.done)) {
    last = LEVEL_FINAL_BUDGET;
    report.limited = 1u;
    report.want_verts = max(report.want_verts, want_v);
    report.want_work = max(report.want_work, plan.children * n);
    report.want_done = max(report.want_done, want_d);
  }
  if (n > 0u) { report.levels = lvl + 1u; }
  info.n = n;
  info.final_level = select(last, LEVEL_FINAL_CAP, was_last);
  atomicStore(&counters.verts, c.x);
  atomicStore(&counters.work, 0u);
  atomicStore(&counters.done, c.z);
  indirect.dispatch = select(vec4<u32>(0u, 1u, 1u, 0u), groups_for(n), n > 0u);
}

@compute @workgroup_size(1)
fn finish() {
  let c = clip_counts();
  atomicStore(&counters.verts, c.x);
  atomicStore(&counters.done, c.z);
  if (plan.kind == KIND_TRI) {
    indirect.draw = vec4<u32>(3u * c.z, 1u, 0u, 0u);
  } else {
    indirect.draw = vec4<u32>(6u, c.z, 0u, 0u);
  }
  indirect.indexed = array<u32, 5>(3u * c.z, 1u, 0u, 0u, 0u);
  indirect.index_dispatch = select(vec4<u32>(0u, 1u, 1u, 0u), groups_for(c.z), c.z > 0u);
}
