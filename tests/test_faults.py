"""GPU faults: a lost device gives a one-line GPUFault (render, CLI), the viewer recreates the device
once and goes on (or says both failures in one line), and a subdivision beyond the memory budget or
beyond what the device can allocate is drawn coarser, said once, without an error. The lost devices
here are devices of their own (device.destroy()), never the session's."""

from __future__ import annotations

import numpy as np
import pytest
import wgpu

from bhraster.render import Renderer
from bhraster.render import gpu as gpumod
from bhraster.render.gpu import GPUFault, new_device
from bhraster.scene.builtin import BUILTIN


def _scene(w=64, h=36):
    return BUILTIN["default"](w, h)


def test_lost_device_render_raises_one_line(gpu_device):
    scene, camera = _scene()
    dev = new_device()
    r = Renderer(flat=True, device=dev)
    assert r.render(scene, camera).shape == (36, 64, 3)
    dev.destroy()
    with pytest.raises(GPUFault) as info:
        r.render(scene, camera)
    msg = str(info.value)
    assert "\n" not in msg and "lost" in msg, msg
    assert isinstance(info.value, wgpu.GPUError)  # the CLI's handlers of wgpu errors catch it


def test_gpu_fault_messages():
    lost = wgpu.GPUValidationError("Validation Error\n\nCaused by:\n  In wgpuQueueWriteBuffer\n    Parent device is lost")
    assert str(gpumod.gpu_fault(lost)) == "the GPU device was lost (device destroyed, driver reset or GPU removed)"
    oom = gpumod.gpu_fault(wgpu.GPUOutOfMemoryError("Out of memory"))
    assert str(oom).startswith("out of GPU memory")
    other = gpumod.gpu_fault(wgpu.GPUInternalError("Internal Error\n  In submit\n    shader trap"))
    assert str(other) == "the GPU device failed: shader trap"


def test_cli_render_lost_device(gpu_device, tmp_path, monkeypatch, capsys):
    """`bhraster render` on a device that is lost mid-frame: one line, exit status 1, no file."""
    from bhraster.cli.main import main
    from bhraster.render import raster

    def lost(*a, **k):
        raise wgpu.GPUValidationError("Validation Error\n\nCaused by:\n  In wgpuQueueSubmit\n    Parent device is lost")

    monkeypatch.setattr(raster.Raster, "draw", lost)
    out = tmp_path / "x.png"
    rc = main(["render", "default", "--flat", "-o", str(out), "--width", "32", "--height", "18"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and not out.exists()
    assert err == ["bhraster: error: GPU: the GPU device was lost (device destroyed, driver reset or GPU removed)"]


def test_viewer_recreates_a_lost_device(gpu_device):
    from bhraster.viewer.live import LiveView

    scene, camera = _scene()
    logs = []
    view = LiveView(scene, camera, device=new_device(), log=logs.append)
    view.controller.flat = True
    first = view.render(64, 36)
    lost = view.device
    lost.destroy()
    again = view.render(64, 36)
    assert view.device is not lost
    assert np.array_equal(first, again)
    assert any("lost" in m and "recreating" in m for m in logs) and logs[-1].startswith("the GPU device was recreated")


def test_viewer_says_when_recreating_fails(gpu_device, monkeypatch):
    from bhraster.viewer.live import LiveView

    scene, camera = _scene()
    view = LiveView(scene, camera, device=new_device(), log=lambda m: None)
    view.controller.flat = True
    view.render(64, 36)
    view.device.destroy()

    def no_adapter(lost):
        raise gpumod.NoAdapterError("no WebGPU adapter found")

    monkeypatch.setattr(gpumod, "replace_device", no_adapter)
    with pytest.raises(GPUFault) as info:
        view.render(64, 36)
    msg = str(info.value)
    assert "\n" not in msg and "lost" in msg and "recreating the device failed: no WebGPU adapter found" in msg


def test_budget_hit_is_coarser_connected_and_said_once(gpu_device, test_tables):
    """A budget far too small: frames still render, with budget hits counted, and one warning."""
    import dataclasses

    scene, camera = BUILTIN["teapot"](160, 90)
    scene = dataclasses.replace(scene, subdivision_px=0.25)  # deep subdivision: the lists must grow
    said = []
    small = Renderer(tables=test_tables, memory_budget_mib=0.5, min_capacity=16)
    small.on_warning = said.append
    full = Renderer(tables=test_tables)
    a = small.render(scene, camera)
    small.render(scene, camera)
    b = full.render(scene, camera)
    assert small.last_stats.budget_hits > 0 and full.last_stats.budget_hits == 0
    assert small.last_stats.primitives_out < full.last_stats.primitives_out
    assert len(said) == 1 and "memory budget" in said[0]
    # coarser but connected: no crack, i.e. no pixel that the full render covers left empty inside the
    # coarse picture (all four neighbours covered)
    cover_a, cover_b = a.sum(-1) > 0.02, b.sum(-1) > 0.02
    inner = np.zeros_like(cover_a)
    inner[1:-1, 1:-1] = cover_a[:-2, 1:-1] & cover_a[2:, 1:-1] & cover_a[1:-1, :-2] & cover_a[1:-1, 2:]
    cracks = inner & ~cover_a & cover_b
    assert cover_a.sum() > 0.5 * cover_b.sum() and cracks.sum() <= 2, (cover_a.sum(), cover_b.sum(), cracks.sum())


def test_allocation_failure_is_a_budget_hit(gpu_device, test_tables, monkeypatch):
    """The device refusing a buffer while the subdivision grows: that level is the last, no error."""
    from bhraster.render import subdivision

    import dataclasses

    scene, camera = BUILTIN["teapot"](160, 90)
    scene = dataclasses.replace(scene, subdivision_px=0.25)
    r = Renderer(tables=test_tables, min_capacity=16)
    r.on_warning = lambda m: None
    real = subdivision.Job._alloc
    calls = {"n": 0}

    def failing(self, what, cap, keep, force=False):
        if not force:
            calls["n"] += 1

            class Refuse:
                def create_buffer(self, **k):
                    raise wgpu.GPUOutOfMemoryError("Out of memory")

            dev, self.device = self.device, Refuse()
            try:
                return real(self, what, cap, keep, force)
            finally:
                self.device = dev
        return real(self, what, cap, keep, force)

    monkeypatch.setattr(subdivision.Job, "_alloc", failing)
    image = r.render(scene, camera)
    assert calls["n"] > 0 and r.last_stats.budget_hits > 0
    assert np.isfinite(image).all() and (image.sum(-1) > 0.02).any()
