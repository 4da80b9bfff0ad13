"""The kind registry and the vertex packing (bhraster.render.packing)."""

import numpy as np
import pytest

from bhraster.errors import InputError
from bhraster.render import packing
from bhraster.render.packing import DrawKind, chunks, object_kind
from bhraster.scene import Geometry, Lines, Material, Mesh, Points


def _quad():
    pos = np.array([[10.0, 0, 0], [10, 1, 0], [10, 1, 1], [10, 0, 1]])
    return pos, np.array([[0, 1, 2], [0, 2, 3]])


def test_each_kind_declares_draw_kind_name_and_mode():
    pos, faces = _quad()
    got = [(k.draw, k.name, k.gltf_mode) for k in map(object_kind, (
        Points(Geometry(pos)), Lines(Geometry(pos, [[0, 1], [2, 3]])), Mesh(Geometry(pos, faces),
                                                                            Material(temperature=5000.0))))]
    assert got == [(DrawKind.POINT, "points", 0), (DrawKind.LINE, "lines", 1), (DrawKind.TRI, "mesh", 4)]
    with pytest.raises(InputError, match="unknown scene object str"):
        object_kind("not an object")


def test_mesh_packing_follows_the_wvert_layout():
    """Columns as project.wgsl's struct WVert: position, temperature, normal, uv, colour, velocity."""
    pos, faces = _quad()
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    vel = np.tile([0.1, 0.2, 0.0], (4, 1))
    mesh = Mesh(Geometry(pos, faces, uvs=uvs, colors=np.full((4, 3), 0.5), velocities=vel),
                Material(temperature=4000.0))
    wv, prims = object_kind(mesh).pack(mesh, 3)
    assert wv.shape == (4, packing.WVERT_FLOATS) and wv.dtype == np.float32
    assert np.array_equal(wv[:, 0:3], pos) and np.all(wv[:, 3] == 4000.0)
    # the quad lies in the plane x = 10, wound towards +x: the area-weighted normals are +x
    assert np.allclose(wv[:, 4:7], [1.0, 0.0, 0.0])
    assert np.array_equal(wv[:, 8:10], uvs) and np.all(wv[:, 12:15] == 0.5)
    assert np.allclose(wv[:, 16:19], vel) and np.all(wv[:, 19] == 3)
    assert prims.dtype == np.uint32 and np.array_equal(prims, faces)
    pts = Points(Geometry(pos, brightness=[1.0, 2.0, 3.0, 4.0]))
    wv, prims = object_kind(pts).pack(pts, 0)
    assert prims is None and np.array_equal(wv[:, 12:15], np.repeat([[1.0], [2.0], [3.0], [4.0]], 3, axis=1))


def test_chunks_keep_every_primitive_with_its_vertices(monkeypatch):
    monkeypatch.setattr(packing, "CHUNK_PRIMS", 3)
    rng = np.random.default_rng(1)
    wv = rng.random((40, packing.WVERT_FLOATS)).astype(np.float32)
    prims = rng.integers(0, 40, (10, 3)).astype(np.uint32)
    pieces = chunks(wv, prims)
    assert [len(p) for _, p in pieces] == [3, 3, 3, 1]
    rebuilt = np.concatenate([w[p] for w, p in pieces]).reshape(10, -1)
    expected = wv[prims].reshape(10, -1)
    order = lambda a: a[np.lexsort(a.T[::-1])]  # the same primitives, in the pieces' (Morton) order
    assert np.array_equal(order(rebuilt), order(expected))
    assert all(len(w) <= 9 for w, _ in pieces)  # each piece holds only the vertices it uses


def test_chunks_are_compact_patches(monkeypatch):
    """A grid whose triangle list alternates between two far-apart halves (the worst order for a plain
    split) is cut into patches: every piece holds about as many vertices as a compact patch needs
    (control: split in list order, each piece spans both halves and shares no edge inside itself)."""
    monkeypatch.setattr(packing, "CHUNK_PRIMS", 128)
    n = 32
    ij = np.stack(np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij"), -1).reshape(-1, 2)
    pos = np.concatenate([ij, np.zeros((len(ij), 1))], 1).astype(np.float32)
    wv = np.zeros((len(pos), packing.WVERT_FLOATS), np.float32)
    wv[:, :3] = pos
    quads = [(i * (n + 1) + j, (i + 1) * (n + 1) + j, i * (n + 1) + j + 1, (i + 1) * (n + 1) + j + 1)
             for i in range(n) for j in range(n)]
    upper = np.array([(a, b, c) for a, b, c, d in quads], np.uint32)
    lower = np.array([(c, b, d) for a, b, c, d in quads], np.uint32)
    prims = np.concatenate([upper, lower])  # all upper triangles, then all lower ones
    pieces = chunks(wv, prims)
    assert sum(len(p) for _, p in pieces) == len(prims)
    assert max(len(w) for w, _ in pieces) <= 90  # a patch of 8 × 8 quads has 81 vertices
    plain = [np.unique(prims[i:i + 128]).size for i in range(0, len(prims), 128)]
    assert min(plain) > 150  # control: the list-order split of the same triangles
