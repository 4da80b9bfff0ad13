"""02: load an OBJ model (the Utah teapot) near a black hole and light it with a Phong material.

Run:  python examples/02_obj_model.py [--out DIR] [--small]
"""
import argparse
from pathlib import Path

import trimesh

from bhraster.assets.teapot import teapot_mesh
from bhraster.render import Renderer, write_png
from bhraster.scene import Camera, DirectionalLight, Geometry, Material, Mesh, Scene
from bhraster.scene.geometry import save_obj
from bhraster.tables import get_tables

parser = argparse.ArgumentParser(description="An OBJ model near a black hole.")
parser.add_argument("--out", default="example-output", help="folder for the picture and the model")
parser.add_argument("--small", action="store_true", help="tiny picture and quick tables (for tests)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# Make an OBJ file to load: the teapot, behind the hole and a little to the side.
# (Use an OBJ file of your own instead: any model trimesh reads.)
save_obj(teapot_mesh(center=(-6.0, -3.0, 0.0), size=2.5).geometry, out / "teapot.obj")

# Load it as in any 3D program and give it a plain orange Phong material (no texture, no black body).
model = trimesh.load(out / "teapot.obj", force="mesh")
material = Material(temperature=None, color=(0.9, 0.45, 0.15), specular=0.4, shininess=24.0)
scene = Scene(orders=(0, 1))
scene.add(Mesh(Geometry(model.vertices, model.faces, normals=model.vertex_normals), material),
          DirectionalLight(direction=(-0.8, -0.35, -0.5)))

width, height = (96, 54) if args.small else (1280, 720)
camera = Camera(position=(20.0, 0.0, 2.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0),
                fov_deg=45.0, width=width, height=height)
renderer = Renderer(tables=get_tables(size="test") if args.small else None)
write_png(renderer.render(scene, camera), out / "02_obj_model.png")
print("wrote", out / "02_obj_model.png")
