"""The projection pass (Renderer.project_points) against straight-line geometry (flat mode) and the exact
solver (black-hole mode): sky direction, the direction the light leaves P (Phong's view vector), the
redshift, and the colour of a redshifted black body."""

from __future__ import annotations

import numpy as np
import pytest

from test_render_helpers import sky_direction
from bhraster.scene import Camera, Geometry, Points, PointsMaterial, Scene

pytestmark = pytest.mark.gpu

V = np.array([30.0, 0.0, 0.0])
CAM = Camera(position=tuple(V), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=60.0, width=160, height=90)
PTS = np.array([[-10.0, 6.0, 2.0], [5.0, 8.0, -3.0], [-20.0, -5.0, 4.0], [0.0, -6.0, -1.5], [40.0, 3.0, 2.0],
                [-3.0, 1.0, 0.5], [12.0, -2.0, 3.0], [2.0, 2.0, 2.0]])


def _unit(a):
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def test_flat_projection_is_straight_lines(flat_renderer):
    q = flat_renderer.project_points(PTS, CAM, 0)
    assert q["drawable"].all()
    assert np.allclose(q["sky"], _unit(PTS - V), atol=2e-6)
    assert np.allclose(q["view"], _unit(V - PTS), atol=2e-6)  # the light leaves P straight towards V
    assert np.allclose(q["length"], np.linalg.norm(PTS - V, axis=1), rtol=1e-5)
    assert np.allclose(q["redshift"], 1.0) and np.allclose(q["magnification"], 1.0)


@pytest.mark.parametrize("order", [0, 1])
def test_blackhole_projection_matches_exact_rays(bh_renderer, order):
    from bhraster.physics import solve_rays

    q = bh_renderer.project_points(PTS, CAM, order)
    p = np.linalg.norm(PTS, axis=1)
    phi = np.arctan2(np.linalg.norm(np.cross(PTS, V), axis=1), PTS @ V)
    s = solve_rays(p, phi, 30.0, order)
    sky = np.array([sky_direction(P, V, psi, order) for P, psi in zip(PTS, s.psi)])
    assert q["drawable"].all()
    ang = np.linalg.norm(q["sky"] - sky, axis=1)
    assert ang.max() < np.radians(0.1)  # the small "test" tables: ~0.06° worst case
    # The light leaves P at angle gamma from the outward radial, in the plane O–V–P; for order 0 it
    # heads to V's side of the line O–P, for order 1 away from it (round the far side of the hole).
    ph = _unit(PTS)
    gamma = np.arccos(np.clip(np.sum(q["view"] * ph, axis=1), -1, 1))
    assert np.abs(gamma - s.gamma).max() < np.radians(1.0)  # the coarse "test" aux tables
    # ... and exactly what the tables give (bhraster.tables.interp, the lead's CPU mirror of lookup.wgsl)
    from bhraster.tables.interp import lookup

    t = lookup(bh_renderer._tables[order], p, phi, np.full_like(p, 30.0))
    assert np.abs(gamma - t["gamma"]).max() < 2e-3
    sky_t = np.array([sky_direction(P, V, psi, order) for P, psi in zip(PTS, t["psi"])])
    assert np.linalg.norm(q["sky"] - sky_t, axis=1).max() < 5e-6  # radians, chord
    normal = _unit(np.cross(PTS, V))
    assert np.abs(np.sum(q["view"] * normal, axis=1)).max() < 1e-4  # in the plane O–V–P
    towards_v = np.sum(q["view"] * (V / 30.0 - np.sum(V / 30.0 * ph, axis=1, keepdims=True) * ph), axis=1)
    assert np.all(np.sign(towards_v) == (1 if order == 0 else -1))
    assert np.allclose(q["redshift"], s.redshift, rtol=1e-5)
    assert np.allclose(q["length"], s.length, rtol=2e-3)
    big = s.magnification > 1e-3  # tiny images near a ring: the coarse test tables are poor there
    assert np.allclose(q["magnification"][big], s.magnification[big], rtol=0.1)
    assert np.allclose(q["magnification"], t["magnification"], rtol=1e-3)


def test_far_from_hole_order0_is_nearly_flat(bh_renderer):
    far = np.array([[0.0, 400.0, 100.0], [-200.0, 300.0, 50.0]])
    cam = Camera(position=(400.0, 0.0, 0.0), look_at=(0.0, 200.0, 0.0), up=(0.0, 0.0, 1.0))
    q = bh_renderer.project_points(far, cam, 0)
    flat = _unit(far - np.array(cam.position))
    assert np.arccos(np.clip(np.sum(q["sky"] * flat, axis=1), -1, 1)).max() < np.radians(0.5)


def test_redshifted_black_body_sprite_colour(bh_renderer):
    """A static 6500 K emitter at r = 2 seen from v = 30 is drawn as a black body at f·T (f ≈ 0.719),
    with the luminance ratio Y(f·T)/Y(T) (bhraster.colour's normalisation)."""
    from bhraster.colour import blackbody_rgb

    P = np.array([[0.0, 2.0, 0.0]])  # phi = 90°, well off the shadow
    scene = Scene(orders=(0,), magnification=False).add(Points(Geometry(P, temperatures=6500.0),
                                                               PointsMaterial(size_px=9.0)))
    img = bh_renderer.render(scene, CAM)
    q = bh_renderer.project_points(P, CAM, 0)
    x, y = q["pixel"][0]
    centre = img[int(y), int(x)]
    f = np.sqrt((1 - 1 / 2.0) / (1 - 1 / 30.0))
    want = blackbody_rgb(f * 6500.0, 6500.0)
    assert np.allclose(centre, want, rtol=0.02, atol=0.004), (centre, want)
    assert centre[0] > centre[2]  # reddened


def test_doppler_shift_of_a_moving_sprite(bh_renderer):
    """An emitter moving with β in the static frame at P is seen at T' = f·D·T, D = sqrt(1 − β²)/(1 − β·n),
    n = the direction the light leaves P (from the exact γ, in the plane O–V–P, towards V's side)."""
    from bhraster.colour import blackbody_rgb
    from bhraster.physics import solve_rays

    P = np.array([0.0, 6.0, 0.0])
    p, phi = 6.0, np.pi / 2
    s = solve_rays(p, phi, 30.0, 0)
    ph = P / p
    e = np.array([1.0, 0.0, 0.0])  # ⟂ P̂ in the plane O–V–P, towards V
    n = np.cos(s.gamma) * ph + np.sin(s.gamma) * e
    for beta in (0.3, -0.3):
        vel = beta * n[None, :]
        scene = Scene(orders=(0,), magnification=False).add(
            Points(Geometry(P[None], temperatures=5000.0, velocities=vel), PointsMaterial(size_px=9.0)))
        img = bh_renderer.render(scene, CAM)
        x, y = bh_renderer.project_points(P[None], CAM, 0)["pixel"][0]
        D = np.sqrt(1 - beta ** 2) / (1 - beta)
        want = blackbody_rgb(s.redshift * D * 5000.0, 5000.0)
        assert np.allclose(img[int(y), int(x)], want, rtol=0.03, atol=0.004), (beta, img[int(y), int(x)], want)
