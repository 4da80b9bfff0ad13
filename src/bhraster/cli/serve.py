"""`bhraster serve [--port P] [--data DIR] [--tables small|test|default] [--no-build]`: the web page.

Builds web/ (npm ci / npm run build) when web/dist is missing or stale, exports the ray tables and a
scene list into DATA, then serves the page and DATA on http://127.0.0.1:P/ (built-in scenes are
exported on their first request) until interrupted.
"""

from __future__ import annotations


def add_parser(sub):
    p = sub.add_parser("serve", help="build and serve the web page on 127.0.0.1",
                       description="Build the WebGPU page (web/) if needed and serve it with the exported "
                                   "tables and scenes on 127.0.0.1.")
    p.add_argument("--port", type=int, default=8000, help="TCP port (default 8000; 0: any free port)")
    p.add_argument("--data", help="folder of the exported data (default: the user cache)")
    p.add_argument("--tables", default="small", help="table size to export: small (default), test, default")
    p.add_argument("--no-build", action="store_true", help="serve web/dist as it is")
    p.add_argument("--quiet", action="store_true", help="do not log requests")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    from pathlib import Path

    from ..errors import InputError
    from ..web.serve import build_page, default_data_dir, ensure_tables, make_server, web_root, write_index

    if not (0 <= args.port <= 65535):
        raise InputError(f"--port must be between 0 and 65535, got {args.port}")
    root = web_root()
    if not args.no_build:
        build_page(root)
    if not (root / "dist" / "index.html").is_file():
        raise InputError(f"{root / 'dist'} has no built page; run without --no-build (needs npm)")
    data = Path(args.data) if args.data else default_data_dir()
    ensure_tables(data, size=args.tables)
    write_index(data)
    server = make_server(args.port, data, root / "dist", quiet=args.quiet)
    print(f"bhraster: serving the web page on http://127.0.0.1:{server.server_address[1]}/ "
          f"(data: {data}); Ctrl-C stops", flush=True)
    try:
        server.serve_forever()
    finally:
        server.server_close()
    return 0
