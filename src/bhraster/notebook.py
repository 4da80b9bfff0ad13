"""A live view of a scene near the hole in a Jupyter notebook (rendercanvas.jupyter / jupyter_rfb).

    from bhraster.notebook import BlackHoleView
    view = BlackHoleView("default", width=640, height=360)   # a built-in scene, a .toml file, or
    view                                                       # BlackHoleView(scene, camera)

The widget has the controls of `bhraster view` (bhraster.viewer.controller.BINDINGS; click the picture
first so that it receives the keys): drag to orbit, W/A/S/D to fly, 0-3 to toggle image orders, X the
subdivision wireframe, F flat space, M magnification, scroll or +/- the field of view, P a screenshot
(bhraster-view-NNN.png in `screenshot_dir`). From code: `view.controller` (the same ViewController as
the window: `view.controller.orbit(40, 0)`, `.toggle("order1")`, ...) then `view.request_draw()`;
`view.snapshot()` gives the current picture as a cell output.

Frames are rendered by the kernel (wgpu, any adapter, lavapipe included) and sent to the browser as
compressed images by jupyter_rfb; needs `pip install jupyter_rfb` (bhraster[notebook]).
"""

from __future__ import annotations

try:
    from rendercanvas.jupyter import RenderCanvas as _JupyterCanvas
except ImportError:  # jupyter_rfb missing
    raise ImportError("bhraster.notebook needs jupyter_rfb: pip install jupyter_rfb "
                      "(or pip install 'bhraster[notebook]')") from None

from .viewer.canvas import CanvasBinding
from .viewer.live import LiveView

__all__ = ["BlackHoleView"]


class BlackHoleView(_JupyterCanvas):
    """Jupyter widget showing the live render of a scene.

    scene: a Scene (then `camera` is required), or a built-in scene name / TOML scene path (its own
    camera unless `camera` is given). width, height: widget size (CSS pixels; frames are rendered at
    the browser's physical size divided by `scale`). tables_size: "default" or "test" ray tables.
    screenshot_dir: where the P key writes PNGs.
    """

    def __init__(self, scene="default", camera=None, width: int = 640, height: int = 360,
                 tables_size: str = "default", scale: int = 1, screenshot_dir=".", **kwargs):
        super().__init__(size=(width, height), update_mode="ondemand", **kwargs)
        name = "scene"
        if isinstance(scene, str):
            from pathlib import Path

            from .cli.render import load

            name = Path(scene).name
            scene, file_camera = load(scene)
            camera = camera or file_camera
        elif camera is None:
            from .errors import InputError

            raise InputError("BlackHoleView(scene, camera): a Scene object needs a Camera")
        self.view = LiveView(scene, camera, tables_size=tables_size, scale=scale, name=name)
        self.view.renderer()  # the GPU and the ray tables (built on first use, with a progress bar) now
        # bitmaps: jupyter_rfb sends each frame's pixels from the kernel to the browser in any case
        self.binding = CanvasBinding(self, self.view, screenshot_dir, quit_closes=False, on_message=print,
                                     gpu_present=False)

    @property
    def controller(self):
        """The ViewController (camera and toggles) of this view."""
        return self.view.controller
