"""The reference renderer: per-pixel exact rays (kernel.py) + the rasterizer's shading model, on the CPU.

Shading follows render/shaders/{mesh,lines,points,blackbody}.wgsl: base colour = material colour ×
vertex colour × texture(uv, bilinear in linear light, u repeats, v clamps) × black body at T' = f·T
in the object's radiance mode (blackbody(): colour only, or the physical B_ν(T'); stars by flux in
stars.py)
(T interpolated, f = sqrt((1 − 1/p)/(1 − 1/v)) at the exact hit point times the Doppler factor of the
interpolated velocity, or of the exact velocity of a stationary flow such as the disc's Rotation, times
a moving viewer's Doppler factor D = 1/(γ (1 − β·d')) at the pixel's direction d'); emissive: base;
otherwise Phong per light (at most 4; a default light when the scene has none) with the view vector =
the direction in which the light leaves the hit point towards the viewer, exact from the orbit. Lines:
colour × black body at the line's own point (light leaving it in the solver's direction γ). Point
sprites: discs around the exact image whose radius on screen is
size_px/2 (scaled by sqrt of the solver's magnification and clamped when it is on, with the
rasterizer's gain), coverage ramp 1 px wide, added on top like the rasterizer's blending.
The shadow (captured rays) is black; escaped rays show the background; × exposure at the end.
`geometry` (for compare.py) marks every pixel an object covers, whatever its colour.

Coverage (`raytrace(..., coverage=True)`, the reference of compare.py): each pixel whose 3 × 3
neighbourhood of centre rays is not all object or all background is traced again at COVERAGE_N ×
COVERAGE_N stratified sub-samples (`subsample_offsets`), each classified by the same geometric rule as
the pixel centres; its coverage is the share of its sub-samples that hit an object. Every other pixel
keeps its centre ray's class as coverage 0 or 1 for all its sub-samples.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np

from .. import R_MAX, R_MIN
from ..colour import LUT_T_MIN, blackbody_rgb
from ..errors import InputError
from ..render.packing import DrawKind, mesh_normals, object_kind
from ..scene.objects import DirectionalLight
from . import kernel as K
from .bvh import BVH
from .frames import T_MASK, TOL
from .stars import flux_star_image

#: default azimuth step (radians) and the shortening for fast radial stretches: Δφ = min(H, ETA·u/|u'|)
H_STEP = 0.04
ETA = 0.1


@dataclass
class TraceResult:
    image: np.ndarray      # (H, W, 3) float32 linear RGB (after exposure)
    kind: np.ndarray       # (H, W) int: 0 background, 1 captured (shadow), 2 triangle, 3 line
    order: np.ndarray      # (H, W) image order of the surface hit (−1: none)
    position: np.ndarray   # (H, W, 3) world hit point (NaN: none)
    view: np.ndarray       # (H, W, 3) direction the light leaves the hit point towards the viewer
    object_id: np.ndarray  # (H, W) index into scene.objects of the surface hit (−1: none)
    points: np.ndarray     # (H, W, 3) linear RGB added by point sprites (before exposure)
    mask: np.ndarray       # (H, W) bool: an object is seen (surface hit, or a visible sprite)
    geometry: np.ndarray   # (H, W) bool: an object covers the pixel centre, whatever its colour (compare.py)
    seconds: float
    #: coverage=True only: (H, W) share of each pixel's sub-samples that an object covers, in [0, 1]
    coverage: np.ndarray | None = None
    #: coverage=True only: (n·H, n·W) bool, sub-sample (a, b) of pixel (row, col) at [n·row + b, n·col + a]
    subsamples: np.ndarray | None = None
    #: coverage=True only: (H, W) bool, the pixels traced at sub-samples (the others copy their centre)
    refined: np.ndarray | None = None
    coverage_seconds: float = 0.0
    coverage_rays: int = 0
    #: whether a part of this result was read from a cache.ReferenceStore (seconds: its compute time then)
    reused: bool = False


#: sub-samples per pixel side of the coverage pass (COVERAGE_N² rays per refined pixel)
COVERAGE_N = 4


def viewer_directions(camera, px, py) -> np.ndarray:
    """Unit world directions (N, 3), in the viewer's own (possibly moving) frame, of the sky points at
    image pixel coordinates (px, py) (N,) (pixel i covers [i, i + 1)): the camera formula inverted,
    x = (2 px/W − 1)·tan(fov/2), y = (1 − 2 py/H)·tan(fov/2)·H/W, z = 1 in the camera axes (right, up,
    forward)."""
    right, up, fwd = camera.basis
    t = camera.tan_half_fov
    x = (2.0 * np.asarray(px, float) / camera.width - 1.0) * t
    y = (1.0 - 2.0 * np.asarray(py, float) / camera.height) * t * camera.height / camera.width
    d = x[:, None] * right + y[:, None] * up + fwd
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def subsample_offsets(n: int = COVERAGE_N) -> np.ndarray:
    """(n, n, 2) positions (x, y) in [0, 1)² inside a pixel (pixel units) of sub-sample [b, a]:
    one in each cell (a, b) of an n × n grid, shifted inside its cell so that the n² samples have n²
    distinct x and n² distinct y (a deterministic correlated multi-jitter): x = (a + (b + ½)/n)/n,
    y = (b + (a + ½)/n)/n. An edge parallel to a pixel side is then resolved to 1/n² px, not 1/n."""
    a = np.arange(n)[None, :]
    b = np.arange(n)[:, None]
    x = (a + (b + 0.5) / n) / n
    y = (b + (a + 0.5) / n) / n
    return np.stack(np.broadcast_arrays(x, y), axis=-1)


def _srgb_to_linear(img_u8):
    c = img_u8[..., :3].astype(np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _bilinear(tex, uv):
    h, w = tex.shape[:2]
    x = uv[:, 0] * w - 0.5
    y = uv[:, 1] * h - 0.5
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = (x - x0)[:, None]
    fy = (y - y0)[:, None]
    i0 = np.mod(x0.astype(np.int64), w)
    i1 = np.mod(x0.astype(np.int64) + 1, w)
    j0 = np.clip(y0.astype(np.int64), 0, h - 1)
    j1 = np.clip(y0.astype(np.int64) + 1, 0, h - 1)
    return ((tex[j0, i0] * (1 - fx) + tex[j0, i1] * fx) * (1 - fy)
            + (tex[j1, i0] * (1 - fx) + tex[j1, i1] * fx) * fy)


def blackbody(t_rest, f, radiance: str = "color"):
    """The shader's blackbody_mode(t_rest, f, mode) through bhraster.colour.blackbody_rgb (black when too
    cold): radiance "color" rgb(T')·Y(T')/Y(T), "blackbody" the physical rgb(T')·Y(T') (T' = f·T)."""
    t_rest = np.asarray(t_rest, float)
    seen = np.asarray(f, float) * t_rest
    out = blackbody_rgb(np.maximum(seen, 1.0), np.maximum(t_rest, 1.0), radiance=radiance)
    out[(t_rest <= 0.0) | (seen < LUT_T_MIN)] = 0.0
    return out


def _doppler(f, vel, view):
    """Frequency ratio f (ν_V over ν of the local static observer or ZAMO) times the Doppler factor
    sqrt(1 − β²)/(1 − β·n) of an emitter moving at vel (N, 3; None: at rest) relative to that observer,
    for light leaving along view (N, 3)."""
    if vel is None:
        return f
    b2 = np.einsum("ij,ij->i", vel, vel)
    return f * np.sqrt(np.maximum(1.0 - b2, 0.0)) / np.maximum(1.0 - np.einsum("ij,ij->i", vel, view), 1e-6)


def _shift(p, v, vel, view):
    """Static redshift at radius p (viewer at radius v) times the Doppler factor of velocity vel for light
    leaving along view."""
    return _doppler(np.sqrt((1.0 - 1.0 / p) / (1.0 - 1.0 / v)), vel, view)


def _velocity(o, P, interpolated):
    """Static-frame 3-velocity (units of c) of object o's emitter at the hit points P (N, 3): its
    stationary flow's (scene.motion.Rotation.beta_at, the GPU's definition), else the interpolated
    per-vertex velocities (`interpolated()`, None when the object has none)."""
    if o.motion is not None:
        return o.motion.beta_at(P)
    return interpolated() if o.geometry.velocities is not None else None


def _cam_array(camera) -> np.ndarray:
    """The kernel's camera: (V, right, up, fwd, β, γ), β the viewer's static-frame 3-velocity (units of c)."""
    right, up, fwd = camera.basis
    return np.concatenate([camera.position, right, up, fwd, camera.velocity, [camera.gamma]]).astype(np.float64)


def viewer_doppler(camera) -> np.ndarray:
    """(H, W) frequency ratio ν_viewer/ν_static of each pixel centre's light, D = 1/(γ (1 − β·d')), d' the
    pixel's direction in the moving viewer's frame (1 for a static viewer); it multiplies f."""
    if not camera.moving:
        return np.ones((camera.height, camera.width))
    return 1.0 / (camera.gamma * (1.0 - camera.pixel_directions() @ camera.velocity))


def check_static(scene) -> None:
    """InputError for scene objects on world lines other than stationary flows (retarded-time tracing is
    not implemented)."""
    for o in scene.objects:
        m = o.motion
        if m is not None and not m.stationary:
            raise InputError(f"the ray tracer does not support moving objects yet (a {type(o).__name__.lower()} "
                             f"moves on the world line {type(m).__name__}); render this scene with bhraster render")


def _valid(p):
    r = np.linalg.norm(p, axis=-1)
    return (r >= R_MIN) & (r <= R_MAX)


class _Prepared:
    """Scene geometry flattened for the kernel."""

    def __init__(self, scene):
        check_static(scene)
        tri_p, tri_n, tri_single, tri_obj, tri_face = [], [], [], [], []
        seg_a, seg_b, seg_hw, seg_kind, seg_obj, seg_loc = [], [], [], [], [], []
        self.normals = {}
        magnify = bool(scene.magnification)
        hwmax = 1.0
        for j, o in enumerate(scene.objects):
            draw = object_kind(o).draw
            g = o.geometry
            if draw is DrawKind.TRI:
                if len(g.indices) == 0:
                    continue
                nrm = mesh_normals(o)  # the rasterizer's own normals
                self.normals[j] = nrm
                ok = np.any(_valid(g.positions)[g.indices], axis=1)  # hits are clipped to valid radii
                f = g.indices[ok]
                tri_p.append(g.positions[f])
                tri_n.append(nrm[f])
                tri_single.append(np.full(len(f), not o.material.double_sided))
                tri_obj.append(np.full(len(f), j))
                tri_face.append(np.nonzero(ok)[0])
            elif draw is DrawKind.LINE:
                if len(g.indices) == 0:
                    continue
                s = g.indices
                ok = np.any(_valid(g.positions)[s], axis=1)  # hits are clipped to valid radii
                hw = 0.5 * max(o.material.width_px, 1.0) + 0.01
                seg_a.append(g.positions[s[ok, 0]])
                seg_b.append(g.positions[s[ok, 1]])
                seg_hw.append(np.full(ok.sum(), hw))
                seg_kind.append(np.zeros(ok.sum(), np.int64))
                seg_obj.append(np.full(ok.sum(), j))
                seg_loc.append(np.nonzero(ok)[0])
                hwmax = max(hwmax, hw)
            else:  # DrawKind.POINT
                ok = _valid(g.positions)
                r0 = 0.5 * o.material.size_px
                seg_a.append(g.positions[ok])
                seg_b.append(g.positions[ok])
                seg_hw.append(np.full(ok.sum(), r0))
                seg_kind.append(np.ones(ok.sum(), np.int64))
                seg_obj.append(np.full(ok.sum(), j))
                seg_loc.append(np.nonzero(ok)[0])
                hwmax = max(hwmax, (4.0 * r0 if magnify else max(r0, 0.5)) + 1.0)
        cat = lambda xs, shape, dt=np.float64: (np.concatenate(xs).astype(dt) if xs else np.zeros(shape, dt))
        self.tri_p = np.ascontiguousarray(cat(tri_p, (0, 3, 3)))
        self.tri_n = np.ascontiguousarray(cat(tri_n, (0, 3, 3)))
        self.tri_single = cat(tri_single, (0,), np.bool_)
        self.tri_obj = cat(tri_obj, (0,), np.int64)
        self.tri_face = cat(tri_face, (0,), np.int64)
        self.seg_a = np.ascontiguousarray(cat(seg_a, (0, 3)))
        self.seg_b = np.ascontiguousarray(cat(seg_b, (0, 3)))
        self.seg_hw = cat(seg_hw, (0,))
        self.seg_kind = cat(seg_kind, (0,), np.int64)
        self.seg_obj = cat(seg_obj, (0,), np.int64)
        self.seg_loc = cat(seg_loc, (0,), np.int64)
        self.hwmax = hwmax
        # radial ranges of the primitives (chords entirely outside skip the BVH query)
        if len(self.seg_a):
            ab = self.seg_b - self.seg_a
            tt = np.clip(-np.einsum("ij,ij->i", self.seg_a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300),
                         0.0, 1.0)
            self.seg_rrange = (float(np.linalg.norm(self.seg_a + tt[:, None] * ab, axis=1).min()),
                               float(max(np.linalg.norm(self.seg_a, axis=1).max(),
                                         np.linalg.norm(self.seg_b, axis=1).max())))
        else:
            self.seg_rrange = (np.inf, -np.inf)
        self.tri_rmax = float(np.linalg.norm(self.tri_p, axis=2).max()) if len(self.tri_p) else -1.0
        self.magnify = magnify
        tb = BVH(self.tri_p.min(axis=1), self.tri_p.max(axis=1)) if len(self.tri_p) else BVH(np.zeros((0, 3)), np.zeros((0, 3)))
        sb = BVH(np.minimum(self.seg_a, self.seg_b), np.maximum(self.seg_a, self.seg_b))
        self.tb = tb.arrays
        self.sb = sb.arrays
        # the kernel needs at least one primitive of each array (numba typing of empty arrays is fine)


def order_mask(scene) -> np.ndarray:
    """(4,) bool: the image orders 0–3 the scene draws (the kernels' omask)."""
    return np.array([k in scene.orders for k in range(4)], np.bool_)


def _params(scene, camera, prep, h, eta):
    """The kernel's (params, omask): steps, sweep of the highest order, camera size, reach, radii."""
    params = np.array([h, eta, (max(scene.orders) + 1) * math.pi, camera.width, camera.tan_half_fov,
                       camera.height, prep.hwmax, *prep.seg_rrange, prep.tri_rmax, R_MIN, R_MAX], np.float64)
    return params, order_mask(scene)


def raytrace(scene, camera, h: float = H_STEP, eta: float = ETA, progress: bool = True,
             rows_per_chunk: int | None = None, coverage: bool = False, n: int = COVERAGE_N,
             store=None) -> TraceResult:
    """Trace every pixel centre of `camera` through `scene`; returns a TraceResult. coverage=True: also
    the n × n sub-sample coverage of the pixels next to a boundary of the centres' classification
    (module docstring; TraceResult.coverage, .subsamples, .refined). store: a cache.ReferenceStore of
    this scene, camera, n, h and eta; the centre pass and each chunk of the coverage pass are read from
    it when there and written to it when traced. TraceResult.seconds: the compute time of the centre
    pass plus the coverage pass (of a stored part, the time it took when traced). Around a spinning
    hole (scene.spin > 0) the rays are Kerr geodesics (kerr_tracer.py; `eta` unused)."""
    if scene.spin:
        from .kerr_tracer import KerrTracer

        tracer = KerrTracer(scene, camera, h)
        return traced(tracer.centres, tracer.geometry, progress, coverage, n, store)
    prep = _Prepared(scene)
    cam = _cam_array(camera)
    params, omask = _params(scene, camera, prep, h, eta)

    def centres(progress: bool) -> TraceResult:
        W, H = camera.width, camera.height
        NP = K.N_POINT_SLOTS
        out_f = np.full((H, W, 9), np.nan)
        out_i = np.zeros((H, W, 4), np.int64)
        pts_idx = -np.ones((H, W, NP), np.int64)
        pts_w = np.zeros((H, W, NP))
        pts_view = np.zeros((H, W, NP, 3))
        step = rows_per_chunk or max(2, min(16, H // 20 or 1))
        from tqdm import tqdm

        bar = tqdm(total=H, desc="raytrace", unit="row", file=sys.stderr, disable=not progress, leave=False)
        for r0 in range(0, H, step):
            r1 = min(H, r0 + step)
            K.trace_rows(r0, r1, cam, params, omask, prep.tri_p, prep.tri_n, prep.tri_single, prep.tb,
                         prep.seg_a, prep.seg_b, prep.seg_hw, prep.seg_kind, prep.magnify, prep.sb,
                         out_f, out_i, pts_idx, pts_w, pts_view)
            bar.update(r1 - r0)
        bar.close()
        return _shade(scene, camera, prep, out_f, out_i, pts_idx, pts_w, pts_view)

    return traced(centres, lambda px, py: _trace_geometry(scene, camera, prep, cam, params, omask, px, py),
                  progress, coverage, n, store)


def traced(centres, trace_geometry, progress: bool, coverage: bool, n: int, store) -> TraceResult:
    """The centre pass `centres(progress) -> TraceResult` (read from / written to store when given), timed,
    then with coverage=True the coverage pass through trace_geometry(px, py) (_coverage)."""
    res = store.load_centre() if store is not None else None
    if res is not None:
        res.reused = True
    else:
        t0 = time.perf_counter()
        res = centres(progress)
        res.seconds = time.perf_counter() - t0
        if store is not None:
            store.save_centre(res)
    if coverage:
        _coverage(res, trace_geometry, n, progress, store)
        res.seconds += res.coverage_seconds
    return res


#: rays per kernel call of the coverage pass (progress, memory, and the chunks of a ReferenceStore)
CHUNK = 32768


def _trace_geometry(scene, camera, prep, cam, params, omask, px, py) -> np.ndarray:
    """(N,) bool: the geometric class (an object covers it, the centres' rule) of the sky points at image
    pixel coordinates (px, py) (N,), one exact ray each."""

    dm = viewer_directions(camera, px, py)
    dirs = np.ascontiguousarray(camera.to_static(dm))  # the frame the orbits start in
    m = len(dirs)
    NP = K.N_POINT_SLOTS
    out_f = np.full((m, 9), np.nan)
    out_i = np.zeros((m, 4), np.int64)
    pts_idx = -np.ones((m, NP), np.int64)
    pts_w = np.zeros((m, NP))
    K.trace_dirs(dirs, cam, params, omask, prep.tri_p, prep.tri_n, prep.tri_single, prep.tb, prep.seg_a,
                 prep.seg_b, prep.seg_hw, prep.seg_kind, prep.magnify, prep.sb, out_f, out_i, pts_idx, pts_w,
                 np.zeros((m, NP, 3)))
    geo = (out_i[:, 0] == K.TRIANGLE) | (out_i[:, 0] == K.LINE)
    if (pts_idx >= 0).any():
        # the viewer's Doppler factor D = 1/(γ (1 − β·d')) at each sample's own direction (viewer_doppler)
        dop = 1.0 / (camera.gamma * (1.0 - dm @ camera.velocity)) if camera.moving else np.ones(m)
        geo |= _sprite_geometry(scene, prep, pts_idx, pts_w, dop, float(np.linalg.norm(camera.position)))
    return geo


def _coverage(res, trace_geometry, n, progress, store=None) -> None:
    """Fill res.coverage, .subsamples, .refined, .coverage_rays, .coverage_seconds: pixels whose 3 × 3
    neighbourhood of centre classes is mixed are traced at the n × n sub-samples of subsample_offsets(n)
    (trace_geometry(px, py) -> (N,) bool, the class of the rays at those image pixel coordinates); the
    others copy their centre's class. store: chunks of CHUNK rays read from / written to it."""
    from scipy import ndimage
    from tqdm import tqdm

    g = res.geometry
    H, W = g.shape
    refined = ndimage.maximum_filter(g, size=3, mode="nearest") != ndimage.minimum_filter(g, size=3, mode="nearest")
    sub = np.repeat(np.repeat(g, n, axis=0), n, axis=1)
    if n == 1:  # the centre rays are the sub-samples
        refined[:] = False
    rows, cols = np.nonzero(refined)
    off = subsample_offsets(n).reshape(-1, 2)  # [b·n + a] -> (x, y)
    px = (cols[:, None] + off[None, :, 0]).ravel()
    py = (rows[:, None] + off[None, :, 1]).ravel()
    geo = np.empty(len(px), bool)
    bar = tqdm(total=len(px), desc="coverage", unit="ray", unit_scale=True, file=sys.stderr,
               disable=not progress, leave=False)
    seconds = 0.0
    for i0 in range(0, len(px), CHUNK):
        i1 = min(len(px), i0 + CHUNK)
        got = store.load_chunk(i0, i1) if store is not None else None
        if got is None:
            t0 = time.perf_counter()
            g = trace_geometry(px[i0:i1], py[i0:i1])
            got = (g, time.perf_counter() - t0)
            if store is not None:
                store.save_chunk(i0, i1, *got)
        else:
            res.reused = True
        geo[i0:i1] = got[0]
        seconds += got[1]
        bar.update(i1 - i0)
    bar.close()
    geo = geo.reshape(-1, n, n)  # [pixel, b, a]
    blocks = sub.reshape(H, n, W, n).transpose(0, 2, 1, 3)  # a view: [row, col, b, a]
    blocks[rows, cols] = geo
    res.subsamples = sub
    res.coverage = blocks.mean(axis=(2, 3))
    res.refined = refined
    res.coverage_rays = int(len(px))
    res.coverage_seconds = seconds


def trace_directions(scene, camera, directions, h: float = H_STEP, eta: float = ETA) -> dict:
    """Trace unit world directions (N, 3) from the camera's viewer through the scene: returns kind (N,),
    hit position (N, 3), view (N, 3), order (N,), object_id (N,) and azimuth swept phi (N,). Around a
    spinning hole the directions are in the viewer's ZAMO frame, phi is the angular phase ψ
    (kerr_kernel.py) and the result adds redshift (N,), ν_V/ν_P between the ZAMOs at V and at the hit."""
    if scene.spin:
        from .kerr_tracer import trace_directions_kerr

        return trace_directions_kerr(scene, camera, directions, h)
    prep = _Prepared(scene)
    cam = _cam_array(camera)
    dirs = np.asarray(directions, np.float64).reshape(-1, 3)
    dirs = np.ascontiguousarray(dirs / np.linalg.norm(dirs, axis=1, keepdims=True))
    n = len(dirs)
    params, omask = _params(scene, camera, prep, h, eta)
    NP = K.N_POINT_SLOTS
    out_f = np.full((n, 9), np.nan)
    out_i = np.zeros((n, 4), np.int64)
    K.trace_dirs(dirs, cam, params, omask, prep.tri_p, prep.tri_n, prep.tri_single, prep.tb, prep.seg_a,
                 prep.seg_b, prep.seg_hw, prep.seg_kind, prep.magnify, prep.sb, out_f, out_i,
                 -np.ones((n, NP), np.int64), np.zeros((n, NP)), np.zeros((n, NP, 3)))
    kind = out_i[:, 0]
    hit = (kind == K.TRIANGLE) | (kind == K.LINE)
    obj = np.full(n, -1)
    if hit.any():
        prim = out_i[hit, 1]
        obj[hit] = np.where(kind[hit] == K.TRIANGLE, prep.tri_obj[np.minimum(prim, max(len(prep.tri_obj) - 1, 0))]
                            if len(prep.tri_obj) else -1,
                            prep.seg_obj[np.minimum(prim, max(len(prep.seg_obj) - 1, 0))] if len(prep.seg_obj) else -1)
    return {"kind": kind, "position": np.where(hit[:, None], out_f[:, 2:5], np.nan), "view": out_f[:, 5:8],
            "order": np.where(hit, out_i[:, 2], -1), "object_id": obj, "phi": out_f[:, 8]}


def _shade(scene, camera, prep, out_f, out_i, pts_idx, pts_w, pts_view, fgrav=None) -> TraceResult:
    """The TraceResult of the kernel's per-pixel hits. fgrav (H, W): ν_V/ν_P between the ZAMOs at the
    viewer and at each hit (a spinning hole); None: the static observers' sqrt((1 − 1/p)/(1 − 1/v))."""
    H, W = out_i.shape[:2]
    v = float(np.linalg.norm(camera.position))
    kind = out_i[..., 0].copy()
    img = np.empty((H, W, 3))
    img[:] = scene.background
    img[kind == K.CAPTURED] = 0.0
    obj_id = -np.ones((H, W), np.int64)
    pos = out_f[..., 2:5]
    view = out_f[..., 5:8]
    lights = list(scene.lights) or [DirectionalLight()]
    lights = lights[:4]
    dop = viewer_doppler(camera)  # the moving viewer's Doppler factor per pixel (1: static)
    # triangles
    tm = kind == K.TRIANGLE
    if tm.any():
        prim = out_i[..., 1][tm]
        obj_id[tm] = prep.tri_obj[prim]
    lm = kind == K.LINE
    if lm.any():
        obj_id[lm] = prep.seg_obj[out_i[..., 1][lm]]
    for j, o in enumerate(scene.objects):
        sel = (obj_id == j) & tm
        if sel.any() and object_kind(o).draw is DrawKind.TRI:
            prim = out_i[..., 1][sel]
            g = o.geometry
            face = g.indices[prep.tri_face[prim]]
            a = out_f[..., 0][sel][:, None]
            b = out_f[..., 1][sel][:, None]
            c = 1.0 - a - b
            lerp = lambda arr: c * arr[face[:, 0]] + a * arr[face[:, 1]] + b * arr[face[:, 2]]
            p = np.linalg.norm(pos[sel], axis=1)
            vw = view[sel]
            m = o.material
            base = np.ones((len(p), 3)) * np.asarray(m.color)
            if g.colors is not None:
                base = base * lerp(g.colors)
            if m.texture is not None:
                uv = lerp(g.uvs) if g.uvs is not None else np.zeros((len(p), 2))
                base = base * _bilinear(_srgb_to_linear(m.texture), uv)
            if o.black_body:
                t = g.temperatures if g.temperatures is not None else np.full(g.n_vertices, m.temperature)
                vel = _velocity(o, pos[sel], lambda: lerp(g.velocities))
                f = _shift(p, v, vel, vw) if fgrav is None else _doppler(fgrav[sel], vel, vw)
                base = base * blackbody(lerp(t[:, None])[:, 0], f * dop[sel], m.radiance)
            if m.emissive:
                rgb = base
            else:
                nrm = lerp(prep.normals[j])
                ln = np.linalg.norm(nrm, axis=1, keepdims=True)
                n = np.where(ln > np.sqrt(1e-12), nrm / np.where(ln > 0, ln, 1.0), vw)
                n = np.where(np.einsum("ij,ij->i", n, vw)[:, None] < 0.0, -n, n)
                rgb = np.zeros_like(base)
                for L in lights:
                    l = -np.asarray(L.direction, float)
                    col = np.asarray(L.color, float) * L.intensity
                    nl = n @ l
                    diff = np.maximum(nl, 0.0)
                    refl = -l[None, :] + 2.0 * nl[:, None] * n  # reflect(−l, n)
                    spec = np.where(diff > 0.0, np.maximum(np.einsum("ij,ij->i", refl, vw), 0.0) ** m.shininess, 0.0)
                    rgb += col * (base * (m.ambient + m.diffuse * diff)[:, None] + m.specular * spec[:, None])
            img[sel] = rgb
        sel = (obj_id == j) & lm
        if sel.any() and object_kind(o).draw is DrawKind.LINE:
            loc = prep.seg_loc[out_i[..., 1][sel]]
            g = o.geometry
            sg = g.indices[loc]
            t = out_f[..., 0][sel]
            temps = o.temperatures
            T = (1 - t) * temps[sg[:, 0]] + t * temps[sg[:, 1]]
            vel = _velocity(o, pos[sel], lambda: (1 - t)[:, None] * g.velocities[sg[:, 0]]
                            + t[:, None] * g.velocities[sg[:, 1]])
            p = np.linalg.norm(pos[sel], axis=1)
            img[sel] = np.asarray(o.material.color) * blackbody(T, _shift(p, v, vel, view[sel]) * dop[sel],
                                                                 o.material.radiance)
    # point sprites, added on top
    add = np.zeros((H, W, 3))
    have = pts_idx >= 0
    if have.any():
        idx = pts_idx[have]
        wgt = pts_w[have]
        pv = pts_view[have]
        rgb = np.zeros((len(idx), 3))
        objs = prep.seg_obj[idx]
        locs = prep.seg_loc[idx]
        pdop = np.broadcast_to(dop[..., None], have.shape)[have]
        for j in np.unique(objs):
            o = scene.objects[j]
            if o.material.radiance == "blackbody":  # stars by flux: flux_star_image
                continue
            s = objs == j
            li = locs[s]
            P = o.geometry.positions[li]
            vel = _velocity(o, P, lambda: o.geometry.velocities[li])
            f = _shift(np.linalg.norm(P, axis=1), v, vel, pv[s]) * pdop[s]
            rgb[s] = (np.asarray(o.material.color) * o.brightness[li][:, None] * blackbody(o.temperatures[li], f)
                      * wgt[s][:, None])
        contrib = np.zeros(have.shape + (3,))
        contrib[have] = rgb
        add = contrib.sum(axis=2)
    add = add + flux_star_image(scene, camera, out_f, kind, dop, blackbody, _shift, _velocity)
    img = (img + add) * scene.exposure
    geometry = (kind == K.TRIANGLE) | (kind == K.LINE)
    if have.any():
        geometry |= _sprite_geometry(scene, prep, pts_idx, pts_w, dop, v)
    order = np.where((kind == K.TRIANGLE) | (kind == K.LINE), out_i[..., 2], -1)
    posn = np.where(((kind == K.TRIANGLE) | (kind == K.LINE))[..., None], pos, np.nan)
    mask = (kind == K.TRIANGLE) | (kind == K.LINE) | (np.max(add * scene.exposure, axis=2) > 1e-3)
    return TraceResult(image=img.astype(np.float32), kind=kind, order=order, position=posn, view=view,
                       object_id=obj_id, points=add, mask=mask, geometry=geometry, seconds=0.0)


def _sprite_geometry(scene, prep, pts_idx, pts_w, dop, v) -> np.ndarray:
    """(...) bool: rays whose point sprites, drawn white at T_MASK as compare.geometry_scene draws them for
    the rasterizer, add more than TOL. pts_idx, pts_w (..., N_POINT_SLOTS): the kernel's sprite indices
    (−1: none) and coverage weights per ray; dop (...): the viewer's Doppler factor per ray; v = |V|.
    The static redshift f = sqrt((1 − 1/p)/(1 − 1/v)) at each sprite (the mask scene has no velocities)."""

    have = pts_idx >= 0
    out = np.zeros(pts_idx.shape[:-1], bool)
    if not have.any():
        return out
    p = np.linalg.norm(_sprite_positions(scene, prep, pts_idx[have]), axis=1)
    f = np.sqrt((1.0 - 1.0 / p) / (1.0 - 1.0 / v))
    f = f * np.broadcast_to(np.asarray(dop, float)[..., None], have.shape)[have]
    white = np.zeros(have.shape + (3,))
    white[have] = blackbody(np.full(len(f), T_MASK), f) * pts_w[have][:, None]
    return white.sum(axis=-2).max(axis=-1) > TOL


def _sprite_positions(scene, prep, idx):
    """World positions (N, 3) of the sprites with kernel indices idx (into prep.seg_*)."""
    out = np.empty((len(idx), 3))
    objs = prep.seg_obj[idx]
    for j in np.unique(objs):
        s = objs == j
        out[s] = scene.objects[j].geometry.positions[prep.seg_loc[idx[s]]]
    return out
