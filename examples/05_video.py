"""05: a video of the camera orbiting the black hole once (the built-in 'default' scene), as an MP4.

Run:  python examples/05_video.py [--out DIR] [--small]
The same from the command line:  bhraster video default --path orbit --seconds 8 --fps 24 -o orbit.mp4
"""
import argparse
from pathlib import Path

from bhraster.render import Renderer
from bhraster.scene.builtin import BUILTIN
from bhraster.tables import get_tables
from bhraster.video import orbit, render_video

parser = argparse.ArgumentParser(description="An orbit video around a black hole.")
parser.add_argument("--out", default="example-output", help="folder for the video")
parser.add_argument("--small", action="store_true", help="tiny, half-second video (for tests)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

width, height, seconds, fps = (96, 54, 0.5, 4) if args.small else (640, 360, 8.0, 24)
# A lattice, two spheres and stars; the camera starts 30 units from the hole, a little above the plane.
scene, camera = BUILTIN["default"](width, height)
# orbit(): circle about the z axis at the camera's radius and height, one turn in `seconds`.
path = orbit(camera, seconds=seconds)
renderer = Renderer(tables=get_tables(size="test") if args.small else None)
info = render_video(scene, path, out / "05_orbit.mp4", fps=fps, renderer=renderer)
print(f"wrote {info['frames']} frames to {out / '05_orbit.mp4'}")
