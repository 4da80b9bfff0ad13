"""Small procedural mesh primitives (boxes, cylinders, extrusions) used by the train and shuttle.

Each returns a :class:`~bhraster.scene.Geometry` with outward normals and counter-clockwise winding seen from
outside, optional uniform per-part colour (linear RGB) and temperature (kelvin).
"""

from __future__ import annotations

import numpy as np

from ..scene.geometry import Geometry, normalize, vertex_normals


def _paint(n, color, temperature):
    col = None if color is None else np.tile(np.asarray(color, dtype=np.float64), (n, 1))
    tmp = None if temperature is None else np.full(n, float(temperature))
    return col, tmp


def box(center, half, rot=None, color=None, temperature=None) -> Geometry:
    """Box with half-extents ``half`` (3,), rotated by the 3x3 ``rot`` (columns = box axes in the
    parent frame): 24 vertices (flat normals per face), 12 triangles."""
    c = np.asarray(center, dtype=np.float64)
    h = np.asarray(half, dtype=np.float64)
    r = np.eye(3) if rot is None else np.asarray(rot, dtype=np.float64)
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for s in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = s
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                pos.append(n + a * u + b * v)
                nrm.append(n)
            idx += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    pos = np.array(pos) * h
    nrm = normalize(np.array(nrm) / np.where(h > 0, h, 1.0))  # normals of the scaled box
    pos = c + pos @ r.T
    nrm = nrm @ r.T
    col, tmp = _paint(len(pos), color, temperature)
    return Geometry(pos, np.array(idx), normals=nrm, temperatures=tmp, colors=col)


def frame_from_axis(axis) -> np.ndarray:
    """Rotation whose third column is ``axis`` (normalised)."""
    w = normalize(np.asarray(axis, dtype=np.float64))
    a = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = normalize(np.cross(a, w))
    v = np.cross(w, u)
    return np.stack([u, v, w], axis=1)


def cylinder(center, axis, radius, length, n=24, caps=True, color=None,
             temperature=None) -> Geometry:
    """Closed cylinder: ``2n`` side triangles (smooth normals) + ``n`` per cap (flat normals)."""
    rot = frame_from_axis(axis)
    c = np.asarray(center, dtype=np.float64)
    th = np.arange(n) * (2 * np.pi / n)
    ring = np.stack([np.cos(th), np.sin(th), np.zeros(n)], 1)
    z0 = np.array([0.0, 0.0, -0.5 * length])
    z1 = np.array([0.0, 0.0, 0.5 * length])
    pos = [radius * ring + z0, radius * ring + z1]
    nrm = [ring, ring]
    j = np.arange(n)
    jn = (j + 1) % n
    idx = [np.stack([j, jn, n + jn], 1), np.stack([j, n + jn, n + j], 1)]
    if caps:
        b = 2 * n
        pos += [radius * ring + z0, z0[None, :], radius * ring + z1, z1[None, :]]
        nrm += [np.tile([0.0, 0.0, -1.0], (n, 1)), [[0.0, 0.0, -1.0]],
                np.tile([0.0, 0.0, 1.0], (n, 1)), [[0.0, 0.0, 1.0]]]
        idx += [np.stack([np.full(n, b + n), b + jn, b + j], 1),
                np.stack([np.full(n, b + 2 * n + 1), b + n + 1 + j, b + n + 1 + jn], 1)]
    pos = c + np.concatenate(pos) @ rot.T
    nrm = np.concatenate([np.asarray(x, dtype=np.float64) for x in nrm]) @ rot.T
    col, tmp = _paint(len(pos), color, temperature)
    return Geometry(pos, np.concatenate(idx), normals=nrm, temperatures=tmp, colors=col)


def orient_outward(pos, idx, inside_point_fn) -> np.ndarray:
    """Flip triangles whose geometric normal points towards ``inside_point_fn(centroids)``."""
    p = np.asarray(pos, dtype=np.float64)
    f = np.asarray(idx)
    fn = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    cen = p[f].mean(axis=1)
    out = cen - inside_point_fn(cen)
    flip = np.sum(fn * out, axis=1) < 0
    f = f.copy()
    f[flip] = f[flip][:, ::-1]
    return f


def loft(rings: np.ndarray, close_start=True, close_end=True):
    """Surface through a sequence of closed rings (S, K, 3) - consecutive rings joined by quads
    (2 triangles each), optional flat fan caps (K triangles each, own vertices). Returns
    (positions, indices, normals) with smooth normals on the side, flat on the caps; winding is
    made outward with respect to each ring's centroid."""
    rings = np.asarray(rings, dtype=np.float64)
    s, k = rings.shape[:2]
    pos = rings.reshape(-1, 3)
    i, j = np.meshgrid(np.arange(s - 1), np.arange(k), indexing="ij")
    jn = (j + 1) % k
    a = (i * k + j).ravel()
    b = ((i + 1) * k + j).ravel()
    c = ((i + 1) * k + jn).ravel()
    d = (i * k + jn).ravel()
    idx = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    # inside reference: the centroid of the ring pair each quad belongs to (per triangle)
    cent = rings.mean(axis=1)  # (S, 3)
    ii = np.concatenate([i.ravel(), i.ravel()])
    mid = 0.5 * (cent[ii] + cent[ii + 1])
    fn = np.cross(pos[idx[:, 1]] - pos[idx[:, 0]], pos[idx[:, 2]] - pos[idx[:, 0]])
    flip = np.sum(fn * (pos[idx].mean(axis=1) - mid), axis=1) < 0
    # one orientation for the whole surface (majority), so the result is consistent
    if flip.mean() > 0.5:
        idx = idx[:, ::-1]
    nrm = vertex_normals(pos, idx)
    P, I, N = [pos], [idx], [nrm]
    off = len(pos)
    for end, flag in ((0, close_start), (s - 1, close_end)):
        if not flag:
            continue
        ring = rings[end]
        cc = ring.mean(axis=0)
        other = cent[1] if end == 0 else cent[-2]
        n_out = normalize(cc - other)
        jj = np.arange(k)
        tri = np.stack([np.full(k, off + k), off + jj, off + (jj + 1) % k], 1)
        # orient by the fan's actual normal (summed over the fan, robust to a non-planar ring)
        fan = np.cross(ring - cc, np.roll(ring, -1, axis=0) - cc).sum(axis=0)
        if np.dot(fan, n_out) < 0:
            tri = tri[:, ::-1]
        P.append(np.concatenate([ring, cc[None, :]]))
        N.append(np.tile(n_out, (k + 1, 1)))
        I.append(tri)
        off += k + 1
    return np.concatenate(P), np.concatenate(I), np.concatenate(N)
