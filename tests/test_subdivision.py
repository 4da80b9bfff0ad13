"""Adaptive subdivision internals (bhraster.render.subdivision): the unique-edge table of level 0, and
the culling of triangles whose image lies outside the picture (it must not change a pixel)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bhraster.render.subdivision import unique_edges
from bhraster.scene import Camera, Geometry, Material, Mesh, Scene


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
    return Mesh(Geometry(pos, faces), Material(temperature=6500.0, emissive=True, double_sided=True))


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


# Sky-direction noise of ~1.6e-4 rad, as SwiftShader's sin/cos give (relative error ~1.3e-4): psi plus
# eps × a hash of the world point (its polar description p, phi, ŵ) in [-1, 1] (the same for the same
# point, as a GPU's rounding is).
_NOISY_PSI = ("let hh = fract(sin(dot(vec4<f32>(w, p + phi), vec4<f32>(12.9898, 78.233, 37.719, 4.581))) * 43758.5453)"
              " * 2.0 - 1.0;\n"
              "  let psi_n = psi + 1.6e-4 * hh;\n"
              "  let sky_static = cos(psi_n) * (-vhat) + (s * sin(psi_n)) * w;")


@pytest.mark.gpu
@pytest.mark.parametrize("noisy", [False, True])
def test_segment_reaching_far_off_screen_near_camera_plane_settles(gpu_device, monkeypatch, noisy):
    """A segment from below the image centre to a point 86° off the axis (sky z = 0.07, ~4000 px above
    the picture), flat space: near that end a sky direction's rounding moves the pixel by ~f·ε/z² = 7 px,
    more than Δ, so a pixel-space split test never settles there (the web page's `fall`: 1.3 M
    primitives). The off-screen part is measured on the sky instead: a few levels suffice, with or
    without the noise, and the drawn line is the straight image of the segment (gnomonic projection:
    column 160, from S_A up to the top row)."""
    from bhraster.render import Renderer, projection
    from bhraster.scene import Geometry, Lines

    if noisy:
        read = projection._read
        old = "let sky_static = cos(psi) * (-vhat) + (s * sin(psi)) * w;"
        assert old in read("project.wgsl")
        monkeypatch.setattr(projection, "_read",
                            lambda name: read(name).replace(old, _NOISY_PSI) if name == "project.wgsl" else read(name))
    renderer = Renderer(flat=True, device=gpu_device)
    a = math.radians(86.0)
    P = (10.0 - 5.0 * math.cos(a), 0.0, 5.0 * math.sin(a))  # 5 units from the camera
    line = Lines(Geometry(np.array([(0.0, 0.0, -2.0), P]), np.array([[0, 1]])))
    img = renderer.render(Scene(orders=(0,), subdivision_px=1.0).add(line),
                          Camera((10.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 60.0, 320, 180))
    st = renderer.last_stats
    assert st.levels <= 6 and st.primitives_out <= 40 and st.primitives_culled == 0, st.summary()
    rows, cols = np.nonzero(img.sum(axis=2) > 0.05)
    # S_A: py = (1 − y·c·W/(z·H))·H/2 with y/z = −0.2, c = 1/tan 30°: 145.4
    y_a = (1.0 + 0.2 / math.tan(math.radians(30.0)) * 320 / 180) * 90.0
    assert set(range(0, int(y_a) - 1)) <= set(rows.tolist()) and rows.max() <= y_a + 1.5
    assert cols.min() >= 158 and cols.max() <= 161


def test_boundary_flags_mark_edges_of_one_triangle():
    from bhraster.render.subdivision import boundary_flags

    faces = np.array([[0, 1, 2], [2, 1, 3]])  # a quad: edge 1–2 shared
    edges, tri_edges = unique_edges(faces)
    flags = boundary_flags(tri_edges, len(edges))
    # e_j = (v_j, v_{j+1}): triangle 0: 0–1 alone, 1–2 shared, 2–0 alone; triangle 1: 2–1 shared, 1–3, 3–2 alone
    assert flags.tolist() == [(1 << 2) | (1 << 4), (1 << 3) | (1 << 4)]


@pytest.mark.gpu
def test_einstein_fans_do_not_reach_over_the_mesh_boundary(gpu_device, test_tables):
    """A lone triangle behind the hole whose edge passes 0.01 from the axis (within the fans' reach over
    an edge towards a neighbour, FAN_INSIDE / FAN_EXTEND): it has no neighbour there, so no fan may cover
    the sliver up to the axis (whose image would close the gap between its arc and the Einstein ring).
    Its picture with fans agrees with the ray tracer as the paper's isotropic refinement does. Control:
    with its neighbour across that edge (which the axis pierces) the same edge does get fans, and none
    with the fans switched off (FrameStats.einstein_fans counts them on the GPU)."""
    from bhraster.raytrace.compare import compare
    from bhraster.render import Renderer

    cam = Camera((30.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 40.0, 320, 180)
    pos = np.array([(-12.0, 0.01, -1.0), (-12.0, 0.01, 1.0), (-12.0, 0.6, 0.0), (-12.0, -0.6, 0.0)])
    material = Material(temperature=6500.0, emissive=True)
    scene = Scene(orders=(0, 1)).add(Mesh(Geometry(pos[:3], np.array([[0, 1, 2]])), material))
    pair = Scene(orders=(0, 1)).add(Mesh(Geometry(pos, np.array([[0, 1, 2], [1, 0, 3]])), material))
    m, n_fans, trace = {}, {}, None
    for fans in (True, False):
        r = Renderer(flat=False, tables=test_tables, device=gpu_device, einstein_fans=fans)
        out = compare(scene, cam, renderer=r, trace=trace)  # (one ray-traced reference for both)
        m[fans], trace = out["metrics"], out["trace"]
        n_fans[fans] = r.last_stats.einstein_fans
        r.render(pair, cam, read_back=False)
        n_fans[fans, "pair"] = r.last_stats.einstein_fans
    assert n_fans[True] == 0 and n_fans[True, "pair"] > 0, n_fans  # no fan over the boundary, one over the edge
    assert n_fans[False] == 0 and n_fans[False, "pair"] == 0, n_fans
    assert m[True]["object_fraction_trace"] > 0.01
    assert m[True]["class_diff"] <= m[False]["class_diff"] + 1e-4, (m[True], m[False])



def _disc(center, radius, n_rim):
    """A flat disc facing the viewer (plane x = center.x): a centre vertex and n_rim rim vertices, whose
    rim edges lie on the mesh's boundary."""
    t = 2 * math.pi * np.arange(n_rim) / n_rim
    rim = np.asarray(center) + radius * np.stack([np.zeros(n_rim), np.cos(t), np.sin(t)], -1)
    pos = np.concatenate([[center], rim])
    faces = np.array([[0, 1 + i, 1 + (i + 1) % n_rim] for i in range(n_rim)])
    return Mesh(Geometry(pos, faces), Material(temperature=6500.0, emissive=True, double_sided=True))


@pytest.mark.gpu
def _equivalent_radius(px) -> float:
    """sqrt(area / π) of the polygon with vertices px (N, 2), pixels."""
    area = 0.5 * abs(np.dot(px[:, 0], np.roll(px[:, 1], -1)) - np.dot(px[:, 1], np.roll(px[:, 0], -1)))
    return math.sqrt(area / math.pi)


def test_two_chord_outline_edges_keep_a_boundary_on_its_exact_image(gpu_device, test_tables):
    """A 16-sided disc behind the hole (order 0): its image is lensed round the shadow, the outer outline
    being the images of its 16 straight rim edges (mesh boundary) — curves that the exact solver gives
    point by point (64 per edge, the pixel formula of docs/conventions.md). Drawn as one chord per edge,
    the outline lies inside them by about Δ/2 on average; with two chords per bending edge through its
    moved midpoint (EDGE_CHORDS, chord_middle) it has no mean offset. Equivalent radii of the area
    inside the outline, rendered vs exact; the same curves through the renderer's own projection (the
    coarse test tables) separate the chords' offset from the tables' error."""
    from scipy import ndimage

    from test_render_helpers import brief_pixel, sky_direction
    from bhraster.physics import solve_rays
    from bhraster.render import Renderer
    from bhraster.render.raster import Raster

    cam = dict(position=(30.0, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=60.0,
               width=640, height=360)
    center, radius, n_rim = np.array([-20.0, 0.4, 0.3]), 7.0, 16
    disc = _disc(center, radius, n_rim)
    rim = disc.geometry.positions[1:]
    s = np.arange(64) / 64
    P = np.concatenate([rim[i] + s[:, None] * (rim[(i + 1) % n_rim] - rim[i]) for i in range(n_rim)])
    V = np.asarray(cam["position"])
    phi = np.arctan2(np.linalg.norm(np.cross(P, V), axis=1), P @ V)
    sol = solve_rays(np.linalg.norm(P, axis=1), phi, 30.0, 0)
    px = brief_pixel(np.array([sky_direction(p, V, a, 0) for p, a in zip(P, sol.psi)]), **cam)
    exact = _equivalent_radius(px)
    bias = {}
    for chords in (True, False):
        r = Renderer(tables=test_tables, device=gpu_device)
        r.raster = Raster(gpu_device, r.frame_layout, 1, shadow_mask=False)
        r.subdivider.edge_chords = chords
        img = r.render(Scene(orders=(0,)).add(disc), Camera(**cam))
        lit = ndimage.binary_fill_holes(img.sum(axis=2) > 0.0)
        bias[chords] = math.sqrt(lit.sum() / math.pi) - exact
    tables = _equivalent_radius(r.project_points(P, Camera(**cam), order=0)["pixel"]) - exact
    assert abs(tables) < 0.1, tables  # the test tables' own offset on these curves (measured: +0.08 px)
    assert abs(bias[True] - tables) < 0.05, (bias, tables)  # (measured: +0.006 px; default tables: +0.02)
    assert bias[False] - tables < -0.15, (bias, tables)  # negative control, one chord per edge (-0.31 px)
