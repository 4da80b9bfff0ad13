"""The GPU-driven frame (docs/layout.md, A frame): a recorded frame sizes every subdivision level on the GPU,
reads nothing back and submits at most twice; its picture is the host-paced one; a frame that runs out
of room says so and the next one is sized exactly."""

from collections import Counter

import numpy as np
import pytest
import wgpu

from bhraster.scene import Camera
from bhraster.scene.builtin import BUILTIN

pytestmark = pytest.mark.gpu


def _count_calls(monkeypatch, device, calls: Counter, active: list) -> None:
    """Count, while active[0] is true, the queue submits and every way of waiting for the GPU: buffer
    reads, mapping waits and waits for promises that have not resolved."""
    from wgpu.backends.wgpu_native import GPUBuffer, GPUPromise

    def wrap(cls, name):
        orig = getattr(cls, name)

        def counted(self, *args, **kw):
            if active[0]:
                calls[name] += 1
            return orig(self, *args, **kw)

        monkeypatch.setattr(cls, name, counted)

    for name in ("submit", "read_buffer", "read_texture"):
        wrap(type(device.queue), name)
    wrap(GPUBuffer, "map_sync")
    wait = GPUPromise.sync_wait

    def sync_wait(self):  # a wait only if the promise has not resolved yet (else it just hands its result)
        if active[0] and not self._thread_event.is_set():
            calls["sync_wait (blocking)"] += 1
        return wait(self)

    monkeypatch.setattr(GPUPromise, "sync_wait", sync_wait)


def _idle(device) -> None:
    """Wait until the GPU has finished everything submitted (the test's wait, not the frame's)."""
    buf = device.create_buffer(size=16, usage=wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST)
    device.queue.read_buffer(buf)
    buf.destroy()


def test_steady_frame_reads_nothing_back_and_submits_at_most_twice(gpu_device, test_tables, monkeypatch):
    from bhraster.render import Renderer

    scene, cam = BUILTIN["default"](160, 90)
    calls, active = Counter(), [False]
    _count_calls(monkeypatch, gpu_device, calls, active)
    r = Renderer(tables=test_tables, device=gpu_device)
    # negative control: the first frame of new objects is paced, and the counting sees its readbacks
    active[0] = True
    r.render(scene, cam, read_back=False)
    active[0] = False
    assert r.last_stats.paced and calls["read_buffer"] >= r.last_stats.levels > 3, (calls, r.last_stats)
    reference = r.render(scene, cam)
    out_ref = r.last_stats.primitives_out
    for _ in range(2):  # warm: reports of frames without readback in flight
        r.render(scene, cam, read_back=False)
        _idle(gpu_device)
    for frame in range(3):
        calls.clear()
        active[0] = True
        r.render(scene, cam, read_back=False)
        active[0] = False
        _idle(gpu_device)  # (the GPU keeps up)
        assert not r.last_stats.paced
        assert calls["submit"] <= 2 and sum(calls[k] for k in calls if k != "submit") == 0, (frame, calls)
    # the reports came back late: the counts are those of the frame read back
    assert r.last_stats.primitives_out == out_ref
    assert np.array_equal(r.render(scene, cam), reference)


@pytest.mark.parametrize("name", ["default", "lattice", "teapot"])
def test_recorded_frame_draws_the_paced_picture(gpu_device, test_tables, name):
    """The same frame paced on the host and recorded whole: identical pixels and counts. (The lattice
    runs to the level cap; the teapot's mesh starts from its unique edges.)"""
    from bhraster.render import Renderer

    scene, cam = BUILTIN[name](160, 90)
    r = Renderer(tables=test_tables, device=gpu_device)
    paced = r.render(scene, cam)
    s_paced = r.last_stats
    recorded = r.render(scene, cam)
    s_rec = r.last_stats
    assert s_paced.paced and not s_rec.paced
    assert np.array_equal(paced, recorded)
    for k in ("primitives_out", "primitives_culled", "levels", "vertices_projected", "einstein_fans"):
        assert getattr(s_paced, k) == getattr(s_rec, k), k


def test_frame_out_of_room_is_drawn_again_sized(gpu_device, test_tables):
    """Lists sized for a small picture, then a picture four times as wide that subdivides much more: the
    recorded frame runs out of room, so the frame is drawn again paced, as a fresh renderer draws it, and
    the frames after it are recorded again. Without readback the shortfall comes back with the report,
    and the next frame is paced."""
    from bhraster.render import Renderer

    scene, _ = BUILTIN["teapot"](160, 90)
    view = dict(position=(10.0, 0.0, 0.0), look_at=(-5.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_deg=50.0)
    small, big = Camera(**view, width=160, height=90), Camera(**view, width=640, height=360)
    want = Renderer(tables=test_tables, device=gpu_device).render(scene, big)
    r = Renderer(tables=test_tables, device=gpu_device, min_capacity=16)
    r.render(scene, small)
    n_small = r.last_stats.primitives_out
    got = r.render(scene, big)
    assert r.last_stats.paced and r.last_stats.primitives_out > 2 * n_small  # ran out of room: drawn again
    assert np.array_equal(got, want)
    r.render(scene, big)
    assert not r.last_stats.paced
    r2 = Renderer(tables=test_tables, device=gpu_device, min_capacity=16)
    r2.render(scene, small)
    r2.render(scene, big, read_back=False)
    assert not r2.last_stats.paced
    r2._collect_reports(all_=True)  # the report of the frame that ran out of room
    assert np.array_equal(r2.render(scene, big), want) and r2.last_stats.paced


def test_gpu_stage_times_where_the_adapter_has_timestamps(gpu_device, test_tables):
    from bhraster.render import Renderer

    r = Renderer(tables=test_tables, device=gpu_device)
    scene, cam = BUILTIN["teapot"](160, 90)
    r.render(scene, cam)
    r.render(scene, cam)
    if "timestamp-query" not in gpu_device.features:
        assert r.last_stats.gpu_ms == {} and "no timestamp queries" in r.last_stats.summary()
        return
    ms = r.last_stats.gpu_ms
    assert set(ms) == {"projection", "subdivision", "raster"} and all(v > 0 for v in ms.values()), ms
    assert sum(ms.values()) < r.last_stats.times_ms["total"] * 1.5  # within the frame's wall time


def test_recorded_frame_deeper_than_the_last_is_drawn_again_sized(gpu_device, test_tables):
    """A recorded frame records the levels the job's last frame needed and one more. Lists large
    enough (sized by a fine frame), then a coarse frame (Δ = 16 px: few levels), then the fine one
    again: it needs more levels than were recorded, so it is drawn again paced, as before."""
    from dataclasses import replace

    from bhraster.render import Renderer

    fine, cam = BUILTIN["teapot"](160, 90)
    coarse = replace(fine, subdivision_px=16.0)
    r = Renderer(tables=test_tables, device=gpu_device)
    want = r.render(fine, cam)
    levels_fine = r.last_stats.levels
    r.render(coarse, cam)
    r.render(coarse, cam)
    assert not r.last_stats.paced and r.last_stats.levels + 2 <= levels_fine
    got = r.render(fine, cam)
    assert r.last_stats.paced and np.array_equal(got, want)
    r.render(fine, cam)
    assert not r.last_stats.paced  # and recorded again at its depth
