"""06: a spinning black hole against a checkered sky, drawn by the ray tracer, beside a hole without spin.

Run:  python examples/06_spinning_hole.py [--out DIR] [--small]
Lengths are in Schwarzschild radii of the hole's mass. A spin χ = 0.9 (J/M²) about the world +z axis
shrinks the horizon to r = 0.72, moves the shadow towards the side that turns away from the viewer and
flattens it on the approaching side, and drags the sky's images round with the hole.
"""
import argparse
from pathlib import Path

import numpy as np

from bhraster.assets.sky import checker_sky
from bhraster.raytrace import raytrace
from bhraster.render import write_png
from bhraster.scene import BlackbodyMaterial, Camera, Geometry, Mesh, Scene

parser = argparse.ArgumentParser(description="A spinning black hole against a checkered sky.")
parser.add_argument("--out", default="example-output", help="folder for the picture")
parser.add_argument("--small", action="store_true", help="tiny picture (for tests)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

width, height = (96, 54) if args.small else (960, 540)
# the viewer 15 units from the hole, a little above its equator, looking at it
camera = Camera(position=(15.0, 0.0, 1.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=50.0,
                width=width, height=height)
pictures = []
for spin in (0.0, 0.9):
    # the spacetime is part of the scene: spin = 0 is the Schwarzschild hole
    scene = Scene(orders=(0, 1), spin=spin)
    scene.add(checker_sky(),  # a checkered sphere of radius 150 around everything, seen from inside
              Mesh(Geometry.sphere(center=(0.0, 5.0, 0.0), radius=0.8), BlackbodyMaterial(5800.0, emissive=True)))
    # the reference ray tracer follows every pixel's light ray back through the curved spacetime (CPU)
    pictures.append(raytrace(scene, camera, progress=False).image)
write_png(np.concatenate(pictures, axis=1), out / "06_spinning_hole.png")  # χ = 0 left, χ = 0.9 right
print("wrote", out / "06_spinning_hole.png")
