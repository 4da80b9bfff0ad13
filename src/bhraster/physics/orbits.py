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


@nb.njit(cache=True, error_model="numpy")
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
        # one Newton polish of the small root (weak field: it is the periapsis 1/r_min); not near
        # the double root at 2/3, where G' vanishes
        g = u1 * u1 * (u1 - 1.0) + c
        dg = u1 * (3.0 * u1 - 2.0)
        if abs(3.0 * u1 - 2.0) > 0.3:
            u1 -= g / dg
        return 0, u0, u1, u2, 0.0, 0.0
    else:
        xh = 2.0 * math.asinh(math.sqrt(-delta * (b + B_CRIT)) / b) / 3.0  # χ'/3
        ch = math.cosh(xh)
        u0 = 1.0 / 3.0 - (2.0 / 3.0) * ch
        m = 1.0 / 3.0 + ch / 3.0
        n = math.sinh(xh) / math.sqrt(3.0)
        return 1, u0, m, m, m, n


@nb.njit(cache=True, error_model="numpy")
def photon_sphere_offset(b, delta):
    """u1 − 2/3 (three real roots) or u0 + 1/3 (complex pair), free of cancellation near b_c."""
    if delta > 0.0:
        t = 2.0 * math.atan2(math.sqrt(delta * (b + B_CRIT)), B_CRIT) / 3.0
        return -(4.0 / 3.0) * math.sin(math.pi / 3.0 + 0.5 * t) * math.sin(0.5 * t)
    xh = 2.0 * math.asinh(math.sqrt(-delta * (b + B_CRIT)) / b) / 3.0
    sh = math.sinh(0.5 * xh)
    return -(4.0 / 3.0) * sh * sh


@nb.njit(cache=True, error_model="numpy")
def real_modulus(b, delta):
    """(g, k², k'²) of the three-real-root case: g = 2/√(u2−u0), k² = (u1−u0)/(u2−u0)."""
    half = math.atan2(math.sqrt(delta * (b + B_CRIT)), B_CRIT)
    t = 2.0 * half / 3.0
    s3 = 2.0 / math.sqrt(3.0)
    d21 = s3 * math.sin(t)  # u2 − u1
    d10 = s3 * math.cos(math.pi / 6.0 + t)  # u1 − u0
    d20 = s3 * math.cos(math.pi / 6.0 - t)  # u2 − u0
    return 2.0 / math.sqrt(d20), d10 / d20, d21 / d20, d21, d10, d20


@nb.njit(cache=True, error_model="numpy")
def complex_modulus(b, delta):
    """(g, k², k'², A, u0) of the complex-root case (δ = b − b_c < 0).

    A² = (m − u0)² + n² = u0(3u0 − 2), g = 1/√A, k² = ½ + (1 − 3u0)/(4A).  k'² is formed without
    cancellation, k'² = (3u0 + 1)(u0 − 1)/(4A(2A + 1 − 3u0)) with 3u0 + 1 = −4 sinh²(χ'/6), so it
    stays accurate for rays just below the critical impact parameter.
    """
    xh = 2.0 * math.asinh(math.sqrt(-delta * (b + B_CRIT)) / b) / 3.0  # χ'/3
    sh = math.sinh(0.5 * xh)
    u0 = 1.0 / 3.0 - (2.0 / 3.0) * math.cosh(xh)
    a = math.sqrt(u0 * (3.0 * u0 - 2.0))
    kp2 = (4.0 * sh * sh) * (1.0 - u0) / (4.0 * a * (2.0 * a + 1.0 - 3.0 * u0))
    k2 = 1.0 - kp2
    return 1.0 / math.sqrt(a), k2, kp2, a, u0


@nb.njit(cache=True, error_model="numpy")
def amp_region1(gap, d10):
    """(sin θ, cos θ) of the Jacobi amplitude in region I from gap = u1 − u ≥ 0:
    sin²θ = (u − u0)/(u1 − u0) = 1 − gap/d10, cos²θ = gap/d10."""
    c2 = min(max(gap / d10, 0.0), 1.0)
    return math.sqrt(1.0 - c2), math.sqrt(c2)


@nb.njit(cache=True, error_model="numpy")
def amp_region2(gap, d21):
    """(sin θ, cos θ) in region II from gap = u − u2 ≥ 0: sin²θ = gap/(gap + d21)."""
    gap = max(gap, 0.0)
    return math.sqrt(gap / (gap + d21)), math.sqrt(d21 / (gap + d21))


@nb.njit(cache=True, error_model="numpy")
def turning_gap(uj, gj, outside):
    """Distance in u from the endpoint u_j to the nearby turning point, given G(u_j) = g_j ≥ 0
    accurately: the small root t of G(u_j ± t) = 0 (+: periapsis above u_j in region I;
    −: apoapsis below u_j in region II), from the stable quadratic formula and two Newton steps
    on the exact cubic.  Returns −1 when that is ill-conditioned (the other root is near too,
    i.e. next to the photon sphere) or no turning point is near."""
    g1 = uj * (3.0 * uj - 2.0)
    g2 = 3.0 * uj - 1.0
    sg = -1.0 if outside else 1.0
    a1 = -sg * g1
    a3 = -sg
    disc = a1 * a1 - 4.0 * g2 * gj
    if a1 >= 0.0 or disc < 0.25 * a1 * a1:
        return -1.0
    t = 2.0 * gj / (-a1 + math.sqrt(disc))
    for _ in range(2):
        h = gj + t * (a1 + t * (g2 + t * a3))
        dh = a1 + t * (2.0 * g2 + 3.0 * t * a3)
        if dh != 0.0:
            t -= h / dh
    return t


@nb.njit(cache=True, error_model="numpy")
def endpoint_gaps(b, delta, outside, up, uv, junction, cj2):
    """(gap_p, gap_v): distances in u from P and V to the turning point (u1 outside the photon
    sphere, u2 inside).  Written as differences of offsets from the photon sphere,
    (u_t − 2/3) − (u − 2/3), each free of cancellation; when the turning point sits next to an end
    point far from the photon sphere (P ≈ V, or the ray grazing its own end), the junction's gap
    comes instead from cj2 = 1 − (b/b_t)² = b² G(u_j), known accurately from the root parameter."""
    e1 = photon_sphere_offset(b, delta)  # u1 − 2/3
    if outside:
        et = e1
        sg = 1.0
    else:
        s3 = 2.0 / math.sqrt(3.0)
        t3 = 2.0 * math.atan2(math.sqrt(delta * (b + B_CRIT)), B_CRIT) / 3.0
        et = e1 + s3 * math.sin(t3)  # u2 − 2/3 = (u1 − 2/3) + (u2 − u1)
        sg = -1.0
    ep = (3.0 * up - 2.0) / 3.0  # u_p − 2/3 (u = 1/r exactly as given)
    ev = (3.0 * uv - 2.0) / 3.0
    gp = sg * (et - ep)
    gv = sg * (et - ev)
    if junction >= 0:
        uj = up if junction == 0 else uv
        t = turning_gap(uj, cj2 / (b * b), outside)
        if t >= 0.0 and t < 1e-2:
            if junction == 0:
                gp = t
                gv = t + sg * (up - uv)
            else:
                gv = t
                gp = t + sg * (uv - up)
    return max(gp, 0.0), max(gv, 0.0)


@nb.njit(cache=True, error_model="numpy")
def f_complex(u, u0, a, k2, kp2, kk):
    """F(θ, k) in the complex case, cos θ = (A − w)/(A + w), w = u − u0, θ ∈ [0, π)."""
    w = u - u0
    ct = (a - w) / (a + w)
    st = 2.0 * math.sqrt(a * w) / (a + w)
    if ct >= 0.0:
        return ell_f(st, ct, k2, kp2)
    return 2.0 * kk - ell_f(st, -ct, k2, kp2)


@nb.njit(cache=True, error_model="numpy")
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


@nb.njit(cache=True, error_model="numpy")
def ray_case(up, uv):
    """(case, b_t, junction, b_t − b_c) for endpoints u_p = 1/p, u_v = 1/v.

    b_t is the impact parameter at which the direct rays turn into rays with a turning point: the
    turning point then sits at the "junction" endpoint (0: at P, 1: at V): the smaller radius when
    both lie outside the photon sphere, the larger when both lie inside.
    """
    outp = up <= 2.0 / 3.0
    outv = uv <= 2.0 / 3.0
    if outp != outv:
        return CASE_STRADDLE, B_CRIT, -1, 0.0
    if outp:
        uj = max(up, uv)
        case = CASE_OUTSIDE
        junction = 0 if up >= uv else 1
    else:
        uj = min(up, uv)
        case = CASE_INSIDE
        junction = 0 if up <= uv else 1
    bt = 1.0 / (uj * math.sqrt(1.0 - uj))
    # b_t − b_c without cancellation: b_t² − b_c² = (2r − 3)²(r + 3)/(4(r − 1)), r = 1/u_j
    rj = 1.0 / uj
    dbt = (2.0 * rj - 3.0) ** 2 * (rj + 3.0) / (4.0 * (rj - 1.0) * (bt + B_CRIT))
    return case, B_CRIT + dbt, junction, dbt


@nb.njit(cache=True, error_model="numpy")
def sweep(b, delta, leg, case, up, uv, junction, cj2):
    """Azimuth swept by the ray of impact parameter b (δ = b − b_c) between u_p and u_v.

    junction, cj2: see endpoint_gaps (junction = −1 when unknown)."""
    if b <= 0.0:
        return 0.0
    if delta < 0.0:  # complex pair: direct rays only
        g, k2, kp2, a, u0 = complex_modulus(b, delta)
        kk = ell_k(kp2)
        return g * abs(f_complex(up, u0, a, k2, kp2, kk) - f_complex(uv, u0, a, k2, kp2, kk))
    _, u0, u1, u2, _, _ = cubic_roots(b, delta)
    g, k2, kp2, d21, d10, d20 = real_modulus(b, delta)
    if case == CASE_OUTSIDE:  # region I
        gp, gv = endpoint_gaps(b, delta, True, up, uv, junction, cj2)
        sp, cp = amp_region1(gp, d10)
        sv, cv = amp_region1(gv, d10)
        fp = ell_f(sp, cp, k2, kp2)
        fv = ell_f(sv, cv, k2, kp2)
        if leg == LEG_PERI:
            return g * (2.0 * ell_k(kp2) - fp - fv)
        return g * abs(fp - fv)
    gp, gv = endpoint_gaps(b, delta, False, up, uv, junction, cj2)
    sp, cp = amp_region2(gp, d21)
    sv, cv = amp_region2(gv, d21)
    fp = ell_f(sp, cp, k2, kp2)
    fv = ell_f(sv, cv, k2, kp2)
    if leg == LEG_APO:
        return g * (fp + fv)
    return g * abs(fp - fv)
