"""`bhraster bench [scenes|solver|tables|soak] [--json]`: benchmarks that print a table and JSON.

`bench` alone runs the paper's Table 3 scenes (BRIEF contract); `bench solver` measures exact
solves per second, `bench tables` the table build and load times, `bench soak SCENE` memory and frame
time over many frames of a moving viewer (render/soak.py).
"""

import json
import platform
import statistics
import sys
import time



def add_parser(sub):
    p = sub.add_parser("bench", help="benchmarks (the paper's Table 3; solver; tables; soak)")
    p.add_argument("what", nargs="?", default="scenes", choices=("scenes", "solver", "tables", "soak"))
    p.add_argument("scene", nargs="?", default="default", help="soak: built-in scene name or TOML file")
    p.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    p.add_argument("--points", type=int, default=1_000_000, help="solver: rays per run")
    p.add_argument("--repeat", type=int, default=3, help="runs; medians are reported")
    p.add_argument("--size", default="default", help="tables: size preset")
    p.add_argument("--width", type=int, default=None, help="frame width (scenes: 1280, soak: 640)")
    p.add_argument("--height", type=int, default=None, help="frame height (scenes: 720, soak: 360)")
    p.add_argument("--frames", type=int, default=None,
                   help="scenes: frames per scene after warm-up (12); soak: frames in all (1000)")
    p.add_argument("--scenes", default=None, help="scenes: comma-separated subset")
    p.add_argument("--raytrace", action="store_true",
                   help="scenes: also time the reference ray tracer on each frame (slow)")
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
    import os
    import tempfile

    from ..tables import get_tables

    res = {"device": _cpu(), "size": args.size}
    with tempfile.TemporaryDirectory() as tmp:
        old = os.environ.get("BHRASTER_CACHE_DIR")
        os.environ["BHRASTER_CACHE_DIR"] = tmp
        try:
            get_tables(size="test", show_progress=False)  # compile the solver first
            t0 = time.perf_counter()
            ts = get_tables(size=args.size, show_progress=not args.json)
            res["build_seconds"] = time.perf_counter() - t0
            loads = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                get_tables(size=args.size, show_progress=False)
                loads.append(time.perf_counter() - t0)
            res["load_seconds"] = statistics.median(loads)
            res["megabytes"] = ts.nbytes() / 2**20
            res["rays"] = ts.meta.get("rays")
        finally:
            if old is None:
                os.environ.pop("BHRASTER_CACHE_DIR", None)
            else:
                os.environ["BHRASTER_CACHE_DIR"] = old
    if not args.json:
        print(f"tables '{args.size}': {res['rays']:,} rays, build {res['build_seconds']:.1f} s, "
              f"load {res['load_seconds'] * 1e3:.0f} ms (median of {args.repeat}), "
              f"{res['megabytes']:.1f} MiB")
    print(json.dumps(res))
    return 0


def bench_scenes(args):
    args.width, args.height, args.frames = args.width or 1280, args.height or 720, args.frames or 12
    try:
        from ..paper.bench import run_table3
    except ImportError:
        print("bhraster: error: the scene benchmark is not available in this build", file=sys.stderr)
        return 2
    return run_table3(args)


def run(args):
    if args.what == "soak":
        from ..render.soak import run as bench_soak

        return bench_soak(args)
    return {"solver": bench_solver, "tables": bench_tables, "scenes": bench_scenes}[args.what](args)
