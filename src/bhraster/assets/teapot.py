"""Newell's Utah teapot (32 bicubic Bezier patches, ``data/teapot.bpt``).

Paper scenes
    * Table 3 scene 4 (polygons, no reference image): 3,136 triangles = 32 patches x 7 x 7 quads x 2,
      from an 8 x 8 evaluation grid per patch (:func:`teapot_mesh`).
    * Fig. 11 (wireframe, Table 3 scene 2, 928 lines in the paper; :func:`teapot_wireframe`):
      horizontal field of view 50 deg, viewer at ``v = 10``, teapot centre at ``p_o = 5``, size
      ``s_o = 2``. The caption's Einstein ring needs the teapot behind the hole, so the default
      placement is: viewer ``position = (10, 0, 0)``, ``look_at = (0, 0, 0)``, ``up = (0, 0, 1)``;
      teapot centre ``(-5, 0, 0)``, i.e. on the far side of the hole on the line of sight.

Placement convention (both functions): the teapot's own frame (z up, spout towards +x in the
``.bpt`` data) is rotated by ``yaw_deg`` about +z (default 90: spout towards +y, which is the right
of the image for the camera above), scaled uniformly so that the largest side of its axis-aligned
bounding box (spout tip to handle) equals ``size``, and translated so that the centre of that
bounding box lands on ``center``.
"""

from __future__ import annotations

from math import comb
from pathlib import Path

import numpy as np

from ..scene.geometry import Geometry, normalize
from ..scene.objects import LineMaterial, Lines, Material, Mesh

DATA_DIR = Path(__file__).resolve().parent / "data"
BPT_PATH = DATA_DIR / "teapot.bpt"

FIG11_CENTER = (-5.0, 0.0, 0.0)
FIG11_SIZE = 2.0


def load_bpt(path=BPT_PATH) -> np.ndarray:
    """Control points (n_patches, 4, 4, 3) float64 from a ``.bpt`` file (count, then per patch
    ``3 3`` and 16 points x y z, row-major: first index u, second v)."""
    tok = Path(path).read_text().split()
    n = int(tok[0])
    i = 1
    patches = []
    for _ in range(n):
        du, dv = int(tok[i]), int(tok[i + 1])
        if (du, dv) != (3, 3):
            raise ValueError("only bicubic patches are supported")
        i += 2
        patches.append(np.array(tok[i:i + 48], dtype=np.float64).reshape(4, 4, 3))
        i += 48
    return np.array(patches)


def _bernstein(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Bernstein basis (len(t), 4) and its derivative."""
    t = np.asarray(t, dtype=np.float64)[:, None]
    k = np.arange(4)[None, :]
    c = np.array([comb(3, j) for j in range(4)], dtype=np.float64)[None, :]
    b = c * t ** k * (1 - t) ** (3 - k)
    # derivative of the cubic Bernstein basis
    b2 = np.stack([(1 - t[:, 0]) ** 2, 2 * t[:, 0] * (1 - t[:, 0]), t[:, 0] ** 2], axis=1)
    db = np.zeros_like(b)
    for j in range(4):
        if j > 0:
            db[:, j] += 3 * b2[:, j - 1]
        if j < 3:
            db[:, j] -= 3 * b2[:, j]
    return b, db


def evaluate_patches(ctrl: np.ndarray, tu: np.ndarray, tv: np.ndarray):
    """Points (P, len(tu), len(tv), 3) and the partial derivatives d/du, d/dv."""
    bu, dbu = _bernstein(tu)
    bv, dbv = _bernstein(tv)
    pts = np.einsum("ui,vj,pijc->puvc", bu, bv, ctrl)
    du = np.einsum("ui,vj,pijc->puvc", dbu, bv, ctrl)
    dv = np.einsum("ui,vj,pijc->puvc", bu, dbv, ctrl)
    return pts, du, dv


def _placement(ctrl: np.ndarray, center, size, yaw_deg):
    """(rotation 3x3, scale, offset) so that world = scale * R @ (x - c0) + center."""
    c = np.cos(np.radians(yaw_deg))
    s = np.sin(np.radians(yaw_deg))
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    # bounding box of the actual surface (dense sampling; the control hull is larger)
    t = np.linspace(0.0, 1.0, 33)
    pts, _, _ = evaluate_patches(ctrl, t, t)
    p = pts.reshape(-1, 3) @ rot.T
    lo, hi = p.min(0), p.max(0)
    scale = float(size) / float((hi - lo).max())
    mid = 0.5 * (lo + hi)
    return rot, scale, np.asarray(center, dtype=np.float64) - scale * mid


def _outward_sign(ctrl: np.ndarray) -> np.ndarray:
    """+1/-1 per patch so that du x dv points away from the teapot's interior.

    Rim, body, lid and bottom are surfaces of revolution about z: outward = away from the z axis.
    Spout and handle (patches reaching |x| > 1.6 near the y = 0 plane) are tubes: outward = away
    from the tube's centre line, estimated from the control points averaged over the cross-section
    index. (For the classic data set every patch comes out as -1: the file winds inward.)"""
    signs = np.ones(len(ctrl))
    t = np.linspace(0.15, 0.85, 5)
    pts, du, dv = evaluate_patches(ctrl, t, t)
    n = np.cross(du, dv)
    bu, _ = _bernstein(t)
    for k in range(len(ctrl)):
        p = pts[k]
        if abs(p[..., 0]).max() > 1.6 and abs(p[..., 1]).max() < 0.8:  # spout / handle
            cline = bu @ ctrl[k].mean(axis=0)  # centre line sampled along v, (len(t), 3)
            score = np.sum(n[k] * (p - cline[None, :, :]))
        else:
            radial = p.copy()
            radial[..., 2] = 0.0
            score = np.sum(n[k] * radial)
        signs[k] = 1.0 if score >= 0 else -1.0
    return signs


def teapot_mesh(center=FIG11_CENTER, size: float = FIG11_SIZE, yaw_deg: float = 90.0,
                grid: int = 8, temperature: float | None = 6500.0, path=BPT_PATH) -> Mesh:
    """Triangle mesh of the teapot: ``grid x grid`` samples per patch (default 8 -> 3,136 triangles).

    Vertices are per patch (not shared between patches, so each patch keeps its own UV square):
    ``32 * grid**2`` vertices. ``uvs`` = the patch parameters (u, v) in [0, 1]. Normals are the
    analytic surface normals (du x dv) oriented outward (at the points where a patch edge
    collapses, the knob top and the bottom centre, the limit from inside the patch). Triangles wind counter-clockwise seen
    from outside. The geometry's ``groups`` map ``'patch<i>'`` to triangle slices; the material is a
    black body at ``temperature`` (None: no black body)."""
    ctrl = load_bpt(path)
    rot, scale, off = _placement(ctrl, center, size, yaw_deg)
    t = np.linspace(0.0, 1.0, grid)
    pts, du, dv = evaluate_patches(ctrl, t, t)
    sign = _outward_sign(ctrl)
    nrm = np.cross(du, dv) * sign[:, None, None, None]
    npch = len(ctrl)
    pos = pts.reshape(-1, 3)
    nrm = nrm.reshape(-1, 3)
    # quads (a, b, c, d) = (u, v), (u+1, v), (u+1, v+1), (u, v+1)
    iu, iv = np.meshgrid(np.arange(grid - 1), np.arange(grid - 1), indexing="ij")
    a = (iu * grid + iv).ravel()
    b = ((iu + 1) * grid + iv).ravel()
    c = ((iu + 1) * grid + iv + 1).ravel()
    d = (iu * grid + iv + 1).ravel()
    tris = []
    for k in range(npch):
        o = k * grid * grid
        t1 = np.stack([a, b, c], 1) + o
        t2 = np.stack([a, c, d], 1) + o
        tk = np.concatenate([t1, t2])
        if sign[k] < 0:
            tk = tk[:, ::-1]
        tris.append(tk)
    idx = np.concatenate(tris)
    # where a patch edge collapses to a point (knob top, bottom centre) du x dv vanishes: take the
    # limit by evaluating the normal a little inside the patch
    ln = np.linalg.norm(nrm, axis=1)
    small = np.nonzero(ln < 1e-6 * max(ln.max(), 1e-30))[0]
    if len(small):
        kk, rem = np.divmod(small, grid * grid)
        iu_, iv_ = np.divmod(rem, grid)
        eps = 1e-4
        for v_id, k, a_, b_ in zip(small, kk, iu_, iv_):
            tu = np.clip(np.array([t[a_]]), eps, 1 - eps)
            tv = np.clip(np.array([t[b_]]), eps, 1 - eps)
            _, du1, dv1 = evaluate_patches(ctrl[k:k + 1], tu, tv)
            nrm[v_id] = np.cross(du1, dv1).reshape(3) * sign[k]
    nrm = normalize(nrm)
    world = scale * pos @ rot.T + off
    wn = normalize(nrm @ rot.T)
    uu, vv = np.meshgrid(t, t, indexing="ij")
    uv = np.tile(np.stack([uu.ravel(), vv.ravel()], 1), (npch, 1))
    ntri = 2 * (grid - 1) ** 2
    groups = {f"patch{k}": slice(k * ntri, (k + 1) * ntri) for k in range(npch)}
    return Mesh(Geometry(world, idx, normals=wn, uvs=uv, groups=groups), Material(temperature=temperature))


def teapot_wireframe(center=FIG11_CENTER, size: float = FIG11_SIZE, yaw_deg: float = 90.0,
                     lines_per_patch: int = 3, segments_per_line: int = 7,
                     temperature: float = 6500.0, path=BPT_PATH) -> Lines:
    """Wireframe of Fig. 11: iso-parameter curves of every patch, as straight chords.

    On each patch the curves ``u = const`` and ``v = const`` for ``lines_per_patch`` equally spaced
    values including both patch edges (default 3: 0, 1/2, 1) are each split into
    ``segments_per_line`` chords (default 7, the 8-point grid of the triangle mesh). Chords shared
    by neighbouring patches (their common edges) are kept once and zero-length chords (at the lid
    knob top and the bottom centre, where a patch edge collapses to a point) are dropped.

    Default: **924** segments on 897 shared vertices. The paper reports 928 lines for Fig. 11; a
    search over iso-line families (k lines per direction, s chords each, with or without the
    shared-edge and zero-length removal) found no symmetric construction giving exactly 928 - this
    is the closest (0.4 % short; k = 5, s = 3 without deduplication gives 936).
    """
    ctrl = load_bpt(path)
    rot, scale, off = _placement(ctrl, center, size, yaw_deg)
    k, s = int(lines_per_patch), int(segments_per_line)
    tl = np.linspace(0.0, 1.0, k) if k > 1 else np.array([0.0])
    ts = np.linspace(0.0, 1.0, s + 1)
    a, _, _ = evaluate_patches(ctrl, tl, ts)  # u const, along v
    b, _, _ = evaluate_patches(ctrl, ts, tl)  # v const, along u
    seg = np.concatenate([
        np.stack([a[:, :, :-1], a[:, :, 1:]], axis=-2).reshape(-1, 2, 3),
        np.stack([b[:, :-1, :], b[:, 1:, :]], axis=-2).reshape(-1, 2, 3),
    ])
    length = np.linalg.norm(seg[:, 0] - seg[:, 1], axis=1)
    seg = seg[length > 1e-9]
    # deduplicate vertices (quantised to 1e-6 of the model size) and undirected edges
    flat = seg.reshape(-1, 3)
    q = np.round(flat * 1e6).astype(np.int64)
    uq, first, inv = np.unique(q, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1, 2)
    e = np.sort(inv, axis=1)
    e = np.unique(e, axis=0)
    verts = flat[first]
    world = scale * verts @ rot.T + off
    return Lines(Geometry(world, e), LineMaterial(temperature=temperature))
