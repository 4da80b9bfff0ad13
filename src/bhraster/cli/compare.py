"""`bhraster compare SCENE [--json] [--width W --height H] [--save PREFIX]`.

Renders SCENE with the rasterizer and with the reference ray tracer and reports how far apart they
are: the fraction of pixels classified differently (object / no object), the 99th percentile and the
maximum distance (px) between the two images' classification edges, the mean colour difference (sRGB
8-bit units) and both run times. See bhraster.raytrace.compare for the definitions.
"""

from __future__ import annotations

import json
import sys

from ..errors import InputError


def add_parser(sub):
    p = sub.add_parser("compare", help="compare the rasterizer with the reference ray tracer on a scene",
                       description="Render a scene with the GPU rasterizer and the CPU reference ray tracer and "
                                   "report classification, edge and colour differences and run times.")
    p.add_argument("scene", help="scene file (.toml) or built-in scene name")
    p.add_argument("--width", type=int, help="image width in pixels (overrides the scene)")
    p.add_argument("--height", type=int, help="image height in pixels (overrides the scene)")
    p.add_argument("--orders", help="image orders to draw, comma separated (overrides the scene)")
    p.add_argument("--json", action="store_true", help="print only one JSON object")
    p.add_argument("--save", metavar="PREFIX", help="also write PREFIX_raster.png and PREFIX_trace.png")
    p.set_defaults(func=run)
    return p


_ROWS = [("class_diff", "pixels classified differently", "{:.4%}"),
         ("edge_p99_px", "edge distance p99 (px)", "{:.2f}"),
         ("edge_max_px", "edge distance max (px)", "{:.2f}"),
         ("edge_mean_px", "edge distance mean (px)", "{:.3f}"),
         ("colour_diff_mean", "mean |colour diff| (sRGB 0-255)", "{:.2f}"),
         ("colour_diff_mean_objects", "  … on object pixels", "{:.2f}"),
         ("object_fraction_raster", "object pixels, rasterizer", "{:.2%}"),
         ("object_fraction_trace", "object pixels, ray tracer", "{:.2%}"),
         ("raster_seconds", "rasterizer time (s)", "{:.3f}"),
         ("trace_seconds", "ray tracer time (s)", "{:.2f}")]


def run(args) -> int:
    from ..raytrace.compare import compare
    from ..render.gpu import NoAdapterError
    from .render import load_sized

    import wgpu

    scene, camera = load_sized(args.scene, args.width, args.height, args.orders)
    try:
        out = compare(scene, camera, progress=not args.json)
    except (NoAdapterError, wgpu.GPUError) as e:
        first = str(e).strip().splitlines()
        print(f"bhraster: error: GPU: {first[0] if first else type(e).__name__}", file=sys.stderr)
        return 1
    m = dict(out["metrics"], scene=args.scene)
    if args.save:
        from ..render.renderer import write_png

        try:
            write_png(out["raster"], f"{args.save}_raster.png")
            write_png(out["trace"].image, f"{args.save}_trace.png")
        except OSError as e:
            raise InputError(f"cannot write {args.save}_*.png: {e.strerror or e}") from None
    if not args.json:
        print(f"{args.scene}: {camera.width}x{camera.height}, orders {','.join(map(str, scene.orders))}")
        for key, label, fmt in _ROWS:
            print(f"  {label:<34} {fmt.format(m[key])}")
    print(json.dumps(m))
    return 0
