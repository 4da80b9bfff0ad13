"""The web page (web/) and its data: tables export, scene export (glTF), `bhraster serve`, and the page in
headless Chromium compared with the Python renderer (same scene, camera and tables)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
import urllib.request
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
WEB = ROOT / "web"
SRC = str(ROOT / "src")
W, H = 320, 180
MOVING = "teapot-fast"  # a teapot crossing behind the hole at 0.87 c (world line, light delay, Doppler)
VIEWER_BETA = (-0.4, 0.2, 0.1)  # a moving viewer's 3-velocity (units of c, world axes)
FLOW = "disc"  # the accretion disc as a stationary rotating flow (when the package models it so)
FALL = "fall"  # a free-falling viewer at r = 5, fov 100°: vertices near the camera plane, far off-screen
SHELL = (16, 8.0)  # the bright shell (shadow_bench.bright_shell): latitude rings, Δ in pixels; coarse enough
# that the order-1 ring image's chords cut ~45 pixels into the shadow cone unless the mask paints them


def _cli(*args, timeout=300):
    env = dict(os.environ, PYTHONPATH=SRC, XDG_RUNTIME_DIR="/tmp")
    return subprocess.run([sys.executable, "-m", "bhraster.cli.main", *args], capture_output=True, text=True,
                          env=env, timeout=timeout)


# -- export: tables -------------------------------------------------------------------------------

def test_tables_export_round_trip(tmp_path, test_tables):
    """Every exported array decodes (as the page does) to the float32 table within half a quantum, the
    checksums match the files, and the TableMap uniform is the renderer's."""
    from bhraster.web.export import decode, export_tables

    m = export_tables(tmp_path, tables=test_tables, size="test", measure=False)
    assert json.loads((tmp_path / "manifest.json").read_text()) == m
    for o in m["orders"]:
        t = test_tables[o["order"]]
        assert np.array_equal(np.asarray(o["map"], np.float32), np.frombuffer(t.map_uniform(), np.float32))
        for name, ref in (("psi", t.psi), ("aux", t.aux)):
            e = o[name]
            raw = (tmp_path / e["file"]).read_bytes()
            assert hashlib.sha256(raw).hexdigest() == e["sha256"] and len(raw) == e["bytes"] == ref.size * 2
            got = decode(raw, ref.shape, e["offset"], e["scale"], "u16")
            err = np.abs(got.astype(float) - ref).reshape(-1, e["channels"]).max(axis=0)
            # half a quantum + the float32 rounding of the decoded value
            bound = 0.5 * np.asarray(e["scale"]) + np.abs(ref).reshape(-1, e["channels"]).max(axis=0) * 2 ** -23
            assert np.all(err <= bound * 1.0001), (name, err, bound)
    f32 = export_tables(tmp_path / "f32", tables=test_tables, size="test", encoding="f32", measure=False)
    e = f32["orders"][0]["psi"]
    assert np.array_equal(np.frombuffer((tmp_path / "f32" / e["file"]).read_bytes(), "<f4"),
                          test_tables[0].psi.ravel())


def test_tables_export_cli_reports_added_error(tmp_path):
    res = _cli("tables", "export", "--size", "test", "-o", str(tmp_path / "t"))
    assert res.returncode == 0, res.stderr
    m = json.loads((tmp_path / "t" / "manifest.json").read_text())
    # the u16 encoding adds far less than a pixel (0.047° at 1280 px over 60°) to ψ
    assert all(e["psi_deg_max"] < 0.005 for e in m["added_error"].values()), m["added_error"]
    bad = _cli("tables", "export", "--size", "nosuch", "-o", str(tmp_path / "u"))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr


# -- export: scenes --------------------------------------------------------------------------------

def test_export_scene_gltf_read_by_trimesh(tmp_path):
    """scene.glb is standard glTF: trimesh (an independent reader) finds the same triangles, vertices and
    texture coordinates as the scene's mesh; per-vertex temperatures and velocities come through."""
    import trimesh

    from bhraster.scene import Camera, Geometry, Material, Mesh, Scene
    from bhraster.web.export import export_scene

    sphere = Geometry.sphere(center=(-8.0, 1.0, 0.5), radius=2.0, n_lat=6, n_lon=12)
    sphere.velocities = np.tile([0.0, 0.3, 0.0], (sphere.n_vertices, 1))
    mesh = Mesh(sphere, Material(temperature=5000.0))
    tex = np.zeros((8, 16, 3), np.uint8)
    tex[:, :8] = 255
    textured = Mesh(Geometry.sphere(center=(5.0, -6.0, 0.0), radius=1.0, n_lat=4, n_lon=8),
                    Material(temperature=None, texture=tex))
    scene = Scene(orders=(0, 1)).add(mesh, textured)
    doc = export_scene(scene, Camera(position=(25.0, 0.0, 2.0), width=W, height=H), tmp_path, name="t")
    assert doc["camera"]["width"] == W and doc["render"]["orders"] == [0, 1]
    for rel, f in doc["files"].items():
        assert hashlib.sha256((tmp_path / rel).read_bytes()).hexdigest() == f["sha256"]
    loaded = trimesh.load(tmp_path / "scene.glb", force="scene", process=False)
    geoms = list(loaded.geometry.values())
    assert sorted(len(g.faces) for g in geoms) == sorted([mesh.n_primitives, textured.n_primitives])
    g = next(g for g in geoms if len(g.faces) == mesh.n_primitives)
    assert np.allclose(g.vertices, mesh.geometry.positions, atol=1e-5)
    assert np.array_equal(np.asarray(g.faces), mesh.geometry.indices)
    gt = next(g for g in geoms if len(g.faces) == textured.n_primitives)
    assert np.allclose(np.asarray(gt.visual.uv)[:, 0], textured.geometry.uvs[:, 0], atol=1e-6)
    # the application attributes, read straight from the glTF JSON + binary chunk
    raw = (tmp_path / "scene.glb").read_bytes()
    jlen = int.from_bytes(raw[12:16], "little")
    gltf = json.loads(raw[20:20 + jlen])
    binary = raw[28 + jlen:]
    prim = gltf["meshes"][doc["objects"][0]["pieces"][0]]["primitives"][0]

    def attr(name):
        a = gltf["accessors"][prim["attributes"][name]]
        v = gltf["bufferViews"][a["bufferView"]]
        return np.frombuffer(binary, "<f4", a["count"] * {"SCALAR": 1, "VEC3": 3}[a["type"]], v["byteOffset"])

    assert np.all(attr("_TEMPERATURE") == 5000.0)
    assert np.allclose(attr("_VELOCITY").reshape(-1, 3), [0.0, 0.3, 0.0])
    assert doc["objects"][1]["material"]["texture"] == "textures/tex0.png"
    from PIL import Image

    assert np.array_equal(np.asarray(Image.open(tmp_path / "textures" / "tex0.png")), tex)


def test_export_scene_cli_errors_are_one_line(tmp_path):
    res = _cli("export-scene", "nosuchscene", "-o", str(tmp_path / "x"))
    assert res.returncode == 2 and res.stderr.startswith("bhraster: error: ") and res.stderr.count("\n") == 1
    assert not (tmp_path / "x").exists()


# -- the page in headless Chromium --------------------------------------------------------------------

def _chromium():
    return os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")


def _browser_missing() -> str | None:
    """Why the page cannot be built and driven here (None: it can)."""
    if not _chromium():
        return "Debian's chromium is not installed (setup.sh installs it with apt)"
    if not (shutil.which("node") and shutil.which("npm")):
        return "Node.js and npm are not installed (setup.sh installs them with apt)"
    out = subprocess.run(["node", "--version"], capture_output=True, text=True).stdout.strip().lstrip("v")
    try:
        version = tuple(int(x) for x in out.split(".")[:2])
    except ValueError:
        return f"cannot read the Node.js version ({out!r})"
    if version < (20, 19):
        return f"Node.js {out} is too old for the page's build (Vite 7 needs 20.19 or newer)"
    return None


needs_browser = pytest.mark.skipif(_browser_missing() is not None, reason=str(_browser_missing()))


@pytest.fixture(scope="module")
def site(tmp_path_factory, test_tables):
    """The built page served on 127.0.0.1 with the test tables and the default scene at 320×180."""
    from bhraster.scene.builtin import default_scene
    from bhraster.web.export import export_scene, export_tables
    from bhraster.web.serve import build_page, make_server, web_root

    build_page(web_root(), log=lambda m: None, modules=True)  # playwright-core for tests/page.mjs
    data = tmp_path_factory.mktemp("webdata")
    export_tables(data / "tables", tables=test_tables, size="test", measure=False)
    scene, camera = default_scene(W, H)
    export_scene(scene, camera, data / "scenes" / "default", name="default")
    from bhraster.scene.builtin import BUILTIN

    from bhraster.scene import Camera

    # a moving viewer (the default scene seen while moving in and sideways: aberration, Doppler)
    export_scene(scene, Camera(camera.position, camera.look_at, camera.up, camera.fov_deg, W, H, velocity=VIEWER_BETA),
                 data / "scenes" / "viewer", name="viewer")
    for name in (MOVING, FLOW, FALL):  # moving scenes
        export_scene(*BUILTIN[name](W, H), data / "scenes" / name, name=name)
    from bhraster.render.shadow_bench import bright_shell, shell_camera

    export_scene(bright_shell((0, 1), *SHELL), shell_camera(W, H), data / "scenes" / "shell", name="shell")
    broken = data / "scenes" / "broken"  # a scene.json cut short: the page's one-line LoadError
    broken.mkdir()
    (broken / "scene.json").write_text('{"format": "bhraster-web-scene", "version": 1, "name": ')
    server = make_server(0, data, WEB / "dist", quiet=True)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}/", scene, camera
    server.shutdown()
    server.server_close()


def _page(url, *extra, timeout=480):  # (generous: only a hang should reach it)
    env = dict(os.environ, CHROMIUM=_chromium())
    res = subprocess.run(["node", str(WEB / "tests" / "page.mjs"), url, *extra], capture_output=True, text=True,
                         cwd=WEB, env=env, timeout=timeout)
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("{")]
    assert lines, (res.returncode, res.stdout[-2000:], res.stderr[-2000:])
    return json.loads(lines[-1])


def _screenshot(url, tmp_path, name, *extra):
    """The page at `url` once it is ready: its JSON report and its canvas as (H, W, 3) int sRGB."""
    from PIL import Image

    shot = tmp_path / f"{name}.png"
    info = _page(url, "--screenshot", str(shot), *extra)
    assert info["state"] == "ready", info
    return info, np.asarray(Image.open(shot).convert("RGB")).astype(int)


def _python_image(renderer, scene, camera):
    """The Python renderer's picture of the same scene as `bhraster render` writes it (the scene's
    tone-map stage, then sRGB), (H, W, 3) int sRGB."""
    from bhraster.render.renderer import encode_srgb
    from bhraster.render.tonemap import tonemap

    return encode_srgb(tonemap(renderer.render(scene, camera), scene)).astype(int)


def _drawn(img):
    """Pixels where anything is drawn: the sum of the sRGB channels above a faint star's level."""
    return img.sum(-1) > 12


@needs_browser
@pytest.mark.slow
def test_page_matches_python_renderer(site, bh_renderer, tmp_path):
    """The page's canvas and the Python renderer's image of the same scene, camera and tables classify
    ≥ 99 % of the pixels alike (object vs background), and the page packs the same Frame uniform."""
    from bhraster.render.projection import frame_uniform

    url, scene, camera = site
    info, page = _screenshot(f"{url}?scene=default&width={W}&height={H}", tmp_path, "page")
    # the default binding runs within WebGPU's default limits (8 storage buffers per stage): no limit asked
    # for, and WebGPU's validation rejects any pipeline that would need more
    b = info["binding"]
    assert b["mode"] == "uniform" and b["requiredLimits"] == {} and b["deviceLimit"] == 8, b
    assert b["storageBuffersPerStage"] <= 8, b
    assert page.shape == (H, W, 3)
    ref = _python_image(bh_renderer, scene, camera)
    # classification: anything drawn vs background
    obj_page, obj_ref = _drawn(page), _drawn(ref)
    agree = float((obj_page == obj_ref).mean())
    assert obj_ref.mean() > 0.1  # the scene covers a good part of the frame
    assert agree >= 0.99, f"same classification in {agree:.4f} of the pixels"
    # the same colour model (black body, redshift, Phong, sRGB): sRGB levels differ by ~1.5 on average
    assert np.abs(page - ref).mean() < 4.0
    # the same subdivision, within a few primitives (float rounding differs between GPUs)
    st = bh_renderer.last_stats
    assert abs(info["stats"]["primitivesOut"] - st.primitives_out) <= 0.01 * st.primitives_out
    py = np.frombuffer(frame_uniform(camera, scene.subdivision_px, bh_renderer.cull_px, False, (), scene.orders), np.float32)
    assert np.allclose(np.asarray(info["frame"], np.float32), py, rtol=1e-6, atol=1e-7)


@needs_browser
@pytest.mark.slow
def test_page_moving_objects_match_python_renderer(site, bh_renderer, tmp_path):
    """A scene with a moving object: the page packs the same Frame (world lines, clock) and its canvas
    classifies ≥ 99 % of the pixels as the Python renderer's image does."""
    from bhraster.render.projection import frame_uniform, world_lines
    from bhraster.scene.builtin import BUILTIN

    url = site[0]
    scene, camera = BUILTIN[MOVING](W, H)
    # bind=storage: the parameter structs bound as the package's WGSL declares them (read-only storage);
    # the page asks for more storage buffers per stage than the default 8 when they need it
    info, page = _screenshot(f"{url}?scene={MOVING}&width={W}&height={H}&bind=storage", tmp_path, "moving")
    b = info["binding"]
    need = b["storageBuffersPerStage"]
    assert b["mode"] == "storage" and need >= 6, b
    assert b["requiredLimits"] == ({"maxStorageBuffersPerShaderStage": need} if need > 8 else {}), b
    ref = _python_image(bh_renderer, scene, camera)
    lines = world_lines([o for o in scene.objects if o.n_primitives > 0])[0]
    py = np.frombuffer(frame_uniform(camera, scene.subdivision_px, bh_renderer.cull_px, False, lines, scene.orders), np.float32)
    assert np.allclose(np.asarray(info["frame"], np.float32), py, rtol=1e-6, atol=1e-7)
    obj_page, obj_ref = _drawn(page), _drawn(ref)
    assert obj_ref.mean() > 0.01
    assert float((obj_page == obj_ref).mean()) >= 0.99


@needs_browser
@pytest.mark.slow
def test_page_falling_viewer_subdivides_as_python_renderer(site, bh_renderer, tmp_path):
    """`fall`: vertices just in front of the camera plane, thousands of pixels off-screen, where
    SwiftShader's sin/cos (~1.3e-4 relative error) move a pixel by more than Δ. The split test measures
    such edges on the sky, so the page's subdivision settles as lavapipe's does (it drew 1.3 M
    primitives, a budget hit, before), and the images agree."""
    from bhraster.scene.builtin import BUILTIN

    scene, camera = BUILTIN[FALL](W, H)
    info, page = _screenshot(f"{site[0]}?scene={FALL}&width={W}&height={H}", tmp_path, "fall")
    ref = _python_image(bh_renderer, scene, camera)
    st = bh_renderer.last_stats
    assert info["stats"]["budgetHits"] == 0 and st.budget_hits == 0, info["stats"]
    assert abs(info["stats"]["primitivesOut"] - st.primitives_out) <= 0.05 * st.primitives_out, info["stats"]
    assert float((_drawn(page) == _drawn(ref)).mean()) >= 0.99


@needs_browser
@pytest.mark.slow
def test_page_stationary_flow_matches_python_renderer(site, bh_renderer, tmp_path):
    """A scene whose only world line is a stationary flow (the disc's Keplerian rotation): scene.json marks
    it stationary (the page then picks the pipeline variant of projection.world_line_mode), the page's
    subdivision draws the same primitives (± 1 %) and ≥ 99 % of the pixels classify alike."""
    from bhraster.scene.builtin import BUILTIN

    scene, camera = BUILTIN[FLOW](W, H)
    motions = [getattr(o, "motion", None) for o in scene.objects]
    assert any(getattr(m, "stationary", False) for m in motions), f"{FLOW!r} has no stationary flow"
    doc = json.loads(urllib.request.urlopen(f"{site[0]}data/scenes/{FLOW}/scene.json", timeout=30).read())
    assert doc["worldline_stationary"] == [bool(getattr(m, "stationary", False)) for m in motions if m is not None]
    info, page = _screenshot(f"{site[0]}?scene={FLOW}&width={W}&height={H}", tmp_path, "flow")
    ref = _python_image(bh_renderer, scene, camera)
    obj_page, obj_ref = _drawn(page), _drawn(ref)
    assert obj_ref.mean() > 0.05
    assert float((obj_page == obj_ref).mean()) >= 0.99
    n_ref = bh_renderer.last_stats.primitives_out
    assert abs(info["stats"]["primitivesOut"] - n_ref) <= 0.01 * n_ref, (info["stats"], n_ref)


@needs_browser
@pytest.mark.slow
def test_page_draws_physical_scenes_as_python_renderer(site, bh_renderer, tmp_path):
    """The physical disc (radiance "blackbody", exposure 0.06, the "aces" curve): scene.json carries the
    radiance modes, their shader codes and the tone-map settings, and the page's canvas is the Python
    renderer's tone-mapped picture within 3 sRGB levels on average where the disc is drawn. Negative
    controls: the same disc drawn colour-only, or physical but clipped instead of "aces", differs by
    more than 10 levels."""
    from dataclasses import replace

    from bhraster.colour import RADIANCE_CODES
    from bhraster.render.renderer import encode_srgb
    from bhraster.scene.builtin import BUILTIN

    scene, camera = BUILTIN[FLOW](W, H)
    disc = scene.objects[0]
    assert disc.material.radiance == "blackbody" and scene.tonemap == "aces"
    doc = json.loads(urllib.request.urlopen(f"{site[0]}data/scenes/{FLOW}/scene.json", timeout=30).read())
    assert doc["radiance_codes"] == RADIANCE_CODES and doc["objects"][0]["material"]["radiance"] == "blackbody"
    assert (doc["render"]["tonemap"], doc["render"]["exposure"]) == ("aces", scene.exposure)
    info, page = _screenshot(f"{site[0]}?scene={FLOW}&width={W}&height={H}", tmp_path, "physical")
    ref = _python_image(bh_renderer, scene, camera)
    lit = _drawn(ref) & _drawn(page)
    assert lit.mean() > 0.05
    diff = float(np.abs(page - ref)[lit].mean())
    assert diff < 3.0, diff
    colour_only = replace(scene, objects=[replace(disc, material=replace(disc.material, radiance="color"))])
    clipped = encode_srgb(bh_renderer.render(scene, camera)).astype(int)
    for other in (_python_image(bh_renderer, colour_only, camera), clipped):
        assert np.abs(page - other)[lit].mean() > 10.0


@needs_browser
@pytest.mark.slow
def test_page_animates_moving_objects(site, bh_renderer):
    """play=1: the page advances the frame's t_obs (camera time) at `rate` units of a/c per second of
    wall-clock time from t=T, and packs the Frame the Python renderer packs for that time."""
    import dataclasses

    from bhraster.render.projection import frame_uniform, world_lines
    from bhraster.scene.builtin import BUILTIN

    scene, camera = BUILTIN[MOVING](W, H)
    t_start, rate = 40.0, 5.0
    info = _page(f"{site[0]}?scene={MOVING}&width={W}&height={H}&t={t_start}&play=1&rate={rate}",
                 "--min-frames", "3")
    assert info["state"] == "ready" and info["frames"] >= 3, info
    t = info["camera"]["time"]
    # time moves on, and not faster than the wall clock allows (the page's clock starts after it loads)
    assert t_start < t <= t_start + rate * info["elapsed_ms"] / 1000.0, (t, info["elapsed_ms"])
    lines = world_lines([o for o in scene.objects if o.n_primitives > 0])[0]
    py = np.frombuffer(frame_uniform(dataclasses.replace(camera, time=t), scene.subdivision_px, bh_renderer.cull_px,
                                     False, lines, scene.orders), np.float32)
    assert np.allclose(np.asarray(info["frame"], np.float32), py, rtol=1e-6, atol=1e-6)


@needs_browser
@pytest.mark.slow
def test_page_orbit_turns_moving_viewer_velocity(site, bh_renderer):
    """Dragging the mouse across the canvas orbits a moving viewer round look_at; its velocity turns with
    it: the page's camera is the exported one rotated about the pole (up, through look_at) by the drag's
    angle, position and velocity alike, and its Frame is the Python renderer's for that camera."""
    from bhraster.render.projection import frame_uniform
    from bhraster.scene import Camera

    url, scene, camera = site
    dx = -100  # pixels; the orbit turns by 0.005 rad per pixel, right to left = positive azimuth
    info = _page(f"{url}?scene=viewer&width={W}&height={H}", "--drag", f"{dx},0")
    assert info["state"] == "ready", info
    a = -0.005 * dx
    k = np.asarray(camera.up, float) / np.linalg.norm(camera.up)

    def rot(v):  # Rodrigues: v turned by angle a about the unit axis k
        v = np.asarray(v, float)
        return v * np.cos(a) + np.cross(k, v) * np.sin(a) + k * np.dot(k, v) * (1 - np.cos(a))

    cam = info["camera"]
    look = np.asarray(camera.look_at, float)
    assert np.allclose(cam["position"], look + rot(np.asarray(camera.position) - look), atol=1e-9), cam
    assert np.allclose(cam["velocity"], rot(VIEWER_BETA), atol=1e-12), cam
    moved = Camera(cam["position"], camera.look_at, camera.up, camera.fov_deg, W, H, velocity=cam["velocity"])
    py = np.frombuffer(frame_uniform(moved, scene.subdivision_px, bh_renderer.cull_px, False, (), scene.orders), np.float32)
    assert np.allclose(np.asarray(info["frame"], np.float32), py, rtol=1e-5, atol=1e-6)


@needs_browser
@pytest.mark.slow
def test_page_draws_exact_shadow_mask_as_python_renderer(site, bh_renderer, tmp_path):
    """A viewer at r = 30 inside an emissive sphere of radius 400 (orders 0–1, coarse Δ = 8 px): the only
    dark region is the shadow cone (computed here from sin ψ = (3√3/2)·sqrt(1 − 1/v)/v, not by the
    renderer) plus the sliver inside order 1's ring. The page, like the Python renderer, draws the mask
    after the meshes: no bright pixel inside the cone, and the two dark regions agree within a few pixels.
    Negative control: the Python renderer with the shadow drawn first (shadow_mask off) leaks > 20 ring
    pixels into the cone."""
    from bhraster.render.shadow_bench import VIEWER_R, bright_shell, inside_cone, shadow_psi, shell_camera

    scene, camera = bright_shell((0, 1), *SHELL), shell_camera(W, H)
    cone = inside_cone(camera, shadow_psi(VIEWER_R), np.zeros(3), 1)
    assert 1000 < cone.sum() < 3000  # the shadow: a disc of ~24 px radius
    info, page = _screenshot(f"{site[0]}?scene=shell&width={W}&height={H}", tmp_path, "shell")
    ref = _python_image(bh_renderer, scene, camera)
    dark_page, dark_ref = ~_drawn(page), ~_drawn(ref)
    assert not (~dark_ref & cone).any()
    assert int((~dark_page & cone).sum()) <= 3, int((~dark_page & cone).sum())
    assert int((dark_page != dark_ref).sum()) <= 10, int((dark_page != dark_ref).sum())
    bh_renderer.raster.shadow_mask = False
    try:
        leak = int((_drawn(_python_image(bh_renderer, scene, camera)) & cone).sum())
    finally:
        bh_renderer.raster.shadow_mask = True
    assert leak > 20, leak


@needs_browser
@pytest.mark.slow
def test_page_flat_space_matches_python_renderer(site, flat_renderer, tmp_path):
    """flat=1 (rays_flat.wgsl, one image): the page and Renderer(flat=True) classify ≥ 99 % of the
    pixels alike up to one pixel (straight 1-px lattice lines lying on pixel boundaries move by one pixel
    with the GPU's rounding: 98.7 % agree exactly), and draw the same number of primitives ± 1 %."""
    url, scene, camera = site
    info, page = _screenshot(f"{url}?scene=default&width={W}&height={H}&flat=1", tmp_path, "flat")
    ref = _python_image(flat_renderer, scene, camera)
    a, b = _drawn(page), _drawn(ref)

    def grow(m):  # the pixel or one of its 8 neighbours
        g = m.copy()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                g |= np.roll(np.roll(m, dy, 0), dx, 1)
        return g

    exact = float((a == b).mean())
    within_1px = float(((a == b) | (a & grow(b)) | (b & grow(a))).mean())
    assert exact >= 0.98 and within_1px >= 0.99, (exact, within_1px)
    n_ref = flat_renderer.last_stats.primitives_out
    assert abs(info["stats"]["primitivesOut"] - n_ref) <= 0.01 * n_ref


def _frames(url, *extra, **bench_opts):
    """The page's bench (web/src/main.ts api.bench) with its GPU calls counted (page.mjs --count-gpu):
    the page's JSON report, and per bench frame what it did (paced, submits, mapAsync calls, mappings
    completed while the frame ran, onSubmittedWorkDone calls, difference from the frame before)."""
    n = bench_opts.pop("frames")
    info = _page(url, "--count-gpu", "--bench", str(n), "--bench-opts", json.dumps(bench_opts), *extra)
    assert info["state"] == "ready" and info.get("bench"), info
    frames = info["bench"]["frames"]
    assert len(frames) == n and all("submits" in f for f in frames), frames  # (the calls were counted)
    return info, frames


@needs_browser
@pytest.mark.slow
@pytest.mark.parametrize("name", ["default", MOVING])
def test_page_recorded_frames_draw_the_paced_picture_and_wait_for_nothing(site, bh_renderer, tmp_path, name):
    """Frames of one scene and camera after the first frame of new objects: that first frame is paced on
    the host (one awaited counter readback per level — the negative control: the counting sees them),
    the frames after it are recorded whole (the args pass sizes each level on the GPU): at most 2 queue
    submits, no mapping completed while the frame ran (none waited for; the frame's own report is mapped
    and read later), no onSubmittedWorkDone, and the paced frame's picture: every linear value (default;
    teapot-fast within SwiftShader's frame-to-frame noise, which two paced frames show as well).
    Their counts, which come back with the reports, are the paced frame's; the GPU stage times come from
    timestamp queries where the adapter has them. The last, recorded, canvas matches the Python renderer
    as the paced one does (test_page_matches_python_renderer)."""
    url = site[0]
    shot = tmp_path / f"recorded-{name}.png"
    info, frames = _frames(f"{url}?scene={name}&width={W}&height={H}", "--screenshot", str(shot),
                           frames=4, still=True, fresh=True, compare=True)
    first, steady = frames[0], frames[1:]
    assert first["paced"] and first["settled"] >= info["stats"]["levels"] > 3, (first, info["stats"])
    assert first["submits"] > 3, first
    for f in steady:
        assert not f["paced"], frames
        assert f["submits"] <= 2 and f["settled"] == 0 and f["work_done"] == 0 and f["maps"] <= 1, frames
        if name == "default":
            assert f["diff"] == {"values": 0, "max": 0}, frames
        else:  # (SwiftShader draws teapot-fast's picture with a few values one float16 step apart from one
            # frame to the next, paced or recorded alike: ≤ 3 of 230,400 measured, paced after paced too)
            assert f["diff"]["values"] <= 20 and f["diff"]["max"] <= 2 ** -8, frames
    stats = info["bench"]["stats"]
    assert not stats["paced"]
    for k in ("primitivesOut", "culled", "levels", "einsteinFans", "verticesProjected", "budgetHits"):
        assert stats[k] == info["stats"][k], (k, stats, info["stats"])
    if stats["gpuTiming"] == "timestamp-query":
        assert set(stats["gpuMs"]) == {"projection", "subdivision", "raster"}, stats["gpuMs"]
        assert all(v > 0 for v in stats["gpuMs"].values()), stats["gpuMs"]
    else:
        assert stats["gpuTiming"] == "unsupported" and stats["gpuMs"] == {}, stats
    if name == "default":
        from PIL import Image

        page = np.asarray(Image.open(shot).convert("RGB")).astype(int)
        ref = _python_image(bh_renderer, site[1], site[2])
        assert float((_drawn(page) == _drawn(ref)).mean()) >= 0.99
        assert np.abs(page - ref).mean() < 4.0


@needs_browser
@pytest.mark.slow
def test_page_frame_out_of_room_is_drawn_again_paced(site):
    """Lists sized for a wide view (fov 60°), then a narrow one (20°) that subdivides further: the recorded
    frame runs out of room (drawn coarser: it differs from the next picture), its report asks for room,
    so the next frame is paced and the one after it recorded again, with the same picture."""
    _, frames = _frames(f"{site[0]}?scene=default&width={W}&height={H}", frames=4, still=True, fresh=True,
                        compare=True, fov=[60.0, 20.0])
    assert [f["paced"] for f in frames] == [True, False, True, False], frames
    assert frames[2]["diff"]["values"] > 100, frames  # the frame that ran out of room was drawn coarser
    assert frames[3]["diff"] == {"values": 0, "max": 0}, frames
    assert frames[3]["submits"] <= 2 and frames[3]["settled"] == 0, frames


@needs_browser
def test_page_without_webgpu_says_so(site):
    """WebGPU disabled in Chromium (no adapter), and a browser without navigator.gpu: a message, no blank page."""
    url, _, _ = site
    info = _page(f"{url}?scene=default&width={W}&height={H}", "--no-webgpu", timeout=90)
    assert info["state"] == "error" and info["message"] and "WebGPU" in info["message"], info
    info = _page(f"{url}?scene=default&width={W}&height={H}", "--no-gpu-api", timeout=90)
    assert info["state"] == "error" and "navigator.gpu is missing" in (info["message"] or ""), info
    info = _page(f"{url}?scene=default&width={W}&height={H}&bind=fast", timeout=90)
    assert info["state"] == "error" and "bind=fast" in (info["message"] or ""), info


@needs_browser
def test_page_with_corrupt_scene_names_the_file(site):
    """A scene.json that is not valid JSON: the page's message names the file and the problem on one
    line (no raw SyntaxError)."""
    url, _, _ = site
    info = _page(f"{url}?scene=broken&width={W}&height={H}", timeout=90)
    msg = info["message"] or ""
    assert info["state"] == "error" and "scenes/broken/scene.json: invalid JSON" in msg and "\n" not in msg, info
    assert msg.startswith("Cannot load the page's data:"), info


@needs_browser
def test_serve_prints_url_and_serves_page_and_data(tmp_path, site):
    """`bhraster serve --port 0` (page already built by the fixture) exports the tables, serves the page at
    the printed URL and exports a built-in scene on its first request."""
    env = dict(os.environ, PYTHONPATH=SRC, XDG_RUNTIME_DIR="/tmp")
    proc = subprocess.Popen([sys.executable, "-m", "bhraster.cli.main", "serve", "--port", "0", "--no-build", "--quiet",
                             "--tables", "test", "--data", str(tmp_path)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = ""
        while "http://" not in line:
            line = proc.stdout.readline()
            assert line or proc.poll() is None, proc.stderr.read()
        url = line[line.index("http://"):].split()[0]
        assert url.startswith("http://127.0.0.1:")
        assert b"<canvas" in urllib.request.urlopen(url, timeout=30).read()
        m = json.loads(urllib.request.urlopen(url + "data/tables/manifest.json", timeout=30).read())
        assert m["size"] == "test" and [o["order"] for o in m["orders"]] == [0, 1]
        doc = json.loads(urllib.request.urlopen(url + "data/scenes/triangle/scene.json", timeout=120).read())
        assert doc["name"] == "triangle" and (tmp_path / "scenes" / "triangle" / "scene.glb").is_file()
        names = json.loads(urllib.request.urlopen(url + "data/scenes/index.json", timeout=30).read())["scenes"]
        assert "default" in names and "earth" in names
    finally:
        proc.terminate()
        proc.wait(timeout=30)
