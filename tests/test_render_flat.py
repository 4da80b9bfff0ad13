"""Flat-space mode (straight rays) against a hand-computed pinhole projection (the camera of docs/conventions.md)."""

from __future__ import annotations

import numpy as np
import pytest

from test_render_helpers import blobs, brief_pixel
from bhraster.scene import Camera, Geometry, LineMaterial, Lines, Material, Mesh, Points, PointsMaterial, Scene

pytestmark = pytest.mark.gpu

CAM = dict(position=(30.0, 4.0, 3.0), look_at=(0.0, 1.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=50.0, width=240,
           height=160)


def test_flat_point_sprites_land_on_pinhole_pixels(flat_renderer):
    pts = np.array([[0.0, 0.0, 0.0 + 5.0], [5.0, -8.0, 1.0], [-10.0, 9.0, -4.0], [12.0, 3.0, 3.5],
                    [-40.0, -20.0, 6.0]])
    scene = Scene(orders=(0,), magnification=False).add(Points(Geometry(pts, temperatures=6500.0),
                                                               PointsMaterial(size_px=4.0)))
    img = flat_renderer.render(scene, Camera(**CAM))
    found = blobs(img)
    assert len(found) == len(pts)
    V = np.array(CAM["position"])
    expect = brief_pixel(pts - V, **CAM)
    for ex in expect:
        d = min(np.hypot(c[0] - ex[0], c[1] - ex[1]) for c in found)
        assert d < 0.25, (ex, found)


def test_flat_line_is_straight_between_pinhole_end_points(flat_renderer):
    a, b = np.array([2.0, -12.0, 4.0]), np.array([-6.0, 10.0, -2.0])
    scene = Scene(orders=(0,)).add(Lines(Geometry(np.array([a, b]), np.array([[0, 1]])), LineMaterial(width_px=1.0)))
    img = flat_renderer.render(scene, Camera(**CAM))
    V = np.array(CAM["position"])
    sa, sb = brief_pixel(np.array([a - V, b - V]), **CAM)
    ys, xs = np.nonzero(img.sum(axis=2) > 0.1)
    assert len(xs) > 50
    p = np.stack([xs + 0.5, ys + 0.5], -1)
    d = sb - sa
    q = p - sa
    dist = np.abs(d[0] * q[:, 1] - d[1] * q[:, 0]) / np.linalg.norm(d)
    assert dist.max() < 1.0
    # continuous: every row between the end points holds a drawn pixel
    rows = set(ys.tolist())
    lo, hi = sorted((sa[1], sb[1]))
    assert all(r in rows for r in range(int(lo) + 1, int(hi)))


def test_flat_sphere_has_no_holes_and_pinhole_outline(flat_renderer):
    c, R = np.array([0.0, 2.0, 1.0]), 4.0
    scene = Scene(orders=(0,)).add(Mesh(Geometry.sphere(center=c, radius=R, n_lat=10, n_lon=20),
                                        Material(temperature=6500.0, emissive=True)))
    cam = Camera(**CAM)
    img = flat_renderer.render(scene, cam)
    drawn = img.sum(axis=2) > 0.1
    V = np.array(CAM["position"])
    sc = brief_pixel(c - V, **CAM)
    yy, xx = np.mgrid[0:CAM["height"], 0:CAM["width"]] + 0.5
    # the angular radius of the sphere seen from V (flat space): pixels inside a slightly smaller
    # cone are all drawn; pixels outside a slightly larger one are all background
    r, u, f = [np.asarray(x) for x in cam.basis]
    t = np.tan(np.radians(CAM["fov_deg"]) / 2)
    x = (2 * xx / CAM["width"] - 1) * t
    y = (1 - 2 * yy / CAM["height"]) * t * CAM["height"] / CAM["width"]
    dirs = x[..., None] * r + y[..., None] * u + f
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    to_c = (c - V) / np.linalg.norm(c - V)
    ang = np.arccos(np.clip(dirs @ to_c, -1, 1))
    alpha = np.arcsin(R / np.linalg.norm(c - V))
    inside = ang < alpha * 0.97 - 0.004
    outside = ang > alpha * 1.0 + 0.006
    assert inside.sum() > 500
    assert drawn[inside].all()
    assert not drawn[outside].any()
    assert 0 <= sc[0] < CAM["width"]


def test_frame_times_orbit_the_viewer(flat_renderer):
    from bhraster.render.bench import _orbit, frame_times

    scene = Scene(orders=(0,)).add(Points(Geometry(np.array([[0.0, 5.0, 0.0]])), PointsMaterial(size_px=3.0)))
    cam = Camera(**CAM)
    t = frame_times((scene, cam), 3, renderer=flat_renderer, warmup=1)
    assert len(t) == 3 and all(x > 0 for x in t)
    moved = _orbit(cam, np.radians(90.0))
    assert np.allclose(moved.position, [-4.0, 30.0, 3.0])
    assert np.isclose(np.linalg.norm(moved.position), np.linalg.norm(cam.position))


def test_msaa_keeps_geometry_and_smooths_edges(gpu_device):
    from bhraster.render import Renderer

    r4 = Renderer(flat=True, device=gpu_device, samples=4)
    pts = np.array([[5.0, -8.0, 1.0], [-10.0, 9.0, -4.0]])
    img = r4.render(Scene(orders=(0,), magnification=False).add(Points(Geometry(pts),
                                                                       PointsMaterial(size_px=5.0))), Camera(**CAM))
    found = blobs(img)
    expect = brief_pixel(pts - np.array(CAM["position"]), **CAM)
    assert len(found) == 2
    for ex in expect:
        assert min(np.hypot(c[0] - ex[0], c[1] - ex[1]) for c in found) < 0.25
    line = Lines(Geometry(np.array([[2.0, -12.0, 4.0], [-6.0, 10.0, -2.0]]), np.array([[0, 1]])))
    lum = r4.render(Scene(orders=(0,)).add(line), Camera(**CAM)).sum(axis=2)
    partial = (lum > 0.05) & (lum < 0.9 * lum.max())
    assert partial.sum() > 20  # antialiased: partly covered pixels along the line
