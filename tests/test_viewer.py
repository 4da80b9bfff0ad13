"""`bhraster view`: the controller's geometry, the command line, and the real window under Xvfb driven
by real X input (xdotool), its screenshots checked against independent in-process renders."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bhraster import R_MAX, R_MIN

ROOT = Path(__file__).resolve().parent.parent
FAR, NEAR = (-14.0, 1.5, 1.0), (6.0, -8.0, 1.5)


def scene_toml(far=FAR, near=NEAR) -> str:
    """Two emissive black-body spheres (no lights: the picture is invariant under rotations about the
    hole), one behind the hole (Einstein-ring arcs of orders 0 and 1), one in front."""
    return f"""
[camera]
position = [30.0, 0.0, 2.0]
look_at = [0.0, 0.0, 0.0]
fov_deg = 60.0
width = 320
height = 180
[render]
orders = [0, 1]
[[mesh]]
shape = "sphere"
subdivisions = 16
scale = 2.5
translate = {list(far)}
temperature = 5000.0
emissive = true
[[mesh]]
shape = "sphere"
subdivisions = 12
scale = 1.5
translate = {list(near)}
temperature = 12000.0
emissive = true
"""


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    env.setdefault("XDG_RUNTIME_DIR", "/tmp")
    env.update(extra)
    return env


def _cli(*args, **env):
    return subprocess.run([sys.executable, "-m", "bhraster.cli.main", *args], capture_output=True, text=True,
                          timeout=120, env=_env(**env))


# -- controller (no display) ---------------------------------------------------------------------------

def _controller():
    from bhraster.scene import Camera, Scene
    from bhraster.viewer import ViewController

    return ViewController(Scene(orders=(0, 1)), Camera(position=(30.0, 0.0, 2.0), width=320, height=180))


def test_orbit_is_a_rotation_about_the_hole():
    c = _controller()
    v0, g0 = c.eye.copy(), c.gaze.copy()
    c.orbit(40.0, 0.0)  # 40 px right: yaw −10° about z (the up axis)
    a = math.radians(-40.0 * 0.25)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    np.testing.assert_allclose(c.eye, rz @ v0, atol=1e-12)
    np.testing.assert_allclose(c.gaze, rz @ g0, atol=1e-12)
    c.orbit(0.0, -2000.0)  # far up: the pitch stops 2° short of the up axis, |V| unchanged
    assert abs(c.radius - np.linalg.norm(v0)) < 1e-9
    assert np.degrees(np.arccos(abs(c.gaze @ c.up))) >= 2.0 - 1e-9
    cam = c.camera(320, 180)  # a valid camera
    assert cam.width == 320 and np.allclose(cam.position, c.eye)


def test_fly_keeps_the_viewer_in_the_valid_shell():
    c = _controller()
    for _ in range(400):  # straight at the hole
        c.move("forward")
        assert R_MIN - 1e-12 <= c.radius <= R_MAX + 1e-9
    assert c.radius < 1.05
    for _ in range(400):
        c.move("back")
        assert c.radius <= R_MAX + 1e-9
    assert c.radius > 0.99 * R_MAX
    c.reset()
    assert np.allclose(c.eye, (30.0, 0.0, 2.0))


def test_keys_toggle_and_zoom():
    from bhraster.viewer.controller import BINDINGS, FOV_MAX, FOV_MIN, KEYMAP

    c = _controller()
    key = lambda k: c.handle_event({"event_type": "key_down", "key": k, "modifiers": ()})
    assert key("1") == {"redraw"} and c.scene().orders == (0,)
    key("2")
    assert c.scene().orders == (0, 2)
    key("0"), key("2")
    assert c.scene().objects == [] and not c.orders  # nothing visible: the shadow only
    assert key("x") and c.wireframe and key("f") and c.flat and key("m") and not c.magnification
    assert key("p") == {"screenshot"} and key("Escape") == {"quit"} and key("F12") == set()
    for _ in range(50):
        key("+")
    assert c.fov_deg == FOV_MIN
    for _ in range(50):
        c.handle_event({"event_type": "wheel", "dx": 0.0, "dy": 100.0, "modifiers": ()})
    assert c.fov_deg == FOV_MAX
    shown = " ".join(k for k, _ in BINDINGS).lower()  # every key bound is in the table
    for k in KEYMAP:
        name = {"arrowup": "up", "arrowdown": "down", "arrowleft": "left", "arrowright": "right",
                "escape": "esc", "=": "+", "_": "-"}.get(k.lower(), k.lower())
        assert name in shown, k


def test_held_fly_key_moves_until_released(monkeypatch):
    """The controller's clock is pinned (the key goes down at `now`), so the steps counted do not depend
    on how long the machine takes between the calls."""
    from types import SimpleNamespace

    from bhraster.viewer import controller
    from bhraster.viewer.controller import HOLD_DELAY_S, HOLD_STEPS_PER_S, MOVE_FRACTION

    now = 1000.0
    monkeypatch.setattr(controller, "time", SimpleNamespace(perf_counter=lambda: now))
    c = _controller()
    r0 = c.radius
    c.handle_event({"event_type": "key_down", "key": "W", "modifiers": ("Shift",)})  # one step at once
    step = MOVE_FRACTION * (r0 - 1.0)
    assert c.radius == pytest.approx(r0 - step, rel=1e-3)  # (the gaze points at the hole)
    assert c.tick(now) is True and c.radius == pytest.approx(r0 - step, rel=1e-3)  # not yet: the delay
    r1 = c.radius
    c.tick(now + HOLD_DELAY_S + 0.5)  # 0.5 s held past the delay: 5 more steps (each 4 % of r − 1)
    assert c.radius == pytest.approx(1 + (r1 - 1) * (1 - MOVE_FRACTION * 0.5 * HOLD_STEPS_PER_S), rel=1e-2)
    c.handle_event({"event_type": "key_up", "key": "W", "modifiers": ("Shift",)})
    r2 = c.radius
    assert c.tick(now + 10.0) is False and c.radius == r2


def test_live_view_toggles(gpu_device, test_tables, tmp_path):
    """Frames of the shared LiveView (no window): order 2 adds light next to the shadow only, flat
    space and magnification change the picture, the screenshot is the frame without the overlay."""
    from bhraster.render import encode_srgb
    from bhraster.scene.builtin import BUILTIN
    from bhraster.viewer import LiveView

    view = LiveView(*BUILTIN["default"](), tables_size="test", device=gpu_device)
    lit = lambda a: a.max(axis=2) > 0.01
    base = view.render(320, 180).copy()
    view.controller.toggle("order2")
    o2 = view.render(320, 180).copy()
    new = lit(o2) & ~lit(base)
    assert new.sum() > 10 and (lit(base) & ~lit(o2)).sum() == 0
    ys, xs = np.nonzero(new)  # order-2 images hug the shadow (centre of the image, r ≈ 2.6 / 30 rad)
    assert np.hypot(xs - 160, ys - 90).max() < 0.2 * 320
    view.controller.toggle("order2")
    view.controller.toggle("magnification")  # the stars' sprites lose their lensing gain
    assert np.abs(view.render(320, 180) - base).max() > 0.05
    view.controller.toggle("magnification")
    view.controller.toggle("flat")
    flat = view.render(320, 180)  # straight rays: the sphere behind the hole is hidden, no arcs
    assert (np.abs(flat - base).max(axis=2) > 0.1).mean() > 0.02
    bitmap = view.frame(320, 180)
    path = tmp_path / "shot.png"
    view.screenshot(path)
    from PIL import Image

    png = np.asarray(Image.open(path).convert("RGB"))
    assert np.array_equal(png, encode_srgb(view.last_image)) and not np.array_equal(png, bitmap[..., :3])


def test_view_help_lists_the_bindings():
    r = _cli("view", "--help")
    assert r.returncode == 0
    assert "orbit the viewer around the hole" in r.stdout and "screenshot" in r.stdout


def test_view_without_display_says_what_to_do():
    env = _env()
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    r = subprocess.run([sys.executable, "-m", "bhraster.cli.main", "view", "--frames", "1"], capture_output=True,
                       text=True, timeout=120, env=env)
    assert r.returncode == 1, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("bhraster: error: no display") and "Xvfb" in last and "Traceback" not in r.stderr


def test_view_bad_input_exit_2(tmp_path):
    r = _cli("view", "no-such-scene")
    assert r.returncode == 2 and "no scene file or built-in scene" in r.stderr
    r = _cli("view", "-o", str(tmp_path / "x.png"))
    assert r.returncode == 2 and "--frames" in r.stderr


# -- the window under Xvfb ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def xdisplay():
    """A private Xvfb display (':N'); skips only where Xvfb or xdotool is not installed."""
    missing = [t for t in ("Xvfb", "xdotool") if shutil.which(t) is None]
    if missing:
        pytest.skip(f"{' and '.join(missing)} not installed (./setup.sh installs them: apt-get install xvfb xdotool)")
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "640x480x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    try:
        with os.fdopen(r) as fh:
            number = fh.readline().strip()
        assert number, "Xvfb did not report a display number"
        yield f":{number}"
    finally:
        proc.terminate()
        proc.wait(10)


def _xdo(display, *args, timeout=30):
    r = subprocess.run(["xdotool", *args], capture_output=True, text=True, timeout=timeout,
                       env=dict(os.environ, DISPLAY=display))
    assert r.returncode == 0, f"xdotool {' '.join(args)}: {r.stderr}"
    return r.stdout.strip()


def _wait(cond, what, seconds=240.0):
    """Polls cond until it holds; the generous limit only turns a hang into a failure (a loaded machine
    may take minutes for the viewer's first frame)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        v = cond()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _png(path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _lit(img) -> np.ndarray:
    return img.max(axis=2) > 20


def _iou(a, b) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def _reference(renderer, text, tmp_path, orders=None, wireframe=False) -> np.ndarray:
    """In-process render (sRGB uint8 as int) of a scene text, independent of the viewer's camera code."""
    from bhraster.render import encode_srgb
    from bhraster.scene import load_scene

    path = tmp_path / f"ref-{abs(hash((text, orders, wireframe)))}.toml"
    path.write_text(text)
    scene, camera = load_scene(path)
    if orders is not None:
        import dataclasses

        scene = dataclasses.replace(scene, orders=orders)
    renderer.wireframe = wireframe
    try:
        return encode_srgb(renderer.render(scene, camera)).astype(int)
    finally:
        renderer.wireframe = False


def _same(a, b, tol=24, frac=0.01) -> bool:
    return float((np.abs(a - b).max(axis=2) > tol).mean()) <= frac


def test_window_input_and_screenshots(xdisplay, bh_renderer, tmp_path):
    scene = tmp_path / "two-spheres.toml"
    scene.write_text(scene_toml())
    shots = tmp_path / "shots"
    shots.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "bhraster.cli.main", "view", str(scene), "--width", "320",
                             "--height", "180", "--tables", "test", "--screenshot-dir", str(shots)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(DISPLAY=xdisplay))
    try:
        wid = _xdo(xdisplay, "search", "--sync", "--onlyvisible", "--name", "^bhraster view", timeout=240).split()[0]
        _wait(lambda: "ms/frame" in _xdo(xdisplay, "getwindowname", wid), "the first frame")
        # pointer (and with it X's keyboard focus) into the window; --sync returns once it is there
        _xdo(xdisplay, "mousemove", "--sync", "--window", wid, "100", "90")

        def shoot(n, *keys):
            _xdo(xdisplay, "key", "--delay", "50", *keys, "p")
            path = shots / f"bhraster-view-{n:03d}.png"
            _wait(path.exists, path.name)
            return _png(path)

        base = shoot(1)
        ref = _reference(bh_renderer, scene_toml(), tmp_path)
        assert _same(base, ref), "the first frame differs from an in-process render of the scene"
        # key 1: image order 1 off -> the secondary images go, the rest stays
        no1 = shoot(2, "1")
        assert _same(no1, _reference(bh_renderer, scene_toml(), tmp_path, orders=(0,)))
        removed = _lit(base) & ~_lit(no1)
        assert removed.sum() > 30 and (_lit(no1) & ~_lit(base)).sum() < 0.02 * _lit(base).sum()
        # order 1 back on, drag 40 px to the right: the viewer orbits by −10° about z, which shows
        # the scene rotated by +10° about z (rendered here with rotated sphere centres)
        _xdo(xdisplay, "key", "1")
        # (the viewer handles its events in order and saves the frame after the key "p": the drag's)
        _xdo(xdisplay, "mousedown", "1", "mousemove", "--sync", "--window", wid, "120", "90", "mousemove", "--sync",
             "--window", wid, "140", "90", "mouseup", "1")
        orbit = shoot(3)
        a = math.radians(10.0)
        rot = lambda p: (p[0] * math.cos(a) - p[1] * math.sin(a), p[0] * math.sin(a) + p[1] * math.cos(a), p[2])
        expect = _reference(bh_renderer, scene_toml(rot(FAR), rot(NEAR)), tmp_path)
        assert _iou(_lit(orbit), _lit(expect)) > 0.97, _iou(_lit(orbit), _lit(expect))
        assert _iou(_lit(orbit), _lit(base)) < 0.6, "orbiting did not move the picture"
        # key x: the subdivision wireframe, green edges on the spheres
        wire = shoot(4, "x")
        green = (wire[..., 1] > wire[..., 0] + 60) & (wire[..., 1] > wire[..., 2] + 60)
        assert green.sum() > 100 and not ((orbit[..., 1] > orbit[..., 0] + 60) & (orbit[..., 1] > orbit[..., 2] + 60)).any()
        _xdo(xdisplay, "key", "Escape")
        assert proc.wait(30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        out, err = proc.communicate(timeout=10)
    assert "screenshot" in err and "Traceback" not in err, err


def test_window_frames_mode_writes_the_last_frame(xdisplay, tmp_path):
    out = tmp_path / "last.png"
    r = _cli("view", "default", "--width", "160", "--height", "90", "--tables", "test", "--frames", "2", "-o", str(out),
             DISPLAY=xdisplay)
    assert r.returncode == 0, r.stderr
    assert _png(out).shape == (90, 160, 3) and _lit(_png(out)).sum() > 100
    assert not list(tmp_path.glob(".bhraster-*"))  # atomic write: no temporary left


def test_guide_lists_every_binding():
    from bhraster.viewer.controller import BINDINGS

    guide = (ROOT / "docs" / "guide.md").read_text()
    rows = {line.split("|")[1].strip() for line in guide.splitlines() if line.startswith("| ")}
    assert {k.replace("-", "−") if k == "scroll, + -" else k for k, _ in BINDINGS} <= rows


def _seg_dist(px, a, b):
    """Distance (pixels) from points px (N, 2) to the segment a-b."""
    ab = b - a
    t = np.clip(((px - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(px - (a + t[:, None] * ab), axis=1)


def test_wireframe_draws_the_drawn_triangles_edges(flat_renderer, bh_renderer):
    """Renderer.wireframe: in flat space one triangle stays one triangle, and the green pixels are
    exactly its border (projected here with the pinhole formula of docs/conventions.md); near the hole the same
    triangle's lensed image is subdivided, so its wireframe has more edges."""
    from bhraster.scene import Camera, Geometry, Material, Mesh, Scene

    tri = np.array([[0.0, -6.0, -3.0], [0.0, 6.0, -3.0], [0.0, 0.0, 4.0]])
    scene = Scene([Mesh(Geometry(tri, [[0, 1, 2]]), Material(temperature=6500.0, emissive=True))], orders=(0,))
    cam = Camera(position=(30.0, 0.0, 0.0), look_at=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=40.0,
                 width=320, height=180)

    def green(renderer):
        renderer.wireframe = True
        try:
            img = renderer.render(scene, cam)
        finally:
            renderer.wireframe = False
        return (img[..., 1] > 0.5) & (img[..., 0] < 0.3) & (img[..., 2] < 0.5)

    g = green(flat_renderer)
    corners = cam.pixel_of_direction(tri - np.asarray(cam.position))
    ys, xs = np.nonzero(g)
    centres = np.stack([xs + 0.5, ys + 0.5], axis=1)
    d = np.min([_seg_dist(centres, corners[i], corners[(i + 1) % 3]) for i in range(3)], axis=0)
    assert len(d) > 200 and d.max() <= 1.6, d.max()  # green only on the border ...
    perimeter = sum(np.linalg.norm(corners[i] - corners[(i + 1) % 3]) for i in range(3))
    assert len(d) > 0.8 * perimeter  # ... and all along it (about a pixel wide)
    assert flat_renderer.render(scene, cam)[..., 0].max() > 0.5  # off: no wireframe (white triangle)
    assert green(bh_renderer).sum() > 1.5 * g.sum()  # the lensed triangle, subdivided


def test_window_frames_are_tone_mapped_on_the_gpu(gpu_device):
    """The window's frames go from the renderer's target through the present pass into the canvas
    texture, not read back (rendercanvas's offscreen canvas stands in for the window here and reads the
    texture back itself): the picture is the host path's bitmap within one sRGB level, overlay included,
    and the view keeps no read-back image. A scene with bloom (image statistics) takes the host path."""
    import dataclasses

    from rendercanvas.offscreen import RenderCanvas

    from bhraster.scene.builtin import BUILTIN
    from bhraster.viewer.canvas import CanvasBinding
    from bhraster.viewer.live import LiveView

    canvas = RenderCanvas(size=(160, 90))
    view = LiveView(*BUILTIN["default"](), tables_size="test", device=gpu_device)
    binding = CanvasBinding(canvas, view)
    assert binding.gpu_present
    canvas.draw()
    view.fps_text = lambda: "12 ms/frame"  # the same status line in both pictures
    shown = np.asarray(canvas.draw()).astype(int)
    assert binding.error is None and view.last_image is None  # nothing read back
    host = view.frame(160, 90).astype(int)
    assert np.abs(shown - host).max() <= 1 and (np.abs(shown - host).max(axis=2) > 0).mean() < 0.1
    assert (host[..., :3].max(axis=2) > 20).sum() > 500  # (a picture, not an empty frame)
    scene, camera = BUILTIN["default"]()
    bloom = LiveView(dataclasses.replace(scene, bloom=0.2), camera, tables_size="test", device=gpu_device)
    assert not CanvasBinding(RenderCanvas(size=(160, 90)), bloom).gpu_present
