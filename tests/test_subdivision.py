"""Adaptive subdivision internals (bhraster.render.subdivision): the unique-edge table of level 0, and
the culling of triangles whose image lies outside the picture (it must not change a pixel)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bhraster.render.subdivision import unique_edges
from bhraster.scene import Camera, Material, Mesh, Scene


def test_unique_edges_match_a_set_of_vertex_pairs():
    rng = np.random.default_rng(3)
    faces = rng.integers(0, 40, size=(300, 3))
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    edges, tri_edges = unique_edges(faces)
    expected = {tuple(sorted((int(f[j]), int(f[(j + 1) % 3])))) for f in faces for j in range(3)}
    assert {tuple(e) for e in edges.tolist()} == expected and len(edges) == len(expected)
    assert (edges[:, 0] < edges[:, 1]).all()
    for f, te in zip(faces, tri_edges):  # edge e_j of each triangle joins v_j and v_(j+1)
        for j in range(3):
            assert tuple(edges[te[j]]) == tuple(sorted((int(f[j]), int(f[(j + 1) % 3]))))


def _grid(n=24):
    """A 16 × 16 square (z = 1.5, |x|, |y| <= 8) of 2·n² triangles around and behind the hole."""
    x, y = np.meshgrid(np.linspace(-8.0, 8.0, n + 1), np.linspace(-8.0, 8.0, n + 1), indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.full(x.size, 1.5)], -1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return Mesh(pos, faces, Material(temperature=6500.0, emissive=True, double_sided=True))


@pytest.mark.gpu
def test_off_screen_culling_changes_no_pixel(bh_renderer):
    """The same view drawn as a 120×80 image and as the centre of a 240×160 image of twice the field
    (same pixels, same subdivision decisions): the small image culls the triangles outside it, the big
    one draws them; the small image must be the big one's centre."""
    scene = Scene(orders=(0, 1), subdivision_px=1.0).add(_grid())
    pos, look, up = (14.0, 3.0, 5.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    small = bh_renderer.render(scene, Camera(pos, look, up, 40.0, 120, 80))
    culled_small = bh_renderer.last_stats.primitives_culled
    fov2 = 2.0 * math.degrees(math.atan(2.0 * math.tan(math.radians(20.0))))
    big = bh_renderer.render(scene, Camera(pos, look, up, fov2, 240, 160))
    assert culled_small > bh_renderer.last_stats.primitives_culled  # the small image did cull more
    centre = big[40:120, 60:180]
    assert (small.sum(axis=2) > 0.05).sum() > 2000  # the mesh fills much of the picture
    differ = np.abs(small - centre).max(axis=2) > 0.02
    assert differ.sum() <= 6, np.argwhere(differ)[:10]  # (rounding of the pixel coordinates aside)
