// Curved rays: the precomputed table of this pass's image order (group 1, bound once per order),
// read by tables/lookup.wgsl's ray_lookup (explicit fp32 8-tap trilinear interpolation, textureLoad only:
// hardware filtering would quantise the weights to 8 bits, see docs/tables.md).

// (read-only storage, not uniform: lavapipe recompiles a shader whenever uniform values that steer its
// branches change, here at every switch between image orders)
@group(1) @binding(0) var<storage, read> table_map: TableMap;
@group(1) @binding(1) var psi_tex: texture_3d<f32>;
@group(1) @binding(2) var aux_tex: texture_3d<f32>;

// p = |P|, v = |V| (units of a), phi = angle P–O–V (radians) -> psi, gamma (radians), length, magnification.
fn rays(p: f32, phi: f32, v: f32) -> RayLookup {
  return ray_lookup(table_map, psi_tex, aux_tex, p, phi, v);
}

// Frequency ratio nu_V / nu_P for a static emitter at r = p and a static viewer at r = v:
// f = sqrt((1 − 1/p) / (1 − 1/v)) (gravitational shift only).
fn redshift(p: f32, v: f32) -> f32 { return sqrt(max(1.0 - 1.0 / p, 0.0) / (1.0 - 1.0 / v)); }
