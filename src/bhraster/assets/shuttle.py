"""Procedural space shuttle orbiter (the paper's Fig. 16; Table 3 scene 8, 27,096 triangles).

Fig. 16 caption: horizontal field of view 38 deg, viewer at ``v = 10``, shuttle centre at
``p_o = 5``, size ``s_o = 2``. These are the numbers of the teapot's Fig. 11, so the default
placement is the same: viewer ``(10, 0, 0)`` looking at the hole, ``up = +z``; the shuttle's
bounding-box centre at ``(-5, 0, 0)`` (behind the hole), its largest dimension (nose to engine bells)
scaled to 2, nose towards ``direction`` (default +y, the image's right), belly down.

No model data is used (the paper's came from a 3D model site; the CC-BY ``shuttle.glb`` in the shared
data needs DracoPy and is not used): the orbiter is lofted from simple sections in metres, roughly to
the real orbiter's proportions (length 37 m, span 24 m, height 17 m) - fuselage with an elliptic nose
and a crew-cabin hump, double-delta wings with NACA-00xx sections and 3.5 deg dihedral, swept fin,
two OMS pods, three main-engine bells and the body flap. Paint: white upper surfaces, black
thermal tiles underneath and on the leading edges, black cockpit windows, grey engines
(``colors`` linear RGB and ``temperature`` in kelvin: white 6,500 K, black 2,000 K, grey 4,000 K).
Default resolution: 27,188 triangles.
"""

from __future__ import annotations

import numpy as np

from ._prims import box, loft
from ..scene.geometry import Geometry, merged, normalize
from ..scene.objects import Material, Mesh

WHITE = ((0.85, 0.85, 0.83), 6500.0)
BLACK = ((0.03, 0.03, 0.03), 2000.0)
GREY = ((0.35, 0.35, 0.37), 4000.0)

FIG16_CENTER = (-5.0, 0.0, 0.0)
FIG16_SIZE = 2.0


def _paint(n, base, rules):
    col = np.tile(np.asarray(base[0], dtype=np.float64), (n, 1))
    tmp = np.full(n, base[1])
    for mask, p in rules:
        col[mask] = p[0]
        tmp[mask] = p[1]
    return col, tmp


def _airfoil(n: int, thickness: float) -> np.ndarray:
    """Closed NACA-00xx section (n, 2) = (chord fraction 0..1, half-thickness), cosine spaced,
    upper surface TE->LE then lower LE->TE (closed trailing edge)."""
    m = n // 2
    beta = np.linspace(0.0, np.pi, m + 1)
    x = 0.5 * (1 - np.cos(beta))  # 0 (LE) .. 1 (TE)
    yt = 5 * thickness * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x ** 2 + 0.2843 * x ** 3
                          - 0.1036 * x ** 4)
    upper = np.stack([x[::-1], yt[::-1]], 1)[:-1]  # TE .. just before LE
    lower = np.stack([x, -yt], 1)[:-1]  # LE .. just before TE
    return np.concatenate([upper, lower])


def _fuselage(n_around, n_along):
    # stations: dense at the nose
    s = np.linspace(0.0, 1.0, n_along + 1)
    x = 0.06 + 32.7 * (s ** 1.6)  # 0.06 .. 32.76 m (nose tip -> aft bulkhead)
    # half-width, top, bottom (m) along x; nose elliptic over the first 7 m
    nose = np.sqrt(np.clip(1 - (1 - np.minimum(x, 7.0) / 7.0) ** 2, 0.0, 1.0))
    half_w = 2.65 * nose
    top = 2.6 * nose + 0.45 * np.exp(-((x - 7.5) / 2.5) ** 2)  # crew cabin hump
    bot = 2.5 * nose
    zc = -0.9 * (1 - nose)  # the nose droops
    th = np.arange(n_around) * (2 * np.pi / n_around)
    c, sn = np.cos(th), np.sin(th)
    e = 2.0 / 3.2  # superellipse exponent (squarish section)
    yy = np.sign(c) * np.abs(c) ** e
    zz = np.sign(sn) * np.abs(sn) ** e
    X = np.repeat(x[:, None], n_around, 1)
    Y = half_w[:, None] * yy[None, :]
    Z = zc[:, None] + np.where(zz[None, :] > 0, top[:, None], bot[:, None]) * zz[None, :]
    rings = np.stack([X, Y, Z], -1)
    pos, idx, nrm = loft(rings)
    n = len(pos)
    rel_z = pos[:, 2] - np.interp(pos[:, 0], x, zc)
    under = rel_z < -0.35 * np.interp(pos[:, 0], x, np.maximum(bot, 1e-6))
    nosecap = pos[:, 0] < 1.6
    tz = np.interp(pos[:, 0], x, top)
    win = (pos[:, 0] > 4.4) & (pos[:, 0] < 5.9) & (rel_z > 0.55 * tz) & (np.abs(pos[:, 1]) < 2.0)
    win |= (pos[:, 0] > 6.2) & (pos[:, 0] < 7.0) & (rel_z > 0.55 * tz) & (rel_z < 0.8 * tz)
    col, tmp = _paint(n, WHITE, [(under | nosecap, BLACK), (win, BLACK)])
    return Geometry(pos, idx, normals=nrm, colors=col, temperatures=tmp)


def _wing(side, n_sec, n_foil):
    y = np.linspace(1.0, 11.9, n_sec + 1)
    x_le = np.interp(y, [1.0, 2.6, 4.4, 11.9], [11.0, 12.0, 21.0, 28.3])
    x_te = np.interp(y, [1.0, 11.9], [32.6, 32.0])
    chord = x_te - x_le
    t = np.interp(y, [1.0, 11.9], [1.4, 0.45])  # absolute max thickness (m)
    dihedral = np.tan(np.radians(3.5))
    z0 = -1.6 + (y - 1.0) * dihedral
    foil = _airfoil(n_foil, 1.0)
    rings = np.empty((len(y), len(foil), 3))
    half = np.abs(foil[:, 1]).max()  # section scaled so that its max thickness is t
    for i in range(len(y)):
        rings[i, :, 0] = x_le[i] + chord[i] * foil[:, 0]
        rings[i, :, 1] = side * y[i]
        rings[i, :, 2] = z0[i] + foil[:, 1] / half * 0.5 * t[i]
    pos, idx, nrm = loft(rings)
    n = len(pos)
    # lower surface, leading edge: tiles
    k = len(foil)
    lower_mask = np.zeros(n, bool)
    grid_n = len(y) * k
    lower_ids = np.arange(grid_n).reshape(len(y), k)[:, k // 2:]
    lower_mask[lower_ids.ravel()] = True
    le = np.zeros(n, bool)
    chord_pos = np.tile(foil[:, 0], len(y))
    le[:grid_n] = chord_pos < 0.03
    col, tmp = _paint(n, WHITE, [(lower_mask | le, BLACK)])
    return Geometry(pos, idx, normals=nrm, colors=col, temperatures=tmp)


def _fin(n_sec, n_foil):
    z = np.linspace(1.8, 10.9, n_sec + 1)
    x_le = np.interp(z, [1.8, 2.9, 10.9], [23.2, 24.0, 31.6])
    x_te = np.interp(z, [1.8, 10.9], [33.0, 35.2])
    chord = x_te - x_le
    t = np.interp(z, [1.8, 10.9], [0.9, 0.35])
    foil = _airfoil(n_foil, 1.0)
    half = np.abs(foil[:, 1]).max()
    rings = np.empty((len(z), len(foil), 3))
    for i in range(len(z)):
        rings[i, :, 0] = x_le[i] + chord[i] * foil[:, 0]
        rings[i, :, 1] = foil[:, 1] / half * 0.5 * t[i]
        rings[i, :, 2] = z[i]
    pos, idx, nrm = loft(rings)
    n = len(pos)
    le = np.zeros(n, bool)
    le[: len(z) * len(foil)] = np.tile(foil[:, 0], len(z)) < 0.02
    col, tmp = _paint(n, WHITE, [(le, GREY)])
    return Geometry(pos, idx, normals=nrm, colors=col, temperatures=tmp)


def _oms_pod(side, n_around, n_along):
    s = np.linspace(0.0, 1.0, n_along + 1)
    x = 24.0 + 9.6 * s
    r = np.sqrt(np.clip(1 - (1 - np.minimum(x - 24.0, 3.0) / 3.0) ** 2, 0.0, 1.0))
    r = np.maximum(r, 0.02)
    th = np.arange(n_around) * (2 * np.pi / n_around)
    X = np.repeat(x[:, None], n_around, 1)
    Y = side * 1.75 + 1.15 * r[:, None] * np.cos(th)[None, :]
    Z = 2.0 + 0.95 * r[:, None] * np.sin(th)[None, :]
    pos, idx, nrm = loft(np.stack([X, Y, Z], -1))
    col, tmp = _paint(len(pos), WHITE, [])
    return Geometry(pos, idx, normals=nrm, colors=col, temperatures=tmp)


def _engine(y, z, n_around, n_along, scale=1.0):
    s = np.linspace(0.0, 1.0, n_along + 1)
    x = 32.4 + 3.9 * scale * s
    r = scale * (0.45 + 0.75 * s ** 0.8)
    th = np.arange(n_around) * (2 * np.pi / n_around)
    X = np.repeat(x[:, None], n_around, 1)
    Y = y + r[:, None] * np.cos(th)[None, :]
    Z = z + r[:, None] * np.sin(th)[None, :]
    pos, idx, nrm = loft(np.stack([X, Y, Z], -1), close_start=True, close_end=True)
    col, tmp = _paint(len(pos), GREY, [])
    return Geometry(pos, idx, normals=nrm, colors=col, temperatures=tmp)


def space_shuttle(center=FIG16_CENTER, size: float = FIG16_SIZE, direction=(0.0, 1.0, 0.0),
                  up=(0.0, 0.0, 1.0), detail: float = 1.0) -> Mesh:
    """The orbiter as one painted Mesh (default about 27k triangles; ``detail`` scales the number of
    sections roughly linearly in each direction). Geometry groups: fuselage, wing_l, wing_r, fin,
    oms_l, oms_r, engine0..2, body_flap."""
    d = float(detail)
    na = max(8, int(round(64 * d)))
    parts = [
        _fuselage(na, max(8, int(round(90 * d)))),
        _wing(-1.0, max(4, int(round(32 * d))), max(12, 2 * int(round(28 * d)))),
        _wing(+1.0, max(4, int(round(32 * d))), max(12, 2 * int(round(28 * d)))),
        _fin(max(4, int(round(26 * d))), max(12, 2 * int(round(20 * d)))),
        _oms_pod(-1.0, max(8, int(round(36 * d))), max(4, int(round(24 * d)))),
        _oms_pod(+1.0, max(8, int(round(36 * d))), max(4, int(round(24 * d)))),
        _engine(0.0, 1.05, max(8, int(round(36 * d))), max(3, int(round(10 * d)))),
        _engine(-1.35, -0.85, max(8, int(round(36 * d))), max(3, int(round(10 * d)))),
        _engine(+1.35, -0.85, max(8, int(round(36 * d))), max(3, int(round(10 * d)))),
        box((33.6, 0.0, -2.15), (1.3, 3.1, 0.22), color=BLACK[0], temperature=BLACK[1]),
    ]
    names = ["fuselage", "wing_l", "wing_r", "fin", "oms_l", "oms_r", "engine0", "engine1",
             "engine2", "body_flap"]
    m = merged(parts, names)
    # local: x nose -> tail, y left (port) -> right? (wing_r at +y), z up.  World: nose along
    # ``direction``, so local -x -> direction.
    ex = -normalize(np.asarray(direction, dtype=np.float64))
    ez = np.asarray(up, dtype=np.float64)
    ez = normalize(ez - np.dot(ez, ex) * ex)
    ey = np.cross(ez, ex)
    rot = np.stack([ex, ey, ez], axis=1)
    p = m.positions
    lo, hi = p.min(0), p.max(0)
    scale = float(size) / float((hi - lo).max())
    p = (p - 0.5 * (lo + hi)) * scale
    world = p @ rot.T + np.asarray(center, dtype=np.float64)
    return Mesh(Geometry(world, m.indices, normals=normalize(m.normals @ rot.T), colors=m.colors,
                         temperatures=m.temperatures, groups=m.groups), Material(temperature=None))
