"""Image comparison of the rasterizer against the reference ray tracer.

Classification (object / no object) is geometric, the same rule for both renderers: a sample is an
object sample when some object covers it, whatever its colour. For the tracer that is its own hit
record (a triangle or line hit, or point sprites whose white coverage × gain exceeds TOL); for the
rasterizer it is a second frame of the same scene with every object drawn white (`geometry_scene`:
meshes emissive white, lines and sprites as black bodies at T_MASK without Doppler velocities, no
lights, black background), thresholded at TOL, one sample per pixel centre. A colour rule ("pixel !=
background") would count objects too cold or too dark to see as background in one renderer and as
objects in the other (the disc's inner edge, where T -> 0; lattice lines next to the horizon,
redshifted below the colour table), which measures the colour model, not where the objects are. When
no geometry frame is given, both images are classified by that colour rule (`colour_mask`) at the
pixel centres, identically.

The reference (docs/ground-truth.md): the tracer's coverage c of each pixel, the share of its 4 × 4
stratified exact rays that hit an object (tracer.raytrace(coverage=True); pixels away from any
boundary of the centre rays keep their centre's class). Its class is object when c > 1/2 (c = 1/2:
the centre ray decides). A pixel with AMBIGUOUS_LO <= c <= AMBIGUOUS_HI is *ambiguous*: the boundary
passes within about 1/4 px of its centre, or a feature narrower than the pixel crosses it, so that a
sub-pixel difference may flip its centre sample either way.

Figures (`mask_metrics`):
- class_diff: share of all pixels whose rasterizer class differs from the reference class
  (class_diff_unambiguous: the same over the unambiguous pixels only).
- edge distances: the boundary pixels of each classification (pixels with a 4-neighbour of the other
  class); for every boundary pixel of one image, the Euclidean distance (px) to the nearest boundary
  pixel of the other (scipy.ndimage.distance_transform_edt), pooled over both directions, leaving
  out the boundaries through a pixel that is ambiguous in the reference (a boundary pixel counts when
  it has a 4-neighbour of the other class and neither of the two is ambiguous; so a one-pixel flip of
  an ambiguous pixel leaves out its neighbours too): edge_p99_px, edge_max_px, edge_mean_px
  (edge_max_all_px: the maximum with every boundary pixel). ambiguous_share: ambiguous pixels / all
  pixels; ambiguous_edge_share: the boundary pixels left out / all boundary pixels, both images.
- edge_offset_mean_px, the signed mean edge offset: for every crossing of the rasterizer's boundary
  (a pair of 4-neighbour pixels of different rasterizer class; its midpoint is where the boundary is
  estimated to cross, unbiased over the sub-pixel phases of a boundary), the signed distance (px) of
  the midpoint to the reference's boundary, positive when the midpoint lies outside the reference's
  object (the rasterizer's object larger), negative inside it; mean over the crossings within
  OFFSET_REACH_PX of the reference boundary (edge_offset_far_share: the share beyond). The
  reference's signed distance is sub-pixel: the Euclidean distance transform of its 4 × 4 sub-sample
  grid (`reference_sdf`), interpolated bilinearly at the midpoint.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from scipy import ndimage

from ..render.packing import DrawKind, object_kind
from .frames import T_MASK, TOL

#: reference coverage in [AMBIGUOUS_LO, AMBIGUOUS_HI]: an ambiguous pixel (module docstring)
AMBIGUOUS_LO, AMBIGUOUS_HI = 0.25, 0.75
#: rasterizer boundary crossings farther than this (px) from the reference boundary are left out of
#: the signed mean offset (isolated objects that only one renderer sees, counted in class_diff)
OFFSET_REACH_PX = 2.0


def shadow_cone(camera) -> np.ndarray:
    """(H, W) bool: pixel centres whose direction lies inside the hole's shadow (shadow.wgsl)."""
    d = camera.to_static(camera.pixel_directions())  # a moving viewer's pixel directions -> the static frame at V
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


def _white_mesh(o):
    """A mesh drawn emissive white: no temperature, texture, vertex colours or velocities."""
    mat = replace(o.material, temperature=None, texture=None, color=(1.0, 1.0, 1.0), emissive=True)
    return replace(o, material=mat, geometry=replace(o.geometry, colors=None, temperatures=None, velocities=None))


def _white_lines(o):
    """Lines drawn white: a black body at T_MASK without Doppler velocities."""
    return replace(o, material=replace(o.material, temperature=T_MASK, color=(1.0, 1.0, 1.0)),
                   geometry=replace(o.geometry, temperatures=None, velocities=None))


def _white_points(o):
    """Sprites drawn white: a black body at T_MASK, unit brightness, without Doppler velocities."""
    return replace(o, material=replace(o.material, temperature=T_MASK, color=(1.0, 1.0, 1.0)),
                   geometry=replace(o.geometry, temperatures=None, brightness=None, velocities=None))


#: draw kind -> the object drawn white in the geometry frame
_WHITE = {DrawKind.TRI: _white_mesh, DrawKind.LINE: _white_lines, DrawKind.POINT: _white_points}


def geometry_scene(scene):
    """A copy of `scene` in which every object is drawn white and nothing else is: its frame, thresholded
    at TOL, is the rasterizer's geometric coverage (the module docstring)."""
    objs = [_WHITE[object_kind(o).draw](o) for o in scene.objects]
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


def edges(mask: np.ndarray, exclude=None) -> np.ndarray:
    """(H, W) bool: pixels of the (H, W) bool mask with a 4-neighbour of the other class; with the (H, W)
    bool `exclude`, only through pairs of which neither pixel is excluded."""
    m = mask.astype(bool)
    ok = np.ones(m.shape, bool) if exclude is None else ~np.asarray(exclude, bool)
    e = np.zeros_like(m)
    h = (m[:, 1:] != m[:, :-1]) & ok[:, 1:] & ok[:, :-1]
    v = (m[1:, :] != m[:-1, :]) & ok[1:, :] & ok[:-1, :]
    e[:, 1:] |= h
    e[:, :-1] |= h
    e[1:, :] |= v
    e[:-1, :] |= v
    return e


def edge_distances(mask_a, mask_b, exclude=None) -> np.ndarray:
    """Distances (px) from every boundary pixel of mask_a to the nearest boundary pixel of mask_b and
    from every boundary pixel of mask_b to the nearest of mask_a, pooled. With the (H, W) bool
    `exclude`: only the boundary pixels with a 4-neighbour of the other class where neither of the two
    is excluded have distances (a pixel next to a flipped excluded pixel is left out with it); the
    nearest pixels are sought among all boundary pixels."""
    ea, eb = edges(mask_a), edges(mask_b)
    ka, kb = edges(mask_a, exclude), edges(mask_b, exclude)
    if not ka.any() and not kb.any():
        return np.zeros(0)
    if not ea.any() or not eb.any():
        return np.array([np.inf])
    da = ndimage.distance_transform_edt(~eb)[ka]
    db = ndimage.distance_transform_edt(~ea)[kb]
    return np.concatenate([da, db])


def reference_class(coverage, centre) -> np.ndarray:
    """(H, W) bool: the reference class of each pixel from its sub-sample coverage (H, W) in [0, 1],
    object when > 1/2, the centre ray's class (H, W) bool when exactly 1/2."""
    c = np.asarray(coverage, float)
    return (c > 0.5) | ((c == 0.5) & np.asarray(centre, bool))


def ambiguous(coverage) -> np.ndarray:
    """(H, W) bool: pixels whose reference coverage lies in [AMBIGUOUS_LO, AMBIGUOUS_HI]."""
    c = np.asarray(coverage, float)
    return (c >= AMBIGUOUS_LO) & (c <= AMBIGUOUS_HI)


def reference_sdf(subsamples, n: int) -> np.ndarray:
    """(n·H, n·W) signed distance (px) of each reference sub-sample to the reference's boundary,
    positive inside the object: the Euclidean distance to the nearest sub-sample of the other class
    less half the sub-sample spacing (the boundary lies between the two), on the n × n sub-sample grid
    of every pixel (sub-sample [i, j] taken at the centre of its grid cell, ((j + ½)/n, (i + ½)/n) px).
    ±inf everywhere when the image has one class only."""
    inside = np.asarray(subsamples, bool)
    if inside.all() or not inside.any():
        return np.full(inside.shape, np.inf if inside.all() else -np.inf)
    d_in = ndimage.distance_transform_edt(inside)     # inside samples: distance to the nearest outside one
    d_out = ndimage.distance_transform_edt(~inside)   # outside samples: to the nearest inside one
    return np.where(inside, d_in - 0.5, 0.5 - d_out) / n


def crossings(mask) -> tuple[np.ndarray, np.ndarray]:
    """Midpoints (x, y) of all pairs of 4-neighbour pixels of different class in the (H, W) bool mask,
    in image pixel coordinates (pixel (col, row) covers [col, col + 1) × [row, row + 1), origin
    top-left): where its boundary is estimated to cross between the two pixel centres."""
    m = np.asarray(mask, bool)
    r, c = np.nonzero(m[:, 1:] != m[:, :-1])   # pixels (r, c) and (r, c + 1)
    xs, ys = [c + 1.0], [r + 0.5]
    r, c = np.nonzero(m[1:, :] != m[:-1, :])   # pixels (r, c) and (r + 1, c)
    xs.append(c + 0.5)
    ys.append(r + 1.0)
    return np.concatenate(xs), np.concatenate(ys)


def signed_offsets(raster_mask, subsamples, n: int) -> np.ndarray:
    """Per crossing of the rasterizer's boundary (`crossings` of the (H, W) bool raster_mask), the signed
    distance (px) of its midpoint to the reference's boundary, positive outside the reference object
    (the rasterizer's object larger there): −reference_sdf interpolated bilinearly at the midpoint."""
    x, y = crossings(raster_mask)
    sdf = reference_sdf(subsamples, n)
    if not np.isfinite(sdf).all():
        return np.full(len(x), np.inf)
    # sub-sample [i, j] sits at ((j + ½)/n, (i + ½)/n) px: a point (x, y) is at array index (n·y − ½, n·x − ½)
    at = ndimage.map_coordinates(sdf, [n * y - 0.5, n * x - 0.5], order=1, mode="nearest")
    return -at


def mask_metrics(raster_mask, coverage, centre, subsamples, n: int) -> dict:
    """Classification, edge and signed-offset figures (module docstring) of a rasterizer's (H, W) bool
    classification against the reference: coverage (H, W) in [0, 1], centre (H, W) bool (the centre rays'
    classes), subsamples (n·H, n·W) bool."""
    mr = np.asarray(raster_mask, bool)
    mt = reference_class(coverage, centre)
    amb = ambiguous(coverage)
    d = edge_distances(mr, mt, exclude=amb)
    d_all = edge_distances(mr, mt)
    edge_px = int((edges(mr) | edges(mt)).sum())
    left_out = int((edges(mr) & ~edges(mr, amb)).sum() + (edges(mt) & ~edges(mt, amb)).sum())
    off = signed_offsets(mr, subsamples, n)
    near = off[np.abs(off) <= OFFSET_REACH_PX]
    pooled = int(edges(mr).sum() + edges(mt).sum())
    return {
        "pixels": int(mr.size),
        "object_fraction_raster": float(mr.mean()),
        "object_fraction_trace": float(mt.mean()),
        "class_diff": float((mr != mt).mean()),
        "class_diff_unambiguous": float(((mr != mt) & ~amb).mean()),
        "ambiguous_share": float(amb.mean()),
        "ambiguous_edge_share": left_out / pooled if pooled else 0.0,
        "edge_p99_px": float(np.percentile(d, 99, method="higher")) if len(d) else 0.0,  # a sample's value
        "edge_max_px": float(d.max()) if len(d) else 0.0,
        "edge_mean_px": float(d.mean()) if len(d) else 0.0,
        "edge_pixels": int(len(d)),
        "edge_pixels_over_2px": int((d > 2.0).sum()),  # how many make up a maximum above the target
        "edge_max_all_px": float(d_all.max()) if len(d_all) else 0.0,  # the ambiguous pixels included
        "boundary_pixels": edge_px,
        "edge_offset_mean_px": float(near.mean()) if len(near) else 0.0,
        "edge_offset_crossings": int(len(near)),
        "edge_offset_far_share": float(1.0 - len(near) / len(off)) if len(off) else 0.0,
    }


def metrics(raster_image, trace, scene, camera, raster_geometry=None) -> dict:
    """Figures comparing a raster image (H, W, 3 linear) with a TraceResult of the same scene/camera.
    raster_geometry: the rasterizer's frame of geometry_scene(scene) (classification by geometry, against
    the trace's sub-sample coverage when it has one, else its centre rays); None: both images are
    classified by colour_mask at the pixel centres."""
    from ..render.renderer import encode_srgb

    if raster_geometry is not None:
        mr, centre = geometry_mask(raster_geometry), trace.geometry
        if trace.coverage is not None:
            cov, sub = trace.coverage, trace.subsamples
            n = sub.shape[0] // centre.shape[0]
        else:
            cov, sub, n = centre.astype(float), centre, 1
    else:
        mr, centre = colour_mask(raster_image, scene, camera), colour_mask(trace.image, scene, camera)
        cov, sub, n = centre.astype(float), centre, 1
    m = mask_metrics(mr, cov, centre, sub, n)
    mt = reference_class(cov, centre)
    a = encode_srgb(raster_image).astype(float)
    b = encode_srgb(trace.image).astype(float)
    both = mr & mt
    m.update({
        "colour_diff_mean": float(np.abs(a - b).mean()),          # sRGB 8-bit units, all pixels
        "colour_diff_mean_objects": float(np.abs(a - b)[both].mean()) if both.any() else 0.0,
        "colour_diff_median_objects": float(np.median(np.abs(a - b)[both].mean(axis=1))) if both.any() else 0.0,
        "subsamples_per_pixel": int(n * n),
    })
    return m


def compare(scene, camera, renderer=None, progress: bool = False, reference_cache=None, trace=None,
            **trace_kw) -> dict:
    """Render with the rasterizer and the ray tracer (with its coverage pass unless coverage=False in
    trace_kw, which go to tracer.raytrace); returns metrics + run times + both images. reference_cache:
    a folder in which the trace is kept and reused (cache.ReferenceStore); trace: a TraceResult of this
    scene and camera to use instead of tracing."""
    from ..render import Renderer
    from .tracer import check_static, raytrace  # (the tracer does not import this module)

    check_static(scene)  # moving objects: refused before any rendering
    r = renderer or Renderer()
    r.render(scene, camera)  # warm-up (tables, pipelines), not timed
    t0 = time.perf_counter()
    img = r.render(scene, camera)
    t_raster = time.perf_counter() - t0
    geo = r.render(geometry_scene(scene), camera)
    trace_kw.setdefault("coverage", True)
    if trace is None and reference_cache is not None:
        from .cache import ReferenceStore
        from .tracer import CHUNK, COVERAGE_N, ETA, H_STEP

        trace_kw["store"] = ReferenceStore(reference_cache, scene, camera, trace_kw.get("n", COVERAGE_N),
                                           trace_kw.get("h", H_STEP), trace_kw.get("eta", ETA), CHUNK)
    tr = trace if trace is not None else raytrace(scene, camera, progress=progress, **trace_kw)
    m = metrics(img, tr, scene, camera, raster_geometry=geo)
    m.update(width=camera.width, height=camera.height, raster_seconds=t_raster, trace_seconds=tr.seconds,
             coverage_seconds=tr.coverage_seconds, coverage_rays=tr.coverage_rays,
             refined_share=float(tr.refined.mean()) if tr.refined is not None else 0.0,
             reference_reused=bool(tr.reused))
    return {"metrics": m, "raster": img, "raster_geometry": geo, "trace": tr}


#: gain of the difference panel of side_by_side (|Δ| in sRGB 8-bit units × DIFF_GAIN)
DIFF_GAIN = 4.0


def side_by_side(raster_image, trace, raster_geometry, path, quality: int = 88) -> None:
    """Write `path` (.jpg/.jpeg/.png): rasterizer | ray tracer | difference, each W×H, with a caption strip.
    Difference panel: |colour difference| (sRGB, × DIFF_GAIN, grey) where both renderers see an object;
    red where only the rasterizer covers the pixel, green where only the ray tracer does (geometric
    classification, against the reference class when the trace has its coverage; see the module
    docstring). Written to a temporary file, then renamed."""
    import os

    from PIL import Image, ImageDraw

    from ..atomic import atomic_open
    from ..render.renderer import encode_srgb

    a = encode_srgb(raster_image)
    b = encode_srgb(trace.image)
    mr = geometry_mask(raster_geometry)
    mt = trace.geometry if trace.coverage is None else reference_class(trace.coverage, trace.geometry)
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
