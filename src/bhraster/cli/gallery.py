"""`bhraster gallery [--out DIR]`: every paper scene rendered to PNG (1280×720 by default)."""

import sys
import time
from pathlib import Path

from .. import interrupt


def add_parser(sub):
    p = sub.add_parser("gallery", help="render every built-in paper scene to PNG files")
    p.add_argument("--out", default="gallery", help="output folder (default: ./gallery)")
    p.add_argument("--width", type=int, default=1280)
    p.add_argument("--height", type=int, default=720)
    p.add_argument("--scenes", default=None, help="comma-separated subset")
    p.set_defaults(func=run)
    return p


def run(args):
    from ..errors import InputError
    from ..paper.scenes import PAPER_SCENES
    from ..render.renderer import Renderer, write_png

    names = list(PAPER_SCENES) if not args.scenes else [s.strip() for s in args.scenes.split(",")]
    unknown = [n for n in names if n not in PAPER_SCENES]
    if unknown:
        raise InputError(f"unknown scenes {', '.join(unknown)} (known: {', '.join(PAPER_SCENES)})")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    r = Renderer()
    from tqdm import tqdm

    for name in tqdm(names, desc="gallery", unit="scene", file=sys.stderr):
        interrupt.check()  # a SIGINT/SIGTERM that a callback swallowed still stops the gallery
        t0 = time.perf_counter()
        scene, cam = PAPER_SCENES[name](args.width, args.height)
        img = r.render(scene, cam)
        write_png(img, out / f"{name}.png", scene)
        tqdm.write(f"{name}: {scene.n_primitives:,} primitives, {time.perf_counter() - t0:.1f} s "
                   f"-> {out / (name + '.png')}", file=sys.stderr)
    return 0
