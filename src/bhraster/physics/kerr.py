"""Physics of a spinning (Kerr) black hole: radii, the photon shell, the shadow's edge and a reference
null-geodesic integrator.

Units and frames (docs/conventions.md): lengths in Schwarzschild radii of the mass, a = 2GM/c² = 1,
so the mass is M = 1/2 and the Kerr length parameter (angular momentum per unit mass) is
a_K = χ M = χ/2 for the dimensionless spin χ = J/M², 0 ≤ χ ≤ 0.998 (Thorne's limit).  The spin axis
is the world +z axis and the hole turns counter-clockwise seen from +z.  Boyer–Lindquist coordinates
(t, r, θ, φ) are mapped to world axes like spherical coordinates: x = r sin θ cos φ, y = r sin θ sin φ,
z = r cos θ (θ from +z, φ from +x towards +y).  The horizon is r₊ = (1 + √(1 − χ²))/2.

Literature formulas are usually written with M = 1; a radius r_M in those units is r_M / 2 here, an
impact parameter λ_M is λ_M / 2, and Carter's constant η_M (a length squared) is η_M / 4.  The formulas
below are written for a general M and evaluated with M = 1/2, which does the conversion.

Observer frame.  Directions at a point are taken in the frame of the zero-angular-momentum observer
(ZAMO, Bardeen's "locally non-rotating frame", Bardeen, Press & Teukolsky 1972), with the
metric written as ds² = −e^{2ν}dt² + e^{2ψ}(dφ − ω dt)² + e^{2μ₁}dr² + e^{2μ₂}dθ² and

    e_(t) = e^{−ν}(∂_t + ω ∂_φ),  e_(r) = e^{−μ₁}∂_r,  e_(θ) = e^{−μ₂}∂_θ,  e_(φ) = e^{−ψ}∂_φ,
    e^{2ν} = ΣΔ/A,  e^{2ψ} = A sin²θ/Σ,  e^{2μ₁} = Σ/Δ,  e^{2μ₂} = Σ,  ω = 2M a_K r/A,
    Σ = r² + a_K² cos²θ,  Δ = r² − 2Mr + a_K²,  A = (r² + a_K²)² − a_K² Δ sin²θ.

The spatial triad (e_(r), e_(θ), e_(φ)) is identified with the world unit vectors (r̂, θ̂, φ̂) of the
point (r̂ outward, θ̂ towards −z on the upper hemisphere, φ̂ = ẑ × r̂ / |ẑ × r̂|), as the static frame is
in the Schwarzschild renderer; for χ = 0 the ZAMO is the static observer.

Celestial angles (α, β) of a direction d seen by a ZAMO observer at (r_o, θ_o, φ_o):

    d = cos β cos α (−r̂) + cos β sin α φ̂ + sin β (−θ̂),

i.e. β is the elevation above the observer's "equator" (positive towards the projected spin axis,
−θ̂), α the azimuth from the direction to the hole's centre −r̂, positive towards +φ̂.  Looking at the
hole with the spin axis up, +α is to the observer's right.  For a photon reaching the observer with
momentum p, d = −p̂ (the image lies opposite to the propagation direction), so α = atan2(−p^(φ), p^(r))
and β = asin(p^(θ)/p^(t)): α is along the *photon momentum's* −φ̂ component.  Far from the hole this is
Bardeen's (1973) convention, α ≈ −λ/(r_o sin θ_o), β ≈ ±√(η + a_K² cos²θ_o − λ² cot²θ_o)/r_o, and the
flattened side of a fast hole's shadow (prograde photons, λ > 0) is at α < 0.

Photon constants: E = −p_t, L = p_φ (L_z), Carter's Q = p_θ² + cos²θ (L²/sin²θ − a_K² E²);
λ = L/E, η = Q/E².  Sources: Bardeen, Press & Teukolsky 1972 (ApJ 178, 347) for the ZAMO frame, the
ISCO and the equatorial photon orbits; Bardeen 1973 ("Timelike and null geodesics in the Kerr metric")
for the distant observer's shadow; Teo 2003 ("Spherical photon orbits around a Kerr black hole",
Gen. Rel. Grav. 35, 1909) for the photon shell; Gralla & Lupsasca 2020 (PRD 101, 044031) for the
shell's range at an inclination; Carter 1968 for the separated Hamilton–Jacobi equation; Mino 2003
for the Mino time used in `ray_ode`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..errors import InputError

M = 0.5  # the mass in these units (2GM/c² = 1)
CHI_MAX = 0.998  # Thorne's (1974) limit on the spin of an accreting hole
HORIZON_MARGIN = 1e-6  # ray_ode stops at r < r₊ (1 + HORIZON_MARGIN)

__all__ = [
    "M", "CHI_MAX", "check_spin", "horizon_radius", "ergosphere_radius", "isco_radius",
    "photon_orbit_radii", "photon_shell_constants", "photon_shell_range", "zamo_tetrad",
    "zamo_direction", "zamo_beta", "keplerian_omega", "CriticalCurve", "critical_curve", "sky_to_world",
    "world_to_sky", "spherical_basis", "KerrRay", "ray_ode",
]


# ----------------------------------------------------------------------------------------------
# spin and radii


def check_spin(chi, what: str = "spin chi") -> float:
    """The dimensionless spin χ = J/M² as a float, or bhraster.errors.InputError (one line naming it
    `what`).

    Valid: finite and 0 ≤ χ ≤ 0.998 (Thorne 1974's limit; χ = 1, the extremal hole, is excluded, where
    the prograde photon orbit and ISCO meet the horizon).  Negative spins are not accepted: a hole
    turning the other way is the same hole seen with φ → −φ (mirror the scene in y).
    """
    try:
        c = float(chi)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number, got {chi!r}") from None
    if not (math.isfinite(c) and 0.0 <= c <= CHI_MAX):
        raise InputError(f"{what} must be in [0, {CHI_MAX}] (dimensionless J/M²), got {chi!r}")
    return c


def horizon_radius(chi) -> float:
    """Boyer–Lindquist radius of the event horizon, r₊ = M + √(M² − a_K²) = (1 + √(1 − χ²))/2.

    χ: spin (0 … 0.998).  Units a = 2GM/c² = 1: r₊ = 1 for χ = 0, → 1/2 for χ → 1.  The outer root
    of Δ = r² − 2Mr + a_K² (Boyer & Lindquist 1967; Bardeen, Press & Teukolsky 1972).
    """
    chi = check_spin(chi)
    return 0.5 * (1.0 + math.sqrt((1.0 - chi) * (1.0 + chi)))


def ergosphere_radius(chi, theta):
    """Boyer–Lindquist radius of the ergosphere's outer boundary (static limit) at polar angle θ.

    χ: spin; θ: radians from +z (scalar or array).  r_E = M + √(M² − a_K² cos²θ) = (1 + √(1 − χ² cos²θ))/2,
    where g_tt = 0 (no static observer inside): 1 on the equator for every spin, r₊ on the axis
    (Misner, Thorne & Wheeler 1973, ch. 33).
    """
    chi = check_spin(chi)
    c = np.cos(np.asarray(theta, dtype=np.float64))
    r = 0.5 * (1.0 + np.sqrt(1.0 - (chi * c) ** 2))
    return float(r) if np.ndim(r) == 0 else r


def isco_radius(chi, prograde=True) -> float:
    """Boyer–Lindquist radius of the innermost stable circular (equatorial, timelike) orbit.

    χ: spin; prograde: orbit turning with the hole (True) or against it.  Bardeen, Press & Teukolsky
    1972 eq. 2.21, with M = 1: Z₁ = 1 + (1 − χ²)^{1/3}[(1 + χ)^{1/3} + (1 − χ)^{1/3}], Z₂ = √(3χ² + Z₁²),
    r_M = 3 + Z₂ ∓ √((3 − Z₁)(3 + Z₁ + 2Z₂)); here r = r_M / 2 (3 for χ = 0; 1.16044 prograde at χ = 0.9).
    """
    chi = check_spin(chi)
    z1 = 1.0 + np.cbrt(1.0 - chi * chi) * (np.cbrt(1.0 + chi) + np.cbrt(1.0 - chi))
    z2 = math.sqrt(3.0 * chi * chi + z1 * z1)
    root = math.sqrt(max((3.0 - z1) * (3.0 + z1 + 2.0 * z2), 0.0))
    r_m = 3.0 + z2 - root if prograde else 3.0 + z2 + root
    return 0.5 * r_m


def photon_orbit_radii(chi) -> tuple[float, float]:
    """Boyer–Lindquist radii (prograde, retrograde) of the circular photon orbits in the equatorial plane.

    χ: spin.  Bardeen, Press & Teukolsky 1972 eq. 2.18: r_M = 2{1 + cos[(2/3) arccos(∓χ)]} (M = 1), so
    here r = 1 + cos[(2/3) arccos(∓χ)]: 1.5 for χ = 0; → 1/2 and 2 for χ → 1.  They bound the photon
    shell: spherical photon orbits exist for r_pro ≤ r ≤ r_retro (Teo 2003).
    """
    chi = check_spin(chi)
    pro = 1.0 + math.cos(2.0 / 3.0 * math.acos(-chi))
    retro = 1.0 + math.cos(2.0 / 3.0 * math.acos(chi))
    return pro, retro


# ----------------------------------------------------------------------------------------------
# the photon shell


def photon_shell_constants(chi, r):
    """(λ, η) = (L/E, Q/E²) of the spherical photon orbit at Boyer–Lindquist radius r.

    χ: spin, 0 < χ ≤ 0.998 (at χ = 0 the shell collapses to r = 3/2, where every λ² + η = 27/4 is
    allowed, so λ(r) is not defined); r: scalar or array, in r_pro ≤ r ≤ r_retro (photon_orbit_radii)
    for a physical orbit (η ≥ 0).  Units: λ in a = 2GM/c², η in a².  Teo 2003, for any M:
        λ = −(r³ − 3Mr² + a_K² r + a_K² M) / (a_K (r − M)),
        η = −r³ (r³ − 6Mr² + 9M² r − 4a_K² M) / (a_K² (r − M)²),
    the double roots R(r) = R′(r) = 0 of the radial potential R = (r² + a_K² − a_K λ)² − Δ[η + (λ − a_K)²],
    evaluated in the cancellation-free form of _shell_from_xi with ξ = (r − 3M)/a_K.
    """
    chi = check_spin(chi)
    if chi == 0.0:
        raise InputError("photon_shell_constants needs chi > 0 (at chi = 0 the shell is r = 1.5 with "
                         "lambda^2 + eta = 27/4)")
    r = np.asarray(r, dtype=np.float64)
    lam, eta = _shell_lam_eta(chi, r, (r - 3.0 * M) / (chi * M))
    if lam.ndim == 0:
        return float(lam), float(eta)
    return lam, eta


def _shell_lam_eta(chi, r, xi):
    """Teo's (λ, η) written with ξ = (r − 3M)/a_K (so r³ − 6Mr² + 9M²r = r a_K² ξ² exactly):
    λ = −(r² ξ + a_K (r + M))/(r − M), η = r³ (4M − r ξ²)/(r − M)²; no cancellation for a small spin,
    and at χ = 0 (r = 3M) the Schwarzschild shell λ = −(9M/2) ξ, λ² + η = 27M²."""
    ak = chi * M
    lam = -(r * r * xi + ak * (r + M)) / (r - M)
    eta = r**3 * (4.0 * M - r * xi * xi) / (r - M) ** 2
    return lam, eta


def _shell_from_xi(chi, xi):
    """Radius r = 3M + a_K ξ and (λ, η) of the shell orbit labelled ξ (arrays; valid at χ = 0)."""
    xi = np.asarray(xi, dtype=np.float64)
    r = 3.0 * M + chi * M * xi
    lam, eta = _shell_lam_eta(chi, r, xi)
    return r, lam, eta


def _xi_photon_orbits(chi):
    """ξ = (r − 3M)/a_K of the prograde and retrograde equatorial photon orbits (BPT 1972 eq. 2.18):
    r − 3M = 2M[cos(π/3 ± δ) − ½] = ∓4M sin(π/3 ± δ/2) sin(δ/2), δ = (2/3) asin χ, free of cancellation;
    ∓2/√3 at χ = 0."""
    if chi == 0.0:
        return -2.0 / math.sqrt(3.0), 2.0 / math.sqrt(3.0)
    dl = 2.0 / 3.0 * math.asin(chi)
    ak = chi * M
    pro = -4.0 * M * math.sin(math.pi / 3.0 + dl / 2.0) * math.sin(dl / 2.0) / ak
    retro = 4.0 * M * math.sin(math.pi / 3.0 - dl / 2.0) * math.sin(dl / 2.0) / ak
    return pro, retro


def _xi_range(chi, theta_obs):
    """(ξ_lo, ξ_hi, ξ_polar): the shell orbits reaching θ_obs (Θ(θ_obs) ≥ 0) and the polar orbit λ = 0."""
    from scipy.optimize import brentq

    lo, hi = _xi_photon_orbits(chi)
    s, c = math.sin(theta_obs), math.cos(theta_obs)
    ak = chi * M

    def lam(x):
        return float(_shell_from_xi(chi, x)[1])

    def g(x):  # sin²θ_o Θ(θ_o), Θ = η + a_K² cos²θ − λ² cot²θ
        _, lm, et = _shell_from_xi(chi, x)
        return float(s * s * (et + ak * ak * c * c) - lm * lm * c * c)

    x0 = brentq(lam, lo, hi, xtol=1e-15, rtol=1e-15)
    if abs(s) < 1e-8:
        return x0, x0, x0
    x_lo = lo if g(lo) >= 0.0 else brentq(g, lo, x0, xtol=1e-15, rtol=1e-15)
    x_hi = hi if g(hi) >= 0.0 else brentq(g, x0, hi, xtol=1e-15, rtol=1e-15)
    return x_lo, x_hi, x0


def photon_shell_range(chi, theta_obs) -> tuple[float, float]:
    """The range [r_lo, r_hi] of spherical photon orbits that reach the polar angle θ_obs.

    χ: spin; θ_obs: radians from +z.  An orbit of radius r oscillates in θ where Θ(θ) = η + a_K² cos²θ
    − λ² cot²θ ≥ 0, so an observer at θ_obs sees (on the shadow's edge) the orbits with Θ(θ_obs) ≥ 0:
    an interval around the polar orbit λ = 0, the whole shell [r_pro, r_retro] on the equator, the one
    orbit λ = 0 on the axis (Gralla & Lupsasca 2020; Teo 2003).  Units a = 1.  χ = 0: (1.5, 1.5).
    """
    chi = check_spin(chi)
    x_lo, x_hi, _ = _xi_range(chi, float(theta_obs))
    return 3.0 * M + chi * M * x_lo, 3.0 * M + chi * M * x_hi


# ----------------------------------------------------------------------------------------------
# the ZAMO frame


def _kerr_scalars(ak, r, theta):
    """Σ, Δ, A, e^ν, e^ψ, e^{μ₁}, e^{μ₂}, ω of the Boyer–Lindquist metric at (r, θ) (numpy, any shape)."""
    s, c = np.sin(theta), np.cos(theta)
    sig = r * r + ak * ak * c * c
    dlt = r * r - 2.0 * M * r + ak * ak
    a_ = (r * r + ak * ak) ** 2 - ak * ak * dlt * s * s
    e_nu = np.sqrt(sig * dlt / a_)
    e_psi = np.sqrt(a_ / sig) * s
    e_mu1 = np.sqrt(sig / dlt)
    e_mu2 = np.sqrt(sig)
    omega = 2.0 * M * ak * r / a_
    return sig, dlt, a_, e_nu, e_psi, e_mu1, e_mu2, omega


def zamo_tetrad(chi, r, theta) -> np.ndarray:
    """The ZAMO orthonormal tetrad e_(a)^μ at Boyer–Lindquist (r, θ): a 4×4 array, row a = (t, r, θ, φ)
    of the frame vector, column μ = (t, r, θ, φ) of its coordinate component.

    χ: spin; r > r₊; 0 < θ < π (e_(φ) is singular on the axis).  Bardeen, Press & Teukolsky 1972:
    e_(t) = e^{−ν}(∂_t + ω∂_φ) (the observer with L_z = 0, dragged at angular velocity ω),
    e_(r) = e^{−μ₁}∂_r, e_(θ) = e^{−μ₂}∂_θ, e_(φ) = e^{−ψ}∂_φ (see the module docstring).
    """
    chi = check_spin(chi)
    _, _, _, e_nu, e_psi, e_mu1, e_mu2, omega = _kerr_scalars(chi * M, float(r), float(theta))
    e = np.zeros((4, 4))
    e[0, 0], e[0, 3] = 1.0 / e_nu, omega / e_nu
    e[1, 1] = 1.0 / e_mu1
    e[2, 2] = 1.0 / e_mu2
    e[3, 3] = 1.0 / e_psi
    return e


def zamo_direction(chi, r, theta, lam, eta, sign_r=1.0, sign_theta=1.0):
    """Unit propagation direction (n_r, n_θ, n_φ) in the ZAMO frame at (r, θ) of a photon (λ, η).

    χ: spin; r, θ: Boyer–Lindquist; λ = L/E, η = Q/E² (units a, a²), arrays broadcast; sign_r,
    sign_theta: signs of p_r, p_θ.  Components p_(i) = p_μ e_(i)^μ over the ZAMO-measured energy
    p^(t) = −p_(t) = e^{−ν}(E − ωL) (Bardeen 1973, with E = 1): p_(r) = ±√R/√(ΣΔ),
    p_(θ) = ±√Θ/√Σ, p_(φ) = λ/e^ψ, R = (r² + a_K² − a_Kλ)² − Δ[η + (λ − a_K)²], Θ = η + a_K²cos²θ − λ²cot²θ
    (negative R or Θ, where the photon cannot be, are clipped to 0).
    """
    chi = check_spin(chi)
    ak = chi * M
    r = np.asarray(r, dtype=np.float64)
    theta = np.asarray(theta, dtype=np.float64)
    lam = np.asarray(lam, dtype=np.float64)
    eta = np.asarray(eta, dtype=np.float64)
    sig, dlt, _, e_nu, e_psi, _, _, omega = _kerr_scalars(ak, r, theta)
    e_loc = (1.0 - omega * lam) / e_nu
    big_r = (r * r + ak * ak - ak * lam) ** 2 - dlt * (eta + (lam - ak) ** 2)
    s, c = np.sin(theta), np.cos(theta)
    big_th = eta + ak * ak * c * c - lam * lam * (c / s) ** 2
    n_r = sign_r * np.sqrt(np.maximum(big_r, 0.0)) / np.sqrt(sig * dlt) / e_loc
    n_th = sign_theta * np.sqrt(np.maximum(big_th, 0.0)) / np.sqrt(sig) / e_loc
    n_ph = lam / e_psi / e_loc
    return n_r, n_th, n_ph


def zamo_beta(chi, P, u) -> np.ndarray:
    """3-velocity (units of c) measured by the ZAMO at world points P (N, 3) of matter moving there at
    coordinate velocity u = dP/dt (N, 3, world axes; Boyer–Lindquist t).

    χ: spin.  With u split on (r̂, θ̂, φ̂) as dr/dt, r dθ/dt, r sin θ dφ/dt (the world mapping of
    Boyer–Lindquist coordinates), the ZAMO measures v^(r) = e^{μ₁−ν} dr/dt, v^(θ) = e^{μ₂−ν} dθ/dt and
    v^(φ) = e^{ψ−ν} (dφ/dt − ω): proper length over its proper time, the frame dragging ω taken out.
    For χ = 0 this is the static observer's (scene.motion.static_beta).  On the axis v^(φ) is 0.
    """
    ak = check_spin(chi) * M
    P = np.asarray(P, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    r = np.linalg.norm(P, axis=-1)
    rho = np.hypot(P[..., 0], P[..., 1])
    theta = np.arctan2(rho, P[..., 2])
    phi = np.arctan2(P[..., 1], P[..., 0])
    r_hat, th_hat, ph_hat = spherical_basis(theta, phi)
    _, _, a_, e_nu, _, e_mu1, e_mu2, omega = _kerr_scalars(ak, r, theta)
    ur = np.sum(u * r_hat, axis=-1)
    ut = np.sum(u * th_hat, axis=-1)
    up = np.sum(u * ph_hat, axis=-1)
    sig = r * r + ak * ak * np.cos(theta) ** 2
    # e^{ψ} dφ/dt = √(A/Σ) sin θ dφ/dt = √(A/Σ) u_φ / r, and e^{ψ} ω with the same sin θ written as ρ/r
    v_ph = np.sqrt(a_ / sig) * (up - omega * rho) / r / e_nu
    v = (e_mu1 / e_nu * ur)[..., None] * r_hat + (e_mu2 / e_nu * ut / r)[..., None] * th_hat + v_ph[..., None] * ph_hat
    return v


def keplerian_omega(chi, r, direction=1) -> np.ndarray:
    """Coordinate angular velocity dφ/dt of the circular equatorial geodesic at Boyer–Lindquist radius r.

    χ: spin; r: radius (units a = 1, array); direction: +1 prograde (with the hole), −1 retrograde.
    Ω = ±√M / (r^{3/2} ± a_K √M) (Bardeen, Press & Teukolsky 1972 eq. 2.16); √(M/r³) for χ = 0.
    """
    ak = check_spin(chi) * M
    s = 1.0 if direction >= 0 else -1.0
    r = np.asarray(r, dtype=np.float64)
    return s * math.sqrt(M) / (r ** 1.5 + s * ak * math.sqrt(M))


# ----------------------------------------------------------------------------------------------
# the shadow's edge


class CriticalCurve(NamedTuple):
    """The shadow's edge: celestial angles and the photon-shell orbit behind each point.

    alpha, beta: radians (module docstring: β up towards the projected spin axis, α to the right,
    towards +φ̂); r: radius of the spherical photon orbit the ray approaches; lam, eta: its λ, η
    (units a, a²).  A closed loop of 2n points: the upper branch (β ≥ 0) for r increasing, then the
    lower branch (β ≤ 0) for r decreasing; the two ends (β = 0) appear in both branches.
    """

    alpha: np.ndarray
    beta: np.ndarray
    r: np.ndarray
    lam: np.ndarray
    eta: np.ndarray


def critical_curve(chi, r_obs, theta_obs, n=256) -> CriticalCurve:
    """The edge of the shadow seen by a ZAMO at Boyer–Lindquist (r_obs, θ_obs), as celestial angles.

    χ: spin; r_obs: radius (a = 1 units), beyond the retrograde photon orbit; θ_obs: inclination in
    radians from the spin axis (+z), 0 … π; n: points per branch.  The edge is where rays from the
    observer asymptote to the spherical photon orbits (Bardeen 1973; Teo 2003): for each shell radius
    r in photon_shell_range(χ, θ_obs) the constants (λ, η) give the arriving photon's direction in
    the observer's ZAMO frame (zamo_direction, p_r > 0, p_θ = ±√Θ), seen at α = atan2(−n_φ, n_r),
    β = asin(n_θ).  The orbits are labelled by ξ = (r − 3M)/a_K (which keeps λ, η free of cancellation
    for a small spin and tends to the Schwarzschild shell at χ = 0, where λ ∈ [−b_c sin θ_o, b_c sin θ_o],
    λ² + η = b_c² = 27/4) and sampled at ξ = ξ_lo + (ξ_hi − ξ_lo)(1 − cos t)/2, t uniform in [0, π], so
    that points stay dense at the ends, where β ∝ √(r − r_lo).  On the axis (sin θ_obs < 1e-8) the
    edge is a circle of the polar orbit λ = 0, sampled in position angle.
    Use sky_to_world to turn (α, β) into world directions.
    """
    chi = check_spin(chi)
    r_obs = float(r_obs)
    theta_obs = float(theta_obs)
    n = int(n)
    if n < 2:
        raise InputError(f"critical_curve needs n >= 2 points per branch, got {n}")
    if not (math.isfinite(theta_obs) and 0.0 <= theta_obs <= math.pi):
        raise InputError(f"observer inclination {theta_obs!r} rad is outside 0 <= theta <= pi")
    r_retro = photon_orbit_radii(chi)[1]
    if not (math.isfinite(r_obs) and r_obs > r_retro):
        raise InputError(f"observer radius {r_obs!r} must be finite and beyond the photon shell (r > {r_retro:.6g})")
    ak = chi * M
    t = np.linspace(0.0, math.pi, n)
    x_lo, x_hi, x0 = _xi_range(chi, theta_obs)
    if abs(math.sin(theta_obs)) < 1e-8:  # on the axis: the polar orbit only, a circle on the sky
        r0, _, eta0 = (float(v) for v in _shell_from_xi(chi, x0))
        sig, _, _, e_nu, _, _, _, _ = _kerr_scalars(ak, r_obs, 0.0)
        sin_rho = math.sqrt(eta0 + ak * ak) / math.sqrt(sig) * e_nu  # |p_(θ)|/p^(t), λ = 0
        rho = math.asin(min(sin_rho, 1.0))
        pa = np.concatenate([t, t + math.pi])  # position angle on the circle
        alpha = np.arctan2(math.sin(rho) * np.cos(pa), math.cos(rho))
        beta = np.arcsin(math.sin(rho) * np.sin(pa))
        return CriticalCurve(alpha, beta, np.full(2 * n, r0), np.zeros(2 * n), np.full(2 * n, eta0))
    r_s, lam, eta = _shell_from_xi(chi, x_lo + (x_hi - x_lo) * 0.5 * (1.0 - np.cos(t)))
    n_r, n_th, n_ph = zamo_direction(chi, r_obs, theta_obs, lam, eta, 1.0, 1.0)
    alpha = np.arctan2(-n_ph, n_r)
    beta = np.arctan2(n_th, np.hypot(n_r, n_ph))
    rev = slice(None, None, -1)
    return CriticalCurve(np.concatenate([alpha, alpha[rev]]), np.concatenate([beta, -beta[rev]]),
                         np.concatenate([r_s, r_s[rev]]), np.concatenate([lam, lam[rev]]),
                         np.concatenate([eta, eta[rev]]))


def spherical_basis(theta, phi) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World unit vectors (r̂, θ̂, φ̂) at polar angle θ (from +z) and azimuth φ (from +x towards +y).

    Radians; scalars or arrays (the vectors are on the last axis).  On the axis θ̂ and φ̂ are the
    limits at the given φ.  These are the world directions of the ZAMO triad e_(r), e_(θ), e_(φ).
    """
    theta = np.asarray(theta, dtype=np.float64)
    phi = np.asarray(phi, dtype=np.float64)
    st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
    r_hat = np.stack([st * cp, st * sp, ct], axis=-1)
    th_hat = np.stack([ct * cp, ct * sp, -st], axis=-1)
    ph_hat = np.stack([-sp, cp, np.zeros_like(sp * st)], axis=-1)
    return r_hat, th_hat, ph_hat


def sky_to_world(alpha, beta, theta_obs, phi_obs=0.0) -> np.ndarray:
    """World unit vectors of the sky directions (α, β) of an observer at polar angle θ_obs, azimuth φ_obs.

    α, β: celestial angles in radians (arrays broadcast), convention of the module docstring:
    d = cos β cos α (−r̂) + cos β sin α φ̂ − sin β θ̂, with (r̂, θ̂, φ̂) = spherical_basis(θ_obs, φ_obs), the
    observer's ZAMO triad identified with world directions.  Returns shape (..., 3).
    """
    r_hat, th_hat, ph_hat = spherical_basis(theta_obs, phi_obs)
    alpha = np.asarray(alpha, dtype=np.float64)[..., None]
    beta = np.asarray(beta, dtype=np.float64)[..., None]
    return np.cos(beta) * (np.cos(alpha) * -r_hat + np.sin(alpha) * ph_hat) - np.sin(beta) * th_hat


def world_to_sky(d, theta_obs, phi_obs=0.0) -> tuple[np.ndarray, np.ndarray]:
    """Celestial angles (α, β) in radians of world directions d (..., 3) at an observer (θ_obs, φ_obs).

    The inverse of sky_to_world: α = atan2(d·φ̂, −d·r̂), β = atan2(−d·θ̂, √((d·r̂)² + (d·φ̂)²)); d need
    not be normalised.
    """
    d = np.asarray(d, dtype=np.float64)
    r_hat, th_hat, ph_hat = spherical_basis(theta_obs, phi_obs)
    x, y, z = -(d @ r_hat), d @ ph_hat, -(d @ th_hat)
    return np.arctan2(y, x), np.arctan2(z, np.hypot(x, y))


# ----------------------------------------------------------------------------------------------
# the reference ray integrator


@dataclass(frozen=True)
class KerrRay:
    """A null geodesic followed by ray_ode, at the integrator's steps.

    status: "horizon" (reached r < r₊(1 + 1e-6)), "escape" (reached r > r_max), "crossing" (reached r_cross;
    see ray_ode) or "undecided"
    (length_max reached, e.g. a ray on the photon shell, or the integrator failed: see message).
    E, L, Q: energy −p_t, angular momentum p_φ and Carter constant of the physical photon, for the
    momentum normalised so that the ZAMO at the start measures energy 1 (λ = L/E, η = Q/E²).
    Per step (N rows, the last one exactly on the stopping radius): tau, the integration variable
    (dσ = dτ/(r² + a_K²)); sigma, Mino time (dλ = Σ dσ); affine, the affine parameter λ (same
    normalisation, increasing along the integration); coords, Boyer–Lindquist (t, r, θ, φ), t from
    0 at the start (negative for a backward ray), φ in (−π, π]; momentum, covariant p_μ of the
    physical (future-directed) photon; positions, world points.
    """

    status: str
    message: str
    E: float
    L: float
    Q: float
    sigma: np.ndarray
    tau: np.ndarray
    coords: np.ndarray
    momentum: np.ndarray
    positions: np.ndarray
    affine: np.ndarray

    @property
    def captured(self) -> bool:
        """True when the ray ended on the horizon."""
        return self.status == "horizon"

    @property
    def escaped(self) -> bool:
        """True when the ray reached r_max."""
        return self.status == "escape"

    @property
    def x_end(self) -> np.ndarray:
        """World position of the last point."""
        return self.positions[-1]


def ray_ode(chi, x0, d0, backward=True, r_max=None, rtol=1e-12, atol=1e-12, length_max=None,
            r_cross=None, crossing=1) -> KerrRay:
    """Follow a null geodesic of the Kerr metric from a world point in a ZAMO-frame direction (reference).

    χ: spin.  x0: world position (3,), Boyer–Lindquist r = |x0| > r₊(1 + 1e-6).  d0: world direction
    (3,), identified with the ZAMO triad at x0 (d0 = d_r r̂ + d_θ θ̂ + d_φ φ̂).  backward=True: d0 is where
    a camera at x0 looks, and the ray is the photon arriving from there, followed into its past
    (p^(a) = (1, −d0)); backward=False: the photon leaves x0 in direction d0 (p^(a) = (1, d0)).
    r_max: escape radius (default max(1000, 2|x0|)); rtol, atol: DOP853 tolerances; length_max: the
    longest path followed, in the time τ below (≈ affine length; default 10 r_max + 1000, some
    hundred turns on the photon shell), after which the ray is "undecided".  r_cross: stop instead at
    the crossing number `crossing` (1, 2, …) of the sphere r = r_cross, status "crossing".

    Physics: Carter's separated Hamiltonian H = ½ g^{μν} p_μ p_ν = [Δp_r² − P²/Δ + p_θ² + (L/sin θ −
    a_K E sin θ)²]/(2Σ), P = (r² + a_K²)E − a_K L, whose flow in Mino time σ (dλ = Σ dσ, Mino 2003)
    splits into a radial and an angular motion.  Radial: r′ = Δ p_r, stored as w = Δ p_r,
    w′ = ½ dR/dr + (w² − R) D′/(2D), R = P² − Δ[Q + (L − a_K E)²], D = (r² + a_K²)Δ: Hamilton's equation
    with the constraint H = 0 used (regular at the horizon), plus a term that vanishes on the null
    cone and makes J = (w² − R)/D (the radial part of 2ΣH over r² + a_K² ≈ Σ, i.e. about 2H, as in
    affine time) the exact invariant instead of w² − R, whose rounding error made far out (w ~ r²)
    would otherwise reach the periapsis undiminished (measured: H off by 1e-7 there at rtol 1e-12
    without the term, 1e-12 with it; near the horizon the term is rounding over D, harmless down to
    the 1e-6 margin).  Angular, regular on the polar axis: the unit vector m̂ of the point,
    with the frame-dragging rotation about z taken out (φ = φ_m + φ_d, φ_d′ = a_K(2MrE − a_K L)/Δ),
    moves like a spherical pendulum, m″ = F − (F·m)m − |m′|²m with F = a_K²E² m_z ẑ, whose energy is
    ½(Q + L²) and whose angular momentum about z is L (this is exactly θ′ = p_θ, φ_m′ = L/sin²θ; the
    Cartesian form has no 1/sin θ, so rays through or next to the axis are integrated like any other).
    t′ = (r² + a_K²)P/Δ + a_K(L − a_K E sin²θ).  The system is integrated in τ, dσ = dτ/(r² + a_K²)
    (a smooth positive rescaling, so still regular on the axis; dτ ≈ dλ everywhere, which keeps the
    steps even far from the hole, where Mino time races).  E is a parameter (t is cyclic); L and Q
    are carried by the pendulum and H by w, so their constancy along the path measures the
    integration error.  scipy's solve_ivp DOP853 with events on r = r₊(1 + 1e-6) (falling) and
    r = r_max (rising); the end state is then integrated exactly to the event (a last short solve and
    a Newton correction on r), not read from the dense-output interpolant.
    """
    from scipy.integrate import solve_ivp

    chi = check_spin(chi)
    ak = chi * M
    x0 = np.asarray(x0, dtype=np.float64).reshape(3)
    d0 = np.asarray(d0, dtype=np.float64).reshape(3)
    r0 = float(np.linalg.norm(x0))
    r_stop = horizon_radius(chi) * (1.0 + HORIZON_MARGIN)
    if not (np.all(np.isfinite(x0)) and r0 > r_stop):
        raise InputError(f"ray start {x0.tolist()} must be finite and outside the horizon (r > {r_stop:.6g})")
    dn = float(np.linalg.norm(d0))
    if not (np.all(np.isfinite(d0)) and dn > 0.0):
        raise InputError(f"ray direction {d0.tolist()} must be finite and non-zero")
    d = d0 / dn
    r_max = max(1000.0, 2.0 * r0) if r_max is None else float(r_max)
    if not r_max > r0:
        raise InputError(f"r_max = {r_max!r} must exceed the start radius {r0:.6g}")

    theta0 = math.atan2(math.hypot(x0[0], x0[1]), x0[2])
    phi0 = math.atan2(x0[1], x0[0])
    r_hat, th_hat, ph_hat = spherical_basis(theta0, phi0)
    d_r, d_th, d_ph = float(d @ r_hat), float(d @ th_hat), float(d @ ph_hat)
    sig, dlt, a_, e_nu, e_psi, _, _, omega = (float(v) for v in _kerr_scalars(ak, r0, theta0))
    # internal momentum k, followed forward in σ: k = p (forward) or k = −p (backward, past-directed);
    # ZAMO components k^(a) = (s, d), k_(t) = −s, |k^(t)| = 1
    s = -1.0 if backward else 1.0
    k_phi = e_psi * d_ph
    k_t = -s * e_nu - omega * k_phi
    e_k, l_k = -k_t, k_phi
    w0 = math.sqrt(sig * dlt) * d_r  # Δ k_r, k_r = e^{μ₁} d_r
    m0 = r_hat
    v0 = math.sqrt(sig) * d_th * th_hat + math.sqrt(a_ / sig) * d_ph * ph_hat  # k_θ θ̂ + (L/sin θ) φ̂
    q = float(v0 @ v0) - l_k * l_k - (ak * e_k * m0[2]) ** 2
    kk = q + (l_k - ak * e_k) ** 2
    a2e2 = (ak * e_k) ** 2
    two_m = 2.0 * M

    def rhs(_tau, y):
        r, w, mx, my, mz, vx, vy, vz = y[:8].tolist()
        rr = r * r
        u = 1.0 / (rr + ak * ak)  # dσ/dτ
        dl = rr - two_m * r + ak * ak
        p = (rr + ak * ak) * e_k - ak * l_k
        big_r = p * p - dl * kk
        sd = (rr + ak * ak) * dl  # D = (r² + a_K²)Δ
        dw = 2.0 * r * e_k * p - (r - M) * kk + (w * w - big_r) * (r * dl + (rr + ak * ak) * (r - M)) / sd
        v2 = vx * vx + vy * vy + vz * vz
        f = a2e2 * mz
        fm = f * mz
        c = fm + v2
        return u * np.array([
            w, dw, vx, vy, vz, -c * mx, -c * my, f - c * mz,
            ak * (two_m * r * e_k - ak * l_k) / dl,
            (rr + ak * ak) * p / dl + ak * (l_k - ak * e_k * (mx * mx + my * my)),
            rr + ak * ak * mz * mz,
            1.0,
        ])

    def hit_horizon(_tau, y):
        return y[0] - r_stop

    def hit_rmax(_tau, y):
        return y[0] - r_max

    def hit_cross(_tau, y):
        return y[0] - (r_cross if r_cross is not None else -1.0)

    hit_horizon.terminal, hit_horizon.direction = True, -1.0
    hit_rmax.terminal, hit_rmax.direction = True, 1.0
    hit_cross.terminal, hit_cross.direction = int(crossing), 0.0
    y0 = np.concatenate([[r0, w0], m0, v0, [0.0, 0.0, 0.0, 0.0]])
    tau_max = 10.0 * r_max + 1000.0 if length_max is None else float(length_max)
    opts = dict(method="DOP853", rtol=rtol, atol=atol)
    sol = solve_ivp(rhs, (0.0, tau_max), y0, events=(hit_horizon, hit_rmax, hit_cross), **opts)
    ys, taus = sol.y.T, sol.t
    status = "undecided"
    ends = ((0, "horizon", r_stop), (1, "escape", r_max), (2, "crossing", r_cross))
    for which, name, r_target in ends:
        if sol.status == 1 and len(sol.t_events[which]) >= (int(crossing) if which == 2 else 1):
            status = name
            # the solver's last point is the dense-output interpolant at the event: replace it by a
            # proper integration from the last step, then Newton on r(τ) = r_target
            ys, taus = ys[:-1], taus[:-1]
            if taus[-1] == sol.t_events[which][-1]:
                break
            tau_e, y_e = taus[-1], ys[-1]
            target = sol.t_events[which][-1]
            for _ in range(3):
                if target != tau_e:
                    y_e = solve_ivp(rhs, (tau_e, target), y_e, **opts).y[:, -1]
                    tau_e = target
                step = (r_target - y_e[0]) / rhs(tau_e, y_e)[0]
                if abs(step) <= 1e-15 * max(1.0, abs(tau_e)):
                    break
                target = tau_e + step
            ys, taus = np.vstack([ys, y_e]), np.append(taus, tau_e)

    # back to Boyer–Lindquist coordinates and the covariant momentum of the physical photon
    r, w = ys[:, 0], ys[:, 1]
    m, v = ys[:, 2:5], ys[:, 5:8]
    phi_d, t, lam, sig_out = ys[:, 8], ys[:, 9], ys[:, 10], ys[:, 11]
    rho = np.hypot(m[:, 0], m[:, 1])
    theta = np.arctan2(rho, m[:, 2])
    phi_m = np.arctan2(m[:, 1], m[:, 0])
    phi = np.angle(np.exp(1j * (phi_m + phi_d)))
    th_m = spherical_basis(theta, phi_m)[1]  # θ̂ at m̂ (the rotation about z leaves θ alone)
    k_theta = np.einsum("ij,ij->i", v, th_m)
    k_phi_path = m[:, 0] * v[:, 1] - m[:, 1] * v[:, 0]
    dl = r * r - two_m * r + ak * ak
    k_cov = np.stack([np.full_like(r, -e_k), w / dl, k_theta, k_phi_path], axis=1)
    coords = np.stack([t, r, theta, phi], axis=1)
    positions = (r * np.sin(theta))[:, None] * np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=1)
    positions[:, 2] = r * np.cos(theta)
    return KerrRay(status=status, message=str(sol.message), E=s * e_k, L=s * l_k, Q=q, sigma=sig_out, tau=taus,
                   coords=coords, momentum=s * k_cov, positions=positions, affine=lam)
