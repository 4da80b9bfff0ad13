"""`bhraster raytrace SCENE -o OUT.png [--width W --height H] [--orders 0,1] [--step RAD]`.

The reference renderer (bhraster.raytrace): every pixel's exact light ray traced back from the viewer
on the CPU, shaded like the rasterizer. SCENE is a TOML scene file or a built-in name.
"""

from __future__ import annotations

import sys

from ..errors import InputError
from .render import add_scene_args


def add_parser(sub):
    p = sub.add_parser("raytrace", help="render a scene with the reference CPU ray tracer (exact geodesics)",
                       description="Render a scene (TOML file or built-in name) by tracing every pixel's exact "
                                   "light ray back from the viewer (CPU, numba), to an sRGB PNG.")
    add_scene_args(p)
    p.add_argument("-o", "--output", required=True, help="output PNG path")
    p.add_argument("--step", type=float, default=None, help="azimuth step of the orbit integration (radians, "
                                                           "default 0.04)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from ..raytrace import raytrace
    from ..render.renderer import write_png

    from .render import load_sized, png_output

    out = png_output(args.output)
    if args.step is not None and not (1e-4 <= args.step <= 0.2):
        raise InputError(f"--step must be in [1e-4, 0.2] radians, got {args.step}")
    scene, camera = load_sized(args.scene, args.width, args.height, args.orders)
    kw = {} if args.step is None else {"h": args.step}
    res = raytrace(scene, camera, progress=not args.quiet, **kw)
    try:
        write_png(res.image, out, scene)  # through the scene's tone-map stage, as `bhraster render`
    except OSError as e:
        raise InputError(f"cannot write {out}: {e.strerror or e}") from None
    print(f"bhraster: ray traced {camera.width}x{camera.height} in {res.seconds:.1f} s -> {out}", file=sys.stderr)
    return 0
