"""Null geodesics of the Schwarzschild metric in the orbital plane (units: Schwarzschild radius = 1).

With u = 1/r and impact parameter b = L/E, a light ray obeys (du/dφ)² = G(u) = u³ − u² + c with
c = 1/b².  Everything here is expressed through the three roots of G:

* b > b_c = 3√3/2 (c < 4/27): three real roots u0 < 0 < u1 < 2/3 < u2; a ray lives either in
  "region I" (0 < u ≤ u1, outside the photon sphere, periapsis at u1) or in "region II"
  (u ≥ u2, inside it, apoapsis at u2).
* b < b_c: one real root u0 < −1/3 and a complex pair m ± i n; the ray crosses the photon sphere.

The azimuth swept between two radii is an incomplete elliptic integral of the first kind
(Byrd & Friedman 233.00, 236.00, 239.00), evaluated with Carlson's R_F.  The affine length, the
coordinate time and the second-kind integral ∫ u du/√G (needed for the magnification) are computed
by Gauss–Legendre quadrature in a variable that makes every integrand smooth: the Jacobi amplitude
θ, stretched by ϑ = k' sinh τ around θ = π/2 where near-critical rays wind around the photon sphere.
"""

import math

import numba as nb
import numpy as np

from .carlson import ell_f, ell_k

B_CRIT = 1.5 * math.sqrt(3.0)  # critical impact parameter 3√3/2
REGION_I = 0  # three real roots, u ≤ u1 (outside the photon sphere)
REGION_II = 1  # three real roots, u ≥ u2 (inside the photon sphere)
REGION_C = 2  # one real root, complex pair (b < b_c)

_GL_N = 8
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_GL_N)
_PANEL_TAU = 0.85  # panel length in τ; 8 nodes per panel give ~1e-13 relative


@nb.njit(cache=True)
def cubic_roots(b, delta):
    """Roots of G(u) = u³ − u² + 1/b² for impact parameter b, given δ = b − b_c accurately.

    Returns (region_kind, u0, u1, u2, m, n): for δ > 0 three real roots u0 < u1 < u2 (m = n = 0);
    for δ < 0 the real root u0 and the complex pair m ± i n (u1 = u2 = m).  Trigonometric and
    hyperbolic forms are used with χ computed from δ, so the roots stay accurate near b_c.
    """
    if delta > 0.0:
        half = math.atan2(math.sqrt(delta * (b + B_CRIT)), B_CRIT)  # χ/2, cos(χ/2) = b_c / b
        t = 2.0 * half / 3.0
        u0 = 1.0 / 3.0 - (2.0 / 3.0) * math.cos(t)
        u1 = 1.0 / 3.0 + (2.0 / 3.0) * math.cos(math.pi / 3.0 + t)
        u2 = 1.0 / 3.0 + (2.0 / 3.0) * math.cos(math.pi / 3.0 - t)
        c = 1.0 / (b * b)
        # one Newton polish of the small root (weak field: it is the periapsis 1/r_min)
        g = u1 * u1 * (u1 - 1.0) + c
        dg = u1 * (3.0 * u1 - 2.0)
        if dg != 0.0:
            u1 -= g / dg
        return 0, u0, u1, u2, 0.0, 0.0
    else:
        xh = 2.0 * math.asinh(math.sqrt(-delta * (b + B_CRIT)) / b) / 3.0  # χ'/3
        ch = math.cosh(xh)
        u0 = 1.0 / 3.0 - (2.0 / 3.0) * ch
        m = 1.0 / 3.0 + ch / 3.0
        n = math.sinh(xh) / math.sqrt(3.0)
        return 1, u0, m, m, m, n


@nb.njit(cache=True)
def real_modulus(b, delta):
    """(g, k², k'²) of the three-real-root case: g = 2/√(u2−u0), k² = (u1−u0)/(u2−u0)."""
    half = math.atan2(math.sqrt(delta * (b + B_CRIT)), B_CRIT)
    t = 2.0 * half / 3.0
    s3 = 2.0 / math.sqrt(3.0)
    d21 = s3 * math.sin(t)  # u2 − u1
    d10 = s3 * math.cos(math.pi / 6.0 + t)  # u1 − u0
    d20 = s3 * math.cos(math.pi / 6.0 - t)  # u2 − u0
    return 2.0 / math.sqrt(d20), d10 / d20, d21 / d20, d21, d10, d20


@nb.njit(cache=True)
def complex_modulus(u0):
    """(g, k², k'², A) of the complex-root case: A² = (m−u0)² + n² = u0(3u0 − 2), g = 1/√A."""
    a = math.sqrt(u0 * (3.0 * u0 - 2.0))
    q = (1.0 - 3.0 * u0) / (4.0 * a)
    k2 = 0.5 + q
    kp2 = 0.5 - q
    if kp2 < 0.0:
        kp2 = 0.0
    return 1.0 / math.sqrt(a), k2, kp2, a


@nb.njit(cache=True)
def amp_region1(u, u0, u1, d10):
    """(sin θ, cos θ) of the Jacobi amplitude in region I: sin²θ = (u − u0)/(u1 − u0)."""
    s2 = (u - u0) / d10
    c2 = (u1 - u) / d10
    if c2 < 0.0:
        c2 = 0.0
    if s2 > 1.0:
        s2 = 1.0
    return math.sqrt(s2), math.sqrt(c2)


@nb.njit(cache=True)
def amp_region2(u, u1, u2, d21):
    """(sin θ, cos θ) in region II: sin²θ = (u − u2)/(u − u1), cos²θ = (u2 − u1)/(u − u1)."""
    s2 = (u - u2) / (u - u1)
    c2 = d21 / (u - u1)
    if s2 < 0.0:
        s2 = 0.0
    if c2 > 1.0:
        c2 = 1.0
    return math.sqrt(s2), math.sqrt(c2)


@nb.njit(cache=True)
def f_complex(u, u0, a, k2, kp2, kk):
    """F(θ, k) in the complex case, cos θ = (A − w)/(A + w), w = u − u0, θ ∈ [0, π)."""
    w = u - u0
    ct = (a - w) / (a + w)
    st = 2.0 * math.sqrt(a * w) / (a + w)
    if ct >= 0.0:
        return ell_f(st, ct, k2, kp2)
    return 2.0 * kk - ell_f(st, -ct, k2, kp2)


@nb.njit(cache=True)
def gauss_legendre_nodes():
    return _GL_X, _GL_W


# --------------------------------------------------------------------------------------------
# Configuration of the rays joining two radii, and the azimuth they sweep.
# --------------------------------------------------------------------------------------------
CASE_STRADDLE = 0  # the photon sphere lies between P and V: direct rays only, b ∈ [0, b_c)
CASE_OUTSIDE = 1  # p, v ≥ 1.5: direct rays b ∈ [0, b_t], then rays through a periapsis
CASE_INSIDE = 2  # p, v < 1.5: direct rays b ∈ [0, b_t], then rays through an apoapsis
LEG_DIRECT = 0
LEG_PERI = 1
LEG_APO = 2


@nb.njit(cache=True)
def ray_case(up, uv):
    """(case, b_t, junction) for endpoints u_p = 1/p, u_v = 1/v.

    b_t is the impact parameter at which the direct rays turn into rays with a turning point: the
    turning point then sits at the "junction" endpoint (0: at P, 1: at V): the smaller radius when
    both lie outside the photon sphere, the larger when both lie inside.
    """
    outp = up <= 2.0 / 3.0
    outv = uv <= 2.0 / 3.0
    if outp != outv:
        return CASE_STRADDLE, B_CRIT, -1
    if outp:
        uj = max(up, uv)
        case = CASE_OUTSIDE
        junction = 0 if up >= uv else 1
    else:
        uj = min(up, uv)
        case = CASE_INSIDE
        junction = 0 if up <= uv else 1
    bt = 1.0 / (uj * math.sqrt(1.0 - uj))
    if bt < B_CRIT:
        bt = B_CRIT
    return case, bt, junction


@nb.njit(cache=True)
def sweep(b, delta, leg, case, up, uv):
    """Azimuth swept by the ray of impact parameter b (δ = b − b_c) between u_p and u_v."""
    if b <= 0.0:
        return 0.0
    if delta < 0.0:  # complex pair: direct rays only
        _, u0, m, _, _, n = cubic_roots(b, delta)
        g, k2, kp2, a = complex_modulus(u0)
        kk = ell_k(kp2)
        return g * abs(f_complex(up, u0, a, k2, kp2, kk) - f_complex(uv, u0, a, k2, kp2, kk))
    _, u0, u1, u2, _, _ = cubic_roots(b, delta)
    g, k2, kp2, d21, d10, d20 = real_modulus(b, delta)
    if case == CASE_OUTSIDE:  # region I (rounding may put an endpoint a hair beyond u1)
        sp, cp = amp_region1(up, u0, u1, d10)
        sv, cv = amp_region1(uv, u0, u1, d10)
        fp = ell_f(sp, cp, k2, kp2)
        fv = ell_f(sv, cv, k2, kp2)
        if leg == LEG_PERI:
            return g * (2.0 * ell_k(kp2) - fp - fv)
        return g * abs(fp - fv)
    sp, cp = amp_region2(up, u1, u2, d21)
    sv, cv = amp_region2(uv, u1, u2, d21)
    fp = ell_f(sp, cp, k2, kp2)
    fv = ell_f(sv, cv, k2, kp2)
    if leg == LEG_APO:
        return g * (fp + fv)
    return g * abs(fp - fv)
