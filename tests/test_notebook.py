"""bhraster.notebook: the Jupyter widget driven through jupyter_rfb's own event and frame entry points
(no kernel, no browser), and examples/notebook.ipynb: valid, and its code cells run in-process."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

NOTEBOOK = Path(__file__).resolve().parent.parent / "examples" / "notebook.ipynb"

pytest.importorskip("jupyter_rfb", reason="jupyter_rfb not installed (pip install -e '.[test]')")


def _resize(widget, w, h):
    widget.handle_event({"event_type": "resize", "width": w, "height": h, "pixel_ratio": 1.0})


def _frame(widget) -> np.ndarray:
    """What the widget sends to the browser next: jupyter_rfb calls get_frame(), rendercanvas processes
    the queued events, draws, and presents the bitmap (kept as _last_image)."""
    widget.get_frame()
    assert widget.binding.error is None, widget.binding.error
    return np.asarray(widget._last_image)


def test_widget_events_reach_the_shared_controller(test_tables, gpu_device, tmp_path):
    from bhraster.notebook import BlackHoleView
    from bhraster.viewer.controller import ViewController

    w = BlackHoleView("default", width=160, height=90, tables_size="test", screenshot_dir=tmp_path)
    assert isinstance(w.controller, ViewController)
    _resize(w, 160, 90)
    first = _frame(w)
    assert first.shape == (90, 160, 4) and first.dtype == np.uint8
    from bhraster.render import encode_srgb

    clean = encode_srgb(w.view.last_image).astype(int)  # the frame without the text overlay
    assert (np.abs(first[..., :3].astype(int) - clean).max(axis=2) > 0).any()  # the overlay is drawn in
    key = lambda k: w.handle_event({"event_type": "key_down", "key": k, "modifiers": []})
    key("1")
    key("p")
    no1 = _frame(w)
    assert w.controller.orders == {0}
    shot = tmp_path / "bhraster-view-001.png"
    assert shot.exists()
    from PIL import Image

    png = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    assert np.array_equal(png, encode_srgb(w.view.last_image))  # the screenshot is the frame shown
    lit = lambda a: a.max(axis=2) > 20
    assert (lit(clean) & ~lit(png)).sum() > 30 and (lit(png) & ~lit(clean)).sum() < 0.02 * lit(clean).sum()
    r0 = np.linalg.norm(w.controller.eye)
    for t, x in (("pointer_down", 40), ("pointer_move", 60), ("pointer_up", 80)):
        w.handle_event({"event_type": t, "x": x, "y": 45, "button": 1, "buttons": [1], "modifiers": [],
                        "ntouches": 0, "touches": {}})
    moved = _frame(w)
    assert abs(np.linalg.norm(w.controller.eye) - r0) < 1e-9
    x, y, z = w.controller.eye  # dragged 40 px right: azimuth −10° about z, height kept
    assert np.degrees(np.arctan2(y, x)) == pytest.approx(-10.0, abs=1e-9) and z == pytest.approx(2.5, abs=1e-9)
    assert moved.shape == no1.shape
    after = encode_srgb(w.view.last_image).astype(int)
    assert (np.abs(after - png).max(axis=2) > 50).mean() > 0.02  # the picture moved
    key("Escape")  # a notebook widget stays open
    _frame(w)
    assert not w.get_closed()


def test_example_notebook_runs(test_tables, gpu_device):
    nbformat = pytest.importorskip("nbformat", reason="nbformat not installed (pip install -e '.[test]')")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in code), "outputs saved"
    assert "parameters" in code[0].metadata.get("tags", [])
    ns: dict = {}
    exec(compile(code[0].source, "parameters", "exec"), ns)
    ns.update(SIZE=(160, 90), TABLES="test")  # small and quick here
    for i, cell in enumerate(code[1:], 1):
        exec(compile(cell.source, f"cell {i}", "exec"), ns)
        for name in ("view", "mine"):  # what the browser and the kernel's event loop do between cells:
            if name in ns:
                if ns[name].get_physical_size() == (1, 1):
                    _resize(ns[name], *ns["SIZE"])  # the widget appears and reports its size
                _frame(ns[name])  # a draw is due
    assert ns["view"].controller.wireframe
    assert np.asarray(ns["picture"].data).shape == (90, 160, 4)
    from bhraster.render import encode_srgb

    shown = encode_srgb(ns["view"].view.last_image).astype(int)  # the frame without the text overlay
    assert ((shown[..., 1] > shown[..., 0] + 60) & (shown[..., 1] > shown[..., 2] + 60)).sum() > 20  # wireframe
    assert _frame(ns["mine"]).shape == (90, 160, 4)
