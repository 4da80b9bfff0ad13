"""Black-hole mode against the exact solver (bhraster.physics.solve_rays) and the camera formula of
docs/conventions.md, which the tests compute themselves (render_helpers), never from the renderer's code
or images."""

from __future__ import annotations

import numpy as np
import pytest

from test_render_helpers import blobs, brief_pixel, camera_frame, sky_direction
from bhraster.scene import Camera, Geometry, LineMaterial, Lines, Material, Mesh, Points, PointsMaterial, Scene

pytestmark = pytest.mark.gpu

V = np.array([30.0, 0.0, 0.0])
CAM = dict(position=tuple(V), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=60.0, width=240, height=135)


def exact_pixels(P, order, cam=CAM):
    """Exact image pixels of world points P (N, 3) for one order (NaN where behind the camera)."""
    from bhraster.physics import solve_rays

    P = np.atleast_2d(np.asarray(P, float))
    Vv = np.asarray(cam["position"], float)
    p = np.linalg.norm(P, axis=1)
    phi = np.arctan2(np.linalg.norm(np.cross(P, Vv), axis=1), P @ Vv)
    sol = solve_rays(p, phi, np.linalg.norm(Vv), order)
    d = np.array([sky_direction(Pi, Vv, psi, order) for Pi, psi in zip(P, sol.psi)])
    r, u, f = camera_frame(cam["position"], cam["look_at"], cam["up"])
    px = brief_pixel(d, **cam)
    px[(d @ f) <= 0.05] = np.nan
    return px


def _pixel_angles(cam):
    """Angle of each pixel centre's direction from the camera's forward axis."""
    h, w = cam["height"], cam["width"]
    yy, xx = np.mgrid[0:h, 0:w] + 0.5
    t = np.tan(np.radians(cam["fov_deg"]) / 2)
    x = (2 * xx / w - 1) * t
    y = (1 - 2 * yy / h) * t * h / w
    return np.arctan(np.hypot(x, y)), np.arctan2(y, x)


@pytest.mark.parametrize("order", [0, 1])
def test_point_sprites_match_exact_images(bh_renderer, order):
    pts = np.array([[-10.0, 6.0, 2.0], [5.0, 8.0, -3.0], [-20.0, -5.0, 4.0], [0.0, -6.0, -1.5],
                    [-6.0, 0.5, -0.5], [12.0, -2.0, 3.0]])
    scene = Scene(orders=(order,), magnification=False).add(Points(Geometry(pts, temperatures=6500.0),
                                                                   PointsMaterial(size_px=3.0)))
    img = bh_renderer.render(scene, Camera(**CAM))
    found = blobs(img, threshold=0.05)
    expect = exact_pixels(pts, order)
    inside = np.all((expect > 3) & (expect < np.array([CAM["width"], CAM["height"]]) - 3), axis=1)
    assert inside.sum() >= 4
    for ex in expect[inside]:
        d = min(np.hypot(c[0] - ex[0], c[1] - ex[1]) for c in found)
        assert d < 0.5, (order, ex, found)
    assert len(found) == inside.sum()


@pytest.mark.parametrize("order", [0, 1])
def test_line_near_hole_follows_exact_image(bh_renderer, order):
    a, b = np.array([-5.0, -14.0, 1.2]), np.array([-5.0, 14.0, 1.2])
    scene = Scene(orders=(order,), subdivision_px=0.5).add(
        Lines(Geometry(np.array([a, b]), np.array([[0, 1]]), temperatures=6500.0), LineMaterial(width_px=1.0)))
    img = bh_renderer.render(scene, Camera(**CAM))
    drawn = img.sum(axis=2) > 0.05
    ys, xs = np.nonzero(drawn)
    t = np.linspace(0.0, 1.0, 4001)
    curve = exact_pixels(a[None] + t[:, None] * (b - a)[None], order)
    curve = curve[np.all(np.isfinite(curve), axis=1)]
    vis = np.all((curve > 0) & (curve < np.array([CAM["width"], CAM["height"]])), axis=1)
    assert vis.sum() > 100
    # the exact curve is bent (not the straight chord between its image end points)
    pix = np.stack([xs + 0.5, ys + 0.5], -1)
    from scipy.spatial import cKDTree

    tree = cKDTree(curve)
    d_drawn, _ = tree.query(pix)
    assert len(pix) > 50
    assert d_drawn.max() < 1.0, d_drawn.max()  # every drawn pixel centre within 1 px of the exact curve
    dtree = cKDTree(pix)
    d_curve, _ = dtree.query(curve[vis])
    assert d_curve.max() < 1.0, d_curve.max()  # the curve is covered: no gap


@pytest.mark.parametrize("orders", [(0,), (0, 1)])
def test_closed_sphere_near_hole_has_no_cracks(bh_renderer, orders):
    from scipy import ndimage

    # single-sided: a crack would show the background, not the inside of the far side
    sphere = Mesh(Geometry.sphere(center=(-3.0, 2.5, 0.5), radius=2.0, n_lat=8, n_lon=16),
                  Material(temperature=6500.0, emissive=True, double_sided=False))
    scene = Scene(orders=orders, subdivision_px=1.0).add(sphere)
    img = bh_renderer.render(scene, Camera(**dict(CAM, fov_deg=30.0, width=200, height=200)))
    drawn = img.sum(axis=2) > 0.05
    lab, n = ndimage.label(drawn)
    assert drawn.sum() > 200
    holes = ndimage.binary_fill_holes(drawn) & ~drawn
    assert holes.sum() == 0, np.argwhere(holes)[:10]
    assert bh_renderer.last_stats.budget_hits == 0


def test_sphere_behind_hole_draws_ring_without_smear(bh_renderer):
    from bhraster.physics import solve_rays

    c, R = np.array([-10.0, 0.0, 0.0]), 1.5
    sphere = Mesh(Geometry.sphere(center=c, radius=R, n_lat=12, n_lon=24), Material(temperature=6500.0,
                                                                                     emissive=True))
    cam = dict(CAM, width=200, height=200, fov_deg=40.0)
    img = bh_renderer.render(Scene(orders=(0,)).add(sphere), Camera(**cam))
    drawn = img.sum(axis=2) > 0.05
    # Exact angular range of the images of the sphere's surface points.
    rng = np.random.default_rng(1)
    d = rng.normal(size=(4000, 3))
    P = c + R * d / np.linalg.norm(d, axis=1, keepdims=True)
    p = np.linalg.norm(P, axis=1)
    phi = np.arctan2(np.linalg.norm(np.cross(P, V), axis=1), P @ V)
    psi = solve_rays(p, phi, 30.0, 0).psi
    lo, hi = psi.min(), psi.max()
    ang, az = _pixel_angles(cam)
    pix = np.radians(cam["fov_deg"]) / cam["width"]  # about one pixel in angle
    assert drawn.sum() > 300
    assert not drawn[(ang < lo - 1.5 * pix) | (ang > hi + 1.5 * pix)].any()  # no smear
    # closed ring: every azimuth sector holds drawn pixels
    sectors = np.floor((az[drawn] + np.pi) / (2 * np.pi) * 36).astype(int) % 36
    assert len(set(sectors.tolist())) == 36


def _patch(n=4):
    """An open square patch (x = −3, 0.8 <= y <= 8.8, −4 <= z <= 4) of 2·n² triangles, one-sided: a crack
    shows the background, not a back face."""
    y, z = np.meshgrid(np.linspace(0.8, 8.8, n + 1), np.linspace(-4.0, 4.0, n + 1), indexing="ij")
    pos = np.stack([np.full(y.size, -3.0), y.ravel(), z.ravel()], -1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return Mesh(Geometry(pos, faces), Material(temperature=6500.0, emissive=True))


@pytest.mark.parametrize("delta", [1.0, 4.0])
def test_open_patch_near_hole_has_no_cracks(bh_renderer, delta):
    from scipy import ndimage

    cam = dict(CAM, fov_deg=30.0, width=200, height=200)
    img = bh_renderer.render(Scene(orders=(0,), subdivision_px=delta).add(_patch()), Camera(**cam))
    drawn = img.sum(axis=2) > 0.05
    assert drawn.sum() > 300
    assert bh_renderer.last_stats.primitives_out > 32  # it was subdivided
    holes = ndimage.binary_fill_holes(drawn) & ~drawn
    assert holes.sum() == 0, np.argwhere(holes)[:10]


def test_memory_budget_hit_keeps_lines_connected(gpu_device, test_tables):
    """The paper's Fig. 13 (lines falling apart when the output buffer overflows) cannot happen: with a
    tiny memory budget the subdivision stops early, reports it, and draws coarser connected lines."""
    from scipy import ndimage

    from bhraster.render import Renderer

    r = Renderer(tables=test_tables, device=gpu_device, memory_budget_mib=0.001, min_capacity=4)
    # a segment through strongly bent rays close to the hole (passes behind it at r ≈ 2.2)
    line = Lines(Geometry(np.array([[-2.0, -14.0, 0.9], [-2.0, 14.0, 0.9]]), np.array([[0, 1]])),
                 LineMaterial(width_px=1.0))
    img = r.render(Scene(orders=(0,), subdivision_px=0.25).add(line), Camera(**CAM))
    assert r.last_stats.budget_hits >= 1
    assert 2 <= r.last_stats.primitives_out < 24  # coarser than without the budget
    drawn = img.sum(axis=2) > 0.05
    lab, n = ndimage.label(drawn, structure=np.ones((3, 3)))
    sizes = np.bincount(lab.ravel())[1:]
    assert n >= 1 and sizes.max() > 100
    # one connected curve on screen (tiny specks from the image border aside)
    assert (sizes > 3).sum() == 1, sizes


@pytest.mark.parametrize("v", [30.0, 6.0])
def test_shadow_of_the_hole_on_a_bright_background(bh_renderer, flat_renderer, v):
    """Rays from inside sin(psi) < (3√3/2)·sqrt(1 − 1/v)/v fall into the hole: a black disc (no disc in
    flat space)."""
    cam = dict(CAM, position=(v, 0.0, 0.0), width=160, height=160, fov_deg=90.0 if v < 10 else 30.0)
    scene = Scene(orders=(0,), background=(1.0, 1.0, 1.0))
    dark = bh_renderer.render(scene, Camera(**cam)).sum(axis=2) < 0.5
    ang, _ = _pixel_angles(cam)
    psi_s = np.arcsin(1.5 * np.sqrt(3.0) * np.sqrt(1 - 1 / v) / v)
    pix = np.radians(cam["fov_deg"]) / cam["width"]
    assert dark[ang < psi_s - pix].all() and not dark[ang > psi_s + pix].any()
    assert not (flat_renderer.render(scene, Camera(**cam)).sum(axis=2) < 0.5).any()


def test_chunked_object_stays_crack_free(bh_renderer, monkeypatch):
    """Objects too big for one storage binding are split into chunks; chunk borders must not crack."""
    from scipy import ndimage

    import bhraster.render.packing as packing

    monkeypatch.setattr(packing, "CHUNK_PRIMS", 7)
    cam = dict(CAM, fov_deg=30.0, width=200, height=200)
    img = bh_renderer.render(Scene(orders=(0,), subdivision_px=1.0).add(_patch()), Camera(**cam))
    drawn = img.sum(axis=2) > 0.05
    assert drawn.sum() > 300
    assert (ndimage.binary_fill_holes(drawn) & ~drawn).sum() == 0


@pytest.mark.parametrize("order", [0, 1])
def test_single_sided_surface_is_seen_from_the_side_the_ray_leaves(bh_renderer, order):
    """double_sided = False: a point is drawn iff the exact ray to the viewer leaves it on its normal's
    side (no winding or image-parity assumption)."""
    from bhraster.physics import solve_rays

    base = _patch().geometry
    c = base.positions.mean(axis=0)
    p = np.linalg.norm(c)
    phi = np.arctan2(np.linalg.norm(np.cross(c, V)), c @ V)
    g = solve_rays(p, phi, 30.0, order).gamma
    ph = c / p
    e = V / 30.0 - (V / 30.0 @ ph) * ph
    e /= np.linalg.norm(e)
    leave = np.cos(g) * ph + (1 if order % 2 == 0 else -1) * np.sin(g) * e
    for sign in (1.0, -1.0):
        faces = base.indices if sign > 0 else base.indices[:, ::-1]
        normals = np.tile([sign, 0.0, 0.0], (len(base.positions), 1))
        mesh = Mesh(Geometry(base.positions, faces, normals=normals),
                    Material(temperature=6500.0, emissive=True, double_sided=False))
        drawn = (bh_renderer.render(Scene(orders=(order,)).add(mesh), Camera(**CAM)).sum(axis=2) > 0.05).sum()
        seen = leave @ np.array([sign, 0.0, 0.0]) > 0
        assert (drawn > 10) if seen else (drawn == 0), (sign, drawn, seen)
