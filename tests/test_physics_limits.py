"""Analytic limits and exact special cases of the light-ray solver (units a = 2GM/c^2 = 1).

Every test here checks ``bhraster.physics.solve_rays`` against a closed form or an asymptotic
law that does not come from the solver itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

B_CRIT = 1.5 * math.sqrt(3.0)
TWO_PI = 2.0 * math.pi


@pytest.fixture(scope="module")
def solve():
    from bhraster import physics


    def _solve(p, phi, v, k):
        s = physics.solve_rays(p, phi, v, k)
        return {q: np.asarray(getattr(s, q), dtype=float) for q in
                ("psi", "gamma", "length", "time", "redshift", "magnification")}

    return _solve


def psi_c(v):
    s = B_CRIT * math.sqrt(1 - 1 / v) / v
    a = math.asin(min(1.0, s))
    return a if v >= 1.5 else math.pi - a


def impact(psi, v):
    return v * math.sin(psi) / math.sqrt(1 - 1 / v)


def swept(phi, k):
    return TWO_PI * ((k + 1) // 2) + (phi if k % 2 == 0 else -phi)


def first_order_bending(b, p, v):
    """Swept azimuth minus the straight-line value, first order in M/b, for finite end points
    (from u = sin(phi)/b + (M/b^2)(1 + cos^2 phi), M = 1/2)."""
    cp, cv = math.sqrt(1 - (b / p) ** 2), math.sqrt(1 - (b / v) ** 2)
    return ((1 + cp * cp) / cp + (1 + cv * cv) / cv) / (2 * b)


def flat_sweep(b, p, v):
    return math.pi - math.asin(b / p) - math.asin(b / v)


# ------------------------------------------------------------------------------------------
# Shadow edge and high orders

@pytest.mark.parametrize("v", [1.2, 1.6, 3.0, 30.0, 400.0])
@pytest.mark.parametrize("p", [1.1, 2.0, 50.0])
def test_shadow_edge_high_orders(solve, p, v):
    """psi_k -> psi_c, sin psi_c = (3 sqrt 3 / 2)(1/v) sqrt(1 - 1/v), from outside the shadow for
    P outside the photon sphere and from inside for P inside it; each extra turn shrinks the
    distance by e^(-2 pi) (Lyapunov exponent 1 per radian of the photon-sphere orbit)."""
    ks = np.arange(4)
    psi = solve(p, 1.0, v, ks)["psi"]
    d = psi - psi_c(v)
    sign = 1.0 if p > 1.5 else -1.0
    assert np.all(sign * d[1:] > 0), d
    assert sign * d[1] > sign * d[2] > sign * d[3], d
    assert abs(d[3]) < 1e-4, d
    ratio = d[3] / d[1] / math.exp(-2 * math.pi)
    assert 0.8 < ratio < 1.15, (ratio, d)


def test_lengths_and_times_grow_with_order(solve):
    for p, v, phi in ((2.0, 10.0, 0.5), (300.0, 2.0, 2.0), (10.0, 10.0, 1.0), (1.1, 40.0, 2.5)):
        s = solve(p, phi, v, np.arange(4))
        assert np.all(np.diff(s["length"]) > 0), (p, v, phi, s["length"])
        assert np.all(np.diff(s["time"]) > 0), (p, v, phi, s["time"])


# ------------------------------------------------------------------------------------------
# Weak field

@pytest.mark.parametrize("p,v,phi", [(500.0, 500.0, 2.9), (500.0, 500.0, 2.5),
                                     (500.0, 400.0, 2.0), (450.0, 480.0, 3.0)])
def test_weak_field_deflection(solve, p, v, phi):
    """Bending = first-order finite-distance term (-> 2/b = 4GM/(c^2 b) at infinity) plus the
    second-order term (15 pi / 16) / b^2 (= 15 pi M^2 / (4 b^2) with M = 1/2)."""
    psi = float(solve(p, phi, v, 0)["psi"])
    b = impact(psi, v)
    bend = phi - flat_sweep(b, p, v)
    d1 = first_order_bending(b, p, v)
    assert abs(bend / d1 - 1) < 0.05  # first order: a few per cent of 2/b
    second = (bend - d1) * b * b
    assert abs(second / (15 * math.pi / 16) - 1) < 0.06, second


@pytest.mark.parametrize("p,v", [(500.0, 500.0), (200.0, 500.0), (500.0, 100.0), (300.0, 300.0)])
def test_einstein_ring_thin_lens(solve, p, v):
    """P exactly behind the hole: psi = theta_E = sqrt(2 D_LS / (D_L D_S)) (a = 1) up to a relative
    correction of order 1/b; the second-order finite-distance lens equation leaves O(1/b^2)."""
    s = solve(p, math.pi, v, np.array([0, 1]))
    psi = float(s["psi"][0])
    assert abs(s["psi"][1] - psi) <= 1e-12  # both sweep pi
    theta_e = math.sqrt(2 * p / (v * (p + v)))
    b = impact(psi, v)
    rel = psi / theta_e - 1
    assert 0.5 / b < rel < 1.2 / b, (rel, b)

    def lens(bb):
        return flat_sweep(bb, p, v) - math.pi + first_order_bending(bb, p, v) + \
            (15 * math.pi / 16) / bb ** 2

    b2 = brentq(lens, 2.0, 0.99 * min(p, v))
    psi2 = math.asin(b2 * math.sqrt(1 - 1 / v) / v)
    assert abs(psi / psi2 - 1) < 2.0 / b ** 2, (psi, psi2, b)


@pytest.mark.parametrize("p,v,beta", [(500.0, 500.0, 0.01), (500.0, 500.0, 0.03),
                                      (400.0, 300.0, 0.02)])
def test_point_lens_magnification(solve, p, v, beta):
    """Near alignment, far from the hole: mu_(+/-) = (u^2 + 2)/(2u sqrt(u^2 + 4)) +/- 1/2."""
    phi = brentq(lambda ph: math.atan2(p * math.sin(ph), v - p * math.cos(ph)) - beta,
                 math.pi / 2, math.pi - 1e-12)
    u = beta / math.sqrt(2 * p / (v * (p + v)))
    mp = (u * u + 2) / (2 * u * math.sqrt(u * u + 4)) + 0.5
    mu = solve(p, phi, v, np.array([0, 1]))["magnification"]
    assert abs(mu[0] / mp - 1) < 0.02, (mu, mp)
    assert abs(mu[1] / (mp - 1) - 1) < 0.03, (mu, mp - 1)


@pytest.mark.parametrize("p,v,phi", [(300.0, 400.0, 1.0), (450.0, 400.0, 0.3),
                                     (300.0, 400.0, 2.0), (100.0, 400.0, 0.5)])
def test_flat_limit(solve, p, v, phi):
    """Far, well separated points: Euclidean angles to within the deflection 2/b, magnification
    ~ 1, and time - length = the Shapiro logarithm ln((p + v + D)/(p + v - D)) (2GM/c^3 = 1)."""
    s = solve(p, phi, v, 0)
    D = math.sqrt(p * p + v * v - 2 * p * v * math.cos(phi))
    b_e = p * v * math.sin(phi) / D
    psi_e = math.atan2(p * math.sin(phi), v - p * math.cos(phi))
    gamma_e = math.pi - math.atan2(v * math.sin(phi), p - v * math.cos(phi))
    assert abs(float(s["psi"]) - psi_e) < 2.0 / b_e
    assert abs(float(s["gamma"]) - gamma_e) < 2.0 / b_e
    assert abs(float(s["magnification"]) - 1) < 0.01
    assert abs(float(s["length"]) - D) < 1.0
    shapiro = math.log((p + v + D) / (p + v - D))
    assert abs(float(s["time"] - s["length"]) - shapiro) < 0.02


# ------------------------------------------------------------------------------------------
# Closed forms and symmetries

def test_redshift_closed_form(solve):
    rng = np.random.default_rng(4)
    p = np.exp(rng.uniform(math.log(1.01), math.log(500), 200))
    v = np.exp(rng.uniform(math.log(1.01), math.log(500), 200))
    phi = rng.uniform(0.01, 3.1, 200)
    k = rng.integers(0, 4, 200)
    f = solve(p, phi, v, k)["redshift"]
    exact = np.sqrt((1 - 1 / p) / (1 - 1 / v))
    assert np.max(np.abs(f / exact - 1)) < 1e-12


@pytest.mark.parametrize("p,v", [(3.0, 20.0), (20.0, 3.0), (1.01, 500.0), (500.0, 1.01),
                                 (1.2, 1.4), (1.4, 1.2), (1.5, 7.0)])
def test_radial_ray_exact(solve, p, v):
    """phi = 0, k = 0: the radial ray.  psi = gamma = 0 (p < v) or pi (p > v); length = |p - v|;
    time = |p - v| + |ln((p-1)/(v-1))|; magnification = 1 - 1/v (the static viewer's aberration
    of the bundle: D_A^2 = (v - p)^2 / (1 - 1/v))."""
    s = solve(p, 0.0, v, 0)
    want = 0.0 if p < v else math.pi
    assert abs(float(s["psi"]) - want) <= 1e-9
    assert abs(float(s["gamma"]) - want) <= 1e-9
    assert abs(float(s["length"]) / abs(p - v) - 1) <= 1e-8
    t = abs(p - v) + abs(math.log((p - 1) / (v - 1)))
    assert abs(float(s["time"]) / t - 1) <= 1e-8
    assert abs(float(s["magnification"]) / (1 - 1 / v) - 1) <= 1e-5
    # continuity next to the axis
    n = solve(p, 1e-7, v, 0)
    assert abs(float(n["length"]) / abs(p - v) - 1) <= 1e-8
    assert abs(float(n["magnification"]) / (1 - 1 / v) - 1) <= 1e-5


@pytest.mark.parametrize("phi", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_circular_photon_orbit(solve, phi, k):
    """p = v = 1.5: the only ray is the circular photon orbit, psi = gamma = 90 deg,
    length = Phi r^2 / b_c = Phi sqrt(3)/2, time = length / (1 - 1/r) = Phi 3 sqrt(3) / 2.
    Magnification: the Jacobi equation about the orbit is j'' = j, so neighbouring rays separate
    as sinh(Phi) and mu = D^2 / (p^2 sin(phi) sinh(Phi)) = 2 tan(phi/2) / sinh(Phi) (finite: the
    bundle is measured across the ray, not along the sphere r = 1.5 that the ray grazes)."""
    s = solve(1.5, phi, 1.5, k)
    Phi = swept(phi, k)
    assert abs(float(s["psi"]) - math.pi / 2) <= 1e-9
    assert abs(float(s["gamma"]) - math.pi / 2) <= 1e-9
    assert abs(float(s["length"]) / (Phi * math.sqrt(3) / 2) - 1) <= 1e-8
    assert abs(float(s["time"]) / (Phi * 1.5 * math.sqrt(3)) - 1) <= 1e-8
    mu = 2 * math.tan(phi / 2) / math.sinh(Phi)
    assert abs(float(s["magnification"]) / mu - 1) <= 1e-5
    # and continuity with the neighbouring configurations
    n = solve(1.5 + 1e-7, phi, 1.5 - 1e-7, k)
    assert abs(float(n["magnification"]) / mu - 1) <= 1e-5


@pytest.mark.parametrize("p,v", [(3.0, 20.0), (1.1, 300.0), (40.0, 1.3), (7.0, 7.0)])
def test_degenerate_orders_agree(solve, p, v):
    """phi = pi: orders 0 and 1 both sweep pi; phi = 0: orders 1 and 2 both sweep 2 pi."""
    for phi, ka, kb in ((math.pi, 0, 1), (0.0, 1, 2)):
        s = solve(p, phi, v, np.array([ka, kb]))
        for q, tol in (("psi", 1e-9), ("gamma", 1e-9)):
            assert abs(s[q][0] - s[q][1]) <= tol, (phi, q, s[q])
        for q in ("length", "time"):
            assert abs(s[q][0] / s[q][1] - 1) <= 1e-8, (phi, q, s[q])


@pytest.mark.parametrize("p,phi,v", [(3.0, 1.0, 20.0), (1.1, 2.0, 300.0), (40.0, 0.3, 1.3),
                                     (1.6, 2.9, 1.02), (250.0, 1.7, 9.0)])
@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_reciprocity(solve, p, phi, v, k):
    """Swapping P and V reverses the ray: gamma' = pi - psi, psi' = pi - gamma, equal length and
    time, and mu' = mu (1 - 1/p)/(1 - 1/v) (Etherington reciprocity between static frames)."""
    a = solve(p, phi, v, k)
    b = solve(v, phi, p, k)
    assert abs(float(b["gamma"]) - (math.pi - float(a["psi"]))) <= 1e-9
    assert abs(float(b["psi"]) - (math.pi - float(a["gamma"]))) <= 1e-9
    assert abs(float(b["length"] / a["length"]) - 1) <= 1e-8
    assert abs(float(b["time"] / a["time"]) - 1) <= 1e-8
    want = float(a["magnification"]) * (1 - 1 / p) / (1 - 1 / v)
    assert abs(float(b["magnification"]) / want - 1) <= 1e-5


def test_sin_psi_and_sin_gamma_share_the_impact_parameter(solve):
    """b = v sin psi / sqrt(1 - 1/v) = p sin gamma / sqrt(1 - 1/p) (conserved L/E)."""
    rng = np.random.default_rng(11)
    n = 300
    p = np.exp(rng.uniform(math.log(1.01), math.log(500), n))
    v = np.exp(rng.uniform(math.log(1.01), math.log(500), n))
    phi = rng.uniform(0.01, 3.13, n)
    k = rng.integers(0, 4, n)
    s = solve(p, phi, v, k)
    bv = v * np.sin(s["psi"]) / np.sqrt(1 - 1 / v)
    bp = p * np.sin(s["gamma"]) / np.sqrt(1 - 1 / p)
    assert np.all(np.isfinite(bv)) and np.all(np.isfinite(bp))
    assert np.max(np.abs(bv - bp) / np.maximum(bv, 1e-3)) < 1e-8
    assert np.all(s["psi"] >= 0) and np.all(s["psi"] <= math.pi)
    assert np.all(s["gamma"] >= 0) and np.all(s["gamma"] <= math.pi)


@pytest.mark.parametrize("v", [1.02, 2.0, 50.0, 400.0])
@pytest.mark.parametrize("phi", [1e-6, 1e-5])
def test_p_on_top_of_v_is_locally_flat(solve, v, phi):
    """p = v, tiny phi: the ray is symmetric about its turning point (psi + gamma = pi) and
    cot psi = (1 - 1.5/v) tan(phi/2) / sqrt(1 - 1/v) + O(phi^3) (u'' at the turning point);
    space is locally flat: magnification -> 1, length -> chord sqrt(1 - 1/v) (E = 1 at infinity
    is sqrt(1 - 1/v) times the local energy), time -> length / (1 - 1/v)."""
    s = solve(v, phi, v, 0)
    u = 1 / v
    psi = float(s["psi"])
    want = math.pi / 2 - math.atan((1 - 1.5 * u) / math.sqrt(1 - u) * math.tan(phi / 2))
    assert abs(psi - want) <= 1e-9
    assert abs(psi + float(s["gamma"]) - math.pi) <= 1e-9
    chord = 2 * v * math.sin(phi / 2)
    length = float(s["length"])
    assert abs(length / (chord * math.sqrt(1 - u)) - 1) <= 1e-8
    assert abs(float(s["time"]) / (length / (1 - u)) - 1) <= 1e-8
    assert abs(float(s["magnification"]) - 1) <= 1e-5


def test_broadcast_arguments_raise_no_library_warning():
    """solve_rays on scalars broadcast against a one-element array: no warning from numpy or numba
    reaches the user (numpy warns when the flags of a contiguous broadcast view are read, as numba's
    dispatcher does)."""
    import warnings

    from bhraster.physics import solve_rays

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = solve_rays(np.array([10.0]), 1.0, 20.0, 0)
    assert s.psi.shape == (1,) and np.all(np.isfinite(s.psi))
    view = np.broadcast_arrays(np.zeros(1), np.asarray(0))[1].ravel()  # control: what the check would see
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(FutureWarning):
            view.flags.writeable  # noqa: B018
