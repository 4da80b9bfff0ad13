"""Thin accretion disc in the equatorial plane (part of the paper's Fig. 17; Table 3 scene 7,
23,200 triangles).

Fig. 17 camera: horizontal field of view 60 deg, viewer at ``v = 10`` (a viewer a little above the
plane, e.g. ``(10 cos 10deg, 0, 10 sin 10deg)``, sees the disc's far side lensed over the hole;
the built-in scenes disc and fig17 (bhraster.scene.builtin.paper) use that viewer and ``r_out = 8`` so that the whole disc lies inside
the viewer's radius - with the default ``r_out = 15`` the viewer hovers over the disc).

Geometry: an annulus in the x-y plane (z = 0) from ``r_in = 3`` (the ISCO) to ``r_out`` (default
15), ``n_r`` radial intervals (geometric spacing, finer near the hole) times ``n_phi`` azimuthal
intervals, two triangles per cell: ``2 n_r n_phi`` triangles; the default 58 x 200 gives exactly
23,200. Vertices: ``(n_r + 1) n_phi`` (rings wrap without a seam). Normals +z, triangles CCW seen
from +z; the disc is meant to be drawn two-sided.

Temperature: Novikov-Thorne / Page-Thorne (1974) thin disc around a Schwarzschild hole, local
effective temperature ``T(r) = T_peak (F(r) / F_max)^(1/4)``, with :func:`page_thorne_flux`.
``F`` is zero at the ISCO (zero-torque inner boundary) and peaks at r = 4.775 r_s (9.55 M).
``T_peak`` defaults to 10,000 K. This is the temperature in the rest frame of the orbiting gas;
the renderer applies the Doppler and gravitational shifts.

Velocity: gas on circular geodesics. Its 3-velocity measured by the local static observer is
``beta(r) phi_hat`` with ``beta(r) = sqrt(M / (r - 2M)) = 1 / sqrt(2 (r - 1))`` for r_s = 2M = 1
(beta = 1/2 at the ISCO, 1 at the photon sphere r = 1.5), ``phi_hat = (-sin phi, cos phi, 0)``
(counter-clockwise seen from +z; ``direction=-1`` reverses it). The gas's world line is
``Mesh.motion``, a stationary Keplerian ``bhraster.scene.motion.Rotation`` (Ω = sqrt(M/r³)): the
renderers take the emitter's 4-velocity from it (the disc is rotating matter, no special
case); ``mesh.motion.beta_at(positions)`` gives the 3-velocities (units of c, per vertex).
The Lorentz factor is ``1 / sqrt(1 - beta^2)``.
"""

from __future__ import annotations

import functools

import numpy as np

from ..scene.geometry import Geometry
from ..scene.objects import Material, Mesh

R_ISCO = 3.0
_M = 0.5  # mass in units of the Schwarzschild radius (r_s = 2M = 1)


def page_thorne_flux(r, mdot: float = 1.0, spin: float = 0.0) -> np.ndarray:
    """Page-Thorne flux F(r) emitted from each face of a thin disc around a hole of spin χ = ``spin``
    (prograde disc), in units G = c = 1 with r_s = 2M = 1 (so M = 1/2); zero inside the ISCO (3 for
    χ = 0, bhraster.physics.kerr.isco_radius).

    χ = 0, with x = sqrt(r/M) and x0 = sqrt(6) (the ISCO):

        F = 3 mdot / (8 pi M^2) * 1 / (x^4 (x^3 - 3x))
            * [ x - x0 - (sqrt3/2) ln((x - sqrt3)/(x0 - sqrt3)) + (sqrt3/2) ln((x + sqrt3)/(x0 + sqrt3)) ]

    (Page & Thorne 1974 eq. 15n with a = 0; the roots of x^3 - 3x are 0, +-sqrt3). χ > 0: the same
    equation with a* = χ, x0 = sqrt(r_isco/M) and x1, x2, x3 the roots of x^3 - 3x + 2a* = 0
    (x_i = 2 cos(arccos(a*)/3 - pi/3), 2 cos(arccos(a*)/3 + pi/3), -2 cos(arccos(a*)/3)):

        F = 3 mdot / (8 pi M^2) * 1 / (x^4 (x^3 - 3x + 2a*)) * [ x - x0 - (3/2) a* ln(x/x0)
            - sum_i 3 (x_i - a*)^2 / (x_i (x_i - x_j)(x_i - x_k)) ln((x - x_i)/(x0 - x_i)) ].

    Far out it tends to the Newtonian 3 G M mdot / (8 pi r^3) (1 - sqrt(r_in / r))."""
    r = np.asarray(r, dtype=np.float64)
    if spin == 0.0:
        x = np.sqrt(np.maximum(r, R_ISCO) / _M)
        x0 = np.sqrt(R_ISCO / _M)
        s3 = np.sqrt(3.0)
        br = (x - x0 - 0.5 * s3 * np.log((x - s3) / (x0 - s3))
              + 0.5 * s3 * np.log((x + s3) / (x0 + s3)))
        f = 3.0 * mdot / (8.0 * np.pi * _M ** 2) * br / (x ** 4 * (x ** 3 - 3.0 * x))
        return np.where(r > R_ISCO, np.maximum(f, 0.0), 0.0)
    from ..physics.kerr import check_spin, isco_radius

    a = check_spin(spin)
    r_in = isco_radius(a)
    x = np.sqrt(np.maximum(r, r_in) / _M)
    x0 = np.sqrt(r_in / _M)
    third = np.arccos(a) / 3.0
    roots = (2.0 * np.cos(third - np.pi / 3.0), 2.0 * np.cos(third + np.pi / 3.0), -2.0 * np.cos(third))
    br = x - x0 - 1.5 * a * np.log(x / x0)
    for i, xi in enumerate(roots):
        xj, xk = (roots[j] for j in range(3) if j != i)
        br = br - 3.0 * (xi - a) ** 2 / (xi * (xi - xj) * (xi - xk)) * np.log((x - xi) / (x0 - xi))
    f = 3.0 * mdot / (8.0 * np.pi * _M ** 2) * br / (x ** 4 * (x ** 3 - 3.0 * x + 2.0 * a))
    return np.where(r > r_in, np.maximum(f, 0.0), 0.0)


@functools.lru_cache(maxsize=16)
def peak_flux(spin: float = 0.0) -> tuple[float, float]:
    """(radius, value) of the maximum of page_thorne_flux(r, spin=spin): Schwarzschild radii, flux for
    mdot = 1 (found once per spin)."""
    from scipy.optimize import minimize_scalar

    from ..physics.kerr import isco_radius

    r_in = R_ISCO if spin == 0.0 else isco_radius(spin)
    res = minimize_scalar(lambda r: -page_thorne_flux(r, spin=spin), bounds=(r_in, 20.0), method="bounded",
                          options={"xatol": 1e-10})
    return float(res.x), float(page_thorne_flux(res.x, spin=spin))


#: Radius of the flux (and temperature) maximum around a Schwarzschild hole, in Schwarzschild radii
#: (~4.775; 9.55 M), and the flux there.
R_PEAK, F_MAX = peak_flux()


def disc_temperature(r, t_peak: float = 10000.0, spin: float = 0.0) -> np.ndarray:
    """Local effective temperature T = t_peak (F(r)/F_max)^(1/4) in kelvin (0 inside the ISCO), F the
    Page-Thorne flux around a hole of spin χ = ``spin`` and F_max its maximum."""
    f_max = peak_flux(float(spin))[1]
    return t_peak * (page_thorne_flux(r, spin=spin) / f_max) ** 0.25


def keplerian_beta(r) -> np.ndarray:
    """Speed (units of c) of a circular geodesic at radius r, measured by the local static observer:
    1 / sqrt(2 (r - 1)) for r_s = 1 (inf for r <= 1; > 1 inside the photon sphere: no orbit)."""
    r = np.asarray(r, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r > 1.0, 1.0 / np.sqrt(2.0 * (r - 1.0)), np.inf)


def accretion_disc(r_in: float | None = None, r_out: float = 15.0, n_r: int = 58, n_phi: int = 200,
                   t_peak: float = 10000.0, direction: int = 1, z: float = 0.0,
                   spacing: str = "geometric", spin: float = 0.0) -> Mesh:
    """The emissive disc mesh: ``2 n_r n_phi`` triangles (default 23,200) with per-vertex
    ``temperatures`` (kelvin, gas rest frame) and the Keplerian flow as its motion. ``uvs`` = (normalised
    radius (r - r_in)/(r_out - r_in), phi / 2 pi) - discontinuous across phi = 0 (no seam duplicates);
    use them only for smooth effects. ``spacing``: "geometric" (default) or "linear" in r.
    ``spin``: the hole's χ (Kerr: prograde Keplerian gas, Page-Thorne flux of that spin, r_in defaults
    to its ISCO; the default r_in is 3 for χ = 0)."""
    from ..physics.kerr import isco_radius, photon_orbit_radii

    if spin != 0.0 and direction < 0:
        raise ValueError("a retrograde disc around a spinning hole is not built in (its flux law differs)")
    if r_in is None:
        r_in = R_ISCO if spin == 0.0 else isco_radius(spin)
    r_photon = 1.5 if spin == 0.0 else photon_orbit_radii(spin)[0 if direction >= 0 else 1]
    if r_in <= r_photon:
        raise ValueError(f"no circular orbits inside the photon orbit r = {r_photon:.6g}")
    if spacing == "geometric":
        rr = np.geomspace(r_in, r_out, n_r + 1)
    else:
        rr = np.linspace(r_in, r_out, n_r + 1)
    ph = np.arange(n_phi) * (2.0 * np.pi / n_phi)
    R, PH = np.meshgrid(rr, ph, indexing="ij")  # (n_r+1, n_phi)
    pos = np.stack([R * np.cos(PH), R * np.sin(PH), np.full_like(R, z)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_r), np.arange(n_phi), indexing="ij")
    jn = (j + 1) % n_phi
    a = (i * n_phi + j).ravel()
    b = ((i + 1) * n_phi + j).ravel()
    c = ((i + 1) * n_phi + jn).ravel()
    d = (i * n_phi + jn).ravel()
    idx = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    from ..scene.motion import keplerian_flow

    flow = keplerian_flow(1 if direction >= 0 else -1, spin=spin).bind(pos, "accretion disc")
    temp = disc_temperature(R.ravel(), t_peak, spin=spin)
    uv = np.stack([((R - r_in) / (r_out - r_in)).ravel(), (PH / (2 * np.pi)).ravel()], 1)
    nrm = np.tile([0.0, 0.0, 1.0], (len(pos), 1))
    return Mesh(Geometry(pos, idx, normals=nrm, uvs=uv, temperatures=temp), Material(temperature=None, emissive=True),
                motion=flow)
