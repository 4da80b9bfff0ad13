"""Building the tables: solve the boundary value problem exactly at every grid node."""

import time

import numpy as np

from .. import interrupt
from ..physics import solve_rays
from .coords import RadialMap, isotropic_radius
from .residuals import encode_aux, encode_psi

#: Grid nodes at φ = 0 and φ = π are evaluated this far inside: every stored residual is continuous
#: there, but the raw quantities are singular exactly on the axis (P = V, the Einstein rings).
PHI_EDGE = 1e-9
CHUNK = 1 << 17


def grid_nodes(shape, angle_map, radial_map=RadialMap()):
    """Float64 (p, φ, v) of all nodes, each shaped (n_v, n_phi, n_p) like the texture."""
    n_p, n_phi, n_v = shape
    p = radial_map.inverse(np.linspace(0.0, 1.0, n_p))
    v = radial_map.inverse(np.linspace(0.0, 1.0, n_v))
    phi = angle_map.inverse(np.linspace(0.0, 1.0, n_phi))
    phi = np.clip(phi, PHI_EDGE, np.pi - PHI_EDGE)
    vv, ff, pp = np.meshgrid(v, phi, p, indexing="ij")
    return pp, ff, vv


def _solve_chunked(p, phi, v, order, full, progress):
    """The exact solutions at nodes (p, φ, v) (flat float64), CHUNK rays per call: {field: array}, ψ only
    unless full (then γ, length, time and magnification too)."""
    out = {}
    n = p.size
    fields = ("psi", "gamma", "length", "time", "magnification") if full else ("psi",)
    for name in fields:
        out[name] = np.empty(n)
    for i in range(0, n, CHUNK):
        interrupt.check()  # a SIGINT/SIGTERM that a callback swallowed still stops the build
        sl = slice(i, min(n, i + CHUNK))
        s = solve_rays(p[sl], phi[sl], v[sl], order, full=full)
        for name in fields:
            out[name][sl] = getattr(s, name)
        if progress is not None:
            progress.update(sl.stop - sl.start)
    return out


class _Sol:
    def __init__(self, d):
        self.__dict__.update(d)


def _set_coincident_limits(psi, aux, p_aux):
    """Order 0 at P = V (grid nodes with p = v on the φ = 0 edge): the residuals' limits.

    The spatial metric is conformally flat in isotropic coordinates, so for P → V the static-frame
    angles equal the chord angles (ψ − ψ_R, γ − γ_R → 0), the affine length is √(1 − 1/r)·(r/R)·D_R,
    the angular-diameter distance is the proper distance (r/R)·D_R, and dt/dλ = 1/(1 − 1/r).  The
    exact solver cannot be asked there: the turning point sits a relative 1e-18 from P.
    """
    for arr, is_aux in ((psi, False), (aux, True)):
        nz, ny, nx = arr.shape[:3]
        if nz != nx:
            continue
        idx = np.arange(nx)
        if not is_aux:
            arr[idx, 0, idx] = 0.0
            continue
        r = p_aux[0, 0, :]
        big_r = isotropic_radius(r)
        arr[idx, 0, idx, 0] = 0.0
        arr[idx, 0, idx, 1] = np.sqrt(1.0 - 1.0 / r) * r / big_r
        arr[idx, 0, idx, 2] = 2.0 * np.log(big_r / r)
        arr[idx, 0, idx, 3] = 1.0 / (r - 1.0)


def build_order(ospec, progress=None):
    """(psi, aux) float32 arrays of one order; psi (n_v, n_φ, n_p), aux (m_v, m_φ, m_p, 4)."""
    amap = ospec.angle_map
    p, phi, v = grid_nodes(ospec.psi_shape, amap, ospec.radial_map)
    s = _solve_chunked(p.ravel(), phi.ravel(), v.ravel(), ospec.order, False, progress)
    psi = encode_psi(s["psi"], p.ravel(), phi.ravel(), v.ravel(), ospec.order).reshape(p.shape)
    p, phi, v = grid_nodes(ospec.aux_shape, amap, ospec.radial_map)
    s = _solve_chunked(p.ravel(), phi.ravel(), v.ravel(), ospec.order, True, progress)
    aux = encode_aux(_Sol(s), p.ravel(), phi.ravel(), v.ravel(), ospec.order)
    aux = aux.reshape(p.shape + (4,))
    if ospec.order == 0:
        _set_coincident_limits(psi, aux, p)
    for name, arr in (("psi", psi), ("aux", aux)):
        if not np.all(np.isfinite(arr)):
            bad = int(np.count_nonzero(~np.isfinite(arr)))
            raise RuntimeError(f"order {ospec.order}: {bad} non-finite {name} table entries")
    return psi.astype(np.float32), aux.astype(np.float32)


def build_tables(spec, show_progress=True):
    """Build every order of a TableSpec → (arrays dict, meta dict)."""
    total = 0
    for o in spec.orders:
        total += int(np.prod(o.psi_shape)) + int(np.prod(o.aux_shape))
    progress = None
    if show_progress:
        from tqdm import tqdm

        progress = tqdm(total=total, unit="ray", unit_scale=True, desc=f"tables {spec.name}",
                        leave=False)
    t0 = time.perf_counter()
    arrays = {}
    try:
        for o in spec.orders:
            psi, aux = build_order(o, progress)
            arrays[f"psi{o.order}"] = psi
            arrays[f"aux{o.order}"] = aux
    finally:
        if progress is not None:
            progress.close()
    meta = {"build_seconds": time.perf_counter() - t0, "rays": total}
    return arrays, meta
