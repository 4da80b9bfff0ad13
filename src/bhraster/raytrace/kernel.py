"""numba kernels of the reference ray tracer: exact Schwarzschild orbits traced back from the viewer,
straight chords between orbit points intersected with the scene (triangles, line tubes, point discs).

Per pixel (BRIEF camera formula inverted at the pixel centre) the world direction d fixes the orbit
plane (spanned by V̂ and d) and ψ = angle(d, −V̂). In that plane, with X̂ = V̂ and Ŷ = the unit part of
d ⟂ V̂, the ray is x(φ) = (cos φ X̂ + sin φ Ŷ)/u(φ), where (units a = 1)

    u'' = −u + (3/2) u²,   u(0) = 1/v,   u'(0) = u0·sqrt(1 − u0)·cot ψ

(= ±sqrt(1/b² − u² + u³), b = v sin ψ / sqrt(1 − 1/v); the sign is that of cos ψ). Along with it we
integrate the Jacobi field w = ∂u/∂ψ (w'' = −w + 3uw, w(0) = 0, w'(0) = −u0 sqrt(1 − u0)/sin²ψ), which
gives the exact local map from world offsets across the ray to offsets on the viewer's sky: in the
orbit plane a change δψ moves the ray across itself by −(w/u²)(r̂·ê)·δψ (ê = n̂ × t̂), out of the plane
a rotation about the axis O–V moves it by (r sin φ / sin ψ)·δχ (n̂ = plane normal, δχ = sky angle).
With the pixel Jacobian of the camera formula this converts a world offset to pixels — used to give
lines their `width_px` and point sprites their `size_px` on screen, and the sprites' magnification.

RK4 with step Δφ = min(h, η·u/|u'|) (a fixed azimuth step, shortened for nearly radial stretches where
u changes fast). Stops: r < 1 + 1e-6 (captured), r > R_ESC going outward (background), φ beyond the
sweep of the highest requested image order (background).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

R_ESC = 600.0
U_CAP = 1.0 / (1.0 + 1e-6)
# kinds of pixel
BACKGROUND, CAPTURED, TRIANGLE, LINE = 0, 1, 2, 3
N_POINT_SLOTS = 8

_jit = nb.njit(cache=True, fastmath=False, error_model="numpy")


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
def _tri_chord(P0, D, best, tri_p, tri_n, tri_single, lo, hi, left, right, start, count, order, stack):
    """Nearest triangle hit of P0 + s·D, s in [0, best). Returns (s, prim, a, b)."""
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
def _to_pixels(dx, dy, dz, frame, s, J):
    """Pixel offset (2,) of a world offset (dx, dy, dz) across the ray at chord parameter s.
    frame: chord state rows (see _trace_pixel)."""
    u = frame[0] + s * (frame[1] - frame[0])
    w = frame[4] + s * (frame[5] - frame[4])
    phi = frame[6] + s * (frame[7] - frame[6])
    # frame[8:11] = t̂, [11:14] = ê, [14:17] = n̂, [17:20] = X̂, [20:23] = Ŷ, [23] = sin ψ
    cp = math.cos(phi)
    sph = math.sin(phi)
    rdote = 0.0
    de = 0.0
    dn = 0.0
    for k in range(3):
        rk = cp * frame[17 + k] + sph * frame[20 + k]
        rdote += rk * frame[11 + k]
    de = dx * frame[11] + dy * frame[12] + dz * frame[13]
    dn = dx * frame[14] + dy * frame[15] + dz * frame[16]
    gpsi = -(w / (u * u)) * rdote
    gchi = sph / (u * frame[23])
    if gpsi == 0.0:
        gpsi = 1e-300
    if gchi == 0.0:
        gchi = 1e-300
    a = de / gpsi
    c = dn / gchi
    return J[0] * a + J[1] * c, J[2] * a + J[3] * c, abs(gpsi), abs(gchi)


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
def _segs_chord(P0, D, best, frame, J, jmin, seg_a, seg_b, seg_hw, seg_kind, magnify, V, hwmax, rrange,
                lo, hi, left, right, start, count, order, stack, pts_idx, pts_w, pts_s, n_pts, phase):
    """Lines and point sprites near the chord P0 + s·D: returns (s, prim, t, n_pts) of the nearest line
    hit with s < best (prim −1: none; t = parameter along the segment), and appends every sprite whose
    disc covers the pixel centre to pts_* (its coverage × gain, and its chord parameter)."""
    # fat box of the chord
    rad = 1.5 * max(_world_per_px(frame, 0.0, jmin), _world_per_px(frame, 1.0, jmin))
    blo = (min(P0[0], P0[0] + D[0]), min(P0[1], P0[1] + D[1]), min(P0[2], P0[2] + D[2]))
    bhi = (max(P0[0], P0[0] + D[0]), max(P0[1], P0[1] + D[1]), max(P0[2], P0[2] + D[2]))
    node_pad = rad * (hwmax + 1.0)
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
            r_bound = rad * (hw + 1.0) * (4.0 if (kind == 1 and magnify) else 1.0)
            skip = False
            for k in range(3):
                if min(seg_a[i, k], seg_b[i, k]) > bhi[k] + r_bound or max(seg_a[i, k], seg_b[i, k]) < blo[k] - r_bound:
                    skip = True
            if skip:
                continue
            ax = seg_a[i, 0] - P0[0]
            ay = seg_a[i, 1] - P0[1]
            az = seg_a[i, 2] - P0[2]
            # approximate chord parameter of the candidate, for the frame
            s0 = (ax * D[0] + ay * D[1] + az * D[2]) / dd
            sc = min(max(s0, 0.0), 1.0)
            qx, qy, gp, gc = _to_pixels(ax - sc * D[0], ay - sc * D[1], az - sc * D[2], frame, sc, J)
            if kind == 0:
                ex = seg_b[i, 0] - seg_a[i, 0]
                ey = seg_b[i, 1] - seg_a[i, 1]
                ez = seg_b[i, 2] - seg_a[i, 2]
                mx, my, _, _ = _to_pixels(ex, ey, ez, frame, sc, J)
                mm = mx * mx + my * my
                t = 0.0
                if mm > 1e-30:
                    t = -(qx * mx + qy * my) / mm
                    t = min(max(t, 0.0), 1.0)
                # refine the frame at the closest point, once
                lx = ax + t * ex
                ly = ay + t * ey
                lz = az + t * ez
                s = (lx * D[0] + ly * D[1] + lz * D[2]) / dd
                if s < -0.02 or s > 1.02:
                    continue
                sc = min(max(s, 0.0), 1.0)
                qx, qy, _, _ = _to_pixels(ax - sc * D[0], ay - sc * D[1], az - sc * D[2], frame, sc, J)
                mx, my, _, _ = _to_pixels(ex, ey, ez, frame, sc, J)
                mm = mx * mx + my * my
                if mm > 1e-30:
                    t = -(qx * mx + qy * my) / mm
                    t = min(max(t, 0.0), 1.0)
                dx = qx + t * mx
                dy = qy + t * my
                if dx * dx + dy * dy > hw * hw:
                    continue
                if sc >= best:
                    continue
                best = sc
                prim = i
                bt = t
            else:
                if s0 < 0.0 or s0 >= 1.0:
                    continue
                r0 = hw
                dist = math.sqrt(qx * qx + qy * qy)
                gain = 1.0
                r = max(r0, 0.5)
                if magnify:
                    ddx = seg_a[i, 0] - V[0]
                    ddy = seg_a[i, 1] - V[1]
                    ddz = seg_a[i, 2] - V[2]
                    mag = (ddx * ddx + ddy * ddy + ddz * ddz) / max(gp * gc, 1e-300)
                    mag = min(max(mag, 0.0), 1e4)
                    r = min(max(r0 * math.sqrt(mag), 0.5), 4.0 * r0)
                    gain = mag * r0 * r0 / (r * r)
                cover = min(max(r + 0.5 - dist, 0.0), 1.0)
                if cover <= 0.0 or n_pts >= pts_idx.shape[0]:
                    continue
                pts_idx[n_pts] = i
                pts_w[n_pts] = cover * gain
                pts_s[n_pts] = s0
                n_pts += 1
    return best, prim, bt, n_pts


@_jit
def _deriv(u, up, w, wp):
    return up, -u + 1.5 * u * u, wp, -w + 3.0 * u * w


@_jit
def _trace_pixel(d, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind, magnify,
                 sb, stack, out_f, out_i, pts_idx, pts_w, pts_s, pts_view):
    """Trace one ray; writes out_f = (a, b, x, y, z, vx, vy, vz, phi) and out_i = (kind, prim, order, npts)."""
    V = cam[0:3]
    h = params[0]
    eta = params[1]
    sweep = params[2]
    W = params[3]
    tanh = params[4]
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
    spsi = sp
    n = np.empty(3)
    n[0] = X[1] * Y[2] - X[2] * Y[1]
    n[1] = X[2] * Y[0] - X[0] * Y[2]
    n[2] = X[0] * Y[1] - X[1] * Y[0]
    # pixel Jacobian on the sky, columns: e_psi = sin ψ X̂ + cos ψ Ŷ, and n̂
    right = cam[3:6]
    up_ = cam[6:9]
    fwd = cam[9:12]
    dd = cpsi * (-X) + spsi * Y  # d reconstructed (unit)
    x = dd[0] * right[0] + dd[1] * right[1] + dd[2] * right[2]
    y = dd[0] * up_[0] + dd[1] * up_[1] + dd[2] * up_[2]
    z = dd[0] * fwd[0] + dd[1] * fwd[1] + dd[2] * fwd[2]
    fpx = W / (2.0 * tanh)
    epsi = spsi * X + cpsi * Y
    J = np.empty(4)
    for col in range(2):
        e = epsi if col == 0 else n
        ex = e[0] * right[0] + e[1] * right[1] + e[2] * right[2]
        ey = e[0] * up_[0] + e[1] * up_[1] + e[2] * up_[2]
        ez = e[0] * fwd[0] + e[1] * fwd[1] + e[2] * fwd[2]
        J[col] = fpx * (ex - x / z * ez) / z
        J[2 + col] = -fpx * (ey - y / z * ez) / z
    # smallest singular value of J
    a_, b_, c_, d_ = J[0], J[1], J[2], J[3]
    s1 = a_ * a_ + b_ * b_ + c_ * c_ + d_ * d_
    det = abs(a_ * d_ - b_ * c_)
    disc = math.sqrt(max(s1 * s1 - 4.0 * det * det, 0.0))
    jmin = math.sqrt(max(0.5 * (s1 - disc), 1e-30))

    u0 = 1.0 / v
    u = u0
    up = u0 * math.sqrt(1.0 - u0) * cpsi / spsi
    w = 0.0
    wp = -u0 * math.sqrt(1.0 - u0) / (spsi * spsi)
    phi = 0.0
    P0 = V.copy()
    P1 = np.empty(3)
    D = np.empty(3)
    frame = np.zeros(24)
    frame[14:17] = n
    frame[17:20] = X
    frame[20:23] = Y
    frame[23] = spsi
    out_i[0] = BACKGROUND
    out_i[1] = -1
    out_i[3] = 0
    n_pts = 0
    for _ in range(1000000):
        hh = h
        if up != 0.0:
            hh = min(h, eta * u / abs(up))
        hh = max(hh, 1e-9)
        k1 = _deriv(u, up, w, wp)
        k2 = _deriv(u + 0.5 * hh * k1[0], up + 0.5 * hh * k1[1], w + 0.5 * hh * k1[2], wp + 0.5 * hh * k1[3])
        k3 = _deriv(u + 0.5 * hh * k2[0], up + 0.5 * hh * k2[1], w + 0.5 * hh * k2[2], wp + 0.5 * hh * k2[3])
        k4 = _deriv(u + hh * k3[0], up + hh * k3[1], w + hh * k3[2], wp + hh * k3[3])
        u1 = u + hh / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        up1 = up + hh / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        w1 = w + hh / 6.0 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        wp1 = wp + hh / 6.0 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        phi1 = phi + hh
        # where does this chord end?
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
        frac = min(max(frac, 0.0), 1.0)
        ue = u + frac * (u1 - u)
        pe = phi + frac * hh
        re = 1.0 / max(ue, 1e-300)
        cpe = math.cos(pe)
        spe = math.sin(pe)
        for k in range(3):
            P1[k] = re * (cpe * X[k] + spe * Y[k])
            D[k] = P1[k] - P0[k]
        dl = math.sqrt(D[0] ** 2 + D[1] ** 2 + D[2] ** 2)
        if dl > 0.0:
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
            # ê = n̂ × t̂
            frame[11] = n[1] * frame[10] - n[2] * frame[9]
            frame[12] = n[2] * frame[8] - n[0] * frame[10]
            frame[13] = n[0] * frame[9] - n[1] * frame[8]
            kmid = int((0.5 * (phi + pe)) / math.pi)
            if kmid < 4 and omask[kmid]:
                best, prim, ta, tb_ = 1.0, -1, 0.0, 0.0
                if 0.999 * min(1.0 / u, 1.0 / ue) <= params[9]:
                    best, prim, ta, tb_ = _tri_chord(P0, D, 1.0, tri_p, tri_n, tri_single, tb[0], tb[1], tb[2], tb[3],
                                                  tb[4], tb[5], tb[6], stack)
                kind = TRIANGLE if prim >= 0 else BACKGROUND
                n0 = n_pts
                best2, prim2, tt, n_pts = _segs_chord(P0, D, best, frame, J, jmin, seg_a, seg_b, seg_hw, seg_kind,
                                                      magnify, V, params[6], params[7:9], sb[0], sb[1], sb[2], sb[3], sb[4],
                                                      sb[5], sb[6], stack, pts_idx, pts_w, pts_s, n_pts, 0)
                if prim2 >= 0:
                    best, prim, ta, tb_, kind = best2, prim2, tt, 0.0, LINE
                # sprites: only those in front of this chord's surface hit (depth test, additive)
                m = n0
                for q in range(n0, n_pts):
                    if pts_s[q] < best:
                        pts_idx[m] = pts_idx[q]
                        pts_w[m] = pts_w[q]
                        pts_s[m] = pts_s[q]
                        _view_at(P0, D, pts_s[m], frame, pts_view[m])
                        m += 1
                for q in range(m, n_pts):
                    pts_idx[q] = -1
                n_pts = m
                if prim >= 0:
                    out_i[0] = kind
                    out_i[1] = prim
                    out_i[2] = int((phi + best * (pe - phi)) / math.pi)
                    out_f[0] = ta
                    out_f[1] = tb_
                    for k in range(3):
                        out_f[2 + k] = P0[k] + best * D[k]
                    _view_at(P0, D, best, frame, out_f[5:8])
                    out_f[8] = phi + best * (pe - phi)
                    out_i[3] = n_pts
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
            for q in range(pts_idx.shape[2]):
                pts_idx[row, col, q] = -1
            _trace_pixel(d, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
                         magnify, sb, stack, out_f[row, col], out_i[row, col], pts_idx[row, col],
                         pts_w[row, col], pts_s, pts_view[row, col])


@nb.njit(cache=True, parallel=True, error_model="numpy")
def trace_dirs(dirs, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
               magnify, sb, out_f, out_i, pts_idx, pts_w, pts_view):
    """Trace arbitrary unit world directions dirs (N, 3) from the viewer (outputs indexed [i, ...])."""
    for i in nb.prange(dirs.shape[0]):
        depth = max(tb[0].shape[0], sb[0].shape[0]) + 8
        stack = np.empty(depth, np.int64)
        pts_s = np.empty(pts_idx.shape[1])
        d = dirs[i].copy()
        _trace_pixel(d, cam, params, omask, tri_p, tri_n, tri_single, tb, seg_a, seg_b, seg_hw, seg_kind,
                     magnify, sb, stack, out_f[i], out_i[i], pts_idx[i], pts_w[i], pts_s, pts_view[i])
