"""The hole's shadow in a bright shell against theory (bhraster.render.shadow_bench: the cone
sin psi_c = (3√3/2)(1/v)sqrt(1 − 1/v), aberrated for a moving viewer, computed in numpy), and the exact
shadow mask (shadow.wgsl SHADOW_MASK) against the horizon crossing length of radial rays."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bhraster.render.shadow_bench import aberrate, measure, shadow_psi, theory_area_px

pytestmark = pytest.mark.gpu


@pytest.fixture(scope="module")
def tables012():
    from bhraster.tables import get_tables

    return get_tables(orders=(0, 1, 2), size="test")


@pytest.fixture(scope="module")
def renderers(gpu_device, tables012):
    """(renderer with the exact mask, renderer whose shadow lies behind everything: the negative control)."""
    from bhraster.render import Renderer
    from bhraster.render.raster import Raster

    on = Renderer(tables=tables012, device=gpu_device)
    off = Renderer(tables=tables012, device=gpu_device)
    off.raster = Raster(gpu_device, off.frame_layout, 1, shadow_mask=False)
    return on, off


def test_theory_area_static_on_axis_is_the_circle():
    from bhraster.render.shadow_bench import shell_camera

    cam = shell_camera(1280, 720)
    psi = shadow_psi(30.0)
    r = math.tan(psi) / math.tan(math.radians(30.0)) * 640.0
    assert math.isclose(theory_area_px(cam, psi, np.zeros(3)), math.pi * r * r, rel_tol=1e-5)
    assert math.isclose(math.degrees(psi), 4.8845, abs_tol=1e-4)


def test_aberration_round_trip_and_forward_shrink():
    rng = np.random.default_rng(3)
    d = rng.normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    beta = np.array([0.1, 0.4, -0.2])
    back = aberrate(aberrate(d, beta), beta, inverse=True)
    assert np.allclose(back, d, atol=1e-12)
    # a source 90° from the motion is seen at cos θ' = β
    b = np.array([0.0, 0.5, 0.0])
    assert math.isclose(aberrate(np.array([-1.0, 0.0, 0.0]), b) @ np.array([0.0, 1.0, 0.0]), 0.5, abs_tol=1e-12)


@pytest.mark.parametrize("speed", [0.0, 0.5])
def test_shadow_radius_matches_theory(renderers, speed):
    on, off = renderers
    res = measure(on, (0, 1, 2), 320, 180, speed, supersample=2, subdivisions=64)
    # against the cone's samples on the same grid (free of grid counting noise), and the exact area
    assert abs(res["error_vs_sampled_pct"]) <= 0.05, res
    assert abs(res["error_pct"]) <= 0.15, res
    assert res["gap_px"] == 0, res
    # negative control: the shadow behind everything lets the ring images' chords cut into it
    # (measured: −0.38 % static, −0.57 % at 0.5 c)
    bad = measure(off, (0, 1, 2), 320, 180, speed, supersample=2, subdivisions=64)
    assert bad["error_vs_sampled_pct"] < -0.25, bad


def test_mask_keeps_objects_in_front_of_the_horizon(renderers):
    """An emitter just outside the horizon on the axis in front of the hole (r 1.15..1.45: ray length
    about 28.7, 1 % short of v − 1 = 29, the horizon crossing length of the radial ray) shows in the
    shadow's centre."""
    from bhraster.render.shadow_bench import shell_camera
    from bhraster.scene import Geometry, Material, Mesh, Scene

    on, _ = renderers
    cam = shell_camera(160, 90)
    mat = Material(temperature=6500.0, emissive=True)
    near = Scene(orders=(0,)).add(Mesh(Geometry.sphere(center=(1.3, 0.0, 0.0), radius=0.15, n_lat=12, n_lon=24), mat))
    img = on.render(near, cam)
    assert img[44:46, 79:81].sum(axis=2).min() > 0.0


_RECT_VIEWS = [  # (position, velocity, look_at): static and moving, centred, off-centre, cut by the edge
    ((30.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((30.0, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 0.0, 0.0)),
    ((30.0, 0.0, 0.0), (-0.5, 0.0, 0.3), (0.0, 0.0, 0.0)),
    ((12.0, 5.0, 2.0), (0.0, 0.0, 0.0), (0.0, 6.0, 3.0)),
    ((3.0, 0.0, 1.0), (0.2, -0.4, 0.0), (0.0, 0.0, 0.0)),
    ((8.0, 2.0, 1.0), (0.0, 0.0, 0.8), (0.0, 0.0, 0.0)),
]


@pytest.mark.parametrize("position,velocity,look_at", _RECT_VIEWS)
def test_shadow_rectangle_holds_every_shadow_pixel(position, velocity, look_at):
    """Frame.shadow_rect (the only area shadow.wgsl draws) holds every pixel centre that the independent
    numpy cone (compare.shadow_cone: pixel directions brought to the static frame) puts in the shadow.
    Control: the same rectangle 3 px smaller on each side misses some, where the shadow is in view."""
    from bhraster.raytrace.compare import shadow_cone
    from bhraster.render.projection import shadow_rect
    from bhraster.scene import Camera

    cam = Camera(position=position, look_at=look_at, up=(0.0, 0.0, 1.0), fov_deg=60.0, width=320, height=180,
                 velocity=velocity)
    x0, y0, x1, y1 = shadow_rect(cam)
    cone = shadow_cone(cam)
    ys, xs = np.nonzero(cone)
    if x1 <= x0:  # the whole picture
        return
    cx, cy = xs + 0.5, ys + 0.5
    assert np.all((cx >= x0) & (cx <= x1) & (cy >= y0) & (cy <= y1))
    if cone.any() and not cone.all():
        shrunk = (cx >= x0 + 3) & (cx <= x1 - 3) & (cy >= y0 + 3) & (cy <= y1 - 3)
        assert not np.all(shrunk)


def test_shadow_rectangle_is_small_where_the_shadow_is():
    """The bright-shell view at 1280×720: the rectangle is the shadow's bounding box (radius 94.7 px plus
    the 2-px margin: about 193 px square, 4 % of the picture); inside the photon sphere it is the whole
    picture."""
    from bhraster.render.projection import shadow_rect
    from bhraster.render.shadow_bench import shell_camera
    from bhraster.scene import Camera

    x0, y0, x1, y1 = shadow_rect(shell_camera(1280, 720))
    assert 185.0 < x1 - x0 < 200.0 and 185.0 < y1 - y0 < 200.0, (x0, y0, x1, y1)
    inside = Camera(position=(1.4, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=60.0,
                    width=320, height=180)
    assert shadow_rect(inside) == [0.0, 0.0, 0.0, 0.0]
