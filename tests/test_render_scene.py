"""Scene API and TOML loading (no GPU): the documented core is accepted, bad input is a one-line InputError."""

from __future__ import annotations

import numpy as np
import pytest

from bhraster.errors import InputError
from bhraster.scene import Camera, Geometry, Lines, Mesh, Points
from bhraster.scene.toml import load_scene

CORE_SCENE = """
[camera]
position = [30.0, 0.0, 0.0]     # the static viewer V
look_at  = [0.0, 0.0, 0.0]
up       = [0.0, 0.0, 1.0]
fov_deg  = 60.0                 # horizontal
width    = 1280
height   = 720

[render]
orders = [0, 1]                 # image orders to draw
subdivision_px = 1.0            # the paper's threshold
background = [0.0, 0.0, 0.0]    # linear RGB
magnification = true

[[points]]                      # point sprites
positions = [[5.0, 3.0, 1.0], [-40.0, 10.0, 2.0]]
temperature = 6500.0            # kelvin, shifted by the redshift
size_px = 3.0

[[lines]]
positions = [[5.0, -5.0, 0.0], [5.0, 5.0, 0.0]]
segments  = [[0, 1]]
temperature = 6500.0
width_px = 1.0

[[mesh]]
file = "model.obj"              # OBJ / PLY / STL / glTF, relative to the scene file
translate = [5.0, 0.0, 0.0]
scale = 1.0
texture = "earth.png"           # optional
temperature = 6500.0            # used where there is no texture
emissive = false
"""

OBJ = """v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 0 1
vt 1 1
f 1/1 2/2 3/3
f 1/1 2/2 4/4
f 1/1 3/3 4/4
f 2/2 3/3 4/4
"""


def _write(tmp_path, text, obj=True):
    from PIL import Image

    if obj:
        (tmp_path / "model.obj").write_text(OBJ)
        Image.fromarray(np.full((4, 8, 3), 200, np.uint8)).save(tmp_path / "earth.png")
    p = tmp_path / "scene.toml"
    p.write_text(text)
    return p


def test_brief_core_scene_is_accepted(tmp_path):
    scene, cam = load_scene(_write(tmp_path, CORE_SCENE))
    assert (cam.width, cam.height, cam.fov_deg) == (1280, 720, 60.0)
    assert scene.orders == (0, 1) and scene.magnification and scene.subdivision_px == 1.0
    kinds = [type(o) for o in scene.objects]
    assert kinds == [Points, Lines, Mesh]
    mesh = scene.objects[2]
    assert mesh.geometry.indices.shape[1] == 3 and mesh.geometry.uvs is not None
    assert mesh.material.texture is not None
    assert np.allclose(mesh.geometry.positions.min(axis=0), [5.0, 0.0, 0.0])


@pytest.mark.parametrize("edit, needle", [
    (lambda s: s.replace("fov_deg  = 60.0", "fov_deg = 60.0\nfocal = 3"), "focal"),
    (lambda s: s.replace('file = "model.obj"', 'file = "nope.obj"'), "nope.obj"),
    (lambda s: s.replace('texture = "earth.png"', 'texture = "nope.png"'), "nope.png"),
    (lambda s: s.replace("[5.0, 3.0, 1.0]", "[5.0, \"x\", 1.0]"), "array of numbers"),
    (lambda s: s.replace("segments  = [[0, 1]]", "segments  = [[0, 7]]"), "segments"),
    (lambda s: s.replace("position = [30.0, 0.0, 0.0]", "position = [600.0, 0.0, 0.0]"), "500"),
    (lambda s: s.replace("position = [30.0, 0.0, 0.0]", "position = [0.5, 0.0, 0.0]"), "1.01"),
    (lambda s: s.replace("orders = [0, 1]", "orders = [7]"), "orders"),
    (lambda s: s + "\n[extra]\nx = 1\n", "extra"),
    (lambda s: s.replace("size_px = 3.0", 'size_px = "big"'), "points"),
    (lambda s: s.replace("subdivision_px = 1.0", 'subdivision_px = "fine"'), "render"),
    (lambda s: s.replace("width    = 1280", "width    = 12.5"), "width"),
    (lambda s: s.replace("scale = 1.0", 'scale = "x"'), "mesh"),
    (lambda s: s + "\n[spacetime]\nspin = 1.2\n", "[spacetime]: spacetime spin must be in [0, 0.998]"),
    (lambda s: s + "\n[spacetime]\nspin = \"fast\"\n", "spacetime spin must be a number"),
    (lambda s: s + "\n[spacetime]\nmass = 2\n", "unknown key mass"),
])
def test_bad_scenes_raise_one_line_input_errors(tmp_path, edit, needle):
    with pytest.raises(InputError) as e:
        load_scene(_write(tmp_path, edit(CORE_SCENE)))
    msg = str(e.value)
    assert needle in msg and "\n" not in msg


def test_mesh_file_with_nan_vertex(tmp_path):
    """A NaN vertex is dropped with its triangle (here the only one: the mesh is left out), reported in
    one line naming the file (details in tests/test_assets.py)."""
    from bhraster.errors import InputWarning

    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n")
    p = tmp_path / "s.toml"
    p.write_text('[camera]\nposition = [30.0, 0.0, 0.0]\n[[mesh]]\nfile = "bad.obj"\n')
    with pytest.warns(InputWarning, match="bad.obj.*1 of 3 vertices is not finite") as w:
        scene, _ = load_scene(p)
    assert scene.objects == [] and len(w) == 1 and "\n" not in str(w[0].message)


def test_camera_validation_and_basis():
    with pytest.raises(InputError, match="1.01"):
        Camera(position=(1.0, 0.0, 0.0))
    cam = Camera(position=(30.0, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    r, u, f = cam.basis
    # looking along −x with z up, the right-hand side of the image is +y
    assert np.allclose(r, [0, 1, 0]) and np.allclose(u, [0, 0, 1]) and np.allclose(f, [-1, 0, 0])
    with pytest.raises(InputError):
        Camera(position=(30.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))


def test_blackbody_lut_white_point_and_redshift():
    from bhraster.colour import blackbody_rgb

    white = blackbody_rgb(6500.0)
    assert np.all(np.abs(white - 1.0) < 0.08)
    red, blue = blackbody_rgb(3000.0), blackbody_rgb(15000.0)
    assert red[0] > red[2] and blue[2] > blue[0]
    # redshifted (f < 1) emitters are dimmer, blueshifted brighter (luminance ratio of black bodies)
    y = np.array([0.2126, 0.7152, 0.0722])
    assert blackbody_rgb(5000.0, 6500.0) @ y < 0.7 < 1.3 < blackbody_rgb(8000.0, 6500.0) @ y


def test_uv_sphere_is_watertight_with_no_degenerate_faces():
    m = Geometry.sphere(center=(1.0, 2.0, 3.0), radius=2.0, n_lat=6, n_lon=10)
    # merge vertices by (bit-identical) position: every edge must then border exactly two faces
    _, vid = np.unique(m.positions, axis=0, return_inverse=True)
    f = vid.reshape(-1)[m.indices]
    assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0]))
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    assert len(m.indices) == 2 * 10 * (6 - 1)
    # outward winding
    p = m.positions
    n = np.cross(p[m.indices[:, 1]] - p[m.indices[:, 0]], p[m.indices[:, 2]] - p[m.indices[:, 0]])
    assert np.all(np.sum(n * (p[m.indices].mean(axis=1) - [1.0, 2.0, 3.0]), axis=1) > 0)


def test_spacetime_section_sets_the_spin_and_the_flows_frame(tmp_path):
    """[spacetime] spin reaches the Scene, and a rotating flow without its own spin measures its velocities
    with that hole's ZAMO; no section is the Schwarzschild hole."""
    scene, _ = load_scene(_write(tmp_path, CORE_SCENE))
    assert scene.spin == 0.0
    text = CORE_SCENE + "\n[spacetime]\nspin = 0.9\n"
    text = text.replace('file = "model.obj"', 'file = "model.obj"\nmotion = { kind = "rotation", omega1 = 0.01 }')
    scene, _ = load_scene(_write(tmp_path, text))
    assert scene.spin == 0.9
    flow = scene.objects[2].motion
    assert flow.spin == 0.9 and flow.offset == 0.0
