// Straight rays (flat space, --flat): the RayLookup of the triangle O–V–P.
// Same struct as tables/lookup.wgsl so that project.wgsl is shared by both modes.

struct RayLookup { psi: f32, gamma: f32, length: f32, magnification: f32, delay: f32, valid: f32 };

// p = |P|, v = |V| (units of a), phi = angle P–O–V (radians), order ignored (flat space has one image).
// psi: angle at V between V→O and V→P; gamma = phi + psi: angle at P between the outward radial and
// the direction P→V; length = |P − V| = coordinate time (delay 0).
fn rays(p: f32, phi: f32, v: f32) -> RayLookup {
  let psi = atan2(p * sin(phi), v - p * cos(phi));
  let l = sqrt(max(p * p + v * v - 2.0 * p * v * cos(phi), 0.0));
  return RayLookup(psi, phi + psi, l, 1.0, 0.0, 1.0);
}

// Frequency ratio nu_V / nu_P: no gravitational shift in flat space.
fn redshift(p: f32, v: f32) -> f32 { return 1.0; }
