"""Procedural "space train" of nine cars (part of the paper's Fig. 17; Table 3 scene 9,
429,876 triangles in the paper, whose model was the Japanese sleeper "Sakura").

Fig. 17 caption: horizontal field of view 60 deg, viewer at ``v = 10``, train centre at
``p_o = 5``, length 18, width 0.2. Default placement: viewer ``(10, 0, 0)`` looking at the hole;
the train is straight, its axis along +y (the image's right; the locomotive leads at +y), rail level
parallel to the x-y plane, and the centre of its bounding box at ``center`` (default
``(-5, 0, 0)``: behind the hole, so that it is lensed into an arc; the train is 0.32 high). Note that an accretion disc in the plane z = 0 cuts through a train centred at z = 0: lift the
train (e.g. ``center=(-5, 0, 0.6)``) or tilt it (``up``) when combining them.

Everything is generated here (no external model data; the FlightGear models are GPL and are not
used): a locomotive (an EF66-like electric with a slanted nose, wrap-around windscreen, side
louvres, headlights, two pantographs and three bogies) and eight sleeping cars (blue body with three
white stripes, grey roof with ventilators, recessed windows, two bogies, under-floor boxes), joined
by gangway bellows and couplers. Each body is a lofted rounded profile with ``n_profile`` points
around and ``n_along`` steps along the car; the windows are inset by recessing the side
vertices, which is what the fine grid is for. Defaults give 429,332 triangles.

Colours: ``Geometry.colors`` (linear RGB albedo per vertex) and ``Geometry.temperatures`` (kelvin,
a black-body stand-in for the same colour: blue body 15,000 K, white 6,500 K, roof 7,500 K, windows
and running gear 2,500-3,000 K, cream nose 4,500 K, lights 5,500 K). The geometry's ``groups`` map part names
(``car0.body``, ``car0.bogies`` ...; car 0 is the locomotive) to triangle ranges.
"""

from __future__ import annotations

import numpy as np

from ._prims import box, cylinder, loft
from ..scene.geometry import Geometry, merged, normalize
from ..scene.objects import Material, Mesh

# paint: (linear RGB albedo, black-body temperature K)
BLUE = ((0.015, 0.04, 0.30), 15000.0)
WHITE = ((0.80, 0.80, 0.78), 6500.0)
ROOF = ((0.30, 0.31, 0.33), 7500.0)
GLASS = ((0.02, 0.03, 0.05), 3000.0)
GEAR = ((0.04, 0.04, 0.04), 2500.0)
CREAM = ((0.80, 0.66, 0.40), 4500.0)
LIGHT = ((1.00, 0.95, 0.80), 5500.0)
METAL = ((0.45, 0.45, 0.45), 6000.0)
LOUVRE = ((0.06, 0.08, 0.16), 9000.0)

FIG17_CENTER = (-5.0, 0.0, 0.0)
TRAIN_LENGTH = 18.0
TRAIN_WIDTH = 0.2

# body cross-section (local y across, z up; rail top z = 0)
_Z_FLOOR = 0.055
_Z_SIDE = 0.215
_Z_CROWN = 0.262
_R_CORNER = 0.012
_WHEEL_R = 0.028


def _profile(n: int, half_w: float) -> np.ndarray:
    """Closed profile (n, 2) = (y, z): flat bottom, rounded lower corners, vertical sides,
    elliptical roof; sampled uniformly by arc length, starting at the bottom centre."""
    pts = []
    rc = _R_CORNER
    m = 400
    pts.append(np.stack([np.linspace(0, half_w - rc, m), np.full(m, _Z_FLOOR)], 1))
    a = np.linspace(-np.pi / 2, 0, m)
    pts.append(np.stack([half_w - rc + rc * np.cos(a), _Z_FLOOR + rc + rc * np.sin(a)], 1))
    pts.append(np.stack([np.full(m, half_w), np.linspace(_Z_FLOOR + rc, _Z_SIDE, m)], 1))
    th = np.linspace(0, np.pi, 2 * m)
    pts.append(np.stack([half_w * np.cos(th), _Z_SIDE + (_Z_CROWN - _Z_SIDE) * np.sin(th)], 1))
    pts.append(np.stack([np.full(m, -half_w), np.linspace(_Z_SIDE, _Z_FLOOR + rc, m)], 1))
    a = np.linspace(np.pi, 1.5 * np.pi, m)
    pts.append(np.stack([-half_w + rc + rc * np.cos(a), _Z_FLOOR + rc + rc * np.sin(a)], 1))
    pts.append(np.stack([np.linspace(-half_w + rc, 0, m), np.full(m, _Z_FLOOR)], 1))
    p = np.concatenate(pts)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    t = np.arange(n) * (s[-1] / n)
    return np.stack([np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])], 1)


def _paint(mask_list, n, default):
    col = np.tile(np.asarray(default[0]), (n, 1))
    tmp = np.full(n, default[1])
    for mask, paint in mask_list:
        col[mask] = paint[0]
        tmp[mask] = paint[1]
    return col, tmp


def _body(length, half_w, n_prof, n_along, loco: bool, windows, n_cap: int = 8):
    """Lofted car body centred at x = 0; ``windows`` = list of (x0, x1, z0, z1, paint) recesses
    on both sides. The ends are closed by ``n_cap`` concentric rings (so that end faces can be
    painted, e.g. the locomotive's windscreen). Returns a Geometry."""
    prof = _profile(n_prof, half_w)
    xs = np.linspace(-0.5 * length, 0.5 * length, n_along + 1)
    X = np.repeat(xs[:, None], n_prof, axis=1)
    Y = np.repeat(prof[None, :, 0], n_along + 1, axis=0).copy()
    Z = np.repeat(prof[None, :, 1], n_along + 1, axis=0).copy()
    side = np.abs(np.abs(Y) - half_w) < 1e-9
    side &= (Z > _Z_FLOOR + _R_CORNER + 1e-9) & (Z < _Z_SIDE - 1e-9)
    depth = 0.005
    recess = []
    for x0, x1, z0, z1, paint in windows:
        m = side & (X >= x0) & (X <= x1) & (Z >= z0) & (Z <= z1)
        Y[m] = np.sign(Y[m]) * (half_w - depth)
        recess.append((m, paint))
    t_nose = np.zeros_like(X)
    if loco:
        # nose: the front 0.16 leans back above the waist and tapers in plan
        nose = 0.16
        t_nose = np.clip((X - (0.5 * length - nose)) / nose, 0.0, 1.0)
        upper = np.clip((Z - 0.11) / (_Z_CROWN - 0.11), 0.0, 1.0)
        X = X - 0.09 * t_nose ** 2 * upper
        Y = Y * (1.0 - 0.08 * t_nose ** 2)
        Z = Z - 0.02 * t_nose ** 2 * upper
    main = np.stack([X, Y, Z], -1)
    # reference (undeformed) coordinates used for painting
    Y0 = np.repeat(prof[None, :, 0], n_along + 1, axis=0)
    Z0 = np.repeat(prof[None, :, 1], n_along + 1, axis=0)

    def cap(ring, ring0y, ring0z, reverse):
        c = ring.mean(axis=0)
        sc = np.linspace(0.0, 1.0, n_cap + 1)[:-1] if not reverse else \
            np.linspace(1.0, 0.0, n_cap + 1)[1:]
        rr = c + sc[:, None, None] * (ring - c)[None]
        c0 = np.array([ring0y.mean(), ring0z.mean()])
        y0 = c0[0] + sc[:, None] * (ring0y - c0[0])[None]
        z0 = c0[1] + sc[:, None] * (ring0z - c0[1])[None]
        return rr, y0, z0

    r0, y0a, z0a = cap(main[0], Y0[0], Z0[0], reverse=False)
    r1, y0b, z0b = cap(main[-1], Y0[-1], Z0[-1], reverse=True)
    rings = np.concatenate([r0, main, r1])
    PY = np.concatenate([y0a, Y0, y0b])
    PZ = np.concatenate([z0a, Z0, z0b])
    which = np.concatenate([np.full(n_cap, -1), np.zeros(n_along + 1, int), np.full(n_cap, 1)])
    W = np.repeat(which[:, None], n_prof, axis=1)
    T = np.concatenate([np.zeros((n_cap, n_prof)), t_nose, np.ones((n_cap, n_prof))])
    pos, idx, nrm = loft(rings, close_start=False, close_end=False)
    # the innermost cap ring is a single point: drop the zero-area triangles touching it twice
    area = np.linalg.norm(np.cross(pos[idx[:, 1]] - pos[idx[:, 0]], pos[idx[:, 2]] - pos[idx[:, 0]]),
                          axis=1)
    idx = idx[area > 1e-14]
    pad = lambda m: np.concatenate([np.zeros((n_cap, n_prof), bool), m,  # noqa: E731
                                    np.zeros((n_cap, n_prof), bool)])
    roof = PZ > _Z_SIDE + 0.004
    masks = [(roof, ROOF)]
    if not loco:
        for z0, z1 in ((0.066, 0.076), (0.081, 0.087), (0.195, 0.202)):
            masks.append(((PZ >= z0) & (PZ <= z1) & ~roof & (W == 0), WHITE))
        masks += [(pad(m), p) for m, p in recess]
    else:
        front = (W == 1) | ((W == 0) & (T > 0.55))
        cream = ((W == 1) | ((W == 0) & (T > 0.2))) & (PZ < 0.140) & ~roof
        glass = front & (PZ > 0.150) & (PZ < 0.205) & (np.abs(PY) < half_w - 0.012)
        glass |= (W == 0) & (T > 0.55) & (PZ > 0.150) & (PZ < 0.205)
        masks.append(((PZ >= 0.066) & (PZ <= 0.076) & ~roof & ~cream, WHITE))
        masks += [(pad(m), p) for m, p in recess] + [(cream, CREAM), (glass, GLASS)]
    col, tmp = _paint([(m.ravel(), p) for m, p in masks], len(pos), BLUE)
    return Geometry(pos, idx, normals=nrm, colors=col, temperatures=tmp)


def _bogie(x, n_axles=2, wheel_n=24):
    """Bogie at local x: frame box, ``n_axles`` axles with two wheels each."""
    parts = [box((x, 0.0, 0.040), (0.075 + 0.045 * (n_axles - 2) + 0.04, 0.085, 0.011),
                 color=GEAR[0], temperature=GEAR[1])]
    spacing = 0.09
    ax = (np.arange(n_axles) - 0.5 * (n_axles - 1)) * spacing
    for dx in ax:
        for sy in (-1.0, 1.0):
            parts.append(cylinder((x + dx, sy * 0.072, _WHEEL_R), (0.0, 1.0, 0.0), _WHEEL_R, 0.012,
                                  n=wheel_n, color=GEAR[0], temperature=GEAR[1]))
        parts.append(cylinder((x + dx, 0.0, _WHEEL_R), (0.0, 1.0, 0.0), 0.006, 0.132, n=8,
                              color=METAL[0], temperature=METAL[1]))
    return parts


def _pantograph(x):
    """Base box plus a lozenge of four thin slanted bars and a collector bar."""
    z0 = _Z_CROWN - 0.004
    parts = [box((x, 0.0, z0 + 0.006), (0.03, 0.04, 0.006), color=METAL[0], temperature=METAL[1])]
    h = 0.05
    for sx in (-1.0, 1.0):
        for sz in (0, 1):
            ang = np.arctan2(h / 2, 0.03)
            c, s = np.cos(ang), np.sin(ang)
            dx = sx * (0.015 if sz == 0 else 0.015)
            zc = z0 + 0.012 + (0.25 + 0.5 * sz) * h
            xs = sx * (1 if sz == 0 else -1)
            rot = np.array([[c * xs, 0.0, -s], [0.0, 1.0, 0.0], [s * xs, 0.0, c]])
            rot[:, 2] = np.cross(rot[:, 0], rot[:, 1])
            parts.append(box((x + dx, 0.0, zc), (0.018, 0.03, 0.0015), rot=rot,
                             color=METAL[0], temperature=METAL[1]))
    parts.append(box((x, 0.0, z0 + 0.012 + h), (0.006, 0.055, 0.002), color=METAL[0],
                     temperature=METAL[1]))
    return parts


def _car(k, length, half_w, n_prof, n_along, wheel_n):
    loco = k == 0
    parts, names = [], []
    if loco:
        wins = [(0.5 * length - 0.30, 0.5 * length - 0.22, 0.150, 0.200, GLASS),
                (-0.5 * length + 0.12, -0.5 * length + 0.20, 0.150, 0.200, GLASS)]
        for i in range(4):  # louvres
            x0 = -0.5 * length + 0.32 + i * 0.34
            wins.append((x0, x0 + 0.24, 0.125, 0.190, LOUVRE))
    else:
        n_win = 12
        x_lo, x_hi = -0.5 * length + 0.16, 0.5 * length - 0.16
        pitch = (x_hi - x_lo) / n_win
        wins = [(x_lo + i * pitch + 0.015, x_lo + (i + 1) * pitch - 0.015, 0.125, 0.188, GLASS)
                for i in range(n_win)]
        # doors near both ends
        for x0 in (-0.5 * length + 0.05, 0.5 * length - 0.12):
            wins.append((x0, x0 + 0.07, 0.095, 0.200, ROOF))
    parts.append(_body(length, half_w, n_prof, n_along, loco, wins))
    names.append("body")
    gear = []
    if loco:
        for x in (-0.62, 0.0, 0.62):
            gear += _bogie(x * length / 1.95, 2, wheel_n)
    else:
        for x in (-0.5 * length + 0.28, 0.5 * length - 0.28):
            gear += _bogie(x, 2, wheel_n)
        for x in (-0.25, 0.25):
            gear.append(box((x * length / 1.95, 0.0, 0.043), (0.16, 0.07, 0.012),
                            color=GEAR[0], temperature=GEAR[1]))
    parts.append(merged(gear))
    names.append("bogies")
    extra = []
    if loco:
        extra += _pantograph(-0.5 * length + 0.45) + _pantograph(0.5 * length - 0.55)
        for sy in (-1.0, 1.0):
            extra.append(cylinder((0.5 * length + 0.003, sy * 0.055, 0.105), (1.0, 0.0, 0.0),
                                  0.011, 0.008, n=12, color=LIGHT[0], temperature=LIGHT[1]))
    else:
        for i in range(5):
            x = (-0.4 + 0.2 * i) * length
            extra.append(box((x, 0.0, _Z_CROWN + 0.004), (0.04, 0.03, 0.007),
                             color=ROOF[0], temperature=ROOF[1]))
    parts.append(merged(extra))
    names.append("fittings")
    return parts, names


def space_train(center=FIG17_CENTER, direction=(0.0, 1.0, 0.0), up=(0.0, 0.0, 1.0),
                n_cars: int = 9, length: float = TRAIN_LENGTH, width: float = TRAIN_WIDTH,
                gap: float = 0.06, n_profile: int = 128, n_along: int = 167,
                wheel_segments: int = 24) -> Mesh:
    """The train as one painted Mesh (default 429,332 triangles; the paper's has 429,876).

    ``length`` is the overall length (bounding box along the axis: bodies plus ``n_cars - 1``
    gangway gaps of ``gap``, headlights included), ``width`` the body width; the triangle count scales as about
    ``2 n_cars n_profile (n_along + 15)``. The bounding-box centre lands on ``center``, the train axis
    (locomotive first) on ``direction``, the roof towards ``up``."""
    half_w = 0.5 * width
    body_len = (length - (n_cars - 1) * gap) / n_cars
    meshes, names = [], []
    for k in range(n_cars):
        xc = 0.5 * length - 0.5 * body_len - k * (body_len + gap)  # loco (k = 0) at +x
        parts, pn = _car(k, body_len, half_w, n_profile, n_along, wheel_segments)
        for m, nm in zip(parts, pn):
            m.positions[:, 0] += xc
            meshes.append(m)
            names.append(f"car{k}.{nm}")
        if k < n_cars - 1:
            xg = xc - 0.5 * body_len - 0.5 * gap
            meshes.append(merged([
                box((xg, 0.0, 0.135), (0.5 * gap + 0.01, 0.065, 0.07), color=GEAR[0],
                    temperature=GEAR[1]),
                cylinder((xg, 0.0, 0.055), (1.0, 0.0, 0.0), 0.01, gap + 0.03, n=8,
                         color=METAL[0], temperature=METAL[1]),
            ]))
            names.append(f"gangway{k}")
    m = merged(meshes, names)
    # local (x along, y across, z up) -> world
    ex = normalize(np.asarray(direction, dtype=np.float64))
    ez = np.asarray(up, dtype=np.float64)
    ez = normalize(ez - np.dot(ez, ex) * ex)
    ey = np.cross(ez, ex)
    rot = np.stack([ex, ey, ez], axis=1)
    p = m.positions.copy()
    mid = 0.5 * (p.min(0) + p.max(0))
    p = p - mid
    p[:, 0] *= length / (2.0 * np.abs(p[:, 0]).max())  # headlights etc. protrude: exact length
    world = p @ rot.T + np.asarray(center, dtype=np.float64)
    return Mesh(Geometry(world, m.indices, normals=normalize(m.normals @ rot.T), colors=m.colors,
                         temperatures=m.temperatures, groups=m.groups), Material(temperature=None))
