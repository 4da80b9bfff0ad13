"""Scene API (pygfx / three.js style): an object is a Geometry plus a material — Points (PointsMaterial),
Lines (LineMaterial), Mesh (Material, BlackbodyMaterial) — in a Scene with DirectionalLights, seen by a
Camera; `load_scene(path)` reads a TOML scene file (docs/scene-format.md)."""

from .camera import Camera
from .geometry import Geometry
from .objects import (BlackbodyMaterial, DirectionalLight, LineMaterial, Lines, Material, Mesh, Points,
                      PointsMaterial, Scene)
from .toml import load_scene

__all__ = ["Scene", "Camera", "Geometry", "Points", "PointsMaterial", "Lines", "LineMaterial", "Mesh", "Material",
           "BlackbodyMaterial", "DirectionalLight", "load_scene"]
