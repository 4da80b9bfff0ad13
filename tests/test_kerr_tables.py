"""The per-viewer Kerr tables (tables/kerr.py) against the closed-form two-point solver
(physics/kerr_rays.py), which shares nothing with them but the metric: where the viewer sees each
point, the direction it emits in, the redshift, the length and the magnification."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bhraster.physics.kerr_rays import solve_kerr
from bhraster.tables.kerr import build_kerr_tables, project

CHI, R_V, THETA_V = 0.9, 30.0, math.radians(60.0)
GRID = dict(n_r=32, n_phi=96, n_chi=96, n_theta=192, n_in=48, n_out=96)


@pytest.fixture(scope="module")
def tables():
    return build_kerr_tables(CHI, R_V, THETA_V, orders=(0, 1), **GRID)


def _points(n=24, seed=2):
    rng = np.random.default_rng(seed)
    r = np.exp(rng.uniform(math.log(2.0), math.log(25.0), n))
    u = rng.normal(size=(n, 3))
    return r[:, None] * u / np.linalg.norm(u, axis=1, keepdims=True)


def _errors(tables, chi, k, P, phi_v=0.0):
    """Per point found by both: angle between the images (rad), emission angle, |Δf|/f, |ΔL|/L, |Δμ|/μ."""
    c, s = math.cos(phi_v), math.sin(phi_v)
    V = R_V * np.array([math.sin(THETA_V) * c, math.sin(THETA_V) * s, math.cos(THETA_V)])
    got = project(tables, P, k, phi_v=phi_v)
    rows, missing = [], 0
    for i, p in enumerate(P):
        sol = solve_kerr(chi, p, V, k)
        if sol is None:
            continue
        if not got["ok"][i]:
            missing += 1
            continue
        rows.append((math.acos(min(1.0, float(sol.look @ got["sky"][i]))),
                     math.acos(min(1.0, float(sol.emit @ got["emit"][i]))),
                     abs(got["redshift"][i] / sol.redshift - 1.0), abs(got["length"][i] / sol.length - 1.0),
                     abs(got["magnification"][i] / sol.magnification - 1.0)))
    return np.array(rows), missing


@pytest.mark.parametrize("k", [0, 1])
def test_tables_match_the_solver(tables, k):
    """1 px at 640 pixels over 60° is 1.6e-3 rad: the images agree to a tenth of that at the median."""
    P = _points()
    e, missing = _errors(tables, CHI, k, P)
    assert len(e) >= 18 and missing <= 3
    # every image within 2.5 px but, for order 1, one: a point 17° off the axis in front of the hole at
    # r = 2.5, inside the caustic, where the tables hold another of its order-1 images than the solver
    same = e[:, 0] < 4e-3
    assert np.sum(~same) <= k
    ang, emit, f, length, mag = e[same].T
    assert np.median(ang) < (1e-4 if k == 0 else 2e-4)
    assert np.median(emit) < 3e-3 and emit.max() < 5e-2
    assert f.max() < 5e-3 and length.max() < 1e-2
    assert np.median(mag) < 0.05


def test_viewer_azimuth_is_a_symmetry(tables):
    """The same tables serve a viewer anywhere on its circle about the spin axis."""
    e, _ = _errors(tables, CHI, 0, _points(12, seed=5), phi_v=2.1)
    assert len(e) >= 9 and np.median(e[:, 0]) < 1e-4


def test_tables_of_another_spin_miss():
    """Negative control: tables built for χ = 0.5 put the images of a χ = 0.9 hole's points visibly elsewhere."""
    other = build_kerr_tables(0.5, R_V, THETA_V, orders=(0,), **GRID)
    e, _ = _errors(other, CHI, 0, _points(12))
    assert np.median(e[:, 0]) > 1e-3


def test_forward_check_against_rays_shot_from_the_viewer(tables):
    """bench kerr-tables' forward check: every crossing of a ray shot from the viewer is a point whose
    image of that ray's order is the ray's direction; the tables agree at the median to a few hundredths
    of a pixel, the rest next to the caustics of the spinning hole (by the axis O–V for order 0)."""
    from bhraster.tables.kerr_bench import forward, forward_rays

    rays = forward_rays(CHI, tables, n_rays=1500)
    f = forward(CHI, tables, rays=rays)
    assert f[0]["crossings"] > 5000 and f[1]["crossings"] > 1000
    assert f[0]["px_median"] < 0.02 and f[1]["px_median"] < 0.3
    assert f[0]["missing_share"] < 0.02 and f[0]["over_1px_share"] < 0.04
    assert f[0]["over_1px_outside_share"] < 0.015  # (this coarse grid; 0.4–0.5 % at the default size)
    # refined on the forward table where the tables' image is off: half as many order-0 points off by a pixel
    t = forward(CHI, tables, refine=False, rays=rays)
    assert 0.01 < f[0]["refined_share"] < 0.2 and t[0]["refined_share"] == 0.0
    assert f[0]["over_1px_share"] < 0.6 * t[0]["over_1px_share"]
    assert f[1]["over_1px_share"] < 0.8 * t[1]["over_1px_share"]
    # negative control: rays of a χ = 0.5 hole against these χ = 0.9 tables
    g = forward(0.5, tables, n_rays=1500)
    assert g[0]["px_median"] > 0.2 and g[0]["over_1px_outside_share"] > 0.1 and g[1]["px_median"] > 2.0


def test_sky_coordinates_round_trip(tables):
    """kerr_forward's continuous sky-grid coordinates: sky_index inverts sky_direction, and integer
    coordinates are the sky grid's own rays (sky_grid)."""
    from bhraster.tables import kerr_forward as KF
    from bhraster.tables.kerr import sky_grid, table_viewer

    rng = np.random.default_rng(4)
    n_theta, n_psi = tables.forward.shape[:2]
    fi, fl = rng.uniform(0, n_theta, 300), rng.uniform(0, n_psi - 1, 300)
    fi2, fl2 = KF.sky_index(tables, KF.sky_direction(tables, fi, fl))
    assert np.abs(np.mod(fi2 - fi + n_theta / 2, n_theta) - n_theta / 2).max() < 1e-9
    assert np.abs(fl2 - fl).max() < 1e-6
    theta, psi = sky_grid(CHI, R_V, THETA_V, n_theta, GRID["n_in"], GRID["n_out"])
    _, centre, _, _ = table_viewer(R_V, THETA_V)
    i, l = rng.integers(0, n_theta, 50), rng.integers(0, n_psi, 50)
    d = KF.sky_direction(tables, i.astype(float), l.astype(float))
    assert np.abs(np.arccos(np.clip(d @ centre, -1, 1)) - psi[i, l]).max() < 1e-12


def test_forward_refinement_inverts_the_rays(tables):
    """kerr_forward.refine from a seed most of a sky cell away finds the ray of the sky grid through a
    point where it crosses a table radius: for most such points, and then its direction, to 1e-7 rad at
    the median and within the accepted residual (a hundredth of a sky cell, under 0.3 px) everywhere."""
    from bhraster.tables import kerr_forward as KF

    rng = np.random.default_rng(6)
    fwd = tables.forward
    n_theta, n_psi, n_r = fwd.shape[:3]
    valid, err, wrong = 0, [], 0
    for _ in range(200):
        i, l, j, leg = rng.integers(0, n_theta), rng.integers(1, n_psi - 2), rng.integers(4, n_r - 4), rng.integers(0, 2)
        rec = fwd[i, l, j, leg]
        if not np.isfinite(rec[0]):
            continue
        valid += 1
        k = int(rec[3] // math.pi)
        seed = KF.sky_direction(tables, np.array([i + 0.6]), np.array([l - 0.6]))
        sol = KF.refine(tables, rec[None, 0:3].astype(float), k, seed)
        if not sol["ok"][0]:
            continue
        d = KF.sky_direction(tables, np.array([float(i)]), np.array([float(l)]))[0]
        err.append(math.acos(min(1.0, float(d @ sol["sky"][0]))))
        # negative control: the same point and seed asked for the next image order finds no ray here
        other = KF.refine(tables, rec[None, 0:3].astype(float), k + 1, seed)
        wrong += bool(other["ok"][0]) and math.acos(min(1.0, float(d @ other["sky"][0]))) < 1e-3
    assert valid >= 40 and len(err) >= 0.8 * valid and wrong == 0
    assert np.median(err) < 1e-7 and max(err) < 5e-4
