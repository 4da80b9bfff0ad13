"""bhraster.scene.assets: asset geometry -> scene objects (conventions bridged), no GPU."""

from __future__ import annotations

import numpy as np

from bhraster.assets import _types as types


def test_trimesh_uv_flip_and_per_vertex_data():
    from bhraster.scene import Mesh
    from bhraster.scene.assets import to_object

    pos = np.array([[0.0, 0.0, 5.0], [1.0, 0.0, 5.0], [0.0, 1.0, 5.0]])
    m = types.TriMesh(pos, np.array([[0, 1, 2]]), np.tile([0.0, 0.0, 1.0], (3, 1)),
                      uvs=np.array([[0.0, 0.0], [1.0, 0.25], [0.5, 1.0]]),
                      temperature=np.array([3000.0, 4000.0, 0.0]),
                      velocity_static=np.array([[0.1, 0.0, 0.0]] * 3))
    obj = to_object("mesh", m)
    assert isinstance(obj, Mesh)
    # OpenGL v (0 at the bottom row) -> image rows (0 at the top)
    assert np.allclose(obj.uvs[:, 1], [1.0, 0.75, 0.0])
    assert np.allclose(obj.temperatures, [3000.0, 4000.0, 0.0])
    assert obj.material.temperature is None and np.allclose(obj.velocities[:, 0], 0.1)


def test_pointset_brightness_and_lineset_temperatures():
    from bhraster.scene.assets import to_object

    ps = types.PointSet(np.array([[0.0, 0.0, 100.0], [0.0, 100.0, 0.0]]), np.array([3000.0, 9000.0]),
                        np.array([1.0, 0.25]))
    pts = to_object("points", ps)
    assert np.allclose(pts.brightness, [1.0, 0.25]) and np.allclose(pts.temperature, [3000.0, 9000.0])
    ls = types.LineSet(np.array([[5.0, 0.0, 0.0], [5.0, 1.0, 0.0]]), np.array([[0, 1]]), np.array([4000.0, 5000.0]))
    lines = to_object("lines", ls)
    assert np.allclose(lines.temperature, [4000.0, 5000.0])
