"""Live views of a scene near the hole: the `bhraster view` window and (bhraster.notebook) the
Jupyter widget share one controller and one frame producer.

    controller  ViewController: orbit / look / fly, image-order and display toggles, BINDINGS (keys)
    live        LiveView: renders the controller's state to an RGBA bitmap with a text overlay
    canvas      CanvasBinding: input events -> controller, draws -> bitmaps, on any rendercanvas canvas
    window      run_window: a rendercanvas glfw window (works under Xvfb)

    from bhraster.scene.builtin import BUILTIN
    from bhraster.viewer import LiveView, run_window
    run_window(LiveView(*BUILTIN["default"]()), 800, 450)
"""

from .controller import BINDINGS, ViewController, bindings_text
from .live import LiveView
from .window import DisplayError, run_window

__all__ = ["ViewController", "LiveView", "run_window", "DisplayError", "BINDINGS", "bindings_text"]
