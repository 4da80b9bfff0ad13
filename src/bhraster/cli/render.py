"""`bhraster render SCENE -o OUT.png [--width W --height H] [--flat] [--stats] [--orders 0,1] [--samples 4]`.

SCENE is a TOML scene file or the name of a built-in scene (default). Bad input: one line
`bhraster: error: <message>` on standard error, exit status 2, nothing written.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from ..errors import InputError


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("render", help="render a scene file or a built-in scene to a PNG",
                              description="Render a scene (TOML file or built-in name, e.g. 'default') as seen "
                                          "near a Schwarzschild black hole, to an sRGB PNG.")
    add_scene_args(p)
    p.add_argument("-o", "--output", required=True, help="output PNG path")
    p.add_argument("--flat", action="store_true", help="flat space: straight rays, one image")
    p.add_argument("--stats", action="store_true", help="print frame statistics to standard error")
    p.add_argument("--samples", type=int, default=1, choices=(1, 4), help="MSAA samples per pixel (default 1)")
    p.set_defaults(func=run)
    return p


def add_scene_args(p) -> None:
    """The arguments every scene-drawing subcommand shares (read back by load_sized): SCENE, --width,
    --height, --orders."""
    p.add_argument("scene", help="scene file (.toml) or built-in scene name (e.g. default, teapot, earth)")
    p.add_argument("--width", type=int, help="image width in pixels (overrides the scene)")
    p.add_argument("--height", type=int, help="image height in pixels (overrides the scene)")
    p.add_argument("--orders", help="image orders to draw, comma separated (overrides the scene), e.g. 0,1")


def _parse_orders(text: str) -> tuple[int, ...]:
    try:
        orders = tuple(int(s) for s in text.split(",") if s.strip() != "")
    except ValueError:
        raise InputError(f"--orders must be comma-separated integers, got {text!r}") from None
    if not orders:
        raise InputError("--orders is empty")
    return orders


def load(scene_arg: str):
    """(Scene, Camera) of a scene file path or a built-in name."""
    from ..scene.builtin import BUILTIN
    from ..scene.toml import load_scene

    path = Path(scene_arg)
    if path.is_file() or scene_arg.endswith(".toml"):
        return load_scene(path)
    if scene_arg in BUILTIN:
        return BUILTIN[scene_arg]()
    raise InputError(f"no scene file or built-in scene named {scene_arg!r} (built-in: {', '.join(BUILTIN)})")


def run(args) -> int:
    try:
        return _run(args)
    except InputError as e:
        print(f"bhraster: error: {str(e).splitlines()[0] if str(e) else 'bad input'}", file=sys.stderr)
        return 2


def png_output(path) -> Path:
    """The output path of a PNG-writing command, checked: a .png name in an existing folder."""
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise InputError(f"output must be a .png file, got {str(path)!r}")
    if not out.parent.resolve().is_dir():
        raise InputError(f"output folder does not exist: {out.parent}")
    return out


def load_sized(scene_arg, width=None, height=None, orders=None):
    """(Scene, Camera) of a scene file or built-in name with the command line's size and image-order
    overrides applied (render, raytrace, compare)."""
    scene, camera = load(scene_arg)
    camera = camera.with_size(width, height)
    if orders:
        scene = dataclasses.replace(scene, orders=_parse_orders(orders))  # every other setting kept
    return scene, camera


def _run(args) -> int:
    out = png_output(args.output)
    scene, camera = load_sized(args.scene, args.width, args.height, args.orders)
    from ..render.gpu import NoAdapterError
    from ..render.renderer import Renderer, write_png

    import wgpu

    try:
        renderer = Renderer(flat=args.flat, samples=getattr(args, "samples", 1))
        image = renderer.render(scene, camera)
    except (NoAdapterError, wgpu.GPUError) as e:  # the machine, not the input: exit status 1
        first = str(e).strip().splitlines()
        print(f"bhraster: error: GPU: {first[0] if first else type(e).__name__}", file=sys.stderr)
        return 1
    try:
        write_png(image, out, scene)
    except OSError as e:
        raise InputError(f"cannot write {out}: {e.strerror or e}") from None
    if args.stats:
        s = renderer.last_stats
        print(f"bhraster: {camera.width}x{camera.height}, {'flat' if args.flat else 'black hole'}, orders "
              f"{','.join(map(str, renderer.orders_for(scene)))}: {s.summary()}", file=sys.stderr)
    return 0
