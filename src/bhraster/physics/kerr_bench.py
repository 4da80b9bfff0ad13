"""`bhraster bench kerr`: the Kerr two-point solver against the independent ODE integrator.

For each spin, random and stress points P (near the photon shell, near the horizon, inside the
ergosphere, next to the poles) seen by ZAMO viewers V; each ray solve_kerr finds is launched from V
with kerr.ray_ode (DOP853, 1e-12) and followed to its crossing of r = |P|.  Reported per spin and
kind of point: the arrival-direction error (the change of (α, β) that would make the ODE's ray hit P,
through the solver's Jacobian), the emission-direction error at P, the relative redshift, length
and time errors, the rays not found, and the solver's time per ray.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time

import numpy as np

from . import kerr
from . import kerr_rays as kr

SPINS = (0.5, 0.9, 0.998)
KINDS = ("random", "shell", "horizon", "ergosphere", "poles")


def _unit(rng):
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


def sample(chi, n, seed):
    """n cases (kind, x_p, x_v, order) for spin χ: 40 % random, 15 % each stress kind."""
    rng = np.random.default_rng(seed)
    r_h = kerr.horizon_radius(chi)
    pro, retro = kerr.photon_orbit_radii(chi)
    out = []
    for i in range(n):
        kind = KINDS[0] if i % 20 < 8 else KINDS[1 + (i % 20 - 8) // 3]
        th_v = math.radians(rng.uniform(5.0, 175.0))
        r_v = rng.uniform(5.0, 60.0)
        order = int(rng.integers(0, 2))
        if kind == "random":
            x_p = _unit(rng) * rng.uniform(r_h + 0.3, 40.0)
        elif kind == "shell":  # rays that wind close to the spherical photon orbits
            x_p = _unit(rng) * rng.uniform(max(pro - 0.1, r_h + 0.05), retro + 0.5)
            order = int(rng.integers(0, 4))
        elif kind == "horizon":
            x_p = _unit(rng) * r_h * (1.0 + 10 ** rng.uniform(-4.0, -1.0))
            order = 0
        elif kind == "ergosphere":
            th = math.radians(rng.uniform(60.0, 120.0))
            r_e = float(kerr.ergosphere_radius(chi, th))
            r = rng.uniform(r_h * 1.001, r_e)
            ph = rng.uniform(-math.pi, math.pi)
            x_p = r * np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
        else:  # next to the poles: P within 1° of the axis, and the viewer too for half of them
            th = math.radians(10 ** rng.uniform(-3.0, 0.0))
            th = th if rng.random() < 0.5 else math.pi - th
            ph = rng.uniform(-math.pi, math.pi)
            r = rng.uniform(r_h + 0.5, 30.0)
            x_p = r * np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
            if rng.random() < 0.5:
                th_v = math.radians(rng.uniform(0.5, 2.0))
        x_v = r_v * np.array([math.sin(th_v), 0.0, math.cos(th_v)])
        out.append((kind, x_p, x_v, order))
    return out


def zamo_direction_of(chi, coords, momentum):
    """World unit vector of the propagation direction, in the local ZAMO frame, of a photon with
    covariant momentum p_μ at Boyer–Lindquist (t, r, θ, φ); and its ZAMO-measured energy."""
    _, r, th, ph = coords
    _, _, _, e_nu, e_psi, e_mu1, e_mu2, omega = (float(v) for v in kerr._kerr_scalars(chi * kerr.M, r, th))
    energy = (-momentum[0] - omega * momentum[3]) / e_nu
    n = np.array([momentum[1] / e_mu1, momentum[2] / e_mu2, momentum[3] / e_psi]) / energy
    r_hat, th_hat, ph_hat = kerr.spherical_basis(th, ph)
    return n[0] * r_hat + n[1] * th_hat + n[2] * ph_hat, energy


def check(chi, x_p, x_v, sol, rtol=1e-12):
    """Errors of a KerrSolution against kerr.ray_ode (rtol = atol) launched from V at its (α, β)
    (module docstring)."""
    r_p, r_v = float(np.linalg.norm(x_p)), float(np.linalg.norm(x_v))
    crossing = 2 if sol.leg == 2 and r_p < r_v else 1
    ray = kerr.ray_ode(chi, x_v, sol.look, r_cross=r_p, crossing=crossing, r_max=max(1000.0, 2.0 * max(r_p, r_v)),
                       rtol=rtol, atol=rtol)
    if ray.status != "crossing":
        return {"ode": ray.status}
    # in the frame where V is at azimuth 0 (the solver's own)
    ph_v = math.atan2(x_v[1], x_v[0])
    rot = np.array([[math.cos(ph_v), math.sin(ph_v), 0.0], [-math.sin(ph_v), math.cos(ph_v), 0.0], [0.0, 0.0, 1.0]])
    target = rot @ x_p / r_p
    end = rot @ ray.x_end / np.linalg.norm(ray.x_end)
    basis = kr._perp_basis(target)
    r_o = r_v
    th_o = math.atan2(math.hypot(x_v[0], x_v[1]), x_v[2])
    ab = np.array([sol.alpha, sol.beta])
    jac = np.empty((2, 2))
    h = 1e-6 * math.exp(-sol.phase)
    for i in range(2):
        step = np.zeros(2)
        step[i] = h
        fp, _ = kr._miss(chi, r_o, th_o, ab + step, r_p, target, sol.leg, basis)
        fm, _ = kr._miss(chi, r_o, th_o, ab - step, r_p, target, sol.leg, basis)
        jac[:, i] = (fp - fm) / (2 * h)
    miss = np.array([float(end @ basis[0]), float(end @ basis[1])])
    d_ab = np.linalg.solve(jac, miss)
    arrival = math.hypot(d_ab[0] * math.cos(sol.beta), d_ab[1])
    emit, energy = zamo_direction_of(chi, ray.coords[-1], ray.momentum[-1])
    return {"ode": "crossing", "arrival": arrival,
            "emission": float(np.linalg.norm(emit - sol.emit)),
            "redshift": abs((1.0 / energy) / sol.redshift - 1.0),
            "length": abs(ray.affine[-1] * ray.E / sol.length - 1.0),
            "time": abs(-ray.coords[-1, 0] / sol.time - 1.0)}


def _one(case):
    chi, kind, x_p, x_v, order = case
    t0 = time.perf_counter()
    try:
        sol = kr.solve_kerr(chi, x_p, x_v, order)
    except Exception as e:  # counted and reported: the solver must not raise on valid input
        return {"chi": chi, "kind": kind, "order": order, "found": False, "seconds": time.perf_counter() - t0,
                "error": f"{type(e).__name__}: {e}"}
    seconds = time.perf_counter() - t0
    case = {"chi": chi, "kind": kind, "order": order, "x_p": list(map(float, x_p)), "x_v": list(map(float, x_v))}
    if sol is None:
        return {**case, "found": False, "seconds": seconds}
    return {**case, "found": True, "seconds": seconds, "phase": sol.phase, **check(chi, x_p, x_v, sol)}


def tolerance_sweep(row, tolerances=(1e-10, 1e-11, 1e-12, 1e-13)):
    """The errors of one case against the ODE at several tolerances: an error that falls with the
    tolerance is the reference's, not the solver's (rays that wind close to the photon shell amplify
    the integrator's error by e^(their Lyapunov exponent × turns))."""
    x_p, x_v = np.array(row["x_p"]), np.array(row["x_v"])
    sol = kr.solve_kerr(row["chi"], x_p, x_v, row["order"])
    out = []
    for tol in tolerances:
        c = check(row["chi"], x_p, x_v, sol, rtol=tol)
        out.append({"rtol": tol, "emission": c.get("emission"), "arrival": c.get("arrival"),
                    "length": c.get("length")})
    return {"chi": row["chi"], "kind": row["kind"], "order": row["order"], "phase": row["phase"],
            "x_p": row["x_p"], "x_v": row["x_v"], "errors": out}


def run(args):
    n = int(args.points) if args.points != 1_000_000 else 2000
    cases = [(chi, kind, x_p, x_v, order) for j, chi in enumerate(SPINS)
             for kind, x_p, x_v, order in sample(chi, n, seed=17 + j)]
    workers = max(1, min(len(os.sched_getaffinity(0)), 8))
    t0 = time.perf_counter()
    if workers > 1:
        import multiprocessing

        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            rows = pool.map(_one, cases, chunksize=8)
    else:
        rows = [_one(c) for c in cases]
    summary = []
    for chi in SPINS:
        for kind in KINDS + ("all",):
            sel = [r for r in rows if r["chi"] == chi and (kind == "all" or r["kind"] == kind)]
            ok = [r for r in sel if r.get("ode") == "crossing"]

            def worst(key):
                return max((r[key] for r in ok), default=math.nan)

            summary.append({"chi": chi, "kind": kind, "cases": len(sel),
                            "found": sum(r["found"] for r in sel), "checked": len(ok),
                            "ode_other": sum(1 for r in sel if r["found"] and r.get("ode") != "crossing"),
                            "errors": sum(1 for r in sel if "error" in r),
                            "arrival_max_rad": worst("arrival"), "emission_max_rad": worst("emission"),
                            "redshift_max_rel": worst("redshift"), "length_max_rel": worst("length"),
                            "time_max_rel": worst("time"),
                            "seconds_median": statistics.median(r["seconds"] for r in sel) if sel else math.nan})
    errors = sorted({r["error"] for r in rows if "error" in r})
    checked = [r for r in rows if r.get("ode") == "crossing"]
    worst = max(checked, key=lambda r: r["emission"]) if checked else None
    res = {"points_per_spin": n, "workers": workers, "wall_seconds": time.perf_counter() - t0,
           "error_examples": errors[:5],
           "worst_emission_vs_ode_tolerance": tolerance_sweep(worst) if worst else None,
           "targets": {"arrival_rad": 1e-8, "emission_rad": 1e-8, "redshift_rel": 1e-6}, "results": summary}
    if not args.json:
        print(f"Kerr solver vs ray_ode: {n} points per spin, {workers} workers, {res['wall_seconds']:.0f} s")
        print(f"{'chi':>6} {'kind':>10} {'cases':>6} {'found':>6} {'errors':>6} {'checked':>7} {'arrival':>9} "
              f"{'emission':>9} {'redshift':>9} {'length':>9} {'time':>9} {'s/ray':>6}")
        for s in summary:
            print(f"{s['chi']:6.3f} {s['kind']:>10} {s['cases']:6d} {s['found']:6d} {s['errors']:6d} {s['checked']:7d} "
                  f"{s['arrival_max_rad']:9.1e} {s['emission_max_rad']:9.1e} {s['redshift_max_rel']:9.1e} "
                  f"{s['length_max_rel']:9.1e} {s['time_max_rel']:9.1e} {s['seconds_median']:6.3f}")
    print(json.dumps(res))
    return 0
