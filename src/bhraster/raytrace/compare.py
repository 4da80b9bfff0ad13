"""Image comparison of the rasterizer against the reference ray tracer.

Classification (object / no object) is geometric, the same rule for both renderers: a pixel is an
object pixel when some object covers its centre, whatever its colour. For the tracer that is its own
hit record (a triangle or line hit, or point sprites whose white coverage × gain exceeds TOL); for the
rasterizer it is a second frame of the same scene with every object drawn white (`geometry_scene`:
meshes emissive white, lines and sprites as black bodies at T_MASK without Doppler velocities, no
lights, black background), thresholded at TOL. A colour rule ("pixel != background") would count
objects too cold or too dark to see as background in one renderer and as objects in the other (the
disc's inner edge, where T -> 0; lattice lines next to the horizon, redshifted below the colour table),
which measures the colour model, not where the objects are. When no geometry frame is given, both
images are classified by that colour rule (`colour_mask`), identically.

Edges: the boundary pixels of each classification (object pixels with a 4-neighbour that is not, and
vice versa); the edge distance is, for every edge pixel of one image, the Euclidean distance (px) to the
nearest edge pixel of the other (scipy.ndimage.distance_transform_edt), pooled over both directions.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy import ndimage

from ..colour import LUT_T_MAX

TOL = 1e-3
#: rest temperature (K) of lines and sprites in the geometry frame: visible down to f = LUT_T_MIN/T_MASK
T_MASK = LUT_T_MAX


def static_directions(camera, d) -> np.ndarray:
    """Unit directions d (..., 3) in the moving viewer's frame -> the static frame at V (inverse boost;
    identity for a static viewer)."""
    if not camera.moving:
        return d
    beta, g = camera.velocity, camera.gamma
    bd = -(d @ beta)[..., None]
    return (d - (g * g / (g + 1.0) * bd + g) * beta) / (g * (1.0 + bd))


def shadow_cone(camera) -> np.ndarray:
    """(H, W) bool: pixel centres whose direction lies inside the hole's shadow (BRIEF / shadow.wgsl)."""
    d = static_directions(camera, camera.pixel_directions())  # a moving viewer's pixel directions -> the static frame at V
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


def geometry_scene(scene):
    """A copy of `scene` in which every object is drawn white and nothing else is: its frame, thresholded
    at TOL, is the rasterizer's geometric coverage (the module docstring)."""
    from dataclasses import replace

    from ..scene.objects import Lines, Mesh, Points

    objs = []
    for o in scene.objects:
        if isinstance(o, Mesh):
            mat = replace(o.material, temperature=None, texture=None, color=(1.0, 1.0, 1.0), emissive=True)
            objs.append(replace(o, material=mat, colors=None, temperatures=None, velocities=None))
        elif isinstance(o, Lines):
            objs.append(replace(o, temperature=T_MASK, color=(1.0, 1.0, 1.0), velocities=None))
        elif isinstance(o, Points):
            objs.append(replace(o, temperature=T_MASK, color=(1.0, 1.0, 1.0), brightness=1.0, velocities=None))
        else:
            objs.append(o)
    return replace(scene, objects=objs, lights=[], background=(0.0, 0.0, 0.0), exposure=1.0)


def geometry_mask(white_image) -> np.ndarray:
    """(H, W) bool: object pixels of a frame of geometry_scene."""
    return np.max(np.asarray(white_image, float), axis=2) > TOL


def colour_mask(image, scene, camera) -> np.ndarray:
    """(H, W) bool: pixels whose colour differs from the background by more than TOL in some channel
    (after exposure), except black pixels inside the shadow cone (drawn black by both renderers)."""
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


def metrics(raster_image, trace, scene, camera, raster_geometry=None) -> dict:
    """Figures comparing a raster image (H, W, 3 linear) with a TraceResult of the same scene/camera.
    raster_geometry: the rasterizer's frame of geometry_scene(scene) (classification by geometry); None:
    both images are classified by colour_mask."""
    from ..render.renderer import encode_srgb

    if raster_geometry is not None:
        mr, mt = geometry_mask(raster_geometry), trace.geometry
    else:
        mr, mt = colour_mask(raster_image, scene, camera), colour_mask(trace.image, scene, camera)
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
        "edge_pixels": int(len(d)),
        "edge_pixels_over_2px": int((d > 2.0).sum()),  # how many make up a maximum above the target
        "colour_diff_mean": float(np.abs(a - b).mean()),          # sRGB 8-bit units, all pixels
        "colour_diff_mean_objects": float(np.abs(a - b)[both].mean()) if both.any() else 0.0,
        "colour_diff_median_objects": float(np.median(np.abs(a - b)[both].mean(axis=1))) if both.any() else 0.0,
    }


def compare(scene, camera, renderer=None, progress: bool = False, **trace_kw) -> dict:
    """Render with the rasterizer and the ray tracer; returns metrics + run times + both images."""
    from ..render import Renderer
    from .tracer import check_static, raytrace

    check_static(scene)  # moving objects: refused before any rendering
    r = renderer or Renderer()
    r.render(scene, camera)  # warm-up (tables, pipelines), not timed
    t0 = time.perf_counter()
    img = r.render(scene, camera)
    t_raster = time.perf_counter() - t0
    geo = r.render(geometry_scene(scene), camera)
    tr = raytrace(scene, camera, progress=progress, **trace_kw)
    m = metrics(img, tr, scene, camera, raster_geometry=geo)
    m.update(width=camera.width, height=camera.height, raster_seconds=t_raster, trace_seconds=tr.seconds)
    return {"metrics": m, "raster": img, "raster_geometry": geo, "trace": tr}


#: gain of the difference panel of side_by_side (|Δ| in sRGB 8-bit units × DIFF_GAIN)
DIFF_GAIN = 4.0


def side_by_side(raster_image, trace, raster_geometry, path, quality: int = 88) -> None:
    """Write `path` (.jpg/.jpeg/.png): rasterizer | ray tracer | difference, each W×H, with a caption strip.
    Difference panel: |colour difference| (sRGB, × DIFF_GAIN, grey) where both renderers see an object;
    red where only the rasterizer covers the pixel, green where only the ray tracer does (geometric
    classification, see the module docstring). Written to a temporary file, then renamed."""
    import os

    from PIL import Image, ImageDraw

    from ..atomic import atomic_open
    from ..render.renderer import encode_srgb

    a = encode_srgb(raster_image)
    b = encode_srgb(trace.image)
    mr = geometry_mask(raster_geometry)
    mt = trace.geometry
    d = np.clip(np.abs(a.astype(float) - b.astype(float)).max(axis=2) * DIFF_GAIN, 0, 255).astype(np.uint8)
    diff = np.repeat(d[..., None], 3, axis=2)
    diff[mr & ~mt] = (255, 40, 40)
    diff[~mr & mt] = (40, 255, 40)
    H, W = a.shape[:2]
    cap = 16
    out = Image.new("RGB", (3 * W + 8, H + cap), (48, 48, 48))
    for i, im in enumerate((a, b, diff)):
        out.paste(Image.fromarray(im, "RGB"), (i * (W + 4), cap))
    draw = ImageDraw.Draw(out)
    labels = ("rasterizer (GPU, tables + subdivision)", "ray tracer (CPU, exact orbits)",
              f"|difference| x{DIFF_GAIN:g}; red: raster only, green: tracer only")
    for i, text in enumerate(labels):
        draw.text((i * (W + 4) + 4, 2), text, fill=(230, 230, 230))
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    fmt = {".jpg": "JPEG", ".jpeg": "JPEG", ".png": "PNG"}[ext]
    with atomic_open(path, suffix=ext) as fh:
        if fmt == "JPEG":
            out.save(fh, format=fmt, quality=quality, subsampling=0, optimize=True)
        else:
            out.save(fh, format=fmt, optimize=True)
