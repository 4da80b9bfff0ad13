"""Fast checks of the built-in scene geometry (bhraster.assets); no GPU needed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bhraster.assets import disc, galaxy, lattice, shapes, stars, teapot
from bhraster.assets._types import TriMesh

SHARED_BSC = Path("/work/shared/data/bsc5.dat")


def _unit_normals(m: TriMesh, tol=1e-4):
    n = np.linalg.norm(m.normals, axis=1)
    assert np.all(np.abs(n - 1.0) < tol)


def _face_normals(m: TriMesh):
    p = m.positions.astype(np.float64)
    f = m.indices
    return np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])


def _winding_agrees(m: TriMesh, min_fraction=1.0):
    fn = _face_normals(m)
    vn = m.normals[m.indices].astype(np.float64).sum(axis=1)
    area = np.linalg.norm(fn, axis=1)
    ok = area > 1e-12 * area.max()
    agree = np.sum(fn[ok] * vn[ok], axis=1) > 0
    assert agree.mean() >= min_fraction


def _radii_valid(pos):
    r = np.linalg.norm(pos, axis=1)
    assert r.min() >= 1.01 and r.max() <= 500.0


# ---------------------------------------------------------------- stars
def test_bv_temperature_published_values():
    # Ballesteros (2012): the Sun (B-V = 0.65) ~ 5,780 K; B-V = 0 ~ 10,100 K; B-V = 1.5 ~ 3,800 K.
    t = stars.bv_to_temperature([0.65, 0.0, 1.5])
    assert t[0] == pytest.approx(5778.4, abs=1.0)
    assert t[1] == pytest.approx(10125.2, abs=1.0)
    assert t[2] == pytest.approx(3793.5, abs=1.0)
    # monotone: bluer is hotter
    bv = np.linspace(-0.4, 2.0, 50)
    assert np.all(np.diff(stars.bv_to_temperature(bv)) < 0)


def test_sptype_to_bv():
    assert stars.sptype_to_bv("A0V") == pytest.approx(0.0)
    assert stars.sptype_to_bv("gK0") == pytest.approx(0.82)
    assert stars.sptype_to_bv("sgG6") == pytest.approx(0.70, abs=0.02)
    assert stars.sptype_to_bv("B9.5V") == pytest.approx(-0.035, abs=0.01)
    assert stars.sptype_to_bv("???") == pytest.approx(0.6)


def test_star_field():
    f = stars.star_field()
    assert f.count == 9096
    r = np.linalg.norm(f.positions, axis=1)
    assert np.allclose(r, 200.0, rtol=1e-5)
    assert f.brightness.max() == pytest.approx(1.0)
    assert f.brightness.min() > 0 and f.brightness.min() < 1e-3
    assert 2500 < f.temperature.min() and f.temperature.max() < 25000
    assert np.all(np.isfinite(f.temperature))
    # Sirius (HR 2491): brightest, RA 6h45m, Dec -16.7 deg, B-V 0.00 -> ~10,100 K
    k = int(np.argmax(f.brightness))
    assert f.ids[k] == 2491
    ra = np.degrees(np.arctan2(f.positions[k, 1], f.positions[k, 0])) % 360
    dec = np.degrees(np.arcsin(f.positions[k, 2] / 200.0))
    assert ra == pytest.approx(101.29, abs=0.05) and dec == pytest.approx(-16.72, abs=0.05)
    assert f.temperature[k] == pytest.approx(10125, rel=0.02)
    # Polaris (HR 424) near +z in the equatorial frame
    p = f.positions[list(f.ids).index(424)]
    assert p[2] / 200.0 > 0.9998
    # ecliptic frame: rotation only
    e = stars.star_field(frame="ecliptic")
    assert np.allclose(np.linalg.norm(e.positions, axis=1), 200.0, rtol=1e-5)
    assert f.positions.dtype == np.float32 and f.temperature.dtype == np.float32


def test_star_extract_is_small_and_regenerable(tmp_path):
    assert stars.EXTRACT_PATH.stat().st_size < 400_000
    if not SHARED_BSC.exists():
        pytest.skip("original catalogue not available")
    out = stars.build_extract(SHARED_BSC, tmp_path / "x.npz")
    a = stars.load_catalogue(out)
    b = stars.load_catalogue()
    assert np.array_equal(a["hr"], b["hr"])
    assert np.allclose(a["temperature"], b["temperature"])
    assert int(np.isnan(a["bv"]).sum()) == 310


# ---------------------------------------------------------------- teapot
def test_teapot_mesh():
    m = teapot.teapot_mesh()
    assert m.count == 3136
    assert len(m.positions) == 32 * 64
    lo, hi = m.positions.min(0), m.positions.max(0)
    assert (hi - lo).max() == pytest.approx(2.0, rel=1e-3)
    assert 0.5 * (lo + hi) == pytest.approx(np.array([-5.0, 0.0, 0.0]), abs=1e-3)
    _unit_normals(m)
    _winding_agrees(m, 0.99)
    assert m.uvs.min() >= 0 and m.uvs.max() <= 1
    _radii_valid(m.positions)
    # normals point outward: body patches (4..11) away from the teapot's vertical axis,
    # lid patches (20..27) up, bottom patches (28..31) down
    axis_x, axis_y = 0.5 * (lo[0] + hi[0]), 0.0
    def verts(ks):
        return np.unique(np.concatenate([m.indices[m.parts[f"patch{k}"]].ravel() for k in ks]))
    vb = verts(range(4, 12))
    d = m.positions[vb] - np.array([axis_x, axis_y, 0.0])
    d[:, 2] = 0
    assert np.all(np.sum(m.normals[vb] * d, axis=1) > 0)
    for k in range(20, 28):  # (the knob's neck has some downward normals)
        assert m.normals[verts([k]), 2].mean() > 0.1
    assert np.all(m.normals[verts(range(28, 32)), 2] < 1e-3)
    # the spout (patches 16..19) points to +y (image right for a viewer on +x)
    assert m.positions[verts(range(16, 20)), 1].min() > 0.2


def test_teapot_wireframe():
    w = teapot.teapot_wireframe()
    assert w.count == 924  # paper: 928 (see the docstring)
    assert abs(w.count - 928) / 928 < 0.01
    assert w.segments.max() < len(w.positions)
    e = w.positions[w.segments[:, 0]] - w.positions[w.segments[:, 1]]
    assert np.linalg.norm(e, axis=1).min() > 0
    lo, hi = w.positions.min(0), w.positions.max(0)
    assert (hi - lo).max() == pytest.approx(2.0, rel=2e-3)
    _radii_valid(w.positions)


# ---------------------------------------------------------------- lattice
def test_lattice():
    l = lattice.xy_lattice()
    assert l.count == 1300
    assert np.all(l.positions[:, 2] == 0)
    assert np.abs(l.positions[:, :2]).max() == pytest.approx(25.0)
    _radii_valid(l.positions[np.unique(l.segments)])
    # every segment is axis aligned with length 2
    d = l.positions[l.segments[:, 1]] - l.positions[l.segments[:, 0]]
    assert np.allclose(np.linalg.norm(d, axis=1), 2.0)
    # a lattice through the hole loses the segments touching r < 1.01
    l2 = lattice.xy_lattice(n_lines=27, half_extent=26.0)
    assert l2.count == 2 * 27 * 26 - 4


# ---------------------------------------------------------------- shapes
def test_sphere():
    trimesh = pytest.importorskip("trimesh")
    s = shapes.uv_sphere()
    assert s.count == 9800
    r = np.linalg.norm(s.positions - np.array([-20.0, 0.0, 0.0]), axis=1)
    assert np.allclose(r, 5.0, rtol=1e-5)
    mid = 0.5 * (s.positions.min(0) + s.positions.max(0))
    assert mid == pytest.approx(np.array([-20.0, 0.0, 0.0]), abs=1e-4)
    _unit_normals(s)
    _winding_agrees(s)
    tm = trimesh.Trimesh(s.positions, s.indices, process=True)  # merges the seam by position
    assert tm.is_watertight and tm.is_winding_consistent
    assert tm.volume == pytest.approx(4 / 3 * np.pi * 125, rel=0.01)
    assert s.uvs.min() >= 0 and s.uvs.max() <= 1
    assert s.texture.exists() and s.texture.stat().st_size <= 300_000
    # equirectangular: v = latitude
    lat = np.degrees(np.arcsin(np.clip(s.normals[:, 2], -1, 1)))
    assert np.allclose(s.uvs[:, 1], (lat + 90) / 180, atol=1e-4)
    # u = 0.5 faces the prime meridian (+x)
    eq = (np.abs(s.uvs[:, 1] - 0.5) < 0.01) & (np.abs(s.uvs[:, 0] - 0.5) < 1e-6)
    assert eq.any() and np.all(s.normals[eq, 0] > 0.99)


def test_big_triangle():
    t = shapes.big_triangle()
    assert t.count == 1
    c = t.positions.mean(0)
    assert np.linalg.norm(c) == pytest.approx(200.0, rel=1e-5)
    sides = np.linalg.norm(t.positions - np.roll(t.positions, 1, axis=0), axis=1)
    assert np.allclose(sides, 200.0, rtol=1e-5)
    _winding_agrees(t)
    _radii_valid(t.positions)


# ---------------------------------------------------------------- disc
def test_page_thorne_flux():
    assert disc.page_thorne_flux(3.0) == 0.0
    assert disc.page_thorne_flux(2.0) == 0.0
    r = np.linspace(3.001, 100, 500)
    f = disc.page_thorne_flux(r)
    assert np.all(f > 0)
    assert disc.R_PEAK == pytest.approx(4.775, abs=0.01)  # 9.55 M
    # Newtonian limit far out: 3 M mdot / (8 pi r^3) (1 - sqrt(r_in / r)), M = 1/2
    big = 1e5
    newt = 3 * 0.5 / (8 * np.pi * big ** 3) * (1 - np.sqrt(3 / big))
    assert disc.page_thorne_flux(big) == pytest.approx(newt, rel=1e-3)


def test_page_thorne_matches_integral():
    from scipy.integrate import quad

    m = 0.5
    om = lambda r: np.sqrt(m / r ** 3)  # noqa: E731
    en = lambda r: (1 - 2 * m / r) / np.sqrt(1 - 3 * m / r)  # noqa: E731
    ll = lambda r: np.sqrt(m * r) / np.sqrt(1 - 3 * m / r)  # noqa: E731
    dd = lambda f, r, h=1e-6: (f(r + h) - f(r - h)) / (2 * h)  # noqa: E731
    for r in (3.2, 4.0, 6.0, 12.0):
        integ = quad(lambda s: (en(s) - om(s) * ll(s)) * dd(ll, s), 3.0, r)[0]
        f = -dd(om, r) / (en(r) - om(r) * ll(r)) ** 2 * integ / (4 * np.pi * r)
        assert disc.page_thorne_flux(r) == pytest.approx(f, rel=1e-6)


def test_keplerian_beta():
    assert disc.keplerian_beta(3.0) == pytest.approx(0.5)
    assert disc.keplerian_beta(1.5) == pytest.approx(1.0)


def test_disc_mesh():
    d = disc.accretion_disc()
    assert d.count == 23200
    r = np.linalg.norm(d.positions, axis=1)
    assert r.min() == pytest.approx(3.0, rel=1e-6) and r.max() == pytest.approx(15.0, rel=1e-6)
    assert np.all(d.positions[:, 2] == 0)
    assert d.temperature.max() == pytest.approx(10000, rel=2e-3)
    assert d.temperature[np.isclose(r, 3.0, rtol=1e-6)].max() == 0.0
    v = d.velocity_static
    beta = np.linalg.norm(v, axis=1)
    assert np.allclose(beta, 1 / np.sqrt(2 * (r.astype(np.float64) - 1)), rtol=1e-5)
    # counter-clockwise seen from +z: (r x v)_z > 0, and v is tangential
    assert np.all(np.cross(d.positions, v)[:, 2] > 0)
    assert np.allclose(np.sum(d.positions * v, axis=1), 0, atol=1e-5)
    _unit_normals(d)
    _winding_agrees(d)


# ---------------------------------------------------------------- galaxy
def test_galaxy():
    g = galaxy.galaxy_billboard()
    assert g.count == 20000
    _radii_valid(g.positions)
    _winding_agrees(g)
    assert g.texture.exists() and g.texture.stat().st_size <= 200_000
    assert g.uvs.min() == 0 and g.uvs.max() == 1
    # far behind the hole as seen from the Fig. 17 viewer at (10, 0, 0)
    assert np.all(g.positions[:, 0] < -300)


# ---------------------------------------------------------------- train
def test_train():
    from bhraster.assets import train

    t = train.space_train()
    assert 400_000 <= t.count <= 460_000
    lo, hi = t.positions.min(0), t.positions.max(0)
    ext = hi - lo
    assert ext[1] == pytest.approx(18.0, rel=1e-4)  # length along +y
    assert ext[0] == pytest.approx(0.2, rel=1e-3)  # width
    assert 0.2 < ext[2] < 0.4
    mid = 0.5 * (lo + hi)
    assert np.linalg.norm(mid) == pytest.approx(5.0, rel=1e-4)
    _radii_valid(t.positions)
    _unit_normals(t)
    _winding_agrees(t, 0.999)
    assert t.colors is not None and t.temperature is not None
    assert t.colors.min() >= 0 and t.colors.max() <= 1
    names = list(t.parts)
    assert sum(n.endswith(".body") for n in names) == 9
    assert sum(s.stop - s.start for s in t.parts.values()) == t.count
    # no zero-area triangles
    fn = _face_normals(t)
    assert np.linalg.norm(fn, axis=1).min() > 0


# ---------------------------------------------------------------- shuttle, figures, export
def test_shuttle():
    from bhraster.assets import shuttle

    s = shuttle.space_shuttle()
    assert 25_000 <= s.count <= 29_000  # paper: 27,096
    lo, hi = s.positions.min(0), s.positions.max(0)
    assert (hi - lo).max() == pytest.approx(2.0, rel=1e-4)
    assert np.argmax(hi - lo) == 1  # nose-to-tail along +y
    assert 0.5 * (lo + hi) == pytest.approx(np.array([-5.0, 0.0, 0.0]), abs=1e-4)
    _unit_normals(s)
    _winding_agrees(s, 0.999)
    _radii_valid(s.positions)
    assert np.linalg.norm(_face_normals(s), axis=1).min() > 0


def test_figures_catalogue():
    from bhraster.assets.figures import FIGURES

    keys = {"position", "look_at", "up", "fov_deg", "width", "height"}
    expect_v = {"fig8": 30, "fig11": 10, "teapot": 10, "fig12": 30, "fig14": 50, "fig15": 30,
                "fig16": 10, "fig17": 10}
    for name, fig in FIGURES.items():
        assert set(fig.camera) == keys
        assert np.linalg.norm(fig.camera["position"]) == pytest.approx(expect_v[name])
    objs = FIGURES["fig17"].objects()
    assert [k for k, _ in objs] == ["points", "mesh", "mesh", "mesh"]
    total = sum(g.count for _, g in objs)
    assert abs(total - 482_186) / 482_186 < 0.05  # Table 3 scene 10
    train = objs[3][1]
    tc = 0.5 * (train.positions.min(0) + train.positions.max(0))
    assert np.linalg.norm(tc) == pytest.approx(5.0, rel=1e-4)
    assert train.positions[:, 2].min() > 0.0  # clear of the disc plane
    for _, g in objs:
        _radii_valid(g.positions)


def test_save_obj(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    from bhraster.assets import save_obj

    s = shapes.uv_sphere()
    p = save_obj(s, tmp_path / "earth.obj")
    assert p.with_suffix(".mtl").exists()
    m = trimesh.load(p, force="mesh", process=False)
    assert len(m.faces) == 9800
    t = teapot.teapot_mesh()
    m2 = trimesh.load(save_obj(t, tmp_path / "t.obj"), force="mesh", process=False)
    assert len(m2.faces) == 3136
