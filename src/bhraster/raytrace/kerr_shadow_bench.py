"""`bhraster bench kerr-shadow`: the shadow of a spinning hole in a bright shell, the ray tracer against
the analytic critical curve.

Scene: the bright shell of `bhraster bench shadow` (an emissive sphere of radius 400 about the hole) around
a hole of spin χ ∈ SPINS, seen by the ZAMO at r = 30 at each inclination of INCLINATIONS_DEG (from the
spin axis), looking at the hole (60°, 1280 × 720 by default).

Theory: physics.kerr.critical_curve, the edge of the shadow for that finite-distance observer from the
spherical photon orbits (their constants λ, η turned into arrival directions with the observer's ZAMO
tetrad), as ψ_c(ϑ): the angle from −V̂ at position angle ϑ about it (tables.kerr.shadow_edge_angles).

Measured, by the ray tracer's integrator (raytrace/kerr_kernel.py, RK4 on the Hamiltonian equations;
nothing in common with the closed form but the metric):
- the edge: at EDGE_ANGLES position angles, the angle from −V̂ that separates the rays captured by the
  hole from those that reach the shell, bisected to 1e-10 rad, at the tracer's step and at a step four
  times finer (the integration's share of the error). Per case the largest and the mean signed
  difference from ψ_c in pixels of the picture (positive: the traced shadow larger), as the pinhole
  camera maps them (f · Δ tan ψ along the position angle).
- the picture: every pixel centre traced (the tracer's step); a pixel is dark when its ray is captured.
  Against the analytic inside test of its direction: the pixels classified otherwise and their largest
  distance from the curve in pixels, and the shadow's equivalent radius (dark pixels / π)^½ against the
  analytic curve's (the area of its image, a polygon of 2 × CURVE_POINTS vertices), as a relative error.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

from ..errors import InputError

SPINS = (0.5, 0.9, 0.998)
INCLINATIONS_DEG = (17.0, 60.0, 90.0)
VIEWER_R = 30.0
FOV_DEG = 60.0
#: position angles at which the edge is bisected
EDGE_ANGLES = 64
#: points per branch of the analytic curve
CURVE_POINTS = 2048
#: the bisection's bracket about ψ_c (relative) and its steps (1e-10 rad at the end)
BRACKET = 0.1
BISECTIONS = 34


def kerr_shell(spin: float, subdivisions: int = 64):
    """The bright shell (render/shadow_bench.py) around a hole of this spin; a coarse sphere suffices:
    a ray that escapes hits it wherever it leaves."""
    from dataclasses import replace

    from ..render.shadow_bench import bright_shell

    return replace(bright_shell((0,), subdivisions=subdivisions), spin=float(spin))


def viewer_camera(inclination_deg: float, width: int, height: int):
    """The ZAMO at r = VIEWER_R, `inclination_deg` from the spin axis (azimuth 0), looking at the hole."""
    from ..scene import Camera

    th = math.radians(inclination_deg)
    V = (VIEWER_R * math.sin(th), 0.0, VIEWER_R * math.cos(th))
    return Camera(position=V, look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=FOV_DEG, width=width,
                  height=height)


def captured(tracer, dirs) -> np.ndarray:
    """(N,) bool: the rays from the tracer's viewer along ZAMO-frame directions dirs (N, 3) fall into the hole."""
    from .kernel import CAPTURED

    return tracer.trace(dirs)[1][:, 0] == CAPTURED


def traced_edge(spin, inclination_deg, vt, h) -> np.ndarray:
    """ψ (radians) of the shadow's edge at position angles vt, bisected between captured and escaping rays
    of the Kerr tracer at step h. ValueError when the bracket about the analytic edge does not hold."""
    from ..tables.kerr import chart_direction, shadow_edge_angles
    from .kerr_tracer import KerrTracer

    th = math.radians(inclination_deg)
    tracer = KerrTracer(kerr_shell(spin, 8), viewer_camera(inclination_deg, 8, 8), h)
    pc = shadow_edge_angles(spin, VIEWER_R, th, vt)
    lo, hi = pc * (1.0 - BRACKET), pc * (1.0 + BRACKET)
    inner, outer = (captured(tracer, chart_direction(VIEWER_R, th, x, vt)) for x in (lo, hi))
    if not (inner.all() and not outer.any()):
        raise ValueError("the bisection's bracket about the analytic edge does not hold")
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        c = captured(tracer, chart_direction(VIEWER_R, th, mid, vt))
        lo, hi = np.where(c, mid, lo), np.where(c, hi, mid)
    return 0.5 * (lo + hi)


def curve_area_px(spin, inclination_deg, f) -> float:
    """Area (px²) of the analytic edge's image: a pinhole camera looking at −V̂ puts the direction (ψ, ϑ)
    at f tan ψ from the image centre, at position angle ϑ."""
    from ..physics import kerr
    from ..tables.kerr import chart_angles

    th = math.radians(inclination_deg)
    cc = kerr.critical_curve(spin, VIEWER_R, th, n=CURVE_POINTS)
    psi, vt = chart_angles(VIEWER_R, th, kerr.sky_to_world(cc.alpha, cc.beta, th))
    x, y = f * np.tan(psi) * np.cos(vt), f * np.tan(psi) * np.sin(vt)
    return 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


def measure(spin, inclination_deg, width, height, h_fine_factor=4.0) -> dict:
    """The figures of one case (module docstring)."""
    from ..tables.kerr import chart_angles, shadow_edge_angles
    from .kerr_tracer import KerrTracer
    from .tracer import H_STEP

    th = math.radians(inclination_deg)
    f = 0.5 * width / math.tan(math.radians(0.5 * FOV_DEG))  # px per unit of tan ψ (the pinhole camera)
    vt = -math.pi + 2.0 * math.pi * np.arange(EDGE_ANGLES) / EDGE_ANGLES
    pc = shadow_edge_angles(spin, VIEWER_R, th, vt)
    # the shadow's image about the frame's centre: f tan ψ_c, up along cos ϑ and right along sin ϑ
    reach = f * np.tan(pc)
    if (reach * np.abs(np.sin(vt))).max() >= 0.5 * width or (reach * np.abs(np.cos(vt))).max() >= 0.5 * height:
        raise InputError(f"bench kerr-shadow: a {width}x{height} frame does not hold the whole shadow "
                         f"({2.0 * reach.max():.0f} px across); use a larger frame")
    t0 = time.perf_counter()
    edges = {}
    for name, h in (("tracer_step", H_STEP), ("fine_step", H_STEP / h_fine_factor)):
        d = f * (np.tan(traced_edge(spin, inclination_deg, vt, h)) - np.tan(pc))
        edges[name] = {"h": h, "max_abs_px": float(np.abs(d).max()), "mean_px": float(d.mean())}
    t_edge = time.perf_counter() - t0
    t0 = time.perf_counter()
    cam = viewer_camera(inclination_deg, width, height)
    tracer = KerrTracer(kerr_shell(spin), cam, H_STEP)
    dirs = cam.to_static(cam.pixel_directions().reshape(-1, 3))
    dark = captured(tracer, dirs)
    psi, vpix = chart_angles(VIEWER_R, th, dirs)
    pcp = shadow_edge_angles(spin, VIEWER_R, th, vpix)
    inside = psi < pcp
    wrong = dark != inside
    dist = f * np.abs(np.tan(psi) - np.tan(pcp))
    r_eq = math.sqrt(dark.sum() / math.pi)
    r_th = math.sqrt(curve_area_px(spin, inclination_deg, f) / math.pi)
    return {"chi": spin, "inclination_deg": inclination_deg, "edge": edges, "edge_seconds": t_edge,
            "picture": {"width": width, "height": height, "dark_pixels": int(dark.sum()),
                        "misclassified": int(wrong.sum()),
                        "misclassified_max_px": float(dist[wrong].max()) if wrong.any() else 0.0,
                        "r_eq_px": r_eq, "r_theory_px": r_th, "r_eq_rel": r_eq / r_th - 1.0,
                        "r_sampled_px": math.sqrt(inside.sum() / math.pi),
                        "seconds": time.perf_counter() - t0}}


def run(args):
    width, height = args.width, args.height  # (cli/bench.py fills in the default frame)
    t_all = time.perf_counter()
    rows = [measure(chi, incl, width, height) for chi in SPINS for incl in INCLINATIONS_DEG]
    res = {"viewer_radius": VIEWER_R, "fov_deg": FOV_DEG, "edge_angles": EDGE_ANGLES,
           "wall_seconds": time.perf_counter() - t_all, "results": rows}
    if not args.json:
        print(f"Kerr shadow in a bright shell, ZAMO at r = {VIEWER_R:g}, {width}x{height}, {FOV_DEG:g}°: the ray "
              f"tracer against the analytic critical curve (pixels)")
        print(f"{'chi':>6} {'incl':>5} {'edge max':>9} {'edge mean':>10} {'fine max':>9} {'fine mean':>10} "
              f"{'wrong px':>8} {'wrong max':>9} {'r_eq':>9} {'theory':>9} {'rel':>9}")
        for r in rows:
            e, g, p = r["edge"]["tracer_step"], r["edge"]["fine_step"], r["picture"]
            print(f"{r['chi']:6.3f} {r['inclination_deg']:5.0f} {e['max_abs_px']:9.2e} {e['mean_px']:+10.2e} "
                  f"{g['max_abs_px']:9.2e} {g['mean_px']:+10.2e} {p['misclassified']:8d} "
                  f"{p['misclassified_max_px']:9.2e} "
                  f"{p['r_eq_px']:9.3f} {p['r_theory_px']:9.3f} {p['r_eq_rel']:+9.2e}")
    print(json.dumps(res))
    return 0
