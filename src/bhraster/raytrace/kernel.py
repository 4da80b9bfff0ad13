"""numba kernels of the reference ray tracer: exact Schwarzschild orbits traced back from the viewer,
straight chords between orbit points intersected with the scene (triangles, line tubes, point discs).

Per pixel (camera's pixel formula inverted at the pixel centre) the world direction d fixes the orbit
plane (spanned by V̂ and d) and ψ = angle(d, −V̂). In that plane, with X̂ = V̂ and Ŷ = the unit part of
d ⟂ V̂, the ray is x(φ) = (cos φ X̂ + sin φ Ŷ)/u(φ), where (units a = 1)

    u'' = −u + (3/2) u²,   u(0) = 1/v,   u'(0) = u0·sqrt(1 − u0)·cot ψ

(= ±sqrt(1/b² − u² + u³), b = v sin ψ / sqrt(1 − 1/v); the sign is that of cos ψ). Along with it we
integrate the Jacobi field w = ∂u/∂ψ (w'' = −w + 3uw, w(0) = 0, w'(0) = −u0 sqrt(1 − u0)/sin²ψ), which
gives the exact local map from world offsets across the ray to offsets on the viewer's sky: in the
orbit plane a change δψ moves the ray across itself by −(w/u²)(r̂·ê)·δψ (ê = n̂ × t̂), out of the plane
a rotation about the axis O–V moves it by (r sin φ / sin ψ)·δχ (n̂ = plane normal, δχ = sky angle).
With the pixel Jacobian of the camera formula this bounds the world size of a pixel along the chord,
which selects the lines and sprites near it; coverage is then decided on their exact images (the
solver's ψ for the chord's image order): lines within width/2 px of the exact image curve (Newton on
the segment parameter), sprites as the rasterizer's discs around the exact image with the exact
magnification. Near the photon sphere one pixel spans world units and the linear map is not accurate
enough to decide coverage (it drew order-1 lattice lines 7 px from their exact images).

Moving viewer: cam = (V, right, up, fwd, β, γ), the camera axes in the viewer's rest frame
(β its 3-velocity in the static frame at V, units of c). A pixel's direction d' (viewer's frame) is
turned into the static-frame direction d that the orbit starts along by the inverse boost; images of
points (lines, sprites) are aberrated forwards, d → d' = (d + (γ²/(γ+1)(β·d) + γ) β)/D with
D = γ (1 + β·d), and the sprites' magnification gets the solid-angle factor 1/D² (project.wgsl).

RK4 with step Δφ = min(h, η·u/|u'|) (a fixed azimuth step, shortened for nearly radial stretches where
u changes fast). Stops: r < 1 + 1e-6 (captured), r > R_ESC going outward (background), φ beyond the
sweep of the highest requested image order (background).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics.solver import solve_one

R_ESC = 600.0
U_CAP = 1.0 / (1.0 + 1e-6)
# kinds of pixel
BACKGROUND, CAPTURED, TRIANGLE, LINE = 0, 1, 2, 3
N_POINT_SLOTS = 8
#: a line or sprite is tested on its exact image when it lies within (its reach + 1 + LIN_MARGIN_PX)
#: pixels' worth of world length (the chord's linear bound, × 1.5) from the chord
LIN_MARGIN_PX = 3.0

_jit = nb.njit(cache=True, fastmath=False, error_model="numpy")
#: the phases of _trace_pixel, inlined into it by Numba (inline="always"): as ordinary calls, the copies of
#: their array arguments at every step make the ray tracer up to 2.4× slower (teapot scene, measured)
_phase = nb.njit(cache=True, fastmath=False, error_model="numpy", inline="always")


@_jit
def _box_hit(lo, hi, o, inv, tmax):
    t0 = 0.0
    t1 = tmax
    for k in range(3):
        a = (lo[k] - o[k]) * inv[k]
        b = (hi[k] - o[k]) * inv[k]
        if a > b:
            a, b = b, a
        if a > t0:
            t0 = a
        if b < t1:
            t1 = b
        if t0 > t1:
            return False
    return True


@_jit
def _tri_chord(P0, D, best, rlim, tri_p, tri_n, tri_single, lo, hi, left, right, start, count, order, stack):
    """Nearest triangle hit of P0 + s·D, s in [0, best), at a radius within rlim = (r_min, r_max) (the
    rasterizer draws the part of a primitive where r is valid). Returns (s, prim, a, b)."""
    inv = (1.0 / D[0], 1.0 / D[1], 1.0 / D[2])
    prim = -1
    ba = 0.0
    bb = 0.0
    sp = 0
    stack[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        node = stack[sp]
        if not _box_hit(lo[node], hi[node], P0, inv, best):
            continue
        if left[node] >= 0:
            stack[sp] = left[node]
            stack[sp + 1] = right[node]
            sp += 2
            continue
        for j in range(start[node], start[node] + count[node]):
            i = order[j]
            e1x = tri_p[i, 1, 0] - tri_p[i, 0, 0]
            e1y = tri_p[i, 1, 1] - tri_p[i, 0, 1]
            e1z = tri_p[i, 1, 2] - tri_p[i, 0, 2]
            e2x = tri_p[i, 2, 0] - tri_p[i, 0, 0]
            e2y = tri_p[i, 2, 1] - tri_p[i, 0, 1]
            e2z = tri_p[i, 2, 2] - tri_p[i, 0, 2]
            px = D[1] * e2z - D[2] * e2y
            py = D[2] * e2x - D[0] * e2z
            pz = D[0] * e2y - D[1] * e2x
            det = e1x * px + e1y * py + e1z * pz
            if det == 0.0:
                continue
            idet = 1.0 / det
            tx = P0[0] - tri_p[i, 0, 0]
            ty = P0[1] - tri_p[i, 0, 1]
            tz = P0[2] - tri_p[i, 0, 2]
            a = (tx * px + ty * py + tz * pz) * idet
            if a < 0.0 or a > 1.0:
                continue
            qx = ty * e1z - tz * e1y
            qy = tz * e1x - tx * e1z
            qz = tx * e1y - ty * e1x
            b = (D[0] * qx + D[1] * qy + D[2] * qz) * idet
            if b < 0.0 or a + b > 1.0:
                continue
            s = (e2x * qx + e2y * qy + e2z * qz) * idet
            if s < 0.0 or s >= best:
                continue
            hr = 0.0
            for k in range(3):
                hr += (P0[k] + s * D[k]) ** 2
            if hr < rlim[0] * rlim[0] or hr > rlim[1] * rlim[1]:
                continue
            if tri_single[i]:
                # seen from the back (the light leaves against the interpolated normal): not drawn
                c = 1.0 - a - b
                dn = 0.0
                for k in range(3):
                    dn += (c * tri_n[i, 0, k] + a * tri_n[i, 1, k] + b * tri_n[i, 2, k]) * D[k]
                if dn > 0.0:
                    continue
            best = s
            prim = i
            ba = a
            bb = b
    return best, prim, ba, bb


@_jit
def _world_per_px(frame, s, jmin):
    """Upper bound of the world length across the ray that one pixel spans, at chord parameter s."""
    u = frame[0] + s * (frame[1] - frame[0])
    w = frame[4] + s * (frame[5] - frame[4])
    phi = frame[6] + s * (frame[7] - frame[6])
    cp = math.cos(phi)
    sph = math.sin(phi)
    rdote = 0.0
    for k in range(3):
        rdote += (cp * frame[17 + k] + sph * frame[20 + k]) * frame[11 + k]
    return (abs(w * rdote) / (u * u) + abs(sph) / (u * frame[23])) / jmin


@_jit
def _to_viewer(sx, sy, sz, cam):
    """Unit sky direction (sx, sy, sz) in the static frame at V -> the moving viewer's frame (aberration,
    β = cam[12:15], γ = cam[15]); returns (x', y', z', D), D = ν_viewer/ν_static = γ (1 + β·d)."""
    g = cam[15]
    bd = cam[12] * sx + cam[13] * sy + cam[14] * sz
    D = g * (1.0 + bd)
    c = g * g / (g + 1.0) * bd + g
    return (sx + c * cam[12]) / D, (sy + c * cam[13]) / D, (sz + c * cam[14]) / D, D


@_jit
def _to_static(d, cam):
    """Unit direction d (3,) in the moving viewer's frame -> the static frame at V, in place (the inverse
    boost, β -> −β)."""
    g = cam[15]
    bd = -(cam[12] * d[0] + cam[13] * d[1] + cam[14] * d[2])
    D = g * (1.0 + bd)
    c = g * g / (g + 1.0) * bd + g
    for j in range(3):
        d[j] = (d[j] - c * cam[12 + j]) / D


@_jit
def _image_pixel(qx, qy, qz, k, cam, params, sol, full):
    """Exact image of the world point Q = (qx, qy, qz) of order k (physics.solver.solve_one, not a table)
    in image pixel coordinates: returns (px, py, ok); sol[0:6] = (ψ, γ, length, time, magnification, b)
    (length and magnification only when full). ok is False when Q has no ray of order k, lies on the axis
    O–V (its image is a ring), or its image is behind the camera."""
    V = cam[0:3]
    v = math.sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2])
    p = math.sqrt(qx * qx + qy * qy + qz * qz)
    cx = qy * V[2] - qz * V[1]
    cy = qz * V[0] - qx * V[2]
    cz = qx * V[1] - qy * V[0]
    qv = qx * V[0] + qy * V[1] + qz * V[2]
    phi = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), qv)
    wx = qx - qv / (v * v) * V[0]
    wy = qy - qv / (v * v) * V[1]
    wz = qz - qv / (v * v) * V[2]
    wl = math.sqrt(wx * wx + wy * wy + wz * wz)
    if wl <= 1e-9 * p:
        return 0.0, 0.0, False
    solve_one(p, phi, v, k, sol, full)
    psi = sol[0]
    if psi != psi:
        return 0.0, 0.0, False
    sg = 1.0 if k % 2 == 0 else -1.0
    a = -math.cos(psi) / v
    b = sg * math.sin(psi) / wl
    # the static-frame sky direction of the image, aberrated to the viewer's frame
    sx, sy, sz, Dv = _to_viewer(a * V[0] + b * wx, a * V[1] + b * wy, a * V[2] + b * wz, cam)
    if full:
        sol[4] = sol[4] / (Dv * Dv)  # magnification in the viewer's frame (dΩ'/dΩ = 1/D²)
    x = sx * cam[3] + sy * cam[4] + sz * cam[5]
    y = sx * cam[6] + sy * cam[7] + sz * cam[8]
    z = sx * cam[9] + sy * cam[10] + sz * cam[11]
    if z <= 1e-6:
        return 0.0, 0.0, False
    W = params[3]
    H = params[5]
    tanh = params[4]
    return (1.0 + x / (z * tanh)) * W / 2.0, (1.0 - y / (z * tanh) * W / H) * H / 2.0, True


@_jit
def _image_view(qx, qy, qz, k, cam, gamma, out):
    """Unit direction (world) in which the light of the order-k image leaves Q towards the viewer, from
    the solver's γ (angle from the outward radial P̂, towards ê = sin φ V̂ − cos φ ŵ for even k)."""
    V = cam[0:3]
    v = math.sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2])
    p = math.sqrt(qx * qx + qy * qy + qz * qz)
    qv = qx * V[0] + qy * V[1] + qz * V[2]
    w = (qx - qv / (v * v) * V[0], qy - qv / (v * v) * V[1], qz - qv / (v * v) * V[2])
    wl = max(math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), 1e-300)
    cphi = qv / (p * v)
    sphi = wl / p
    sg = 1.0 if k % 2 == 0 else -1.0
    for j in range(3):
        ph = (qx, qy, qz)[j] / p
        eh = sphi * V[j] / v - cphi * w[j] / wl
        out[j] = math.cos(gamma) * ph + sg * math.sin(gamma) * eh


@_jit
def _clip_pieces(ax, ay, az, ex, ey, ez, rlim, pieces):
    """Parameter intervals of the segment a + t·e, t in [0, 1], where r_min <= r <= r_max (at most 2,
    written to pieces[0:2, 0:2]); returns their number."""
    ee = ex * ex + ey * ey + ez * ez
    ae = ax * ex + ay * ey + az * ez
    aa = ax * ax + ay * ay + az * az
    lo = 0.0
    hi = 1.0
    # r <= r_max: inside the roots of |a + t e|² = r_max²
    if ee > 0.0:
        disc = ae * ae - ee * (aa - rlim[1] * rlim[1])
        if disc <= 0.0:
            return 0
        sq = math.sqrt(disc)
        lo = max(lo, (-ae - sq) / ee)
        hi = min(hi, (-ae + sq) / ee)
    elif aa > rlim[1] * rlim[1]:
        return 0
    if lo > hi:
        return 0
    # r >= r_min: outside the roots of |a + t e|² = r_min²
    n = 0
    disc = ae * ae - ee * (aa - rlim[0] * rlim[0]) if ee > 0.0 else -1.0
    if disc <= 0.0:
        if ee == 0.0 and aa < rlim[0] * rlim[0]:
            return 0
        pieces[0, 0] = lo
        pieces[0, 1] = hi
        return 1
    sq = math.sqrt(disc)
    t1 = (-ae - sq) / ee
    t2 = (-ae + sq) / ee
    if min(hi, t1) >= lo:
        pieces[n, 0] = lo
        pieces[n, 1] = min(hi, t1)
        n += 1
    if hi >= max(lo, t2):
        pieces[n, 0] = max(lo, t2)
        pieces[n, 1] = hi
        n += 1
    return n


@_jit
def _line_covers(i, t0, k, xp, yp, hw, seg_a, seg_b, cam, params, rlim, sol, pieces):
    """Does the pixel centre (xp, yp) lie within hw pixels of the exact order-k image of segment i?
    The rasterizer's rule (lines.wgsl): a band of half-width hw around the projected curve, extended by
    hw beyond the ends of its drawn part (square ends); the drawn part is where r_min <= r <= r_max.
    Minimises |pixel(a + t·e) − X| over t by Newton steps from t0 (finite-difference tangent).
    Returns (covered, t)."""
    ax = seg_a[i, 0]
    ay = seg_a[i, 1]
    az = seg_a[i, 2]
    ex = seg_b[i, 0] - ax
    ey = seg_b[i, 1] - ay
    ez = seg_b[i, 2] - az
    n = _clip_pieces(ax, ay, az, ex, ey, ez, rlim, pieces)
    for q in range(n):
        lo = pieces[q, 0]
        hi = pieces[q, 1]
        if hi - lo <= 0.0:
            continue
        t = min(max(t0, lo), hi)
        dt = 1e-6 * max(hi - lo, 1e-3)
        ok = True
        fx = 0.0
        fy = 0.0
        gx = 0.0
        gy = 0.0
        for it in range(8):
            px, py, ok = _image_pixel(ax + t * ex, ay + t * ey, az + t * ez, k, cam, params, sol, False)
            if not ok:
                break
            t2 = t + dt if t + dt <= hi else t - dt
            px2, py2, ok = _image_pixel(ax + t2 * ex, ay + t2 * ey, az + t2 * ez, k, cam, params, sol, False)
            if not ok:
                break
            fx = px - xp
            fy = py - yp
            gx = (px2 - px) / (t2 - t)
            gy = (py2 - py) / (t2 - t)
            gg = gx * gx + gy * gy
            if gg <= 0.0:
                break
            tn = t - (fx * gx + fy * gy) / gg
            tn = min(max(tn, t - 0.5 * (hi - lo)), t + 0.5 * (hi - lo))  # damped
            tn = min(max(tn, lo), hi)
            if abs(tn - t) * math.sqrt(gg) < 1e-4:  # converged to 1e-4 px
                t = tn
                px, py, ok = _image_pixel(ax + t * ex, ay + t * ey, az + t * ez, k, cam, params, sol, False)
                fx = px - xp
                fy = py - yp
                break
            t = tn
        if not ok:
            continue
        gl = math.sqrt(gx * gx + gy * gy)
        if gl <= 0.0:
            if fx * fx + fy * fy <= hw * hw:
                return True, t
            continue
        # along / across the curve's tangent at the closest point (square ends at lo and hi)
        along = (fx * gx + fy * gy) / gl
        across = (fx * gy - fy * gx) / gl
        if abs(across) > hw:
            continue
        if t <= lo and along > 0.0 and along > hw:  # X lies before the start of the drawn part
            continue
        if t >= hi and along < 0.0 and -along > hw:
            continue
        if lo < t < hi and abs(along) > hw:  # not converged: no decision
            continue
        return True, t
    return False, t0


@_jit
def _memo_has(memo, key):
    """memo = [count, keys…] (a ring buffer of the last len − 1 keys): is `key` among them?"""
    for q in range(min(memo[0], memo.shape[0] - 1)):
        if memo[1 + q] == key:
            return True
    return False


@_jit
def _memo_add(memo, key):
    memo[1 + memo[0] % (memo.shape[0] - 1)] = key
    memo[0] += 1


@_jit
def _segs_chord(P0, D, best, frame, J, jmin, seg_a, seg_b, seg_hw, seg_kind, magnify, V, hwmax, rrange, rlim,
                k_order, xp, yp, cam, params, sol, pieces, hitq, memo,
                lo, hi, left, right, start, count, order, stack, pts_idx, pts_w, pts_s, pts_view, n_pts):
    """Lines and point sprites near the chord P0 + s·D (of image order k_order, traced back from the
    pixel centre (xp, yp)): returns (s, prim, t, n_pts) of the nearest line hit with s < best (prim −1:
    none; t = parameter along the segment; hitq[0:3] = the line's point, hitq[3:6] = the direction the
    light leaves it), and appends every sprite whose disc covers the pixel centre to pts_* (coverage ×
    gain, chord parameter, view direction). memo: the lines (and orders) already tested negative and the
    sprites already tested for this pixel, skipped.

    Candidates: primitives whose closest approach in world space belongs to this chord and lies within
    (reach + 1 + LIN_MARGIN_PX) pixels' worth of world length (the chord's linear bound, × 1.5).
    Coverage is then decided on the exact image (the solver), because near the photon sphere one pixel
    spans world units and the chord's linear map is not accurate enough there."""
    # fat box of the chord
    rad = 1.5 * max(_world_per_px(frame, 0.0, jmin), _world_per_px(frame, 1.0, jmin))
    blo = (min(P0[0], P0[0] + D[0]), min(P0[1], P0[1] + D[1]), min(P0[2], P0[2] + D[2]))
    bhi = (max(P0[0], P0[0] + D[0]), max(P0[1], P0[1] + D[1]), max(P0[2], P0[2] + D[2]))
    node_pad = rad * (hwmax + 1.0 + LIN_MARGIN_PX)
    # radial range of the chord (a straight chord dips below its ends by ~ r·Δφ²/8 at most)
    r_lo = 0.999 * min(1.0 / frame[0], 1.0 / frame[1])
    r_hi = max(1.0 / frame[0], 1.0 / frame[1])
    if r_lo > rrange[1] + node_pad or r_hi < rrange[0] - node_pad:
        return best, -1, 0.0, n_pts
    prim = -1
    bt = 0.0
    dd = D[0] * D[0] + D[1] * D[1] + D[2] * D[2]
    sp = 0
    stack[0] = 0
    sp = 1
    while sp > 0:
        sp -= 1
        node = stack[sp]
        ok = True
        for k in range(3):
            if lo[node, k] > bhi[k] + node_pad or hi[node, k] < blo[k] - node_pad:
                ok = False
                break
        if not ok:
            continue
        if left[node] >= 0:
            stack[sp] = left[node]
            stack[sp + 1] = right[node]
            sp += 2
            continue
        for j in range(start[node], start[node] + count[node]):
            i = order[j]
            kind = seg_kind[i]
            hw = seg_hw[i]
            reach = (4.0 * hw if (kind == 1 and magnify) else max(hw, 0.5)) + 0.5 if kind == 1 else hw
            r_bound = rad * (reach + 1.0 + LIN_MARGIN_PX)
            skip = False
            for k in range(3):
                if min(seg_a[i, k], seg_b[i, k]) > bhi[k] + r_bound or max(seg_a[i, k], seg_b[i, k]) < blo[k] - r_bound:
                    skip = True
            if skip:
                continue
            ax = seg_a[i, 0] - P0[0]
            ay = seg_a[i, 1] - P0[1]
            az = seg_a[i, 2] - P0[2]
            s0 = (ax * D[0] + ay * D[1] + az * D[2]) / dd  # chord parameter nearest to seg_a
            if kind == 0:
                # closest approach of the chord's line and the segment, in world space (3D)
                ex = seg_b[i, 0] - seg_a[i, 0]
                ey = seg_b[i, 1] - seg_a[i, 1]
                ez = seg_b[i, 2] - seg_a[i, 2]
                bb_ = D[0] * ex + D[1] * ey + D[2] * ez
                cc_ = ex * ex + ey * ey + ez * ez
                dw = -(D[0] * ax + D[1] * ay + D[2] * az)  # D·(P0 − A)
                ew = -(ex * ax + ey * ay + ez * az)        # E·(P0 − A)
                den = dd * cc_ - bb_ * bb_
                t = 0.0
                if den > 1e-12 * dd * cc_:
                    t = (dd * ew - bb_ * dw) / den
                elif cc_ > 0.0:
                    t = ew / cc_
                t = min(max(t, 0.0), 1.0)
                s = (t * bb_ - dw) / dd  # chord parameter of the point nearest to A + t·E
                if s < -0.5 or s > 1.5:  # the approach belongs to another chord (the ray bends: overlap)
                    continue
                sc = min(max(s, 0.0), 1.0)
                if sc >= best:
                    continue
                gx_ = P0[0] + sc * D[0] - seg_a[i, 0] - t * ex
                gy_ = P0[1] + sc * D[1] - seg_a[i, 1] - t * ey
                gz_ = P0[2] + sc * D[2] - seg_a[i, 2] - t * ez
                if gx_ * gx_ + gy_ * gy_ + gz_ * gz_ > r_bound * r_bound:
                    continue
                key = 4 * i + k_order
                if _memo_has(memo, key):  # already found not to cover this pixel at an earlier chord
                    continue
                covered, t = _line_covers(i, t, k_order, xp, yp, hw, seg_a, seg_b, cam, params, rlim, sol, pieces)
                if not covered:
                    _memo_add(memo, key)
                    continue
                best = sc
                prim = i
                bt = t
                for k in range(3):
                    hitq[k] = seg_a[i, k] + t * (seg_b[i, k] - seg_a[i, k])
                _image_pixel(hitq[0], hitq[1], hitq[2], k_order, cam, params, sol, False)
                _image_view(hitq[0], hitq[1], hitq[2], k_order, cam, sol[1], hitq[3:6])
            else:
                if s0 < -0.5 or s0 >= 1.5:  # overlapping neighbours: the memo counts a sprite once
                    continue
                gx_ = ax - s0 * D[0]
                gy_ = ay - s0 * D[1]
                gz_ = az - s0 * D[2]
                if gx_ * gx_ + gy_ * gy_ + gz_ * gz_ > r_bound * r_bound:  # farther than the pixel's reach
                    continue
                key = 4 * i + k_order
                if _memo_has(memo, key):
                    continue
                _memo_add(memo, key)
                # exact image of the sprite's centre and its exact magnification (points.wgsl's rules)
                px, py, okp = _image_pixel(seg_a[i, 0], seg_a[i, 1], seg_a[i, 2], k_order, cam, params, sol,
                                           magnify)
                if not okp:
                    continue
                r0 = hw
                dist = math.sqrt((px - xp) ** 2 + (py - yp) ** 2)
                gain = 1.0
                r = max(r0, 0.5)
                if magnify:
                    mag = sol[4]
                    if mag != mag:
                        mag = 1e4
                    mag = min(max(mag, 0.0), 1e4)
                    r = min(max(r0 * math.sqrt(mag), 0.5), 4.0 * r0)
                    gain = mag * r0 * r0 / (r * r)
                cover = min(max(r + 0.5 - dist, 0.0), 1.0)
                if cover <= 0.0 or n_pts >= pts_idx.shape[0]:
                    continue
                pts_idx[n_pts] = i
                pts_w[n_pts] = cover * gain
                pts_s[n_pts] = min(s0, 1.0 - 1e-12)  # beyond the chord: behind any surface on it
                _image_view(seg_a[i, 0], seg_a[i, 1], seg_a[i, 2], k_order, cam, sol[1], pts_view[n_pts])
                n_pts += 1
    return best, prim, bt, n_pts


@_jit
def _deriv(u, up, w, wp):
    return up, -u + 1.5 * u * u, wp, -w + 3.0 * u * w


@_phase
def _orbit_plane(d, V):
    """(v, X̂, Ŷ, n̂, cos ψ, sin ψ) of the ray leaving the viewer at V (world, Schwarzschild radii) along
    the unit static-frame direction d: X̂ = V̂, Ŷ = the unit part of d ⟂ V̂, n̂ = X̂ × Ŷ the plane's
    normal, ψ = angle(d, −V̂). A radial ray is nudged off the axis (sin ψ = 1e-9, any plane)."""
    v = math.sqrt(V[0] ** 2 + V[1] ** 2 + V[2] ** 2)
    X = V / v
    cpsi = -(d[0] * X[0] + d[1] * X[1] + d[2] * X[2])
    Y = d + cpsi * X  # d − (d·X) X
    sp = math.sqrt(Y[0] ** 2 + Y[1] ** 2 + Y[2] ** 2)
    if sp < 1e-9:  # radial ray: nudge it off the axis (the plane is then arbitrary)
        e = np.array([1.0, 0.0, 0.0]) if abs(X[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e = e - (e[0] * X[0] + e[1] * X[1] + e[2] * X[2]) * X
        e = e / math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
        Y = e
        sp = 1e-9
        cpsi = math.copysign(math.sqrt(1.0 - sp * sp), cpsi)
    else:
        Y = Y / sp
    n = np.empty(3)
    n[0] = X[1] * Y[2] - X[2] * Y[1]
    n[1] = X[2] * Y[0] - X[0] * Y[2]
    n[2] = X[0] * Y[1] - X[1] * Y[0]
    return v, X, Y, n, cpsi, sp


@_phase
def _viewer_direction(cpsi, spsi, X, Y, cam):
    """(d'x, d'y, d'z, D, x, y, z): the ray's direction d = −cos ψ X̂ + sin ψ Ŷ (static frame) aberrated
    to the moving viewer's frame (identity for a static viewer; D = ν_viewer/ν_static), and its
    components (x, y, z) along the camera axes (right, up, forward)."""
    dd = cpsi * (-X) + spsi * Y  # d reconstructed (unit, static frame)
    dmx, dmy, dmz, Dv = _to_viewer(dd[0], dd[1], dd[2], cam)
    x = dmx * cam[3] + dmy * cam[4] + dmz * cam[5]
    y = dmx * cam[6] + dmy * cam[7] + dmz * cam[8]
    z = dmx * cam[9] + dmy * cam[10] + dmz * cam[11]
    return dmx, dmy, dmz, Dv, x, y, z


@_phase
def _ray_pixel(x, y, z, params):
    """Image pixel coordinates (the camera's pixel formula, params[3:6] = (W, tan(fov/2), H)) of the
    camera-frame direction (x, y, z); NaN behind the camera (no line or sprite there)."""
    xpix = math.nan
    ypix = math.nan
    if z > 0.0:
        xpix = (1.0 + x / (z * params[4])) * params[3] / 2.0
        ypix = (1.0 - y / (z * params[4]) * params[3] / params[5]) * params[5] / 2.0
    return xpix, ypix


@_phase
def _pixel_jacobian(X, Y, n, cpsi, spsi, cam, params, dmx, dmy, dmz, Dv, x, y, z, J):
    """J[0:4] = the 2 × 2 Jacobian (pixels per radian) of the pixel coordinates with respect to the sky
    directions e_ψ = sin ψ X̂ + cos ψ Ŷ (column 0) and n̂ (column 1) at the ray's direction, through the
    differential of the aberration, de' = (e + γ²/(γ+1) (β·e) β − γ (β·e) d')/D; (x, y, z) and
    (d', D) from _viewer_direction. Returns its smallest singular value."""
    gv = cam[15]
    kv = gv * gv / (gv + 1.0)
    fpx = params[3] / (2.0 * params[4])
    epsi = spsi * X + cpsi * Y
    for col in range(2):
        e0 = epsi if col == 0 else n
        be = cam[12] * e0[0] + cam[13] * e0[1] + cam[14] * e0[2]
        e_x = (e0[0] + kv * be * cam[12] - gv * be * dmx) / Dv
        e_y = (e0[1] + kv * be * cam[13] - gv * be * dmy) / Dv
        e_z = (e0[2] + kv * be * cam[14] - gv * be * dmz) / Dv
        ex = e_x * cam[3] + e_y * cam[4] + e_z * cam[5]
        ey = e_x * cam[6] + e_y * cam[7] + e_z * cam[8]
        ez = e_x * cam[9] + e_y * cam[10] + e_z * cam[11]
        J[col] = fpx * (ex - x / z * ez) / z
        J[2 + col] = -fpx * (ey - y / z * ez) / z
    a_, b_, c_, d_ = J[0], J[1], J[2], J[3]
    s1 = a_ * a_ + b_ * b_ + c_ * c_ + d_ * d_
    det = abs(a_ * d_ - b_ * c_)
    disc = math.sqrt(max(s1 * s1 - 4.0 * det * det, 0.0))
    return math.sqrt(max(0.5 * (s1 - disc), 1e-30))


@_phase
def _orbit_start(v, cpsi, spsi):
    """(u, u', w, w') at φ = 0 for the viewer at radius v and the angle ψ from −V̂: u = 1/v,
    u' = u √(1 − u) cot ψ, and the Jacobi field w = ∂u/∂ψ = 0, w' = −u √(1 − u)/sin²ψ."""
    u0 = 1.0 / v
    up = u0 * math.sqrt(1.0 - u0) * cpsi / spsi
    wp = -u0 * math.sqrt(1.0 - u0) / (spsi * spsi)
    return u0, up, 0.0, wp


@_phase
def _step_length(h, eta, u, up):
    """Azimuth step Δφ = min(h, η·u/|u'|) (radians): shortened where u changes fast (nearly radial
    stretches), at least 1e-9."""
    hh = h
    if up != 0.0:
        hh = min(h, eta * u / abs(up))
    return max(hh, 1e-9)


@_phase
def _rk4(u, up, w, wp, hh):
    """One RK4 step of azimuth hh (radians) of u'' = −u + (3/2) u² and w'' = −w + 3 u w (u = 1/r)."""
    k1 = _deriv(u, up, w, wp)
    k2 = _deriv(u + 0.5 * hh * k1[0], up + 0.5 * hh * k1[1], w + 0.5 * hh * k1[2], wp + 0.5 * hh * k1[3])
    k3 = _deriv(u + 0.5 * hh * k2[0], up + 0.5 * hh * k2[1], w + 0.5 * hh * k2[2], wp + 0.5 * hh * k2[3])
    k4 = _deriv(u + hh * k3[0], up + hh * k3[1], w + hh * k3[2], wp + hh * k3[3])
    u1 = u + hh / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
    up1 = up + hh / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    w1 = w + hh / 6.0 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
    wp1 = wp + hh / 6.0 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
    return u1, up1, w1, wp1


@_phase
def _chord_end(u, u1, up1, phi, phi1, hh, sweep):
    """(frac, stop): the share of the step from φ to φ1 = φ + hh that the chord keeps, and why the ray
    stops there (CAPTURED at r = 1/U_CAP, BACKGROUND escaping outwards past R_ESC or beyond the
    azimuth sweep of the highest image order; −1: it goes on)."""
    frac = 1.0
    stop = -1
    if u1 >= U_CAP:
        frac = (U_CAP - u) / (u1 - u)
        stop = CAPTURED
    elif u1 <= 1.0 / R_ESC and up1 < 0.0:
        frac = (u - 1.0 / R_ESC) / (u - u1)
        stop = BACKGROUND
    if phi1 > sweep:
        f2 = (sweep - phi) / hh
        if f2 < frac:
            frac = f2
            stop = BACKGROUND
    return min(max(frac, 0.0), 1.0), stop


@_phase
def _chord(P0, u, u1, phi, hh, frac, X, Y, P1, D):
    """(u_e, φ_e, |D|) of the chord from P0 to the orbit point P1 = (cos φ_e X̂ + sin φ_e Ŷ)/u_e at the
    share frac of the step (linear in u); writes P1 and D = P1 − P0 (world, Schwarzschild radii)."""
    ue = u + frac * (u1 - u)
    pe = phi + frac * hh
    re = 1.0 / max(ue, 1e-300)
    cpe = math.cos(pe)
    spe = math.sin(pe)
    for k in range(3):
        P1[k] = re * (cpe * X[k] + spe * Y[k])
        D[k] = P1[k] - P0[k]
    return ue, pe, math.sqrt(D[0] ** 2 + D[1] ** 2 + D[2] ** 2)


@_phase
def _set_chord_frame(frame, n, u, ue, up, up1, w, w1, phi, pe, frac, D, dl):
    """frame[0:14] of the chord (its end values of u, u', w, φ, the unit tangent t̂ = D/|D| and
    ê = n̂ × t̂), read by _world_per_px and _view_at; frame[14:24] (n̂, X̂, Ŷ, sin ψ) stay."""
    frame[0] = u
    frame[1] = ue
    frame[2] = up
    frame[3] = up + frac * (up1 - up)
    frame[4] = w
    frame[5] = w + frac * (w1 - w)
    frame[6] = phi
    frame[7] = pe
    for k in range(3):
        frame[8 + k] = D[k] / dl
    frame[11] = n[1] * frame[10] - n[2] * frame[9]
    frame[12] = n[2] * frame[8] - n[0] * frame[10]
    frame[13] = n[0] * frame[9] - n[1] * frame[8]


@_phase
def _sprites_in_front(n0, n_pts, best, pts_idx, pts_w, pts_s, pts_view):
    """Keeps, of the sprites pts_*[n0:n_pts] this chord added, those in front of its surface hit at chord
    parameter best (the depth test; sprites add up); the freed slots get index −1. Returns the count."""
    m = n0
    for q in range(n0, n_pts):
        if pts_s[q] < best:
            pts_idx[m] = pts_idx[q]
            pts_w[m] = pts_w[q]
            pts_s[m] = pts_s[q]
            for c in range(3):
                pts_view[m, c] = pts_view[q, c]
            m += 1
    for q in range(m, n_pts):
        pts_idx[q] = -1
    return m


@_phase
def _triangle_hit(P0, D, u, ue, params, tri_p, tri_n, tri_single, tb, stack):
    """(s, prim, a, b) of the nearest triangle hit of the chord P0 + s·D (s < 1; prim −1: none), barycentric
    (a, b); only tested when the chord comes within the triangles' largest radius params[9]."""
    if 0.999 * min(1.0 / u, 1.0 / ue) <= params[9]:
        return _tri_chord(P0, D, 1.0, params[10:12], tri_p, tri_n, tri_single, tb[0], tb[1], tb[2], tb[3], tb[4],
                          tb[5], tb[6], stack)
    return 1.0, -1, 0.0, 0.0


@_phase
def _write_hit(kind, prim, best, ta, tb_, n_pts, P0, D, phi, pe, frame, hitq, out_f, out_i):
    """out_i = (kind, prim, order, npts) and out_f = (a, b, hit point, direction the light leaves it
    towards the viewer, azimuth φ) of the surface hit at chord parameter best (chord from φ to pe):
    for a line its own point and exact direction (hitq), for a triangle the chord's point (_view_at)."""
    out_i[0] = kind
    out_i[1] = prim
    out_i[2] = int((phi + best * (pe - phi)) / math.pi)
    out_f[0] = ta
    out_f[1] = tb_
    if kind == LINE:
        for k in range(3):
            out_f[2 + k] = hitq[k]
            out_f[5 + k] = hitq[3 + k]
    else:
        for k in range(3):
            out_f[2 + k] = P0[k] + best * D[k]
        _view_at(P0, D, best, frame, out_f[5:8])
    out_f[8] = phi + best * (pe - phi)
    out_i[3] = n_pts


@_jit
def _trace_pixel(d, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind, magnify,
                 sb, stack, out_f, out_i, pts_idx, pts_w, pts_s, pts_view):
    """Trace one ray; writes out_f = (a, b, x, y, z, vx, vy, vz, phi) and out_i = (kind, prim, order, npts)."""
    V = cam[0:3]
    h = params[0]
    eta = params[1]
    sweep = params[2]
    v, X, Y, n, cpsi, spsi = _orbit_plane(d, V)
    dmx, dmy, dmz, Dv, x, y, z = _viewer_direction(cpsi, spsi, X, Y, cam)
    xpix, ypix = _ray_pixel(x, y, z, params)
    J = np.empty(4)
    jmin = _pixel_jacobian(X, Y, n, cpsi, spsi, cam, params, dmx, dmy, dmz, Dv, x, y, z, J)
    sol = np.empty(6)
    pieces = np.empty((2, 2))
    hitq = np.empty(6)
    memo = np.zeros(65, np.int64)  # [0]: count; then 4·index + order: lines tested negative, sprites tested
    P0 = V.copy()
    P1 = np.empty(3)
    D = np.empty(3)
    frame = np.zeros(24)
    frame[14:17] = n
    frame[17:20] = X
    frame[20:23] = Y
    frame[23] = spsi
    u, up, w, wp = _orbit_start(v, cpsi, spsi)
    phi = 0.0
    out_i[0] = BACKGROUND
    out_i[1] = -1
    out_i[3] = 0
    n_pts = 0
    for _ in range(1000000):
        hh = _step_length(h, eta, u, up)
        u1, up1, w1, wp1 = _rk4(u, up, w, wp, hh)
        phi1 = phi + hh
        frac, stop = _chord_end(u, u1, up1, phi, phi1, hh, sweep)
        ue, pe, dl = _chord(P0, u, u1, phi, hh, frac, X, Y, P1, D)
        if dl > 0.0:
            _set_chord_frame(frame, n, u, ue, up, up1, w, w1, phi, pe, frac, D, dl)
            kmid = int((0.5 * (phi + pe)) / math.pi)
            if kmid < 4 and omask[kmid]:
                best, prim, ta, tb_ = _triangle_hit(P0, D, u, ue, params, tri_p, tri_n, tri_single, tb, stack)
                kind = TRIANGLE if prim >= 0 else BACKGROUND
                n0 = n_pts
                # lines nearer than the triangle (a = the segment parameter); sprites appended to pts_*
                best2, prim2, tt, n_pts = _segs_chord(P0, D, best, frame, J, jmin, seg_a, seg_b, seg_hw, seg_kind,
                                                      magnify, V, params[6], params[7:9], params[10:12], kmid,
                                                      xpix, ypix, cam, params, sol, pieces, hitq, memo,
                                                      sb[0], sb[1], sb[2], sb[3], sb[4], sb[5], sb[6], stack,
                                                      pts_idx, pts_w, pts_s, pts_view, n_pts)
                if prim2 >= 0:
                    best, prim, ta, tb_, kind = best2, prim2, tt, 0.0, LINE
                n_pts = _sprites_in_front(n0, n_pts, best, pts_idx, pts_w, pts_s, pts_view)
                if prim >= 0:
                    _write_hit(kind, prim, best, ta, tb_, n_pts, P0, D, phi, pe, frame, hitq, out_f, out_i)
                    return
        if stop >= 0:
            out_i[0] = stop
            out_i[3] = n_pts
            return
        for k in range(3):
            P0[k] = P1[k]
        u, up, w, wp, phi = u1, up1, w1, wp1, phi1
    out_i[3] = n_pts


@_jit
def _view_at(P0, D, s, frame, out):
    """Unit direction (world) in which the light leaves the point P0 + s·D towards the viewer, in the
    static frame there: −(local direction of the backward ray) = −normalise(−u'/√(1−u) r̂ + u φ̂)."""
    up = frame[2] + s * (frame[3] - frame[2])
    hx = P0[0] + s * D[0]
    hy = P0[1] + s * D[1]
    hz = P0[2] + s * D[2]
    r = math.sqrt(hx * hx + hy * hy + hz * hz)
    u = 1.0 / r
    rh = (hx / r, hy / r, hz / r)
    n = frame[14:17]
    ph = (n[1] * rh[2] - n[2] * rh[1], n[2] * rh[0] - n[0] * rh[2], n[0] * rh[1] - n[1] * rh[0])
    cr = -up / math.sqrt(max(1.0 - u, 1e-300))
    ct = u
    nn = math.sqrt(cr * cr + ct * ct)
    for k in range(3):
        out[k] = -(cr * rh[k] + ct * ph[k]) / nn


@nb.njit(cache=True, parallel=True, error_model="numpy")
def trace_rows(row0, row1, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
               magnify, sb, out_f, out_i, pts_idx, pts_w, pts_view):
    """Trace the pixel centres of rows row0..row1-1. Outputs indexed [row, col, ...]."""
    W = int(params[3])
    H = int(params[5])
    tanh = params[4]
    right = cam[3:6]
    up_ = cam[6:9]
    fwd = cam[9:12]
    for row in nb.prange(row0, row1):
        depth = max(tb[0].shape[0], sb[0].shape[0]) + 8
        stack = np.empty(depth, np.int64)
        pts_s = np.empty(pts_idx.shape[2])
        d = np.empty(3)
        for col in range(W):
            xc = (2.0 * (col + 0.5) / W - 1.0) * tanh
            yc = (1.0 - 2.0 * (row + 0.5) / H) * tanh * H / W
            for k in range(3):
                d[k] = xc * right[k] + yc * up_[k] + fwd[k]
            nd = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
            for k in range(3):
                d[k] /= nd
            _to_static(d, cam)  # the viewer's pixel direction -> the static frame the orbit starts in
            for q in range(pts_idx.shape[2]):
                pts_idx[row, col, q] = -1
            _trace_pixel(d, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
                         magnify, sb, stack, out_f[row, col], out_i[row, col], pts_idx[row, col],
                         pts_w[row, col], pts_s, pts_view[row, col])


@nb.njit(cache=True, parallel=True, error_model="numpy")
def trace_dirs(dirs, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
               magnify, sb, out_f, out_i, pts_idx, pts_w, pts_view):
    """Trace arbitrary unit world directions dirs (N, 3), static frame at V, from the viewer (outputs
    indexed [i, ...])."""
    for i in nb.prange(dirs.shape[0]):
        depth = max(tb[0].shape[0], sb[0].shape[0]) + 8
        stack = np.empty(depth, np.int64)
        pts_s = np.empty(pts_idx.shape[1])
        d = dirs[i].copy()
        _trace_pixel(d, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
                     magnify, sb, stack, out_f[i], out_i[i], pts_idx[i], pts_w[i], pts_s, pts_view[i])
