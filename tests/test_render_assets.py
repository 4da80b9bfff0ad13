"""The asset generators' scene objects as the renderer packs them (bhraster.render.packing), and the
Geometry checks they rely on; no GPU."""

from __future__ import annotations

import numpy as np
import pytest


def test_geometry_validates_and_mesh_packs_per_vertex_data():
    from bhraster.errors import InputError
    from bhraster.render.packing import object_kind
    from bhraster.scene import Geometry, Material, Mesh

    pos = np.array([[0.0, 0.0, 5.0], [1.0, 0.0, 5.0], [0.0, 1.0, 5.0]])
    tri = np.array([[0, 1, 2]])
    # image rows: v = 0 at the top (the old OpenGL v = 0, 0.25, 1 of the same corners)
    uvs = np.array([[0.0, 1.0], [1.0, 0.75], [0.5, 0.0]])
    g = Geometry(pos, tri, np.tile([0.0, 0.0, 1.0], (3, 1)), uvs=uvs, temperatures=np.array([3000.0, 4000.0, 0.0]),
                 velocities=np.array([[0.1, 0.0, 0.0]] * 3))
    obj = Mesh(g, Material(temperature=None))
    assert isinstance(obj, Mesh) and obj.black_body and obj.n_primitives == 1
    wv, prims = object_kind(obj).pack(obj, 0)
    # the uvs are packed as given (no flip: the geometry already counts v from the image's top row)
    assert np.allclose(wv[:, 9], [1.0, 0.75, 0.0]) and np.allclose(wv[:, 8], [0.0, 1.0, 0.5])
    assert np.allclose(wv[:, 3], [3000.0, 4000.0, 0.0])
    assert obj.material.temperature is None and np.allclose(wv[:, 16], 0.1)
    assert prims.dtype == np.uint32 and prims.tolist() == [[0, 1, 2]]

    # Geometry refuses bad vertex data with one-line InputErrors
    bad = [dict(positions=[[0.0, 0.0]]),  # not N×3
           dict(positions=[[np.nan, 0.0, 5.0]]),  # not finite
           dict(positions=pos, indices=[[0, 1, 3]]),  # a vertex that is not there
           dict(positions=pos, indices=tri, uvs=uvs[:2]),  # not one row per vertex
           dict(positions=pos, temperatures=[3000.0, -1.0, 0.0]),  # negative kelvin
           dict(positions=pos, velocities=[[1.0, 0.0, 0.0]] * 3),  # |v| = c
           dict(positions=pos, ids=[1, 2])]  # not one id per vertex
    for kw in bad:
        with pytest.raises(InputError) as e:
            Geometry(**kw)
        assert "\n" not in str(e.value)
    # a mesh needs triangles; per-vertex velocities and a motion exclude each other
    with pytest.raises(InputError, match="M×3"):
        Mesh(Geometry(pos, [[0, 1]]))
    from bhraster.scene.motion import keplerian_flow

    with pytest.raises(InputError, match="not both"):
        Mesh(g, motion=keplerian_flow())


def test_asset_meshes_pack_directly():
    """The generators' Meshes go to the renderer as they are: the galaxy's uvs are the image rows (the
    old generator's v_old = j / n became 1 - v_old), the disc's velocities come from its motion."""
    from bhraster.assets import disc, galaxy
    from bhraster.render.packing import object_kind

    gm = galaxy.galaxy_billboard(n=10)
    wv, prims = object_kind(gm).pack(gm, 0)
    j = np.arange(11 * 11) % 11
    assert np.allclose(wv[:, 9], 1.0 - j / 10.0) and np.allclose(wv[:, 8], np.arange(11 * 11) // 11 / 10.0)
    assert np.array_equal(prims, gm.geometry.indices.astype(np.uint32)) and prims.shape == (200, 3)

    d = disc.accretion_disc(n_r=4, n_phi=16)
    wv, prims = object_kind(d).pack(d, 1)
    assert np.allclose(wv[:, 3], d.geometry.temperatures.astype(np.float32))
    assert np.all(wv[:, 16:19] == 0.0)  # no per-vertex velocities: the world line moves the gas
    assert np.all(wv[:, 19] == 1)  # following world line 0
    assert np.allclose(wv[:, 4:7], [0.0, 0.0, 1.0])


def test_points_brightness_and_lines_temperatures():
    from bhraster.assets import stars, teapot
    from bhraster.render.packing import object_kind
    from bhraster.scene import Geometry, LineMaterial, Lines, Points, PointsMaterial

    pts = Points(Geometry(np.array([[0.0, 0.0, 100.0], [0.0, 100.0, 0.0]]), temperatures=np.array([3000.0, 9000.0]),
                          brightness=np.array([1.0, 0.25])))
    assert np.allclose(pts.brightness, [1.0, 0.25]) and np.allclose(pts.temperatures, [3000.0, 9000.0])
    wv, prims = object_kind(pts).pack(pts, 0)
    assert prims is None and np.allclose(wv[:, 3], [3000.0, 9000.0])
    assert np.allclose(wv[:, 12:15], [[1.0] * 3, [0.25] * 3])  # brightness as the colour factor
    # without per-vertex data: the material's temperature, brightness 1
    plain = Points(Geometry([[0.0, 0.0, 100.0]]), PointsMaterial(temperature=4500.0))
    assert np.allclose(plain.temperatures, [4500.0]) and np.allclose(plain.brightness, [1.0])

    ls = Lines(Geometry(np.array([[5.0, 0.0, 0.0], [5.0, 1.0, 0.0]]), np.array([[0, 1]]),
                        temperatures=np.array([4000.0, 5000.0])))
    assert np.allclose(ls.temperatures, [4000.0, 5000.0])
    wv, prims = object_kind(ls).pack(ls, 0)
    assert np.allclose(wv[:, 3], [4000.0, 5000.0]) and prims.tolist() == [[0, 1]]
    uniform = Lines(Geometry(np.array([[5.0, 0.0, 0.0], [5.0, 1.0, 0.0]]), np.array([[0, 1]])),
                    LineMaterial(temperature=7000.0))
    assert np.allclose(uniform.temperatures, [7000.0, 7000.0])

    # the assets: the star field's per-star temperature and brightness, the wireframe's uniform temperature
    f = stars.star_field(max_vmag=3.0)
    wv, _ = object_kind(f).pack(f, 0)
    assert len(wv) == f.n_primitives > 100
    assert np.allclose(wv[:, 3], f.geometry.temperatures.astype(np.float32))
    assert np.allclose(wv[:, 12], f.geometry.brightness.astype(np.float32))
    w = teapot.teapot_wireframe()
    wv, prims = object_kind(w).pack(w, 0)
    assert np.all(wv[:, 3] == 6500.0) and prims.shape == (924, 2) and prims.max() < len(wv)
