"""bhraster.physics.kerr against independent computations (never against itself).

The independent pieces, all written here from the textbook Kerr metric in Boyer–Lindquist coordinates
(MTW eq. 33.2; units 2GM/c² = 1, M = 1/2, a_K = χ/2):
* circular equatorial orbits from the metric components alone (geodesic Ω, energy, null condition),
  for the ISCO and the photon orbits, instead of the closed forms of Bardeen, Press & Teukolsky 1972;
* literature numbers typed in with their sources (BPT 1972, Thorne 1974, Teo 2003);
* the ZAMO tetrad built numerically from the metric (ω = −g_tφ/g_φφ, normalised coordinate vectors);
* Bardeen's (1973) distant-observer shadow formula, with Teo's shell constants typed in M = 1 units;
* Carter's radial potential R(r) (the shell constants must be its double roots);
* a second geodesic integrator: H = ½ g^{μν} p_μ p_ν with g^{μν} from a numerical 4×4 inverse and its
  derivatives by complex steps, affine parameter, scipy DOP853 — no separation, no Mino time;
* the project's exact Schwarzschild solver (bhraster.physics.solve_rays) for χ = 0;
* the Schwarzschild shadow sin ψ_c = (3√3/2)(1/v)√(1 − 1/v) used elsewhere in the project.
The critical curve and the ray integrator are checked against each other (rays 1e-3 rad inside the
curve are captured, 1e-3 rad outside escape): they share only the ZAMO frame, which is checked on its own.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bhraster.errors import InputError
from bhraster.physics import kerr

M = 0.5  # the mass when 2GM/c² = 1
DEG = math.pi / 180.0


# ---------------------------------------------------------------------------------------------
# independent helpers


def metric(chi, r, th):
    """Covariant Kerr metric g_μν, Boyer–Lindquist (t, r, θ, φ), MTW eq. 33.2; complex-step safe."""
    a = chi * M
    s2, c2 = np.sin(th) ** 2, np.cos(th) ** 2
    sig = r * r + a * a * c2
    dlt = r * r - 2 * M * r + a * a
    g = np.zeros((4, 4), dtype=np.result_type(r, th, float))
    g[0, 0] = -(1 - 2 * M * r / sig)
    g[0, 3] = g[3, 0] = -2 * M * a * r * s2 / sig
    g[1, 1] = sig / dlt
    g[2, 2] = sig
    g[3, 3] = (r * r + a * a + 2 * M * a * a * r * s2 / sig) * s2
    return g


def zamo_from_metric(chi, r, th):
    """Rows e_(t), e_(r), e_(θ), e_(φ) (contravariant components), built numerically from g_μν."""
    g = metric(chi, r, th)
    w = -g[0, 3] / g[3, 3]
    u = np.array([1.0, 0.0, 0.0, w])
    u /= math.sqrt(-(u @ g @ u))
    return np.array([u, [0, 1 / math.sqrt(g[1, 1]), 0, 0], [0, 0, 1 / math.sqrt(g[2, 2]), 0],
                     [0, 0, 0, 1 / math.sqrt(g[3, 3])]])


def basis(th, ph):
    """World r̂, θ̂, φ̂."""
    return (np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)]),
            np.array([math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph), -math.sin(th)]),
            np.array([-math.sin(ph), math.cos(ph), 0.0]))


def photon_covector(chi, x, d, backward=True):
    """p_μ of the photon seen at world point x in world direction d (camera look) or leaving along d."""
    r = float(np.linalg.norm(x))
    th, ph = math.acos(x[2] / r), math.atan2(x[1], x[0])
    rh, thh, phh = basis(th, ph)
    dd = np.array([d @ rh, d @ thh, d @ phh]) / np.linalg.norm(d)
    e = zamo_from_metric(chi, r, th)
    up = e[0] + (-1 if backward else 1) * (dd @ e[1:])
    return metric(chi, r, th) @ up, r, th, ph


def invariants(chi, coords, p):
    """E, L, Q and H = ½ g^{μν}p_μ p_ν at each row, from the metric written here."""
    a = chi * M
    out = []
    for (_, r, th, _), pm in zip(coords, p):
        h = 0.5 * pm @ np.linalg.inv(metric(chi, r, th)) @ pm
        q = pm[2] ** 2 + math.cos(th) ** 2 * (pm[3] ** 2 / math.sin(th) ** 2 - a * a * pm[0] ** 2)
        out.append((-pm[0], pm[3], q, h))
    return np.array(out)


def circular_orbit(chi, r, prograde):
    """Equatorial circular geodesic at r from the metric components: Ω, the norm N = g_tt + 2g_tφΩ +
    g_φφΩ² (−1/(u^t)², zero on a photon orbit), E/μ and the photon's L/E.  Complex r allowed."""
    a = chi * M
    gtt, gtp, gpp = -(1 - 2 * M / r), -2 * M * a / r, r * r + a * a + 2 * M * a * a / r
    dtt, dtp, dpp = -2 * M / r**2, 2 * M * a / r**2, 2 * r - 2 * M * a * a / r**2
    om = (-dtp + (1 if prograde else -1) * np.sqrt(dtp * dtp - dtt * dpp)) / dpp
    norm = gtt + 2 * gtp * om + gpp * om * om
    with np.errstate(invalid="ignore", divide="ignore"):  # inside the photon orbit: no timelike orbit
        energy = -(gtt + gtp * om) / np.sqrt(-norm)
    lam = -(gtp + gpp * om) / (gtt + gtp * om)
    return om, norm, energy, lam


def teo_constants(a, r):
    """Teo 2003 with M = 1: (λ, η) of the spherical photon orbit at r (all in units of M)."""
    lam = -(r**3 - 3 * r**2 + a * a * r + a * a) / (a * (r - 1))
    eta = -(r**3) * (r**3 - 6 * r**2 + 9 * r - 4 * a * a) / (a * a * (r - 1) ** 2)
    return lam, eta


def carter_r(chi, r, lam, eta):
    """Carter's radial potential R(r) for E = 1 (units 2GM/c² = 1)."""
    a = chi * M
    return (r * r + a * a - a * lam) ** 2 - (r * r - 2 * M * r + a * a) * (eta + (lam - a) ** 2)


def rotate_towards(d, c, angle):
    """Rotate unit vector d by `angle` towards unit vector c (negative: away), on the great circle."""
    ax = np.cross(d, c)
    ax /= np.linalg.norm(ax)
    return d * math.cos(angle) + np.cross(ax, d) * math.sin(angle)


def curve_world(chi, r_obs, theta, phi, n):
    cc = kerr.critical_curve(chi, r_obs, theta, n=n)
    d = kerr.sky_to_world(cc.alpha, cc.beta, theta, phi)
    c = d.mean(axis=0)
    return cc, d, c / np.linalg.norm(c)


# ---------------------------------------------------------------------------------------------
# spin and radii


def test_check_spin():
    assert kerr.check_spin(0) == 0.0 and kerr.check_spin(0.998) == 0.998 and kerr.check_spin(np.float32(0.5)) == 0.5
    for bad in (-1e-12, 0.9981, 1.0, float("nan"), float("inf"), "fast", None):
        with pytest.raises(InputError) as err:
            kerr.check_spin(bad)
        assert "\n" not in str(err.value) and "chi" in str(err.value)
    with pytest.raises(InputError):  # every public function validates its spin
        kerr.isco_radius(1.0)


def test_schwarzschild_limits():
    assert kerr.horizon_radius(0.0) == 1.0
    assert kerr.isco_radius(0.0) == pytest.approx(3.0, abs=1e-14)
    assert kerr.isco_radius(0.0, prograde=False) == pytest.approx(3.0, abs=1e-14)
    assert kerr.photon_orbit_radii(0.0) == pytest.approx((1.5, 1.5), abs=1e-14)
    assert np.allclose(kerr.ergosphere_radius(0.0, np.linspace(0, math.pi, 7)), 1.0, rtol=0, atol=1e-15)
    with pytest.raises(InputError):
        kerr.photon_shell_constants(0.0, 1.5)


@pytest.mark.parametrize("chi", [0.3, 0.7, 0.9, 0.998])
def test_radii_against_metric(chi):
    """ISCO = minimum of the circular-orbit energy, photon orbits = null circular orbits, horizon and
    ergosphere = zeros of 1/g_rr and g_tt, all from the metric components; and the photon orbits'
    λ = L/E, which must be the shell constants at the shell's ends (η = 0 there)."""
    h = 1e-30
    r_h = kerr.horizon_radius(chi)
    for pro in (True, False):
        norm = lambda r: circular_orbit(chi, r, pro)[1]  # noqa: E731
        lo = 1.00001 * r_h if pro else 1.2
        r_ph = brentq(norm, lo, 3.0, xtol=1e-15)
        assert kerr.photon_orbit_radii(chi)[0 if pro else 1] == pytest.approx(r_ph, rel=1e-12)
        de = lambda r: circular_orbit(chi, r + 1j * h, pro)[2].imag / h  # noqa: E731  dE/dr, complex step
        r_isco = brentq(de, r_ph * (1 + 1e-6), 6.0, xtol=1e-14)
        assert kerr.isco_radius(chi, prograde=pro) == pytest.approx(r_isco, rel=1e-11)
        lam, eta = kerr.photon_shell_constants(chi, r_ph)
        assert lam == pytest.approx(circular_orbit(chi, r_ph, pro)[3], rel=1e-9)
        assert abs(eta) < 1e-9
    # negative control: the spin is resolved (the χ − 0.01 ISCO is far outside this tolerance)
    assert abs(kerr.isco_radius(chi - 0.01) - kerr.isco_radius(chi)) > 1e-4
    with np.errstate(divide="ignore"):
        assert abs(1 / metric(chi, r_h, 1.0)[1, 1]) < 1e-15 and 1 / metric(chi, 1.001 * r_h, 1.0)[1, 1] > 0
    for th in (0.2, 1.0, math.pi / 2):
        r_e = kerr.ergosphere_radius(chi, th)
        assert abs(metric(chi, r_e, th)[0, 0]) < 1e-14
        assert metric(chi, 1.001 * r_e, th)[0, 0] < 0 < metric(chi, 0.999 * r_e, th)[0, 0]


def test_literature_values():
    """Numbers typed from the literature, converted with r = r_M / 2, λ = λ_M / 2."""
    # BPT 1972 (as quoted widely): prograde ISCO at χ = 0.9 is 2.3209 M
    assert kerr.isco_radius(0.9) == pytest.approx(2.3209 / 2, abs=1e-4 / 2)
    # Thorne 1974: r_ms = 1.237 M for χ = 0.998
    assert kerr.isco_radius(0.998) == pytest.approx(1.2370 / 2, abs=1e-4 / 2)
    # negative control: χ = 0.9 is not χ = 0.998
    assert abs(kerr.isco_radius(0.9) - 1.2370 / 2) > 0.1
    # BPT 1972 eq. 2.18, typed independently: r_ph = 2M{1 + cos[(2/3) arccos(∓χ)]}
    for chi in (0.1, 0.5, 0.9, 0.998):
        pro, retro = kerr.photon_orbit_radii(chi)
        assert pro == pytest.approx(2 * (1 + math.cos(2 / 3 * math.acos(-chi))) / 2, rel=1e-14)
        assert retro == pytest.approx(2 * (1 + math.cos(2 / 3 * math.acos(chi))) / 2, rel=1e-14)
    # χ → 1 (BPT 1972, δ = 1 − χ): r₊ ≈ M(1 + √(2δ)), r_ph ≈ M(1 + 2√(2δ/3)), r_ms ≈ M(1 + (4δ)^{1/3});
    # retrograde r_ph → 4M, r_ms → 9M; the extremal photon orbits have b = L/E = 2M and −7M, the
    # prograde one approached like √δ (λ_M = 2.11 at δ = 0.002), hence the looser tolerance
    chi, dl = 0.998, 0.002
    assert kerr.horizon_radius(chi) == pytest.approx(M * (1 + math.sqrt(2 * dl)), abs=1e-4)
    pro, retro = kerr.photon_orbit_radii(chi)
    assert pro == pytest.approx(M * (1 + 2 * math.sqrt(2 * dl / 3)), abs=1e-3)
    assert kerr.isco_radius(chi) == pytest.approx(M * (1 + (4 * dl) ** (1 / 3)), abs=0.03)
    assert retro == pytest.approx(4 * M, abs=0.01) and kerr.isco_radius(chi, False) == pytest.approx(9 * M, abs=0.01)
    assert kerr.photon_shell_constants(chi, pro)[0] == pytest.approx(2 * M, abs=0.06)
    assert kerr.photon_shell_constants(chi, retro)[0] == pytest.approx(-7 * M, abs=0.02)
    # ergosphere: 2M on the equator for every spin, r₊ on the axis
    assert kerr.ergosphere_radius(chi, math.pi / 2) == pytest.approx(2 * M, abs=1e-15)
    assert kerr.ergosphere_radius(chi, 0.0) == pytest.approx(kerr.horizon_radius(chi), abs=1e-15)


@pytest.mark.parametrize("chi", [0.5, 0.9, 0.998])
def test_polar_photon_orbit_teo(chi):
    """Teo 2003: the polar orbit (λ = 0) has r = M + 2M√(1 − a²/3) cos[⅓ arccos((1 − a²)/(1 − a²/3)^{3/2})]
    (a = χ, M = 1); it is 1 + √2 for a = 1; it is the only shell orbit seen from the axis."""
    x = 1 - chi * chi / 3
    r_polar = M * (1 + 2 * math.sqrt(x) * math.cos(math.acos((1 - chi * chi) / x**1.5) / 3))
    assert abs(kerr.photon_shell_constants(chi, r_polar)[0]) < 1e-12
    lo, hi = kerr.photon_shell_range(chi, 0.0)
    assert lo == pytest.approx(r_polar, rel=1e-12) and hi == lo
    assert abs(kerr.photon_shell_constants(chi, 1.01 * r_polar)[0]) > 1e-3  # negative control
    assert abs(M * (1 + 2 * math.sqrt(2 / 3) * math.cos(math.acos(0.0) / 3)) - M * (1 + math.sqrt(2))) < 1e-15


@pytest.mark.parametrize("chi", [0.2, 0.9, 0.998])
def test_shell_constants_are_double_roots_of_carter_r(chi):
    """R(r) = R′(r) = 0 at the orbit (Carter's potential written here, R′ by complex step), η ≥ 0 in the
    shell, and Teo's M = 1 formulas converted (λ = λ_M/2, η = η_M/4)."""
    pro, retro = kerr.photon_orbit_radii(chi)
    r = np.linspace(pro, retro, 9)[1:-1]
    lam, eta = kerr.photon_shell_constants(chi, r)
    scale = r**4
    assert np.all(np.abs(carter_r(chi, r, lam, eta)) < 1e-12 * scale)
    h = 1e-30
    dr = carter_r(chi, r + 1j * h, lam, eta).imag / h
    assert np.all(np.abs(dr) < 1e-11 * r**3)
    assert np.all(eta > 0)
    lam_m, eta_m = teo_constants(chi, 2 * r)
    assert np.allclose(lam, lam_m / 2, rtol=1e-12) and np.allclose(eta, eta_m / 4, rtol=1e-12)
    # negative control: the constants of the orbit at r are not those of its neighbour 1e-3 further out
    assert np.all(np.abs(carter_r(chi, r + 1e-3 + 1j * h, lam, eta).imag / h) > 1e-6 * r**3)


# ---------------------------------------------------------------------------------------------
# the observer frame and the shadow's edge


@pytest.mark.parametrize("r,th", [(30.0, 17 * DEG), (3.0, 1.0), (0.8, math.pi / 2), (0.75, 2.5)])
def test_zamo_tetrad_against_metric(r, th):
    """Orthonormal in the metric written here, e_(t) with L_z = 0 and future-pointing, the triad along
    ∂_r, ∂_θ, ∂_φ; r = 0.8, 0.75 lie inside the ergosphere (χ = 0.9: r₊ = 0.718)."""
    chi = 0.9
    e = kerr.zamo_tetrad(chi, r, th)
    g = metric(chi, r, th)
    assert np.allclose(e @ g @ e.T, np.diag([-1.0, 1, 1, 1]), rtol=0, atol=1e-12)
    assert abs((g @ e[0])[3]) < 1e-12 and e[0, 0] > 0
    assert np.allclose(e, zamo_from_metric(chi, r, th), rtol=1e-13, atol=1e-13)
    # photon directions: p_μ = (−1, ±√R/Δ, ±√Θ, λ), projected with the tetrad built here
    a = chi * M
    lam, eta = 0.3, 4.0
    dlt = r * r - 2 * M * r + a * a
    big_r = carter_r(chi, r, lam, eta)
    big_th = eta + a * a * math.cos(th) ** 2 - lam * lam / math.tan(th) ** 2
    assert big_r > 0 and big_th > 0
    for sr, st in ((1, 1), (-1, 1), (1, -1)):
        p = np.array([-1.0, sr * math.sqrt(big_r) / dlt, st * math.sqrt(big_th), lam])
        pa = zamo_from_metric(chi, r, th) @ p
        n = kerr.zamo_direction(chi, r, th, lam, eta, sr, st)
        assert np.allclose(n, pa[1:] / -pa[0], rtol=1e-12, atol=1e-14)
    # negative control: a frame dragged the wrong way is not orthonormal
    bad = e.copy()
    bad[0, 3] *= -1
    assert np.abs(bad @ g @ bad.T - np.diag([-1.0, 1, 1, 1])).max() > 1e-5  # ω ~ 2e-5 at r = 30


@pytest.mark.parametrize("v", [3.0, 10.0, 30.0, 400.0])
def test_schwarzschild_shadow_is_the_circle(v):
    """χ = 0: every point of the edge is ψ_c from the direction to the hole, sin ψ_c = (3√3/2)(1/v)√(1 − 1/v);
    a tiny spin stays next to it."""
    psi_c = math.asin(1.5 * math.sqrt(3) / v * math.sqrt(1 - 1 / v))
    for th, ph in ((0.0, 0.0), (1.0, 0.3), (math.pi / 2, 2.0), (math.pi, -1.0)):
        cc = kerr.critical_curve(0.0, v, th, n=33)
        d = kerr.sky_to_world(cc.alpha, cc.beta, th, ph)
        assert np.allclose(np.linalg.norm(d, axis=-1), 1, atol=1e-15)
        psi = np.arccos(np.clip(d @ -basis(th, ph)[0], -1, 1))
        assert np.abs(psi - psi_c).max() < 1e-12
        assert abs(math.asin(1.5 * math.sqrt(3) / (1.001 * v) * math.sqrt(1 - 1 / (1.001 * v))) - psi_c) > 1e-6
    for chi in (1e-4, 1e-8, 1e-13):  # a small spin moves the edge by O(χ/v), smoothly (no cancellation)
        for th in (0.0, 1.0, math.pi / 2):
            cc = kerr.critical_curve(chi, v, th, n=33)
            psi = np.arccos(np.clip(kerr.sky_to_world(cc.alpha, cc.beta, th) @ -basis(th, 0.0)[0], -1, 1))
            assert np.abs(psi - psi_c).max() < 2 * chi / v + 1e-13
            assert np.allclose(cc.lam**2 + cc.eta, 6.75, rtol=10 * chi, atol=1e-13)


@pytest.mark.parametrize("theta_deg", [90.0, 60.0])
def test_bardeen_distant_observer(theta_deg):
    """r_obs = 1e4, χ = 0.998: the edge is Bardeen's α = −λ/sin θ_o, β = ±√(η + a²cos²θ_o − λ²cot²θ_o)
    (Teo's constants in M = 1 units, here λ/2 and η/4, over r_obs), to 1e-4 of the shadow's size."""
    chi, r_obs, th = 0.998, 1e4, theta_deg * DEG
    cc = kerr.critical_curve(chi, r_obs, th, n=200)
    lam_m, eta_m = teo_constants(chi, 2 * cc.r)
    lam, eta = lam_m / 2, eta_m / 4
    a = chi * M
    alpha_b = -lam / math.sin(th) / r_obs
    beta_b = np.sign(cc.beta) * np.sqrt(np.maximum(eta + a * a * math.cos(th) ** 2 - (lam / math.tan(th)) ** 2, 0))
    beta_b /= r_obs
    size = 1.5 * math.sqrt(3) / r_obs
    assert np.abs(cc.alpha - alpha_b).max() < 1e-4 * size
    assert np.abs(cc.beta - beta_b).max() < 1e-4 * size
    assert np.all(np.abs(cc.lam - lam) < 1e-12 * np.abs(lam).max())
    back = kerr.world_to_sky(kerr.sky_to_world(cc.alpha, cc.beta, th, 0.7), th, 0.7)
    assert np.allclose(back, (cc.alpha, cc.beta), rtol=0, atol=1e-15)
    if theta_deg == 90.0:  # horizontal extent and displacement from the equatorial photon orbits (BPT)
        r_pro, r_ret = 1 + math.cos(2 / 3 * math.acos(-chi)), 1 + math.cos(2 / 3 * math.acos(chi))
        a_min, a_max = (-teo_constants(chi, 2 * r)[0] / 2 / r_obs for r in (r_pro, r_ret))
        assert cc.alpha.max() - cc.alpha.min() == pytest.approx(a_max - a_min, rel=1e-4)
        assert (cc.alpha.max() + cc.alpha.min()) / 2 == pytest.approx((a_max + a_min) / 2, rel=1e-4)
        assert (a_max + a_min) / 2 > 0.1 * size  # the displacement is real: ~0.6 of b_c/r_obs to +α
    # negative controls: the opposite sense of rotation (α → −α) and a Schwarzschild circle are far off
    assert np.abs(cc.alpha + alpha_b).max() > 0.1 * size
    assert np.abs(np.hypot(cc.alpha, cc.beta) - size).max() > 0.05 * size


def test_critical_curve_rejects_bad_observers():
    for args in ((0.5, 1.7, 1.0), (0.5, float("nan"), 1.0), (0.5, 30.0, -0.1), (0.5, 30.0, 4.0), (1.2, 30.0, 1.0)):
        with pytest.raises(InputError):
            kerr.critical_curve(*args)


# ---------------------------------------------------------------------------------------------
# the ray integrator


CAPTURE_CASES = [(chi, th) for chi in (0.5, 0.9, 0.998) for th in (17.0, 60.0, 90.0)] + [(0.0, 60.0), (0.9, 0.0)]


@pytest.mark.parametrize("chi,theta_deg", CAPTURE_CASES)
def test_rays_inside_the_edge_fall_in_outside_escape(chi, theta_deg):
    """r_obs = 30: directions of the critical curve moved 1e-3 rad towards the shadow's centre are
    captured, 1e-3 rad away escape (at 6 points: both ends β = 0, top, bottom, two sides)."""
    th, ph, n = theta_deg * DEG, 0.4, 24
    cc, d, c = curve_world(chi, 30.0, th, ph, n)
    x0 = 30.0 * basis(th, ph)[0]
    for i in (0, n // 4, n // 2, n - 1, n + n // 3, n + 2 * n // 3):
        inside = kerr.ray_ode(chi, x0, rotate_towards(d[i], c, 1e-3))
        outside = kerr.ray_ode(chi, x0, rotate_towards(d[i], c, -1e-3))
        assert (inside.status, outside.status) == ("horizon", "escape"), (i, cc.r[i])


def test_capture_negative_control_mirrored_edge():
    """The mirror image of the χ = 0.998 edge (the hole turning the other way) fails the same check."""
    chi, th, n = 0.998, math.pi / 2, 24
    cc = kerr.critical_curve(chi, 30.0, th, n=n)
    d = kerr.sky_to_world(-cc.alpha, cc.beta, th)
    c = d.mean(axis=0) / np.linalg.norm(d.mean(axis=0))
    x0 = 30.0 * basis(th, 0.0)[0]
    got = [(kerr.ray_ode(chi, x0, rotate_towards(d[i], c, 1e-3)).status,
            kerr.ray_ode(chi, x0, rotate_towards(d[i], c, -1e-3)).status) for i in (0, n - 1)]
    assert any(g != ("horizon", "escape") for g in got)


def _bl_reference(chi, p0, r0, th0, ph0, r_end, backward=True):
    """Second integrator: H = ½ g^{μν}p_μp_ν, g^{μν} by numerical inversion, ∂g^{μν} by complex steps,
    affine parameter (negative for a ray followed into the past), DOP853, stop at r = r_end."""
    h = 1e-30

    def rhs(_lam, y):
        r, th, p = y[1], y[2], y[4:]
        gi = np.linalg.inv(metric(chi, r, th))
        dgr = np.linalg.inv(metric(chi, r + 1j * h, th)).imag / h
        dgt = np.linalg.inv(metric(chi, r, th + 1j * h)).imag / h
        return np.concatenate([gi @ p, [0.0, -0.5 * p @ dgr @ p, -0.5 * p @ dgt @ p, 0.0]])

    def out(_lam, y):
        return y[1] - r_end

    out.terminal = True
    span = (0.0, -1e4 if backward else 1e4)
    sol = solve_ivp(rhs, span, np.concatenate([[0.0, r0, th0, ph0], p0]), method="DOP853",
                    rtol=1e-12, atol=1e-12, events=out)
    assert sol.status == 1
    return sol.y_events[0][0]


def test_ray_matches_an_independent_integrator():
    """χ = 0.9, observer at r = 30, θ = 60°: a ray 0.02 rad outside the prograde end of the edge swings
    round the hole; at r = 60 its t, θ, φ and p_μ agree with the plain Boyer–Lindquist integration."""
    chi, th, ph = 0.9, 60 * DEG, 0.4
    cc, d, c = curve_world(chi, 30.0, th, ph, 16)
    x0 = 30.0 * basis(th, ph)[0]
    direction = rotate_towards(d[0], c, -0.02)
    ray = kerr.ray_ode(chi, x0, direction, r_max=60.0)
    assert ray.escaped and ray.coords[-1, 1] == pytest.approx(60.0, rel=1e-12)
    p0, r0, th0, ph0 = photon_covector(chi, x0, direction)
    assert np.allclose(ray.momentum[0], p0, rtol=1e-13, atol=1e-13)  # the starting momentum
    ref = _bl_reference(chi, p0, r0, th0, ph0, 60.0)
    t_end, _, th_end, ph_end = ray.coords[-1]
    swing = np.angle(np.exp(1j * (ref[3] - ph0)))
    assert abs(swing) > 1.0  # a real deflection
    assert t_end == pytest.approx(ref[0], rel=1e-9)
    assert th_end == pytest.approx(ref[2], abs=1e-9)
    assert abs(np.angle(np.exp(1j * (ph_end - ref[3])))) < 1e-9
    assert np.allclose(ray.momentum[-1], ref[4:], rtol=1e-8, atol=1e-9)
    # negative control: a spin 1e-4 different is resolved
    other = kerr.ray_ode(chi + 1e-4, x0, direction, r_max=60.0)
    assert abs(np.angle(np.exp(1j * (other.coords[-1, 3] - ref[3])))) > 1e-6


def test_invariants_along_rays_and_through_the_axis():
    """E, L_z, Carter Q and H = 0 along a winding ray and along a ray that crosses the polar axis
    (L_z = 0), from the metric written here, to 1e-9; the axis crossing itself is smooth: rays with
    d_φ = ±1e-9 end 1e-9·r from the one with d_φ = 0, and a ray started on the axis matches its neighbour."""
    chi, th, ph = 0.9, 17 * DEG, 0.4
    cc, d, c = curve_world(chi, 30.0, th, ph, 16)
    x0 = 30.0 * basis(th, ph)[0]
    rh, thh, phh = basis(th, ph)
    winding = kerr.ray_ode(chi, x0, rotate_towards(d[5], c, -1e-4))
    over_pole = kerr.ray_ode(chi, x0, -0.9 * rh - math.sqrt(0.19) * thh)
    for ray in (winding, over_pole):
        assert ray.escaped
        inv = invariants(chi, ray.coords, ray.momentum)
        e0, l0, q0 = ray.E, ray.L, ray.Q
        assert inv[0, :3] == pytest.approx([e0, l0, q0], rel=1e-12, abs=1e-12)
        assert np.abs(inv[:, 0] - e0).max() < 1e-12
        assert np.abs(inv[:, 1] - l0).max() < 1e-9
        assert np.abs(inv[:, 2] - q0).max() < 1e-9 * max(1.0, q0)
        assert np.abs(inv[:, 3]).max() < 1e-9 * e0 * e0
    pos = winding.positions  # a real winding: about two turns next to the shell
    swept = np.sum(np.arctan2(np.linalg.norm(np.cross(pos[:-1], pos[1:]), axis=1),
                              np.einsum("ij,ij->i", pos[:-1], pos[1:])))
    assert swept > 3 * math.pi and winding.coords[:, 1].min() < 1.05 * cc.r[5]
    assert abs(over_pole.L) < 1e-15  # d_φ = 0 up to rounding
    # it does cross the axis: φ jumps by about π (plus frame dragging) between two steps
    jumps = np.abs(np.angle(np.exp(1j * np.diff(over_pole.coords[:, 3]))))
    assert jumps.max() > 2.5 and over_pole.coords[:, 2].min() < 0.1
    for eps in (1e-9, -1e-9):
        near = kerr.ray_ode(chi, x0, -0.9 * rh - math.sqrt(0.19) * thh + eps * phh)
        assert np.linalg.norm(near.x_end - over_pole.x_end) < 1e-6 * np.linalg.norm(over_pole.x_end)
    far = kerr.ray_ode(chi, x0, -0.9 * rh - math.sqrt(0.19) * thh + 1e-3 * phh)  # negative control
    assert np.linalg.norm(far.x_end - over_pole.x_end) > 1e-4 * np.linalg.norm(over_pole.x_end)
    direction = np.array([0.3, -0.2, -0.9])
    on_axis = kerr.ray_ode(chi, [0.0, 0.0, 20.0], direction, r_max=100.0)
    beside = kerr.ray_ode(chi, [1e-10, 0.0, 20.0], direction, r_max=100.0)
    assert on_axis.escaped and np.linalg.norm(on_axis.x_end - beside.x_end) < 1e-7


def test_schwarzschild_rays_match_the_exact_solver():
    """χ = 0: a ray launched at ψ from the direction to the hole (static viewer at v = 30) reaches
    p = 400 at the angle φ, length and time that bhraster.physics.solve_rays gives for that ψ."""
    from bhraster.physics import solve_rays

    v = 30.0
    psi_c = math.asin(1.5 * math.sqrt(3) / v * math.sqrt(1 - 1 / v))
    x0 = np.array([v, 0.0, 0.0])
    for psi in (0.3, psi_c + 2e-3):
        direction = np.array([-math.cos(psi), math.sin(psi) * 0.6, math.sin(psi) * 0.8])
        ray = kerr.ray_ode(0.0, x0, direction, r_max=400.0)
        assert ray.escaped
        pos = ray.positions
        swept = np.sum(np.arctan2(np.linalg.norm(np.cross(pos[:-1], pos[1:]), axis=1),
                                  np.einsum("ij,ij->i", pos[:-1], pos[1:])))
        k = int(swept // math.pi)
        phi = swept - k * math.pi if k % 2 == 0 else (k + 1) * math.pi - swept
        sol = solve_rays(400.0, phi, v, k)
        assert float(sol.psi) == pytest.approx(psi, abs=1e-9)
        assert float(sol.length) == pytest.approx(ray.affine[-1] * ray.E, rel=1e-8)
        assert float(sol.time) == pytest.approx(-ray.coords[-1, 0], rel=1e-8)
        if psi < 0.1:
            assert k >= 1  # near the edge the ray winds past the far side
        # negative control: the ray of the neighbouring ψ is resolved
        assert abs(float(solve_rays(400.0, phi + 1e-6, v, k).psi) - psi) > 1e-9


def test_forward_rays_and_stopping():
    """backward=False launches the photon along d0 (p^(a) = (1, d0), checked with the tetrad built here);
    radially in from the equator it is captured, stopping on r₊(1 + 1e-6); outwards it escapes; a short
    length_max leaves it undecided."""
    chi = 0.998
    x0 = np.array([0.0, 5.0, 0.0])
    inward = kerr.ray_ode(chi, x0, -x0, backward=False)
    assert np.allclose(inward.momentum[0], photon_covector(chi, x0, -x0, backward=False)[0], rtol=1e-13, atol=1e-13)
    assert inward.captured
    assert inward.coords[-1, 1] == pytest.approx(kerr.horizon_radius(chi) * (1 + 1e-6), rel=1e-12)
    assert inward.coords[-1, 0] > 0  # future-directed: coordinate time grows
    outward = kerr.ray_ode(chi, x0, x0, backward=False, r_max=50.0)
    assert outward.escaped and outward.coords[-1, 1] == pytest.approx(50.0, rel=1e-12)
    assert kerr.ray_ode(chi, x0, -x0, backward=False, length_max=1.0).status == "undecided"
    with pytest.raises(InputError):
        kerr.ray_ode(chi, [0.0, 0.0, 0.5], [1.0, 0.0, 0.0])  # inside the horizon
    with pytest.raises(InputError):
        kerr.ray_ode(chi, x0, [0.0, 0.0, 0.0])


# ---------------------------------------------------------------- matter: velocities and the thin disc
@pytest.mark.parametrize("chi", [0.5, 0.9, 0.998])
def test_keplerian_flow_speed_is_bardeen_press_teukolsky(chi):
    """zamo_beta of the Kerr Keplerian flow against the closed form of the ZAMO-measured speed of a
    prograde circular orbit, v = √M (r² − 2a√(Mr) + a²) / (√Δ (r^{3/2} + a√M)) (BPT 1972, eq. 3.11)."""
    from bhraster.scene.motion import keplerian_flow

    M, a = kerr.M, chi * kerr.M
    r = np.linspace(kerr.isco_radius(chi), 20.0, 9)
    P = np.stack([r * np.cos(1.0), r * np.sin(1.0), np.zeros_like(r)], axis=1)
    v = keplerian_flow(1, spin=chi).bind(P).beta_at(P)
    dl = r * r - 2 * M * r + a * a
    speed = math.sqrt(M) * (r * r - 2 * a * np.sqrt(M * r) + a * a) / (np.sqrt(dl) * (r ** 1.5 + a * math.sqrt(M)))
    assert np.allclose(np.linalg.norm(v, axis=1), speed, rtol=1e-12)
    assert np.allclose(np.sum(v * P, axis=1), 0.0, atol=1e-12)  # tangential
    assert np.all(np.cross(P, v)[:, 2] > 0)  # prograde
    # negative control: the Schwarzschild flow (Ω = √(M/r³), static observer) misses the closed form
    schw = keplerian_flow(1).bind(P[-3:]).beta_at(P[-3:])
    assert np.all(np.abs(np.linalg.norm(schw, axis=1) / speed[-3:] - 1.0) > 1e-3)


def test_zamo_beta_is_the_static_observers_at_zero_spin():
    from bhraster.scene.motion import static_beta

    rng = np.random.default_rng(5)
    P = rng.normal(size=(20, 3)) * 5.0
    P = P[np.linalg.norm(P, axis=1) > 1.5]
    u = rng.normal(size=P.shape) * 0.05
    assert np.allclose(kerr.zamo_beta(0.0, P, u), static_beta(P, u), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("chi", [0.5, 0.9])
def test_kerr_page_thorne_flux_matches_its_integral(chi):
    """The closed form of assets.disc.page_thorne_flux against Page & Thorne's integral
    F = −Ω′ / (4π √(−g) (E − ΩL)²) ∫ (E − ΩL) L′ dr from the ISCO, with E, L, Ω of prograde circular
    orbits (BPT 1972 eqs. 2.12–2.13) and √(−g) = r on the equator (M = 1/2)."""
    from scipy.integrate import quad

    from bhraster.assets.disc import page_thorne_flux

    M, a = kerr.M, chi * kerr.M
    om = lambda r: math.sqrt(M) / (r ** 1.5 + a * math.sqrt(M))  # noqa: E731
    den = lambda r: r ** 0.75 * math.sqrt(r ** 1.5 - 3 * M * math.sqrt(r) + 2 * a * math.sqrt(M))  # noqa: E731
    en = lambda r: (r ** 1.5 - 2 * M * math.sqrt(r) + a * math.sqrt(M)) / den(r)  # noqa: E731
    ll = lambda r: math.sqrt(M) * (r * r - 2 * a * math.sqrt(M * r) + a * a) / den(r)  # noqa: E731
    dd = lambda f, r, h=1e-6: (f(r + h) - f(r - h)) / (2 * h)  # noqa: E731
    r_in = kerr.isco_radius(chi)
    for r in (1.05 * r_in, 2.0 * r_in, 5.0, 12.0):
        integ = quad(lambda s: (en(s) - om(s) * ll(s)) * dd(ll, s), r_in, r)[0]
        f = -dd(om, r) / (en(r) - om(r) * ll(r)) ** 2 * integ / (4 * math.pi * r)
        assert page_thorne_flux(r, spin=chi) == pytest.approx(f, rel=1e-6)
    assert page_thorne_flux(0.99 * r_in, spin=chi) == 0.0
    # the χ → 0 limit is the Schwarzschild closed form (a separate formula)
    rr = np.linspace(3.01, 40.0, 50)
    assert np.allclose(page_thorne_flux(rr, spin=1e-9), page_thorne_flux(rr), rtol=1e-7)
