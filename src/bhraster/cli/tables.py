"""`bhraster tables build|report|info`: the precomputed projection tables."""

import json
import sys
import time


def _orders(text):
    return tuple(int(x) for x in text.split(",") if x.strip())


def add_parser(sub):
    p = sub.add_parser("tables", help="build, inspect and measure the projection tables")
    tsub = p.add_subparsers(dest="tables_command", required=True)
    b = tsub.add_parser("build", help="build (or rebuild) the tables into the user cache")
    b.add_argument("--size", default="default", help="table size preset: default, test")
    b.add_argument("--orders", type=_orders, default=(0, 1), help="image orders, e.g. 0,1 or 0,1,2,3")
    b.add_argument("--force", action="store_true", help="rebuild even if a valid file exists")
    b.set_defaults(func=run_build)
    r = tsub.add_parser("report", help="interpolation error against the exact solver "
                                       "(the paper's Tables 1 and 2)")
    r.add_argument("--size", default="default")
    r.add_argument("--orders", type=_orders, default=(0, 1))
    r.add_argument("--points", type=int, default=4_000_000, help="random test points (default 4M)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(func=run_report)
    i = tsub.add_parser("info", help="where the tables live, their grids and memory")
    i.add_argument("--size", default="default")
    i.add_argument("--orders", type=_orders, default=(0, 1))
    i.set_defaults(func=run_info)
    e = tsub.add_parser("export", help="write the tables in the web page's compact format")
    e.add_argument("--size", default="small", help="table size preset: small (default, ~4 MB), test, default")
    e.add_argument("--orders", type=_orders, default=(0, 1), help="image orders, e.g. 0,1")
    e.add_argument("--encoding", default="u16", choices=("u16", "f32"),
                   help="u16: 16-bit per channel over its range (default); f32: as built")
    e.add_argument("-o", "--output", required=True, help="output folder (manifest.json + one file per table)")
    e.set_defaults(func=run_export)
    return p


def run_export(args):
    from ..web.export import export_tables

    m = export_tables(args.output, size=args.size, orders=args.orders, encoding=args.encoding)
    err = ", ".join(f"order {k}: ψ {e['psi_deg_max']:.2e}°, γ {e['gamma_deg_max']:.2e}°"
                    for k, e in m["added_error"].items())
    print(f"tables {m['key']} ({m['encoding']}): {m['bytes'] / 2**20:.2f} MiB -> {args.output}; "
          f"error added by the encoding (max): {err}")
    return 0


def run_build(args):
    from ..tables import get_tables

    t0 = time.perf_counter()
    ts = get_tables(orders=args.orders, size=args.size, rebuild=args.force)
    print(f"tables {ts.spec.key()}: orders {','.join(map(str, ts.orders))}, "
          f"{ts.nbytes() / 2**20:.1f} MiB, {time.perf_counter() - t0:.1f} s -> {ts.path}")
    return 0


def run_info(args):
    from ..tables import table_path
    from ..tables.spec import preset

    spec = preset(args.size, args.orders)
    path = table_path(spec)
    print(f"file: {path} ({'present' if path.exists() else 'not built yet'})")
    for o in spec.orders:
        am = o.angle_map
        print(f"order {o.order}: psi grid {o.psi_shape} (r32float), aux grid {o.aux_shape} "
              f"(rgba32float), {o.nbytes() / 2**20:.2f} MiB, angle map c0={am.c0} c1={am.c1} "
              f"a={am.a} e={am.e}, radial map e={o.radial_e}")
    print(f"total {spec.nbytes() / 2**20:.2f} MiB")
    return 0


def run_report(args):
    from ..tables import get_tables
    from ..tables.report import report

    ts = get_tables(orders=args.orders, size=args.size)
    res = report(ts, n=args.points, seed=args.seed, progress=not args.json)
    res["size"] = args.size
    if args.json:
        json.dump(res, sys.stdout, indent=1)
        print()
        return 0
    print(f"Table accuracy vs the exact solver, {res['points']:,} random points over p, v ∈ "
          f"[1.01, 500] (log-uniform), φ ∈ [0°, 180°], 10% stress points, and "
          f"{res['photon_sphere_points']:,} each with v or p within 0.003 of 1.5; size "
          f"'{args.size}', {res['memory_mb']:.1f} MiB")
    hdr = f"{'order':>5} {'quantity':>14} {'max':>10} {'p99':>10} {'mean':>10} {'mean+3σ':>10}  unit"
    print(hdr)
    units = {"psi": "deg", "gamma": "deg", "length": "rel (abs < 1)", "time": "rel (abs < 1)",
             "magnification": "rel"}
    for k, e in res["orders"].items():
        for q in ("psi", "gamma", "length", "time", "magnification"):
            s = e[q]
            print(f"{k:>5} {q:>14} {s['max']:10.3e} {s['p99']:10.3e} {s['mean']:10.3e} "
                  f"{s['mean_3sigma']:10.3e}  {units[q]}")
        for name, label in (("photon_sphere_v", "v ≈ 1.5"), ("photon_sphere_p", "p ≈ 1.5")):
            ps = e[name]
            print(f"{'':>5} {label:>14} max ψ {ps['psi']['max']:.3e}, γ {ps['gamma']['max']:.3e} "
                  f"deg; length {ps['length']['max']:.3e}, magnification "
                  f"{ps['magnification']['max']:.3e} rel")
        print(f"{'':>5} {'ψ max beyond':>14} |P−V| > 1e-2 r: {e['psi_max_beyond_pv']:.3e}, "
              f"|r − 1.5| > 0.03: {e['psi_max_beyond_photon_sphere']:.3e}, both: "
              f"{e['psi_max_beyond_both']:.3e} deg")
        w = e["worst_psi"]
        print(f"{'':>5} {'worst ψ at':>14} p={w[1]:.6g} φ={w[2]:.6g}° v={w[3]:.6g}  "
              f"(grid ψ {tuple(e['psi_grid'])}, aux {tuple(e['aux_grid'])}, "
              f"{e['memory_mb']:.1f} MiB)")
    return 0
