"""The objects of the paper's built-in scenes, as numpy generators (no GPU code).

Every generator returns a scene object (bhraster.scene: Points, Lines or Mesh, each a Geometry plus a
material) in world coordinates (Schwarzschild radii, hole at the origin, z up), placed as in the
paper's figure captions (each module's docstring gives the caption's camera and the placement chosen):

=====================  ==========================================  ================  ===========
paper                  generator                                   primitives        (paper)
=====================  ==========================================  ================  ===========
Fig. 8 star field      ``stars.star_field()``                      9,096 points      9,110
Fig. 11 teapot lines   ``teapot.teapot_wireframe()``               924 segments      928
Table 3 #4 teapot      ``teapot.teapot_mesh()``                    3,136 triangles   3,136
Fig. 12 lattice        ``lattice.xy_lattice()``                    1,300 segments    1,300
Fig. 14 triangle       ``shapes.big_triangle()``                   1 triangle        1
Fig. 15 Earth          ``shapes.earth()``                          9,800 triangles   9,800
Fig. 17 galaxy         ``galaxy.galaxy_billboard()``               20,000 triangles  20,000
Fig. 17 accretion disc ``disc.accretion_disc()``                   23,200 triangles  23,200
Fig. 17 space train    ``train.space_train()``                     429,332 triangles 429,876
Fig. 16 space shuttle  ``shuttle.space_shuttle()``                 27,188 triangles  27,096
=====================  ==========================================  ================  ===========

Beyond the paper: ``sky.checker_sky()`` (a checkered celestial sphere, 9,024 triangles, the backdrop
of kerr-teapot). The scenes of the figures (camera, objects, materials) are in
bhraster.scene.builtin.paper.
Star colours, brightness, the disc's temperature and velocity and the train's paint are
documented in their modules. ``bhraster.scene.geometry.save_obj`` writes any triangle geometry as a
Wavefront OBJ.
"""

from pathlib import Path

import numpy as np

#: The data files shipped with the package (textures, catalogues; sources and licences in data/SOURCES.md).
DATA_DIR = Path(__file__).resolve().parent / "data"


def load_texture(path) -> np.ndarray:
    """An image file as an H×W×3 uint8 sRGB texture (row 0 at the image's top, v = 0)."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


__all__ = ["DATA_DIR", "load_texture"]
