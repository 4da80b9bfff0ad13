"""Flat memory over many frames (bhraster.render.soak): the viewer orbits the hole, every frame drawn
through LiveView (renderer, sRGB, overlay), and neither resident memory nor the GPU buffers grow after
the first revolution. The negative control leaks on purpose and must be caught by the same measures."""

from __future__ import annotations

import mmap

import pytest
import wgpu

from bhraster.render.soak import soak
from bhraster.scene.builtin import BUILTIN

#: Resident memory allowed to grow after warm-up (MiB). Python's heap moves by a few MiB from frame to
#: frame; a per-draw leak of the driver (0.3-1 MiB per draw and frame, 3 draws and more) is ≥ 150 MiB.
RSS_SLACK_MIB = 6.0
#: 6 degrees per frame: one revolution (every view, every list capacity) in the 60 warm-up frames.
ORBIT_PX = 24.0


def _scene():
    return BUILTIN["default"](128, 72)


def test_soak_memory_is_flat(gpu_device, test_tables):
    """240 frames (4 revolutions): no growth of resident memory, GPU buffer bytes or live buffers after
    the first revolution."""
    scene, camera = _scene()
    res = soak(scene, camera, frames=240, warmup=60, every=5, tables_size="test", orbit_px=ORBIT_PX)
    assert res["rss_mib"]["growth"] <= RSS_SLACK_MIB, res["rss_mib"]
    assert res["buffer_bytes"]["growth"] == 0 and res["buffer_bytes"]["peak_after_warm"] == 0, res["buffer_bytes"]
    assert res["wgpu_buffers"]["growth"] == 0, res["wgpu_buffers"]
    assert res["wgpu_bytes"]["growth"] == 0, res["wgpu_bytes"]
    assert res["buffer_bytes"]["warm"] > 0


def test_soak_catches_a_leak(gpu_device, test_tables):
    """Negative control: 512 KiB of host memory and one 64 KiB GPU buffer kept per frame are seen."""
    kept = []

    def leak(i, view):
        # 512 KiB of fresh pages, touched: an anonymous mapping of its own, not heap space that earlier
        # tests of this process freed (a numpy array of that size may reuse it, leaving RSS unchanged)
        m = mmap.mmap(-1, 1 << 19)
        m.write(b"\x01" * (1 << 19))
        kept.append(m)
        kept.append(view.renderer().device.create_buffer(size=1 << 16, usage=wgpu.BufferUsage.STORAGE))

    scene, camera = _scene()
    res = soak(scene, camera, frames=80, warmup=20, every=2, tables_size="test", orbit_px=ORBIT_PX,
               on_frame=leak)
    assert res["rss_mib"]["growth"] > RSS_SLACK_MIB, res["rss_mib"]
    assert res["wgpu_buffers"]["growth"] > 0, res["wgpu_buffers"]
    for b in kept[1::2]:
        b.destroy()


def test_summary_growth_uses_windows():
    """The growth figure is a difference of window medians, robust to one outlier sample."""
    from bhraster.render.soak import summarise

    samples = [{"frame": i, "rss_mib": 100.0 + (50.0 if i == 30 else 0.0), "buffer_bytes": 8,
                "wgpu_buffers": 3, "wgpu_bytes": 9} for i in range(1, 101)]
    res = summarise(samples, [10.0] * 100, warmup=20)
    assert res["rss_mib"]["growth"] == 0 and res["rss_mib"]["peak"] == 150.0
    samples[-1]["rss_mib"] = samples[-2]["rss_mib"] = 120.0
    samples[-3]["rss_mib"] = samples[-4]["rss_mib"] = samples[-5]["rss_mib"] = 120.0
    assert summarise(samples, [10.0] * 100, warmup=20)["rss_mib"]["growth"] == pytest.approx(20.0)
