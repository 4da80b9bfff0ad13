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
    from bhraster.tables.kerr_bench import forward

    f = forward(CHI, tables, n_rays=1500)
    assert f[0]["crossings"] > 5000 and f[1]["crossings"] > 1000
    assert f[0]["px_median"] < 0.02 and f[1]["px_median"] < 0.3
    assert f[0]["missing_share"] < 0.02 and f[0]["over_1px_share"] < 0.08
    assert f[0]["over_1px_outside_share"] < 0.02
    # negative control: rays of a χ = 0.5 hole against these χ = 0.9 tables
    g = forward(0.5, tables, n_rays=1500)
    assert g[0]["px_median"] > 0.2 and g[0]["over_1px_outside_share"] > 0.1 and g[1]["px_median"] > 2.0
