"""The GPU's table arithmetic, reproduced in numpy float32 (`solve --method table`).

lookup.wgsl and this module evaluate the same formulas in the same order: table coordinates from
(p, φ, v), texel position c·(n − 1), the 8 neighbours, and three nested mixes
mix(a, b, t) = a·(1 − t) + b·t — explicit fp32 trilinear interpolation (no filtering hardware,
whose 8-bit weights would add 45–85 % to the error).
"""

import numpy as np

from .. import R_MAX, R_MIN
from .coords import RadialMap, near_coincident
from .residuals import decode_aux, decode_psi

F32 = np.float32


def table_coords(p, phi, v, angle_map, radial_map=RadialMap()):
    """(x_p, s_φ, x_v) in [0, 1]³, float32."""
    return (np.clip(radial_map.forward(p, F32), F32(0), F32(1)),
            np.clip(angle_map.forward(phi, F32), F32(0), F32(1)),
            np.clip(radial_map.forward(v, F32), F32(0), F32(1)))


def _mix(a, b, t):
    return a * (F32(1) - t) + b * t


def trilinear(tex, cx, cy, cz):
    """Sample tex (depth n_v, height n_φ, width n_p[, channels]) at unit coordinates, float32."""
    nz, ny, nx = tex.shape[:3]
    out = []
    idx = []
    for c, n in ((cx, nx), (cy, ny), (cz, nz)):
        f = c.astype(F32) * F32(n - 1)
        i = np.clip(np.floor(f), 0, n - 2).astype(np.int64)
        out.append((f - i.astype(F32)).astype(F32))
        idx.append(i)
    (tx, ty, tz), (ix, iy, iz) = out, idx
    if tex.ndim == 4:
        tx, ty, tz = tx[:, None], ty[:, None], tz[:, None]

    def at(dz, dy, dx):
        return tex[iz + dz, iy + dy, ix + dx]

    c00 = _mix(at(0, 0, 0), at(0, 0, 1), tx)
    c10 = _mix(at(0, 1, 0), at(0, 1, 1), tx)
    c01 = _mix(at(1, 0, 0), at(1, 0, 1), tx)
    c11 = _mix(at(1, 1, 0), at(1, 1, 1), tx)
    return _mix(_mix(c00, c10, ty), _mix(c01, c11, ty), tz)


def lookup(table, p, phi, v):
    """What the GPU computes for one order: dict of float32 arrays
    (psi, gamma [rad], length, magnification, time); NaN outside the valid radii."""
    p = np.asarray(p, dtype=F32).ravel()
    phi = np.asarray(phi, dtype=F32).ravel()
    v = np.asarray(v, dtype=F32).ravel()
    spec = table.spec
    lo, hi = F32(R_MIN * (1 - 1e-6)), F32(R_MAX * (1 + 1e-6))  # a float32 ulp of slack
    bad = ~((p >= lo) & (p <= hi) & (v >= lo) & (v <= hi))
    p = np.clip(p, F32(R_MIN), F32(R_MAX))  # as lookup.wgsl: clamp, evaluate, flag invalid
    v = np.clip(v, F32(R_MIN), F32(R_MAX))
    cx, cy, cz = table_coords(p, phi, v, spec.angle_map, spec.radial_map)
    psi = decode_psi(trilinear(table.psi, cx, cy, cz), p, phi, v, spec.order)
    res = decode_aux(trilinear(table.aux, cx, cy, cz), p, phi, v, spec.order)
    res["psi"] = psi
    if spec.order == 0:  # next to P = V the local bent-chord formula replaces the table
        lp, lg, w = near_coincident(p, phi, v, F32)
        near = w < F32(1)
        res["psi"] = np.where(near, _mix(lp, psi, w), psi)
        res["gamma"] = np.where(near, _mix(lg, res["gamma"], w), res["gamma"])
    for k in res:
        res[k] = np.where(bad, F32(np.nan), res[k])
    return res
