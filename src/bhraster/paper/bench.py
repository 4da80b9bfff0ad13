"""The paper's Table 3 on this machine: `bhraster bench [--json]`.

For every scene: primitives, frames per second and million primitives per second in black-hole mode
(orders 0 and 1), the same scene in flat space (straight rays, one image), their frame-time ratio,
and the subdivision statistics (primitives in → out).  The viewer moves slowly around the hole
(0.5° of azimuth per frame, as in the paper); warm-up frames are excluded; medians are reported.
Every frame is complete: projection, subdivision, raster and the read-back of the image.

`ratio` = black-hole frame time / flat frame time. The two frames do not draw the same thing:
black-hole mode draws every image order of the scene (`orders`, 0 and 1 for the paper's scenes), each
subdivided, flat mode one undistorted image, so the projection and subdivision work is about twice
that of one image (the raster work is not: secondary images are small). Extra keys per scene:
`orders`, `flat_primitives_out`, and the median per-stage times `stage_ms` / `flat_stage_ms`
(projection, subdivision, raster, readback, ms).
"""

from __future__ import annotations

import json
import statistics
import sys

from .scenes import PAPER_SCENES, PAPER_TABLE3

TABLE3_ORDER = ("stars", "teapot-lines", "lattice", "teapot", "earth", "galaxy", "disc",
                "shuttle", "train", "fig17")


def measure(names, width, height, frames, warmup=2, progress=True, raytrace=False):
    from ..render import gpu
    from ..render.bench import frame_times
    from ..render.renderer import Renderer

    bh = Renderer(flat=False)
    flat = Renderer(flat=True)
    rows = []
    for name in names:
        scene, cam = PAPER_SCENES[name](width, height)
        n = scene.n_primitives
        if progress:
            print(f"bench: {name} ({n:,} primitives)…", file=sys.stderr, flush=True)
        st_bh, st_fl = [], []
        t_bh = frame_times((scene, cam), frames, renderer=bh, warmup=warmup, stats=st_bh)
        st = bh.last_stats
        t_fl = frame_times((scene, cam), frames, renderer=flat, warmup=warmup, stats=st_fl)
        med_bh = statistics.median(t_bh)
        med_fl = statistics.median(t_fl)
        paper = PAPER_TABLE3.get(name)
        rt = None
        if raytrace:  # the reference ray tracer on the same frame , one run
            import time

            from ..raytrace import raytrace as trace

            t0 = time.perf_counter()
            trace(scene, cam, progress=False)
            rt = time.perf_counter() - t0
        rows.append({
            "scene": name, "primitives": n, "fps": 1.0 / med_bh, "mpps": n / med_bh / 1e6,
            "flat_fps": 1.0 / med_fl, "ratio": med_bh / med_fl,
            "frame_ms": med_bh * 1e3, "flat_frame_ms": med_fl * 1e3,
            "primitives_in": st.primitives_in, "primitives_out": st.primitives_out,
            "subdivision_levels": st.levels, "budget_hits": st.budget_hits,
            "frames": frames, "paper_pc2_fps": paper[1] if paper else None,
            "raytrace_seconds": rt, "raytrace_ratio": rt / med_bh if rt is not None else None,
            # what the ratio compares: black-hole mode draws every image order of the scene, flat mode one
            "orders": list(scene.orders), "flat_primitives_out": flat.last_stats.primitives_out,
            "stage_ms": _stage_medians(st_bh), "flat_stage_ms": _stage_medians(st_fl),
        })
    return {"device": gpu.adapter_description(), "width": width, "height": height,
            "scenes": rows}


def _stage_medians(stats) -> dict:
    """Median GPU milliseconds per stage (projection, subdivision, raster; timestamp queries) and host
    readback wait over frames' FrameStats."""
    from ..render.timing import STAGES

    keys = [k for k in STAGES if any(k in s.gpu_ms for s in stats)]
    out = {k: statistics.median(s.gpu_ms.get(k, 0.0) for s in stats) for k in keys}
    return out | ({"readback": statistics.median(s.times_ms["readback"] for s in stats)} if stats else {})


def print_table(res, out=sys.stdout):
    print(f"Table 3 on {res['device']}, {res['width']}×{res['height']}, medians over "
          f"{res['scenes'][0]['frames'] if res['scenes'] else 0} frames", file=out)
    print(f"{'scene':<13} {'primitives':>10} {'fps':>8} {'Mpps':>7} {'flat fps':>9} {'ratio':>6} "
          f"{'prims in → out':>20} {'paper fps':>9} {'raytrace/raster':>15}", file=out)
    for r in res["scenes"]:
        paper = f"{r['paper_pc2_fps']:.1f}" if r["paper_pc2_fps"] else "-"
        io = f"{r['primitives_in']:,} → {r['primitives_out']:,}"
        rt = f"{r['raytrace_ratio']:.0f}" if r.get("raytrace_ratio") else "-"
        print(f"{r['scene']:<13} {r['primitives']:>10,} {r['fps']:8.2f} {r['mpps']:7.3f} "
              f"{r['flat_fps']:9.2f} {r['ratio']:6.2f} {io:>20} {paper:>9} {rt:>15}", file=out)
    print("ratio = black-hole frame (every image order drawn, here orders "
          f"{', '.join(sorted({str(o) for r in res['scenes'] for o in r.get('orders', ())}))}) / flat frame "
          "(one image); per-stage times in the JSON (stage_ms, flat_stage_ms)", file=out)


def run_table3(args):
    names = TABLE3_ORDER if not args.scenes else tuple(s.strip() for s in args.scenes.split(","))
    unknown = [n for n in names if n not in PAPER_SCENES]
    if unknown:
        print(f"bhraster: error: unknown scenes {', '.join(unknown)} (known: "
              f"{', '.join(PAPER_SCENES)})", file=sys.stderr)
        return 2
    res = measure(names, args.width, args.height, args.frames, progress=not args.json,
                  raytrace=getattr(args, "raytrace", False))
    if args.json:
        print(json.dumps(res))
    else:
        print_table(res)
        print(json.dumps(res))
    return 0
