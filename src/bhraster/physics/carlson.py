"""Carlson's symmetric elliptic integral R_F and the Legendre forms built on it.

All functions are numba-compiled scalar kernels (float64).  Reference: B. C. Carlson,
"Numerical computation of real or complex elliptic integrals", Numer. Algorithms 10 (1995),
and DLMF §19.16, §19.36 (duplication algorithm).
"""

import math

import numba as nb

_RF_TOL = 2.5e-3  # (3 r)^(1/6) for r ~ 1e-16 (Carlson 1995): relative error of the 5th-order series < 1e-16


@nb.njit(cache=True, error_model="numpy")
def rf(x, y, z):
    """Carlson R_F(x, y, z) = 1/2 ∫_0^∞ dt / sqrt((t+x)(t+y)(t+z)), for x, y, z ≥ 0, at most one 0.

    Carlson (1995) §2: the number of duplication steps is fixed by Q = (3r)^(-1/6) max|A0 − x| at the
    start (stop once 4^(-n) Q < |A_n|), and the series variables follow from the starting values,
    X = (A0 − x)/(4^n A_n), so the loop holds three square roots and no division.
    """
    a0 = (x + y + z) / 3.0
    q = max(abs(a0 - x), abs(a0 - y), abs(a0 - z)) / _RF_TOL
    a = a0
    xn, yn, zn = x, y, z
    f = 1.0  # 4^(-n)
    for _ in range(60):
        if q * f < abs(a):
            break
        sx = math.sqrt(xn)
        sy = math.sqrt(yn)
        sz = math.sqrt(zn)
        lam = sx * (sy + sz) + sy * sz
        xn = 0.25 * (xn + lam)
        yn = 0.25 * (yn + lam)
        zn = 0.25 * (zn + lam)
        a = 0.25 * (a + lam)
        f *= 0.25
    dx = (a0 - x) * f / a
    dy = (a0 - y) * f / a
    dz = -(dx + dy)
    e2 = dx * dy - dz * dz
    e3 = dx * dy * dz
    return (1.0 - 0.1 * e2 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / math.sqrt(a)


@nb.njit(cache=True, error_model="numpy")
def ell_f(sin_t, cos_t, k2, kp2):
    """Incomplete elliptic integral of the first kind F(θ, k) for θ ∈ [0, π/2].

    Takes sin θ, cos θ (each given accurately by the caller), k² and k'² = 1 − k² (also given
    accurately, so that Δ² = k'² + k² cos² θ suffers no cancellation near k → 1, θ → π/2).
    """
    return sin_t * rf(cos_t * cos_t, kp2 + k2 * cos_t * cos_t, 1.0)


@nb.njit(cache=True, error_model="numpy")
def ell_k(kp2):
    """Complete elliptic integral of the first kind K(k) = R_F(0, k'², 1)."""
    return rf(0.0, kp2, 1.0)
