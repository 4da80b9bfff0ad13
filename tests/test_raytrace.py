"""The reference ray tracer (bhraster.raytrace): exact rays against the exact solver, the shadow, and
image comparisons with the GPU rasterizer (two independent renderers of the same scenes).

Thresholds were set from measured figures (lavapipe, the small "test" ray tables), with a margin:
  scene (160×90)          class diff   edge p99   colour diff on objects (sRGB 0-255)
  lattice, Δ = 0.25 px      1.6 %       1.0 px     —
  earth (textured)          0.02 %      1.0 px     0.75
  teapot                    0.6 %       1.0 px     4.8
  disc (emissive, Doppler)  0.45 %      1.4 px     0.18
  point sprites, order 0    0.37 %      1.0 px     2.8      (magnification = false)
The lattice's lines are 1 px wide, so every sub-pixel shift flips pixels: with the scene's own
subdivision_px = 1 the difference is 2.7 % (balanced between the two renderers), at 0.25 it is 1.6 %.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bhraster.physics import solve_rays
from bhraster.raytrace import raytrace
from bhraster.raytrace.compare import compare, edge_distances, shadow_cone
from bhraster.raytrace.kernel import BACKGROUND, CAPTURED, TRIANGLE
from bhraster.raytrace.tracer import trace_directions
from bhraster.scene import Camera, Lines, Material, Mesh, Points, Scene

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
    return Scene(orders=orders).add(Mesh.sphere(P, radius, n_lat=n, n_lon=2 * n, material=Material(temperature=6500.0)))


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
    objs = [Mesh.sphere(P, 0.5, n_lat=16, n_lon=32) for P in ((5.0, -8.0, 1.0), (-14.0, 1.5, 1.0), (3.0, 3.0, 0.5))]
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


def _scene(name, w=160, h=90, **over):
    from bhraster.scene.builtin import BUILTIN

    s, c = BUILTIN[name](w, h)
    kw = dict(objects=s.objects, lights=s.lights, orders=s.orders, subdivision_px=s.subdivision_px,
              background=s.background, magnification=s.magnification, exposure=s.exposure)
    kw.update(over)
    return Scene(**kw), c


@pytest.mark.parametrize("name,over,max_class,max_p99,max_colour", [
    ("lattice", {"subdivision_px": 0.25}, 0.025, 1.5, None),
    ("earth", {}, 0.005, 1.5, 3.0),
    ("teapot", {}, 0.015, 1.5, 10.0),
    ("disc", {}, 0.01, 2.0, 1.0),
])
def test_rasterizer_agrees_with_ray_tracer(bh_renderer, name, over, max_class, max_p99, max_colour):
    scene, cam = _scene(name, **over)
    out = compare(scene, cam, renderer=bh_renderer)
    m = out["metrics"]
    assert m["object_fraction_trace"] > 0.05  # the scene is on screen
    assert m["class_diff"] <= max_class, m
    assert m["edge_p99_px"] <= max_p99, m
    if max_colour is not None:
        assert m["colour_diff_mean_objects"] <= max_colour, m


def test_point_sprites_without_magnification(bh_renderer):
    """Sprites of size_px keep their size (magnification = false): same discs in both renderers. Primary
    images only: in the strongly demagnified secondary images one pixel spans world units, where the
    tracer's local (linearised) pixel distance is only approximate (measured 1.1 % with orders 0, 1)."""
    rng = np.random.default_rng(3)
    right, up, fwd = CAM.basis
    d = fwd + rng.uniform(-0.55, 0.55, (300, 1)) * right + rng.uniform(-0.3, 0.3, (300, 1)) * up
    P = CAM.position + rng.uniform(15.0, 80.0, (300, 1)) * d / np.linalg.norm(d, axis=1, keepdims=True)
    P = P[np.linalg.norm(P, axis=1) > 4.0]
    scene = Scene(orders=(0,), magnification=False).add(Points(P, temperature=6500.0, size_px=3.0))
    out = compare(scene, CAM, renderer=bh_renderer)
    m = out["metrics"]
    assert m["object_fraction_trace"] > 0.03
    assert m["class_diff"] <= 0.008 and m["edge_p99_px"] <= 1.5 and m["colour_diff_mean_objects"] <= 5.0, m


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


def test_cli_compare_json(bh_renderer, monkeypatch, capsys):
    import bhraster.render

    monkeypatch.setattr(bhraster.render, "Renderer", lambda: bh_renderer)
    from bhraster.cli.main import main

    assert main(["compare", "earth", "--width", "96", "--height", "54", "--json"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()]
    assert len(lines) == 1
    m = json.loads(lines[0])
    for key in ("class_diff", "edge_p99_px", "edge_max_px", "colour_diff_mean", "raster_seconds", "trace_seconds"):
        assert key in m
    assert m["class_diff"] < 0.01


def test_metrics_detect_a_small_error(bh_renderer):
    """Negative control: a tracer image from a camera turned by ~2 px fails the thresholds used above."""
    from bhraster.raytrace.compare import metrics

    scene, cam = _scene("earth")
    img = bh_renderer.render(scene, cam)
    turn = 2.0 * 2.0 * cam.tan_half_fov / cam.width  # ~2 px
    right, up, fwd = cam.basis
    look = cam.position + 100.0 * (fwd + turn * right)
    other = Camera(cam.position, look, cam.up, cam.fov_deg, cam.width, cam.height)
    m = metrics(img, raytrace(scene, other, progress=False), scene, cam)
    assert m["class_diff"] > 0.005 and m["edge_p99_px"] >= 1.9, m
