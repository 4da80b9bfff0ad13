"""The built-in scenes: `bhraster render NAME`, `bhraster gallery`, `bhraster export-scene NAME`.

One module per family registers its scenes (bhraster.scene.registry.builtin_scene):

    default   default                                                       (builtin.default)
    paper     the paper's figures: stars, teapot-lines, lattice, teapot, earth, galaxy, disc, shuttle,
              train, fig17, triangle, disc-classic, disc-sky                 (builtin.paper)
    motion    a moving viewer or moving objects: fall, orbit-ship, teapot-fast (builtin.motion)
    kerr      around a spinning hole (ray tracer): kerr-disc, kerr-teapot       (builtin.kerr)

BUILTIN maps each name to its builder (width, height) -> (Scene, Camera), in that order;
GALLERY_SCENES to those `bhraster gallery` draws (the paper's scenes but disc-sky, which needs the
optional Hipparcos catalogue).
"""

from ..registry import SCENES, BuiltinScene, builtin_scene, listed
from . import default, kerr, motion, paper  # noqa: F401  (each module registers its scenes on import)
from .default import default_scene, lattice, star_field

#: name -> builder (width, height) -> (Scene, Camera) of every built-in scene (registry.listed order).
BUILTIN = {s.name: s.build for s in listed()}
#: name -> builder of the scenes `bhraster gallery` draws, in the order of the paper's Table 3.
GALLERY_SCENES = {s.name: s.build for s in listed() if s.gallery}

__all__ = ["BUILTIN", "GALLERY_SCENES", "SCENES", "BuiltinScene", "builtin_scene", "default_scene", "lattice",
           "star_field"]
