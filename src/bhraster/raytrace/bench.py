"""`bhraster bench compare [--scenes A,B,…] [--width W --height H] [--samples N]
[--reference-cache DIR|off] [--json]`: the rasterizer against the reference ray tracer on the
ground-truth scenes, one table row per scene (docs/ground-truth.md).

Each scene is drawn with image orders 0 and 1 by both renderers (bhraster.raytrace.compare.compare:
the ray tracer with its 4 × 4 sub-sample coverage) and reported with the figures of
bhraster.raytrace.compare.mask_metrics: pixels classified differently, unambiguous edge p99 and max,
the ambiguous share, the signed mean edge offset (positive: the rasterizer's objects larger), the
colour difference on object pixels, and the times (one rasterizer frame after a warm-up; the ray
trace and its coverage pass, once: kept in the reference cache, bhraster.raytrace.cache, and
reused while the scene, camera and tracer stay the same, with the times they took then). The
scenes: the built-in teapot, lattice, earth and disc, and the bright shell
(examples/bright-shell.toml: a viewer at r = 30 inside an emissive sphere of radius 400).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InputError

#: the scene file of the bright shell, in the repository's examples folder
BRIGHT_SHELL = Path(__file__).resolve().parents[3] / "examples" / "bright-shell.toml"
DEFAULT_SCENES = ("teapot", "lattice", "earth", "disc", "bright-shell")
#: the accuracy targets at 640×360 (docs/ground-truth.md)
TARGETS = {"class_diff": 0.01, "edge_p99_px": 1.0, "edge_max_px": 2.0, "edge_offset_abs_px": 0.1}

_COLUMNS = [("class_diff", "class", "{:>7.3%}"), ("class_diff_unambiguous", "unamb.", "{:>7.3%}"),
            ("ambiguous_share", "ambig.", "{:>7.2%}"), ("edge_p99_px", "p99", "{:>5.2f}"),
            ("edge_max_px", "max", "{:>5.2f}"), ("edge_offset_mean_px", "offset", "{:>+7.3f}"),
            ("colour_diff_mean_objects", "colour", "{:>6.2f}"), ("raster_seconds", "raster s", "{:>8.3f}"),
            ("trace_seconds", "trace s", "{:>7.1f}"), ("coverage_seconds", "cover s", "{:>7.1f}")]


def _scene_source(name: str) -> str:
    """The scene argument of a bench scene name: bright-shell -> its file, else the name (a built-in or a
    .toml path)."""
    if name == "bright-shell":
        if not BRIGHT_SHELL.is_file():
            raise InputError(f"bench compare: the bright-shell scene file is missing: {BRIGHT_SHELL}")
        return str(BRIGHT_SHELL)
    return name


def meets_targets(m: dict) -> bool:
    """Whether one scene's figures meet the targets of TARGETS."""
    return (m["class_diff"] <= TARGETS["class_diff"] and m["edge_p99_px"] <= TARGETS["edge_p99_px"]
            and m["edge_max_px"] <= TARGETS["edge_max_px"]
            and abs(m["edge_offset_mean_px"]) <= TARGETS["edge_offset_abs_px"])


def run_bench_compare(args) -> int:
    """Entry point of `bhraster bench compare` (args: scenes, width, height, json)."""
    from ..cli.render import load_sized
    from ..render import Renderer
    from .compare import compare

    from .tracer import COVERAGE_N

    n = COVERAGE_N if args.samples is None else args.samples
    if not 1 <= n <= 8:
        raise InputError(f"bench compare: --samples must be in 1..8, got {n}")
    from .cache import default_folder

    cache = args.reference_cache
    cache = None if cache == "off" else (cache or default_folder())
    names = [s.strip() for s in (args.scenes or ",".join(DEFAULT_SCENES)).split(",") if s.strip()]
    if not names:
        raise InputError("bench compare: --scenes names no scene")
    loaded = [(name, *load_sized(_scene_source(name), args.width, args.height, "0,1")) for name in names]
    renderer = Renderer()
    rows = []
    for name, scene, camera in loaded:
        if not args.json:
            print(f"bench compare: {name}…", file=sys.stderr, flush=True)
        m = compare(scene, camera, renderer=renderer, progress=False, n=n, reference_cache=cache)["metrics"]
        m = dict(m, scene=name, subdivision_px=scene.subdivision_px, meets_targets=meets_targets(m))
        rows.append(m)
    res = {"width": args.width, "height": args.height, "orders": [0, 1], "samples_per_side": n, "targets": TARGETS,
           "scenes": rows}
    if not args.json:
        print(f"rasterizer vs ray tracer, {args.width}x{args.height}, orders 0 and 1, {n}x{n} reference rays per "
              f"boundary pixel (class: pixels classified "
              f"differently; unamb.: of the unambiguous pixels; p99/max: edge distance px, unambiguous; offset: "
              f"signed mean edge offset px; colour: sRGB 0-255 on objects)")
        print(f"{'scene':<13}" + "".join(f" {h:>{len(fmt.format(0.0))}}" for _, h, fmt in _COLUMNS) + "  targets")
        for m in rows:
            print(f"{m['scene']:<13}" + "".join(" " + fmt.format(m[k]) for k, _, fmt in _COLUMNS)
                  + ("  met" if m["meets_targets"] else "  not met"))
    print(json.dumps(res))
    return 0
