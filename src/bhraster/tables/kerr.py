"""Per-viewer ray tables of a spinning hole: where a viewer at (r_V, θ_V) sees each point P, per image
order, as a 3D table over P's (r, φ_P, χ_P) (kerr_build.py's docstring defines the coordinates).

Why per viewer. Around a Schwarzschild hole the image of P depends on (|P|, |V|, angle P–O–V): one 3D
table serves every viewer. A spinning hole keeps only the symmetries in t and φ, so the image depends
on r_V, θ_V, r, θ and φ − φ_V: for a viewer at given (r_V, θ_V) — anywhere on that circle about the
spin axis, looking anywhere — one 3D table over P suffices, built when the viewer moves off it.

How it is built. Rays are shot back from the viewer on a grid of its sky: position angle ϑ about −V̂
(uniform) times, per ϑ, the angle ψ from −V̂, uniform over the sky and geometric in the distance from
the shadow's edge ψ_c(ϑ) (the analytic critical curve) on both sides of it, so that the thin rings of
the higher orders are resolved (sky_grid). Each ray
(kerr_build.shoot, RK4 on the equations of physics.kerr.ray_ode) records where it crosses each table
radius r_j, on its way in and after its radial turning point, with its image order (the passes of the
axis O–V, raytrace/kerr_kernel.py), the direction the light leaves P, the ZAMO redshift and the affine
length. For each radius,
leg and order the sky grid's triangles are drawn into the (φ_P, χ_P) grid (kerr_build.rasterize): each
grid point gets the barycentric mix of the three rays around it, of their values relative to the
Schwarzschild ray of their own crossing point (smooth, where the crossing points may lie far apart,
next to the radial turning point).

What is stored, per order k and grid point (channels of `data[k]`, float32), each as a smooth
correction of the exact Schwarzschild ray of the same order between the same radii and angle P–O–V
(physics.solver: ψ_S, γ_S), which the lookup adds back:
    0, 1  δ = the image's chart position X_K minus the Schwarzschild image's X_S (position angle χ_P
          for even k, χ_P + π for odd k), rotated into the frame (radial, tangential) of X_S
    2     f / f_S: f = ν_V/ν_P between the ZAMOs at V and at P, f_S = sqrt((1 − 1/r)/(1 − 1/r_V))
    3     the affine length from P to V (E = 1) over the Euclidean distance |P − V| (depth)
    4..6  the direction n the light leaves P (P's ZAMO frame) minus the Schwarzschild one,
          cos γ_S P̂ ± sin γ_S ê (− for odd k), in the frame (P̂, ê, b̂) of the plane O–V–P: ê ⟂ P̂
          towards V's side, b̂ = P̂ × ê
    7     magnification D²/D_A², as physics.kerr_rays defines it, from the table's own map
          (_texel_magnification)
NaN where no ray of that order was found for the grid point (next to φ_P = 0 and π the gaps of the
rasterization are filled from the nearest covered point, _fill_gaps).

The rays themselves are kept as the forward table (`KerrViewerTables.forward`, tables/kerr_forward.py):
sky-grid point × radius × leg → crossing point, swept angle, emission direction, redshift, length.

`project(tables, P, k)` evaluates the tables for world points (numpy, float64) and refines each image
by Newton iterations on the forward table, seeded by the tables' image (kerr_forward.refine): what
`bhraster bench kerr-tables` measures against the closed-form solver and against rays shot from the
viewer.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import R_MAX, R_MIN
from ..errors import InputError
from ..physics import kerr
from . import kerr_build as KB

#: angles P–O–V at which the Schwarzschild reference ray of each layer is solved (then interpolated)
REFERENCE_PHI = np.linspace(0.0, math.pi, 4097)

#: project: the refined image replaces the tables' where the two lie farther apart than this (radians)
REFINE_APART_RAD = 1e-3
#: channels of a Kerr viewer table (module docstring)
CHANNELS = ("delta_rad", "delta_tan", "redshift", "length", "emit_p", "emit_e", "emit_b", "magnification")


@dataclass
class KerrViewerTables:
    """The tables of one viewer radius and inclination (module docstring). radii (n_r,): the layers, at
    log(r − 1) uniform over [R_MIN, R_MAX]; data: order -> (n_r, n_phi, n_chi, 8) float32."""

    chi: float
    r_v: float
    theta_v: float
    radii: np.ndarray
    data: dict = field(default_factory=dict)
    build_seconds: float = 0.0
    rays: int = 0
    #: the rays behind the tables as a forward table (tables/kerr_forward.py): (n_theta, n_psi, n_r, 2 legs,
    #: FORWARD_CHANNELS) float32, NaN where a ray does not cross; None when not kept
    forward: np.ndarray | None = None
    #: the sky grid's parameters (sky_grid: n_theta, n_in, n_out, edge, near)
    sky: dict = field(default_factory=dict)

    @property
    def orders(self) -> tuple:
        return tuple(sorted(self.data))

    @property
    def n_phi(self) -> int:
        """Grid points in φ_P over [0, π]."""
        return next(iter(self.data.values())).shape[1]

    @property
    def n_chi(self) -> int:
        """Grid points in χ_P over [0, 2π) (periodic)."""
        return next(iter(self.data.values())).shape[2]

    @property
    def nbytes(self) -> int:
        """Bytes of the inverse tables (data; the forward table apart: forward.nbytes)."""
        return sum(a.nbytes for a in self.data.values())


def table_viewer(r_v, theta_v):
    """World position of the table's viewer (φ_V = 0) and its screen basis: −V̂, up = −θ̂_V, right = φ̂_V."""
    r_hat, th_hat, ph_hat = kerr.spherical_basis(theta_v, 0.0)
    return r_v * r_hat, -r_hat, -th_hat, ph_hat


def point_coords(P, V, up, right):
    """(r, φ_P, χ_P, ŵ) of world points P (N, 3) for a viewer at V with screen basis up, right: φ_P the
    angle P–O–V, χ_P the position angle about V̂ of P's part ⟂ V̂ (from `up` towards `right`), ŵ its
    unit vector (up where P is on the axis O–V)."""
    P = np.asarray(P, np.float64)
    vhat = V / np.linalg.norm(V)
    r = np.linalg.norm(P, axis=-1)
    phi = np.arctan2(np.linalg.norm(np.cross(P, vhat), axis=-1), P @ vhat)
    w = P - (P @ vhat)[..., None] * vhat
    wl = np.linalg.norm(w, axis=-1)
    w = np.where(wl[..., None] > 1e-12 * np.maximum(r, 1e-30)[..., None], w / np.maximum(wl, 1e-300)[..., None], up)
    chi_p = np.mod(np.arctan2(w @ right, w @ up), 2.0 * math.pi)
    return r, phi, chi_p, w


def _plane_frame(P, V, w, phi):
    """(P̂, ê, b̂) of the plane O–V–P at points P: ê = sin φ V̂ − cos φ ŵ (⟂ P̂, towards V), b̂ = P̂ × ê."""
    vhat = V / np.linalg.norm(V)
    ph = np.cos(phi)[..., None] * vhat + np.sin(phi)[..., None] * w
    e = np.sin(phi)[..., None] * vhat - np.cos(phi)[..., None] * w
    return ph, e, np.cross(ph, e)


def chart_direction(r_v, theta_v, psi, theta) -> np.ndarray:
    """World directions (table frame, φ_V = 0) at angle ψ from −V̂ and position angle ϑ (from the screen's
    up −θ̂_V towards φ̂_V) on the sky of a viewer at (r_v, θ_v): arrays (...) -> (..., 3)."""
    _, centre, up, right = table_viewer(r_v, theta_v)
    psi, theta = np.asarray(psi)[..., None], np.asarray(theta)[..., None]
    with np.errstate(invalid="ignore"):
        return np.cos(psi) * centre + np.sin(psi) * (np.cos(theta) * up + np.sin(theta) * right)


def chart_angles(r_v, theta_v, d) -> tuple[np.ndarray, np.ndarray]:
    """(ψ, ϑ) of world directions d (..., 3) (table frame): chart_direction's inverse."""
    _, centre, up, right = table_viewer(r_v, theta_v)
    return np.arccos(np.clip(d @ centre, -1.0, 1.0)), np.arctan2(d @ right, d @ up)


def shadow_edge_angles(chi, r_v, theta_v, theta):
    """ψ_c(ϑ): the angle from −V̂ of the shadow's edge (physics.kerr.critical_curve, the ZAMO at
    (r_v, θ_v)) at position angles ϑ (radians, from the screen's up −θ̂_V towards φ̂_V)."""
    cc = kerr.critical_curve(chi, r_v, theta_v, n=512)
    psi_c, vt = chart_angles(r_v, theta_v, kerr.sky_to_world(cc.alpha, cc.beta, theta_v))
    order = np.argsort(vt)
    return np.interp(theta, vt[order], psi_c[order], period=2.0 * math.pi)


#: sky_grid: the relative distances from the shadow's edge where its geometric spacing ends (near) and
#: where the closest samples lie (edge)
SKY_NEAR = 0.05
SKY_EDGE = 1e-6


def sky_profile(pc, n_in, n_out, edge=SKY_EDGE, near=SKY_NEAR) -> np.ndarray:
    """The sky grid's ψ/ψ_c along each row (sky_grid) for edge angles pc (M,): (M, n_in + n_out)."""
    pc = np.asarray(pc, float).reshape(-1)
    a, b = n_in // 2, n_out // 4
    fixed = np.concatenate([np.linspace(0.0, 1.0 - near, a, endpoint=False), 1.0 - np.geomspace(near, edge, n_in - a),
                            1.0 + np.geomspace(edge, near, b, endpoint=False)])
    t = np.linspace(0.0, 1.0, n_out - b)[None, :]
    far = 1.0 + near * np.exp(t * np.log((0.999 * math.pi / pc[:, None] - 1.0) / near))
    return np.concatenate([np.broadcast_to(fixed, (len(pc), len(fixed))), far], axis=1)


def sky_grid(chi, r_v, theta_v, n_theta=256, n_in=64, n_out=128, edge=SKY_EDGE, near=SKY_NEAR):
    """The viewer's sky grid: ϑ (n_theta,) and ψ (n_theta, n_in + n_out). Per ϑ, with ψ_c(ϑ) the
    shadow's edge: inside, half the samples uniform in ψ/ψ_c over [0, 1 − near) and half at 1 − e^s,
    s geometric from `near` to `edge`; outside, at 1 + e^s, a quarter with s geometric from `edge` to
    `near` and the rest from `near` to ψ = 0.999π, coarser (sky_profile). The images of orders ≥ 1 lie
    within `near` of the edge; those of order 0 spread over the rest."""
    theta = np.arange(n_theta) * (2.0 * math.pi / n_theta) - math.pi
    pc = shadow_edge_angles(chi, r_v, theta_v, theta)
    return theta, pc[:, None] * sky_profile(pc, n_in, n_out, edge, near)


def _triangles(n_theta, n_psi):
    """(T, 3) triangles of the periodic-in-ϑ sky grid, samples indexed i·n_psi + l."""
    i, l = np.meshgrid(np.arange(n_theta), np.arange(n_psi - 1), indexing="ij")
    a = i * n_psi + l
    b = ((i + 1) % n_theta) * n_psi + l
    return np.concatenate([np.stack([a, b, b + 1], -1).reshape(-1, 3),
                           np.stack([a, b + 1, a + 1], -1).reshape(-1, 3)]).astype(np.int64)


def table_radii(n_r):
    """The layers' radii: 1 + e^x, x uniform from log(R_MIN − 1) to log(R_MAX − 1)."""
    return 1.0 + np.exp(np.linspace(math.log(R_MIN - 1.0), math.log(R_MAX - 1.0), n_r))


def build_kerr_tables(chi, r_v, theta_v, orders=(0, 1), n_r=48, n_phi=128, n_chi=128, n_theta=256, n_in=64,
                      n_out=128, h=0.02, keep_forward=True) -> KerrViewerTables:
    """Build the tables of a ZAMO viewer at Boyer–Lindquist (r_v, θ_v) around a hole of spin χ (module
    docstring). orders ⊆ {0, 1, 2, 3}; n_r, n_phi, n_chi: the table's grid; n_theta × (n_in + n_out):
    the sky grid of rays; h: the integration step (radians of arc seen from the hole); keep_forward:
    keep the rays as the forward table that `project` refines its lookups on (tables/kerr_forward.py)."""
    from ..physics.api import solve_rays

    chi = kerr.check_spin(chi)
    if not (R_MIN <= r_v <= R_MAX):
        raise InputError(f"viewer radius {r_v} is outside {R_MIN} <= r <= {R_MAX}")
    if not (1e-6 < theta_v < math.pi - 1e-6):
        raise InputError("the Kerr tables need a viewer off the spin axis (0 < theta < pi)")
    t0 = time.perf_counter()
    V, centre, up, right = table_viewer(r_v, theta_v)
    theta, psi = sky_grid(chi, r_v, theta_v, n_theta, n_in, n_out)
    n_psi = psi.shape[1]
    ct, st = np.cos(theta)[:, None], np.sin(theta)[:, None]
    dirs = np.ascontiguousarray(chart_direction(r_v, theta_v, psi, theta[:, None]).reshape(-1, 3))
    chart = np.stack([(psi * ct).ravel(), (psi * st).ravel()], axis=1)
    radii = table_radii(n_r)
    cross = np.zeros((len(dirs), n_r, 2, KB.CROSS_CHANNELS))
    KB.shoot(chi, V, dirs, radii, h, (max(orders) + 1) * math.pi, cross)
    # per layer, the crossings of a column of rays ϑ = const unfolded at the radial turning point: the
    # first leg's crossings along ψ, then the second leg's back along ψ, the rays without one at the end,
    # so that the two crossings of the ray that grazes the layer sit side by side and the triangles
    # close over the fold
    tri = _triangles(n_theta, 2 * n_psi)
    lpos = np.concatenate([np.arange(n_psi), np.arange(n_psi)[::-1]])  # ψ index of each unfolded position
    leg = np.broadcast_to(np.repeat([0, 1], n_psi)[None, :], (n_theta, 2 * n_psi))
    base = (np.arange(n_theta)[:, None] * n_psi + lpos[None, :])
    rank = np.broadcast_to(np.arange(2 * n_psi)[None, :], (n_theta, 2 * n_psi))
    out = {k: np.full((n_r, n_phi, n_chi, len(CHANNELS)), np.nan, np.float32) for k in orders}
    for j, r in enumerate(radii):
        layer = {k: np.full((n_phi, n_chi, len(CHANNELS)), np.nan) for k in orders}
        # the Schwarzschild reference ray of this radius, a smooth function of φ_P, solved at REFERENCE_PHI
        refs = {k: solve_rays(r, REFERENCE_PHI, r_v, k, full=False) for k in orders}
        valid = cross[base, j, leg, 10] > 0.5
        order = np.argsort(np.where(valid, rank, rank + 2 * n_psi), axis=1, kind="stable")
        ray = np.take_along_axis(base, order, axis=1).ravel()
        c = cross[ray, j, np.take_along_axis(leg, order, axis=1).ravel()]
        order_of = np.where(c[:, 10] > 0.5, np.floor(c[:, 3] / math.pi), -1).astype(np.int64)
        use = np.isin(order_of, orders)
        phi_p = np.zeros(len(c))
        chi_p = np.zeros(len(c))
        vals = np.zeros((len(c), len(CHANNELS)))
        if use.any():
            cu, ku = c[use], order_of[use]
            P = cu[:, 0:3]
            _, phi_u, chi_u, w = point_coords(P, V, up, right)
            ph, e, b = _plane_frame(P, V, w, phi_u)
            n = cu[:, 4:7]
            # each ray's chart position relative to the exact Schwarzschild image of its own crossing point
            # (smooth across the layer, where the crossing points themselves may lie far apart)
            ps = np.empty(len(cu))
            gs = np.empty(len(cu))
            for k in np.unique(ku):
                sel = ku == k
                ps[sel] = np.interp(phi_u[sel], REFERENCE_PHI, refs[k].psi)
                gs[sel] = np.interp(phi_u[sel], REFERENCE_PHI, refs[k].gamma)
            odd = ku % 2 == 1
            th_s = chi_u + np.where(odd, math.pi, 0.0)
            cs, ss = np.cos(th_s), np.sin(th_s)
            dx = chart[ray[use], 0] - ps * cs
            dy = chart[ray[use], 1] - ps * ss
            # emission relative to the Schwarzschild ray's, cos γ P̂ ± sin γ ê (− for odd orders)
            n_p = np.sum(n * ph, -1) - np.cos(gs)
            n_e = np.sum(n * e, -1) - np.where(odd, -1.0, 1.0) * np.sin(gs)
            f_s = np.sqrt((1.0 - 1.0 / r) / (1.0 - 1.0 / r_v))
            dist = np.linalg.norm(P - V, axis=1)
            # (the magnification, channel 7, comes from the whole layer: _texel_magnification)
            vals[use] = np.stack([dx * cs + dy * ss, -dx * ss + dy * cs, cu[:, 7] / f_s, cu[:, 8] / dist, n_p, n_e,
                                  np.sum(n * b, -1), np.zeros(len(cu))], axis=1)
            phi_p[use], chi_p[use] = phi_u, chi_u
        ok = use & np.all(np.isfinite(vals), axis=1)
        vals[~ok] = 0.0
        if ok.any():
            vals = np.ascontiguousarray(vals)
            for k in orders:
                weight = np.zeros((n_phi, n_chi))
                KB.rasterize(phi_p, chi_p, vals, ok, order_of, tri, n_phi, n_chi, math.pi, 2.0 * math.pi, k,
                             layer[k], weight)
        for k in orders:
            out[k][j] = layer[k]
            out[k][j][..., 7] = _texel_magnification(out[k][j], refs[k], chi, r, r_v, theta_v, k)
    for k in orders:
        _fill_gaps(out[k])
    forward = None
    if keep_forward:
        forward = cross[..., 0:9].astype(np.float32)  # (cast first: no float64 copy of the whole)
        forward[cross[..., 10] <= 0.5] = np.nan
        forward = forward.reshape(n_theta, n_psi, n_r, 2, 9)
    return KerrViewerTables(chi, float(r_v), float(theta_v), radii, out, time.perf_counter() - t0, len(dirs),
                            forward, {"n_theta": n_theta, "n_in": n_in, "n_out": n_out, "edge": SKY_EDGE,
                                      "near": SKY_NEAR})


#: grid points along φ_P that _fill_gaps bridges
FILL_ROWS = 6


def _fill_gaps(data):
    """Fill the grid points within FILL_ROWS of φ_P = 0 and π that no sky triangle covered (NaN) from the
    nearest covered point along φ_P (the same layer and χ_P): there the (φ_P, χ_P) chart has its poles
    and the sky's triangles span too wide a range of χ_P to be drawn, though every point has an image of
    every order. The values are offsets from the Schwarzschild ray, smooth along φ_P. (Holes elsewhere
    are left: next to a caustic the nearest point may hold another image.)"""
    n_phi = data.shape[1]
    bad = np.isnan(data[..., 0])
    idx = np.broadcast_to(np.arange(n_phi)[None, :, None], bad.shape)
    # nearest covered row below and above each point (−1 / n_phi where none)
    below = np.where(bad, -1, idx)
    below = np.maximum.accumulate(below, axis=1)
    above = np.where(bad, n_phi, idx)
    above = np.minimum.accumulate(above[:, ::-1], axis=1)[:, ::-1]
    d_below = np.where(below >= 0, idx - below, n_phi)
    d_above = np.where(above < n_phi, above - idx, n_phi)
    src = np.where(d_below <= d_above, below, above)
    near_pole = (idx < FILL_ROWS) | (idx >= n_phi - FILL_ROWS)
    fill = bad & near_pole & (np.minimum(d_below, d_above) <= FILL_ROWS)
    i, j, l = np.nonzero(fill)
    data[i, j, l] = data[i, src[i, j, l], l]


def _texel_magnification(layer, ref, chi_spin, r, r_v, theta_v, k):
    """(n_phi, n_chi) magnification D²/D_A² of one layer of order k (physics.kerr_rays: D the distance
    P–V, D_A² the bundle's cross-section at P, measured by P's ZAMO, per solid angle at V). The table's
    own map from the grid (φ_P, χ_P) to the viewer's chart, differentiated by central differences
    (one-sided at φ_P = 0, π), times the chart's solid-angle element sin ψ/ψ, gives the solid angle at V
    of a patch of the sphere r = const; the patch's proper area is √A sin θ dθ dφ (√A/r² times the
    Euclidean r² sin φ_P dφ_P dχ_P) and the bundle's cross-section that area times |n_(r)|, the radial
    component of the light's direction at P. ref: the layer's Schwarzschild reference ray at
    REFERENCE_PHI (solve_rays)."""
    n_phi, n_chi = layer.shape[:2]
    phi = np.linspace(0.0, math.pi, n_phi)
    chi = np.arange(n_chi) * (2.0 * math.pi / n_chi)
    ps = np.interp(phi, REFERENCE_PHI, ref.psi)[:, None]
    gamma = np.interp(phi, REFERENCE_PHI, ref.gamma)
    th = chi[None, :] + (math.pi if k % 2 else 0.0)
    cs, ss = np.cos(th), np.sin(th)
    X = (ps + layer[..., 0]) * cs - layer[..., 1] * ss
    Y = (ps + layer[..., 0]) * ss + layer[..., 1] * cs
    dphi, dchi = phi[1] - phi[0], chi[1] - chi[0]
    gx, gy = np.gradient(X, dphi, axis=0), np.gradient(Y, dphi, axis=0)
    hx = (np.roll(X, -1, axis=1) - np.roll(X, 1, axis=1)) / (2.0 * dchi)
    hy = (np.roll(Y, -1, axis=1) - np.roll(Y, 1, axis=1)) / (2.0 * dchi)
    psi = np.hypot(X, Y)
    V, _, up, right = table_viewer(r_v, theta_v)
    vhat = V / r_v
    w = np.cos(chi)[None, :, None] * up + np.sin(chi)[None, :, None] * right
    P = r * (np.cos(phi)[:, None, None] * vhat + np.sin(phi)[:, None, None] * w)
    ak = chi_spin * kerr.M
    sin2 = np.clip(1.0 - (P[..., 2] / r) ** 2, 0.0, 1.0)
    big_a = (r * r + ak * ak) ** 2 - ak * ak * (r * r - 2.0 * kerr.M * r + ak * ak) * sin2
    n_r = np.abs(layer[..., 4] + np.cos(gamma)[:, None])
    with np.errstate(invalid="ignore", divide="ignore"):
        screen = np.abs(gx * hy - gy * hx) * np.where(psi > 1e-12, np.sin(psi) / psi, 1.0)
        d2 = r * r + r_v * r_v - 2.0 * r * r_v * np.cos(phi)[:, None]
        area = np.sqrt(big_a) * np.sin(phi)[:, None] * n_r  # cross-section per dφ_P dχ_P
        mag = screen * d2 / area
    # on the axis O–V (φ_P = 0, π) the ratio is 0/0: the value next to it
    mag[0], mag[-1] = mag[1], mag[-2]
    return mag


def _trilinear(tab, fr, fp, fc):
    """tab (n_r, n_phi, n_chi, C) at fractional indices (N,) each; periodic in the last axis."""
    n_r, n_p, n_c = tab.shape[:3]
    i = np.clip(np.floor(fr).astype(np.int64), 0, n_r - 2)
    j = np.clip(np.floor(fp).astype(np.int64), 0, n_p - 2)
    l0 = np.floor(fc).astype(np.int64)
    tr, tp, tc = (fr - i)[:, None], (fp - j)[:, None], (fc - l0)[:, None]
    l0m, l1m = l0 % n_c, (l0 + 1) % n_c

    def lerp_c(ii, jj):
        return tab[ii, jj, l0m] * (1 - tc) + tab[ii, jj, l1m] * tc

    a = lerp_c(i, j) * (1 - tp) + lerp_c(i, j + 1) * tp
    b = lerp_c(i + 1, j) * (1 - tp) + lerp_c(i + 1, j + 1) * tp
    return a * (1 - tr) + b * tr


def project(tables: KerrViewerTables, P, k, phi_v: float = 0.0, refine: bool = True) -> dict:
    """The image of order k of world points P (N, 3) for the tables' viewer at azimuth φ_V = phi_v: sky
    (N, 3) world unit direction where the viewer (its ZAMO frame) sees it, emit (N, 3) the direction the
    light leaves P (P's ZAMO frame), redshift, length, magnification (N,), NaN where the table has none.
    With refine (and the forward table kept) the image is then solved on the forward table from the
    tables' image (kerr_forward.refine): sky, emit, redshift and length of the points where that
    converges (refined (N,) bool) are the solution's; the magnification stays the table's."""
    from ..physics.api import solve_rays

    P = np.atleast_2d(np.asarray(P, np.float64))
    c, s = math.cos(-phi_v), math.sin(-phi_v)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    Q = P @ rot.T  # into the table's frame, φ_V = 0
    V, centre, up, right = table_viewer(tables.r_v, tables.theta_v)
    r, phi_p, chi_p, w = point_coords(Q, V, up, right)
    x = np.log(np.clip(r, R_MIN, R_MAX) - 1.0)
    x0, x1 = math.log(tables.radii[0] - 1.0), math.log(tables.radii[-1] - 1.0)
    fr = (x - x0) / (x1 - x0) * (len(tables.radii) - 1)
    fp = phi_p / math.pi * (tables.n_phi - 1)
    fc = chi_p / (2.0 * math.pi) * tables.n_chi
    v = _trilinear(tables.data[k].astype(np.float64), fr, fp, fc)
    sol = solve_rays(r, phi_p, tables.r_v, k, full=False)
    ps = sol.psi
    th_s = chi_p + (math.pi if k % 2 else 0.0)
    cs, ss = np.cos(th_s), np.sin(th_s)
    X = ps * cs + v[:, 0] * cs - v[:, 1] * ss
    Y = ps * ss + v[:, 0] * ss + v[:, 1] * cs
    sky = chart_direction(tables.r_v, tables.theta_v, np.hypot(X, Y), np.arctan2(Y, X))
    ph, e, b = _plane_frame(Q, V, w, phi_p)
    sgn = -1.0 if k % 2 else 1.0
    emit = (v[:, 4:5] + np.cos(sol.gamma)[:, None]) * ph + (v[:, 5:6] + sgn * np.sin(sol.gamma)[:, None]) * e \
        + v[:, 6:7] * b
    emit = emit / np.linalg.norm(emit, axis=1, keepdims=True)
    f_s = np.sqrt((1.0 - 1.0 / r) / (1.0 - 1.0 / tables.r_v))
    dist = np.linalg.norm(Q - V, axis=1)
    ok = np.isfinite(v[:, 0]) & (r >= R_MIN) & (r <= R_MAX)
    redshift, length = v[:, 2] * f_s, v[:, 3] * dist
    refined = np.zeros(len(Q), bool)
    if refine and tables.forward is not None and ok.any():
        from .kerr_forward import refine as solve_forward

        idx = np.nonzero(ok)[0]
        fw = solve_forward(tables, Q[idx], k, sky[idx])
        # where the two agree the tables' smooth corrections to the exact Schwarzschild ray are the finer
        with np.errstate(invalid="ignore"):
            use = fw["ok"] & (np.arccos(np.clip(np.sum(fw["sky"] * sky[idx], axis=1), -1.0, 1.0)) > REFINE_APART_RAD)
        got = idx[use]
        refined[got] = True
        sky[got], emit[got] = fw["sky"][use], fw["emit"][use]
        redshift[got], length[got] = fw["redshift"][use], fw["length"][use]
    # back to world axes: rot is a rotation, its inverse its transpose (row vectors: · rot)
    return {"sky": sky @ rot, "emit": emit @ rot, "redshift": redshift, "length": length,
            "magnification": v[:, 7], "ok": ok, "refined": refined}
