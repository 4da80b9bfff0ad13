"""Accuracy of the tables against the exact solver: our version of the paper's Tables 1 and 2."""

import sys

import numpy as np

from .. import R_MAX, R_MIN
from ..physics import solve_rays
from .interp import lookup


def sample_points(n, seed=0, stress_fraction=0.1):
    """(p, φ, v) float64: log-uniform radii and uniform φ over the whole domain, plus a share of
    stress points (P ≈ V, near the horizon and the photon sphere, φ near 0 and π)."""
    rng = np.random.default_rng(seed)
    lo, hi = np.log(R_MIN), np.log(R_MAX)
    p = np.exp(rng.uniform(lo, hi, n))
    v = np.exp(rng.uniform(lo, hi, n))
    phi = rng.uniform(0.0, np.pi, n)
    m = int(n * stress_fraction)
    if m:
        kind = rng.integers(0, 5, m)
        i = np.arange(m)
        # P ≈ V: nearby radii, small angles
        sel = kind == 0
        v[i[sel]] = p[i[sel]] * np.exp(rng.normal(0, 1e-2, sel.sum()))
        phi[i[sel]] = np.abs(rng.normal(0, 1e-2, sel.sum()))
        sel = kind == 1  # near the horizon
        p[i[sel]] = R_MIN + rng.exponential(0.02, sel.sum())
        sel = kind == 2  # near the photon sphere
        p[i[sel]] = 1.5 + rng.normal(0, 0.01, sel.sum())
        v[i[sel]] = np.where(rng.random(sel.sum()) < 0.5, 1.5 + rng.normal(0, 0.01, sel.sum()),
                             v[i[sel]])
        sel = kind == 3  # φ near the axis
        phi[i[sel]] = np.where(rng.random(sel.sum()) < 0.5, 0, np.pi) + \
            np.where(rng.random(sel.sum()) < 0.5, 1, -1) * rng.exponential(1e-3, sel.sum())
        sel = kind == 4  # p = v exactly
        v[i[sel]] = p[i[sel]]
    p = np.clip(p, R_MIN, R_MAX)
    v = np.clip(v, R_MIN, R_MAX)
    phi = np.clip(phi, 0.0, np.pi)
    # the GPU sees float32 inputs: measure the tables on exactly those points (near P = V the
    # rounding of p and v alone moves ψ by ~6e-8·r/|P − V| rad, whatever the method)
    return tuple(np.float32(x).astype(np.float64) for x in (p, phi, v))


def photon_sphere_points(n, which, seed=0, half_width=0.003):
    """(p, φ, v) float32-rounded float64: radius `which` ('p' or 'v') uniform within half_width
    of the photon sphere r = 1.5, the other radius log-uniform over [R_MIN, R_MAX], φ uniform."""
    rng = np.random.default_rng(seed)
    r15 = 1.5 + rng.uniform(-half_width, half_width, n)
    other = np.exp(rng.uniform(np.log(R_MIN), np.log(R_MAX), n))
    phi = rng.uniform(0.0, np.pi, n)
    p, v = (other, r15) if which == "v" else (r15, other)
    return tuple(np.float32(x).astype(np.float64) for x in (p, phi, v))


def _stats(err):
    err = err[np.isfinite(err)]
    if err.size == 0:
        return {"max": float("nan"), "p99": float("nan"), "mean": float("nan"),
                "mean_3sigma": float("nan"), "n": 0}
    mean = float(err.mean())
    return {"max": float(err.max()), "p99": float(np.percentile(err, 99)), "mean": mean,
            "mean_3sigma": mean + 3 * float(err.std()), "n": int(err.size)}


def order_errors(table, p, phi, v, chunk=1 << 19, worst=False, progress=None):
    """Error statistics of one order table on the given points.

    psi, gamma: |Δ| in degrees; length, time: relative; magnification: relative, on points away
    from the Einstein rings (ring weight w(φ) > 1e-3, where μ stays below ~10³ for the primaries).
    """
    k = table.spec.order
    errs = {q: [] for q in ("psi", "gamma", "length", "time", "magnification")}
    corners = {"psi_max_beyond_pv": [], "psi_max_beyond_photon_sphere": [], "psi_max_beyond_both": []}
    worst_pts = []
    for i in range(0, p.size, chunk):
        sl = slice(i, i + chunk)
        ex = solve_rays(p[sl], phi[sl], v[sl], k)
        tb = lookup(table, p[sl], phi[sl], v[sl])
        dpsi = np.degrees(np.abs(tb["psi"].astype(np.float64) - ex.psi))
        errs["psi"].append(dpsi)
        pp, ff, vv = p[sl], phi[sl], v[sl]
        far_pv = np.sqrt((pp - vv) ** 2 + 4 * pp * vv * np.sin(0.5 * ff) ** 2) > 1e-2 * np.minimum(pp, vv)
        far_ps = (np.abs(pp - 1.5) > 0.03) & (np.abs(vv - 1.5) > 0.03)
        for name, m in (("psi_max_beyond_pv", far_pv), ("psi_max_beyond_photon_sphere", far_ps),
                        ("psi_max_beyond_both", far_pv & far_ps)):
            corners[name].append(float(np.nanmax(np.where(m, dpsi, 0.0))))
        errs["gamma"].append(np.degrees(np.abs(tb["gamma"] - ex.gamma)))
        # lengths and times: relative above 1, absolute below (P ≈ V, at the camera)
        errs["length"].append(np.abs(tb["length"] - ex.length) / np.maximum(ex.length, 1.0))
        errs["time"].append(np.abs(tb["time"] - ex.time) / np.maximum(ex.time, 1.0))
        ph = phi[sl]
        away = (np.pi - ph > 1e-3) & ((k == 0) | (ph > 1e-3))
        with np.errstate(invalid="ignore", divide="ignore"):  # (no ray: NaN / NaN, dropped below)
            rel = np.abs(tb["magnification"] / ex.magnification - 1)
        errs["magnification"].append(np.where(away, rel, np.nan))
        if progress is not None:
            progress.update(min(chunk, p.size - i))
        if worst:
            j = int(np.nanargmax(dpsi))
            worst_pts.append((float(dpsi[j]), float(p[sl][j]), float(np.degrees(phi[sl][j])),
                              float(v[sl][j])))
    out = {q: _stats(np.concatenate(e)) for q, e in errs.items()}
    # Δψ_max outside the two corners where the tables are weakest: |P − V| < 1e-2 r (order 0's
    # conical residual at P = V) and radii within 0.03 of the photon sphere (rays winding next to
    # the unstable circular orbit)
    out.update({name: max(v) for name, v in corners.items()})
    if worst:
        out["worst_psi"] = max(worst_pts)
    return out


def report(tables, n=4_000_000, seed=0, progress=False, n_photon_sphere=None):
    """{order: {quantity: stats}} for every order of a TableSet, plus memory and build time.

    Besides the whole-domain sample, each order is measured on n_photon_sphere points (default
    n/10, at least 10,000) with the viewer, and as many with the vertex, within 0.003 of r = 1.5
    ("photon_sphere_v", "photon_sphere_p")."""
    p, phi, v = sample_points(n, seed)
    m = n_photon_sphere if n_photon_sphere is not None else max(n // 10, 10_000)
    ps = {f"photon_sphere_{w}": photon_sphere_points(m, w, seed + 1 + i) for i, w in enumerate("vp")}
    res = {"points": int(n), "photon_sphere_points": int(m), "orders": {}}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=(n + 2 * m) * len(tables.orders), unit="ray", unit_scale=True,
                   desc="report", leave=False, file=sys.stderr)
    for k in tables.orders:
        t = tables[k]
        e = order_errors(t, p, phi, v, worst=True, progress=bar)
        for name, pts in ps.items():
            e[name] = order_errors(t, *pts, worst=True, progress=bar)
        e["memory_mb"] = (t.psi.nbytes + t.aux.nbytes) / 2**20
        e["psi_grid"] = list(t.spec.psi_shape)
        e["aux_grid"] = list(t.spec.aux_shape)
        res["orders"][str(k)] = e
    if bar is not None:
        bar.close()
    res["memory_mb"] = tables.nbytes() / 2**20
    if tables.meta:
        res["build_seconds"] = tables.meta.get("build_seconds")
    return res
