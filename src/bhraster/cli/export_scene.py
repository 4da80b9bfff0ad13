"""`bhraster export-scene NAME -o DIR [--width W --height H]`: a scene for the web page.

Writes DIR/scene.glb (glTF 2.0 meshes, lines, points with per-vertex temperature and velocity),
DIR/textures/*.png, DIR/blackbody.bin and DIR/scene.json (camera, orders, materials); see
bhraster/web/export.py. NAME is a built-in scene or a TOML scene file.
"""

from __future__ import annotations

from .render import add_scene_args


def add_parser(sub):
    p = sub.add_parser("export-scene", help="export a scene (glTF + PNG + JSON) for the web page",
                       description="Export a built-in scene or a TOML scene file for the web page "
                                   "(web/): glTF meshes/lines/points, PNG textures, a JSON camera and "
                                   "materials.")
    add_scene_args(p)
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from pathlib import Path

    from ..web.export import export_scene
    from .render import load_sized

    scene, camera = load_sized(args.scene, args.width, args.height, args.orders)
    name = Path(args.scene).stem if args.scene.endswith(".toml") else args.scene
    doc = export_scene(scene, camera, args.output, name=name)
    n = sum(o["primitives"] for o in doc["objects"])
    size = sum(f["bytes"] for f in doc["files"].values())
    print(f"scene {name}: {len(doc['objects'])} objects, {n} primitives, {size / 2**20:.2f} MiB -> {args.output}")
    return 0
