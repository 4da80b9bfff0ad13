"""Geometry of the paper's built-in scenes, as pure numpy generators (no GPU code).

Every generator returns a :class:`PointSet`, :class:`LineSet` or :class:`TriMesh` in world
coordinates (Schwarzschild radii, hole at the origin, z up), placed as in the paper's figure
captions (each module's docstring gives the caption's camera and the placement chosen):

=====================  ==========================================  ================  ===========
paper                  generator                                   primitives        (paper)
=====================  ==========================================  ================  ===========
Fig. 8 star field      ``stars.star_field()``                      9,096 points      9,110
Fig. 11 teapot lines   ``teapot.teapot_wireframe()``               924 segments      928
Table 3 #4 teapot      ``teapot.teapot_mesh()``                    3,136 triangles   3,136
Fig. 12 lattice        ``lattice.xy_lattice()``                    1,300 segments    1,300
Fig. 14 triangle       ``shapes.big_triangle()``                   1 triangle        1
Fig. 15 Earth          ``shapes.uv_sphere()``                      9,800 triangles   9,800
Fig. 17 galaxy         ``galaxy.galaxy_billboard()``               20,000 triangles  20,000
Fig. 17 accretion disc ``disc.accretion_disc()``                   23,200 triangles  23,200
Fig. 17 space train    ``train.space_train()``                     429,332 triangles 429,876
Fig. 16 space shuttle  ``shuttle.space_shuttle()``                 27,188 triangles  27,096
=====================  ==========================================  ================  ===========

The scenes of the figures (camera, objects, materials) are in bhraster.scene.builtin.paper.
Star colours, brightness, the disc's temperature and velocity and the train's paint are
documented in their modules. ``save_obj`` writes any TriMesh as a Wavefront OBJ.
"""

from ._types import LineSet, PointSet, TriMesh, merge_meshes, save_obj, vertex_normals

__all__ = ["LineSet", "PointSet", "TriMesh", "merge_meshes", "save_obj", "vertex_normals", "DATA_DIR"]

from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent / "data"
