"""Camera control and display toggles of the live views (window and notebook share this module).

The controller turns input events (rendercanvas / jupyter_rfb event dicts: `event_type`, `key`, `x`,
`y`, `buttons`, `modifiers`, `dx`, `dy`) into a camera and a scene for the next frame. Frames: world
= Cartesian, hole at the origin, lengths in units of a = 2GM/c²; the viewer is static , and
every move keeps it inside R_MIN ≤ |V| ≤ R_MAX by sliding it radially onto that shell.

    orbit:  a rigid rotation of the viewer (position and gaze) about the hole: yaw about the scene's
            up axis, pitch about the camera's right axis; |V| is unchanged.
    look:   the gaze turns about the viewer (yaw, pitch), the position stays.
    fly:    steps along the gaze / right / up directions, proportional to max(|V| − 1, 0.25), so that
            one can leave the horizon's neighbourhood and cross the scene in a few dozen key presses.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .. import R_MAX, R_MIN

#: Every binding of the live views: (keys, what they do). `bhraster view --help` prints this table
#: and the views show it on screen at start (`H` toggles it).
BINDINGS = (
    ("left drag", "orbit the viewer around the hole (its distance stays)"),
    ("right drag, shift+drag", "turn the view (look around) without moving"),
    ("W S, Up Down", "fly forward / back (hold to keep flying)"),
    ("A D, Left Right", "fly left / right"),
    ("Q E", "fly down / up"),
    ("0 1 2 3", "toggle image order 0, 1, 2, 3 (0 primary, 1 secondary, ...)"),
    ("X", "subdivision wireframe on / off (the triangles actually drawn)"),
    ("F", "flat space (straight rays, no hole) on / off"),
    ("M", "magnification of point sprites (stars) on / off"),
    ("scroll, + -", "field of view: wider / narrower"),
    ("P", "screenshot: the rendered image as a PNG (without the text overlay)"),
    ("R", "reset the camera to the scene's"),
    ("H", "show / hide this help"),
    ("Esc", "quit (window only)"),
)

#: Key names (as rendercanvas and browsers report them) → action.
KEYMAP = {
    "w": "forward", "ArrowUp": "forward", "s": "back", "ArrowDown": "back",
    "a": "left", "ArrowLeft": "left", "d": "right", "ArrowRight": "right",
    "q": "down", "e": "up",
    "0": "order0", "1": "order1", "2": "order2", "3": "order3",
    "x": "wireframe", "f": "flat", "m": "magnification",
    "+": "narrower", "=": "narrower", "-": "wider", "_": "wider",
    "p": "screenshot", "r": "reset", "h": "help", "Escape": "quit",
}

MOVES = ("forward", "back", "left", "right", "down", "up")
ORBIT_DEG_PER_PX = 0.25   # orbit and look: degrees of rotation per pixel of drag
MOVE_FRACTION = 0.04      # one fly step = MOVE_FRACTION · max(|V| − 1, 0.25)
HOLD_DELAY_S = 0.25       # a fly key held longer than this keeps moving ...
HOLD_STEPS_PER_S = 10.0   # ... at this many steps per second
WHEEL_NOTCH = 100.0       # jupyter_rfb / rendercanvas units of one wheel notch
FOV_STEP = 1.1            # field of view factor per notch or per + / - press
FOV_MIN, FOV_MAX = 5.0, 150.0
_MIN_SIN_UP = math.sin(math.radians(2.0))  # the gaze stays 2° away from the up axis


def bindings_text(indent: str = "  ") -> str:
    """The bindings table as aligned plain text (one line per binding)."""
    w = max(len(k) for k, _ in BINDINGS)
    return "\n".join(f"{indent}{k.ljust(w)}  {d}" for k, d in BINDINGS)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _rotate(v, axis, angle: float) -> np.ndarray:
    """Rodrigues: v rotated by `angle` (radians, right-handed) about the unit vector `axis`."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * np.dot(axis, v) * (1.0 - c)


class ViewController:
    """State of a live view: the viewer (position V, unit gaze, fixed up axis, field of view) and the
    display toggles (visible image orders, wireframe, flat space, magnification, help overlay).

    scene, camera: the starting point (`reset` returns to it). Call `handle_event(event)` with each
    input event; it returns the set of things to do: "redraw", "screenshot", "quit". `scene()` and
    `camera(width, height)` give what to render next; `tick()` advances held fly keys (call it once
    per frame; True while motion goes on).
    """

    def __init__(self, scene, camera):
        self.base_scene = scene
        self.base_camera = camera
        self.up = _unit(camera.up)
        self.orders = set(scene.orders)
        self.wireframe = False
        self.flat = False
        self.magnification = bool(scene.magnification)
        self.show_help = True
        self._held: dict[str, float] = {}  # fly action -> time of the last motion
        self._drag = None                  # (mode, x, y) while a button is down
        self.reset()

    # -- state ------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the scene's camera."""
        c = self.base_camera
        self.eye = np.asarray(c.position, float).copy()
        self.gaze = _unit(np.asarray(c.look_at, float) - self.eye)
        self.fov_deg = float(c.fov_deg)

    @property
    def radius(self) -> float:
        """|V|, units of a."""
        return float(np.linalg.norm(self.eye))

    def camera(self, width: int, height: int):
        """The Camera of the current state at width × height pixels (other camera fields, such as the
        viewer's velocity, are kept)."""
        changes = dict(position=tuple(self.eye), look_at=tuple(self.eye + self.gaze), up=tuple(self.up),
                       fov_deg=self.fov_deg, width=int(width), height=int(height))
        return self.base_camera.moved(**changes)

    def scene(self):
        """The Scene to draw: the visible orders and the magnification switch (no order visible: the
        hole's shadow on the background only)."""
        s = self.base_scene
        if not self.orders:
            return dataclasses.replace(s, objects=[], orders=(0,), magnification=self.magnification)
        return dataclasses.replace(s, orders=tuple(sorted(self.orders)), magnification=self.magnification)

    def status(self) -> str:
        """One line: where the viewer is and what is shown."""
        flags = [n for n, on in (("wireframe", self.wireframe), ("flat", self.flat)) if on]
        orders = "flat: 0" if self.flat else (",".join(map(str, sorted(self.orders))) or "none")
        return (f"r = {self.radius:.3g}  fov {self.fov_deg:.0f}°  orders {orders}  "
                f"magnification {'on' if self.magnification else 'off'}" + "".join(f"  [{f}]" for f in flags))

    # -- motions ----------------------------------------------------------------------------------
    def _right(self) -> np.ndarray:
        return _unit(np.cross(self.gaze, self.up))

    def _turn(self, yaw: float, pitch: float, about_hole: bool) -> None:
        """Yaw about the up axis, then pitch about the camera's right axis (radians); the gaze (and,
        about the hole, the position) turn together. A pitch that would bring the gaze within 2° of
        the up axis is dropped."""
        gaze, eye = _rotate(self.gaze, self.up, yaw), _rotate(self.eye, self.up, yaw)
        right = _unit(np.cross(gaze, self.up))
        g2, e2 = _rotate(gaze, right, pitch), _rotate(eye, right, pitch)
        if np.linalg.norm(np.cross(g2, self.up)) >= _MIN_SIN_UP:
            gaze, eye = g2, e2
        self.gaze = _unit(gaze)
        if about_hole:
            self.eye = eye

    def orbit(self, dx_px: float, dy_px: float) -> None:
        """Drag by (dx, dy) pixels (y down): the viewer circles the hole at constant |V| as if the
        scene were grabbed — drag right: the viewer goes left round the hole and the scene turns to
        the right; drag down: the viewer rises."""
        k = math.radians(ORBIT_DEG_PER_PX)
        self._turn(-dx_px * k, -dy_px * k, about_hole=True)

    def look(self, dx_px: float, dy_px: float) -> None:
        """Drag by (dx, dy) pixels (y down): the gaze turns (drag right: look right; drag down: look
        down), the viewer stays."""
        k = math.radians(ORBIT_DEG_PER_PX)
        self._turn(-dx_px * k, -dy_px * k, about_hole=False)

    def move(self, action: str, steps: float = 1.0) -> None:
        """Fly `steps` steps along the gaze (forward/back), the right axis (right/left) or the up axis
        (up/down), then slide radially back into R_MIN ≤ |V| ≤ R_MAX."""
        d = {"forward": self.gaze, "back": -self.gaze, "right": self._right(), "left": -self._right(),
             "up": self.up, "down": -self.up}[action]
        eye = self.eye + steps * MOVE_FRACTION * max(self.radius - 1.0, 0.25) * d
        r = float(np.linalg.norm(eye))
        if r < 1e-9:
            return
        self.eye = eye * (min(max(r, R_MIN), R_MAX) / r)

    def zoom(self, factor: float) -> None:
        """Multiply the field of view by `factor`, within [FOV_MIN, FOV_MAX] degrees."""
        self.fov_deg = min(max(self.fov_deg * factor, FOV_MIN), FOV_MAX)

    def toggle(self, action: str) -> None:
        """Switch a display option: "order0" … "order3" (an image order), "wireframe", "flat",
        "magnification"."""
        if action.startswith("order"):
            self.orders ^= {int(action[5:])}
        elif action in ("wireframe", "flat", "magnification"):
            setattr(self, action, not getattr(self, action))

    # -- events -----------------------------------------------------------------------------------
    def handle_event(self, ev: dict) -> set:
        """Apply one input event; returns a subset of {"redraw", "screenshot", "quit"}."""
        kind = ev.get("event_type", ev.get("type"))
        key = str(ev.get("key", ""))
        action = KEYMAP.get(key, KEYMAP.get(key.lower()))  # "W" with shift or caps lock: w
        if kind == "key_down":
            if action is None:
                return set()
            self.show_help = (not self.show_help) if action == "help" else False
            if action in MOVES:
                self.move(action)
                self._held[action] = time.perf_counter() + HOLD_DELAY_S
            elif action == "narrower":
                self.zoom(1.0 / FOV_STEP)
            elif action == "wider":
                self.zoom(FOV_STEP)
            elif action == "reset":
                self.reset()
            elif action in ("screenshot", "quit"):
                return {action}
            elif action != "help":
                self.toggle(action)
            return {"redraw"}
        if kind == "key_up":
            self._held.pop(action, None)
            return set()
        if kind == "pointer_down":
            mods = ev.get("modifiers", ()) or ()
            mode = "look" if ev.get("button") == 2 or "Shift" in mods else "orbit"
            self._drag = (mode, float(ev["x"]), float(ev["y"]))
            self.show_help = False
            return {"redraw"}
        if kind in ("pointer_move", "pointer_up") and self._drag is not None:
            mode, x0, y0 = self._drag
            x, y = float(ev.get("x", x0)), float(ev.get("y", y0))
            (self.orbit if mode == "orbit" else self.look)(x - x0, y - y0)
            self._drag = None if kind == "pointer_up" else (mode, x, y)
            return {"redraw"}
        if kind == "wheel":
            notches = float(ev.get("dy", 0.0)) / WHEEL_NOTCH
            if notches:
                self.zoom(FOV_STEP ** notches)
                return {"redraw"}
        return set()

    def tick(self, now: float | None = None) -> bool:
        """Move for the fly keys held past HOLD_DELAY_S since the last call; True while any is held."""
        now = time.perf_counter() if now is None else now
        for action, last in list(self._held.items()):
            if now > last:
                self.move(action, (now - last) * HOLD_STEPS_PER_S)
                self._held[action] = now
        return bool(self._held)
