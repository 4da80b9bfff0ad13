"""Indexed mesh drawing (raster.py, triangle_indices.wgsl): the index pass turns each mesh job's finished
triangle list into an index buffer, and triangles that cover no pixel centre into zero-area ones.

Checked: the indexed draw gives the same pixels as the plain draw of 3 vertices per triangle (which the
wireframe overlay still uses), and every triangle the pass empties really holds no pixel centre, by an
exact point-in-triangle test in float64 on the CPU from the projected vertices.
"""

from __future__ import annotations

import numpy as np
import pytest

#: Repeated frames of one view may differ in a few pixels: the subdivision's atomics order the triangle
#: list differently from run to run, which decides depth ties (measured: 1-3 px at 1280×720, teapot).
TIES_PX = 4


@pytest.fixture(scope="module")
def renderer(gpu_device, test_tables):
    from bhraster.render import Renderer

    return Renderer(flat=False, tables=test_tables, device=gpu_device)


def _scene(name, w=320, h=180):
    from bhraster.scene.builtin import BUILTIN

    return BUILTIN[name](w, h)


@pytest.mark.parametrize("name", ["teapot", "earth"])
def test_indexed_draw_gives_the_pixels_of_the_plain_draw(renderer, name):
    scene, cam = _scene(name)
    try:
        renderer.indexed_draw = True
        a = renderer.render(scene, cam)
        renderer.indexed_draw = False
        b = renderer.render(scene, cam)
    finally:
        renderer.indexed_draw = True
    assert (a > 0).any(-1).mean() > 0.02  # something is drawn
    assert (a != b).any(-1).sum() <= TIES_PX


def _read(device, buf, dtype, cols):
    return np.frombuffer(device.queue.read_buffer(buf), dtype).reshape(-1, cols)


def test_emptied_triangles_hold_no_pixel_centre(renderer):
    scene, cam = _scene("teapot")  # behind the hole: Einstein rings of thin slivers
    renderer.indexed_draw = True
    renderer.render(scene, cam)
    d = renderer.device
    emptied = kept = 0
    for og in renderer._objects.values():
        for jobs in og.jobs.values():
            for j in jobs:
                _, buf = og.index_buffer(renderer, j)
                idx = _read(d, buf, np.uint32, 3)[: j.n_done]
                done = _read(d, j.bufs["done"], np.uint32, 4)[: j.n_done, :3]
                clip = _read(d, j.bufs["pverts"], np.float32, 16)[: j.n_verts, :4].astype(np.float64)
                empty = (idx[:, 0] == idx[:, 1]) & (idx[:, 1] == idx[:, 2]) & (done[:, 0] != done[:, 1])
                assert np.array_equal(idx[~empty], done[~empty])
                assert np.all(idx[empty, 0] == done[empty, 0])
                px = np.stack([(1 + clip[:, 0] / clip[:, 3]) * cam.width / 2,
                               (1 - clip[:, 1] / clip[:, 3]) * cam.height / 2], -1)
                for tri in done[empty]:
                    a, b, c = px[tri]
                    lo = np.floor(np.minimum(np.minimum(a, b), c)) - 1
                    hi = np.ceil(np.maximum(np.maximum(a, b), c)) + 1
                    xs, ys = np.meshgrid(np.arange(lo[0], hi[0]) + 0.5, np.arange(lo[1], hi[1]) + 0.5)

                    def edge(p, q):
                        return (q[0] - p[0]) * (ys - p[1]) - (q[1] - p[1]) * (xs - p[0])

                    e = np.stack([edge(a, b), edge(b, c), edge(c, a)])
                    inside = np.all(e >= 0, 0) | np.all(e <= 0, 0)
                    on_screen = (xs >= 0) & (xs < cam.width) & (ys >= 0) & (ys < cam.height)
                    assert not np.any(inside & on_screen), (tri, a, b, c)
                emptied += int(empty.sum())
                kept += int((~empty).sum())
    assert emptied > 0.01 * (emptied + kept), (emptied, kept)  # the test saw the pass at work
