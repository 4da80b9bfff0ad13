"""`bhraster bench kerr-tables`: the per-viewer Kerr tables against the closed-form two-point solver.

For each spin χ ∈ {0.5, 0.9, 0.998} and a ZAMO viewer at r = 30 (inclinations 60° and 85°), the tables
of orders 0 and 1 are built at their default size (the build time and memory are reported: they are
paid each time the viewer moves to another radius or inclination), then random points P (r from 1.5
to 40, log-uniform, random directions) are looked up (tables.kerr.project) and solved exactly
(physics.kerr_rays.solve_kerr). Reported per spin, inclination and order, for the points where both
give an image: the image's angular error in pixels of a 640-pixel, 60° picture (median, p99, max), the
share whose image is another one than the solver's (farther than 4e-3 rad: next to a caustic), the
share the tables miss, and the median errors of the emission direction, redshift and magnification.

The forward check (`forward`) needs no solver: rays are shot back from the viewer (tables/kerr_build.py's
RK4 kernel, the one that builds the tables, at a step four times finer) uniformly over the sky within
FORWARD_CAP shadow radii of the hole's centre, and as many again in the band within FORWARD_BAND of the
shadow's edge, where the images of order 1 lie; each crossing of FORWARD_RADII is a point P whose image
of that ray's order must be the ray's own direction. Reported per order, for the lookup refined on the
forward table (tables/kerr_forward.py; tables.kerr.project's default, as in the solver comparison):
the share of the points whose image the refinement replaced (tables.kerr.REFINE_APART_RAD), the share
of crossings the tables miss, the median and p99 angular error in pixels, the shares beyond 1 and 5
pixels, the cone about the axis O–V (the angle of P from it, p99 over the crossings off by more than a
pixel) that holds those errors — next to the axis a point has several images of one order (the caustic
of a spinning hole) and the tables keep one — and the share off by more than a pixel farther than
AXIS_CONE_DEG from it; then the share off by more than a pixel of the tables alone (refine False).
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np

SPINS = (0.5, 0.9, 0.998)
INCLINATIONS_DEG = (60.0, 85.0)
R_VIEWER = 30.0
#: pixels per radian at the centre of a 640-pixel picture with a 60° field of view
PX_PER_RAD = 320.0 / math.tan(math.radians(30.0))
#: farther than this (radians) the tables hold another image of the point than the solver
OTHER_IMAGE_RAD = 4e-3
#: forward check: sky cap (in shadow radii ψ_c) and edge band (|ψ/ψ_c − 1|) sampled, rays in each, the radii
FORWARD_CAP = 4.0
FORWARD_BAND = 0.1
FORWARD_RAYS = 20000
FORWARD_RADII = np.geomspace(1.5, 40.0, 8)
#: forward check: crossings off by more than a pixel farther than this from the axis O–V are counted apart
AXIS_CONE_DEG = 20.0


def forward_rays(chi, kt, n_rays=FORWARD_RAYS, seed=0):
    """The forward check's rays (module docstring) for tables kt, shot with spin chi: (crossing records
    (M, CROSS_CHANNELS), each crossing's ray direction (M, 3))."""
    from . import kerr_build as KB
    from .kerr import chart_direction, shadow_edge_angles, table_viewer

    rng = np.random.default_rng(seed)
    V = table_viewer(kt.r_v, kt.theta_v)[0]
    vt = rng.uniform(-math.pi, math.pi, 2 * n_rays)
    pc = shadow_edge_angles(chi, kt.r_v, kt.theta_v, vt)
    # the cap uniform in solid angle (1 − cos ψ uniform), then the band uniform in ψ
    cap = np.arccos(1.0 - rng.uniform(0.0, 1.0, n_rays) * (1.0 - np.cos(FORWARD_CAP * pc[:n_rays])))
    band = pc[n_rays:] * (1.0 + rng.uniform(-FORWARD_BAND, FORWARD_BAND, n_rays))
    dirs = chart_direction(kt.r_v, kt.theta_v, np.concatenate([cap, band]), vt)
    out = np.zeros((len(dirs), len(FORWARD_RADII), 2, KB.CROSS_CHANNELS))
    KB.shoot(chi, V, np.ascontiguousarray(dirs), FORWARD_RADII, 0.005, 2.0 * math.pi, out)
    return out.reshape(-1, KB.CROSS_CHANNELS), np.repeat(dirs, len(FORWARD_RADII) * 2, axis=0)


def forward(chi, kt, n_rays=FORWARD_RAYS, seed=0, refine=True, rays=None) -> dict:
    """The forward check of tables kt (module docstring): order -> its figures, of the lookup refined on
    the forward table (tables.kerr.project's default) or of the tables alone (refine False). rays: the
    output of forward_rays to look up (else shot here from chi, n_rays, seed)."""
    from .kerr import point_coords, project, table_viewer

    c, d = forward_rays(chi, kt, n_rays, seed) if rays is None else rays
    V, _, up, right = table_viewer(kt.r_v, kt.theta_v)
    res = {}
    for k in (0, 1):
        sel = (c[:, 10] > 0.5) & (np.floor(c[:, 3] / math.pi) == k)
        P = c[sel, 0:3]
        got = project(kt, P, k, refine=refine)
        ok = got["ok"]
        px = np.arccos(np.clip(np.sum(got["sky"][ok] * d[sel][ok], axis=1), -1.0, 1.0)) * PX_PER_RAD
        _, phi_p, _, _ = point_coords(P[ok], V, up, right)
        axis = np.degrees(np.minimum(phi_p, math.pi - phi_p))  # angle from the axis O–V
        off = px > 1.0
        res[k] = {"crossings": int(sel.sum()), "missing_share": float(np.mean(~ok)) if len(ok) else math.nan,
                  "refined_share": float(np.mean(got["refined"])) if len(ok) else math.nan,
                  "px_median": float(np.median(px)) if len(px) else math.nan,
                  "px_p99": float(np.percentile(px, 99)) if len(px) else math.nan,
                  "over_1px_share": float(np.mean(off)) if len(px) else math.nan,
                  "over_5px_share": float(np.mean(px > 5.0)) if len(px) else math.nan,
                  "axis_cone_deg": float(np.percentile(axis[off], 99)) if off.any() else 0.0,
                  "over_1px_outside_share": float(np.mean(off & (axis > AXIS_CONE_DEG))) if len(px) else math.nan}
    return res


def _solve(args):
    from ..physics.kerr_rays import solve_kerr

    chi, p, v, k = args
    sol = solve_kerr(chi, p, v, k)
    if sol is None:
        return None
    return sol.look, sol.emit, sol.redshift, sol.magnification


def _row(chi, incl, k, n, kt, P, sols, fwd, fwd_tables) -> dict:
    """One row of the benchmark: the tables' images of order k of the points P against the solver's."""
    from .kerr import project

    got = project(kt, P, k)
    ang, emit, f, mag, missing, solved = [], [], [], [], 0, 0
    for i, s in enumerate(sols):
        if s is None:
            continue
        solved += 1
        if not got["ok"][i]:
            missing += 1
            continue
        look, e, red, mu = s
        ang.append(math.acos(min(1.0, float(look @ got["sky"][i]))))
        emit.append(math.acos(min(1.0, float(e @ got["emit"][i]))))
        f.append(abs(got["redshift"][i] / red - 1.0))
        mag.append(abs(got["magnification"][i] / mu - 1.0))
    ang = np.array(ang)
    same = ang <= OTHER_IMAGE_RAD
    px = ang[same] * PX_PER_RAD
    pick = lambda a: np.array(a)[same] if len(a) else np.array([math.nan])  # noqa: E731
    return {"chi": chi, "inclination_deg": incl, "order": k, "points": n, "solved": solved,
            "missing_share": missing / max(solved, 1),
            "other_image_share": float(np.mean(~same)) if len(ang) else math.nan,
            "px_median": float(np.median(px)) if len(px) else math.nan,
            "px_p99": float(np.percentile(px, 99)) if len(px) else math.nan,
            "px_max": float(px.max()) if len(px) else math.nan,
            "emission_median_rad": float(np.nanmedian(pick(emit))),
            "redshift_median_rel": float(np.nanmedian(pick(f))),
            "magnification_median_rel": float(np.nanmedian(pick(mag))),
            "build_seconds": kt.build_seconds, "table_mib": kt.nbytes / 2 ** 20, "rays": kt.rays,
            "forward": fwd[k], "forward_tables": fwd_tables[k]}


def run(args):
    import multiprocessing

    from .kerr import build_kerr_tables

    n = int(args.points) if args.points != 1_000_000 else 200
    rng = np.random.default_rng(23)
    workers = max(1, min(len(os.sched_getaffinity(0)), 8))
    rows = []
    t_all = time.perf_counter()
    # one pool of solver processes for the whole run (each spawn imports the package anew)
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        for chi in SPINS:
            for incl in INCLINATIONS_DEG:
                th = math.radians(incl)
                V = R_VIEWER * np.array([math.sin(th), 0.0, math.cos(th)])
                kt = build_kerr_tables(chi, R_VIEWER, th, orders=(0, 1))
                rays = forward_rays(chi, kt)  # shot once for both lookups
                fwd, fwd_tables = forward(chi, kt, rays=rays), forward(chi, kt, refine=False, rays=rays)
                r = np.exp(rng.uniform(math.log(1.5), math.log(40.0), n))
                u = rng.normal(size=(n, 3))
                P = r[:, None] * u / np.linalg.norm(u, axis=1, keepdims=True)
                for k in (0, 1):
                    sols = pool.map(_solve, [(chi, P[i], V, k) for i in range(n)], chunksize=4)
                    rows.append(_row(chi, incl, k, n, kt, P, sols, fwd, fwd_tables))
    res = {"viewer_radius": R_VIEWER, "px_per_rad": PX_PER_RAD, "workers": workers,
           "forward_rays": 2 * FORWARD_RAYS, "forward_radii": FORWARD_RADII.tolist(),
           "wall_seconds": time.perf_counter() - t_all, "results": rows}
    if not args.json:
        print(f"Kerr viewer tables vs solve_kerr: {n} points per case, viewer r = {R_VIEWER:g}; pixels of a "
              f"640 px, 60° picture")
        print(f"{'chi':>6} {'incl':>5} {'k':>2} {'solved':>6} {'miss':>6} {'other':>6} {'px med':>7} {'px p99':>7} "
              f"{'px max':>7} {'emit':>8} {'f':>8} {'mag':>7} {'build s':>7} {'MiB':>5}")
        for s in rows:
            print(f"{s['chi']:6.3f} {s['inclination_deg']:5.0f} {s['order']:2d} {s['solved']:6d} "
                  f"{s['missing_share']:6.3f} {s['other_image_share']:6.3f} {s['px_median']:7.3f} {s['px_p99']:7.3f} "
                  f"{s['px_max']:7.3f} {s['emission_median_rad']:8.1e} {s['redshift_median_rel']:8.1e} "
                  f"{s['magnification_median_rel']:7.3f} {s['build_seconds']:7.1f} {s['table_mib']:5.0f}")
        print(f"forward check: {2 * FORWARD_RAYS} rays per case crossing r = "
              f"{', '.join(f'{r:.3g}' for r in FORWARD_RADII)}")
        print(f"{'chi':>6} {'incl':>5} {'k':>2} {'cross':>7} {'miss':>6} {'refined':>7} {'px med':>7} {'px p99':>7} "
              f"{'>1px':>6} {'>5px':>6} {'cone':>5} {'>1px out':>8} {'tables >1px':>11}")
        for s in rows:
            f = s["forward"]
            print(f"{s['chi']:6.3f} {s['inclination_deg']:5.0f} {s['order']:2d} {f['crossings']:7d} "
                  f"{f['missing_share']:6.3f} {f['refined_share']:7.3f} {f['px_median']:7.3f} {f['px_p99']:7.2f} "
                  f"{f['over_1px_share']:6.3f} {f['over_5px_share']:6.3f} {f['axis_cone_deg']:5.1f} "
                  f"{f['over_1px_outside_share']:8.4f} {s['forward_tables']['over_1px_share']:11.3f}")
    print(json.dumps(res))
    return 0
