"""`bhraster compare SCENE [--json] [--width W --height H] [--orders 0,1] [--subdivision PX] [--save PREFIX]
[--side-by-side OUT.jpg]`.

Renders SCENE with the rasterizer and with the reference ray tracer (4 × 4 exact rays per pixel next
to a boundary) and reports how far apart they are: the share of pixels classified differently
(object / no object), the 99th percentile and the maximum distance (px) between the two images'
classification edges on the unambiguous pixels, the share of ambiguous pixels (reference coverage
between 1/4 and 3/4), the signed mean edge offset (px, positive: the rasterizer's objects larger), the
mean colour difference (sRGB 8-bit units) and the run times. See bhraster.raytrace.compare and
docs/ground-truth.md for the definitions. --side-by-side writes rasterizer | ray tracer | difference
into one image (.jpg, .jpeg or .png).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InputError
from .render import add_scene_args


def add_parser(sub):
    p = sub.add_parser("compare", help="compare the rasterizer with the reference ray tracer on a scene",
                       description="Render a scene with the GPU rasterizer and the CPU reference ray tracer and "
                                   "report classification, edge and colour differences and run times.")
    add_scene_args(p)
    p.add_argument("--json", action="store_true", help="print only one JSON object")
    p.add_argument("--subdivision", type=float, metavar="PX",
                   help="the rasterizer's subdivision threshold Δ in pixels (overrides the scene)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="the reference's sub-samples per pixel side next to boundaries (1-8, default 4)")
    p.add_argument("--reference-cache", metavar="DIR", dest="reference_cache",
                   help="keep the ray trace in DIR and reuse it when the scene, camera and tracer are the same")
    p.add_argument("--save", metavar="PREFIX", help="also write PREFIX_raster.png and PREFIX_trace.png")
    p.add_argument("--side-by-side", metavar="OUT", dest="side_by_side",
                   help="also write rasterizer | ray tracer | difference to OUT (.jpg, .jpeg or .png)")
    p.set_defaults(func=run)
    return p


_ROWS = [("class_diff", "pixels classified differently", "{:.4%}"),
         ("class_diff_unambiguous", "  … of the unambiguous pixels", "{:.4%}"),
         ("ambiguous_share", "ambiguous pixels (coverage 1/4-3/4)", "{:.3%}"),
         ("ambiguous_edge_share", "  … share of the edge pixels", "{:.2%}"),
         ("edge_p99_px", "edge distance p99 (px, unambiguous)", "{:.2f}"),
         ("edge_max_px", "edge distance max (px, unambiguous)", "{:.2f}"),
         ("edge_mean_px", "edge distance mean (px, unambiguous)", "{:.3f}"),
         ("edge_pixels_over_2px", "edge pixels farther than 2 px", "{:d}"),
         ("edge_max_all_px", "edge distance max (px, all)", "{:.2f}"),
         ("edge_offset_mean_px", "signed mean edge offset (px)", "{:+.3f}"),
         ("colour_diff_mean", "mean |colour diff| (sRGB 0-255)", "{:.2f}"),
         ("colour_diff_mean_objects", "  … on object pixels", "{:.2f}"),
         ("object_fraction_raster", "object pixels, rasterizer", "{:.2%}"),
         ("object_fraction_trace", "object pixels, ray tracer", "{:.2%}"),
         ("raster_seconds", "rasterizer time (s)", "{:.3f}"),
         ("trace_seconds", "ray tracer time (s)", "{:.2f}"),
         ("coverage_seconds", "  … of which 4x4 coverage (s)", "{:.2f}"),
         ("refined_share", "  … pixels traced at 4x4 rays", "{:.2%}")]


def run(args) -> int:
    from ..raytrace.compare import compare
    from ..render.gpu import NoAdapterError
    from .render import load_sized

    import wgpu

    if args.side_by_side:
        sbs = Path(args.side_by_side)
        if sbs.suffix.lower() not in (".jpg", ".jpeg", ".png"):
            raise InputError(f"--side-by-side must name a .jpg, .jpeg or .png file, got {args.side_by_side!r}")
        if not sbs.parent.resolve().is_dir():
            raise InputError(f"output folder does not exist: {sbs.parent}")
    if args.samples is not None and not (1 <= args.samples <= 8):
        raise InputError(f"--samples must be in 1..8, got {args.samples}")
    scene, camera = load_sized(args.scene, args.width, args.height, args.orders)
    if args.subdivision is not None:
        from dataclasses import replace

        if not (0.05 <= args.subdivision <= 1000.0):
            raise InputError(f"--subdivision must be in [0.05, 1000] pixels, got {args.subdivision}")
        scene = replace(scene, subdivision_px=args.subdivision)
    try:
        kw = {} if args.samples is None else {"n": args.samples}
        out = compare(scene, camera, progress=not args.json, reference_cache=args.reference_cache, **kw)
    except (NoAdapterError, wgpu.GPUError) as e:
        first = str(e).strip().splitlines()
        print(f"bhraster: error: GPU: {first[0] if first else type(e).__name__}", file=sys.stderr)
        return 1
    m = dict(out["metrics"], scene=args.scene, subdivision_px=scene.subdivision_px)
    if args.save:
        from ..render.renderer import write_png

        try:
            write_png(out["raster"], f"{args.save}_raster.png")
            write_png(out["trace"].image, f"{args.save}_trace.png")
        except OSError as e:
            raise InputError(f"cannot write {args.save}_*.png: {e.strerror or e}") from None
    if args.side_by_side:
        from ..raytrace.compare import side_by_side

        try:
            side_by_side(out["raster"], out["trace"], out["raster_geometry"], args.side_by_side)
        except OSError as e:
            raise InputError(f"cannot write {args.side_by_side}: {e.strerror or e}") from None
    if not args.json:
        print(f"{args.scene}: {camera.width}x{camera.height}, orders {','.join(map(str, scene.orders))}, "
              f"subdivision {scene.subdivision_px:g} px")
        for key, label, fmt in _ROWS:
            print(f"  {label:<38} {fmt.format(m[key])}")
    print(json.dumps(m))
    return 0
