"""Relativistic motion: a moving viewer (aberration, Doppler, solid angle) and moving objects
(light delay, Doppler), checked against formulas and the exact solver evaluated here on the CPU."""

from __future__ import annotations

import math

import numpy as np
import pytest

from test_render_helpers import sky_direction
from bhraster.errors import InputError
from bhraster.scene import Camera, Geometry, Material, Mesh, Points, Scene
from bhraster.scene.motion import Fall, Keyframes, Linear, Orbit


def _unit(a):
    a = np.asarray(a, float)
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _angle(a, b):
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))


V = np.array([30.0, 0.0, 0.0])
rng = np.random.default_rng(3)
STARS = 200.0 * _unit(rng.normal(size=(40, 3)))


def _aberrated(d, m, beta):
    """Special-relativistic aberration written in angles: an observer moving at speed beta along the unit
    vector m sees a source at angle θ from m (static frame) at θ' with cos θ' = (cos θ + β)/(1 + β cos θ),
    in the same plane (m, d); returns (d', Doppler factor 1/(γ (1 − β cos θ')))."""
    d = _unit(d)
    c = d @ m
    cp = (c + beta) / (1.0 + beta * c)
    perp = _unit(d - c[:, None] * m)
    dp = cp[:, None] * m + np.sqrt(np.clip(1 - cp ** 2, 0, None))[:, None] * perp
    g = 1.0 / math.sqrt(1 - beta ** 2)
    return dp, 1.0 / (g * (1.0 - beta * cp))


# -- the moving viewer ---------------------------------------------------------------------------------

@pytest.mark.gpu
@pytest.mark.parametrize("order", [0, 1])
def test_viewer_at_0_9c_towards_the_hole_sees_aberrated_stars(bh_renderer, order):
    from bhraster.physics import solve_rays

    m = -V / 30.0  # towards the hole
    cam = Camera(position=V, look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=90, width=320, height=180,
                 velocity=0.9 * m)
    static = Camera(position=V, look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=90, width=320, height=180)
    q = bh_renderer.project_points(STARS, cam, order)
    q0 = bh_renderer.project_points(STARS, static, order)
    p = np.linalg.norm(STARS, axis=1)
    phi = np.arctan2(np.linalg.norm(np.cross(STARS, V), axis=1), STARS @ V)
    s = solve_rays(p, phi, 30.0, order)
    ok = np.isfinite(s.psi) & q["drawable"]
    assert ok.sum() >= 30
    d = np.array([sky_direction(P, V, psi, order) for P, psi in zip(STARS, s.psi)])[ok]
    want, D = _aberrated(d, m, 0.9)
    # table error ≲ 0.06° in the static frame, scaled by the aberration's dθ'/dθ = 1/D (≤ γ(1 + β) = 4.4)
    err = _angle(q["sky"][ok], want)
    assert np.all(err < np.radians(0.07) / D + 2e-5), np.degrees(err).max()
    # with the tables' own ψ (bhraster.tables.interp, the CPU mirror of the lookup) it is exact
    from bhraster.tables.interp import lookup

    t = lookup(bh_renderer._tables[order], p, phi, np.full_like(p, 30.0))
    dt = np.array([sky_direction(P, V, psi, order) for P, psi in zip(STARS, t["psi"])])[ok]
    want_t, D_t = _aberrated(dt, m, 0.9)
    assert _angle(q["sky"][ok], want_t).max() < 2e-5
    # frequency: static redshift times the viewer's Doppler factor; solid angle: 1/D²
    f_static = np.sqrt((1 - 1 / p[ok]) / (1 - 1 / 30.0))
    np.testing.assert_allclose(q["redshift"][ok], f_static * D_t, rtol=2e-5)
    np.testing.assert_allclose(q["magnification"][ok], q0["magnification"][ok] / D_t ** 2, rtol=2e-5)
    # the sky crowds forwards: every image moves towards the direction of motion
    assert np.all(_angle(q["sky"][ok], m) < _angle(d, m) + 1e-6)
    if order == 0:  # stars behind the viewer come into view
        assert (q["sky"][ok] @ m > 0).sum() > (d @ m > 0).sum()


@pytest.mark.gpu
def test_flat_space_viewer_is_special_relativity(flat_renderer):
    b = np.array([0.3, -0.5, 0.4])
    cam = Camera(position=V, look_at=(0, 0, 0), up=(0, 0, 1), width=160, height=90, velocity=b)
    q = flat_renderer.project_points(STARS, cam, 0)
    beta = float(np.linalg.norm(b))
    want, D = _aberrated(STARS - V, b / beta, beta)
    assert _angle(q["sky"], want).max() < 1e-5  # float32
    np.testing.assert_allclose(q["redshift"], D, rtol=1e-5)
    np.testing.assert_allclose(q["magnification"], 1 / D ** 2, rtol=1e-5)


@pytest.mark.gpu
def test_shadow_of_a_viewer_falling_at_0_9c_shrinks_as_aberration_says(bh_renderer):
    """White background: the shadow is the black disc; its radius along the central row is the static
    shadow radius ψ_s aberrated, cos θ' = (cos ψ_s + β)/(1 + β cos ψ_s), projected by the pinhole."""
    scene = Scene(orders=(0,), background=(1.0, 1.0, 1.0))
    W, H, fov = 320, 180, 40.0
    for beta in (0.0, 0.9):
        cam = Camera(position=V, look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=fov, width=W, height=H,
                     velocity=-beta * V / 30.0)
        img = bh_renderer.render(scene, cam)
        row = img[H // 2, :, 0]
        black = np.flatnonzero(row < 0.5)
        radius_px = (black.max() + 1 - black.min()) / 2
        s = 1.5 * math.sqrt(3) * math.sqrt(1 - 1 / 30) / 30
        c = math.sqrt(1 - s * s)
        cp = (c + beta) / (1 + beta * c)
        want = math.tan(math.acos(cp)) / math.tan(math.radians(fov / 2)) * W / 2
        assert abs(radius_px - want) <= 1.0, (beta, radius_px, want)


# -- moving objects ------------------------------------------------------------------------------------

def _rotz(P, a):
    c, s = np.cos(a), np.sin(a)
    return np.stack([c * P[..., 0] - s * P[..., 1], s * P[..., 0] + c * P[..., 1], P[..., 2]], -1)


def _retarded_time(pos_at, t_obs, order, v=30.0, Vvec=V, lo=-400.0, table=None):
    """Emission time t_e with t_e + T(P(t_e)) = t_obs by bisection, T the exact solver's coordinate time
    (or with `table`, the time bhraster.tables.interp's lookup gives)."""
    from bhraster.physics import solve_rays
    from bhraster.tables.interp import lookup

    def g(t):
        P = pos_at(t)
        p = np.linalg.norm(P)
        phi = math.atan2(np.linalg.norm(np.cross(P, Vvec)), P @ Vvec)
        if table is not None:
            return t + float(lookup(table, [p], [phi], [v])["time"][0]) - t_obs
        return t + float(solve_rays(p, phi, v, order).time) - t_obs

    a, b = t_obs + lo, t_obs
    assert g(a) < 0 < g(b)
    for _ in range(60):
        c = 0.5 * (a + b)
        a, b = (c, b) if g(c) < 0 else (a, c)
    return 0.5 * (a + b)


@pytest.mark.gpu
@pytest.mark.parametrize("order", [0, 1])
def test_orbiting_vertex_is_seen_where_it_was_when_its_light_left(bh_renderer, order):
    from bhraster.physics import solve_rays

    ring = np.array([[6.0 * math.cos(a), 6.0 * math.sin(a), 0.3] for a in np.radians([100, 150, 200, 250, -60])])
    omega = math.sqrt(1 / (2 * 6.0 ** 3))  # Keplerian circular geodesic at ρ = 6
    motion = Orbit()  # Ω from the centroid's ρ: give a point set whose centroid sits at ρ = 6
    cam = Camera(position=(30, 0, 3), look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=90, width=320, height=180,
                 time=57.0)
    Vc = np.array(cam.position)
    P0 = np.vstack([ring, [[6.0, 0.0, 0.3]]])
    bound = Orbit(omega=omega).bind(P0)
    assert motion.omega is None and bound.omega == pytest.approx(omega)
    q = bh_renderer.project_points(P0, cam, order, motion=bound)
    q_now = bh_renderer.project_points(_rotz(P0, omega * cam.time), cam, order)
    v = float(np.linalg.norm(Vc))
    checked = 0
    for i, P in enumerate(P0):
        te = _retarded_time(lambda t: _rotz(P, omega * t), cam.time, order, v, Vc)
        Pe = _rotz(P, omega * te)
        p = np.linalg.norm(Pe)
        phi = math.atan2(np.linalg.norm(np.cross(Pe, Vc)), Pe @ Vc)
        s = solve_rays(p, phi, v, order)
        d = sky_direction(Pe, Vc, float(s.psi), order)
        if d @ np.asarray(cam.basis[2]) <= 0.2 or not q["drawable"][i]:
            continue
        want = cam.pixel_of_direction(d)
        assert np.linalg.norm(q["pixel"][i] - want) < 0.5, (i, q["pixel"][i], want)
        # the GPU's secant steps converge: the emission time of the tables' own T (interp.lookup)
        te_t = _retarded_time(lambda t: _rotz(P, omega * t), cam.time, order, v, Vc,
                              table=bh_renderer._tables[order])
        assert abs(te_t - te) < 0.2  # the coarse test tables' time
        assert q["angle"][i] == pytest.approx(omega * te_t, abs=2e-5)
        # the delay matters: the vertex's position at t_obs is drawn elsewhere
        assert np.linalg.norm(q_now["pixel"][i] - want) > 3.0
        # Doppler of the orbital motion: β = Ω ẑ×P / sqrt(1 − 1/p) (purely tangential), n = direction the
        # light leaves P (exact γ in the plane O–V–P)
        beta = omega * np.cross([0, 0, 1.0], Pe) / math.sqrt(1 - 1 / p)
        ph = Pe / p
        vh = Vc / v
        w = _unit(Pe - (Pe @ vh) * vh)
        e = math.sin(phi) * vh - math.cos(phi) * w
        sgn = 1 if order % 2 == 0 else -1
        n = math.cos(s.gamma) * ph + sgn * math.sin(s.gamma) * e
        D = math.sqrt(1 - beta @ beta) / (1 - beta @ n)
        assert q["redshift"][i] == pytest.approx(float(s.redshift) * D, rel=5e-3)
        checked += 1
    assert checked >= 3


@pytest.mark.gpu
def test_falling_vertex_is_seen_at_its_retarded_radius(bh_renderer):
    """A mesh falling radially from rest at r = 12 (centroid); the emission radius found on the GPU
    matches the bisection on the CPU, with t(r) integrated numerically from the geodesic equations."""
    from scipy.integrate import quad

    from bhraster.physics import solve_rays

    R = 12.0
    c0 = 10.0 * _unit([-0.3, 1.0, 0.2])
    offs = np.array([[0.4, 0, 0], [-0.4, 0, 0], [0, 0, 0.4], [0, 0.3, -0.4], [0.2, -0.2, 0.1]])
    P0 = c0 + offs - offs.mean(axis=0)  # centroid at c0, r = 10
    fall = Fall(from_radius=R, end_radius=2.0).bind(P0)
    E2 = 1 - 1 / R

    def t_of(r):  # dt/dr along the geodesic from rest at R: −(E/(1 − 1/r)) / sqrt(E² − (1 − 1/r))
        f = lambda x: math.sqrt(E2) / (1 - 1 / x) / math.sqrt(max(E2 - (1 - 1 / x), 1e-300))
        return quad(f, r, 10.0)[0] if r < 10.0 else -quad(f, 10.0, r)[0]

    n = c0 / 10.0
    cam = Camera(position=(-5, 25, 4), look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=90, width=320, height=180, time=48.0)
    Vc = np.array(cam.position)
    v = float(np.linalg.norm(Vc))
    q = bh_renderer.project_points(P0, cam, 0, motion=fall)
    for i, P in enumerate(P0):
        def g(r):
            Pe = P + (r - 10.0) * n
            phi = math.atan2(np.linalg.norm(np.cross(Pe, Vc)), Pe @ Vc)
            return t_of(r) + float(solve_rays(np.linalg.norm(Pe), phi, v, 0).time) - cam.time
        a, b = 2.0, R - 1e-9
        assert g(a) > 0 > g(b)
        for _ in range(50):
            c = 0.5 * (a + b)
            a, b = (c, b) if g(c) > 0 else (a, c)
        Pe = P + (0.5 * (a + b) - 10.0) * n
        phi = math.atan2(np.linalg.norm(np.cross(Pe, Vc)), Pe @ Vc)
        d = sky_direction(Pe, Vc, float(solve_rays(np.linalg.norm(Pe), phi, v, 0).psi), 0)
        assert q["drawable"][i]
        assert np.linalg.norm(q["pixel"][i] - cam.pixel_of_direction(d)) < 0.5


@pytest.mark.gpu
def test_keyframed_vertex_is_seen_at_its_retarded_place(bh_renderer):
    from bhraster.physics import solve_rays

    times = [0.0, 20.0, 30.0]
    X = np.array([[0.0, 0.0, 0.0], [0.0, 12.0, 0.0], [4.0, 12.0, 6.0]])  # 0.6 c, then 0.72 c
    P0 = np.array([[-10.0, -4.0, 0.5], [-9.0, -5.0, -0.5], [-11.0, -3.0, 1.0]])
    motion = Keyframes(times, X).bind(P0)
    cam = Camera(position=(25, 3, 2), look_at=(-8, 2, 0), up=(0, 0, 1), fov_deg=90, width=320, height=180)
    Vc = np.array(cam.position)
    v = float(np.linalg.norm(Vc))
    for t_obs in (30.0, 52.0, 70.0):  # first segment, second segment, after the last keyframe
        c = cam.moved(time=t_obs)
        q = bh_renderer.project_points(P0, c, 0, motion=motion)
        for i, P in enumerate(P0):
            at = lambda t: P + np.array([np.interp(t, times, X[:, j]) for j in range(3)])
            te = _retarded_time(at, t_obs, 0, v, Vc)
            Pe = at(te)
            phi = math.atan2(np.linalg.norm(np.cross(Pe, Vc)), Pe @ Vc)
            d = sky_direction(Pe, Vc, float(solve_rays(np.linalg.norm(Pe), phi, v, 0).psi), 0)
            assert q["drawable"][i]
            assert np.linalg.norm(q["pixel"][i] - c.pixel_of_direction(d)) < 0.5, (t_obs, i)


@pytest.mark.gpu
def test_render_moving_mesh_draws_it_at_the_retarded_place(flat_renderer):
    """Flat space, a small emissive sphere moving at 0.8 c along +y: at t_obs its image is where it was
    at t_e = t_obs − |P(t_e) − V| (solved here in closed form), not where it is at t_obs."""
    from bhraster.scene import Material
    from test_render_helpers import blobs

    U = np.array([0.0, 0.8, 0.0])
    sph = Mesh(Geometry.sphere(center=(0, 0, 0), radius=0.5, n_lat=8, n_lon=16),
               Material(temperature=6500.0, emissive=True), motion=Linear(velocity=U))
    scene = Scene(orders=(0,), objects=[sph])
    cam = Camera(position=(20, 0, 0), look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=60, width=160, height=90, time=10.0)
    img = flat_renderer.render(scene, cam)
    (x, y, _), = blobs(img, 0.05)
    # |(0, U t_e, 0) − V| = t_obs − t_e  ->  quadratic in t_e
    a, b, c = U @ U - 1.0, 2 * cam.time, 400.0 - cam.time ** 2
    te = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    want = cam.pixel_of_direction(np.array([0, U[1] * te, 0]) - np.array(cam.position))
    assert abs(x - want[0]) < 1.0 and abs(y - want[1]) < 1.0
    assert abs(cam.pixel_of_direction(np.array([0, U[1] * cam.time, 0]) - np.array(cam.position))[0] - x) > 10


# -- bad input -----------------------------------------------------------------------------------------

def test_world_lines_faster_than_light_are_rejected():
    ring = np.array([[5.0, 0, 0], [0, 5.0, 0], [-5.0, 0, 0]])
    with pytest.raises(InputError, match="slower than light"):
        Points(Geometry(ring), motion=Orbit(omega=0.3))  # Ω ρ = 1.5 c
    with pytest.raises(InputError, match="slower than light"):
        Points(Geometry(ring + [0, 0, 3]), motion=Linear(velocity=(0.0, 0.0, 0.999), t_start=-5, t_end=0))
    with pytest.raises(InputError, match="slower than light"):
        Points(Geometry(np.array([[6.0, 0, 0], [8.0, 0, 0]])), motion=Fall(end_radius=1.01))  # vertex at r ≈ 0
    with pytest.raises(InputError, match="ρ > 1.5"):
        Points(Geometry(np.array([[1.2, 0, 0]])), motion=Orbit())
    with pytest.raises(InputError, match="slower than light"):
        Points(Geometry(ring), motion=Keyframes([0.0, 1.0, 2.0], [[0, 0, 0], [0, 0.5, 0], [0, 2.0, 0]]))  # 1.5 c
    with pytest.raises(InputError, match="must increase"):
        Points(Geometry(ring), motion=Keyframes([0.0, 0.0], [[0, 0, 0], [0, 0.5, 0]]))
    with pytest.raises(InputError, match="velocities or a motion"):
        Points(Geometry(ring, velocities=np.zeros((3, 3))), motion=Orbit())
    Points(Geometry(ring), motion=Orbit())  # the circular geodesic at ρ = 5 is fine: 0.35 c


def test_viewer_velocity_must_be_below_light():
    with pytest.raises(InputError, match="slower than light"):
        Camera(position=(30, 0, 0), velocity=(-1.0, 0, 0))
    with pytest.raises(InputError, match="slower than light"):
        Camera(position=(30, 0, 0), velocity=(0.6, 0.6, 0.6))
    with pytest.raises(InputError, match="photon sphere"):
        Camera(position=(1.4, 0, 0), motion="orbit")
    with pytest.raises(InputError, match="motion must be one of"):
        Camera(position=(30, 0, 0), motion="warp")
    with pytest.raises(InputError, match="either velocity or motion"):
        Camera(position=(30, 0, 0), motion="fall", velocity=(0.1, 0, 0))


def test_viewer_motions_have_the_geodesic_speeds():
    orbit = Camera(position=(0, 6, 0), look_at=(0, 0, 0), motion="orbit")
    assert np.linalg.norm(orbit.beta) == pytest.approx(math.sqrt(0.5 / 5))  # β² = M/(r − 2M), M = 1/2
    assert orbit.beta @ [0, 6, 0] == pytest.approx(0) and orbit.beta[0] < 0  # prograde about +z
    fall = Camera(position=(20, 0, 0), motion="fall")
    np.testing.assert_allclose(fall.beta, [-math.sqrt(1 / 20), 0, 0])  # escape speed, inwards
    rest = Camera(position=(20, 0, 0), motion="fall", fall_from=20)
    np.testing.assert_allclose(rest.beta, 0, atol=1e-12)
    u = Camera(position=(20, 0, 0), velocity=(0, 0.6, 0)).four_velocity
    np.testing.assert_allclose(u, [1.25, 0, 0.75, 0])
    assert Camera(position=(20, 0, 0), motion="fall").with_size(64, 36).beta[0] == pytest.approx(-math.sqrt(0.05))


def test_fall_video_path_carries_the_free_fall_velocity():
    from bhraster.video import fall

    path = fall(Camera(position=(30, 0, 0), look_at=(0, 0, 0), width=64, height=36), seconds=4.0)
    cams = [path(t) for t in np.linspace(0, 4, 41)]
    r = np.array([np.linalg.norm(c.position) for c in cams])
    b = np.array([c.beta for c in cams])
    assert r[0] == pytest.approx(30) and r[-1] == pytest.approx(1.05)
    # released from rest at 30: β² = (1/r − 1/30)/(1 − 1/30), pointing at the hole
    np.testing.assert_allclose(np.linalg.norm(b, axis=1), np.sqrt((1 / r - 1 / 30) / (1 - 1 / 30)), atol=1e-12)
    assert np.all(b[1:, 0] < 0) and np.allclose(b[:, 1:], 0)
    assert np.all(np.diff([c.time for c in cams]) > 0)  # coordinate time runs on as it falls
    assert np.linalg.norm(cams[-1].beta) > 0.97
    assert np.linalg.norm(fall(cams[0], 4.0, moving=False)(4.0).beta) == 0.0


def test_scene_files_take_viewer_and_object_motion(tmp_path):
    from bhraster.scene.toml import scene_from_dict

    doc = {"camera": {"position": [20.0, 0.0, 0.0], "motion": "fall", "fall_from": 40.0, "time": 3.0},
           "points": [{"positions": [[0.0, 6.0, 0.0], [0.0, -6.0, 0.0]], "motion": {"kind": "orbit"}}],
           "mesh": [{"shape": "sphere", "translate": [-10.0, 0.0, 0.0], "scale": 0.5,
                     "motion": {"kind": "linear", "velocity": [0.0, 0.5, 0.0], "t_start": -5, "t_end": 5}}]}
    scene, cam = scene_from_dict(doc, tmp_path)
    assert cam.time == 3.0 and cam.beta[0] == pytest.approx(-math.sqrt((1 / 20 - 1 / 40) / (1 - 1 / 40)))
    pts, mesh = scene.objects
    assert isinstance(pts.motion, Orbit) and pts.motion.omega == pytest.approx(math.sqrt(1 / (2 * 6.0 ** 3)))
    assert isinstance(mesh.motion, Linear) and mesh.motion.t_end == 5.0
    bad = [({"camera": {"velocity": [0.0, 1.2, 0.0]}}, "slower than light"),
           ({"points": [{"positions": [[5.0, 0, 0]], "motion": {"kind": "warp"}}]}, "unknown kind"),
           ({"points": [{"positions": [[5.0, 0, 0]], "motion": {"kind": "orbit", "speed": 1}}]}, "unknown key"),
           ({"points": [{"positions": [[5.0, 0, 0]], "motion": {"kind": "orbit", "omega": 0.5}}]}, "slower than light")]
    for d, msg in bad:
        with pytest.raises(InputError, match=msg) as e:
            scene_from_dict(d, tmp_path)
        assert "\n" not in str(e.value)


@pytest.mark.gpu
@pytest.mark.parametrize("name", ["fall", "orbit-ship", "teapot-fast"])
def test_motion_scenes_render(bh_renderer, name):
    from bhraster.scene.builtin import BUILTIN

    scene, cam = BUILTIN[name](160, 90)
    assert cam.moving or any(getattr(o, "motion", None) is not None for o in scene.objects)
    img = bh_renderer.render(scene, cam)
    assert np.isfinite(img).all() and (img.sum(axis=2) > 0.05).sum() > 20


# -- rotating matter: the accretion disc's flow ---------------------------------------------------------

def test_keplerian_flow_has_the_circular_geodesic_speed():
    """Rotation's default law is the circular geodesic's: the static observer at radius r in the plane
    z = 0 measures β = sqrt(M/(r − 2M)) = 1/sqrt(2 (r − 1)) (units a = 1), tangential, counter-clockwise;
    a flow that would reach c is rejected."""
    from bhraster.scene.motion import Rotation

    r = np.array([1.6, 3.0, 7.5, 40.0])
    a = np.array([0.3, 2.0, -1.0, 4.0])
    P = np.stack([r * np.cos(a), r * np.sin(a), np.zeros(4)], 1)
    b = Rotation().bind(P).beta_at(P)
    assert np.allclose(np.linalg.norm(b, axis=1), 1.0 / np.sqrt(2.0 * (r - 1.0)), rtol=1e-12)
    assert np.allclose(np.sum(b * P, axis=1), 0.0, atol=1e-12) and np.all(np.cross(P, b)[:, 2] > 0)
    assert np.allclose(Rotation(direction=-1).bind(P).beta_at(P), -b)
    with pytest.raises(InputError, match="slower than light"):
        Rotation().bind(np.array([[1.4, 0.0, 0.0]]))


@pytest.mark.gpu
def test_disc_flow_renders_as_the_per_vertex_keplerian_velocities(bh_renderer):
    """The disc is rotating matter (a stationary Rotation world line, GPU wl_flow) and no special case:
    its image equals the one drawn from hand-set per-vertex Keplerian velocities 1/sqrt(2 (r − 1)) φ̂
    (the pre-issue-7 disc, WVert.vel), and the flow scene costs no moving-object pipeline."""
    from dataclasses import replace

    from bhraster.assets.disc import keplerian_beta
    from bhraster.render.projection import FLOW, world_line_mode
    from bhraster.scene.builtin import BUILTIN

    scene, cam = BUILTIN["disc"](160, 90)
    disc = scene.objects[0]
    assert disc.motion is not None and disc.geometry.velocities is None
    assert world_line_mode([disc.motion]) == FLOW
    P = disc.geometry.positions
    phat = np.stack([-P[:, 1], P[:, 0], np.zeros(len(P))], 1) / np.hypot(P[:, 0], P[:, 1])[:, None]
    beta = keplerian_beta(np.hypot(P[:, 0], P[:, 1]))[:, None] * phat
    old = replace(disc, motion=None, geometry=replace(disc.geometry, velocities=beta))
    a = bh_renderer.render(scene, cam)
    b = bh_renderer.render(replace(scene, objects=[old]), cam)
    lum = a.sum(axis=2)
    assert (lum > 0.05).mean() > 0.05  # the disc is on screen
    # the flow's velocity is exact at subdivision midpoints, the old one interpolated: ≤ 1e-3 relative
    assert np.abs(a - b).max() <= 0.02 * a.max(), np.abs(a - b).max() / a.max()
    assert np.abs(a - b).mean() <= 1e-3 * a.mean()
    # and the flow does shift the colours (Doppler): without it the image differs
    assert not np.allclose(a, bh_renderer.render(replace(scene, objects=[replace(disc, motion=None)]), cam))


# -- the ray tracer: a moving viewer, and no moving objects yet ----------------------------------------

@pytest.mark.gpu
@pytest.mark.parametrize("name,ahead,max_class,max_colour", [("teapot", 0.8, 0.006, 8.0), ("teapot", -0.8, 0.006, 8.0),
                                                             ("disc", -0.8, 0.004, 0.8)])
def test_ray_tracer_agrees_with_rasterizer_for_a_viewer_at_half_c(bh_renderer, name, ahead, max_class, max_colour):
    """A viewer moving at β = 0.5 (obliquely: forwards or backwards, and sideways) sees the scene aberrated
    and Doppler-shifted; the ray tracer (inverse aberration per pixel, exact orbits) and the rasterizer
    (aberration per vertex, tables) meet the static scenes' targets at 320×180 (test_raytrace.py).
    (The disc is seen moving away: moving towards it shrinks its order-1 arc over the shadow to 1 px,
    whose tips the two renderers' pixel-centre coverage ends up to 3 px apart.)"""
    from bhraster.raytrace.compare import compare
    from bhraster.scene.builtin import BUILTIN

    scene, cam = BUILTIN[name](320, 180)
    right, up, fwd = cam.basis
    beta = 0.5 * _unit(ahead * fwd + 0.6 * right)
    moving = cam.moved(velocity=beta)
    out = compare(scene, moving, renderer=bh_renderer)
    m = out["metrics"]
    print(name, {k: m[k] for k in ("object_fraction_trace", "class_diff", "edge_p99_px", "edge_max_px",
                                   "colour_diff_mean_objects")})
    assert m["object_fraction_trace"] > 0.03, m  # on screen (smaller than seen at rest: aberration)
    assert m["class_diff"] <= max_class, m
    assert m["edge_p99_px"] <= 1.0 and m["edge_max_px"] <= 2.0, m
    assert m["colour_diff_mean_objects"] <= max_colour, m
    # the motion is seen: the moving viewer's picture is not the static one
    static = bh_renderer.render(scene, cam)
    assert np.abs(out["raster"] - static).mean() > 0.05 * static.mean()


def test_ray_tracer_rejects_moving_objects():
    from bhraster.raytrace import raytrace

    pot = Mesh(Geometry.sphere((-12.0, 0.0, 0.0), 1.0, n_lat=4, n_lon=8), motion=Linear(velocity=(0.5, 0.0, 0.0)))
    cam = Camera(position=V, look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=60, width=16, height=9)
    with pytest.raises(InputError, match="does not support moving objects"):
        raytrace(Scene(orders=(0,)).add(pot), cam, progress=False)


@pytest.mark.gpu
def test_translated_object_on_the_axis_behind_the_hole_is_cut_like_a_static_one(gpu_device, test_tables):
    """The subdivision's Einstein-ring cut (straddles_axis) judges the vertices where they were at emission,
    read off their images, not at their t = 0 positions: a sphere at rest off the axis until its keyframes
    (t = 1000, long after the frame) but translated by them onto the axis behind the hole is subdivided and
    drawn exactly as the static sphere there (its Einstein ring). With the t = 0 positions (the shader
    before this test) 8 triangles across the axis were kept, smeared over the ring. The length cut at cull_px hides this at the default 8 px: it is switched off here (1e4 px), so
    only the ring cut removes them. Vertices on a 1/64 grid (exact float32 translations and midpoints);
    the viewer a little off the x axis, so that no subdivision vertex lands exactly on the axis O–V."""
    from dataclasses import replace

    from bhraster.render import Renderer

    # the Einstein-ring fans are for static geometry only: the static reference refines isotropically too
    r = Renderer(flat=False, tables=test_tables, device=gpu_device, cull_px=1e4, einstein_fans=False)
    cam = Camera(position=(30.0, 0.01, 0.003), look_at=(0, 0, 0), up=(0, 0, 1), fov_deg=40, width=160, height=90)
    X = np.array([0.0, 0.0, -4.0])
    sphere = Geometry.sphere((-12.0, 0.0, 0.0), 1.0, n_lat=12, n_lon=24)
    ref = Mesh(Geometry(np.round(sphere.positions * 64) / 64, sphere.indices),
               Material(temperature=6500.0, emissive=True))
    moved = replace(ref, geometry=Geometry(ref.geometry.positions - X, ref.geometry.indices),
                    motion=Keyframes(times=(1000.0, 1001.0), translations=(X, X)))
    a = r.render(Scene(orders=(0, 1), objects=[ref]), cam)
    sa = r.last_stats
    b = r.render(Scene(orders=(0, 1), objects=[moved]), cam)
    sb = r.last_stats
    assert (a.sum(axis=2) > 0.05).mean() > 0.05  # the ring is on screen
    assert sa.primitives_culled > 0  # the ring cut does remove triangles across the axis
    assert (sa.primitives_out, sa.primitives_culled) == (sb.primitives_out, sb.primitives_culled), (sa, sb)
    assert np.abs(a - b).max() <= 1e-3 * a.max(), np.abs(a - b).max()
