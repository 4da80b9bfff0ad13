"""01: a glowing sphere behind a black hole (Einstein ring), saved as a PNG.

Run:  python examples/01_sphere.py [--out DIR] [--small]
Lengths are in Schwarzschild radii: the hole's horizon is the sphere r = 1 at the origin.
"""
import argparse
from pathlib import Path

from bhraster.render import Renderer, write_png
from bhraster.scene import BlackbodyMaterial, Camera, DirectionalLight, Geometry, Mesh, Scene
from bhraster.tables import get_tables

parser = argparse.ArgumentParser(description="A black-body sphere behind a black hole.")
parser.add_argument("--out", default="example-output", help="folder for the picture")
parser.add_argument("--small", action="store_true", help="tiny picture and quick tables (for tests)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# The scene: a star-like sphere (a black body at 5800 K, like the Sun) 15 units behind the hole.
scene = Scene(orders=(0, 1))  # draw the direct image (0) and the image of light that circles once (1)
# an object is a geometry (here a UV sphere) plus a material (a 5800 K black body)
scene.add(Mesh(Geometry.sphere(center=(-15.0, 0.0, 1.0), radius=3.0), BlackbodyMaterial(5800.0)),
          DirectionalLight(direction=(-1.0, -0.3, -0.4)))  # sunlight shining along this direction

# The camera: 30 units from the hole, on the other side, looking straight at it.
width, height = (96, 54) if args.small else (1280, 720)
camera = Camera(position=(30.0, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0),
                fov_deg=40.0, width=width, height=height)

# The renderer bends every light ray around the hole; --small uses its small, quick ray tables.
renderer = Renderer(tables=get_tables(size="test") if args.small else None)
image = renderer.render(scene, camera)  # (height, width, 3) linear RGB
write_png(image, out / "01_sphere.png")
print("wrote", out / "01_sphere.png")
