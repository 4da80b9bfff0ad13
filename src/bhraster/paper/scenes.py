"""The paper's scenes as built-in scenes (bhraster.scene.builtin.paper), and its Table 3 figures."""

from __future__ import annotations

from ..scene.builtin import GALLERY_SCENES

#: name -> builder(width, height) -> (Scene, Camera), in the order of the paper's Table 3.
PAPER_SCENES = GALLERY_SCENES

#: The paper's Table 3 (PC2: MacBook Pro 2014, GT 750M; 1280×720): primitives and fps.
PAPER_TABLE3 = {
    "stars": (9110, 221.2), "teapot-lines": (928, 98.5), "lattice": (1300, 44.0),
    "teapot": (3136, 133.1), "earth": (9800, 64.7), "galaxy": (20000, 43.0),
    "disc": (23200, 29.2), "shuttle": (27096, 31.0), "train": (429876, 2.1),
    "fig17": (482186, 2.0),
}


def paper_scene(name, width=1280, height=720):
    """(Scene, Camera) of a paper scene by name."""
    return PAPER_SCENES[name](width, height)
