"""Null geodesics of the Schwarzschild metric in the orbital plane (units: Schwarzschild radius = 1).

With u = 1/r and impact parameter b = L/E, a light ray obeys (du/dφ)² = G(u) = u³ − u² + c with
c = 1/b².  Everything here is expressed through the three roots of G:

* b > b_c = 3√3/2 (c < 4/27): three real roots u0 < 0 < u1 < 2/3 < u2; a ray lives either in
  "region I" (0 < u ≤ u1, outside the photon sphere, periapsis at u1) or in "region II"
  (u ≥ u2, inside it, apoapsis at u2).
* b < b_c: one real root u0 < −1/3 and a complex pair m ± i n; the ray crosses the photon sphere.

The azimuth swept between two radii is an incomplete elliptic integral of the first kind, evaluated
with Carlson's R_F: between two points with no turning point between them and three real roots in
Carlson's symmetric form (one R_F, DLMF 19.29.7), otherwise in Legendre form (Byrd & Friedman 233.00,
236.00, 239.00; next to the critical impact parameter the symmetric and addition-theorem forms lose
precision, measured).  The affine length, the
coordinate time and the second-kind integral ∫ u du/√G (needed for the magnification) are computed
by Gauss–Legendre quadrature in a variable that makes every integrand smooth: the Jacobi amplitude
θ, stretched by ϑ = k' sinh τ around θ = π/2 where near-critical rays wind around the photon sphere.
"""

import math

import numba as nb
import numpy as np

from .carlson import ell_f, ell_k, rf

B_CRIT = 1.5 * math.sqrt(3.0)  # critical impact parameter 3√3/2
REGION_I = 0  # three real roots, u ≤ u1 (outside the photon sphere)
REGION_II = 1  # three real roots, u ≥ u2 (inside the photon sphere)
REGION_C = 2  # one real root, complex pair (b < b_c)

_GL_N = 8
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_GL_N)
_PANEL_TAU = 1.3  # panel length in τ; 8 Gauss–Legendre nodes per panel (measured: ≤ 1e-9 relative)


@nb.njit(cache=True, error_model="numpy")
def real_state(b, delta):
    """Everything the three-real-root case needs, from one atan2 (δ = b − b_c > 0):
    (u0, u1, u2, g, k², k'², u2 − u1, u1 − u0, u2 − u0, u1 − 2/3, u2 − 2/3).

    With t = χ/3, cos(χ/2) = b_c/b: u_i = 1/3 + (2/3) cos(t ∓ π/3…); all differences are written
    as products so that they stay accurate next to b_c (t → 0) and far from it."""
    half = math.atan2(math.sqrt(delta * (b + B_CRIT)), B_CRIT)
    t = 2.0 * half / 3.0
    st = math.sin(t)
    ct = math.cos(t)
    r3 = math.sqrt(3.0)
    d21 = (2.0 / r3) * st  # u2 − u1
    d10 = ct - st / r3  # (2/√3) cos(π/6 + t)
    d20 = ct + st / r3  # (2/√3) cos(π/6 − t)
    e1 = -(st * st / (1.0 + ct)) / 3.0 - st / r3  # u1 − 2/3
    e2 = e1 + d21
    u1 = 2.0 / 3.0 + e1
    u2 = 2.0 / 3.0 + e2
    u0 = u1 - d10
    g = 2.0 / math.sqrt(d20)
    return u0, u1, u2, g, d10 / d20, d21 / d20, d21, d10, d20, e1, e2


@nb.njit(cache=True, error_model="numpy")
def complex_state(b, delta):
    """The complex-root case (δ < 0) from one asinh: (g, k², k'², A, u0, m, n, u0 + 1/3)."""
    xh = 2.0 * math.asinh(math.sqrt(-delta * (b + B_CRIT)) / b) / 3.0  # χ'/3
    ch = math.cosh(xh)
    shx = math.sinh(xh)
    e0 = -(2.0 / 3.0) * shx * shx / (ch + 1.0)  # u0 + 1/3 = −(2/3)(cosh − 1)
    u0 = e0 - 1.0 / 3.0
    a = math.sqrt(u0 * (3.0 * u0 - 2.0))
    kp2 = (-3.0 * e0) * (1.0 - u0) / (4.0 * a * (2.0 * a + 1.0 - 3.0 * u0))
    return 1.0 / math.sqrt(a), 1.0 - kp2, kp2, a, u0, 1.0 / 3.0 + ch / 3.0, shx / math.sqrt(3.0), e0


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
def endpoint_gaps(b, et, outside, up, uv, junction, cj2):
    """(gap_p, gap_v): distances in u from P and V to the turning point u_t (u1 outside the photon
    sphere, u2 inside), given e_t = u_t − 2/3.  Written as differences of offsets from the photon
    sphere, (u_t − 2/3) − (u − 2/3), each free of cancellation; when the turning point sits next to
    an end point far from the photon sphere (P ≈ V, or the ray grazing its own end), the junction's
    gap comes instead from cj2 = 1 − (b/b_t)² = b² G(u_j), known accurately from the root parameter."""
    sg = 1.0 if outside else -1.0
    gp = sg * (et - (3.0 * up - 2.0) / 3.0)
    gv = sg * (et - (3.0 * uv - 2.0) / 3.0)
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
def f_complex(u, u0, a, k2, kp2):
    """F(θ, k) in the complex case, cos θ = (A − w)/(A + w), w = u − u0, θ ∈ [0, π), as (F₀, n):
    F = n·2K + s F₀ with F₀ = F(min(θ, π − θ)) and s = ±1, so that K is computed only when needed."""
    w = u - u0
    ct = (a - w) / (a + w)
    st = 2.0 * math.sqrt(a * w) / (a + w)
    if ct >= 0.0:
        return ell_f(st, ct, k2, kp2), 0.0
    return -ell_f(st, -ct, k2, kp2), 1.0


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
        g, k2, kp2, a, u0, _, _, _ = complex_state(b, delta)
        fp, np_ = f_complex(up, u0, a, k2, kp2)
        fv, nv = f_complex(uv, u0, a, k2, kp2)
        d = fp - fv
        if np_ != nv:  # θ_p and θ_v on opposite sides of π/2: the 2K terms do not cancel
            d += 2.0 * (np_ - nv) * ell_k(kp2)
        return g * abs(d)
    u0, u1, u2, g, k2, kp2, d21, d10, d20, e1, e2 = real_state(b, delta)
    # Carlson's symmetric form (DLMF 19.29.7 with the roots as the linear factors): one R_F for a
    # piece of the ray without turning point, ∫_y^x du/√G = 2 R_F(U12², U13², U23²),
    # U_ij = (X_i X_j Y_k + Y_i Y_j X_k)/(x − y), X_i, Y_i the square roots of G's factors at x, y.
    if case == CASE_OUTSIDE:  # region I: factors (u − u0), (u1 − u), (u2 − u)
        gp, gv = endpoint_gaps(b, e1, True, up, uv, junction, cj2)
        if leg == LEG_PERI:
            # through the periapsis: 2K − F(θ_p) − F(θ_v) (Byrd & Friedman 233.00)
            sp, cp = amp_region1(gp, d10)
            sv, cv = amp_region1(gv, d10)
            return g * (2.0 * ell_k(kp2) - ell_f(sp, cp, k2, kp2) - ell_f(sv, cv, k2, kp2))
        return _direct_piece(d10 - gp, gp, d21 + gp, d10 - gv, gv, d21 + gv, up - uv)
    # region II: factors (u − u0), (u − u1), (u − u2)
    gp, gv = endpoint_gaps(b, e2, False, up, uv, junction, cj2)
    if leg == LEG_APO:
        # through the apoapsis: F(θ_p) + F(θ_v) (Byrd & Friedman 236.00)
        sp, cp = amp_region2(gp, d21)
        sv, cv = amp_region2(gv, d21)
        return g * (ell_f(sp, cp, k2, kp2) + ell_f(sv, cv, k2, kp2))
    return _direct_piece(d20 + gp, d21 + gp, gp, d20 + gv, d21 + gv, gv, up - uv)


@nb.njit(cache=True, error_model="numpy")
def _direct_piece(ap, bp, cp, av, bv, cv, dupv):
    """∫ du/√G between u_p and u_v (no turning point between) from the three factors of G at each
    end (a, b, c) and u_p − u_v, with one R_F (Carlson; symmetric in the two ends)."""
    if dupv == 0.0:
        return 0.0
    xa, xb, xc = math.sqrt(ap), math.sqrt(bp), math.sqrt(cp)
    ya, yb, yc = math.sqrt(av), math.sqrt(bv), math.sqrt(cv)
    d = abs(dupv)
    u12 = (xa * xb * yc + ya * yb * xc) / d
    u13 = (xa * xc * yb + ya * yc * xb) / d
    u23 = (xb * xc * ya + yb * yc * xa) / d
    return 2.0 * rf(u12 * u12, u13 * u13, u23 * u23)
