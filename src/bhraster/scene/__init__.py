"""Scene API (pygfx / three.js style): Scene, Camera, Points, Lines, Mesh, Material, BlackbodyMaterial,
DirectionalLight; `load_scene(path)` reads a TOML scene file (schema: SCHEMA.md)."""

from .camera import Camera
from .objects import BlackbodyMaterial, DirectionalLight, Lines, Material, Mesh, Points, Scene
from .toml import load_scene

__all__ = ["Scene", "Camera", "Points", "Lines", "Mesh", "Material", "BlackbodyMaterial", "DirectionalLight",
           "load_scene"]
