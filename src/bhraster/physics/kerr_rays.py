"""Exact light rays between a point P and a ZAMO viewer V around a spinning (Kerr) black hole.

The two-point problem of the Kerr spacetime: find the null geodesics from P to V, one per image
order, and report where the viewer sees them (celestial angles α, β), the direction in which P emits
them, the redshift, the affine length, the coordinate time and the magnification.  Units, frames and
the (α, β) convention are those of bhraster.physics.kerr (lengths in Schwarzschild radii, M = 1/2,
a_K = χ/2, spin along world +z, directions in the ZAMO frame identified with world directions).

How a ray is followed (Carter 1968; Mino 2003; Gralla & Lupsasca 2020, PRD 101, 044031).  With E = 1
the motion separates in Mino time s (dλ_affine = Σ ds):
    (dr/ds)² = R(r) = r⁴ + (a² − η − λ²) r² + 2M(η + (λ − a)²) r − a²η,
    (dθ/ds)² = Θ(θ) = η + a² cos²θ − λ² cot²θ,
    dφ/ds = a(2Mr − aλ)/Δ + λ/sin²θ,   dt/ds = (r² + a²)(r² + a² − aλ)/Δ + aλ − a² + a² cos²θ,
so everything along the ray is a sum of a radial integral and an angular one at the same s.
- Angular motion, in closed form: with c = cos θ, Θ sin²θ = a²(u₊ − c²)(c² − u₋), and the substitution
  c = √u₊ sin ϑ (ordinary rays, η > 0, crossing the equator) or c² = u₊ − (u₊ − u₋) sin²ϑ (vortical
  rays, η < 0, which stay in one hemisphere) makes ϑ a monotonic phase with F(ϑ|m) linear in s.  The
  φ and t terms are then Legendre integrals Π(n; ϑ|m) and D(ϑ|m) in Carlson's symmetric form (R_F, R_J,
  R_D).  θ is never divided by: c follows from sin ϑ, the turning points are where cos ϑ changes sign.
- Radial motion, by quadrature: the roots of the quartic R (numpy, then Newton-polished) give the
  allowed interval of r and the turning point; the radial parts of s, φ, t and λ_affine are integrated
  together, by adaptive Gauss–Legendre to 1e-13 relative, in r = r_t ± t² from a turning point r_t
  (which removes its inverse-square-root singularity) or directly in r on a leg without one.  Their
  elliptic closed forms (Gralla & Lupsasca's I_r, I_φ, I_t) would be faster, not more exact: the
  quadrature is measured against the ODE to the same 1e-11.
- Image order: the angular phase ψ = π s / s_½ (s_½ the Mino time between two turning points of θ)
  is the angle the ray sweeps in its orbital plane when χ = 0 (ψ = √(η + λ²) s there), where the ray
  of order k has kπ ≤ ψ < (k + 1)π (order 0 direct, 1 around the far side, …).  For χ > 0 the ray of
  order k is the one the Schwarzschild ray of order k becomes as the spin is turned up from 0 (and,
  for P or V inside r = 1.1, their radii brought in afterwards); ψ stays close to its Schwarzschild
  range except next to the horizon, where frame dragging winds the rays.  An image that meets a
  caustic on that path (merges with another and vanishes) is not found.
- The two-point problem: Newton's method in (α, β) on the miss of the ray's position at r = |P| (its
  two components across P's radial direction), with a finite-difference Jacobian and backtracking,
  seeded by the exact Schwarzschild solution and continued in spin from χ = 0 to the requested χ;
  rays that have turned half an orbit or more are solved in coordinates along the shadow's edge
  (_EdgeFrame).

This is the CPU reference for Kerr rays (about 0.1 s a ray); tests/test_kerr_rays.py checks it
against the independent ODE integrator kerr.ray_ode and against the Schwarzschild solver at χ = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import elliprd, elliprf, elliprj

from ..errors import InputError
from .api import solve_rays
from .kerr import (M, _kerr_scalars, check_spin, critical_curve, horizon_radius, photon_orbit_radii, sky_to_world,
                   spherical_basis, world_to_sky, zamo_direction)

__all__ = ["KerrSolution", "Crossing", "constants_at_viewer", "follow", "solve_kerr", "ORDERS"]

ORDERS = (0, 1, 2, 3)
QUAD_TOL = 1e-13  # relative tolerance of the radial quadratures
MISS_TOL = 1e-13  # converged when the ray passes within this (radians on the sphere r = |P|) of P
FD_STEP = 1e-7  # step in α, β (radians) of the finite-difference Jacobian
SPIN_STEP = 0.1  # continuation step, as a share of the path from the Schwarzschild problem
AXIS_NUDGE = 1e-12  # a point P on the spin axis is solved this far (radians) off it, towards V
RAYS_PER_SOLVE = 2000  # a solve that follows more rays than this gives up
SEED_RADIUS = 1.1  # P and V are moved out to at least this radius for the Schwarzschild seed


# ----------------------------------------------------------------------------------------------
# constants of motion at the viewer


def constants_at_viewer(chi, r_o, theta_o, alpha, beta):
    """(λ, η, p_θ, n_r, n_θ) of the photon that a ZAMO at (r_o, θ_o) sees at celestial angles (α, β).

    χ: spin; r_o, θ_o: Boyer–Lindquist radius and polar angle of V (0 < θ_o < π); α, β: radians
    (kerr module docstring).  The photon arrives with ZAMO-frame propagation direction
    n = (cos β cos α, sin β, −cos β sin α) in (r̂, θ̂, φ̂); with E = −p_t = 1: λ = p_φ, p_θ = e^{μ₂} n_θ/E_loc
    scaled to E = 1, η = p_θ² + cos²θ (λ²/sin²θ − a²).  L/sin θ is formed as e^ψ/sin θ · n_φ, so nothing
    divides by sin θ.
    """
    ak = check_spin(chi) * M
    sig, _, a_, e_nu, e_psi, _, e_mu2, omega = (float(v) for v in _kerr_scalars(ak, r_o, theta_o))
    n_r = math.cos(beta) * math.cos(alpha)
    n_th = math.sin(beta)
    n_ph = -math.cos(beta) * math.sin(alpha)
    energy = e_nu + omega * e_psi * n_ph  # E = −p_t for p^(t) = 1
    lam = e_psi * n_ph / energy
    p_th = e_mu2 * n_th / energy
    l_over_sin = math.sqrt(a_ / sig) * n_ph / energy
    c = math.cos(theta_o)
    eta = p_th * p_th + c * c * (l_over_sin * l_over_sin - ak * ak)
    return lam, eta, p_th, n_r, n_th


def big_r(ak, lam, eta, r):
    """Carter's radial potential R(r) for E = 1 (module docstring)."""
    return r ** 4 + (ak * ak - eta - lam * lam) * r * r + 2.0 * M * (eta + (lam - ak) ** 2) * r - ak * ak * eta


def _radial_roots(ak, lam, eta):
    """The four roots of R (complex, real ones Newton-polished and returned with zero imaginary part)."""
    coef = [1.0, 0.0, ak * ak - eta - lam * lam, 2.0 * M * (eta + (lam - ak) ** 2), -ak * ak * eta]
    roots = np.roots(coef).astype(complex)
    out = []
    for z in roots:
        if abs(z.imag) <= 1e-7 * max(1.0, abs(z.real)):
            x = z.real
            for _ in range(4):
                f = big_r(ak, lam, eta, x)
                df = 4.0 * x ** 3 + 2.0 * (ak * ak - eta - lam * lam) * x + 2.0 * M * (eta + (lam - ak) ** 2)
                if df == 0.0:
                    break
                x -= f / df
            z = complex(x, 0.0)
        out.append(z)
    return out


# ----------------------------------------------------------------------------------------------
# the angular motion, in closed form


def _leg_f(sin_t, cos_t, m):
    """F(ϑ|m) for ϑ ∈ [−π/2, π/2] from sin ϑ, cos ϑ (Carlson: sin ϑ R_F(cos²ϑ, 1 − m sin²ϑ, 1))."""
    return sin_t * float(elliprf(cos_t * cos_t, 1.0 - m * sin_t * sin_t, 1.0))


def _leg_pi(sin_t, cos_t, m, n, one_minus_n_sin2):
    """Π(n; ϑ|m) = ∫₀^ϑ dϑ/((1 − n sin²ϑ)√(1 − m sin²ϑ)), ϑ ∈ [−π/2, π/2] (Carlson R_F + R_J)."""
    s2 = sin_t * sin_t
    x, y = cos_t * cos_t, 1.0 - m * s2
    return sin_t * float(elliprf(x, y, 1.0)) + n / 3.0 * sin_t * s2 * float(elliprj(x, y, 1.0, one_minus_n_sin2))


def _leg_d(sin_t, cos_t, m):
    """D(ϑ|m) = ∫₀^ϑ sin²ϑ dϑ/√(1 − m sin²ϑ), ϑ ∈ [−π/2, π/2] (Carlson: sin³ϑ/3 R_D)."""
    s2 = sin_t * sin_t
    return sin_t * s2 / 3.0 * float(elliprd(cos_t * cos_t, 1.0 - m * s2, 1.0))


def _invert_f(target, m, k_full):
    """The phase ϑ with F(ϑ|m) = target, ϑ unbounded (F(ϑ + π) = F(ϑ) + 2K): (j, sin ϑ′, cos ϑ′), ϑ = jπ + ϑ′."""
    j = int(math.floor(target / (2.0 * k_full) + 0.5))
    f = target - 2.0 * j * k_full  # in [−K, K]
    lo, hi = -0.5 * math.pi, 0.5 * math.pi
    th = 0.5 * math.pi * f / k_full
    for _ in range(60):
        s, c = math.sin(th), math.cos(th)
        g = _leg_f(s, c, m) - f
        if g > 0.0:
            hi = th
        else:
            lo = th
        step = g * math.sqrt(1.0 - m * s * s)
        new = th - step
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        if abs(new - th) < 1e-16:
            th = new
            break
        th = new
    return j, math.sin(th), math.cos(th)


@dataclass(frozen=True)
class _Angular:
    """The θ motion of a ray from V: kind, phase parameters and the phase at V (module docstring).

    kind: "ordinary" (η > 0: c = √u₊ sin ϑ), "vortical" (η < 0: c² = u₊ − (u₊ − u₋) sin²ϑ) or "fixed"
    (θ constant: an equatorial ray, or a radial one); m: parameter of the elliptic integrals; rate:
    dF(ϑ)/ds; f0, pi0, d0: F, Π, D at ϑ_V; k_full: K(m); s_half: Mino time between two turning points
    of θ (inf: none); c_fixed: cos θ of a "fixed" ray.
    """

    kind: str
    lam: float
    m: float
    rate: float
    f0: float
    pi0: float
    d0: float
    k_full: float
    u_plus: float
    u_minus: float
    one_minus_u_plus: float
    hemi: float
    s_half: float
    c_fixed: float = 0.0

    def _passes(self, target, offset):
        """How many times the phase crosses F = offset + 2jK between V and F = target: passes over
        the axis of a ray with λ = 0."""
        k2 = 2.0 * self.k_full
        return abs(math.floor((target - offset) / k2) - math.floor((self.f0 - offset) / k2))

    def _pi_n(self):
        if self.kind == "ordinary":
            return self.u_plus
        if self.one_minus_u_plus == 0.0:  # λ = 0: Π is not used (see at)
            return 0.0
        return -(self.u_plus - self.u_minus) / self.one_minus_u_plus

    def _one_minus_n_sin2(self, s, c):
        if self.kind == "ordinary":
            return c * c + self.one_minus_u_plus * s * s
        return 1.0 - self._pi_n() * s * s

    def integrals(self, j, s, c):
        """(F, Π, D) at ϑ = jπ + ϑ′ (sin ϑ′ = s, cos ϑ′ = c), continued over whole periods."""
        n = self._pi_n()
        pi_full = _leg_pi(1.0, 0.0, self.m, n, self._one_minus_n_sin2(1.0, 0.0)) if j else 0.0
        d_full = _leg_d(1.0, 0.0, self.m) if j else 0.0
        return (2 * j * self.k_full + _leg_f(s, c, self.m),
                2 * j * pi_full + _leg_pi(s, c, self.m, n, self._one_minus_n_sin2(s, c)),
                2 * j * d_full + _leg_d(s, c, self.m))

    def at(self, s_mino):
        """(cos θ, sin θ, sign of the forward photon's dθ at that point, λ∫ds/sin²θ, ∫cos²θ ds) after
        backward Mino time s from V.  sin θ is formed from the phase, without cancellation next to the
        axis: sin²θ = (1 − u₊) sin²ϑ + cos²ϑ (ordinary), (1 − u₊) + (u₊ − u₋) sin²ϑ (vortical)."""
        if self.kind == "fixed":
            return self.c_fixed, math.sqrt(1.0 - self.c_fixed ** 2), 0.0, \
                (self.lam * s_mino / (1.0 - self.c_fixed ** 2) if self.lam else 0.0), self.c_fixed ** 2 * s_mino
        sign = 1.0 if self.rate >= 0.0 else -1.0
        target = self.f0 + self.rate * s_mino
        j, s, c = _invert_f(target, self.m, self.k_full)
        f1, p1, d1 = self.integrals(j, s, c)
        scale = abs(self.rate)
        cos_phase = c * (-1.0 if j % 2 else 1.0)
        sin_phase = s * (-1.0 if j % 2 else 1.0)
        if self.kind == "ordinary":
            cos_theta = math.sqrt(self.u_plus) * sin_phase
            sin_theta = math.sqrt(self.one_minus_u_plus * s * s + c * c)
            th_sign = sign * (1.0 if cos_phase >= 0.0 else -1.0)
            if self.lam == 0.0:  # a polar ray: φ turns by π at each pass over the axis (ϑ = π/2 + jπ)
                phi_ang = math.pi * self._passes(target, self.k_full)
            else:
                phi_ang = self.lam * sign * (p1 - self.pi0) / scale
            g_c2 = sign * self.u_plus * (d1 - self.d0) / scale
        else:
            cos_theta = self.hemi * math.sqrt(max(self.u_plus - (self.u_plus - self.u_minus) * s * s, 0.0))
            sin_theta = math.sqrt(self.one_minus_u_plus + (self.u_plus - self.u_minus) * s * s)
            if self.lam == 0.0:  # over the axis at ϑ = jπ
                phi_ang = math.pi * self._passes(target, 0.0)
            else:
                phi_ang = self.lam * sign * (p1 - self.pi0) / (scale * self.one_minus_u_plus)
            g_c2 = sign * (self.u_plus * (f1 - self.f0) - (self.u_plus - self.u_minus) * (d1 - self.d0)) / scale
            th_sign = -sign * self.hemi * (1.0 if sin_phase * cos_phase >= 0.0 else -1.0)
        return cos_theta, sin_theta, th_sign, phi_ang, g_c2


def _make(kind, lam, m, rate, sin0, cos0, u_plus, u_minus, one_minus, hemi, s_half_of):
    """An _Angular with the integrals at V evaluated from the phase (sin ϑ_V, cos ϑ_V)."""
    k_full = float(elliprf(0.0, 1.0 - m, 1.0))
    proto = _Angular(kind, lam, m, rate, 0.0, 0.0, 0.0, k_full, u_plus, u_minus, one_minus, hemi, 0.0)
    f0, pi0, d0 = proto.integrals(0, sin0, cos0)
    return _Angular(kind, lam, m, rate, f0, pi0, d0, k_full, u_plus, u_minus, one_minus, hemi,
                    s_half_of(k_full))


def _angular(ak, lam, eta, p_th, theta_o, n_th):
    """The θ motion of the backward ray from V (theta_o, ZAMO direction n_θ, p_θ for E = 1)."""
    aa = ak * ak
    c_o, s_o = math.cos(theta_o), math.sin(theta_o)
    q = eta + lam * lam - aa
    root = math.sqrt(max(q * q + 4.0 * aa * eta, 0.0))
    w = (0.5 * (q + root) if q >= 0.0 else 2.0 * aa * eta / (root - q)) if eta >= 0.0 else 0.0
    if abs(p_th) < 1e-15 * max(1.0, abs(lam)) and (abs(c_o) < 1e-15 or (eta >= 0.0 and w <= 0.0)):
        s_half = math.pi / math.sqrt(lam * lam - aa) if lam * lam > aa else math.inf
        return _Angular("fixed", lam, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, s_half, c_o)
    nu = 1.0 if n_th >= 0.0 else -1.0
    if eta >= 0.0:
        u_plus = eta / w
        kappa = math.sqrt(w)
        m = -aa * eta / (w * w)
        sin0 = max(-1.0, min(1.0, c_o / math.sqrt(u_plus)))
        # cos ϑ_V from p_θ (accurate near a turning point): √Θ sin θ = κ √u₊ |cos ϑ| √(1 − m sin²ϑ)
        cos0 = abs(p_th) * s_o / (kappa * math.sqrt(u_plus) * math.sqrt(1.0 - m * sin0 * sin0))
        norm = math.hypot(sin0, cos0)
        return _make("ordinary", lam, m, nu * kappa, sin0 / norm, cos0 / norm, u_plus,
                     -w / aa if aa > 0.0 else -math.inf, lam * lam / (aa + w), 1.0,
                     lambda k: 2.0 * k / kappa)
    # vortical: c² between u₋ and u₊, both in (0, 1)
    half = 0.5 * (1.0 - (eta + lam * lam) / aa)
    disc = math.sqrt(max(half * half + eta / aa, 0.0))
    u_plus, u_minus = half + disc, half - disc
    k = (u_plus - u_minus) / u_plus
    rate = ak * math.sqrt(u_plus)
    c2 = c_o * c_o
    sin0 = math.sqrt(max(u_plus - c2, 0.0))
    cos0 = math.sqrt(max(c2 - u_minus, 0.0))
    norm = math.hypot(sin0, cos0)
    hemi = 1.0 if c_o >= 0.0 else -1.0
    # 1 − u₊ without cancellation: a²(1 − u₊)(1 − u₋) = λ² (the quadratic in c² at c² = 1)
    return _make("vortical", lam, k, -hemi * nu * rate, sin0 / norm, cos0 / norm, u_plus, u_minus,
                 lam * lam / (aa * (1.0 - u_minus)), hemi, lambda kf: kf / rate)


# ----------------------------------------------------------------------------------------------
# the radial motion, by quadrature


_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
MAX_INTERVALS = 4096  # an adaptive quadrature that needs more intervals than this gives NaN


def _adaptive(g, a, b, tol=QUAD_TOL):
    """∫_a^b g(x) dx for a vectorised g (array of x → array (4, len(x))), by adaptive Gauss–Legendre.

    Each interval's 16-point value is compared with the sum over its two halves; an interval is
    accepted, with the halves' sum, when the difference is below tol times the running total (per
    component, max-norm) scaled by the interval's share of [a, b]; otherwise both halves are refined.
    All pending intervals are evaluated in one call of g.  A non-finite value of g, or more than
    MAX_INTERVALS pending intervals, gives NaN (the ray is then treated as not reaching r).
    """
    width = b - a
    pending = [(a, b)]
    total = np.zeros(4)
    cache = {}
    for _ in range(60):
        if not pending:
            break
        if len(pending) > MAX_INTERVALS:  # not converging (a singular integrand): no answer
            return np.full(4, np.nan)
        ends = np.array([(lo, hi) for lo, hi in pending])
        mids = 0.5 * (ends[:, 0] + ends[:, 1])
        pieces = np.concatenate([ends[:, :1], mids[:, None], mids[:, None], ends[:, 1:]], axis=1).reshape(-1, 2)
        half = 0.5 * (pieces[:, 1] - pieces[:, 0])
        centre = 0.5 * (pieces[:, 1] + pieces[:, 0])
        x = (centre[:, None] + half[:, None] * _GL_X[None, :]).ravel()
        vals = g(x).reshape(4, len(pieces), len(_GL_X))
        if not np.all(np.isfinite(vals)):
            return np.full(4, np.nan)
        halves = np.einsum("kpn,n->kp", vals, _GL_W) * half[None, :]
        left, right = halves[:, 0::2], halves[:, 1::2]
        finer = left + right
        coarse = np.array([cache.get(iv, np.full(4, np.nan)) for iv in pending]).T
        scale = np.maximum(np.abs(total + finer.sum(axis=1)), 1e-300)[:, None]
        share = (ends[:, 1] - ends[:, 0]) / width
        err = np.abs(finer - coarse) / scale
        ok = np.all(err <= tol * np.maximum(share, 1e-3)[None, :], axis=0)
        nxt = []
        for i, (lo, hi) in enumerate(pending):
            if ok[i]:
                total += finer[:, i]
            else:
                m = float(mids[i])
                cache[(lo, m)] = left[:, i]
                cache[(m, hi)] = right[:, i]
                nxt += [(lo, m), (m, hi)]
        pending = nxt
    for lo, hi in pending:  # not converged in 60 halvings: keep the finest values
        total += cache[(lo, hi)]
    return total


def _radial_integrand(ak, lam, r):
    """The radial parts of (s, φ, t, λ_affine) per unit Mino time at radii r (array): shape (4, len(r))."""
    rr = r * r
    dlt = rr - 2.0 * M * r + ak * ak
    return np.stack([np.ones_like(r), ak * (2.0 * M * r - ak * lam) / dlt,
                     (rr + ak * ak) * (rr + ak * ak - ak * lam) / dlt, rr])


def _from_turning_point(ak, lam, eta, roots, r_t, r_b):
    """∫ from the turning point r_t to r_b of the radial integrand ds, in r = r_t ± t² (regular at r_t)."""
    sgn = 1.0 if r_b >= r_t else -1.0
    others = sorted(roots, key=lambda z: abs(z - r_t))[1:]

    def g(t):
        r = r_t + sgn * t * t
        s = np.ones_like(r, dtype=complex)
        for z in others:
            s = s * (r - z)
        return 2.0 * _radial_integrand(ak, lam, r) / np.sqrt(np.abs(s.real))

    top = math.sqrt(abs(r_b - r_t))
    if top == 0.0:
        return np.zeros(4)
    return _adaptive(g, 0.0, top)


def _direct(ak, lam, eta, roots, r_a, r_b):
    """∫ over [r_a, r_b] (no turning point inside) of the radial integrand ds, directly in r."""
    lo, hi = min(r_a, r_b), max(r_a, r_b)
    if hi == lo:
        return np.zeros(4)

    def g(r):
        return _radial_integrand(ak, lam, r) / np.sqrt(np.maximum(big_r(ak, lam, eta, r), 1e-300))

    # split where R is smallest inside: the real part of a complex pair (a ray lingering near the shell)
    cuts = sorted({lo, hi, *(z.real for z in roots if z.imag != 0.0 and lo < z.real < hi)})
    return sum(_adaptive(g, x0, x1) for x0, x1 in zip(cuts[:-1], cuts[1:]))


@dataclass(frozen=True)
class Crossing:
    """A backward ray from V where it reaches r = |P|: Boyer–Lindquist state and the integrals behind it.

    leg: 1 before the radial turning point, 2 after it.  s: Mino time from V; psi: angular phase
    π s/s_½ (module docstring; ⌊ψ/π⌋ is the image order when χ = 0); cos_theta, sin_theta (the latter
    accurate next to the axis), phi (radians, unwrapped from φ_V = 0); t: coordinate time of P minus
    that of V (negative); affine: affine length (E = 1); sign_r, sign_theta: signs of dr and dθ of the
    forward photon at P.
    """

    leg: int
    s: float
    psi: float
    cos_theta: float
    sin_theta: float
    phi: float
    t: float
    affine: float
    sign_r: float
    sign_theta: float

    def unit(self) -> np.ndarray:
        """World unit vector of the crossing's position."""
        st = self.sin_theta
        return np.array([st * math.cos(self.phi), st * math.sin(self.phi), self.cos_theta])


def follow(chi, r_o, theta_o, alpha, beta, r_s):
    """The crossings of r = r_s by the backward ray that a ZAMO at (r_o, θ_o, φ = 0) sees at (α, β).

    Returns a list of Crossing, ordered along the ray (0, 1 or 2 of them: before and after a radial
    turning point).  r_s must lie outside the horizon.
    """
    ak = check_spin(chi) * M
    lam, eta, p_th, n_r, n_th = constants_at_viewer(chi, r_o, theta_o, alpha, beta)
    ang = _angular(ak, lam, eta, p_th, theta_o, n_th)
    roots = _radial_roots(ak, lam, eta)
    r_h = horizon_radius(chi)
    real = sorted(z.real for z in roots if z.imag == 0.0 and z.real > r_h)
    # the allowed interval around r_o: the backward ray runs to a turning point and back, or on to
    # the horizon or infinity
    below = [x for x in real if x <= r_o * (1 + 1e-12)]
    above = [x for x in real if x > r_o * (1 + 1e-12)]
    inward = n_r > 0.0 or (abs(n_r) < 1e-15 and bool(below))  # the photon arrives moving outward
    turn = (below[-1] if below else None) if inward else (above[0] if above else None)
    fwd = 1.0 if inward else -1.0  # radial sign of the forward photon at P on the first leg
    out = []  # (leg, radial integrals from V, forward radial sign)
    if turn is None:
        end = r_h if inward else math.inf
        if min(r_o, end) <= r_s <= max(r_o, end):
            out.append((1, _direct(ak, lam, eta, roots, r_o, r_s), fwd))
    else:
        to_turn = _from_turning_point(ak, lam, eta, roots, turn, r_o)
        if min(r_o, turn) <= r_s <= max(r_o, turn):
            out.append((1, to_turn - _from_turning_point(ak, lam, eta, roots, turn, r_s), fwd))
        beyond = math.inf if inward else r_h
        if min(turn, beyond) <= r_s <= max(turn, beyond):
            out.append((2, to_turn + _from_turning_point(ak, lam, eta, roots, turn, r_s), -fwd))
    crossings = []
    for index, radial, fwd_r in out:
        if not np.all(np.isfinite(radial)):
            continue
        s = float(radial[0])
        cos_theta, sin_theta, th_sign, phi_ang, g_c2 = ang.at(s)
        aa = ak * ak
        phi = -(float(radial[1]) + phi_ang)
        t = -(float(radial[2]) + (ak * lam - aa) * s + aa * g_c2)
        affine = float(radial[3]) + aa * g_c2
        psi = math.pi * s / ang.s_half if math.isfinite(ang.s_half) else 0.0
        crossings.append(Crossing(index, s, psi, cos_theta, sin_theta, phi, t, affine, fwd_r, th_sign))
    return crossings


# ----------------------------------------------------------------------------------------------
# the two-point problem


@dataclass(frozen=True)
class KerrSolution:
    """The ray of one image order from P to a ZAMO viewer V (None fields: no ray found).

    alpha, beta: celestial angles at V (radians, kerr module docstring); psi: angle at V between the
    ray's apparent direction and the direction to the hole's centre (cos ψ = cos α cos β, as in the
    Schwarzschild solver); look: world unit vector of that direction; emit: world unit vector of the
    photon's direction at P in P's ZAMO frame; gamma: its angle from P's outward radial direction;
    lam, eta: constants of motion (E = 1); length: affine length (E = 1); time: coordinate time from P
    to V; redshift: ν_V/ν_P for ZAMO emitter and viewer, (1 − ωλ)e^{−ν} at V over the same at P;
    magnification: |dΩ_V/dΩ_P| = D²/D_A², D the Euclidean distance P–V, D_A² = dA⊥/dΩ_V with dA⊥ the
    bundle's cross-section at P measured by P's ZAMO; phase: the angular phase ψ_K (module docstring);
    leg: 1 if P lies before the ray's radial turning point (seen from V), 2 after it; miss: the
    remaining miss of P, radians on the sphere r = |P|.
    """

    alpha: float
    beta: float
    psi: float
    look: np.ndarray
    emit: np.ndarray
    gamma: float
    lam: float
    eta: float
    length: float
    time: float
    redshift: float
    magnification: float
    phase: float
    leg: int
    miss: float


def _polar(x):
    x = np.asarray(x, dtype=np.float64)
    r = float(np.linalg.norm(x))
    return r, math.atan2(math.hypot(x[0], x[1]), x[2]), math.atan2(x[1], x[0])


def _miss(chi, r_o, th_o, ab, r_s, target, leg, basis):
    """(residual 2-vector, Crossing) of the ray (α, β) = ab at its crossing `leg` of r_s; None if absent."""
    for cr in follow(chi, r_o, th_o, ab[0], ab[1], r_s):
        if cr.leg == leg:
            u = cr.unit()
            if float(u @ target) <= 0.0:
                return None, cr
            return np.array([float(u @ basis[0]), float(u @ basis[1])]), cr
    return None, None


def _perp_basis(p):
    helper = np.array([0.0, 0.0, 1.0]) if abs(p[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(p, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(p, e1)


class _Budget:
    """The rays a solve may still follow: one that runs out gives up (it has met a caustic, or a
    continuation step it cannot take)."""

    def __init__(self, rays=RAYS_PER_SOLVE):
        self.left = rays


def _newton(chi, r_o, th_o, ab, r_s, target, leg, basis, iterations=20, frame=None, budget=None):
    """Damped Newton on the miss, in (α, β) or, with an _EdgeFrame, in its edge coordinates;
    returns (ab, residual norm, Crossing) or None when it fails or the _Budget runs out."""
    budget = budget or _Budget()
    to_ab = (lambda y: y) if frame is None else frame.to_ab
    y = ab if frame is None else frame.from_ab(ab)[0]
    f, cr = _miss(chi, r_o, th_o, to_ab(y), r_s, target, leg, basis)
    if f is None:
        return None
    norm = float(np.linalg.norm(f))
    for _ in range(iterations):
        if norm < MISS_TOL:
            return to_ab(y), norm, cr
        budget.left -= 5  # the Jacobian's four rays and the first trial
        if budget.left <= 0:
            return None
        jac = np.empty((2, 2))
        for i in range(2):
            step = np.zeros(2)
            step[i] = FD_STEP if frame is None else 1e-6
            fp, _ = _miss(chi, r_o, th_o, to_ab(y + step), r_s, target, leg, basis)
            fm, _ = _miss(chi, r_o, th_o, to_ab(y - step), r_s, target, leg, basis)
            if fp is None or fm is None:
                return None
            jac[:, i] = (fp - fm) / (2.0 * step[i])
        try:
            delta = -np.linalg.solve(jac, f)
        except np.linalg.LinAlgError:
            return None
        for _ in range(30):
            trial = y + delta
            ft, ct = _miss(chi, r_o, th_o, to_ab(trial), r_s, target, leg, basis)
            if ft is not None and float(np.linalg.norm(ft)) < norm:
                break
            budget.left -= 1
            delta *= 0.5
        else:
            return (to_ab(y), norm, cr) if norm < 1e3 * MISS_TOL else None
        y, f, cr, norm = trial, ft, ct, float(np.linalg.norm(ft))
    return (to_ab(y), norm, cr) if norm < 1e3 * MISS_TOL else None


def _schwarzschild_seed(x_p, x_v, order):
    """(α, β) at V of the χ = 0 ray of that order (bhraster.physics.solve_rays), or None."""
    r_p, r_v = float(np.linalg.norm(x_p)), float(np.linalg.norm(x_v))
    up, uv = x_p / r_p, x_v / r_v
    angle = math.atan2(float(np.linalg.norm(np.cross(up, uv))), float(up @ uv))
    sol = solve_rays(r_p, angle, r_v, order)
    psi = float(sol.psi)
    if not math.isfinite(psi):
        return None
    side = up - float(up @ uv) * uv
    if float(np.linalg.norm(side)) < 1e-12:  # P on the line through V and the centre: any side
        side = _perp_basis(uv)[0]
    side /= np.linalg.norm(side)
    if order % 2:
        side = -side
    look = math.cos(psi) * -uv + math.sin(psi) * side
    _, th_v, _ = _polar(x_v)
    a, b = world_to_sky(look, th_v, 0.0)
    return np.array([float(a), float(b)])


def _best_leg(chi, r_o, th_o, ab, r_s, target, basis):
    best = None
    for leg in (1, 2):
        f, _ = _miss(chi, r_o, th_o, ab, r_s, target, leg, basis)
        if f is not None and (best is None or np.linalg.norm(f) < best[1]):
            best = (leg, float(np.linalg.norm(f)))
    return None if best is None else best[0]


def solve_kerr(chi, x_p, x_v, order) -> KerrSolution | None:
    """The ray of image order k from the world point x_p to a ZAMO viewer at x_v (module docstring).

    χ: spin (0 … 0.998); x_p, x_v: world positions (Boyer–Lindquist mapped like spherical coordinates,
    outside the horizon; V off the spin axis; P on the axis is taken 1e-12 rad off it, towards V, where
    its ZAMO frame is defined); order: 0–3.
    Returns None when no ray of that order is found (none exists, or P sits on a caustic).
    """
    chi = check_spin(chi)
    if order not in ORDERS:
        raise InputError(f"image order must be one of 0, 1, 2, 3, got {order!r}")
    x_p = np.asarray(x_p, dtype=np.float64).reshape(3)
    x_v = np.asarray(x_v, dtype=np.float64).reshape(3)
    r_s = float(np.linalg.norm(x_p))
    r_o, th_o, ph_o = _polar(x_v)
    r_h = horizon_radius(chi)
    if not (np.all(np.isfinite(x_p)) and np.all(np.isfinite(x_v)) and r_s > r_h and r_o > r_h):
        raise InputError(f"P and V must be finite and outside the horizon r = {r_h:.6g}")
    if not 1e-9 < th_o < math.pi - 1e-9:
        raise InputError("the viewer must be off the spin axis (its ZAMO frame is singular there)")
    # rotate so that V sits at azimuth 0 (the problem is symmetric about the spin axis)
    rot = np.array([[math.cos(-ph_o), -math.sin(-ph_o), 0.0], [math.sin(-ph_o), math.cos(-ph_o), 0.0],
                    [0.0, 0.0, 1.0]])
    x_p, x_v = rot @ x_p, rot @ x_v
    if math.hypot(x_p[0], x_p[1]) < AXIS_NUDGE * r_s:  # on the axis P's ZAMO frame is singular
        x_p = r_s * np.array([math.sin(AXIS_NUDGE), 0.0, math.copysign(math.cos(AXIS_NUDGE), x_p[2])])
    target = x_p / r_s
    basis = _perp_basis(target)
    # the Schwarzschild problem first, with P and V moved out to r >= SEED_RADIUS when they lie
    # where a hole without spin has no outside (its horizon is r = 1)
    r_s0, r_o0 = max(r_s, SEED_RADIUS), max(r_o, SEED_RADIUS)
    ab = _schwarzschild_seed(target * r_s0, x_v / r_o * r_o0, order)
    if ab is None:
        return None
    leg = _best_leg(0.0, r_o0, th_o, ab, r_s0, target, basis)
    if leg is None:
        return None
    budget = _Budget()
    found = _newton(0.0, r_o0, th_o, ab, r_s0, target, leg, basis, budget=budget)
    if found is None:
        return None
    start = (0.0, r_s0, r_o0)
    path = [start, (chi, r_s0, r_o0), (chi, r_s, r_o)]
    got = None
    for step in (1.0, SPIN_STEP):  # straight to the end, else in steps
        got = _continue(path, th_o, target, basis, found, leg, step, budget)
        if got is not None:
            break
    if got is None:
        return None
    ab, miss, cr, leg = got
    return _solution(chi, r_o, th_o, ab, r_s, target, leg, basis, cr, miss, x_p, x_v, rot)


def _continue(path, th_o, target, basis, found, leg, step, budget):
    """Newton solves along a path of (χ, r_P, r_V) waypoints, in steps of at most `step` of each
    segment (halved on failure, down to 1/16), each seeded by a linear prediction from the last two
    solutions; (ab, miss, Crossing, leg) of the ray at the path's end, or None.  Along a segment χ
    changes linearly and the radii geometrically in r − r₊.  found: (ab, miss, Crossing) at the
    path's start.  A step is refused when its solution lands far from the prediction or its angular
    phase jumps by π/2 or more: it has jumped to another image."""
    got = found
    ab, phase = found[0], found[2].psi
    for (c0, p0, v0), (c1, p1, v1) in zip(path[:-1], path[1:]):
        if (c0, p0, v0) == (c1, p1, v1):
            continue
        history = [(0.0, ab)]
        done, h = 0.0, step

        def at(u):
            chi = c0 + (c1 - c0) * u
            r_h = horizon_radius(chi)
            # radii approach the horizon geometrically in r − r₊, where rays turn fastest
            r_s, r_o = (r_h + (x0 - r_h) * ((x1 - r_h) / (x0 - r_h)) ** u for x0, x1 in ((p0, p1), (v0, v1)))
            return chi, r_s, r_o

        # rays that have turned half an orbit or more lie exponentially close to the edge
        start_frame = _EdgeFrame.near(*at(0.0)[::2], th_o, ab) if phase >= math.pi else None
        side = None if start_frame is None else start_frame.side
        edge_y = {} if start_frame is None else {0.0: start_frame.from_ab(ab)[0]}

        while done < 1.0:
            nxt = min(1.0, done + h)
            guess = history[-1][1]
            if len(history) >= 2:
                (u0, a0), (u1, a1) = history[-2], history[-1]
                guess = a1 + (a1 - a0) * (nxt - u1) / (u1 - u0)
            chi, r_s, r_o = at(nxt)
            frame = None
            if side is not None:  # predict in edge coordinates, which move with the edge
                frame = _EdgeFrame(chi, r_o, th_o, side)
                ys = [edge_y[u] for u, _ in history[-2:]]
                guess_y = ys[-1] if len(ys) < 2 else ys[-1] + (ys[-1] - ys[-2]) * (nxt - history[-1][0]) / (
                    history[-1][0] - history[-2][0])
                guess = frame.to_ab(guess_y)
            got = None
            # the image followed moves smoothly: a Newton solve that lands far from the prediction
            # has jumped to another image
            reach = max(0.02, 2.0 * float(np.linalg.norm(history[-1][1] - history[-2][1]))) if len(history) >= 2 \
                else 0.5
            for try_leg, start in ((leg, guess), (3 - leg, guess), (leg, history[-1][1])):
                if budget.left <= 0:
                    return None
                got = _newton(chi, r_o, th_o, start, r_s, target, try_leg, basis, frame=frame, budget=budget)
                if got is not None and (float(np.linalg.norm(got[0] - guess)) > reach
                                        or abs(got[2].psi - phase) > 0.5 * math.pi):
                    got = None
                if got is not None:
                    leg = try_leg
                    break
            if got is None:
                h *= 0.5
                if h < step / 16:
                    return None
                continue
            history.append((nxt, got[0]))
            if frame is not None:
                edge_y[nxt] = frame.from_ab(got[0])[0]
            phase = got[2].psi
            done = nxt
        ab = history[-1][1]
    if got is None:
        return None
    ab, miss, cr = got
    return ab, miss, cr, leg


EDGE_NEAR = 0.01  # rays seen within this (radians) of the shadow's edge are solved in edge coordinates
EDGE_POINTS = 8192  # points per branch of the critical curve behind the edge coordinates


class _EdgeFrame:
    """Coordinates on the sky relative to the shadow's edge: y = (arclength along the edge, log of the
    distance across it), with the side (outside +1, inside −1) fixed.

    Images of order k ≥ 1 lie about e^{−ψ_K} (1e-5 rad at ψ_K = 3π) from the edge, and where the ray
    arrives depends on the logarithm of that distance; in these coordinates the map to P is nearly
    linear, and a change of spin or of the viewer's radius, which moves the edge by more than that
    distance, leaves an image's coordinates almost unchanged.  The edge is kerr.critical_curve as a
    closed polyline with normals interpolated between its vertices.
    """

    def __init__(self, chi, r_o, th_o, side):
        cc = critical_curve(chi, r_o, th_o, EDGE_POINTS)
        pts = np.stack([cc.alpha, cc.beta], axis=1)
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 0.0])
        pts = pts[keep]
        if np.linalg.norm(pts[-1] - pts[0]) > 0.0:
            pts = np.vstack([pts, pts[:1]])
        seg = np.diff(pts, axis=0)
        length = np.linalg.norm(seg, axis=1)
        self.pts, self.seg, self.len = pts, seg, length
        self.arc = np.concatenate([[0.0], np.cumsum(length)])
        tang = seg / length[:, None]
        nrm = np.stack([tang[:, 1], -tang[:, 0]], axis=1)
        centre = pts[:-1].mean(axis=0)
        if float(np.mean(np.sum((pts[:-1] - centre) * nrm, axis=1))) < 0.0:
            nrm = -nrm  # outward
        vert = nrm + np.roll(nrm, 1, axis=0)  # at vertex i: mean of segments i − 1 and i (closed)
        vert /= np.linalg.norm(vert, axis=1)[:, None]
        self.vert = np.vstack([vert, vert[:1]])
        self.side = side

    def _at(self, along):
        total = self.arc[-1]
        along = along % total
        i = int(min(np.searchsorted(self.arc, along, side="right") - 1, len(self.seg) - 1))
        t = (along - self.arc[i]) / self.len[i]
        foot = self.pts[i] + t * self.seg[i]
        nrm = (1.0 - t) * self.vert[i] + t * self.vert[i + 1]
        return foot, nrm / np.linalg.norm(nrm)

    def to_ab(self, y):
        foot, nrm = self._at(y[0])
        return foot + self.side * math.exp(min(y[1], 0.0)) * nrm  # at most 1 rad across

    def from_ab(self, ab):
        rel = ab[None, :] - self.pts[:-1]
        t = np.clip(np.sum(rel * self.seg, axis=1) / (self.len * self.len), 0.0, 1.0)
        dist = np.linalg.norm(rel - t[:, None] * self.seg, axis=1)
        i = int(np.argmin(dist))
        along = self.arc[i] + t[i] * self.len[i]
        for _ in range(3):  # the foot of the interpolated normal through ab
            foot, nrm = self._at(along)
            tang = np.array([-nrm[1], nrm[0]])
            along += float((ab - foot) @ tang)
        foot, nrm = self._at(along)
        across = float((ab - foot) @ nrm)
        return np.array([along, math.log(max(abs(across), 1e-300))]), (1.0 if across >= 0.0 else -1.0)

    @staticmethod
    def near(chi, r_o, th_o, ab):
        """An _EdgeFrame for (χ, r_V) if ab lies within EDGE_NEAR of the edge (and V outside the
        photon shell), else None."""
        if r_o <= photon_orbit_radii(chi)[1] * 1.01 or not 1e-6 < th_o < math.pi - 1e-6:
            return None
        frame = _EdgeFrame(chi, r_o, th_o, 1.0)
        y, side = frame.from_ab(ab)
        if math.exp(y[1]) > EDGE_NEAR:
            return None
        frame.side = side
        return frame


def _solution(chi, r_o, th_o, ab, r_s, target, leg, basis, cr, miss, x_p, x_v, rot):
    """Assemble the KerrSolution of a converged ray (directions rotated back to the world frame)."""
    ak = chi * M
    lam, eta, _, _, _ = constants_at_viewer(chi, r_o, th_o, ab[0], ab[1])
    th_s = math.atan2(cr.sin_theta, cr.cos_theta)
    ph_s = math.atan2(target[1], target[0])
    n_r, n_th, n_ph = (float(v) for v in zamo_direction(chi, r_s, th_s, lam, eta, cr.sign_r, cr.sign_theta))
    r_hat, th_hat, ph_hat = spherical_basis(th_s, ph_s)
    emit = n_r * r_hat + n_th * th_hat + n_ph * ph_hat
    look = sky_to_world(ab[0], ab[1], th_o, 0.0)
    # redshift between ZAMOs: E_loc = e^{−ν}(E − ωL)
    _, _, _, nu_v, _, _, _, om_v = (float(v) for v in _kerr_scalars(ak, r_o, th_o))
    sig_p, _, a_p, nu_p, e_psi_p, _, e_mu2_p, om_p = (float(v) for v in _kerr_scalars(ak, r_s, th_s))
    redshift = ((1.0 - om_v * lam) / nu_v) / ((1.0 - om_p * lam) / nu_p)
    mag = _magnification(chi, r_o, th_o, ab, r_s, leg,
                         (nu_p, e_psi_p, e_mu2_p, om_p, math.sqrt(a_p / sig_p), th_hat, ph_hat),
                         np.array([n_r, n_th, n_ph]), x_p, x_v, cr.psi)
    back = rot.T
    return KerrSolution(alpha=float(ab[0]), beta=float(ab[1]),
                        psi=math.acos(max(-1.0, min(1.0, math.cos(ab[0]) * math.cos(ab[1])))),
                        look=back @ look, emit=back @ emit, gamma=math.acos(max(-1.0, min(1.0, n_r))),
                        lam=lam, eta=eta, length=cr.affine, time=-cr.t, redshift=redshift,
                        magnification=mag, phase=cr.psi, leg=leg, miss=miss)


def _magnification(chi, r_o, th_o, ab, r_s, leg, frame_p, n_p, x_p, x_v, phase):
    """|dΩ_V/dΩ_P| = D²/D_A² from the crossing's position and time under differences in α and β.

    The deviation ξ between neighbouring rays at r = r_s (world unit-vector change du and time dt) is
    taken to P's ZAMO frame (ξ^(t) = e^ν dt, ξ^(θ) = e^{μ₂} du·θ̂, ξ^(φ) = √(A/Σ) du·φ̂ − e^ψ ω dt; no
    1/sin θ), moved along the ray to ξ^(t) = 0 (ξ′ = ξ − ξ^(t) n, n the photon's direction) and projected
    across n; dA⊥ = |ξ⊥_α × ξ⊥_β| dα dβ and dΩ_V = cos β dα dβ.  Central differences with Richardson
    extrapolation, the step scaled by e^{−ψ_K}, since a ray's sensitivity grows as e^{ψ_K} with its turns.
    """
    e_nu, e_psi, e_mu2, omega, a_over_sig, th_hat, ph_hat = frame_p
    h0 = 1e-4 * math.exp(-phase)

    def state(x):
        crs = [c for c in follow(chi, r_o, th_o, x[0], x[1], r_s) if c.leg == leg]
        return None if not crs else np.append(crs[0].unit(), crs[0].t)

    cols = []
    for i in range(2):
        est = []
        for h in (h0, 0.5 * h0):
            step = np.zeros(2)
            step[i] = h
            plus, minus = state(ab + step), state(ab - step)
            if plus is None or minus is None:
                return math.nan
            est.append((plus - minus) / (2.0 * h))
        d = (4.0 * est[1] - est[0]) / 3.0
        du, dt = d[:3], d[3]
        xi = np.array([0.0, e_mu2 * float(du @ th_hat), a_over_sig * float(du @ ph_hat) - e_psi * omega * dt])
        xi -= e_nu * dt * n_p
        xi -= float(xi @ n_p) * n_p
        cols.append(xi)
    area = float(np.linalg.norm(np.cross(cols[0], cols[1]))) / math.cos(ab[1])
    dist2 = float(np.sum((x_p - x_v) ** 2))
    return dist2 / area if area > 0.0 else math.nan  # area 0: P on top of V
