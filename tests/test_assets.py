"""Fast checks of the built-in scene geometry (bhraster.assets); no GPU needed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bhraster.assets import disc, galaxy, lattice, shapes, stars, teapot
from bhraster.scene.geometry import Geometry
from bhraster.scene.objects import Mesh

# Four records of the Yale Bright Star Catalogue, 5th Revised Ed. (Hoffleit & Warren 1991, NASA ADC /
# CDS catalogue V/50; a public astronomical catalogue without a formal licence), copied unchanged from
# the ``bsc5.dat`` that bsc5_extract.npz is made from (assets/data/SOURCES.md), trailing blanks
# dropped: HR 1, HR 52 (B-V blank), Polaris (HR 424), Sirius (HR 2491); plus HR 92, a non-stellar
# number without a position, which the parser skips.
BSC5_RECORDS = (
    '   1          BD+44 4550      3 36042          46           000001.1+444022000509.9+451345114.44-16.88 6.70  +0.07 +0.08         A1Vn               -0.012-0.018      -018      195  4.2  21.6AC   3',
    '  52          BD+30   26   1075 53755    I                  000954.9+305848001507.0+313209113.93-30.70 6.45R                     K5                 +0.035-0.005      +002',
    '  92',
    ' 424  1Alp UMiBD+88    8   8890   308 907    1477  Alp UMi  012233.7+884626023148.7+891551123.28 26.46 2.02  +0.60 +0.38 +0.31   F7:Ib-II          v+0.038-0.015 +.007-017SBO    17  6.8  18.4AB   5*',
    '2491  9Alp CMaBD-16 1591  48915151881 257I   5423           064044.6-163444064508.9-164258227.22-08.88-1.46   0.00 -0.05 -0.03   A1Vm               -0.553-1.205 +.375-008SBO    13 10.3  11.2AB   4*',
)


def _unit_normals(m: Mesh, tol=1e-4):
    n = np.linalg.norm(m.geometry.normals, axis=1)
    assert np.all(np.abs(n - 1.0) < tol)


def _face_normals(m: Mesh):
    p = m.geometry.positions.astype(np.float64)
    f = m.geometry.indices
    return np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])


def _winding_agrees(m: Mesh, min_fraction=1.0):
    fn = _face_normals(m)
    g = m.geometry
    vn = g.normals[g.indices].astype(np.float64).sum(axis=1)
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
    from bhraster.scene import Points

    f = stars.star_field()
    assert isinstance(f, Points) and f.geometry.indices is None
    g = f.geometry
    assert f.n_primitives == 9096 and g.n_vertices == 9096
    assert f.material.size_px == pytest.approx(2.5)
    r = np.linalg.norm(g.positions, axis=1)
    assert np.allclose(r, 200.0, rtol=1e-5)
    # the per-star data live on the geometry; the object's derived properties return them
    assert g.brightness is not None and g.temperatures is not None and g.ids is not None
    assert np.array_equal(f.brightness, g.brightness) and np.array_equal(f.temperatures, g.temperatures)
    assert f.brightness.max() == pytest.approx(1.0)
    assert f.brightness.min() > 0 and f.brightness.min() < 1e-3
    assert 2500 < f.temperatures.min() and f.temperatures.max() < 25000
    assert np.all(np.isfinite(f.temperatures))
    # Sirius (HR 2491): brightest, RA 6h45m, Dec -16.7 deg, B-V 0.00 -> ~10,100 K
    k = int(np.argmax(f.brightness))
    assert g.ids[k] == 2491
    ra = np.degrees(np.arctan2(g.positions[k, 1], g.positions[k, 0])) % 360
    dec = np.degrees(np.arcsin(g.positions[k, 2] / 200.0))
    assert ra == pytest.approx(101.29, abs=0.05) and dec == pytest.approx(-16.72, abs=0.05)
    assert f.temperatures[k] == pytest.approx(10125, rel=0.02)
    # Polaris (HR 424) near +z in the equatorial frame
    p = g.positions[list(g.ids).index(424)]
    assert p[2] / 200.0 > 0.9998
    # ecliptic frame: rotation only
    e = stars.star_field(frame="ecliptic")
    assert np.allclose(np.linalg.norm(e.geometry.positions, axis=1), 200.0, rtol=1e-5)
    # Geometry stores float64 vertex data and int64 ids (one array type for every object)
    assert g.positions.dtype == np.float64 and g.temperatures.dtype == np.float64
    assert g.brightness.dtype == np.float64 and g.ids.dtype == np.int64


def test_star_extract_is_small_and_regenerable(tmp_path):
    """build_extract on catalogue records reproduces the shipped extract's rows for those stars."""
    assert stars.EXTRACT_PATH.stat().st_size < 400_000
    src = tmp_path / "bsc5.dat"
    src.write_text("\n".join(BSC5_RECORDS) + "\n", encoding="latin-1")
    a = stars.load_catalogue(stars.build_extract(src, tmp_path / "x.npz"))
    b = stars.load_catalogue()
    assert a["hr"].tolist() == [1, 52, 424, 2491]  # HR 92 has no position: skipped
    rows = np.searchsorted(b["hr"], a["hr"])
    assert np.array_equal(b["hr"][rows], a["hr"])
    for key in ("ra", "dec", "vmag", "bv", "bv_used", "temperature"):
        assert np.array_equal(a[key], b[key][rows], equal_nan=True), key
    assert np.isnan(a["bv"]).tolist() == [False, True, False, False]
    assert np.isfinite(a["bv_used"]).all()  # the blank B-V comes from the spectral type (K5)


# ---------------------------------------------------------------- teapot
def test_teapot_mesh():
    m = teapot.teapot_mesh()
    assert isinstance(m, Mesh)
    assert m.n_primitives == 3136
    g = m.geometry
    assert g.n_vertices == 32 * 64
    # one uniform temperature: the material's (no per-vertex temperatures), a black body
    assert g.temperatures is None and m.material.temperature == pytest.approx(6500.0) and m.black_body
    assert teapot.teapot_mesh(temperature=None).material.temperature is None
    lo, hi = g.positions.min(0), g.positions.max(0)
    assert (hi - lo).max() == pytest.approx(2.0, rel=1e-3)
    assert 0.5 * (lo + hi) == pytest.approx(np.array([-5.0, 0.0, 0.0]), abs=1e-3)
    _unit_normals(m)
    _winding_agrees(m, 0.99)
    assert g.uvs.min() >= 0 and g.uvs.max() <= 1
    _radii_valid(g.positions)
    # normals point outward: body patches (4..11) away from the teapot's vertical axis,
    # lid patches (20..27) up, bottom patches (28..31) down
    axis_x, axis_y = 0.5 * (lo[0] + hi[0]), 0.0
    def verts(ks):
        return np.unique(np.concatenate([g.indices[g.groups[f"patch{k}"]].ravel() for k in ks]))
    assert sorted(g.groups) == sorted(f"patch{k}" for k in range(32))
    assert sum(s.stop - s.start for s in g.groups.values()) == m.n_primitives
    vb = verts(range(4, 12))
    d = g.positions[vb] - np.array([axis_x, axis_y, 0.0])
    d[:, 2] = 0
    assert np.all(np.sum(g.normals[vb] * d, axis=1) > 0)
    for k in range(20, 28):  # (the knob's neck has some downward normals)
        assert g.normals[verts([k]), 2].mean() > 0.1
    assert np.all(g.normals[verts(range(28, 32)), 2] < 1e-3)
    # the spout (patches 16..19) points to +y (image right for a viewer on +x)
    assert g.positions[verts(range(16, 20)), 1].min() > 0.2


def test_teapot_wireframe():
    from bhraster.scene import Lines

    w = teapot.teapot_wireframe()
    assert isinstance(w, Lines)
    g = w.geometry
    assert w.n_primitives == 924  # paper: 928 (see the docstring)
    assert abs(w.n_primitives - 928) / 928 < 0.01
    assert g.indices.shape == (924, 2) and g.indices.max() < g.n_vertices
    e = g.positions[g.indices[:, 0]] - g.positions[g.indices[:, 1]]
    assert np.linalg.norm(e, axis=1).min() > 0
    lo, hi = g.positions.min(0), g.positions.max(0)
    assert (hi - lo).max() == pytest.approx(2.0, rel=2e-3)
    _radii_valid(g.positions)
    # uniform temperature from the material, one per vertex through Lines.temperatures
    assert g.temperatures is None and np.all(w.temperatures == 6500.0) and w.temperatures.shape == (g.n_vertices,)


# ---------------------------------------------------------------- lattice
def test_lattice():
    l = lattice.xy_lattice()
    g = l.geometry
    assert l.n_primitives == 1300
    assert np.all(g.positions[:, 2] == 0)
    assert np.abs(g.positions[:, :2]).max() == pytest.approx(25.0)
    _radii_valid(g.positions[np.unique(g.indices)])
    # every segment is axis aligned with length 2
    d = g.positions[g.indices[:, 1]] - g.positions[g.indices[:, 0]]
    assert np.allclose(np.linalg.norm(d, axis=1), 2.0)
    assert np.all(l.temperatures == 6500.0)
    # a lattice through the hole loses the segments touching r < 1.01
    l2 = lattice.xy_lattice(n_lines=27, half_extent=26.0)
    assert l2.n_primitives == 2 * 27 * 26 - 4


# ---------------------------------------------------------------- shapes
def test_sphere():
    import trimesh
    s = shapes.earth()
    assert isinstance(s, Mesh)
    g = s.geometry
    assert s.n_primitives == 9800
    # the Earth is the one UV sphere of the package, Geometry.sphere
    ref = Geometry.sphere((-20.0, 0.0, 0.0), 5.0, n_lat=71, n_lon=70)
    assert np.array_equal(g.positions, ref.positions) and np.array_equal(g.indices, ref.indices)
    assert np.array_equal(g.uvs, ref.uvs) and np.array_equal(g.normals, ref.normals)
    r = np.linalg.norm(g.positions - np.array([-20.0, 0.0, 0.0]), axis=1)
    assert np.allclose(r, 5.0, rtol=1e-5)
    mid = 0.5 * (g.positions.min(0) + g.positions.max(0))
    assert mid == pytest.approx(np.array([-20.0, 0.0, 0.0]), abs=1e-4)
    _unit_normals(s)
    _winding_agrees(s)
    tm = trimesh.Trimesh(g.positions, g.indices, process=True)  # merges the seam by position
    assert tm.is_watertight and tm.is_winding_consistent
    assert tm.volume == pytest.approx(4 / 3 * np.pi * 125, rel=0.01)
    tm0 = g.to_trimesh()  # unprocessed: the same vertices and faces
    assert len(tm0.vertices) == g.n_vertices and np.array_equal(tm0.faces, g.indices)
    assert g.uvs.min() >= 0 and g.uvs.max() <= 1
    # the texture: the shipped file (small), loaded as an H×W×3 uint8 image into the material
    assert shapes.EARTH_TEXTURE.exists() and shapes.EARTH_TEXTURE.stat().st_size <= 300_000
    tex = s.material.texture
    assert tex is not None and tex.dtype == np.uint8 and tex.shape == (512, 1024, 3)
    assert s.material.temperature is None and not s.black_body  # coloured by the texture alone
    # equirectangular: v = colatitude (v = 0 at the north pole, the image's top row)
    lat = np.degrees(np.arcsin(np.clip(g.normals[:, 2], -1, 1)))
    assert np.allclose(g.uvs[:, 1], (90 - lat) / 180, atol=1e-4)
    assert np.all(g.uvs[g.normals[:, 2] > 1 - 1e-12, 1] == 0.0)  # north pole vertices
    assert np.all(g.uvs[g.normals[:, 2] < -1 + 1e-12, 1] == 1.0)  # south pole vertices
    # u = 0.5 faces the prime meridian (+x)
    eq = (np.abs(g.uvs[:, 1] - 0.5) < 0.01) & (np.abs(g.uvs[:, 0] - 0.5) < 1e-6)
    assert eq.any() and np.all(g.normals[eq, 0] > 0.99)


def test_big_triangle():
    t = shapes.big_triangle()
    assert isinstance(t, Mesh)
    assert t.n_primitives == 1
    p = t.geometry.positions
    c = p.mean(0)
    assert np.linalg.norm(c) == pytest.approx(200.0, rel=1e-5)
    sides = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1)
    assert np.allclose(sides, 200.0, rtol=1e-5)
    _winding_agrees(t)
    _radii_valid(p)
    # an emissive black body at the uniform temperature (the material's)
    assert t.material.temperature == pytest.approx(6500.0) and t.material.emissive and t.black_body
    assert t.geometry.temperatures is None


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
    assert isinstance(d, Mesh)
    g = d.geometry
    assert d.n_primitives == 23200
    r = np.linalg.norm(g.positions, axis=1)
    assert r.min() == pytest.approx(3.0, rel=1e-6) and r.max() == pytest.approx(15.0, rel=1e-6)
    assert np.all(g.positions[:, 2] == 0)
    # per-vertex temperatures replace the material's; emissive
    assert d.material.temperature is None and d.material.emissive and d.black_body
    assert g.temperatures.max() == pytest.approx(10000, rel=2e-3)
    assert g.temperatures[np.isclose(r, 3.0, rtol=1e-6)].max() == 0.0
    # the gas moves with the mesh's motion (the Keplerian flow), not with per-vertex velocities
    assert g.velocities is None and d.motion is not None
    v = d.motion.beta_at(g.positions)
    beta = np.linalg.norm(v, axis=1)
    assert np.allclose(beta, 1 / np.sqrt(2 * (r.astype(np.float64) - 1)), rtol=1e-5)
    # counter-clockwise seen from +z: (r x v)_z > 0, and v is tangential
    assert np.all(np.cross(g.positions, v)[:, 2] > 0)
    assert np.allclose(np.sum(g.positions * v, axis=1), 0, atol=1e-5)
    # direction = -1 reverses the flow
    rev = disc.accretion_disc(direction=-1)
    assert np.allclose(rev.motion.beta_at(rev.geometry.positions), -v, atol=1e-12)
    _unit_normals(d)
    _winding_agrees(d)


# ---------------------------------------------------------------- galaxy
def test_galaxy():
    m = galaxy.galaxy_billboard()
    assert isinstance(m, Mesh)
    g = m.geometry
    assert m.n_primitives == 20000
    _radii_valid(g.positions)
    _winding_agrees(m)
    assert galaxy.GALAXY_TEXTURE.exists() and galaxy.GALAXY_TEXTURE.stat().st_size <= 200_000
    tex = m.material.texture
    assert tex is not None and tex.dtype == np.uint8 and tex.shape == (512, 512, 3)
    assert m.material.emissive and m.material.temperature is None
    assert g.uvs.min() == 0 and g.uvs.max() == 1
    # v = 0 at the image's top row: those vertices are the billboard's top edge (image up is +z as far
    # as possible), v = 1 its bottom edge
    top, bottom = g.uvs[:, 1] == 0.0, g.uvs[:, 1] == 1.0
    assert top.sum() == 101 and bottom.sum() == 101
    assert g.positions[top, 2].min() > g.positions[bottom, 2].max()
    # far behind the hole as seen from the Fig. 17 viewer at (10, 0, 0)
    assert np.all(g.positions[:, 0] < -300)


# ---------------------------------------------------------------- train
def test_train():
    from bhraster.assets import train

    t = train.space_train()
    assert isinstance(t, Mesh)
    g = t.geometry
    assert 400_000 <= t.n_primitives <= 460_000
    lo, hi = g.positions.min(0), g.positions.max(0)
    ext = hi - lo
    assert ext[1] == pytest.approx(18.0, rel=1e-4)  # length along +y
    assert ext[0] == pytest.approx(0.2, rel=1e-3)  # width
    assert 0.2 < ext[2] < 0.4
    mid = 0.5 * (lo + hi)
    assert np.linalg.norm(mid) == pytest.approx(5.0, rel=1e-4)
    _radii_valid(g.positions)
    _unit_normals(t)
    _winding_agrees(t, 0.999)
    assert g.colors is not None and g.temperatures is not None
    assert t.material.temperature is None and t.black_body  # the paint's temperatures, per vertex
    assert g.colors.min() >= 0 and g.colors.max() <= 1
    names = list(g.groups)
    assert sum(n.endswith(".body") for n in names) == 9
    assert sum(s.stop - s.start for s in g.groups.values()) == t.n_primitives
    # no zero-area triangles
    fn = _face_normals(t)
    assert np.linalg.norm(fn, axis=1).min() > 0


# ---------------------------------------------------------------- shuttle, figures, export
def test_shuttle():
    from bhraster.assets import shuttle

    s = shuttle.space_shuttle()
    assert isinstance(s, Mesh)
    assert 25_000 <= s.n_primitives <= 29_000  # paper: 27,096
    lo, hi = s.geometry.positions.min(0), s.geometry.positions.max(0)
    assert (hi - lo).max() == pytest.approx(2.0, rel=1e-4)
    assert np.argmax(hi - lo) == 1  # nose-to-tail along +y
    assert 0.5 * (lo + hi) == pytest.approx(np.array([-5.0, 0.0, 0.0]), abs=1e-4)
    _unit_normals(s)
    _winding_agrees(s, 0.999)
    _radii_valid(s.geometry.positions)
    assert np.linalg.norm(_face_normals(s), axis=1).min() > 0


def test_paper_scene_cameras_and_fig17():
    """The paper's scenes (bhraster.scene.builtin.paper): viewer radii of the captions, Fig. 17's four
    objects with about Table 3's primitive count, the train clear of the disc."""
    from bhraster.scene import Mesh, Points
    from bhraster.scene.builtin import BUILTIN

    expect_v = {"stars": 30, "teapot-lines": 10, "teapot": 10, "lattice": 30, "triangle": 50, "earth": 30,
                "shuttle": 10, "fig17": 10, "galaxy": 10, "disc": 10, "train": 10, "disc-classic": 30}
    for name, v in expect_v.items():
        _, cam = BUILTIN[name](64, 36)
        assert np.linalg.norm(cam.position) == pytest.approx(v), name
    scene, _ = BUILTIN["fig17"](64, 36)
    objs = scene.objects
    assert [type(o) for o in objs] == [Points, Mesh, Mesh, Mesh]
    total = sum(o.n_primitives for o in objs)
    assert abs(total - 482_186) / 482_186 < 0.05  # Table 3 scene 10
    train = objs[3]
    tp = train.geometry.positions
    tc = 0.5 * (tp.min(0) + tp.max(0))
    assert np.linalg.norm(tc) == pytest.approx(5.0, rel=1e-4)
    assert tp[:, 2].min() > 0.0  # clear of the disc plane
    for o in objs:
        _radii_valid(o.geometry.positions)


def test_save_obj(tmp_path):
    import trimesh
    from bhraster.scene.geometry import save_obj

    s = shapes.earth()
    p = save_obj(s.geometry, tmp_path / "earth.obj", texture=shapes.EARTH_TEXTURE)
    assert p.with_suffix(".mtl").exists()
    assert str(shapes.EARTH_TEXTURE.resolve()) in p.with_suffix(".mtl").read_text()
    m = trimesh.load(p, force="mesh", process=False)
    assert len(m.faces) == 9800
    # OBJ texture coordinates have v = 0 at the image's bottom row: the file holds 1 - v
    vt = np.array([ln.split()[1:] for ln in p.read_text().splitlines() if ln.startswith("vt ")], float)
    assert np.allclose(vt, np.stack([s.geometry.uvs[:, 0], 1.0 - s.geometry.uvs[:, 1]], 1), atol=1e-6)
    t = teapot.teapot_mesh()
    p2 = save_obj(t.geometry, tmp_path / "t.obj")
    assert not p2.with_suffix(".mtl").exists()  # no texture, no material file
    m2 = trimesh.load(p2, force="mesh", process=False)
    assert len(m2.faces) == 3136


# -- mesh files and bad vertices in scene files (bhraster.scene.toml, bhraster.scene.hygiene) ----------

SCENE_HEAD = "[camera]\nposition = [30.0, 0.0, 0.0]\nwidth = 64\nheight = 36\n[render]\norders = [0]\n"


def _load_recording(tmp_path, body):
    """(scene, list of warning messages) of a scene file SCENE_HEAD + body; fails on any warning that
    is not an InputWarning (no library warning may leak)."""
    import warnings

    from bhraster.errors import InputWarning
    from bhraster.scene.toml import load_scene

    p = tmp_path / "s.toml"
    p.write_text(SCENE_HEAD + body)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        scene, _ = load_scene(p)
    others = [f"{w.category.__name__}: {w.message}" for w in rec if not issubclass(w.category, InputWarning)]
    assert others == []
    return scene, [str(w.message) for w in rec]


def test_nonfinite_points_and_lines_are_dropped_with_their_primitives(tmp_path):
    scene, msgs = _load_recording(tmp_path, """
[[points]]
positions = [[5.0, 3.0, 1.0], [nan, 10.0, 2.0], [-40.0, 1.0, 0.0]]
temperature = [3000.0, 4000.0, 5000.0]
[[lines]]
positions = [[5.0, -5.0, 0.0], [inf, 0.0, 0.0], [5.0, 5.0, 0.0], [6.0, 5.0, 0.0]]
segments = [[0, 1], [1, 2], [2, 3], [0, 3]]
temperature = [3000.0, 4000.0, 5000.0, 6000.0]
""")
    pts, lines = scene.objects
    assert np.array_equal(pts.geometry.positions, [[5.0, 3.0, 1.0], [-40.0, 1.0, 0.0]])
    assert np.array_equal(pts.temperatures, [3000.0, 5000.0])  # per-point values follow their points
    # renumbered: the kept segments join the same coordinates as in the file
    lg = lines.geometry
    assert [lg.positions[s].tolist() for s in lg.indices] == [
        [[5.0, 5.0, 0.0], [6.0, 5.0, 0.0]], [[5.0, -5.0, 0.0], [6.0, 5.0, 0.0]]]
    assert np.array_equal(lines.temperatures, [3000.0, 5000.0, 6000.0])
    assert len(msgs) == 2 and all("\n" not in m for m in msgs)
    assert "[[points]] #1: 1 of 3 points is not finite" in msgs[0]
    assert "[[lines]] #1: 1 of 4 vertices is not finite" in msgs[1] and "2 of 4 segments" in msgs[1]


def test_mesh_with_nan_and_huge_vertices(tmp_path):
    """A vertex at 1e30 is kept (outside the valid radii: drawn up to r = 500), one at NaN or 1e39
    (beyond float32) dropped with its triangles; trimesh's overflow warnings stay silent."""
    (tmp_path / "m.obj").write_text("v 5 0 0\nv 6 0 0\nv 5 1 0\nv 1e30 1 1\nv nan 0 0\nv 1e39 0 0\n"
                                    "f 1 2 3\nf 2 3 4\nf 1 2 5\nf 1 3 6\n")
    scene, msgs = _load_recording(tmp_path, '[[mesh]]\nfile = "m.obj"\n')
    (mesh,) = scene.objects
    mg = mesh.geometry
    tris = sorted(sorted(map(tuple, mg.positions[f].tolist())) for f in mg.indices)
    assert tris == [sorted([(5.0, 0.0, 0.0), (6.0, 0.0, 0.0), (5.0, 1.0, 0.0)]),
                    sorted([(6.0, 0.0, 0.0), (5.0, 1.0, 0.0), (1e30, 1.0, 1.0)])]
    assert len(msgs) == 1
    assert "(m.obj): 2 of 6 vertices are not finite" in msgs[0] and "2 of 4 triangles" in msgs[0]
    assert "1 of 4 vertices is outside 1.01 <= r <= 500" in msgs[0]


def test_scale_beyond_float32_drops_and_all_dropped_leaves_the_object_out(tmp_path):
    (tmp_path / "t.obj").write_text("v 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\n")
    scene, msgs = _load_recording(tmp_path, '[[mesh]]\nfile = "t.obj"\nscale = 1e38\n'
                                            '[[points]]\npositions = [[nan, 0.0, 0.0]]\n')
    assert scene.objects == []
    assert len(msgs) == 2 and all("nothing is left to draw" in m for m in msgs)


def test_clean_scene_reports_nothing(tmp_path):
    (tmp_path / "t.obj").write_text("v 5 0 0\nv 6 0 0\nv 5 1 0\nf 1 2 3\n")
    scene, msgs = _load_recording(tmp_path, '[[mesh]]\nfile = "t.obj"\n[[points]]\npositions = [[5.0, 0, 0]]\n')
    assert len(scene.objects) == 2 and msgs == []


def test_python_objects_stay_strict_about_nan():
    """Negative control of the scene-file hygiene: the objects themselves refuse NaN, so without the
    loader's dropping the scene files above would fail to load."""
    from bhraster.errors import InputError
    from bhraster.scene.objects import Points

    with pytest.raises(InputError, match="not finite"):
        Points(Geometry([[np.nan, 0.0, 0.0]]))


def _draco_glb(tmp_path):
    """An icosphere (radius 1, centre (5, 0, 0)) as a Draco-compressed GLB: trimesh's exporter driving
    DracoPy's encoder; checked to hold no uncompressed positions."""
    import json
    import struct

    import trimesh

    ico = trimesh.creation.icosphere(subdivisions=2)
    ico.apply_translation([5.0, 0.0, 0.0])
    data = ico.export(file_type="glb", extension_draco=True)
    (n,) = struct.unpack_from("<I", data, 12)
    doc = json.loads(data[20:20 + n])
    assert doc["extensionsRequired"] == ["KHR_draco_mesh_compression"]
    prim = doc["meshes"][0]["primitives"][0]
    assert "bufferView" not in doc["accessors"][prim["attributes"]["POSITION"]]
    path = tmp_path / "ico.glb"
    path.write_bytes(data)
    return path, ico


def test_draco_gltf_loads(tmp_path):
    path, ico = _draco_glb(tmp_path)
    scene, msgs = _load_recording(tmp_path, '[[mesh]]\nfile = "ico.glb"\n')
    (mesh,) = scene.objects
    g = mesh.geometry
    assert msgs == [] and len(g.indices) == len(ico.faces)
    # every decoded vertex is one of the sphere's, to Draco's 14-bit quantization of the 2-unit extent
    d = np.linalg.norm(g.positions[:, None, :] - ico.vertices[None, :, :], axis=2).min(axis=1)
    assert d.max() < 2.0 * 2.0 ** -14 and len(g.positions) == len(ico.vertices)


def test_draco_gltf_without_dracopy_is_a_one_line_error(tmp_path, monkeypatch):
    """Negative control: with DracoPy unimportable the same file gives a one-line error naming it."""
    import sys

    from bhraster.errors import InputError
    from bhraster.scene.toml import load_scene

    path, _ = _draco_glb(tmp_path)
    monkeypatch.setitem(sys.modules, "DracoPy", None)
    monkeypatch.setattr("importlib.util.find_spec", lambda name, *a: None if name == "DracoPy" else object())
    p = tmp_path / "s.toml"
    p.write_text(SCENE_HEAD + '[[mesh]]\nfile = "ico.glb"\n')
    with pytest.raises(InputError, match="DracoPy") as e:
        load_scene(p)
    assert "\n" not in str(e.value)


def test_cli_prints_one_line_per_bad_object_and_renders(tmp_path):
    """`bhraster render` of a mesh with a vertex at 1e30 and a NaN: a picture, exit 0, and on standard
    error only the one-line reports (no RuntimeWarning from trimesh or numpy)."""
    import os
    import subprocess
    import sys

    (tmp_path / "m.obj").write_text("v 5 0 0\nv 6 0 0\nv 5 1 0\nv 1e30 1 1\nv nan 0 0\nf 1 2 3\nf 2 3 4\nf 1 2 5\n")
    (tmp_path / "s.toml").write_text(SCENE_HEAD + '[[mesh]]\nfile = "m.obj"\n')
    src = str(Path(__file__).resolve().parents[1] / "src")
    p = subprocess.run([sys.executable, "-W", "always", "-m", "bhraster.cli.main", "render", str(tmp_path / "s.toml"),
                        "-o", str(tmp_path / "o.png"), "--flat"], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, PYTHONPATH=src, XDG_RUNTIME_DIR="/tmp"))
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 0, p.stderr
    assert len(lines) == 1 and lines[0].startswith("bhraster: warning: ") and "m.obj" in lines[0], p.stderr
    assert (tmp_path / "o.png").stat().st_size > 0
