"""Tables next to the photon sphere r = 1.5: every order against the exact solver with one radius
within 0.003 of 1.5, where the float32 reconstruction of the shadow's edge ψ_c must not lose
precision (arcsin of sin ψ_c → 1 turns one rounding into 0.02°)."""

import numpy as np
import pytest

import bhraster.tables.residuals as residuals
from bhraster.physics import solve_rays
from bhraster.tables import get_tables
from bhraster.tables.coords import shadow_angle
from bhraster.tables.interp import lookup
from bhraster.tables.report import photon_sphere_points


def _shadow_angle_arcsin(v, dtype=np.float64):
    """ψ_c through arcsin(sin ψ_c): ill-conditioned in float32 at v = 1.5 (the negative control)."""
    v = np.asarray(v, dtype=dtype)
    s = np.minimum(dtype(1.5 * np.sqrt(3.0)) * np.sqrt(dtype(1.0) - dtype(1.0) / v) / v, dtype(1.0))
    a = np.arcsin(s)
    return np.where(v >= dtype(1.5), a, dtype(np.pi) - a).astype(dtype)


@pytest.fixture(scope="module")
def tables():
    return get_tables(orders=(0, 1, 2, 3), size="test-graded", show_progress=False)


def test_shadow_angle_float32_at_photon_sphere():
    """ψ_c in float32 against float64 and against the arcsin form in float64 (independent)."""
    v = (np.float32(1.5) + np.linspace(-0.01, 0.01, 20001)).astype(np.float32)
    v = np.concatenate([v, np.geomspace(1.01, 500, 5000).astype(np.float32)])
    exact = _shadow_angle_arcsin(v.astype(np.float64))
    assert np.degrees(np.max(np.abs(shadow_angle(v.astype(np.float64)) - exact))) < 1e-7
    assert np.degrees(np.max(np.abs(shadow_angle(v, np.float32) - exact))) < 1e-4
    # negative control: arcsin in float32 errs by ~0.02° there
    assert np.degrees(np.max(np.abs(_shadow_angle_arcsin(v, np.float32) - exact))) > 0.01


# Δψ max (deg) of the 'test' tables with one radius within 0.003 of 1.5 (measured, viewer/vertex
# there: order 0 0.027/0.037, order 1 0.029/0.026, order 2 4e-4/1e-4, order 3 1e-4/3e-5; with ψ_c
# through arcsin in float32 orders 2-3 err by 0.034° in ψ (viewer at 1.5) and in γ (vertex at 1.5))
PSI_MAX = {0: 0.06, 1: 0.04, 2: 0.002, 3: 0.002}
GAMMA_MAX = {2: 0.005, 3: 0.005}


@pytest.mark.parametrize("which", ["v", "p"])
def test_every_order_near_photon_sphere(tables, which, monkeypatch):
    p, phi, v = photon_sphere_points(20_000, which, seed=2)
    for k in (0, 1, 2, 3):
        ex = solve_rays(p, phi, v, k)
        tb = lookup(tables[k], p, phi, v)
        dpsi = np.nanmax(np.degrees(np.abs(tb["psi"] - ex.psi)))
        dgam = np.nanmax(np.degrees(np.abs(tb["gamma"] - ex.gamma)))
        assert np.all(np.isfinite(tb["psi"])), k
        assert dpsi < PSI_MAX[k], (k, dpsi)
        if k in GAMMA_MAX:
            assert dgam < GAMMA_MAX[k], (k, dgam)
    # negative control: the same lookup with ψ_c through float32 arcsin fails the bounds
    monkeypatch.setattr(residuals, "shadow_angle", _shadow_angle_arcsin)
    for k in (2, 3):
        ex = solve_rays(p, phi, v, k)
        tb = lookup(tables[k], p, phi, v)
        err = np.degrees(np.abs(tb["psi" if which == "v" else "gamma"]
                                - (ex.psi if which == "v" else ex.gamma)))
        assert np.nanmax(err) > 5 * (PSI_MAX if which == "v" else GAMMA_MAX)[k], k


def test_report_measures_the_photon_sphere(tables):
    """`bhraster tables report` statistics include the two photon-sphere samples for every order."""
    from bhraster.tables.report import report

    res = report(tables, n=2_000, n_photon_sphere=500)
    assert res["photon_sphere_points"] == 500
    for k in ("0", "1", "2", "3"):
        for name in ("photon_sphere_v", "photon_sphere_p"):
            st = res["orders"][k][name]
            for q in ("psi", "gamma", "length", "magnification"):
                assert st[q]["n"] > 0 and st[q]["max"] >= st[q]["p99"] >= 0, (k, name, q)
