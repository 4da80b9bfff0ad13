"""`bhraster bench photometry [--json] [--width W --height H] [--size S]`: the physical disc's luminance
against Planck's law at the exact frequency shift (docs/photometry.md, "Validation").

Renders disc-classic (radiance "blackbody") and reads the linear image at four disc points: the
temperature peak and r = 14, each on the approaching (φ = −90°) and receding (φ = +90°) side, each
paired with the disc point seen exactly at its pixel's centre (Newton iterations on the projection's
pixel coordinates). The expected luminance Y(g·T)/Y(6500 K) comes from outside the renderer: Planck's
law integrated against the CIE 1931 ȳ table, g = the exact solver's static redshift × the Doppler
factor 1/(γ(1 − β·n)) of gas on circular geodesics (β = 1/sqrt(2(r − 1)) along φ̂), n the direction
in which the exact ray leaves the point (angle γ from P̂ in the plane O–P–V, turned towards V).
"""

from __future__ import annotations

import json

import numpy as np

#: Rec. 709 luminance weights of linear sRGB.
LUMA = np.array([0.2126, 0.7152, 0.0722])
#: Probe points: (radius or "peak", azimuth in degrees, label).
PROBES = (("peak", -90.0, "inner peak, approaching"), ("peak", 90.0, "inner peak, receding"),
          (14.0, -90.0, "outer edge, approaching"), (14.0, 90.0, "outer edge, receding"))
#: Ratios reported: (numerator probe, denominator probe, label).
RATIOS = ((0, 2, "inner / outer, approaching"), (1, 3, "inner / outer, receding"),
          (0, 1, "approaching / receding, peak"), (2, 3, "approaching / receding, edge"))


def planck_luminance(temperature) -> np.ndarray:
    """Photopic luminance ∫ B_λ(T) ȳ(λ) dλ (CIE 1931 2°, trapezoid on its 1 nm table) of black bodies at
    T (kelvin), in W m⁻² sr⁻¹ × (ȳ units)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import colour

    cmf = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    lam_nm = np.asarray(cmf.wavelengths, float)
    ybar = np.asarray(cmf.values, float)[:, 1]
    h, c, k = 6.62607015e-34, 2.99792458e8, 1.380649e-23
    lam = lam_nm[None, :] * 1e-9
    t = np.atleast_1d(np.asarray(temperature, float))[:, None]
    b = 2 * h * c ** 2 / lam ** 5 / np.expm1(h * c / (lam * k * t))
    return np.trapezoid(b * ybar[None, :], lam_nm * 1e-9, axis=1)


def keplerian_doppler(pos, n) -> np.ndarray:
    """Doppler factor 1/(γ(1 − β·n)) of gas on a circular geodesic at world points pos (..., 3), z = 0,
    moving counter-clockwise about +z at the static-frame speed β = 1/sqrt(2(r − 1)), emission direction n."""
    r = np.linalg.norm(pos, axis=-1)
    phi_hat = np.stack([-pos[..., 1], pos[..., 0], np.zeros_like(r)], -1) / r[..., None]
    beta = (1.0 / np.sqrt(2.0 * (r - 1.0)))[..., None] * phi_hat
    lorentz = 1.0 / np.sqrt(1.0 - np.sum(beta ** 2, -1))
    return 1.0 / (lorentz * (1.0 - np.sum(beta * n, -1)))


def exact_frequency_ratio(pos, viewer, doppler: bool = True) -> np.ndarray:
    """g = static redshift × Keplerian Doppler factor (doppler=False: the static redshift alone) of
    order-0 light from disc points pos (N, 3), z = 0, to the static viewer (3,): the exact solver's
    redshift and γ; the light leaves P at angle γ from P̂ in the plane O–P–V, turned towards V."""
    from ..physics import solve_rays

    v = np.asarray(viewer, float)
    p = np.linalg.norm(pos, axis=1)
    ph, vh = pos / p[:, None], v / np.linalg.norm(v)
    sol = solve_rays(p, np.arccos(np.clip(ph @ vh, -1.0, 1.0)), np.linalg.norm(v), 0)
    e = vh[None, :] - (ph @ vh)[:, None] * ph
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    n = np.cos(sol.gamma)[:, None] * ph + np.sin(sol.gamma)[:, None] * e
    return sol.redshift * (keplerian_doppler(pos, n) if doppler else 1.0)


def disc_points(r, phi) -> np.ndarray:
    """World points (..., 3) of the disc plane z = 0 at radius r and azimuth φ (radians)."""
    return np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros_like(r)], -1)


def pixel_centre_points(renderer, camera, r, phi, iterations: int = 4):
    """(pixel indices (N, 2) int, r', φ'): the pixel each disc point (r, φ) falls in and the disc point
    seen at that pixel's centre (Newton on the projection's pixel coordinates, finite differences)."""
    ij = np.floor(renderer.project_points(disc_points(r, phi), camera)["pixel"]).astype(int)
    r, phi = np.array(r, float), np.array(phi, float)
    for _ in range(iterations):
        h = 1e-3
        p0 = renderer.project_points(disc_points(r, phi), camera)["pixel"]
        pr = renderer.project_points(disc_points(r + h, phi), camera)["pixel"]
        pf = renderer.project_points(disc_points(r, phi + h), camera)["pixel"]
        jac = np.stack([(pr - p0) / h, (pf - p0) / h], -1)
        step = np.linalg.solve(jac, (ij + 0.5 - p0)[..., None])[..., 0]
        r, phi = r + step[:, 0], phi + step[:, 1]
    return ij, r, phi


def measure(width: int, height: int, size: str = "default") -> dict:
    """Luminances (image and closed form) at the probes and their ratios, for disc-classic at W×H."""
    from ..assets.disc import R_PEAK, disc_temperature
    from ..scene.builtin.paper import disc_classic
    from ..tables import get_tables
    from .renderer import Renderer

    scene, cam = disc_classic(width, height)
    r = Renderer(tables=get_tables(orders=tuple(scene.orders), size=size))
    r0 = np.array([R_PEAK if p[0] == "peak" else p[0] for p in PROBES], float)
    ij, rad, phi = pixel_centre_points(r, cam, r0, np.radians([p[1] for p in PROBES]))
    image = r.render(scene, cam)
    got = (image @ LUMA)[ij[:, 1], ij[:, 0]] / scene.exposure
    g = exact_frequency_ratio(disc_points(rad, phi), cam.position)
    temp = disc_temperature(rad)
    want = planck_luminance(g * temp) / planck_luminance(6500.0)
    probes = [{"probe": lab, "r": float(a), "phi_deg": float(np.degrees(b)), "pixel": [int(x) for x in p],
               "temperature": float(t), "g": float(gg), "luminance": float(u), "expected": float(w),
               "error": float(u / w - 1)}
              for (_, _, lab), a, b, p, t, gg, u, w in zip(PROBES, rad, phi, ij, temp, g, got, want)]
    ratios = [{"ratio": lab, "image": float(got[a] / got[b]), "expected": float(want[a] / want[b]),
               "error": float((got[a] / got[b]) / (want[a] / want[b]) - 1)} for a, b, lab in RATIOS]
    return {"scene": "disc-classic", "width": width, "height": height, "tables": size, "probes": probes,
            "ratios": ratios, "max_ratio_error": max(abs(x["error"]) for x in ratios), "target": 0.02}


def run(args) -> int:
    res = measure(args.width, args.height, args.size)
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"disc-classic at {res['width']}×{res['height']} ({res['tables']} tables): linear luminance relative "
          f"to 6500 K at rest vs Y(g·T) from Planck × CIE ȳ, g from the exact solver")
    print(f"{'probe':<26} {'r':>6} {'T (K)':>7} {'g':>6} {'image':>8} {'expected':>8} {'error':>8}")
    for p in res["probes"]:
        print(f"{p['probe']:<26} {p['r']:6.2f} {p['temperature']:7.0f} {p['g']:6.3f} {p['luminance']:8.4f} "
              f"{p['expected']:8.4f} {100 * p['error']:7.3f}%")
    print(f"{'ratio':<30} {'image':>8} {'expected':>8} {'error':>8}")
    for x in res["ratios"]:
        print(f"{x['ratio']:<30} {x['image']:8.4f} {x['expected']:8.4f} {100 * x['error']:7.3f}%")
    print(json.dumps(res))
    return 0
