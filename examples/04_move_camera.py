"""04: move the camera towards the black hole, one PNG per frame (an animation as a picture series).

Run:  python examples/04_move_camera.py [--out DIR] [--small]
"""
import argparse
from pathlib import Path

from bhraster.assets.lattice import xy_lattice
from bhraster.render import Renderer, write_png
from bhraster.scene import BlackbodyMaterial, Camera, DirectionalLight, Geometry, Mesh, Scene
from bhraster.tables import get_tables

parser = argparse.ArgumentParser(description="A camera moving towards a black hole.")
parser.add_argument("--out", default="example-output", help="folder for the pictures")
parser.add_argument("--small", action="store_true", help="tiny pictures, few frames (for tests)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# A grid of lines in the equatorial plane and a warm sphere behind the hole.
grid = xy_lattice(n_lines=21, half_extent=20.0)
scene = Scene(orders=(0, 1))
scene.add(grid,  # Lines: the lattice's geometry and a 6500 K line material
          Mesh(Geometry.sphere(center=(-12.0, 3.0, 1.0), radius=2.0), BlackbodyMaterial(4500.0)),
          DirectionalLight(direction=(-1.0, -0.5, -0.5)))

width, height, frames = (96, 54, 3) if args.small else (640, 360, 8)
renderer = Renderer(tables=get_tables(size="test") if args.small else None)  # one renderer, many frames
for i in range(frames):
    x = 30.0 - 24.0 * i / (frames - 1)  # from 30 to 6 units away: each camera is at rest there
    camera = Camera(position=(x, 0.0, 0.1 * x), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0),
                    fov_deg=60.0, width=width, height=height)
    write_png(renderer.render(scene, camera), out / f"04_frame_{i:02d}.png")
    print(f"frame {i}: camera at x = {x:.1f} -> {out / f'04_frame_{i:02d}.png'}")
