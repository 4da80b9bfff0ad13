"""Table coordinates: the map (p, φ, v) → [0, 1]³ of every image order, and the smooth residuals
that the tables hold instead of the raw ray quantities.

Why these choices (measured with `bhraster tables report`; figures in docs/tables.md):

* Radii enter through x(r) = ln(4R(r) − 1) rescaled to [0, 1], where R = (√r + √(r − 1))²/4 is the
  isotropic radius, in which the optical metric is conformally flat: the grid crowds towards the horizon,
  where everything bends fastest, and is logarithmic far away; s = x + (e/π) sin πx grades it
  further per order (RadialMap).
* The angle enters through s(φ) (AngleMap, x = φ/π): x + (a/2π) sin 2πx − (e/π) sin πx packs grid
  lines towards φ = 0 and φ = π (the P = V corner and the Einstein ring); the square-root terms
  c_0·√x + c_1·(1 − √(1 − x)) pack harder but bend functions that are linear in φ.
* ψ itself jumps at P = V (from 0° or 180° to ~90° within |p − v|).  Order 0 therefore stores
  ψ − ψ_R, where ψ_R is the chord angle of the optical metric, which carries the jump; likewise
  γ − γ_R.  The spatial metric is conformally flat in isotropic coordinates, so near P = V the
  affine length and the angular-diameter distance are proportional to the isotropic chord D_R
  whatever the direction: order 0 stores length/D_R and ln(μ D_R²/D_E²·w(φ)), with D_E the
  Euclidean chord and w(φ) vanishing where Einstein rings make μ infinite.  Orders ≥ 1 hug the
  shadow's edge and store ψ − ψ_c(v), length − (p + v) and ln(μ w(φ)).  Time is stored as t/length − 1 (→ dt/dλ − 1 at P = V).

Every function takes numpy arrays and a dtype, so `solve --method table` evaluates exactly the
formulas that lookup.wgsl evaluates on the GPU, in float32.
"""

from dataclasses import dataclass

import numpy as np

from .. import R_MAX, R_MIN


def isotropic_radius(r):
    """R(r) = (√r + √(r − 1))² / 4: isotropic radius, r = R (1 + 1/(4R))² (r > 1)."""
    return (np.sqrt(r) + np.sqrt(r - 1)) ** 2 * 0.25


def _log_rm1(r):
    """ln(4R − 1) with 4R − 1 = 2√(r − 1)(√(r − 1) + √r), free of cancellation near the horizon."""
    q = np.sqrt(r - 1)
    return np.log(2 * q * (q + np.sqrt(r)))


RADIAL_LO = float(_log_rm1(np.float64(R_MIN)))
RADIAL_HI = float(_log_rm1(np.float64(R_MAX)))


@dataclass(frozen=True)
class AngleMap:
    """s(φ) = c_lin x + c0 √x + c1 (1 − √(1 − x)) + a sin(2πx)/(2π) − e sin(πx)/π, x = φ/π.

    c_lin = 1 − c0 − c1.  The analytic terms grade the grid without spoiling functions that are
    linear in φ at the ends (a: denser at both ends, e: denser towards φ = π); the square roots give
    a much stronger packing at the ends, for structure that does need it.
    """

    c0: float
    c1: float
    a: float = 0.0
    e: float = 0.0

    def forward(self, phi, dtype=np.float64):
        x = np.clip(np.asarray(phi, dtype=dtype) * dtype(1.0 / np.pi), 0, 1).astype(dtype)
        one = dtype(1.0)
        clin = dtype(1.0 - self.c0 - self.c1)
        s = clin * x + dtype(self.c0) * np.sqrt(x) + dtype(self.c1) * (one - np.sqrt(one - x))
        s = s + dtype(self.a / (2 * np.pi)) * np.sin(dtype(2 * np.pi) * x) \
            - dtype(self.e / np.pi) * np.sin(dtype(np.pi) * x)
        return s.astype(dtype)

    def inverse(self, s):
        """φ(s) by bisection (float64), for placing grid nodes."""
        s = np.asarray(s, dtype=np.float64)
        lo = np.zeros_like(s)
        hi = np.full_like(s, np.pi)
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            below = self.forward(mid) < s
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
        return 0.5 * (lo + hi)


def radial_forward(r, dtype=np.float64):
    """x(r) ∈ [0, 1] for r ∈ [R_MIN, R_MAX]."""
    r = np.asarray(r, dtype=dtype)
    one = dtype(1.0)
    q = np.sqrt(r - one)
    lr = np.log(dtype(2.0) * q * (q + np.sqrt(r)))
    return ((lr - dtype(RADIAL_LO)) * dtype(1.0 / (RADIAL_HI - RADIAL_LO))).astype(dtype)


@dataclass(frozen=True)
class RadialMap:
    """s(r) = x + (e/π) sin(πx), x = radial_forward(r): e > 0 packs grid lines towards the horizon
    (density 1 + e there, 1 − e at r = 500), where a viewer's sky changes fastest."""

    e: float = 0.0

    def forward(self, r, dtype=np.float64):
        x = np.clip(radial_forward(r, dtype), dtype(0), dtype(1))
        if self.e == 0.0:
            return x
        return (x + dtype(self.e / np.pi) * np.sin(dtype(np.pi) * x)).astype(dtype)

    def inverse(self, s):
        """r(s), float64, by bisection in x."""
        s = np.asarray(s, dtype=np.float64)
        lo = np.zeros_like(s)
        hi = np.ones_like(s)
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            below = mid + (self.e / np.pi) * np.sin(np.pi * mid) < s
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
        return radial_inverse(0.5 * (lo + hi))


def radial_inverse(x):
    """r(x), float64: 4R − 1 = Q = e^{x'}, r = (Q + 2)² / (4(Q + 1))."""
    big_r = 1.0 + np.exp(RADIAL_LO + np.asarray(x, dtype=np.float64) * (RADIAL_HI - RADIAL_LO))
    return (big_r + 1.0) ** 2 / (4.0 * big_r)


def _chord_terms(p, phi, v, dtype):
    """Isotropic radii R_p, R_v and sin φ, cos φ of the chord P–V, in dtype."""
    p = np.asarray(p, dtype=dtype)
    v = np.asarray(v, dtype=dtype)
    phi = np.asarray(phi, dtype=dtype)
    rp = isotropic_radius(p).astype(dtype)
    rv = isotropic_radius(v).astype(dtype)
    sp = np.maximum(np.sin(phi), dtype(0.0))  # sin(π) rounds below 0 in float32
    return rp, rv, sp, np.cos(phi)


def chord_angles(p, phi, v, dtype=np.float64):
    """(ψ_R, γ_R): angles at V and at P of the straight chord P–V in the optical metric's
    isotropic coordinates (exact for a flat optical metric; carries the P = V jump)."""
    rp, rv, sp, cp = _chord_terms(p, phi, v, dtype)
    psi_r = np.arctan2(rp * sp, rv - rp * cp)
    gam_r = np.arctan2(rv * sp, rv * cp - rp)
    return psi_r.astype(dtype), gam_r.astype(dtype)


def chord_psi(p, phi, v, dtype=np.float64):
    """ψ_R alone, the first of chord_angles (the ψ tables need no γ_R)."""
    rp, rv, sp, cp = _chord_terms(p, phi, v, dtype)
    return np.arctan2(rp * sp, rv - rp * cp).astype(dtype)


def chord_lengths(p, phi, v, dtype=np.float64):
    """(D_E, D_R): Euclidean |P − V| and the same chord in isotropic coordinates."""
    p = np.asarray(p, dtype=dtype)
    v = np.asarray(v, dtype=dtype)
    sh = np.sin(dtype(0.5) * np.asarray(phi, dtype=dtype))
    rp = isotropic_radius(p).astype(dtype)
    rv = isotropic_radius(v).astype(dtype)
    de = np.sqrt((p - v) * (p - v) + dtype(4.0) * p * v * sh * sh)
    dr = np.sqrt((rp - rv) * (rp - rv) + dtype(4.0) * rp * rv * sh * sh)
    return de.astype(dtype), dr.astype(dtype)


B_CRIT = 1.5 * np.sqrt(3.0)


def shadow_angle(v, dtype=np.float64):
    """ψ_c(v): angular radius of the shadow seen by a static viewer at v (> 90° inside the photon
    sphere), as atan2(sin ψ_c, cos ψ_c) with sin ψ_c = (3√3/2)√(1 − 1/v)/v and
    cos ψ_c = (2v − 3)/(2v)·√(1 + 3/v), the factorised 1 − sin² ψ_c = (27/4)(1/v − 2/3)²(1/v + 1/3).

    Both factors stay accurate in float32 at v = 1.5, where sin ψ_c → 1: arcsin(sin ψ_c) there
    would turn one float32 rounding of the sine (6e-8) into √(2·6e-8) rad = 0.02°.
    """
    v = np.asarray(v, dtype=dtype)
    one = dtype(1.0)
    s = dtype(B_CRIT) * np.sqrt(one - one / v) / v
    c = (dtype(2.0) * v - dtype(3.0)) / (dtype(2.0) * v) * np.sqrt(one + dtype(3.0) / v)
    return np.arctan2(s, c).astype(dtype)


def ring_weight(phi, order, dtype=np.float64):
    """w(φ) with zeros where image order k forms an Einstein ring: k = 0: (π − φ)/π; k ≥ 1: also φ/π."""
    x = np.asarray(phi, dtype=dtype) * dtype(1.0 / np.pi)
    w = dtype(1.0) - x
    if order >= 1:
        w = w * x
    return w.astype(dtype)


#: Order 0 switches from the table to the local bent-chord formula when |P − V| < NEAR·min(p, v),
#: blended smoothly over NEAR_LO … NEAR_HI (measured on the default tables: the formula errs by
#: < 1.7e-3° below 5e-3 and 2.6e-3° below 6e-3, growing as ~D^2.3; the table by 4.9e-3° at 4e-3 …
#: 5e-3, 4.4e-3° at 5e-3 … 6e-3, and up to 1.7° next to P = V).  Same numbers in lookup.wgsl.
NEAR_LO = 4e-3
NEAR_HI = 6e-3


def near_coincident(p, phi, v, dtype=np.float64):
    """(ψ, γ, blend weight of the table) for P close to V, order 0.

    The optical metric is conformally flat in isotropic coordinates with index
    n(R) = (1 + q)³/(1 − q), q = 1/(4R); over a short chord a ray bends with curvature
    κ = ∇⊥ ln n, so its tangents at V and at P differ from the chord direction d by ∓ (D/2) κ
    (κ taken at the chord's midpoint).  Accurate to O(D²); the table takes over farther out.
    """
    p = np.asarray(p, dtype=dtype)
    v = np.asarray(v, dtype=dtype)
    phi = np.asarray(phi, dtype=dtype)
    one = dtype(1.0)
    rp = isotropic_radius(p).astype(dtype)
    rv = isotropic_radius(v).astype(dtype)
    sh = np.sin(dtype(0.5) * phi)
    sp = np.maximum(np.sin(phi), dtype(0.0))
    cp = np.cos(phi)
    # R_p − R_v without cancellation: (A_p − A_v)(A_p + A_v)/4, A = √r + √(r − 1)
    ap = np.sqrt(p) + np.sqrt(p - one)
    av = np.sqrt(v) + np.sqrt(v - one)
    dsum = one / (np.sqrt(p) + np.sqrt(v)) + one / (np.sqrt(p - one) + np.sqrt(v - one))
    drr = (p - v) * dsum * (ap + av) * dtype(0.25)
    dx = drr - dtype(2.0) * rp * sh * sh  # P_R − V_R in the plane, V_R on the +x axis
    dy = rp * sp
    dd = np.sqrt(dx * dx + dy * dy)
    with np.errstate(invalid="ignore", divide="ignore"):
        ux, uy = dx / dd, dy / dd
        mx = dtype(0.5) * (rp * cp + rv)
        my = dtype(0.5) * dy
        mm = np.sqrt(mx * mx + my * my)
        q = dtype(0.25) / mm
        g = -(q / mm) * (dtype(3.0) / (one + q) + one / (one - q))  # d ln n / dR < 0
        gx, gy = g * mx / mm, g * my / mm
        gd = gx * ux + gy * uy
        kx, ky = gx - gd * ux, gy - gd * uy  # κ = ∇⊥ ln n (towards the hole)
        h = dtype(0.5) * dd
        # unsigned angles in [0, π] (the bending may carry a direction across the axis O–V)
        psi = np.abs(np.arctan2(uy - h * ky, -(ux - h * kx)))
        ex, ey = -(ux + h * kx), -(uy + h * ky)  # direction the light leaves P
        gam = np.abs(np.arctan2(-(cp * ey - sp * ex), cp * ex + sp * ey))
        rel = np.sqrt((p - v) * (p - v) + dtype(4.0) * p * v * sh * sh) / np.minimum(p, v)
        t = np.clip((rel - dtype(NEAR_LO)) / dtype(NEAR_HI - NEAR_LO), dtype(0.0), one)
    return psi.astype(dtype), gam.astype(dtype), (t * t * (dtype(3.0) - dtype(2.0) * t)).astype(dtype)
