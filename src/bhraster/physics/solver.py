"""The exact solver of the light-ray boundary value problem between a point P and a static viewer V.

For each (p, φ, v, k) it finds the impact parameter b of the ray of image order k by a bracketed
root-finder (Anderson–Björck) on the closed-form azimuth (Carlson R_F), then evaluates in closed form
or by smooth quadrature: ψ, γ, the affine length, the coordinate time, the redshift and the
magnification |dΩ'/dΩ| (implicit-function theorem on the azimuth, not finite differences).

Conventions: docs/conventions.md (units of the Schwarzschild radius, angles in radians here).
"""

import math

import numba as nb
import numpy as np

from .orbits import (
    B_CRIT,
    CASE_OUTSIDE,
    CASE_STRADDLE,
    endpoint_gaps,
    LEG_APO,
    LEG_DIRECT,
    LEG_PERI,
    _GL_W,
    _GL_X,
    _PANEL_TAU,
    complex_state,
    ray_case,
    real_state,
    sweep,
)

R_MIN = 1.01
R_MAX = 500.0
N_OUT = 6  # psi, gamma, length, time, magnification, b


# --------------------------------------------------------------------------------------------
# Impact parameter along the one-parameter family of rays through V that reach radius p.
# Each leg is parametrised so that the azimuth is close to linear in the parameter at both ends.
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, error_model="numpy")
def leg_b(x, leg, case, bt, dbt):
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
        return b, dbt - bt * s2, s2
    sech = 1.0 / math.cosh(x)
    th = math.tanh(x)
    d = dbt * sech * sech
    return B_CRIT + d, d, dbt * th * th / bt


@nb.njit(cache=True, error_model="numpy")
def leg_sweep(x, leg, case, bt, dbt, up, uv, junction):
    b, d, om = leg_b(x, leg, case, bt, dbt)
    return sweep(b, d, leg, case, up, uv, junction, om * (2.0 - om))


@nb.njit(cache=True, error_model="numpy")
def find_root(target, lo, flo, hi, fhi, leg, case, bt, dbt, up, uv, junction, xfirst):
    """Anderson–Björck bracketed root of sweep(x) − target on [lo, hi] (flo, fhi of opposite sign);
    xfirst (if inside the bracket) replaces the first secant step.

    Stops when the azimuth is matched to a few ulps, or one step early: once the last two residuals
    f_n, f_(n−1) satisfy |f_n f_(n−1)| ≤ 1e-16 target min(target, 1), the secant's error C f_n f_(n−1) is far
    below the 1e-9 rad target, so its step is taken without evaluating the azimuth again (measured on
    250k rays: residual ≤ 4e-13 rad, 0.9 fewer evaluations per ray)."""
    if flo == 0.0:
        return lo
    if fhi == 0.0:
        return hi
    scale = max(1.0, target)
    ftol = 1e-15 * scale
    fpred = 1e-16 * target * min(target, 1.0)  # secant error ≈ f_n f_(n−1) / target for small targets
    side = 0
    x = lo
    xp = fp = 0.0  # the previous iterate and its residual
    for it in range(200):
        x = (lo * fhi - hi * flo) / (fhi - flo)
        if it == 0 and xfirst > min(lo, hi) and xfirst < max(lo, hi):
            x = xfirst
        if not (x > min(lo, hi) and x < max(lo, hi)):
            x = 0.5 * (lo + hi)
        fx = leg_sweep(x, leg, case, bt, dbt, up, uv, junction) - target
        if abs(fx) <= ftol:  # the azimuth is matched to a few ulps
            return x
        if it > 0 and abs(fx * fp) <= fpred and fx != fp:
            xs = x - fx * (x - xp) / (fx - fp)
            if xs > min(lo, hi) and xs < max(lo, hi):
                return xs
        xp, fp = x, fx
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
@nb.njit(cache=True, error_model="numpy")
def _node_state(region, s, c, u0, u1, u2, d21, d10, a, m, n, eref):
    """(u, G, u − 2/3) at amplitude ϑ (sin ϑ = s, cos ϑ = c) of a region's map.

    eref: u1 − 2/3 in regions I and II, u0 + 1/3 in the complex case (real_state, complex_state)."""
    if region == 0:
        u = u1 - d10 * s * s
        gg = (d10 * c * c) * (d10 * s * s) * (d21 + d10 * s * s)
        e = eref - d10 * s * s
    elif region == 1:
        u = u1 + d21 / (s * s)
        gg = (d10 + d21 / (s * s)) * (d21 / (s * s)) * (d21 * c * c / (s * s))
        e = eref + d21 / (s * s)
    else:
        w = a * (1.0 + s) / (1.0 - s)
        u = u0 + w
        gg = w * ((u - m) * (u - m) + n * n)
        am1 = (3.0 * u0 + 1.0) * (u0 - 1.0) / (a + 1.0)  # A − 1
        e = eref + (am1 + s * (a + 1.0)) / (1.0 - s)  # (u0 + 1/3) + (w − 1)
    return u, gg, e


@nb.njit(cache=True, error_model="numpy")
def quad_segment(region, th0, th1, b, g, k2, kp2, u0, u1, u2, d21, d10, a, m, n, eref, acc):
    """Accumulate into acc[0..3] the integrals of (1, u − 2/3, b(1−u)/(1+b√G), b u/(1+b√G)) du/√G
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
            u, gg, e = _node_state(region, s, c, u0, u1, u2, d21, d10, a, m, n, eref)
            bsg = b * math.sqrt(max(gg, 0.0))
            acc[0] += wgt
            acc[1] += wgt * e
            acc[2] += wgt * b * (1.0 - u) / (1.0 + bsg)
            acc[3] += wgt * b * u / (1.0 + bsg)


@nb.njit(cache=True, error_model="numpy")
def _theta_region1(gap, d10):
    """ϑ = π/2 − θ in region I from gap = u1 − u: sin ϑ = √(gap/d10)."""
    return math.atan2(math.sqrt(gap / d10), math.sqrt(max(d10 - gap, 0.0) / d10))


@nb.njit(cache=True, error_model="numpy")
def _theta_region2(gap, d21):
    """ϑ in region II from gap = u − u2: sin ϑ = √(d21/(gap + d21))."""
    return math.atan2(math.sqrt(d21 / (gap + d21)), math.sqrt(gap / (gap + d21)))


@nb.njit(cache=True, error_model="numpy")
def _theta_complex(u, u0, a):
    w = u - u0
    return math.atan2(w - a, 2.0 * math.sqrt(a * w))


@nb.njit(cache=True, error_model="numpy")
def ray_integrals(b, delta, leg, case, up, uv, junction, cj2, acc):
    """acc ← (Φ, Ψ_e = ∫(u − 2/3) du/√G, λ − flat part, t − λ − log parts) over the ray's pieces."""
    acc[0] = 0.0
    acc[1] = 0.0
    acc[2] = 0.0
    acc[3] = 0.0
    if delta < 0.0:
        g, k2, kp2, a, u0, m, n, e0 = complex_state(b, delta)
        quad_segment(2, _theta_complex(up, u0, a), _theta_complex(uv, u0, a), b, g, k2, kp2,
                     u0, m, m, 0.0, 0.0, a, m, n, e0, acc)
        return
    u0, u1, u2, g, k2, kp2, d21, d10, d20, eref, e2 = real_state(b, delta)
    if case == CASE_OUTSIDE:
        gp, gv = endpoint_gaps(b, eref, True, up, uv, junction, cj2)
        tp = _theta_region1(gp, d10)
        tv = _theta_region1(gv, d10)
        if leg == LEG_PERI:
            quad_segment(0, 0.0, tp, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, eref, acc)
            quad_segment(0, 0.0, tv, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, eref, acc)
        else:
            quad_segment(0, tp, tv, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, eref, acc)
        return
    gp, gv = endpoint_gaps(b, e2, False, up, uv, junction, cj2)
    tp = _theta_region2(gp, d21)
    tv = _theta_region2(gv, d21)
    half = 0.5 * math.pi
    if leg == LEG_APO:
        quad_segment(1, tp, half, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, eref, acc)
        quad_segment(1, tv, half, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, eref, acc)
    else:
        quad_segment(1, tp, tv, b, g, k2, kp2, u0, u1, u2, d21, d10, 0.0, 0.0, 0.0, eref, acc)


# --------------------------------------------------------------------------------------------
# One boundary value problem.
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, error_model="numpy")
def _target_sweep(phi, order):
    if order == 0:
        return phi
    if order == 1:
        return 2.0 * math.pi - phi
    if order == 2:
        return 2.0 * math.pi + phi
    return 4.0 * math.pi - phi


@nb.njit(cache=True, error_model="numpy")
def _flat_logs_gap(u, gap, outside):
    """Analytic parts of the piece from u to the turning point u ± gap (+ outside the photon
    sphere): (|Δr|, |Δ ln u| + |Δ ln(1 − u)|), written in the gap to stay exact for short pieces."""
    if outside:
        return gap / (u * (u + gap)), math.log1p(gap / u) - math.log1p(-gap / (1.0 - u))
    return gap / (u * (u - gap)), -math.log1p(-gap / u) + math.log1p(gap / (1.0 - u))


@nb.njit(cache=True, error_model="numpy")
def _in_domain(p, phi, v, order):
    """Whether the problem is one the solver answers: radii p, v (Schwarzschild radii) in
    [R_MIN, R_MAX] up to a relative 1e-7, the angle P–O–V φ in [0, π] (radians), order k in 0..3."""
    return (p >= R_MIN * (1 - 1e-7) and p <= R_MAX * (1 + 1e-7) and v >= R_MIN * (1 - 1e-7)
            and v <= R_MAX * (1 + 1e-7) and phi >= 0.0 and phi <= math.pi and order >= 0
            and order <= 3)


@nb.njit(cache=True, error_model="numpy")
def _chord_length(p, phi, v):
    """|P − V| for radii p, v and the angle φ between them (law of cosines, written with sin(φ/2) to
    stay accurate for P ≈ V)."""
    sh = math.sin(0.5 * phi)
    return math.sqrt((p - v) * (p - v) + 4.0 * p * v * sh * sh)


@nb.njit(cache=True, error_model="numpy")
def _axis_ray(p, v, uv, out):
    """out[0:6] of the radial ray along the axis O–V (target sweep 0), radii p, v, u_v = 1/v: ψ = γ = 0
    outwards or π inwards, length |p − v|, time |p − v| + |ln((p − 1)/(v − 1))|, μ = 1 − u_v, b = 0."""
    out[0] = 0.0 if p < v else math.pi
    out[1] = 0.0 if p < v else math.pi
    out[2] = abs(p - v)
    out[3] = abs(p - v) + abs(math.log((p - 1.0) / (v - 1.0)))
    out[4] = 1.0 - uv
    out[5] = 0.0


@nb.njit(cache=True, error_model="numpy")
def _photon_orbit_neighbour(phi):
    """(p, u, case, b_t, junction, b_t − b_c, |P − V|) of the problem a relative 4e-9 outside the photon
    sphere, p = v = (3/2)(1 + 4e-9), at angle φ (radians): for p = v = 3/2 the ray is the circular
    photon orbit, whose magnification is the (regular) limit of these neighbouring configurations."""
    p = 1.5 * (1.0 + 4e-9)
    u = 1.0 / p
    case, bt, junction, dbt = ray_case(u, u)
    sh = math.sin(0.5 * phi)
    return p, u, case, bt, junction, dbt, 2.0 * p * abs(sh)


@nb.njit(cache=True, error_model="numpy")
def _photon_orbit_values(target, full, out):
    """out entries of the circular photon orbit swept by the azimuth target (radians): ψ = γ = 90°,
    b = b_c, and when full the length Φ r²/b_c (r = 3/2) and the time 3 × the length."""
    out[0] = 0.5 * math.pi
    out[1] = 0.5 * math.pi
    if full:
        out[2] = target * 2.25 / B_CRIT
        out[3] = 3.0 * out[2]
    out[5] = B_CRIT


@nb.njit(cache=True, error_model="numpy")
def _bracket(target, case, bt, dbt, up, uv, junction):
    """(leg, lo, f(lo), hi, f(hi)): the leg of the ray family whose azimuth reaches target (radians),
    and a bracket of its parameter x with f = sweep − target of opposite signs at the ends.

    case, b_t, junction, b_t − b_c from ray_case(u_p, u_v). Direct legs run from the turning-point ray
    (azimuth Φ_t) to the radial one; longer sweeps take the periapsis (outside the photon sphere) or
    apoapsis (inside) leg, where Φ grows about as 2x, so hi is pushed out until f(hi) ≥ 0."""
    if case == CASE_STRADDLE:
        leg = LEG_DIRECT
        lo, flo = 0.0, -target
        hi = max(1.0, 0.5 * target + 0.5)  # Φ ≈ 2y + const once the ray winds
        fhi = leg_sweep(hi, leg, case, bt, dbt, up, uv, junction) - target
        while fhi < 0.0:
            lo, flo = hi, fhi
            hi += 1.0 + 0.5 * (-fhi)
            fhi = leg_sweep(hi, leg, case, bt, dbt, up, uv, junction) - target
    else:
        phit = leg_sweep(0.0, LEG_DIRECT, case, bt, dbt, up, uv, junction)
        if target <= phit:
            leg = LEG_DIRECT  # x = s: s = 0 → Φ_t, s = 1 → 0 (decreasing)
            lo, flo = 1.0, -target
            hi, fhi = 0.0, phit - target
        else:
            leg = LEG_PERI if case == CASE_OUTSIDE else LEG_APO
            lo, flo = 0.0, phit - target
            hi = max(0.5, 0.5 * (target - phit) + 0.5)  # Φ ≈ Φ_t + 2y far along the leg
            fhi = leg_sweep(hi, leg, case, bt, dbt, up, uv, junction) - target
            while fhi < 0.0:
                lo, flo = hi, fhi
                hi += 1.0 + 0.5 * (-fhi)
                fhi = leg_sweep(hi, leg, case, bt, dbt, up, uv, junction) - target
    return leg, lo, flo, hi, fhi


@nb.njit(cache=True, error_model="numpy")
def _flat_guess(leg, case, bt, p, phi, v, dist):
    """First root-finder iterate on direct legs: the parameter x of the impact parameter of the straight
    line P–V in flat space, b = p v sin φ / |P − V| (radii p, v, angle φ in radians); −1 (none) on the
    other legs or for P = V."""
    xfirst = -1.0
    if leg == LEG_DIRECT and dist > 0.0:
        bflat = p * v * math.sin(phi) / dist
        if case == CASE_STRADDLE:
            xfirst = math.atanh(min(bflat / B_CRIT, 0.999))
        else:
            xfirst = math.sqrt(max(1.0 - bflat / bt, 0.0))
    return xfirst


@nb.njit(cache=True, error_model="numpy")
def _impact_parameter(target, case, bt, dbt, up, uv, junction, p, phi, v, dist):
    """(leg, b, δ = b − b_c, 1 − b/b_t) of the ray from P to V that sweeps the azimuth target (radians):
    the root of sweep(b) = target on its leg (Anderson–Björck, started from the flat-space guess)."""
    leg, lo, flo, hi, fhi = _bracket(target, case, bt, dbt, up, uv, junction)
    xfirst = _flat_guess(leg, case, bt, p, phi, v, dist)
    x = find_root(target, lo, flo, hi, fhi, leg, case, bt, dbt, up, uv, junction, xfirst)
    b, delta, oneminus = leg_b(x, leg, case, bt, dbt)
    return leg, b, delta, oneminus


@nb.njit(cache=True, error_model="numpy")
def _end_directions(b, delta, oneminus, leg, case, junction, p, v, up, uv, sgn_dir):
    """(ψ, γ, cos at P, cos at V, 4/27 − c) of the ray of impact parameter b (δ = b − b_c, 1 − b/b_t).

    ψ at V from the direction to the hole, γ at P from the outward radial (radians): sin = b u √(1 − u),
    cos² = b² G(u), the cosines' signs from the leg (sgn_dir: +1 when direct rays run outwards)."""
    dc = delta * (b + B_CRIT) / (b * b * B_CRIT * B_CRIT)  # 4/27 − c, accurate
    if case == CASE_STRADDLE:
        # G(u) = (u − 2/3)²(u + 1/3) − (4/27 − c): a sum of positive terms here
        ep = (3.0 - 2.0 * p) / (3.0 * p)
        ev = (3.0 - 2.0 * v) / (3.0 * v)
        def_cos2_p = b * b * (ep * ep * (up + 1.0 / 3.0) - dc)
        def_cos2_v = b * b * (ev * ev * (uv + 1.0 / 3.0) - dc)
    else:
        # at the junction 1 − (b/b_t)² = x(2 − x), x = 1 − b/b_t; at the other end the exact
        # difference G(u_o) − G(u_j) = −(u_o − u_j)[(u_o + u_j) − (u_o² + u_o u_j + u_j²)]
        cj2 = oneminus * (2.0 - oneminus)
        uj = up if junction == 0 else uv
        uo = uv if junction == 0 else up
        rj = p if junction == 0 else v
        ro = v if junction == 0 else p
        duo = (rj - ro) / (rj * ro)  # u_o − u_j
        co2 = cj2 - b * b * duo * ((uo + uj) - (uo * uo + uo * uj + uj * uj))
        def_cos2_p = cj2 if junction == 0 else co2
        def_cos2_v = co2 if junction == 0 else cj2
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
    return (math.atan2(sin_v, sv_sign * cos_v), math.atan2(sin_p, sp_sign * cos_p), cos_p, cos_v, dc)


@nb.njit(cache=True, error_model="numpy")
def _length_time(b, delta, oneminus, leg, case, junction, p, v, up, uv, acc):
    """(affine length, coordinate time) of the ray of impact parameter b (δ = b − b_c, 1 − b/b_t) from P
    to V: the smooth quadratures of ray_integrals (left in acc[0:4]) plus the analytic flat part |Δr|
    and logarithmic part |Δ ln u| + |Δ ln(1 − u)| of each monotone piece (Schwarzschild radii)."""
    ray_integrals(b, delta, leg, case, up, uv, junction, oneminus * (2.0 - oneminus), acc)
    if leg == LEG_DIRECT:
        fl = abs(p - v)
        lg = abs(math.log1p((p - v) / (v - 1.0)))  # |ln((p − 1)/(v − 1))|
    else:
        _, _, _, _, _, _, _, _, _, e1, e2 = real_state(b, delta)
        outside = leg == LEG_PERI
        gp, gv = endpoint_gaps(b, e1 if outside else e2, outside, up, uv, junction,
                               oneminus * (2.0 - oneminus))
        fl1, lg1 = _flat_logs_gap(up, gp, outside)
        fl2, lg2 = _flat_logs_gap(uv, gv, outside)
        fl = fl1 + fl2
        lg = lg1 + lg2
    length = fl + acc[2]
    return length, length + lg + acc[3]


@nb.njit(cache=True, error_model="numpy")
def _magnification(phi, b, dc, cos_p, cos_v, leg, p, v, up, uv, dist, acc):
    """|dΩ'/dΩ| = D² b² u_v² (1 − u_v) / (p² sin φ |M|) with M = √G_p √G_v ∂Φ/∂c·(−2), D = |P − V|
    (implicit-function theorem on the azimuth); acc[0:2] = (Φ, Ψ_e) from ray_integrals,
    dc = 4/27 − c.

    M / a2 with A(u)/a2 = (u − 2/3)(u + 1/3) + (3/2)(4/27 − c)(1 − 3u) and (αΦ + βΨ)/a2 =
    −Ψ_e/2 − (9/4)(4/27 − c)Φ, every piece free of cancellation near b_c; ∞ on the axis (sin φ = 0)."""
    sphi = math.sin(phi)
    c = 1.0 / (b * b)
    a2 = -4.0 / (27.0 * c * dc)
    sgp = cos_p / b  # √G(u_p)
    sgv = cos_v / b
    ep = (3.0 - 2.0 * p) / (3.0 * p)
    ev = (3.0 - 2.0 * v) / (3.0 * v)
    ap = ep * (up + 1.0 / 3.0) + 1.5 * dc * (1.0 - 3.0 * up)
    av = ev * (uv + 1.0 / 3.0) + 1.5 * dc * (1.0 - 3.0 * uv)
    if leg == LEG_DIRECT:
        if up > uv:
            bnd = ap * sgv - av * sgp
        else:
            bnd = av * sgp - ap * sgv
    elif leg == LEG_PERI:
        bnd = -ap * sgv - av * sgp
    else:
        bnd = ap * sgv + av * sgp
    mm = a2 * (bnd + sgp * sgv * (-0.5 * acc[1] - 2.25 * dc * acc[0]))
    if sphi == 0.0 or mm == 0.0:
        return math.inf
    return dist * dist * b * b * uv * uv * (1.0 - uv) / (p * p * sphi * abs(mm))


@nb.njit(cache=True, error_model="numpy")
def solve_one(p, phi, v, order, out, full):
    """Fill out[0:6] = (ψ, γ, length, time, magnification, b) for one ray; NaN if none.

    With full = False only ψ, γ and b are computed (the quadratures are skipped).
    """
    for i in range(N_OUT):
        out[i] = math.nan
    if phi > math.pi and phi < math.pi * (1 + 1e-6):
        phi = math.pi  # float32 inputs round π upwards
    if not _in_domain(p, phi, v, order):
        return
    up = 1.0 / p
    uv = 1.0 / v
    target = _target_sweep(phi, order)
    case, bt, junction, dbt = ray_case(up, uv)
    dist = _chord_length(p, phi, v)
    sgn_dir = 1.0 if p < v else -1.0  # direct rays: outward at V and at P iff p < v
    if target == 0.0:
        _axis_ray(p, v, uv, out)
        return
    circular = case != CASE_STRADDLE and up == uv and dbt <= 0.0  # p = v = 3/2: the photon orbit
    if circular:
        p, up, case, bt, junction, dbt, dist = _photon_orbit_neighbour(phi)
        v = p
        uv = up
    leg, b, delta, oneminus = _impact_parameter(target, case, bt, dbt, up, uv, junction, p, phi, v, dist)
    psi, gamma, cos_p, cos_v, dc = _end_directions(b, delta, oneminus, leg, case, junction, p, v, up, uv,
                                                   sgn_dir)
    out[0] = psi
    out[1] = gamma
    out[5] = b
    if full:
        acc = np.zeros(4)
        out[2], out[3] = _length_time(b, delta, oneminus, leg, case, junction, p, v, up, uv, acc)
        out[4] = _magnification(phi, b, dc, cos_p, cos_v, leg, p, v, up, uv, dist, acc)
    if circular:
        _photon_orbit_values(target, full, out)


@nb.njit(cache=True, parallel=True, error_model="numpy")
def solve_many(p, phi, v, order, out, full):
    """Vectorised solve_one over 1-D arrays; out has shape (n, 6)."""
    for i in nb.prange(p.shape[0]):
        solve_one(p[i], phi[i], v[i], order[i], out[i], full)
