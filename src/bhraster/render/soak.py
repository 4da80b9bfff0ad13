"""`bhraster bench soak SCENE [--frames N] [--json]`: many frames in one process, memory over time.

The viewer (bhraster.viewer.live.LiveView: renderer, sRGB encoding and the text overlay, as a window or
the notebook widget draws them) orbits the hole by a fixed angle per frame (2 degrees in the bench). Every `every` frames the
soak records the process's resident memory (psutil, MiB), the bytes of GPU buffers the renderer holds
(Renderer.buffer_bytes()), and wgpu-py's own count of live buffers and of the bytes of buffers and
textures (wgpu.diagnostics). It reports the start (after the first frame), the value after warm-up, the
end and the peak of each, and the frame time after warm-up against that at the end (medians over a
window of frames each).
"""

from __future__ import annotations

import json
import statistics
import time

from ..viewer.controller import ORBIT_DEG_PER_PX

#: Orbit step per frame of the bench (drag pixels; viewer.controller.ORBIT_DEG_PER_PX degrees each):
#: 2 degrees, so that the first revolution (the views that set the GPU lists' capacities) ends within
#: the 200 frames of warm-up.
ORBIT_PX_PER_FRAME = 2.0 / ORBIT_DEG_PER_PX


def _wgpu_counts() -> tuple[int, int]:
    """(live wgpu buffers, bytes of live buffers and textures) as wgpu-py counts them."""
    import wgpu

    d = wgpu.diagnostics.object_counts.get_dict()
    return int(d["Buffer"]["count"]), int(d["total"].get("resource_mem", 0))


def soak(scene, camera, frames: int = 1000, warmup: int = 200, every: int = 10, tables_size: str = "default",
         orbit_px: float = ORBIT_PX_PER_FRAME, on_frame=None, log=None) -> dict:
    """Render `frames` frames of `scene` (a Scene) from `camera` (a Camera: its size is the frame size)
    with the viewer orbiting the hole by `orbit_px` drag pixels per frame; warmup: frames after which memory should stay flat (capped at
    frames // 2); every: sampling period (frames); on_frame(i, view): called after frame i (a test's
    hook). Returns the samples and the summary (MiB, bytes, milliseconds)."""
    import psutil

    from ..viewer.live import LiveView

    frames = max(2, int(frames))
    warmup = max(1, min(int(warmup), frames // 2))
    every = max(1, int(every))
    proc = psutil.Process()
    view = LiveView(scene, camera, tables_size=tables_size, name="soak", log=log or (lambda msg: None))
    w, h = camera.width, camera.height
    samples, times = [], []
    for i in range(frames):
        t0 = time.perf_counter()
        view.frame(w, h)
        times.append(1e3 * (time.perf_counter() - t0))
        view.controller.orbit(orbit_px, 0.0)
        if on_frame is not None:
            on_frame(i, view)
        if i == 0 or i == warmup or (i + 1) % every == 0 or i == frames - 1:
            n_buf, res_mem = _wgpu_counts()
            samples.append({"frame": i + 1, "rss_mib": proc.memory_info().rss / 2**20,
                            "buffer_bytes": view.renderer().buffer_bytes(), "wgpu_buffers": n_buf,
                            "wgpu_bytes": res_mem})
            if log is not None and (i + 1) % (every * 10) == 0:
                log(f"frame {i + 1}: {samples[-1]['rss_mib']:.1f} MiB resident, "
                    f"{samples[-1]['buffer_bytes'] / 2**20:.2f} MiB GPU buffers, {times[-1]:.0f} ms")
    return {"frames": frames, "warmup": warmup, "width": w, "height": h, "orders": list(scene.orders),
            "samples": samples, **summarise(samples, times, warmup)}


def summarise(samples: list[dict], times: list[float], warmup: int) -> dict:
    """Start / after warm-up / end / peak of every sampled quantity, its growth after warm-up (median of
    the last 10 % of the samples after warm-up minus that of the first 10 %: resident memory moves by a
    few MiB from frame to frame as Python's heap does), and the frame
    time trend (median of the window after warm-up vs the last window, window = 10 % of the frames after
    warm-up, at least 5)."""
    after = [s for s in samples if s["frame"] > warmup] or samples[-1:]
    k = max(1, len(after) // 10)  # samples per window: growth is median(last window) − median(first)
    out = {}
    for key in ("rss_mib", "buffer_bytes", "wgpu_buffers", "wgpu_bytes"):
        start, warm, end = samples[0][key], after[0][key], samples[-1][key]
        peak = max(s[key] for s in samples)
        growth = statistics.median(s[key] for s in after[-k:]) - statistics.median(s[key] for s in after[:k])
        out[key] = {"start": start, "warm": warm, "end": end, "peak": peak, "growth": growth,
                    "peak_after_warm": max(s[key] for s in after) - warm}
    rest = times[warmup:]
    win = max(5, len(rest) // 10)
    first, last = statistics.median(rest[:win]), statistics.median(rest[-win:])
    out["frame_ms"] = {"first": times[0], "warm": first, "end": last, "ratio": last / first if first else None,
                       "window": win}
    return out


def run(args) -> int:
    """The `bench soak` command: args.scene (built-in name or TOML path), args.frames (default 1000),
    args.width × args.height (default 640×360), args.size ("test": the small ray tables), args.json; prints a table of the samples and one JSON object."""
    from ..cli.render import load
    from .gpu import adapter_description

    scene, camera = load(args.scene)
    camera = camera.moved(width=args.width or 640, height=args.height or 360)
    frames = args.frames or 1000
    log = None if args.json else (lambda msg: print(f"  {msg}", flush=True))
    res = soak(scene, camera, frames=frames, warmup=min(200, frames // 2), every=max(1, frames // 100),
               tables_size="test" if args.size == "test" else "default", log=log)
    res = {"scene": args.scene, "device": adapter_description(), **res}
    if not args.json:
        print(f"soak '{args.scene}': {res['frames']} frames at {res['width']}x{res['height']}, orders "
              f"{res['orders']}, viewer orbiting; warm-up {res['warmup']} frames ({res['device']})")
        print(f"{'':>16} {'start':>10} {'warm-up':>10} {'end':>10} {'peak':>10} {'growth':>10}")
        for key, unit, scale in (("rss_mib", "MiB", 1.0), ("buffer_bytes", "MiB", 2**-20),
                                 ("wgpu_buffers", "", 1.0), ("wgpu_bytes", "MiB", 2**-20)):
            r = res[key]
            print(f"{key + (' ' + unit if unit else ''):>16} " +
                  " ".join(f"{r[k] * scale:10.2f}" for k in ("start", "warm", "end", "peak", "growth")))
        ft = res["frame_ms"]
        print(f"frame time: first {ft['first']:.0f} ms, after warm-up {ft['warm']:.1f} ms, end {ft['end']:.1f} ms "
              f"(ratio {ft['ratio']:.3f}, medians of {ft['window']} frames)")
    print(json.dumps(res))
    return 0
