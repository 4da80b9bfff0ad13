"""Build and serve the web page on 127.0.0.1 (`bhraster serve`).

    root = web_root()                       # the TypeScript project (web/ of the repository)
    build_page(root)                        # npm ci (if needed) + npm run build, if dist/ is stale
    server = make_server(port, data_dir)    # http.server: web/dist at /, the exported data at /data/
    server.serve_forever()

Data (DATA = data_dir): DATA/tables/ (bhraster tables export, written when missing or outdated) and
DATA/scenes/NAME/ (bhraster export-scene, written on the first request for a built-in scene NAME),
DATA/scenes/index.json (the built-in names, for the page's scene menu).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import threading
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from ..errors import InputError

#: Files whose change makes web/dist stale: the page's sources and the project's shaders.
_SOURCES = ("index.html", "package.json", "package-lock.json", "vite.config.ts", "tsconfig.json", "src")


def web_root() -> Path:
    """web/ of the repository checkout this package runs from (src layout)."""
    root = Path(__file__).resolve().parents[3] / "web"
    if not (root / "package.json").is_file():
        raise InputError("the web page's sources (web/package.json) are not part of this installation; "
                         "run bhraster serve from a checkout of the repository (pip install -e .)")
    return root


def _newest(paths) -> float:
    t = 0.0
    for p in paths:
        if p.is_dir():
            for q in p.rglob("*"):
                if q.is_file():
                    t = max(t, q.stat().st_mtime)
        elif p.exists():
            t = max(t, p.stat().st_mtime)
    return t


def dist_stale(root: Path) -> bool:
    """True when web/dist/index.html is missing or older than a page source or a .wgsl file."""
    index = root / "dist" / "index.html"
    if not index.is_file():
        return True
    shaders = list((root.parent / "src" / "bhraster").rglob("*.wgsl"))
    return _newest([root / s for s in _SOURCES] + shaders) > index.stat().st_mtime


def build_page(root: Path, log=print, force: bool = False, modules: bool = False) -> bool:
    """npm ci (when node_modules is missing or older than package-lock.json, and needed: for a build,
    or always with `modules`, e.g. for the tests' playwright-core) and npm run build (when dist/ is
    stale or force); returns True if it built. InputError without npm or when a step fails."""
    build = force or dist_stale(root)
    marker = root / "node_modules" / ".package-lock.json"
    stale_modules = not marker.is_file() or marker.stat().st_mtime < (root / "package-lock.json").stat().st_mtime
    steps = []
    if stale_modules and (build or modules):
        steps.append(["ci", "--no-audit", "--no-fund"])
    if build:
        steps.append(["run", "build"])
    if not steps:
        return False
    npm = shutil.which("npm")
    if npm is None:
        raise InputError("npm is not installed; install Node.js 20.19 or newer (e.g. apt-get install nodejs npm)")
    steps = [[npm, *s] for s in steps]
    for cmd in steps:
        log(f"bhraster: {' '.join(cmd[1:])} in {root}")
        res = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
        if res.returncode != 0:
            last = (res.stderr.strip() or res.stdout.strip()).splitlines()
            raise InputError(f"npm {cmd[1]} failed in {root}: {last[-1] if last else 'exit ' + str(res.returncode)}")
    return build


def default_data_dir() -> Path:
    env = os.environ.get("BHRASTER_CACHE_DIR")
    if env:
        return Path(env) / "web"
    import platformdirs

    return Path(platformdirs.user_cache_dir("bhraster")) / "web"


def ensure_tables(data_dir: Path, size: str = "small", log=print) -> None:
    """DATA/tables/: exported unless present for the current tables of this size."""
    from ..tables.spec import preset
    from .export import export_tables

    out = data_dir / "tables"
    key = preset(size, (0, 1)).key()
    try:
        if json.loads((out / "manifest.json").read_text()).get("key") == key:
            return
    except (OSError, ValueError):
        pass
    log(f"bhraster: exporting the '{size}' ray tables to {out} (built first if needed)")
    export_tables(out, size=size, orders=(0, 1))


_lock = threading.Lock()


def page_scenes() -> list[str]:
    """The built-in scenes the page lists and draws: all but the spinning holes' (family "kerr"), as its
    projection is the non-spinning hole's."""
    from ..scene.builtin import BUILTIN, SCENES

    return [n for n in BUILTIN if SCENES[n].family != "kerr"]


def ensure_scene(data_dir: Path, name: str) -> bool:
    """DATA/scenes/NAME/ of a built-in scene, exported on first use; False for a name the page does not
    draw (page_scenes)."""
    from ..scene.builtin import BUILTIN
    from .export import export_scene

    if name not in page_scenes():
        return False
    out = data_dir / "scenes" / name
    with _lock:
        if not (out / "scene.json").is_file():
            scene, camera = BUILTIN[name]()
            export_scene(scene, camera, out, name=name)
    return True


def write_index(data_dir: Path) -> None:
    from ..atomic import write_atomic

    (data_dir / "scenes").mkdir(parents=True, exist_ok=True)
    write_atomic(data_dir / "scenes" / "index.json", json.dumps({"scenes": page_scenes()}).encode())


class _Handler(SimpleHTTPRequestHandler):
    """web/dist at /, DATA at /data/ (built-in scenes exported on their first request)."""

    extensions_map = {**SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript",
                      ".json": "application/json", ".glb": "model/gltf-binary", ".wasm": "application/wasm"}

    def __init__(self, *args, dist: Path, data: Path, quiet: bool, **kw):
        self.dist, self.data, self.quiet = dist, data, quiet
        super().__init__(*args, directory=str(dist), **kw)

    def translate_path(self, path):
        clean = path.split("?", 1)[0].split("#", 1)[0]
        if clean.startswith("/data/"):
            parts = [p for p in clean[len("/data/"):].split("/") if p not in ("", ".", "..")]
            if len(parts) >= 3 and parts[0] == "scenes":
                try:
                    ensure_scene(self.data, parts[1])
                except InputError as exc:
                    self.log_message("cannot export scene %s: %s", parts[1], exc)
            return str(self.data.joinpath(*parts)) if parts else str(self.data)
        return super().translate_path(path)

    def end_headers(self):
        self.send_header("Cache-Control", "no-cache")  # revalidate (Last-Modified): fetched once, then 304
        super().end_headers()

    def log_message(self, fmt, *args):
        if not self.quiet:
            super().log_message(fmt, *args)


def make_server(port: int, data_dir: Path, dist: Path, quiet: bool = False) -> ThreadingHTTPServer:
    """An HTTP server on 127.0.0.1:port (0: any free port; server.server_address[1] tells which)."""
    handler = partial(_Handler, dist=dist, data=data_dir, quiet=quiet)
    try:
        return ThreadingHTTPServer(("127.0.0.1", port), handler)
    except OSError as exc:
        raise InputError(f"cannot listen on 127.0.0.1:{port}: {exc.strerror or exc}") from None
