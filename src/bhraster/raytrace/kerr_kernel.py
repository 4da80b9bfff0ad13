"""numba kernel of the reference ray tracer around a spinning hole: Kerr null geodesics traced back
from a ZAMO viewer, straight chords between their steps intersected with the scene's triangles.

Units and frames (physics/kerr.py): lengths in Schwarzschild radii (M = 1/2, a_K = χ/2), spin along
world +z, Boyer–Lindquist (r, θ, φ) mapped to world axes like spherical coordinates, directions in the
ZAMO frame at a point identified with the world unit vectors (r̂, θ̂, φ̂) there.

The geodesic equations are those of the reference integrator physics.kerr.ray_ode (its docstring
derives them): Carter's separated Hamiltonian in Mino time, the radial momentum stored as w = Δ p_r,
the angular motion as a spherical pendulum m̂(σ) (regular on the polar axis) with the frame-dragging
rotation φ_d about z taken out, integrated in τ with dσ = dτ/(r² + a_K²) (dτ ≈ the affine length, so a
step of h·r is an angle of about h seen from the hole). State y = (r, w, m̂, v, φ_d, t, λ, σ), twelve
numbers, classical RK4 with step dτ = h · min(r, 4 (r − r₊)) (shorter next to the horizon).

Per ray: captured when r < r₊ (1 + 1e-5) (BL coordinates end there); background when it climbs past
R_ESC. Image order: the number of times the ray has passed the axis O–V, i.e. turned back in its
angle a from V̂ (seen from the hole) after closing in on the half-axis behind the hole (a > π/2) or in
front of it (a < π/2); its swept angle is then mπ + a (m even) or (m + 1)π − a (m odd). A Schwarzschild
ray is planar and crosses that axis, so this is its order and azimuth exactly; a Kerr ray is dragged
past the axis instead of through it, and this count follows the Schwarzschild image as the spin is
turned up, where an angular phase would not (the order-1 image of a point in front of a χ = 0.9 hole
has the θ-phase of an order-2 ray). The triangles are tested while the order is one drawn; a ray that
winds further is still followed to the horizon or to R_ESC, so that the shadow's edge does not depend
on the orders drawn (up to MAX_STEPS steps; a ray still held on the photon shell then counts as
background).

A hit records the triangle, its barycentric coordinates, the world point, the direction in which the
light leaves it towards the viewer (ZAMO frame there, from the momentum one RK4 step from the chord's
start to the hit's share of it), the swept angle and the frequency ratio ν_V / ν_P between the ZAMOs
at V and at the hit, 1 / (e^{−ν}(E − ωL)) at P for the photon normalised so that the viewer's ZAMO
measures energy 1.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics.kerr import M, _kerr_scalars
from .kernel import BACKGROUND, CAPTURED, TRIANGLE, _tri_chord

R_ESC = 600.0
HORIZON_STOP = 1e-5  # captured below r₊ (1 + HORIZON_STOP)
MAX_STEPS = 200000

_jit = nb.njit(cache=True, fastmath=False, error_model="numpy")
#: Σ, Δ, A, e^ν, e^ψ, e^{μ₁}, e^{μ₂}, ω of the Boyer–Lindquist metric at (r, θ): physics.kerr's, compiled
_scalars = _jit(_kerr_scalars)


@_jit
def start_state(chi, x0, d, y, c):
    """Backward ray from world point x0 along ZAMO-frame world direction d (where the camera looks):
    fills the state y (12,) and the constants c = (E_k, L_k, K, a²E_k²) of the internal momentum
    k = −p (followed forward in σ)."""
    ak = chi * M
    r0 = math.sqrt(x0[0] ** 2 + x0[1] ** 2 + x0[2] ** 2)
    rho = math.hypot(x0[0], x0[1])
    th = math.atan2(rho, x0[2])
    ph = math.atan2(x0[1], x0[0])
    st, ct, sp, cp = math.sin(th), math.cos(th), math.sin(ph), math.cos(ph)
    rh = (st * cp, st * sp, ct)
    thh = (ct * cp, ct * sp, -st)
    phh = (-sp, cp, 0.0)
    d_r = d[0] * rh[0] + d[1] * rh[1] + d[2] * rh[2]
    d_th = d[0] * thh[0] + d[1] * thh[1] + d[2] * thh[2]
    d_ph = d[0] * phh[0] + d[1] * phh[1]
    sig, dlt, a_, e_nu, e_psi, _, _, omega = _scalars(ak, r0, th)
    k_phi = e_psi * d_ph
    e_k = omega * k_phi - e_nu  # −k_t for k^(a) = (−1, d): past-directed
    l_k = k_phi
    y[0] = r0
    y[1] = math.sqrt(sig * dlt) * d_r
    sq, sa = math.sqrt(sig), math.sqrt(a_ / sig)
    for i in range(3):
        y[2 + i] = rh[i]
        y[5 + i] = sq * d_th * thh[i] + sa * d_ph * phh[i]
    for i in range(8, 12):
        y[i] = 0.0
    v2 = y[5] ** 2 + y[6] ** 2 + y[7] ** 2
    q = v2 - l_k * l_k - (ak * e_k * rh[2]) ** 2
    c[0] = e_k
    c[1] = l_k
    c[2] = q + (l_k - ak * e_k) ** 2
    c[3] = (ak * e_k) ** 2


@_jit
def _rhs(ak, c, y, out):
    """dy/dτ (physics.kerr.ray_ode's equations)."""
    r, w = y[0], y[1]
    mx, my, mz, vx, vy, vz = y[2], y[3], y[4], y[5], y[6], y[7]
    e_k, l_k, kk, a2e2 = c[0], c[1], c[2], c[3]
    rr = r * r
    ra = rr + ak * ak
    u = 1.0 / ra
    dl = rr - 2.0 * M * r + ak * ak
    p = ra * e_k - ak * l_k
    big_r = p * p - dl * kk
    sd = ra * dl
    dw = 2.0 * r * e_k * p - (r - M) * kk + (w * w - big_r) * (r * dl + ra * (r - M)) / sd
    v2 = vx * vx + vy * vy + vz * vz
    f = a2e2 * mz
    cc = f * mz + v2
    out[0] = u * w
    out[1] = u * dw
    out[2] = u * vx
    out[3] = u * vy
    out[4] = u * vz
    out[5] = -u * cc * mx
    out[6] = -u * cc * my
    out[7] = u * (f - cc * mz)
    out[8] = u * ak * (2.0 * M * r * e_k - ak * l_k) / dl
    out[9] = u * (ra * p / dl + ak * (l_k - ak * e_k * (mx * mx + my * my)))
    out[10] = u * (rr + ak * ak * mz * mz)
    out[11] = u


@_jit
def _rk4(ak, c, y, h, k1, k2, k3, k4, tmp, out):
    _rhs(ak, c, y, k1)
    for i in range(12):
        tmp[i] = y[i] + 0.5 * h * k1[i]
    _rhs(ak, c, tmp, k2)
    for i in range(12):
        tmp[i] = y[i] + 0.5 * h * k2[i]
    _rhs(ak, c, tmp, k3)
    for i in range(12):
        tmp[i] = y[i] + h * k3[i]
    _rhs(ak, c, tmp, k4)
    for i in range(12):
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@_jit
def position(y, out):
    """World point of state y: r m̂ turned by φ_d about +z."""
    c, s = math.cos(y[8]), math.sin(y[8])
    out[0] = y[0] * (c * y[2] - s * y[3])
    out[1] = y[0] * (s * y[2] + c * y[3])
    out[2] = y[0] * y[4]


@_jit
def hit_view(ak, c, y, P, out):
    """Unit world direction in which the light leaves the world point P (the position of state y)
    towards the viewer, in the ZAMO frame there, and the ZAMO-to-ZAMO frequency ratio ν_V/ν_P
    (returned)."""
    r = math.sqrt(P[0] ** 2 + P[1] ** 2 + P[2] ** 2)
    th = math.atan2(math.hypot(P[0], P[1]), P[2])
    ct, st = math.cos(th), math.sin(th)
    sig, dlt, a_, e_nu, _, _, _, omega = _scalars(ak, r, th)
    # momentum components along the pendulum's own (θ̂, φ̂) at m̂
    w, mx, my, mz, vx, vy, vz = y[1], y[2], y[3], y[4], y[5], y[6], y[7]
    mr = math.hypot(mx, my)
    if mr > 0.0:
        cphm, sphm = mx / mr, my / mr
    else:
        cphm, sphm = 1.0, 0.0
    mth = math.atan2(mr, mz)
    k_th = vx * math.cos(mth) * cphm + vy * math.cos(mth) * sphm - vz * math.sin(mth)  # v · θ̂(m̂) = k_θ
    l_sin = -vx * sphm + vy * cphm  # v · φ̂(m̂) = L/sin θ
    # ZAMO components of the backward momentum k (up to the common factor 1/k^(t))
    n_r = w / math.sqrt(max(sig * dlt, 1e-300))
    n_th = k_th / math.sqrt(sig)
    n_ph = l_sin * math.sqrt(sig / a_)
    nn = math.sqrt(n_r * n_r + n_th * n_th + n_ph * n_ph)
    ph = math.atan2(P[1], P[0])
    sp, cp = math.sin(ph), math.cos(ph)
    rh = (st * cp, st * sp, ct)
    thh = (ct * cp, ct * sp, -st)
    phh = (-sp, cp, 0.0)
    for i in range(3):
        out[i] = -(n_r * rh[i] + n_th * thh[i] + n_ph * phh[i]) / nn  # the forward photon: −k
    # ZAMO-measured energy of the physical photon at P: e^{−ν}(E − ωL), E = −e_k, L = −l_k
    return e_nu / (-c[0] + omega * c[1])


@_jit
def axis_angle(P, vhat):
    """Angle (radians, 0 … π) between the world point P and the viewer's direction V̂ seen from the hole."""
    cx = P[1] * vhat[2] - P[2] * vhat[1]
    cy = P[2] * vhat[0] - P[0] * vhat[2]
    cz = P[0] * vhat[1] - P[1] * vhat[0]
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), P[0] * vhat[0] + P[1] * vhat[1] + P[2] * vhat[2])


@_jit
def pass_axis(sw, a):
    """Advance the sweep state sw = (angle from V̂ at the step's start, the direction ±1 it moves in,
    passes m) to the angle a at the step's end: a pass is counted where the angle turns back beyond π/2
    (after closing in on the half-axis behind the hole) or below it (in front)."""
    da = a - sw[0]
    if sw[1] > 0.0 and da < 0.0 and sw[0] > 0.5 * math.pi:
        sw[1] = -1.0
        sw[2] += 1.0
    elif sw[1] < 0.0 and da > 0.0 and sw[0] < 0.5 * math.pi:
        sw[1] = 1.0
        sw[2] += 1.0
    sw[0] = a


@_jit
def swept(m, a):
    """The swept angle of a ray after m passes of the axis O–V at angle a from V̂: mπ + a (m even),
    (m + 1)π − a (m odd); the Schwarzschild ray's azimuth in its plane."""
    return m * math.pi + a if m % 2 == 0 else (m + 1) * math.pi - a


@_jit
def trace_ray(chi, V, d, params, omask, tri_p, tri_n, tri_single, tb, stack, out_f, out_i):
    """Trace one backward ray from V along ZAMO-frame direction d; params = (h, sweep of the highest order
    drawn, largest triangle radius, r_min, r_max of the drawn part of primitives). Writes out_f = (a, b,
    x, y, z, vx, vy, vz, swept angle, f) and out_i = (kind, prim, order, 0)."""
    h = params[0]
    sweep = params[1]
    tri_rmax = params[2]
    rlim = params[3:5]
    ak = chi * M
    r_h = M + math.sqrt(M * M - ak * ak)
    r_stop = r_h * (1.0 + HORIZON_STOP)
    work = np.empty((8, 12))  # states at a step's start, end and hit; RK4 stages and scratch
    y, y1, y2, k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7]
    c = np.empty(4)
    pts = np.empty((5, 3))  # chord start and end, its direction, a hit point and its view vector
    P0, P1, D, hit, view = pts[0], pts[1], pts[2], pts[3], pts[4]
    start_state(chi, V, d, y, c)
    vhat = V / math.sqrt(V[0] ** 2 + V[1] ** 2 + V[2] ** 2)
    sw = np.array([0.0, 1.0, 0.0])  # pass_axis state: leaving V, the angle from V̂ grows from 0
    position(y, P0)
    out_i[0] = BACKGROUND
    out_i[1] = -1
    out_i[2] = -1
    out_i[3] = 0  # (no point sprites: the layout of the Schwarzschild kernel's out_i)
    for _ in range(MAX_STEPS):
        r = y[0]
        hh = h * min(r, 4.0 * (r - r_h))
        _rk4(ak, c, y, hh, k1, k2, k3, k4, tmp, y1)
        position(y1, P1)
        m = int(sw[2])  # the chord's image order
        if m * math.pi <= sweep and m < omask.shape[0] and omask[m] and 0.999 * min(y[0], y1[0]) <= tri_rmax:
            for k in range(3):
                D[k] = P1[k] - P0[k]
            best, prim, ta, tb_ = _tri_chord(P0, D, 1.0, rlim, tri_p, tri_n, tri_single, tb[0], tb[1], tb[2],
                                             tb[3], tb[4], tb[5], tb[6], stack)
            if prim >= 0:
                for k in range(3):
                    hit[k] = P0[k] + best * D[k]
                # the state at the hit: one RK4 step of that share of the step's τ from its start
                _rk4(ak, c, y, best * hh, k1, k2, k3, k4, tmp, y2)
                f = hit_view(ak, c, y2, hit, view)
                out_i[0] = TRIANGLE
                out_i[1] = prim
                out_f[0] = ta
                out_f[1] = tb_
                for k in range(3):
                    out_f[2 + k] = hit[k]
                    out_f[5 + k] = view[k]
                out_f[8] = swept(m, axis_angle(hit, vhat))
                out_f[9] = f
                out_i[2] = m
                return
        if y1[0] < r_stop:
            out_i[0] = CAPTURED
            return
        if y1[0] > R_ESC and y1[1] > 0.0:
            out_i[0] = BACKGROUND
            return
        pass_axis(sw, axis_angle(P1, vhat))
        for k in range(12):
            y[k] = y1[k]
        for k in range(3):
            P0[k] = P1[k]
    # undecided after MAX_STEPS (a ray held on the photon shell): background (out_i[0] as set above)


@nb.njit(cache=True, parallel=True, error_model="numpy")
def trace_dirs(chi, V, dirs, params, omask, tri_p, tri_n, tri_single, tb, out_f, out_i):
    """Trace unit world directions dirs (N, 3), ZAMO frame at V (outputs indexed [i, ...]; trace_ray)."""
    for i in nb.prange(dirs.shape[0]):
        stack = np.empty(tb[0].shape[0] + 8, np.int64)
        trace_ray(chi, V, dirs[i], params, omask, tri_p, tri_n, tri_single, tb, stack, out_f[i], out_i[i])
