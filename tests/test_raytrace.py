"""The reference ray tracer (bhraster.raytrace): exact rays against the exact solver, the shadow, and
image comparisons with the GPU rasterizer (two independent renderers of the same scenes).

The accuracy targets are for 640×360 (docs/ground-truth.md): pixels classified differently ≤ 1 %,
unambiguous edge distance p99 ≤ 1 px and max ≤ 2 px. Tests run at 320×180 (CI time) with the small
"test" tables; edge distances are in pixels and keep their targets, while the fraction of pixels that
lie on edges doubles when the resolution halves, so the classification target becomes 2 %. `compare`
classifies the reference from the tracer's 4 × 4 sub-sample coverage (bhraster.raytrace.compare; the
metric itself is tested on synthetic masks in test_compare_metric.py); `metrics` of a trace without
coverage classifies by the centre rays. Point sprites (160×90) are checked separately
(test_point_sprites). The lattice's lines are 1 px wide, so every sub-pixel error flips pixels; its
difference is the rasterizer's subdivision tolerance (chords within Δ px of the exact curve, the
paper's criterion) and falls with Δ (test_lattice_difference_is_the_subdivision_tolerance).
Classification is geometric in both renderers, so objects too cold to see still count as objects.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bhraster.physics import solve_rays
from bhraster.raytrace import raytrace
from bhraster.raytrace.compare import (compare, edge_distances, geometry_mask, geometry_scene, metrics,
                                       shadow_cone)
from bhraster.raytrace.kernel import BACKGROUND, CAPTURED, LINE, TRIANGLE
from bhraster.raytrace.tracer import trace_directions
from bhraster.scene import Camera, Geometry, Material, Mesh, Points, PointsMaterial, Scene

CAM = Camera((30.0, 0.0, 2.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 60.0, 160, 90)
#: (P, image order): in front of the hole, behind it (primary and secondary images), close to it
CASES = [((5.0, -8.0, 1.0), 0), ((-14.0, 1.5, 1.0), 0), ((-14.0, 1.5, 1.0), 1), ((3.0, 3.0, 0.5), 0),
         ((-6.0, 0.3, 0.2), 1), ((-6.0, 0.3, 0.2), 0)]


def _exact(P, k, cam=CAM):
    """World direction of the order-k image of P and the direction the light leaves P (solve_rays)."""
    V = np.asarray(cam.position, float)
    v = np.linalg.norm(V)
    P = np.asarray(P, float)
    p = np.linalg.norm(P)
    phi = math.acos(np.clip(P @ V / (p * v), -1, 1))
    sol = solve_rays(p, phi, v, k)
    w = P - (P @ V) / v ** 2 * V
    w /= np.linalg.norm(w)
    s = 1.0 if k % 2 == 0 else -1.0
    sky = math.cos(sol.psi) * (-V / v) + s * math.sin(sol.psi) * w
    phat = math.cos(phi) * V / v + math.sin(phi) * w
    ehat = math.sin(phi) * V / v - math.cos(phi) * w
    view = math.cos(sol.gamma) * phat + s * math.sin(sol.gamma) * ehat
    return sky, view


def _sphere_scene(P, radius, orders=(0, 1), n=48):
    return Scene(orders=orders).add(Mesh(Geometry.sphere(P, radius, n_lat=n, n_lon=2 * n),
                                         Material(temperature=6500.0)))


@pytest.mark.parametrize("P,k", CASES)
def test_ray_hits_where_the_exact_solver_says(P, k):
    sky, view = _exact(P, k)
    r = trace_directions(_sphere_scene(P, 0.3), CAM, sky[None])
    assert r["kind"][0] == TRIANGLE and r["order"][0] == k
    # the ray aimed at the centre's image meets the (faceted, inscribed) sphere of radius 0.3 at its surface
    assert 0.2975 < np.linalg.norm(r["position"][0] - np.asarray(P)) < 0.3001
    # a tiny sphere: the light leaves it in the exact solver's direction (angle gamma)
    r = trace_directions(_sphere_scene(P, 0.003, n=12), CAM, sky[None])
    assert r["kind"][0] == TRIANGLE and r["order"][0] == k
    assert math.degrees(math.acos(np.clip(r["view"][0] @ view, -1, 1))) < 0.1


def test_pixel_of_a_sphere_centre_shows_the_sphere():
    objs = [Mesh(Geometry.sphere(P, 0.5, n_lat=16, n_lon=32))
            for P in ((5.0, -8.0, 1.0), (-14.0, 1.5, 1.0), (3.0, 3.0, 0.5))]
    scene = Scene(orders=(0, 1)).add(*objs)
    res = raytrace(scene, CAM, progress=False)
    for j, (P, k) in enumerate([((5.0, -8.0, 1.0), 0), ((-14.0, 1.5, 1.0), 0), ((-14.0, 1.5, 1.0), 1),
                                ((3.0, 3.0, 0.5), 0)]):
        j = [0, 1, 1, 2][j]
        sky, _ = _exact(P, k)
        px, py = CAM.pixel_of_direction(sky)
        i, jj = int(py), int(px)
        assert res.object_id[i, jj] == j and res.order[i, jj] == k, (P, k, px, py)


@pytest.mark.parametrize("v,look,fov", [(10.0, 0.0, 60.0), (1.3, 2.0, 170.0)])
def test_shadow_is_black(v, look, fov):
    """Pixels inside the shadow's cone, sin ψc = (3√3/2)·sqrt(1 − 1/v)/v (ψc > 90° inside the photon
    sphere), are captured rays drawn black; outside it the background shows (no objects)."""
    cam = Camera((v, 0.0, 0.0), (look * v, 0.0, 0.0), (0.0, 0.0, 1.0), fov, 96, 54)
    bg = (0.2, 0.3, 0.4)
    res = raytrace(Scene(orders=(0, 1), background=bg), cam, progress=False)
    right, up, fwd = cam.basis
    t = cam.tan_half_fov
    xs = (2.0 * (np.arange(96) + 0.5) / 96 - 1.0) * t
    ys = (1.0 - 2.0 * (np.arange(54) + 0.5) / 54) * t * 54 / 96
    d = xs[None, :, None] * right + ys[:, None, None] * up + fwd
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    psi = np.degrees(np.arccos(np.clip(-d[..., 0], -1, 1)))
    s = 1.5 * math.sqrt(3) * math.sqrt(1 - 1 / v) / v
    psi_c = math.degrees(math.asin(min(s, 1.0)))
    if v < 1.5:
        psi_c = 180.0 - psi_c
    inside, outside = psi < psi_c - 0.2, psi > psi_c + 0.2
    assert inside.sum() > 50 and outside.sum() > 50
    assert np.all(res.kind[inside] == CAPTURED) and np.all(res.image[inside] == 0.0)
    assert np.all(res.kind[outside] == BACKGROUND) and np.allclose(res.image[outside], bg)
    assert np.array_equal(shadow_cone(cam)[inside | outside], inside[inside | outside])


def test_edge_distance_of_shifted_disc():
    yy, xx = np.mgrid[0:90, 0:160]
    a = np.hypot(xx - 80, yy - 45) < 20
    b = np.hypot(xx - 82, yy - 45) < 20
    d = edge_distances(a, b)
    assert 1.5 <= np.percentile(d, 99) <= 2.5 and d.max() <= 2.5
    assert edge_distances(a, a).max() == 0.0


def _scene(name, w=320, h=180, **over):
    from bhraster.scene.builtin import BUILTIN

    s, c = BUILTIN[name](w, h)
    kw = dict(objects=s.objects, lights=s.lights, orders=s.orders, subdivision_px=s.subdivision_px,
              background=s.background, magnification=s.magnification, exposure=s.exposure)
    kw.update(over)
    return Scene(**kw), c


#: the issue's targets at 640×360, scaled to the tests' 320×180 (module docstring)
TARGET_CLASS, TARGET_P99, TARGET_MAX = 0.02, 1.0, 2.0


def _assert_targets(m, max_class):
    assert m["object_fraction_trace"] > 0.05, m  # the scene is on screen
    assert m["class_diff"] <= min(max_class, TARGET_CLASS), m
    assert m["edge_p99_px"] <= TARGET_P99 and m["edge_max_px"] <= TARGET_MAX, m


@pytest.mark.parametrize("name,max_class,max_colour", [
    ("earth", 0.002, 1.5),   # the textured sphere
    ("teapot", 0.006, 8.0),
    ("disc", 0.004, 0.6),
])
def test_rasterizer_agrees_with_ray_tracer(bh_renderer, name, max_class, max_colour):
    scene, cam = _scene(name)
    m = compare(scene, cam, renderer=bh_renderer)["metrics"]
    _assert_targets(m, max_class)
    assert m["colour_diff_mean_objects"] <= max_colour, m


def test_lattice_meets_the_targets_at_the_scenes_threshold(bh_renderer):
    """The lattice (1-px lines, orders 0 and 1) at the scene's own Δ = 1 px. The paper's criterion leaves
    chords up to Δ from the exact curve, a whole line width; bhraster draws each finished segment as the
    two chords through its (already projected) midpoint, within about Δ/4 (before: 1.55 % of pixels
    classified differently at 640×360, after 0.44 %). Finer Δ changes little now."""
    from dataclasses import replace

    scene, cam = _scene("lattice")
    assert scene.subdivision_px == 1.0
    tr = raytrace(scene, cam, progress=False)
    m = {}
    for delta in (1.0, 0.25):
        s = replace(scene, subdivision_px=delta)
        m[delta] = metrics(bh_renderer.render(s, cam), tr, s, cam,
                           raster_geometry=bh_renderer.render(geometry_scene(s), cam))
    _assert_targets(m[1.0], 0.009)
    assert m[1.0]["colour_diff_mean_objects"] <= 1.0, m[1.0]
    assert m[1.0]["class_diff"] <= m[0.25]["class_diff"] + 0.003, m


def test_cold_objects_are_classified_by_geometry(bh_renderer):
    """A sphere at 150 K is drawn black by both renderers (below the colour table): it still counts as an
    object in both (the geometry frame), so the comparison measures where it is, not its colour."""
    obj = Mesh(Geometry.sphere((-14.0, 1.5, 1.0), 2.0, n_lat=24, n_lon=48), Material(temperature=150.0, emissive=True))
    scene = Scene(orders=(0, 1)).add(obj)
    out = compare(scene, CAM, renderer=bh_renderer)
    m = out["metrics"]
    assert np.all(out["raster"] == 0.0) and np.all(out["trace"].image == 0.0)
    assert geometry_mask(out["raster_geometry"]).mean() > 0.01 and out["trace"].geometry.mean() > 0.01
    assert m["class_diff"] <= 0.01 and m["edge_p99_px"] <= 1.0, m


def _exact_pixels(P, k, cam):
    """Pixel coordinates (docs/conventions.md) of the order-k images of world points P (N, 3), from solve_rays."""
    V = np.asarray(cam.position, float)
    v = np.linalg.norm(V)
    p = np.linalg.norm(P, axis=1)
    phi = np.arctan2(np.linalg.norm(np.cross(P, V), axis=1), P @ V)
    sol = solve_rays(p, phi, v, k, full=False)
    w = P - np.outer(P @ V / v ** 2, V)
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    s = 1.0 if k % 2 == 0 else -1.0
    sky = np.cos(sol.psi)[:, None] * (-V / v) + s * np.sin(sol.psi)[:, None] * w
    px = cam.pixel_of_direction(sky)
    px[sky @ cam.basis[2] <= 0] = np.nan
    return px


def test_line_pixels_lie_within_half_the_width_of_the_exact_curve():
    """Lines of width_px = 1: a pixel is a line pixel iff its centre is within 0.51 px of the exact image
    of a segment (lines.wgsl). Checked against the images of densely sampled lattice points from
    solve_rays, both orders, including the order-1 images squeezed next to the photon ring (where one
    pixel spans world units and a linearised width would be wrong)."""
    from scipy.spatial import cKDTree

    scene, cam = _scene("lattice", 160, 90)
    res = raytrace(scene, cam, progress=False)
    lines = scene.objects[0]
    g = lines.geometry
    a, b = g.positions[g.indices[:, 0]], g.positions[g.indices[:, 1]]
    t = np.linspace(0.0, 1.0, 513)  # on screen at most 0.12 px apart
    P = (a[:, None] + t[None, :, None] * (b - a)[:, None]).reshape(-1, 3)
    P = P[np.linalg.norm(P, axis=1) >= 1.01]
    pts = np.concatenate([_exact_pixels(P, k, cam) for k in scene.orders])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    yy, xx = np.mgrid[0:cam.height, 0:cam.width]
    centres = np.stack([xx.ravel() + 0.5, yy.ravel() + 0.5], axis=1)
    dist = cKDTree(pts).query(centres)[0].reshape(cam.height, cam.width)  # ≤ 0.003 px above the truth
    line = res.kind == LINE
    assert line.mean() > 0.05
    # no pixel drawn too far from a curve: 0.51 px across, 0.51·√2 at the corners of the square ends
    # (where a line is cut at r = 1.01 next to the hole)
    assert np.all(dist[line] <= 0.51 * math.sqrt(2.0) + 0.02) and np.mean(dist[line] > 0.53) < 0.002
    assert np.all(line[(dist <= 0.49) & (res.kind != CAPTURED)])  # and none missed


@pytest.mark.parametrize("orders,magnify,max_class", [((0,), False, 0.004), ((0, 1), True, 0.012)])
def test_point_sprites(bh_renderer, orders, magnify, max_class):
    """Sprites of size_px: discs around the image point in both renderers, the tracer's at the exact
    image (solver) with the exact magnification (radius × sqrt(mag), clamped, and its gain), also for
    the strongly demagnified secondary images. Measured (160×90): 0.18 % primary without magnification,
    0.6 % with both orders and magnification."""
    rng = np.random.default_rng(3)
    right, up, fwd = CAM.basis
    d = fwd + rng.uniform(-0.55, 0.55, (300, 1)) * right + rng.uniform(-0.3, 0.3, (300, 1)) * up
    P = CAM.position + rng.uniform(15.0, 80.0, (300, 1)) * d / np.linalg.norm(d, axis=1, keepdims=True)
    P = P[np.linalg.norm(P, axis=1) > 4.0]
    scene = Scene(orders=orders, magnification=magnify).add(Points(Geometry(P, temperatures=6500.0),
                                                                   PointsMaterial(size_px=3.0)))
    out = compare(scene, CAM, renderer=bh_renderer, n=2)  # 2×2 reference rays: sprites are all edge
    m = out["metrics"]
    assert m["object_fraction_trace"] > 0.03
    assert m["class_diff"] <= max_class and m["edge_p99_px"] <= 1.0 and m["colour_diff_mean_objects"] <= 4.0, m


def test_cli_raytrace_and_errors(tmp_path, capsys):
    from bhraster.cli.main import main

    out = tmp_path / "e.png"
    assert main(["raytrace", "earth", "-o", str(out), "--width", "64", "--height", "36", "--quiet"]) == 0
    from PIL import Image

    img = np.asarray(Image.open(out))
    assert img.shape == (36, 64, 3) and img.max() > 50
    assert main(["raytrace", "no-such-scene", "-o", str(tmp_path / "x.png")]) == 2
    assert main(["raytrace", "earth", "-o", str(tmp_path / "x.jpg")]) == 2
    err = capsys.readouterr().err
    assert err.count("bhraster: error:") == 2 and not (tmp_path / "x.png").exists()


def test_cli_compare_json(bh_renderer, monkeypatch, capsys, tmp_path):
    import bhraster.render
    from PIL import Image

    monkeypatch.setattr(bhraster.render, "Renderer", lambda: bh_renderer)
    from bhraster.cli.main import main

    sbs = tmp_path / "sbs.jpg"
    assert main(["compare", "earth", "--width", "96", "--height", "54", "--json", "--subdivision", "0.5",
                 "--side-by-side", str(sbs)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()]
    assert len(lines) == 1
    m = json.loads(lines[0])
    for key in ("class_diff", "edge_p99_px", "edge_max_px", "colour_diff_mean", "raster_seconds", "trace_seconds"):
        assert key in m
    assert m["class_diff"] < 0.01 and m["subdivision_px"] == 0.5
    im = np.asarray(Image.open(sbs))  # rasterizer | ray tracer | difference, under a caption strip
    assert im.shape == (54 + 16, 3 * 96 + 8, 3)
    assert np.abs(im[16:, :96].astype(int) - im[16:, 100:196].astype(int)).mean() < 8  # the two renders
    assert main(["compare", "earth", "--side-by-side", str(tmp_path / "x.gif")]) == 2
    assert main(["compare", "earth", "--subdivision", "0.0"]) == 2
    assert capsys.readouterr().err.count("bhraster: error:") == 2 and not (tmp_path / "x.gif").exists()


def test_metrics_detect_a_small_error(bh_renderer):
    """Negative control: a tracer image from a camera turned by ~2 px fails the thresholds used above."""
    from bhraster.raytrace.compare import metrics

    scene, cam = _scene("earth", 160, 90)
    img = bh_renderer.render(scene, cam)
    turn = 2.0 * 2.0 * cam.tan_half_fov / cam.width  # ~2 px
    right, up, fwd = cam.basis
    look = cam.position + 100.0 * (fwd + turn * right)
    other = Camera(cam.position, look, cam.up, cam.fov_deg, cam.width, cam.height)
    geo = bh_renderer.render(geometry_scene(scene), cam)
    m = metrics(img, raytrace(scene, other, progress=False), scene, cam, raster_geometry=geo)
    assert m["class_diff"] > 0.005 and m["edge_p99_px"] >= 1.9, m
    m = metrics(img, raytrace(scene, other, progress=False), scene, cam)  # the colour rule, both images
    assert m["class_diff"] > 0.005 and m["edge_p99_px"] >= 1.9, m


def test_einstein_ring_fans_match_the_ray_tracer_with_fewer_primitives(gpu_device, test_tables):
    """A sphere on the axis behind the hole is seen as two rings (orders 0 and 1). Cut into sectors about
    the axis' pierce points (Einstein-ring fans), its subdivision settles before the level cap with far
    fewer primitives than the paper's isotropic refinement, which runs to the cap there; the picture
    agrees with the ray tracer at least as well. (Viewer a little off the x axis: no vertex on it.)"""
    from bhraster.render import Renderer

    cam = Camera(position=(30.0, 0.01, 0.003), look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=40, width=320, height=180)
    sphere = Geometry.sphere((-12.0, 0.0, 0.0), 1.0, n_lat=12, n_lon=24)
    scene = Scene(orders=(0, 1), objects=[Mesh(Geometry(sphere.positions, sphere.indices), Material(temperature=6500.0))])
    fans = Renderer(flat=False, tables=test_tables, device=gpu_device)
    iso = Renderer(flat=False, tables=test_tables, device=gpu_device, einstein_fans=False)
    out = compare(scene, cam, renderer=fans)
    m_fan = out["metrics"]
    s_fan = fans.last_stats
    m_iso = compare(scene, cam, renderer=iso, trace=out["trace"])["metrics"]  # the same reference
    s_iso = iso.last_stats
    assert s_fan.einstein_fans > 0 and s_iso.einstein_fans == 0, (s_fan, s_iso)  # fans made, and none when off
    assert s_iso.levels == iso.level_cap + 1  # isotropic: to the cap at the pierce points
    assert s_fan.levels < fans.level_cap + 1 and s_fan.primitives_out < 0.7 * s_iso.primitives_out, (s_fan, s_iso)
    _assert_targets(m_fan, 0.01)
    assert m_fan["class_diff"] <= m_iso["class_diff"] + 2e-4, (m_fan, m_iso)
    assert m_fan["colour_diff_mean_objects"] <= m_iso["colour_diff_mean_objects"] + 0.5, (m_fan, m_iso)


def test_einstein_ring_fan_of_a_large_pierced_triangle(gpu_device, test_tables):
    """One triangle 60 units across, 12 behind the hole, the axis through it: its two rings (orders 0 and
    1) are each drawn from a fan of a few hundred triangles and agree with the ray tracer (edge max
    <= 2 px). The isotropic refinement reaches the level cap with ~2,000 triangles and leaves holes where
    the pierce point's neighbourhood is cut at the cap (edge max ~16 px on this machine)."""
    from bhraster.render import Renderer

    cam = Camera((30.0, 0.3, 0.2), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 60.0, 320, 180)
    tri = np.array([(-12.0, -30.0, -18.0), (-12.0, 30.0, -18.0), (-12.0, 0.1, 30.0)])
    scene = Scene(orders=(0, 1)).add(Mesh(Geometry(tri, np.array([[0, 1, 2]])),
                                          Material(temperature=6500.0, emissive=True)))
    r = Renderer(flat=False, tables=test_tables, device=gpu_device)
    m = compare(scene, cam, renderer=r)["metrics"]
    assert r.last_stats.einstein_fans > 0, r.last_stats
    assert r.last_stats.primitives_out < 1000 and r.last_stats.levels < r.level_cap + 1, r.last_stats
    _assert_targets(m, 0.005)
