"""numba kernels of the Kerr viewer tables (tables/kerr.py): rays shot from the viewer on a grid of its
sky, their crossings of the table's spheres, and the inversion of that forward map onto the table's
grid of points by rasterizing the sky grid's triangles.

Frames and units: physics/kerr.py (lengths in Schwarzschild radii, M = 1/2, spin along +z, ZAMO
directions identified with world unit vectors). The viewer's chart of its sky is the azimuthal
equidistant projection about the direction −V̂ of the hole's centre: a direction at angle ψ from −V̂
and position angle ϑ (from the screen's up, the projected spin axis −θ̂_V, towards φ̂_V) has chart
coordinates X = ψ cos ϑ, Y = ψ sin ϑ. A point P is described by (r, φ_P, χ_P): r = |P|, φ_P the angle
P–O–V and χ_P the position angle about V̂ of its part ⟂ V̂ (same reference), so that a Schwarzschild
hole images it at ψ_S(r, φ_P) and position angle χ_P (even orders) or χ_P + π (odd orders).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics.kerr import M
from ..raytrace.kerr_kernel import _rk4, axis_angle, hit_view, pass_axis, position, start_state, swept

_jit = nb.njit(cache=True, fastmath=False, error_model="numpy")

#: Per crossing: P (3), swept angle (raytrace/kerr_kernel.py: ⌊·/π⌋ is the image order), emission
#: direction n (3, world), f = ν_V/ν_P (ZAMOs),
#: affine length from V, radial leg (0 before the turning point, 1 after), valid (1) — CROSS_CHANNELS.
CROSS_CHANNELS = 11
MAX_STEPS = 100000


@_jit
def _record(ak, c, y, hh, frac, m, vhat, k1, k2, k3, k4, tmp, ys, P, view, out, leg):
    """State at share `frac` of the step from y (one RK4 step), after m passes of the axis O–V, written
    as a crossing record."""
    _rk4(ak, c, y, frac * hh, k1, k2, k3, k4, tmp, ys)
    position(ys, P)
    f = hit_view(ak, c, ys, P, view)
    for i in range(3):
        out[i] = P[i]
        out[4 + i] = view[i]
    out[3] = swept(m, axis_angle(P, vhat))
    out[7] = f
    out[8] = ys[10] * -c[0]  # affine length for E = 1 (c[0] = −E of the photon scaled to the viewer's ZAMO)
    out[9] = leg
    out[10] = 1.0


@_jit
def shoot_one(chi, V, d, radii, h, psi_max, out):
    """Follow the backward ray from V along ZAMO-frame direction d; out[j, leg] (CROSS_CHANNELS) records
    where it crosses r = radii[j] on each radial leg while its swept angle is below psi_max (else
    valid 0)."""
    ak = chi * M
    r_h = M + math.sqrt(M * M - ak * ak)
    r_stop = r_h * (1.0 + 1e-5)
    work = np.empty((9, 12))
    y, y1, ys, k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7]
    c = np.empty(4)
    pts = np.empty((2, 3))
    P, view = pts[0], pts[1]
    for j in range(out.shape[0]):
        for leg in range(2):
            out[j, leg, 10] = 0.0
    start_state(chi, V, d, y, c)
    vhat = V / math.sqrt(V[0] ** 2 + V[1] ** 2 + V[2] ** 2)
    sw = np.array([0.0, 1.0, 0.0])  # pass_axis state
    leg = 0
    n = radii.shape[0]
    for _ in range(MAX_STEPS):
        r = y[0]
        hh = h * min(r, 4.0 * (r - r_h))
        _rk4(ak, c, y, hh, k1, k2, k3, k4, tmp, y1)
        r1 = y1[0]
        m = int(sw[2])
        if m * math.pi >= psi_max:
            return
        lo, hi = min(r, r1), max(r, r1)
        # the table radii inside this step (radii ascending); r is monotonic within a step
        j0 = np.searchsorted(radii, lo)
        for j in range(j0, n):
            if radii[j] > hi:
                break
            if hi > lo:
                # share of the step: linear in r, then one secant correction on the sub-step's radius
                frac = (radii[j] - r) / (r1 - r)
                _rk4(ak, c, y, frac * hh, k1, k2, k3, k4, tmp, ys)
                dr = ys[0] - radii[j]
                slope = (r1 - r) if abs(r1 - r) > 0.0 else 1.0
                frac = min(max(frac - dr / slope, 0.0), 1.0)
                _record(ak, c, y, hh, frac, m, vhat, k1, k2, k3, k4, tmp, ys, P, view, out[j, leg], leg)
        if y[1] * y1[1] < 0.0:  # the radial momentum changed sign: past the turning point
            leg = 1
        if r1 < r_stop or (r1 > radii[n - 1] and y1[1] > 0.0):
            return
        position(y1, P)
        pass_axis(sw, axis_angle(P, vhat))
        for k in range(12):
            y[k] = y1[k]


@nb.njit(cache=True, parallel=True, error_model="numpy")
def shoot(chi, V, dirs, radii, h, psi_max, out):
    """shoot_one for every direction dirs (N, 3): out (N, len(radii), 2, CROSS_CHANNELS)."""
    for i in nb.prange(dirs.shape[0]):
        shoot_one(chi, V, dirs[i], radii, h, psi_max, out[i])


@_jit
def _tri_area(a0, a1, b0, b1, c0, c1):
    return 0.5 * ((b0 - a0) * (c1 - a1) - (c0 - a0) * (b1 - a1))


@_jit
def rasterize(u, v, vals, ok, order_of, tri, n_u, n_v, u_max, v_period, order, out, weight):
    """Scatter the forward samples of one table layer onto its (n_u, n_v) grid by rasterizing triangles.

    u, v (N,): the samples' table coordinates (φ_P in [0, u_max], χ_P periodic with v_period); vals
    (N, C): the values interpolated; ok (N,): valid; order_of (N,): their image order; tri (T, 3): the
    sky grid's triangles (sample indices). A triangle is drawn when its three samples are valid, of
    image `order` and span less than a quarter period in v (not round a pole of the (φ_P, χ_P) chart).
    Each grid point (i, j) at u = i·u_max/(n_u − 1), v = j·v_period/n_v inside it gets the barycentric
    mix; out (n_u, n_v, C) and weight (n_u, n_v) are written (weight 1). Where several triangles cover a
    point (a point inside a caustic has several images of one order) the mix with the smallest
    vals[:, 0:2] (the offset from the Schwarzschild image, tables/kerr.py) is kept: the image that the
    Schwarzschild one becomes as the spin is turned up.
    """
    du = u_max / (n_u - 1)
    dv = v_period / n_v
    for t in range(tri.shape[0]):
        a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
        if not (ok[a] and ok[b] and ok[c]):
            continue
        if order_of[a] != order or order_of[b] != order or order_of[c] != order:
            continue
        ua, ub, uc = u[a] / du, u[b] / du, u[c] / du
        va = v[a] / dv
        # unwrap v relative to the first vertex
        vb = v[b] / dv
        vc = v[c] / dv
        half = 0.5 * n_v
        if vb - va > half:
            vb -= n_v
        elif va - vb > half:
            vb += n_v
        if vc - va > half:
            vc -= n_v
        elif va - vc > half:
            vc += n_v
        if max(va, vb, vc) - min(va, vb, vc) > 0.25 * n_v:
            continue
        area = _tri_area(ua, va, ub, vb, uc, vc)
        if area == 0.0:
            continue
        i0 = max(int(math.ceil(min(ua, ub, uc) - 1e-9)), 0)
        i1 = min(int(math.floor(max(ua, ub, uc) + 1e-9)), n_u - 1)
        j0 = int(math.ceil(min(va, vb, vc) - 1e-9))
        j1 = int(math.floor(max(va, vb, vc) + 1e-9))
        for i in range(i0, i1 + 1):
            for jj in range(j0, j1 + 1):
                wa = _tri_area(i, jj, ub, vb, uc, vc) / area
                wb = _tri_area(ua, va, i, jj, uc, vc) / area
                wc = 1.0 - wa - wb
                if wa < -1e-9 or wb < -1e-9 or wc < -1e-9:
                    continue
                j = jj % n_v
                d0 = wa * vals[a, 0] + wb * vals[b, 0] + wc * vals[c, 0]
                d1 = wa * vals[a, 1] + wb * vals[b, 1] + wc * vals[c, 1]
                if weight[i, j] > 0.0 and d0 * d0 + d1 * d1 >= out[i, j, 0] ** 2 + out[i, j, 1] ** 2:
                    continue  # another image of this order, farther from the Schwarzschild one: not kept
                for ch in range(vals.shape[1]):
                    out[i, j, ch] = wa * vals[a, ch] + wb * vals[b, ch] + wc * vals[c, ch]
                weight[i, j] = 1.0
