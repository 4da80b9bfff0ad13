"""The exact solver of the light-ray boundary value problem between a point P and a static viewer V.

For each (p, φ, v, k) it finds the impact parameter b of the ray of image order k by a bracketed
root-finder (Anderson–Björck) on the closed-form azimuth (Carlson R_F), then evaluates in closed form
or by smooth quadrature: ψ, γ, the affine length, the coordinate time, the redshift and the
magnification |dΩ'/dΩ| (implicit-function theorem on the azimuth, not finite differences).

Conventions: ../shared/BRIEF.md (units of the Schwarzschild radius, angles in radians here).
"""

import math

import numba as nb
import numpy as np

from .carlson import ell_k
from .orbits import (
    B_CRIT,
    CASE_INSIDE,
    CASE_OUTSIDE,
    CASE_STRADDLE,
    LEG_APO,
    LEG_DIRECT,
    LEG_PERI,
    _GL_W,
    _GL_X,
    _PANEL_TAU,
    complex_modulus,
    cubic_roots,
    ray_case,
    real_modulus,
    sweep,
)

R_MIN = 1.01
R_MAX = 500.0
N_OUT = 6  # psi, gamma, length, time, magnification, b


# --------------------------------------------------------------------------------------------
# Impact parameter along the one-parameter family of rays through V that reach radius p.
# Each leg is parametrised so that the azimuth is close to linear in the parameter at both ends.
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def leg_b(x, leg, case, bt):
    """(b, δ = b − b_c, 1 − b/b_t) at parameter x of a leg.

    direct legs of CASE_OUTSIDE/INSIDE: x = s ∈ [0, 1], b = b_t (1 − s²) (s = 1: radial ray);
    turning legs: x = y ≥ 0, b − b_c = (b_t − b_c) sech² y;  CASE_STRADDLE: b = b_c tanh y.
    """
    if case == CASE_STRADDLE:
        t = math.tanh(x)
        e = math.exp(-2.0 * x)
        return B_CRIT * t, -2.0 * B_CRIT * e / (1.0 + e), 1.0 - t
    if leg == LEG_DIRECT:
        s2 = x * x
        b = bt * (1.0 - s2)
        return b, (bt - B_CRIT) - bt * s2, s2
    sech = 1.0 / math.cosh(x)
    th = math.tanh(x)
    d = (bt - B_CRIT) * sech * sech
    return B_CRIT + d, d, (bt - B_CRIT) * th * th / bt


@nb.njit(cache=True)
def leg_sweep(x, leg, case, bt, up, uv):
    b, d, _ = leg_b(x, leg, case, bt)
    return sweep(b, d, leg, case, up, uv)


@nb.njit(cache=True)
def find_root(target, lo, flo, hi, fhi, leg, case, bt, up, uv):
    """Anderson–Björck bracketed root of sweep(x) − target on [lo, hi] (flo, fhi of opposite sign)."""
    if flo == 0.0:
        return lo
    if fhi == 0.0:
        return hi
    side = 0
    x = lo
    for _ in range(200):
        x = (lo * fhi - hi * flo) / (fhi - flo)
        if not (x > min(lo, hi) and x < max(lo, hi)):
            x = 0.5 * (lo + hi)
        fx = leg_sweep(x, leg, case, bt, up, uv) - target
        if fx == 0.0:
            return x
        if (fx > 0.0) == (fhi > 0.0):
            m = 1.0 - fx / fhi
            hi, fhi = x, fx
            if side == 1:
                flo = flo * (m if m > 0.0 else 0.5)
            side = 1
        else:
            m = 1.0 - fx / flo
            lo, flo = x, fx
            if side == -1:
                fhi = fhi * (m if m > 0.0 else 0.5)
            side = -1
        if abs(hi - lo) <= 4e-16 * max(1.0, abs(x)):
            break
    return x


# --------------------------------------------------------------------------------------------
# Smooth quadrature along the ray: ∫ h(u) du/√G in the variable τ, ϑ = k' sinh τ (module doc).
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _node_state(region, s, c, u0, u1, u2, d21, d10, a, m, n):
    """(u, G) at amplitude ϑ (sin ϑ = s, cos ϑ = c) of a region's map."""
    if region == 0:
        u = u1 - d10 * s * s
        gg = (d10 * c * c) * (d10 * s * s) * (d21 + d10 * s * s)
    elif region == 1:
        u = u1 + d21 / (s * s)
        gg = (d10 + d21 / (s * s)) * (d21 / (s * s)) * (d21 * c * c / (s * s))
    else:
        w = a * (1.0 + s) / (1.0 - s)
        u = u0 + w
        gg = w * ((u - m) * (u - m) + n * n)
    return u, gg


@nb.njit(cache=True)
def quad_segment(region, th0, th1, b, g, k2, kp2, u0, u1, u2, d21, d10, a, m, n, acc):
    """Accumulate into acc[0..3] the integrals of (1, u, b(1−u)/(1+b√G), b u/(1+b√G)) du/√G
    over ϑ ∈ [th0, th1] (either order) of one monotone piece of the ray."""
    kp = math.sqrt(kp2)
    t0 = math.asinh(th0 / kp)
    t1 = math.asinh(th1 / kp)
    lo = min(t0, t1)
    hi = max(t0, t1)
    span = hi - lo
    if span <= 0.0:
        return
    npan = int(math.ceil(span / _PANEL_TAU))
    h = span / npan
    for ip in range(npan):
        mid = lo + (ip + 0.5) * h
        for j in range(_GL_X.shape[0]):
            tau = mid + 0.5 * h * _GL_X[j]
            th = kp * math.sinh(tau)
            s = math.sin(th)
            c = math.cos(th)
            delta_amp = math.sqrt(kp2 + k2 * s * s)
            wgt = 0.5 * h * _GL_W[j] * g * kp * math.cosh(tau) / delta_amp
            u, gg = _node_state(region, s, c, u0, u1, u2, d21, d10, a, m, n)
            bsg = b * math.sqrt(max(gg, 0.0))
            acc[0] += wgt
            acc[1] += wgt * u
            acc[2] += wgt * b * (1.0 - u) / (1.0 + bsg)
            acc[3] += wgt * b * u / (1.0 + bsg)


@nb.njit(cache=True)
def _theta_region1(u, u0, u1, d10):
    return math.atan2(math.sqrt(max(u1 - u, 0.0) / d10), math.sqrt(max(u - u0, 0.0) / d10))


@nb.njit(cache=True)
def _theta_region2(u, u1, u2, d21):
    return math.atan2(math.sqrt(d21 / (u - u1)), math.sqrt(max(u - u2, 0.0) / (u - u1)))


@nb.njit(cache=True)
def _theta_complex(u, u0, a):
    w = u - u0
    return math.atan2(w - a, 2.0 * math.sqrt(a * w))


@nb.njit(cache=True)
def ray_integrals(b, delta, leg, case, up, uv, acc):
    """acc ← (Φ, Ψ = ∫u du/√G, λ − flat part, t − λ − log parts) summed over the ray's pieces."""
    acc[0] = 0.0
    acc[1] = 0.0
    acc[2] = 0.0
    acc[3] = 0.0
    if delta < 0.0:
        _, u0, m, _, _, n = cubic_roots(b, delta)
        g, k2, kp2, a = complex_modulus(u0)
        quad_segment(2, _theta_complex(up, u0, a), _theta_complex(uv, u0, a), b, g, k2, kp2,
                     u0, m, m, 0.0, 0.0, a, m, n, acc)
        return
    _, u0, u1, u2, _, _ = cubic_roots(b, delta)
    g, k2, kp2, d21, d10, d20 = real_modulus(b, delta)
    if case == CASE_OUTSIDE:
        tp = _theta_region1(up, u0, u1, d10)
        tv = _theta_region1(uv, u0, u1, d10)
        if leg == LEG_PERI:
            quad_segment(0, 0.0, tp, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, acc)
            quad_segment(0, 0.0, tv, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, acc)
        else:
            quad_segment(0, tp, tv, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, acc)
        return
    tp = _theta_region2(up, u1, u2, d21)
    tv = _theta_region2(uv, u1, u2, d21)
    half = 0.5 * math.pi
    if leg == LEG_APO:
        quad_segment(1, tp, half, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, acc)
        quad_segment(1, tv, half, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, acc)
    else:
        quad_segment(1, tp, tv, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, acc)


# --------------------------------------------------------------------------------------------
# One boundary value problem.
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _target_sweep(phi, order):
    if order == 0:
        return phi
    if order == 1:
        return 2.0 * math.pi - phi
    if order == 2:
        return 2.0 * math.pi + phi
    return 4.0 * math.pi - phi


@nb.njit(cache=True)
def _flat_logs(ua, ub):
    """Analytic parts of a monotone piece from u_a to u_b: (|Δr|, |Δ ln u| + |Δ ln(1 − u)|)."""
    lo = min(ua, ub)
    hi = max(ua, ub)
    return 1.0 / lo - 1.0 / hi, math.log(hi / lo) + math.log((1.0 - lo) / (1.0 - hi))


@nb.njit(cache=True)
def _boundary_a(u, c, a2):
    """A(u) = a0 + a1 u + a2 u² of the reduction ∫G^{-3/2} = [A G^{-1/2}] + α∫G^{-1/2} + β∫uG^{-1/2}."""
    a1 = 4.5 * a2 * c - a2
    a0 = -1.5 * a2 * c
    return a0 + a1 * u + a2 * u * u


@nb.njit(cache=True)
def solve_one(p, phi, v, order, out, full):
    """Fill out[0:6] = (ψ, γ, length, time, magnification, b) for one ray; NaN if none.

    With full = False only ψ, γ and b are computed (the quadratures are skipped).
    """
    for i in range(N_OUT):
        out[i] = math.nan
    if not (p >= R_MIN * (1 - 1e-12) and p <= R_MAX * (1 + 1e-12) and v >= R_MIN * (1 - 1e-12)
            and v <= R_MAX * (1 + 1e-12) and phi >= 0.0 and phi <= math.pi and order >= 0
            and order <= 3):
        return
    up = 1.0 / p
    uv = 1.0 / v
    target = _target_sweep(phi, order)
    case, bt, junction = ray_case(up, uv)
    sh = math.sin(0.5 * phi)
    dist = math.sqrt((p - v) * (p - v) + 4.0 * p * v * sh * sh)  # |P − V|, accurate for P ≈ V
    sgn_dir = 1.0 if p < v else -1.0  # direct rays: outward at V and at P iff p < v

    if target == 0.0:  # radial ray along the axis
        out[0] = 0.0 if p < v else math.pi
        out[1] = 0.0 if p < v else math.pi
        out[2] = abs(p - v)
        out[3] = abs(p - v) + abs(math.log((p - 1.0) / (v - 1.0)))
        out[4] = 1.0 - uv
        out[5] = 0.0
        return

    # --- choose the leg and bracket the parameter x ---
    if case == CASE_STRADDLE:
        leg = LEG_DIRECT
        lo, flo = 0.0, -target
        hi = 1.0
        fhi = leg_sweep(hi, leg, case, bt, up, uv) - target
        while fhi < 0.0:
            lo, flo = hi, fhi
            hi *= 2.0
            fhi = leg_sweep(hi, leg, case, bt, up, uv) - target
    else:
        phit = leg_sweep(0.0, LEG_DIRECT, case, bt, up, uv)
        if target <= phit:
            leg = LEG_DIRECT  # x = s: s = 0 → Φ_t, s = 1 → 0 (decreasing)
            lo, flo = 1.0, -target
            hi, fhi = 0.0, phit - target
        else:
            leg = LEG_PERI if case == CASE_OUTSIDE else LEG_APO
            lo, flo = 0.0, phit - target
            hi = 1.0
            fhi = leg_sweep(hi, leg, case, bt, up, uv) - target
            while fhi < 0.0:
                lo, flo = hi, fhi
                hi *= 2.0
                fhi = leg_sweep(hi, leg, case, bt, up, uv) - target
    x = find_root(target, lo, flo, hi, fhi, leg, case, bt, up, uv)
    b, delta, oneminus = leg_b(x, leg, case, bt)

    # --- directions at V and at P:  sin = b u √(1−u), cos² = 1 − b²u²(1−u) ---
    def_cos2_p = 1.0 - b * b * up * up * (1.0 - up)
    def_cos2_v = 1.0 - b * b * uv * uv * (1.0 - uv)
    if case != CASE_STRADDLE:  # the junction endpoint: 1 − (b/b_t)² = x(2 − x), x = 1 − b/b_t
        acc_cos2 = oneminus * (2.0 - oneminus)
        if junction == 0:
            def_cos2_p = acc_cos2
        else:
            def_cos2_v = acc_cos2
    cos_p = math.sqrt(max(def_cos2_p, 0.0))
    cos_v = math.sqrt(max(def_cos2_v, 0.0))
    if leg == LEG_DIRECT:
        sv_sign = sgn_dir
        sp_sign = sgn_dir
    elif leg == LEG_PERI:
        sv_sign = 1.0
        sp_sign = -1.0
    else:
        sv_sign = -1.0
        sp_sign = 1.0
    sin_v = b * uv * math.sqrt(1.0 - uv)
    sin_p = b * up * math.sqrt(1.0 - up)
    out[0] = math.atan2(sin_v, sv_sign * cos_v)
    out[1] = math.atan2(sin_p, sp_sign * cos_p)
    out[5] = b
    if not full:
        return

    # --- length and time by quadrature, plus the analytic flat and logarithmic parts ---
    acc = np.zeros(4)
    ray_integrals(b, delta, leg, case, up, uv, acc)
    if leg == LEG_DIRECT:
        fl, lg = _flat_logs(up, uv)
    else:
        _, u0, u1, u2, _, _ = cubic_roots(b, delta)
        ut = u1 if leg == LEG_PERI else u2
        fl1, lg1 = _flat_logs(up, ut)
        fl2, lg2 = _flat_logs(uv, ut)
        fl = fl1 + fl2
        lg = lg1 + lg2
    length = fl + acc[2]
    out[2] = length
    out[3] = length + lg + acc[3]

    # --- magnification: μ = D² b² u_v² (1 − u_v) / (p² sin φ |M|), M = √G_p √G_v ∂Φ/∂c·(−2) ---
    sphi = math.sin(phi)
    c = 1.0 / (b * b)
    dc = delta * (b + B_CRIT) / (b * b * B_CRIT * B_CRIT)  # 4/27 − c
    a2 = -4.0 / (27.0 * c * dc)
    alpha = 2.25 * a2 * c
    beta = -0.5 * a2
    sgp = cos_p / b  # √G(u_p)
    sgv = cos_v / b
    ap = _boundary_a(up, c, a2)
    av = _boundary_a(uv, c, a2)
    if leg == LEG_DIRECT:
        if up > uv:
            bnd = ap * sgv - av * sgp
        else:
            bnd = av * sgp - ap * sgv
    elif leg == LEG_PERI:
        bnd = -ap * sgv - av * sgp
    else:
        bnd = ap * sgv + av * sgp
    mm = bnd + sgp * sgv * (alpha * acc[0] + beta * acc[1])
    if sphi == 0.0 or mm == 0.0:
        out[4] = math.inf
    else:
        out[4] = dist * dist * b * b * uv * uv * (1.0 - uv) / (p * p * sphi * abs(mm))


@nb.njit(cache=True, parallel=True)
def solve_many(p, phi, v, order, out, full):
    """Vectorised solve_one over 1-D arrays; out has shape (n, 6)."""
    for i in nb.prange(p.shape[0]):
        solve_one(p[i], phi[i], v[i], order[i], out[i], full)
