// Compute pass: project n vertices by the order of this pass (after project.wgsl).

@group(2) @binding(0) var<storage, read> info: PassInfo;  // (storage: see project.wgsl, frame)
@group(2) @binding(1) var<storage, read> wverts: array<WVert>;
@group(2) @binding(2) var<storage, read_write> pverts: array<PVert>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  let i = gid.x + gid.y * 65535u * 64u;
  if (i >= info.n) { return; }
  pverts[i] = project_vertex(wverts[i], info.order);
}
