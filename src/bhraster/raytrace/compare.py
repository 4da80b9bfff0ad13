"""Image comparison of the rasterizer against the reference ray tracer.

Classification (object seen / not): for the tracer, its own id mask (a surface hit, or a point sprite
adding more than 1e-3 linear to some channel); for the rasterizer, "pixel != background colour" (any
channel differs by more than 1e-3 after exposure), except black pixels inside the shadow cone (the
rasterizer draws the shadow black). An object pixel that is itself black (a black body too cold to
see, an unlit emitter) therefore counts as background in the raster image only.

Edges: the boundary pixels of each classification (object pixels with a 4-neighbour that is not, and
vice versa); the edge distance is, for every edge pixel of one image, the Euclidean distance (px) to the
nearest edge pixel of the other (scipy.ndimage.distance_transform_edt), pooled over both directions.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy import ndimage

TOL = 1e-3


def shadow_cone(camera) -> np.ndarray:
    """(H, W) bool: pixel centres whose direction lies inside the hole's shadow (BRIEF / shadow.wgsl)."""
    W, H = camera.width, camera.height
    right, up, fwd = camera.basis
    t = camera.tan_half_fov
    xs = (2.0 * (np.arange(W) + 0.5) / W - 1.0) * t
    ys = (1.0 - 2.0 * (np.arange(H) + 0.5) / H) * t * H / W
    d = xs[None, :, None] * right + ys[:, None, None] * up + fwd
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    V = np.asarray(camera.position, float)
    v = float(np.linalg.norm(V))
    s = 1.5 * math.sqrt(3.0) * math.sqrt(1.0 - 1.0 / v) / v
    if s >= 1.0:
        psi_c = math.pi / 2
    else:
        psi_c = math.asin(s)
    if v < 1.5:
        psi_c = math.pi - psi_c
    cospsi = d @ (-V / v)
    return cospsi > math.cos(psi_c)


def raster_mask(image, scene, camera) -> np.ndarray:
    bg = np.asarray(scene.background, float) * scene.exposure
    diff = np.max(np.abs(image.astype(float) - bg), axis=2) > TOL
    black = np.max(np.abs(image.astype(float)), axis=2) <= TOL
    return diff & ~(black & shadow_cone(camera))


def edges(mask: np.ndarray) -> np.ndarray:
    m = mask.astype(bool)
    e = np.zeros_like(m)
    e[:, 1:] |= m[:, 1:] != m[:, :-1]
    e[:, :-1] |= m[:, 1:] != m[:, :-1]
    e[1:, :] |= m[1:, :] != m[:-1, :]
    e[:-1, :] |= m[1:, :] != m[:-1, :]
    return e


def edge_distances(mask_a, mask_b) -> np.ndarray:
    ea, eb = edges(mask_a), edges(mask_b)
    if not ea.any() and not eb.any():
        return np.zeros(0)
    if not ea.any() or not eb.any():
        return np.array([np.inf])
    da = ndimage.distance_transform_edt(~eb)[ea]
    db = ndimage.distance_transform_edt(~ea)[eb]
    return np.concatenate([da, db])


def metrics(raster_image, trace, scene, camera) -> dict:
    """Figures comparing a raster image (H, W, 3 linear) with a TraceResult of the same scene/camera."""
    from ..render.renderer import encode_srgb

    mr = raster_mask(raster_image, scene, camera)
    mt = trace.mask
    d = edge_distances(mr, mt)
    a = encode_srgb(raster_image).astype(float)
    b = encode_srgb(trace.image).astype(float)
    both = mr & mt
    return {
        "pixels": int(mr.size),
        "object_fraction_raster": float(mr.mean()),
        "object_fraction_trace": float(mt.mean()),
        "class_diff": float((mr != mt).mean()),
        "edge_p99_px": float(np.percentile(d, 99)) if len(d) else 0.0,
        "edge_max_px": float(d.max()) if len(d) else 0.0,
        "edge_mean_px": float(d.mean()) if len(d) else 0.0,
        "colour_diff_mean": float(np.abs(a - b).mean()),          # sRGB 8-bit units, all pixels
        "colour_diff_mean_objects": float(np.abs(a - b)[both].mean()) if both.any() else 0.0,
        "colour_diff_median_objects": float(np.median(np.abs(a - b)[both].mean(axis=1))) if both.any() else 0.0,
    }


def compare(scene, camera, renderer=None, progress: bool = False, **trace_kw) -> dict:
    """Render with the rasterizer and the ray tracer; returns metrics + run times + both images."""
    from ..render import Renderer
    from .tracer import raytrace

    r = renderer or Renderer()
    r.render(scene, camera)  # warm-up (tables, pipelines), not timed
    t0 = time.perf_counter()
    img = r.render(scene, camera)
    t_raster = time.perf_counter() - t0
    tr = raytrace(scene, camera, progress=progress, **trace_kw)
    m = metrics(img, tr, scene, camera)
    m.update(width=camera.width, height=camera.height, raster_seconds=t_raster, trace_seconds=tr.seconds)
    return {"metrics": m, "raster": img, "trace": tr}
