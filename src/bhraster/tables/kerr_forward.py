"""The forward map of a spinning hole's viewer tables, and the inversion that refines a lookup on it.

The rays that build the viewer tables (tables/kerr.py) are kept as a *forward* table: for each ray of
the sky grid, each table radius r_j and each radial leg (before and after the ray's turning point), the
crossing point P, the swept angle S (⌊S/π⌋ is the image order), the direction n in which the light
leaves P (P's ZAMO frame), the frequency ratio f and the affine length. It is single-valued and smooth
on each leg, and best conditioned where the inverse tables are worst: next to the shadow's edge and
the caustics, a whole region of space maps into a thin band of sky.

Inversion (`refine`): for a point P and a seed direction on the viewer's sky (the inverse tables'
image), Newton iterations on the sky grid's continuous coordinates (fi, fl) solve F(fi, fl; r) = P,
F bilinear over the sky grid and cubic (Lagrange, in log(r − 1)) over the four layers about r. A point
has as many solutions as images: the one found is the image the seed lies on, exactly up to the
forward table's interpolation, whichever image the inverse tables hold. (Next to the viewer's radius,
a ray's turning point or its end the four layers are taken one-sided, and linear where only the two
about r hold the crossing.)

Sky coordinates: fi = (ϑ + π) n_theta / 2π (periodic), fl the index along ψ of tables/kerr.py's
sky_grid, continuous (`sky_index`, `sky_direction`).
"""

from __future__ import annotations

import math

import numpy as np

#: channels of the forward table: P (3, world of the table frame), swept angle S, n (3), f, length
FORWARD_CHANNELS = ("px", "py", "pz", "swept", "nx", "ny", "nz", "redshift", "length")
#: Newton iterations and the accepted residual (a share of the sky cell's size in space)
ITERATIONS = 12
TOLERANCE = 1e-2


def sky_direction(tables, fi, fl) -> np.ndarray:
    """World directions (table frame, φ_V = 0) at continuous sky-grid coordinates (fi, fl) (N,)."""
    from .kerr import chart_direction, shadow_edge_angles, sky_profile

    g = tables.sky
    th = np.asarray(fi) * (2.0 * math.pi / g["n_theta"]) - math.pi
    pc = shadow_edge_angles(tables.chi, tables.r_v, tables.theta_v, th)
    prof = sky_profile(pc, g["n_in"], g["n_out"], g["edge"], g["near"])
    n_psi = prof.shape[1]
    l0 = np.clip(np.floor(fl).astype(np.int64), 0, n_psi - 2)
    t = np.clip(np.asarray(fl) - l0, 0.0, 1.0)
    rows = np.arange(len(pc))
    x = prof[rows, l0] * (1.0 - t) + prof[rows, l0 + 1] * t
    return chart_direction(tables.r_v, tables.theta_v, np.minimum(pc * x, 0.999 * math.pi), th)


def sky_index(tables, d) -> tuple[np.ndarray, np.ndarray]:
    """Continuous sky-grid coordinates (fi, fl) of world directions d (N, 3) (table frame): sky_direction's
    inverse."""
    from .kerr import chart_angles, shadow_edge_angles, sky_profile

    g = tables.sky
    psi, th = chart_angles(tables.r_v, tables.theta_v, d)
    pc = shadow_edge_angles(tables.chi, tables.r_v, tables.theta_v, th)
    x = psi / pc
    # the profile's first part is the same on every row; its far part, 1 + near·(x_max/near)^t, is inverted
    n_fixed = g["n_in"] + g["n_out"] // 4
    fixed = sky_profile(pc[:1], g["n_in"], g["n_out"], g["edge"], g["near"])[0, : n_fixed + 1]
    near, n_far = g["near"], g["n_out"] - g["n_out"] // 4
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.log((x - 1.0) / near) / np.log((0.999 * math.pi / pc - 1.0) / near)
    # (then exactly linear in x between the two samples about it, as sky_direction interpolates)
    l0 = n_fixed + np.clip(np.floor(np.clip(np.nan_to_num(t), 0.0, 1.0) * (n_far - 1)), 0, n_far - 2).astype(np.int64)
    xs = 1.0 + near * np.exp((l0[:, None] - n_fixed + np.arange(2)[None, :]) / (n_far - 1)
                             * np.log((0.999 * math.pi / pc[:, None] - 1.0) / near))
    far = l0 + np.clip((x - xs[:, 0]) / (xs[:, 1] - xs[:, 0]), 0.0, 1.0)
    fl = np.where(x < fixed[-1], np.interp(x, fixed, np.arange(n_fixed + 1)), far)
    return np.mod(th + math.pi, 2.0 * math.pi) * (g["n_theta"] / (2.0 * math.pi)), fl


def _lagrange(xs, x):
    """Weights (N, 4) of cubic Lagrange interpolation at x (N,) through the nodes xs (N, 4)."""
    w = np.ones(xs.shape)
    for a in range(4):
        for b in range(4):
            if a != b:
                w[:, a] *= (x - xs[:, b]) / (xs[:, a] - xs[:, b])
    return w


def _evaluate(fwd, leg, fi, fl, j6, stencils):
    """The forward table on `leg` at (fi, fl) (N,): (values (N, C), dF/dfi (N, 3), dF/dfl (N, 3)). Radially,
    the first of `stencils` whose layers all hold the crossing: (slice of the six layers j6 (N, 6) about
    the point's radius, weights (N, m)) — cubic centred, then cubic one layer outwards and inwards (next to
    the viewer's radius, a ray's turning point or its end), then linear. NaN where none does."""
    n_theta, n_psi = fwd.shape[:2]
    i0 = np.floor(fi).astype(np.int64)
    l0 = np.clip(np.floor(fl).astype(np.int64), 0, n_psi - 2)
    a = (fi - i0)[:, None]
    b = np.clip(fl - l0, 0.0, 1.0)[:, None]
    i0 %= n_theta
    i1 = (i0 + 1) % n_theta

    def corner(ii, ll):
        v = fwd[ii[:, None], ll[:, None], j6, leg].astype(np.float64)  # (N, 6, C)
        out = np.full((len(ii), v.shape[-1]), np.nan)
        for sl, w in stencils:
            c = np.einsum("nk,nkc->nc", w, v[:, sl])
            out = np.where(np.isnan(out), c, out)
        return out

    c00, c10, c01, c11 = corner(i0, l0), corner(i1, l0), corner(i0, l0 + 1), corner(i1, l0 + 1)
    val = c00 * (1 - a) * (1 - b) + c10 * a * (1 - b) + c01 * (1 - a) * b + c11 * a * b
    d_i = ((c10 - c00) * (1 - b) + (c11 - c01) * b)[:, :3]
    d_l = ((c01 - c00) * (1 - a) + (c11 - c10) * a)[:, :3]
    return val, d_i, d_l


def _tangential(Q, F, r):
    """Q − F moved onto the sphere |P| = r (F scaled to radius r): the miss along the sphere, free of the
    radial interpolation's error, which no sky position can remove."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return Q - F * (r / np.linalg.norm(F, axis=1))[:, None]


def refine(tables, Q, k, seed) -> dict:
    """Invert the forward table for points Q (N, 3, table frame) and image order k from seed directions
    (N, 3, table frame; NaN: none): per point, on each leg, Newton iterations from the seed's (fi, fl);
    the leg whose solution has order k and the smallest residual below TOLERANCE of the sky cell is kept.
    Returns sky (N, 3), emit (N, 3), redshift, length (N,), ok (N,) bool: converged."""
    fwd = tables.forward
    n_r = len(tables.radii)
    N = len(Q)
    r = np.linalg.norm(Q, axis=1)
    xr = np.log(np.maximum(r - 1.0, 1e-12))
    xl = np.log(tables.radii - 1.0)
    fr = np.interp(xr, xl, np.arange(n_r))
    # the six layers about r: the bracket (j, j + 1) at offsets 2, 3 (clamped at the table's ends)
    j = np.clip(np.floor(fr).astype(np.int64), 0, n_r - 2)
    j6 = np.clip(j[:, None] + np.arange(-2, 4)[None, :], 0, n_r - 1)
    u = np.clip((xr - xl[j]) / (xl[j + 1] - xl[j]), 0.0, 1.0)
    stencils = [(slice(1, 5), _lagrange(xl[j6[:, 1:5]], xr)), (slice(2, 6), _lagrange(xl[j6[:, 2:6]], xr)),
                (slice(0, 4), _lagrange(xl[j6[:, 0:4]], xr)), (slice(2, 4), np.stack([1.0 - u, u], axis=1))]
    good = np.all(np.isfinite(seed), axis=1)
    fi0, fl0 = np.zeros(N), np.zeros(N)
    if good.any():
        fi0[good], fl0[good] = sky_index(tables, seed[good])
    best = {"res": np.full(N, np.inf), "fi": np.zeros(N), "fl": np.zeros(N), "val": np.full((N, fwd.shape[-1]), np.nan)}
    n_psi = fwd.shape[1]
    for leg in (0, 1):
        fi, fl = fi0.copy(), fl0.copy()
        for _ in range(ITERATIONS):
            val, d_i, d_l = _evaluate(fwd, leg, fi, fl, j6, stencils)
            res = _tangential(Q, val[:, :3], r)
            # least squares on the 3 × 2 Jacobian, steps of at most one cell
            aa, ab, bb = np.sum(d_i * d_i, 1), np.sum(d_i * d_l, 1), np.sum(d_l * d_l, 1)
            ra, rb = np.sum(d_i * res, 1), np.sum(d_l * res, 1)
            det = aa * bb - ab * ab
            with np.errstate(invalid="ignore", divide="ignore"):
                step_i = np.nan_to_num((bb * ra - ab * rb) / det)
                step_l = np.nan_to_num((aa * rb - ab * ra) / det)
            fi = fi + np.clip(step_i, -1.0, 1.0)
            fl = np.clip(fl + np.clip(step_l, -1.0, 1.0), 0.0, n_psi - 1.0)
        val, d_i, d_l = _evaluate(fwd, leg, fi, fl, j6, stencils)
        res = np.linalg.norm(_tangential(Q, val[:, :3], r), axis=1)
        cell = np.linalg.norm(d_i, axis=1) + np.linalg.norm(d_l, axis=1)
        with np.errstate(invalid="ignore"):
            order_ok = np.floor(val[:, 3] / math.pi) == k
            take = good & order_ok & (res < TOLERANCE * cell) & (res < best["res"])
        best["res"][take] = res[take]
        best["fi"][take], best["fl"][take] = fi[take], fl[take]
        best["val"][take] = val[take]
    ok = np.isfinite(best["res"])
    sky = np.full((N, 3), np.nan)
    if ok.any():
        sky[ok] = sky_direction(tables, best["fi"][ok], best["fl"][ok])
    v = best["val"]
    with np.errstate(invalid="ignore"):
        emit = v[:, 4:7] / np.linalg.norm(v[:, 4:7], axis=1, keepdims=True)
    return {"sky": sky, "emit": emit, "redshift": v[:, 7], "length": v[:, 8], "ok": ok}
