"""`bhraster bench [WHAT] [--json]`: benchmarks that print a table and one JSON object.

`bench` alone runs the paper's Table 3 scenes (the documented contract, docs/conventions.md). Each
other benchmark is one entry of BENCHES: its module and function (imported when it runs), its default
frame size and what it measures.
"""

import importlib
import json
import platform
import statistics
import time

from ..errors import InputError

#: name -> (module, function, default (width, height) or None, what it measures)
BENCHES = {
    "scenes": ("bhraster.paper.bench", "run_table3", (1280, 720),
               "the paper's Table 3 scenes, black hole vs flat space"),
    "solver": ("bhraster.cli.bench", "bench_solver", None, "exact solves per second"),
    "tables": ("bhraster.cli.bench", "bench_tables", None,
               "table build (fresh process, JIT included; rebuild) and load times"),
    "compare": ("bhraster.raytrace.bench", "run_bench_compare", (640, 360),
                "the rasterizer against the reference ray tracer on the ground-truth scenes"),
    "shadow": ("bhraster.render.shadow_bench", "run_shadow_bench", (1280, 720),
               "the shadow's equivalent radius in a bright shell against theory"),
    "photometry": ("bhraster.render.photometry_bench", "run", (1280, 720),
                   "the physical disc's luminance ratios against Planck's law"),
    "soak": ("bhraster.render.soak", "run", (640, 360),
             "resident and GPU memory, frame time over many frames of a moving viewer"),
    "kerr": ("bhraster.physics.kerr_bench", "run", None,
             "the Kerr two-point solver against the independent ODE integrator"),
    "kerr-tables": ("bhraster.tables.kerr_bench", "run", None,
                    "the per-viewer Kerr tables against the closed-form solver"),
    "kerr-shadow": ("bhraster.raytrace.kerr_shadow_bench", "run", (1280, 720),
                    "the ray tracer's shadow of a spinning hole against the analytic critical curve"),
    "fuzz": ("bhraster.cli.fuzz", "bench_fuzz", None, "fuzzed inputs per loader: loaded, refused, failed"),
}


def add_parser(sub):
    p = sub.add_parser("bench", help="benchmarks: " + ", ".join(BENCHES) + " (default: scenes)")
    p.add_argument("what", nargs="?", default="scenes", choices=tuple(BENCHES),
                   help="; ".join(f"{k}: {v[3]}" for k, v in BENCHES.items()))
    p.add_argument("scene", nargs="?", default="default", help="soak: built-in scene name or TOML file")
    p.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    p.add_argument("--width", type=int, default=None, help="frame width (default: the benchmark's own)")
    p.add_argument("--height", type=int, default=None, help="frame height (default: the benchmark's own)")
    p.add_argument("--frames", type=int, default=None,
                   help="scenes: frames per scene after warm-up (12); soak: frames in all (1000)")
    p.add_argument("--scenes", default=None, help="scenes, compare: comma-separated subset")
    p.add_argument("--repeat", type=int, default=3, help="solver, tables: runs; medians are reported")
    p.add_argument("--points", type=int, default=1_000_000,
                   help="solver: rays per run; kerr: points per spin (default 2000); kerr-tables: points "
                        "per spin and inclination (default 200)")
    p.add_argument("--size", default="default", help="tables, soak: table size preset")
    p.add_argument("--raytrace", action="store_true",
                   help="scenes: also time the reference ray tracer on each frame (slow)")
    p.add_argument("--samples", type=int, default=None,
                   help="compare: the reference's sub-samples per pixel side (1-8, default 4)")
    p.add_argument("--reference-cache", dest="reference_cache", default=None, metavar="DIR",
                   help="compare: where ray traces are kept and reused (default: <cache>/references; off: none)")
    p.add_argument("--orders", default=None, help="shadow: image orders, e.g. 0,1,2 (default: 0,1,2 and 0,1,2,3)")
    p.add_argument("--velocity", type=float, default=0.5,
                   help="shadow: also a viewer moving at this speed (c); 0: static only")
    p.add_argument("--supersample", type=int, default=2, help="shadow: samples per pixel side")
    p.add_argument("--subdivisions", type=int, default=256, help="shadow: latitude rings of the shell")
    p.add_argument("--cases", type=int, default=10_000, help="fuzz: inputs per loader")
    p.add_argument("--loaders", default=None, help="fuzz: comma-separated subset of scene,mesh,csv,web,render")
    p.set_defaults(func=run)
    return p


def _cpu():
    import os

    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"


def bench_solver(args):
    import numba

    from ..physics import solve_rays
    from ..tables.report import sample_points

    p, phi, v = sample_points(args.points, seed=1, stress_fraction=0.0)
    solve_rays(p[:100], phi[:100], v[:100], 0)  # compile
    rows = []
    for k in (0, 1, 2, 3):
        for full in (True, False):
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                solve_rays(p, phi, v, k, full=full)
                times.append(time.perf_counter() - t0)
            med = statistics.median(times)
            rows.append({"order": k, "quantities": "all" if full else "psi,gamma",
                         "rays": args.points, "seconds": med, "solves_per_s": args.points / med})
    res = {"device": _cpu(), "threads": numba.get_num_threads(), "results": rows}
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"exact solver, {args.points:,} random rays per run, median of {args.repeat}, "
          f"{res['threads']} threads on {res['device']}")
    print(f"{'order':>5} {'quantities':>11} {'seconds':>9} {'Msolves/s':>10}")
    for r in rows:
        print(f"{r['order']:>5} {r['quantities']:>11} {r['seconds']:9.3f} "
              f"{r['solves_per_s'] / 1e6:10.3f}")
    print(json.dumps(res))
    return 0


def bench_tables(args):
    from ..tables.bench import bench_tables as run_bench

    res = {"device": _cpu(), **run_bench(size=args.size, repeat=args.repeat)}
    if not args.json:
        f, r = res["fresh"], res["rebuild"]
        print(f"tables '{args.size}' (orders 0, 1): {res['rays']:,} rays, {res['megabytes']:.1f} MiB")
        print(f"{'run':>28} {'build s':>8} {'process s':>10} {'CPU s':>7}")
        for name, x in (("fresh (numba JIT included)", f), ("rebuild (numba cache warm)", r)):
            print(f"{name:>28} {x['build_seconds']:8.1f} {x['process_seconds']:10.1f} "
                  f"{x['cpu_seconds']:7.1f}")
        print(f"load {res['load_seconds'] * 1e3:.0f} ms (median of {args.repeat})")
    print(json.dumps(res))
    return 0


def run(args):
    module, function, size, _ = BENCHES[args.what]
    for name in ("width", "height"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            raise InputError(f"--{name} must be at least 1 pixel, got {getattr(args, name)}")
    if size is not None:
        args.width = args.width or size[0]
        args.height = args.height or size[1]
    if args.what == "scenes":
        args.frames = args.frames or 12
    return getattr(importlib.import_module(module), function)(args)
