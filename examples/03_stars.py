"""03: the night sky (9,096 stars of the Yale Bright Star Catalogue) and a lattice around a black hole.

Run:  python examples/03_stars.py [--out DIR] [--small]
"""
import argparse
from pathlib import Path

from bhraster.assets.lattice import xy_lattice
from bhraster.assets.stars import star_field
from bhraster.render import Renderer, write_png
from bhraster.scene import Camera, Geometry, LineMaterial, Lines, Points, PointsMaterial, Scene
from bhraster.tables import get_tables

parser = argparse.ArgumentParser(description="Stars and a lattice around a black hole.")
parser.add_argument("--out", default="example-output", help="folder for the picture")
parser.add_argument("--small", action="store_true", help="tiny picture and quick tables (for tests)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# Stars: points on a sphere of radius 200, coloured by temperature (K). Their measured brightness
# spans a factor of 1500, so we compress it (as eyes and cameras do) to stay visible on a screen.
stars = star_field(radius=200.0).geometry  # positions, temperatures, relative fluxes
sky = Points(Geometry(stars.positions, temperatures=stars.temperatures,
                      brightness=(3.0 * stars.brightness ** 0.35).clip(0.0, 4.0)), PointsMaterial(size_px=2.5))
# A square grid of lines in the equatorial plane z = 0, 50 units wide, centred on the hole.
grid = xy_lattice(n_lines=26, half_extent=25.0).geometry
lattice = Lines(grid, LineMaterial(temperature=6500.0, width_px=1.0))

scene = Scene(orders=(0, 1)).add(sky, lattice)
width, height = (96, 54) if args.small else (1280, 720)
camera = Camera(position=(30.0, 0.0, 4.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0),
                fov_deg=60.0, width=width, height=height)
renderer = Renderer(tables=get_tables(size="test") if args.small else None)
write_png(renderer.render(scene, camera), out / "03_stars.png")
print("wrote", out / "03_stars.png")
