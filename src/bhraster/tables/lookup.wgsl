// bhraster.tables — per-vertex lookup of the precomputed light-ray tables (one image order).
//
// Inputs: radii p, v of the vertex P and the static viewer V (Schwarzschild radii) and the angle
// φ = ∠P–O–V in radians.  Output: ψ (viewer's sky angle from the direction to the hole), γ (emission
// angle at P from outward radial, static frame), affine length, |dΩ'/dΩ|, time delay t − length.
// Arithmetic: exactly bhraster/tables/interp.py (float32, explicit 8-tap trilinear interpolation
// with mix(a, b, t) = a(1 − t) + b t; no sampler, so no `float32-filterable` feature is needed and
// the 8-bit weight quantisation of filtering hardware is avoided).

struct TableMap {
  psi_size: vec4<f32>,  // (n_p − 1, n_φ − 1, n_v − 1, image order k) of the ψ grid
  aux_size: vec4<f32>,  // (m_p − 1, m_φ − 1, m_v − 1, 0) of the auxiliary grid
  angle: vec4<f32>,     // (c_lin, c0, c1, 0): s(φ) = c_lin x + c0 √x + c1 (1 − √(1 − x)) …, x = φ/π
  angle2: vec4<f32>,    // (a/2π, e/π, 0, 0): … + (a/2π) sin(2πx) − (e/π) sin(πx)
  radial: vec4<f32>,    // (lo, 1/(hi − lo), e/π, 0): x = (ln(2√(r−1)(√(r−1) + √r)) − lo)/(hi − lo),
                        // s(r) = x + (e/π) sin(πx) (grid lines packed towards the horizon)
}

struct RayLookup {
  psi: f32,            // rad
  gamma: f32,          // rad
  length: f32,         // affine length, unit energy at infinity
  magnification: f32,  // |dΩ'/dΩ|
  delay: f32,          // coordinate time minus length
  valid: f32,          // 1 if 1.01 ≤ p, v ≤ 500, else 0
}

const BH_PI: f32 = 3.14159265358979;
const BH_R_MIN: f32 = 1.01;
const BH_R_MAX: f32 = 500.0;

// Radial table coordinate of radius r: ln(4R − 1) rescaled (R the isotropic radius), then graded.
fn bh_radial_coord(m: TableMap, r: f32) -> f32 {
  let q = sqrt(r - 1.0);
  let x = clamp((log(2.0 * q * (q + sqrt(r))) - m.radial.x) * m.radial.y, 0.0, 1.0);
  return clamp(x + m.radial.z * sin(BH_PI * x), 0.0, 1.0);
}

// Angular table coordinate of φ ∈ [0, π] (grid lines packed towards both ends).
fn bh_angle_coord(m: TableMap, phi: f32) -> f32 {
  let x = clamp(phi * (1.0 / BH_PI), 0.0, 1.0);
  let s = m.angle.x * x + m.angle.y * sqrt(x) + m.angle.z * (1.0 - sqrt(1.0 - x));
  return clamp(s + m.angle2.x * sin(2.0 * BH_PI * x) - m.angle2.y * sin(BH_PI * x), 0.0, 1.0);
}

// Trilinear interpolation of a node-centred 3D table at unit coordinates c (x = p, y = φ, z = v);
// size = (n_x − 1, n_y − 1, n_z − 1).
fn bh_trilinear(tex: texture_3d<f32>, size: vec3<f32>, c: vec3<f32>) -> vec4<f32> {
  let f = c * size;
  let i = clamp(floor(f), vec3<f32>(0.0), size - vec3<f32>(1.0));
  let t = f - i;
  let j = vec3<i32>(i);
  let c00 = mix(textureLoad(tex, j, 0), textureLoad(tex, j + vec3<i32>(1, 0, 0), 0), t.x);
  let c10 = mix(textureLoad(tex, j + vec3<i32>(0, 1, 0), 0), textureLoad(tex, j + vec3<i32>(1, 1, 0), 0), t.x);
  let c01 = mix(textureLoad(tex, j + vec3<i32>(0, 0, 1), 0), textureLoad(tex, j + vec3<i32>(1, 0, 1), 0), t.x);
  let c11 = mix(textureLoad(tex, j + vec3<i32>(0, 1, 1), 0), textureLoad(tex, j + vec3<i32>(1, 1, 1), 0), t.x);
  return mix(mix(c00, c10, t.y), mix(c01, c11, t.y), t.z);
}

// Isotropic radius R = (√r + √(r − 1))² / 4 (the optical metric is conformally flat in R).
fn bh_isotropic(r: f32) -> f32 {
  let s = sqrt(r) + sqrt(r - 1.0);
  return s * s * 0.25;
}

// Order 0 next to P = V (|P − V| < 6e-3 min(p, v)): the chord of the conformally flat optical metric
// (index n = (1 + q)³/(1 − q), q = 1/(4R)) bent by its curvature κ = ∇⊥ ln n at the midpoint; the
// tangents at V and P differ from the chord direction by ∓ (D/2) κ.  Returns (ψ, γ, table weight).
// Same arithmetic as tables/coords.py near_coincident().
fn bh_near_coincident(p: f32, phi: f32, v: f32) -> vec3<f32> {
  let rp = bh_isotropic(p);
  let rv = bh_isotropic(v);
  let sh = sin(0.5 * phi);
  let sp = max(sin(phi), 0.0);
  let cp = cos(phi);
  let ap = sqrt(p) + sqrt(p - 1.0);
  let av = sqrt(v) + sqrt(v - 1.0);
  let dsum = 1.0 / (sqrt(p) + sqrt(v)) + 1.0 / (sqrt(p - 1.0) + sqrt(v - 1.0));
  let drr = (p - v) * dsum * (ap + av) * 0.25;          // R_p − R_v without cancellation
  let d = vec2<f32>(drr - 2.0 * rp * sh * sh, rp * sp);  // P_R − V_R, V_R on the +x axis
  let dd = length(d);
  let u = d / dd;
  let mid = vec2<f32>(0.5 * (rp * cp + rv), 0.5 * d.y);
  let mm = length(mid);
  let q = 0.25 / mm;
  let g = -(q / mm) * (3.0 / (1.0 + q) + 1.0 / (1.0 - q)); // d ln n / dR
  let gv = g * mid / mm;
  let k = gv - dot(gv, u) * u;                            // ∇⊥ ln n
  let h = 0.5 * dd;
  let t0 = u - h * k;                                     // tangent at V, towards P
  let e = -(u + h * k);                                   // direction the light leaves P
  let psi = abs(atan2(t0.y, -t0.x));  // unsigned angles in [0, π]
  let gam = abs(atan2(-(cp * e.y - sp * e.x), cp * e.x + sp * e.y));
  let rel = sqrt((p - v) * (p - v) + 4.0 * p * v * sh * sh) / min(p, v);
  let t = clamp((rel - 4e-3) / (6e-3 - 4e-3), 0.0, 1.0);  // coords.py NEAR_LO, NEAR_HI
  return vec3<f32>(psi, gam, t * t * (3.0 - 2.0 * t));
}

// Angular radius ψ_c of the shadow seen by a static observer at radius r (> π/2 inside r = 1.5):
// atan2 of sin ψ_c = (3√3/2)√(1 − 1/r)/r and cos ψ_c = (2r − 3)/(2r)·√(1 + 3/r), both accurate in
// float32 at the photon sphere (asin of the sine would err by 0.02° there).  = coords.py shadow_angle().
fn bh_shadow_angle(r: f32) -> f32 {
  let s = 2.598076211353316 * sqrt(1.0 - 1.0 / r) / r;
  let c = (2.0 * r - 3.0) / (2.0 * r) * sqrt(1.0 + 3.0 / r);
  return atan2(s, c);
}

// The ray of the table's image order from P (radius p) to the viewer (radius v), angle φ apart.
fn ray_lookup(m: TableMap, psi_tex: texture_3d<f32>, aux_tex: texture_3d<f32>,
              p: f32, phi: f32, v: f32) -> RayLookup {
  var out: RayLookup;
  // valid radii, with a float32 ulp of slack (1.01 itself rounds below 1.01 in float32)
  let lo = BH_R_MIN * (1.0 - 1e-6);
  let hi = BH_R_MAX * (1.0 + 1e-6);
  out.valid = select(0.0, 1.0, p >= lo && p <= hi && v >= lo && v <= hi);
  let pc = clamp(p, BH_R_MIN, BH_R_MAX);
  let vc = clamp(v, BH_R_MIN, BH_R_MAX);
  let c = vec3<f32>(bh_radial_coord(m, pc), bh_angle_coord(m, phi), bh_radial_coord(m, vc));
  let psi_res = bh_trilinear(psi_tex, m.psi_size.xyz, c).x;
  let aux = bh_trilinear(aux_tex, m.aux_size.xyz, c);
  let x = phi * (1.0 / BH_PI);
  var w = 1.0 - x;  // zeros of w(φ) sit on the Einstein rings of this order
  if (m.psi_size.w < 0.5) {
    // order 0: residuals against the isotropic chord P–V (carries the P = V discontinuity)
    let rp = bh_isotropic(pc);
    let rv = bh_isotropic(vc);
    let sp = max(sin(phi), 0.0);
    let cp = cos(phi);
    let sh = sin(0.5 * phi);
    let de = sqrt((pc - vc) * (pc - vc) + 4.0 * pc * vc * sh * sh);
    let dr = sqrt((rp - rv) * (rp - rv) + 4.0 * rp * rv * sh * sh);
    out.psi = psi_res + atan2(rp * sp, rv - rp * cp);
    out.gamma = aux.x + atan2(rv * sp, rv * cp - rp);
    out.length = aux.y * dr;
    out.magnification = exp(aux.z) * ((de / dr) * (de / dr)) / w;
    let near = bh_near_coincident(pc, phi, vc);
    if (near.z < 1.0) {
      out.psi = mix(near.x, out.psi, near.z);
      out.gamma = mix(near.y, out.gamma, near.z);
    }
  } else {
    // orders ≥ 1: residual against the shadow's edge ψ_c(v) (seen from V) and π − ψ_c(p) (from P)
    w = w * x;
    out.psi = psi_res + bh_shadow_angle(vc);
    out.gamma = aux.x + (BH_PI - bh_shadow_angle(pc));
    out.length = aux.y + (pc + vc);
    let sh = sin(0.5 * phi);
    let de = sqrt((pc - vc) * (pc - vc) + 4.0 * pc * vc * sh * sh);
    let q = de / (pc * vc);
    out.magnification = exp(aux.z) * (q * q) / w;
  }
  out.delay = out.length * aux.w;
  return out;
}
