"""The ray tracer around a spinning hole (raytrace/kerr_kernel.py, kerr_tracer.py) against independent
computations: the Schwarzschild tracer (another equation, the orbit equation in the azimuth) as χ → 0,
the closed-form two-point solver (physics/kerr_rays.py: elliptic integrals and quadratures) at the hit
points, and the analytic edge of the shadow (physics.kerr.critical_curve, the photon-shell formula)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from bhraster.errors import InputError
from bhraster.physics import kerr
from bhraster.physics.kerr_rays import solve_kerr
from bhraster.raytrace import raytrace, trace_directions
from bhraster.scene.camera import Camera
from bhraster.scene.geometry import Geometry
from bhraster.scene.objects import Material, Mesh, Points, Scene


def _viewer(r, incl_deg, width=64, height=36, fov=30.0):
    i = math.radians(incl_deg)
    return Camera((r * math.sin(i), 0.0, r * math.cos(i)), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), fov, width, height)


def _sphere(radius):
    s = trimesh.creation.icosphere(subdivisions=5, radius=radius)
    return Mesh(Geometry(np.asarray(s.vertices, float), np.asarray(s.faces)), Material(double_sided=True))


def test_small_spin_matches_the_schwarzschild_tracer():
    """χ = 1e-7: the Kerr geodesics in Mino time give the Schwarzschild tracer's picture of the disc."""
    from bhraster.assets.disc import accretion_disc
    from bhraster.scene.builtin.paper import physical_disc

    cam = _viewer(30.0, 80.0, 96, 54)
    kerr_scene = Scene(spin=1e-7).add(physical_disc(accretion_disc(r_out=12.0, n_r=16, n_phi=64, spin=1e-7)))
    schw_scene = Scene().add(physical_disc(accretion_disc(r_out=12.0, n_r=16, n_phi=64)))
    a = raytrace(kerr_scene, cam, progress=False)
    b = raytrace(schw_scene, cam, progress=False)
    both = (a.kind == 2) & (b.kind == 2)
    assert both.sum() > 1000 and (a.kind != b.kind).sum() <= 3
    assert np.array_equal(a.order[both], b.order[both])
    assert np.max(np.linalg.norm(a.position - b.position, axis=2)[both]) < 2e-3
    assert np.max(np.linalg.norm(a.view - b.view, axis=2)[both]) < 2e-3
    lum_a, lum_b = a.image.sum(axis=2)[both], b.image.sum(axis=2)[both]
    bad = np.abs(lum_a - lum_b) > 3e-2 * lum_b + 1e-3  # (steep black body next to the ISCO, T = 0)
    assert not bad.any(), (lum_a[bad], lum_b[bad])
    # negative control: at χ = 0.9 the same disc (the χ = 0 flow and flux) is drawn elsewhere and brighter
    fast = raytrace(Scene(spin=0.9).add(physical_disc(accretion_disc(r_out=12.0, n_r=16, n_phi=64, spin=0.9))),
                    cam, progress=False)
    assert (fast.kind != b.kind).sum() > 50


@pytest.mark.parametrize("chi,incl", [(0.9, 60.0), (0.998, 85.0)])
def test_hits_agree_with_the_closed_form_solver(chi, incl):
    """For rays that hit a sphere r = 4 the solver's ray from the hit point to V arrives along the traced
    direction, leaves the point along the traced view vector, with the traced ZAMO redshift."""
    cam = _viewer(30.0, incl)
    scene = Scene(spin=chi, orders=(0, 1)).add(_sphere(4.0))
    rng = np.random.default_rng(3)
    th = math.radians(incl)
    alpha, beta = rng.uniform(-0.12, 0.12, 24), rng.uniform(-0.12, 0.12, 24)
    res = trace_directions(scene, cam, kerr.sky_to_world(alpha, beta, th))
    hits = np.nonzero(res["kind"] == 2)[0][:8]
    assert len(hits) >= 6
    for i in hits:
        p, k = res["position"][i], int(res["order"][i])
        sol = solve_kerr(chi, p, cam.position, k)
        assert sol is not None
        assert math.hypot(sol.alpha - alpha[i], sol.beta - beta[i]) < 5e-5  # chord error of the hit point
        assert abs(sol.redshift / res["redshift"][i] - 1.0) < 1e-5
        assert np.linalg.norm(sol.emit - res["view"][i]) < 2e-4
        # negative control: the ray of half the spin from the same point arrives measurably elsewhere
        other = solve_kerr(chi / 2, p, cam.position, k)
        assert math.hypot(other.alpha - alpha[i], other.beta - beta[i]) > 2e-4


@pytest.mark.parametrize("chi,incl", [(0.5, 17.0), (0.9, 60.0), (0.998, 90.0)])
def test_the_shadow_edge_is_the_critical_curve(chi, incl):
    """Directions 0.2 % inside the analytic edge (towards its centre) end on the horizon, 0.2 % outside
    escape: the traced shadow is the photon-shell formula's, for a ZAMO viewer at r = 30."""
    cam = _viewer(30.0, incl)
    scene = Scene(spin=chi, orders=(0,))
    th = math.radians(incl)
    cc = kerr.critical_curve(chi, 30.0, th, n=16)
    ca, cb = 0.5 * (cc.alpha.max() + cc.alpha.min()), 0.0
    for scale, kind in ((0.998, 1), (1.002, 0)):
        d = kerr.sky_to_world(ca + scale * (cc.alpha - ca), cb + scale * (cc.beta - cb), th)
        got = trace_directions(scene, cam, d)["kind"]
        assert np.all(got == kind), (scale, got)


def test_sphere_image_moves_with_the_spin():
    """Frame dragging: the direct image of a sphere beside the hole shifts with the spin, by an amount the
    solver predicts (χ = 0.9 against χ = 0.5; the same pixel rays)."""
    P = np.array([0.0, 3.0, 0.0])
    cam = Camera((20.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 40.0, 160, 90)
    ball = trimesh.creation.icosphere(3, 0.3)
    mesh = Mesh(Geometry(np.asarray(ball.vertices) + P, np.asarray(ball.faces)), Material(emissive=True))
    centres, predicted = [], []
    for chi in (0.5, 0.9):
        res = raytrace(Scene(spin=chi, orders=(0,)).add(mesh), cam, progress=False)
        rows, cols = np.nonzero(res.kind == 2)
        centres.append(np.array([cols.mean() + 0.5, rows.mean() + 0.5]))
        predicted.append(cam.pixel_of_direction(solve_kerr(chi, P, cam.position, 0).look))
        assert np.linalg.norm(predicted[-1] - centres[-1]) < 0.6
    shift, expected = centres[1] - centres[0], predicted[1] - predicted[0]
    assert np.linalg.norm(expected) > 1.0 and np.linalg.norm(shift - expected) < 0.2


def test_what_the_kerr_tracer_refuses():
    cam = _viewer(30.0, 60.0)
    pts = Points(Geometry(np.array([[5.0, 0.0, 0.0]]), temperatures=np.array([6500.0])))
    with pytest.raises(InputError, match="only triangle meshes") as e:
        raytrace(Scene(spin=0.5).add(pts), cam, progress=False)
    assert "\n" not in str(e.value)
    from bhraster.assets.disc import accretion_disc

    with pytest.raises(InputError, match="built for spin 0.0"):
        raytrace(Scene(spin=0.5).add(accretion_disc(n_r=4, n_phi=16)), cam, progress=False)
    orbiting = Camera((30.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 30.0, 64, 36, motion="orbit")
    with pytest.raises(InputError, match="Schwarzschild world line"):
        raytrace(Scene(spin=0.5).add(_sphere(3.0)), orbiting, progress=False)


def test_rasterizer_and_page_refuse_spinning_holes(bh_renderer, tmp_path):
    """The GPU projection and the web page are Schwarzschild's: a spinning hole is refused in one line
    (no picture of the wrong spacetime), and the page's scene list leaves the Kerr scenes out."""
    from bhraster.scene.builtin import BUILTIN
    from bhraster.web.export import export_scene
    from bhraster.web.serve import ensure_scene, write_index

    scene, cam = BUILTIN["kerr-teapot"](64, 36)
    for call in (lambda: bh_renderer.render(scene, cam), lambda: export_scene(scene, cam, tmp_path / "x")):
        with pytest.raises(InputError, match="spin 0.9") as e:
            call()
        assert "\n" not in str(e.value)
    write_index(tmp_path)
    import json

    names = json.loads((tmp_path / "scenes" / "index.json").read_text())["scenes"]
    assert "teapot" in names and not any(n.startswith("kerr-") for n in names)
    assert not ensure_scene(tmp_path, "kerr-disc")


def test_traced_shadow_is_the_critical_curve():
    """bench kerr-shadow: the edge between captured and escaping rays of the tracer, bisected, lies on the
    analytic critical curve of the finite-distance ZAMO (well within 0.01 px at 1280 px), and the traced
    picture of a bright shell is dark exactly at the pixels whose directions lie inside that curve; the
    curve of another spin is pixels away (negative control)."""
    from bhraster.raytrace.kerr_shadow_bench import VIEWER_R, measure, traced_edge
    from bhraster.raytrace.tracer import H_STEP
    from bhraster.tables.kerr import shadow_edge_angles

    r = measure(0.9, 60.0, 160, 90)
    f1280 = 640.0 / math.tan(math.radians(30.0))
    for e in r["edge"].values():
        assert e["max_abs_px"] * 8.0 < 0.01
    p = r["picture"]
    assert p["dark_pixels"] > 300 and p["misclassified_max_px"] < 0.05
    assert abs(p["r_eq_px"] - p["r_sampled_px"]) < 0.05
    vt = np.linspace(-math.pi, math.pi, 16, endpoint=False)
    th = math.radians(90.0)
    psi = traced_edge(0.9, 90.0, vt, H_STEP)
    other = shadow_edge_angles(0.5, VIEWER_R, th, vt)
    assert np.abs(f1280 * (np.tan(psi) - np.tan(other))).max() > 5.0
    assert np.abs(f1280 * (np.tan(psi) - np.tan(shadow_edge_angles(0.9, VIEWER_R, th, vt)))).max() < 0.01


def test_kerr_shadow_bench_refuses_a_frame_that_crops_the_shadow():
    from bhraster.raytrace.kerr_shadow_bench import measure

    with pytest.raises(InputError, match="does not hold the whole shadow"):
        measure(0.9, 60.0, 160, 20)
