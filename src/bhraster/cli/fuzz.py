"""Fuzzed input for the loaders: `bhraster bench fuzz [--cases N] [--json]` and tests/test_fuzz.py.

Each loader is fed valid seed inputs mutated byte- and token-wise (and, for scene files, whole random
TOML documents built from the schema's keys); the contract checked on every case:

- `scene`  TOML scene files through bhraster.scene.toml.load_scene;
- `mesh`   OBJ / PLY / STL (text and binary) / glTF / GLB / Draco GLB bytes through a [[mesh]] table;
- `csv`    standard input of `bhraster solve` through the command itself (in process);
- `web`    the web page's own scene and table loaders (web/src/scene.ts, tables.ts), bundled with
           esbuild and run under node (bhraster.cli.fuzz_web).

An input either loads, giving objects whose positions are finite in float32 and whose primitives
index existing vertices (`ok`), or is refused with a one-line message (`error`: InputError, exit
status 2 with one line and no output for `solve`, a thrown Error for the page). Anything else is a
`failure`: another exception (a traceback), a library warning or print reaching the terminal, a
multi-line message, output next to an error. The mutation engine is one function (`apply_ops`)
driven either by a seeded numpy generator (the bench) or by hypothesis (the tests).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import sys
import tempfile
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, InputWarning

LOADERS = ("scene", "mesh", "csv", "web")

# -- mutations -----------------------------------------------------------------------------------------

OPS = ("flip", "byte", "delete", "duplicate", "insert", "truncate", "number", "splice")
TOKENS = (b"nan", b"inf", b"-inf", b"-1e400", b"1e39", b"1e30", b"0", b"-1", b"999999999", b"4294967296",
          b"\x00", b"\xff", b"\n", b"\r\n", b",", b"=", b"[", b"]", b"[[", b"]]", b"{", b"}", b'"', b"'",
          b"#", b"true", b"[[mesh]]\n", b"[[points]]\n", b"[[lines]]\n", b"[camera]\n", b"file = \"m.obj\"\n",
          b"positions = [[5.0, 0.0, 0.0]]\n", b"segments = [[0, 9]]\n", b"f 1 2 999\n", b"v 1e39 0 0\n",
          b"element vertex 99999999\n", b"facet normal", b"\"count\":99999999", b"\"bufferView\":7",
          b"p,phi_deg,v,order\n", b"\xc3\x28", b"1.01", b"500.0000001", b"180.0001", b"-0.0", b"1e-320")
NUMBERS = (b"nan", b"inf", b"-inf", b"1e30", b"1e39", b"-1e39", b"0", b"-0.0", b"1.0099", b"1.01", b"500",
           b"500.0001", b"1e-300", b"-1", b"9223372036854775808", b"x", b"", b"1e400", b"3", b"-7")
_NUMBER_RE = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def apply_ops(data: bytes, ops, splice_with: bytes = b"") -> bytes:
    """Apply mutation ops to data. Each op is (name, position, payload): name one of OPS, position an
    int reduced modulo the length, payload bytes (a token, a replacement or a length in its first
    byte). Deterministic, so hypothesis can shrink a failing case."""
    b = bytearray(data)
    for name, pos, payload in ops:
        n = len(b)
        i = pos % (n + 1)
        k = 1 + (payload[0] if payload else 7) % 64
        if name == "flip" and n:
            b[i % n] ^= 1 << (pos // 7 % 8)
        elif name == "byte" and n:
            b[i % n] = payload[0] if payload else 0
        elif name == "delete":
            del b[i:i + k]
        elif name == "duplicate":
            b[i:i] = b[i:i + k]
        elif name == "insert":
            b[i:i] = payload
        elif name == "truncate":
            del b[i:]
        elif name == "number":
            nums = list(_NUMBER_RE.finditer(bytes(b)))
            if nums:
                m = nums[pos % len(nums)]
                b[m.start():m.end()] = NUMBERS[(payload[0] if payload else 0) % len(NUMBERS)]
        elif name == "splice" and splice_with:
            j = pos % (len(splice_with) + 1)
            b[i:] = splice_with[j:]
    return bytes(b)


def random_ops(rng: np.random.Generator, max_ops: int = 4) -> list:
    """1..max_ops random mutation ops (apply_ops' format) from the generator."""
    ops = []
    for _ in range(min(max_ops, int(rng.geometric(0.5)))):
        name = OPS[int(rng.integers(len(OPS)))] if rng.random() < 0.7 else "number"
        if name == "insert":
            payload = TOKENS[int(rng.integers(len(TOKENS)))] if rng.random() < 0.8 else \
                rng.bytes(int(rng.integers(1, 9)))
        else:
            payload = rng.bytes(1)
        ops.append((name, int(rng.integers(0, 1 << 20)), payload))
    return ops


# -- seeds ---------------------------------------------------------------------------------------------

SCENE_SEED = b"""[camera]
position = [30.0, 0.0, 0.0]
look_at  = [0.0, 0.0, 0.0]
up       = [0.0, 0.0, 1.0]
fov_deg  = 60.0
width    = 64
height   = 36

[render]
orders = [0, 1]
subdivision_px = 1.0
background = [0.0, 0.0, 0.0]
magnification = true

[[points]]
positions = [[5.0, 3.0, 1.0], [-40.0, 10.0, 2.0]]
temperature = 6500.0
size_px = 3.0

[[lines]]
positions = [[5.0, -5.0, 0.0], [5.0, 5.0, 0.0]]
segments  = [[0, 1]]
temperature = 6500.0
width_px = 1.0

[[mesh]]
file = "m.obj"
translate = [5.0, 0.0, 0.0]
scale = 1.0
texture = "t.png"
temperature = 6500.0
emissive = false
"""

SCENE_SEED_EXTRA = b"""[camera]
position = [12.0, 1.0, 2.0]
velocity = [0.0, 0.3, 0.0]
time = 5.0
[render]
orders = [0, 1, 2]
exposure = 2.0
[[mesh]]
shape = "sphere"
subdivisions = 8
translate = [-6.0, 2.0, 0.0]
color = [1.0, 0.5, 0.2]
motion = { kind = "orbit" }
[[points]]
positions = [[8.0, 0.0, 0.0], [0.0, 8.0, 0.0], [0.0, 0.0, 8.0]]
temperature = [3000.0, 6500.0, 12000.0]
brightness = [1.0, 2.0, 0.5]
motion = { kind = "linear", velocity = [0.0, 0.0, 0.1] }
[[lines]]
positions = [[-5.0, -5.0, 1.0], [-5.0, 5.0, 1.0], [5.0, 5.0, 1.0]]
segments = [[0, 1], [1, 2]]
motion = { kind = "keyframes", times = [0.0, 10.0], translations = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]] }
[[lights]]
direction = [-1.0, 0.0, -1.0]
intensity = 0.8
"""

CSV_SEED = (b"p,phi_deg,v,order\n5.0,90.0,30.0,0\n1.5,10.0,2.0,1\n400,179.9,1.02,2\n"
            b"2.5,0.0,2.5,3\n1.01,45,500,0\n")


def _small_mesh():
    import trimesh

    m = trimesh.creation.icosphere(subdivisions=1)
    uv = np.stack([0.5 + 0.5 * m.vertices[:, 0], 0.5 + 0.5 * m.vertices[:, 1]], axis=1)
    from PIL import Image

    tex = Image.fromarray(np.full((4, 4, 3), 200, np.uint8))
    m.visual = trimesh.visual.TextureVisuals(uv=uv, image=tex)
    return m


def mesh_seeds() -> dict[str, bytes]:
    """{suffix: file bytes} of a 42-vertex textured icosphere in every supported format."""
    import trimesh

    m = _small_mesh()
    plain = trimesh.Trimesh(m.vertices, m.faces, process=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        seeds = {
            "obj": m.export(file_type="obj"),
            "ply": plain.export(file_type="ply", encoding="ascii"),
            "ply-bin": plain.export(file_type="ply", encoding="binary"),
            "stl": plain.export(file_type="stl_ascii"),
            "stl-bin": plain.export(file_type="stl"),
            "glb": m.export(file_type="glb"),
            "glb-draco": m.export(file_type="glb", extension_draco=True),
            "gltf": trimesh.exchange.gltf.export_gltf(m, embed_buffers=True)["model.gltf"],
        }
    return {k: (v.encode() if isinstance(v, str) else bytes(v)) for k, v in seeds.items()}


def _suffix(kind: str) -> str:
    return kind.split("-")[0]


# -- random TOML documents from the schema ---------------------------------------------------------------

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


def _random_value(rng: np.random.Generator, depth: int = 0):
    r = rng.random()
    if r < 0.3:
        return float(rng.choice([5.0, -40.0, 1.0, 0.0, 1e30, 1e39, math.nan, math.inf, -1.0, 500.5, 1.005,
                                 6500.0, 0.05]))
    if r < 0.4:
        return int(rng.choice([0, 1, 2, 3, -1, 7, 64, 36, 2**40, 100000]))
    if r < 0.45:
        return bool(rng.random() < 0.5)
    if r < 0.55:
        return str(rng.choice(["m.obj", "t.png", "sphere", "orbit", "fall", "linear", "keyframes", "rotation",
                               "static", "", "nope.obj", "../m.obj"]))
    if r < 0.65 and depth < 2:
        return {str(rng.choice(["kind", "omega", "velocity", "times", "translations", "from_radius"])):
                _random_value(rng, depth + 1) for _ in range(int(rng.integers(0, 3)))}
    if depth >= 3:
        return float(rng.normal() * 10)
    n = int(rng.choice([0, 1, 2, 3, 3, 3, 4]))
    if rng.random() < 0.5:  # a list of 3-vectors (positions)
        return [[float(x) for x in rng.normal(0, 20, 3)] for _ in range(n)]
    return [_random_value(rng, depth + 1) for _ in range(n)]


def random_scene(rng: np.random.Generator) -> bytes:
    """A random TOML scene document: the schema's sections and keys (and a few strangers) with values
    of every TOML type, right and wrong."""
    from ..scene.toml import _KEYS

    lines = []
    for section in ("camera", "render", "spacetime"):
        if rng.random() < (0.3 if section == "spacetime" else 0.8):
            lines.append(f"[{section}]")
            keys = sorted(_KEYS[section])
            for key in rng.choice(keys, size=int(rng.integers(0, min(4, len(keys)) + 1)), replace=False):
                lines.append(f"{key} = {_toml_value(_random_value(rng))}")
    for _ in range(int(rng.integers(0, 4))):
        section = str(rng.choice(["points", "lines", "mesh", "lights", "stars"]))
        lines.append(f"[[{section}]]")
        keys = sorted(_KEYS.get(section, {"x"}))
        for key in rng.choice(keys, size=int(rng.integers(0, min(5, len(keys)) + 1)), replace=False):
            lines.append(f"{key} = {_toml_value(_random_value(rng))}")
    return ("\n".join(lines) + "\n").encode()


# -- checking one case -----------------------------------------------------------------------------------

def _show(data: bytes) -> str:
    """The input of a failing case, whole up to 3000 bytes."""
    return repr(data[:3000]) + (f" ... ({len(data)} bytes)" if len(data) > 3000 else "")


class FuzzFailure(AssertionError):
    """A case that broke the contract; the message says how and shows the input."""


@dataclass
class Outcome:
    kind: str              # "ok" or "error"
    message: str = ""      # the one-line error, or the warnings joined by " | "
    scene: object = None   # the loaded Scene (scene and mesh loaders)


@contextlib.contextmanager
def _quiet_guard(what: str, data: bytes):
    """Run a loader with standard output/error and Python warnings captured; raise FuzzFailure if a
    library warning or any print reached them. Yields the list of InputWarning messages."""
    out, err = io.StringIO(), io.StringIO()
    mine: list[str] = []
    with warnings.catch_warnings(record=True) as rec, contextlib.redirect_stdout(out), \
            contextlib.redirect_stderr(err):
        warnings.simplefilter("always")
        yield mine
    leaked = [f"{w.category.__name__}: {w.message} ({w.filename}:{w.lineno})" for w in rec
              if not issubclass(w.category, InputWarning)]
    mine.extend(str(w.message) for w in rec if issubclass(w.category, InputWarning))
    bad = [m for m in mine if "\n" in m]
    if leaked or out.getvalue() or err.getvalue() or bad:
        raise FuzzFailure(f"{what}: output reached the terminal: {leaked or bad or [out.getvalue() + err.getvalue()]}"
                          f"\ninput: {_show(data)}")


def _check_scene_objects(scene, what: str, data: bytes):
    for o in scene.objects:
        p = np.asarray(o.geometry.positions)
        if p.ndim != 2 or p.shape[1] != 3 or not np.all(np.isfinite(p.astype(np.float32))):
            raise FuzzFailure(f"{what}: loaded an object with unusable positions\ninput: {_show(data)}")
        prims = o.geometry.indices
        if prims is not None and len(prims) and (prims.min() < 0 or prims.max() >= len(p)):
            raise FuzzFailure(f"{what}: loaded primitives indexing missing vertices\ninput: {_show(data)}")


def _one_line_error(exc: InputError, what: str, data: bytes) -> Outcome:
    msg = str(exc)
    if not msg.strip() or "\n" in msg:
        raise FuzzFailure(f"{what}: error message is not one line: {msg!r}\ninput: {_show(data)}")
    return Outcome("error", msg)


def _unexpected(what: str, data: bytes) -> FuzzFailure:
    return FuzzFailure(f"{what}: {traceback.format_exc(limit=-3)}\ninput: {_show(data)}")


class Workdir:
    """A temporary folder holding the files a fuzzed scene refers to (m.obj, t.png)."""

    def __init__(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="bhraster-fuzz-")
        self.path = Path(self._tmp.name)
        seeds = mesh_seeds()
        (self.path / "m.obj").write_bytes(seeds["obj"])
        from PIL import Image

        Image.fromarray(np.full((8, 8, 3), 120, np.uint8)).save(self.path / "t.png")

    def close(self):
        self._tmp.cleanup()


def check_scene(data: bytes, work: Workdir) -> Outcome:
    """Load scene-file bytes; Outcome, or FuzzFailure if the contract is broken."""
    from ..scene.toml import load_scene

    path = work.path / "s.toml"
    path.write_bytes(data)
    try:
        with _quiet_guard("scene", data) as notes:
            try:
                scene, camera = load_scene(path)
            except InputError as e:
                return _one_line_error(e, "scene", data)
    except FuzzFailure:
        raise
    except Exception:
        raise _unexpected("scene", data) from None
    _check_scene_objects(scene, "scene", data)
    return Outcome("ok", " | ".join(notes), scene)


def check_mesh(data: bytes, kind: str, work: Workdir) -> Outcome:
    """Load mesh-file bytes of a format (a mesh_seeds key) through a [[mesh]] table."""
    from ..scene.toml import scene_from_dict

    name = f"f.{_suffix(kind)}"
    (work.path / name).write_bytes(data)
    try:
        with _quiet_guard(f"mesh {kind}", data) as notes:
            try:
                scene, _ = scene_from_dict({"mesh": [{"file": name, "translate": [5.0, 0.0, 0.0]}]}, work.path,
                                           "fuzz.toml")
            except InputError as e:
                return _one_line_error(e, f"mesh {kind}", data)
    except FuzzFailure:
        raise
    except Exception:
        raise _unexpected(f"mesh {kind}", data) from None
    _check_scene_objects(scene, f"mesh {kind}", data)
    return Outcome("ok", " | ".join(notes), scene)


def check_csv(data: bytes) -> Outcome:
    """Run `bhraster solve` in process on data as standard input: exit 0 with one output row per input
    row, or exit 2 with one line naming a row and nothing on standard output."""
    from .main import main
    from .solve import OUT_HEADER

    stdin = io.TextIOWrapper(io.BytesIO(data), encoding="utf-8", newline="")
    out, err = io.StringIO(), io.StringIO()
    saved = sys.stdin
    try:
        sys.stdin = stdin
        with warnings.catch_warnings(record=True) as rec, contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(err):
            warnings.simplefilter("always")
            rc = main(["solve"])
    except BaseException:
        raise _unexpected("csv", data) from None
    finally:
        sys.stdin = saved
    lines = err.getvalue().splitlines()
    if rec:
        raise FuzzFailure(f"csv: warnings reached the terminal: {[str(w.message) for w in rec]}\ninput: {_show(data)}")
    if rc == 2:
        if out.getvalue() or len(lines) != 1 or not lines[0].startswith("bhraster: error: row "):
            raise FuzzFailure(f"csv: exit 2 but stderr {err.getvalue()!r}, stdout {out.getvalue()[:200]!r}"
                              f"\ninput: {_show(data)}")
        return Outcome("error", lines[0])
    if rc != 0 or lines:
        raise FuzzFailure(f"csv: exit {rc}, stderr {err.getvalue()!r}\ninput: {_show(data)}")
    import csv as _csv

    rows = list(_csv.reader(io.StringIO(out.getvalue())))
    text = data.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n")
    n_in = sum(1 for r in _csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)) - 1
    if not rows or rows[0] != OUT_HEADER or len(rows) - 1 != n_in or any(len(r) != len(OUT_HEADER) for r in rows):
        raise FuzzFailure(f"csv: exit 0 but output has {len(rows) - 1} rows for {n_in}\ninput: {_show(data)}")
    return Outcome("ok")


# -- runs ------------------------------------------------------------------------------------------------

@dataclass
class Tally:
    loader: str
    cases: int = 0
    ok: int = 0
    errors: int = 0
    failures: list = field(default_factory=list)
    seconds: float = 0.0
    kinds: dict = field(default_factory=dict)

    def add(self, outcome: Outcome | None, failure: str | None = None):
        self.cases += 1
        if failure is not None:
            self.failures.append(failure)
        elif outcome.kind == "ok":
            self.ok += 1
        else:
            self.errors += 1

    def as_dict(self) -> dict:
        return {"loader": self.loader, "cases": self.cases, "ok": self.ok, "errors": self.errors,
                "failures": len(self.failures), "seconds": round(self.seconds, 2),
                "first_failures": [f[:3000] for f in self.failures[:3]], **self.kinds}


def scene_case(rng: np.random.Generator) -> bytes:
    """One fuzzed scene file: a random schema document (1 in 4) or a mutated seed."""
    if rng.random() < 0.25:
        return random_scene(rng)
    seed = SCENE_SEED if rng.random() < 0.6 else SCENE_SEED_EXTRA
    return apply_ops(seed, random_ops(rng), splice_with=SCENE_SEED_EXTRA)


def run_loader(loader: str, cases: int, seed: int = 0, work: Workdir | None = None, progress=None) -> Tally:
    """Run `cases` fuzzed inputs through one loader (LOADERS); returns the tally."""
    rng = np.random.default_rng([seed, LOADERS.index(loader)])
    tally = Tally(loader)
    t0 = time.perf_counter()
    own = work is None
    work = work or Workdir()
    try:
        if loader == "web":
            from .fuzz_web import run_web

            run_web(cases, rng, tally, progress)
            return tally
        seeds = mesh_seeds() if loader == "mesh" else None
        for i in range(cases):
            if loader == "scene":
                data = scene_case(rng)
            elif loader == "mesh":
                kind = sorted(seeds)[i % len(seeds)]
                other = seeds[sorted(seeds)[int(rng.integers(len(seeds)))]]
                data = apply_ops(seeds[kind], random_ops(rng), splice_with=other)
                tally.kinds.setdefault(f"cases_{kind}", 0)
                tally.kinds[f"cases_{kind}"] += 1
            else:
                data = apply_ops(CSV_SEED, random_ops(rng))
            try:
                if loader == "scene":
                    outcome = check_scene(data, work)
                elif loader == "mesh":
                    outcome = check_mesh(data, kind, work)
                else:
                    outcome = check_csv(data)
                tally.add(outcome)
            except FuzzFailure as f:
                tally.add(None, str(f))
            if progress:
                progress(1)
    finally:
        tally.seconds = time.perf_counter() - t0
        if own:
            work.close()
    return tally


def render_sample(count: int, seed: int = 0, size=(64, 36)) -> Tally:
    """`bhraster render` (in process, --flat, tiny size) of fuzzed scene files: each ends with a PNG
    and exit 0, or exit 2, one line and no file (not even a temporary one) in the output folder."""
    from .main import main

    rng = np.random.default_rng([seed, 99])
    tally = Tally("render")
    t0 = time.perf_counter()
    work = Workdir()
    try:
        done = 0
        while done < count:
            data = scene_case(rng)
            (work.path / "s.toml").write_bytes(data)
            out_dir = work.path / "out"
            out_dir.mkdir(exist_ok=True)
            err = io.StringIO()
            with warnings.catch_warnings(record=True), contextlib.redirect_stderr(err), \
                    contextlib.redirect_stdout(io.StringIO()):
                warnings.simplefilter("always")
                try:
                    rc = main(["render", str(work.path / "s.toml"), "-o", str(out_dir / "o.png"), "--flat",
                               "--width", str(size[0]), "--height", str(size[1])])
                except BaseException:
                    tally.add(None, _unexpected("render", data).args[0])
                    done += 1
                    continue
            files = sorted(p.name for p in out_dir.iterdir())
            lines = [ln for ln in err.getvalue().splitlines() if not ln.startswith("bhraster: warning: ")]
            if rc == 0 and files == ["o.png"]:
                tally.add(Outcome("ok"))
            elif rc == 2 and files == [] and len(lines) == 1 and lines[0].startswith("bhraster: error: "):
                tally.add(Outcome("error", lines[0]))
            else:
                tally.add(None, f"render: exit {rc}, files {files}, stderr {err.getvalue()!r}\ninput: {_show(data)}")
            for p in out_dir.iterdir():
                p.unlink()
            done += 1
    finally:
        tally.seconds = time.perf_counter() - t0
        work.close()
    return tally


def bench_fuzz(args) -> int:
    """`bhraster bench fuzz`: --cases inputs per loader (default 10000), a table and one JSON object;
    exit status 1 if any case broke the contract."""
    from tqdm import tqdm

    cases = int(getattr(args, "cases", 10_000))
    if cases < 1:
        raise InputError(f"--cases must be at least 1, got {cases}")
    loaders = [s.strip() for s in args.loaders.split(",")] if getattr(args, "loaders", None) else list(LOADERS)
    unknown = [x for x in loaders if x not in LOADERS + ("render",)]
    if unknown:
        raise InputError(f"unknown fuzz loaders {', '.join(unknown)} (known: {', '.join(LOADERS)}, render)")
    skipped = {}
    if not getattr(args, "loaders", None):  # all of them: the page's only where node can run it
        from .fuzz_web import available

        why = available()
        if why:
            skipped["web"] = why
            loaders.remove("web")
            print(f"bhraster: web loaders skipped: {why}", file=sys.stderr)
    tallies = []
    for loader in loaders:
        with tqdm(total=cases, desc=f"fuzz {loader}", unit="case", file=sys.stderr, disable=args.json) as bar:
            if loader == "render":
                t = render_sample(cases)
            else:
                t = run_loader(loader, cases, progress=bar.update)
        tallies.append(t)
    res = {"cases_per_loader": cases, "loaders": [t.as_dict() for t in tallies],
           "failures": sum(len(t.failures) for t in tallies), "skipped": skipped}
    if not args.json:
        print(f"{'loader':>8} {'cases':>7} {'ok':>7} {'errors':>7} {'failures':>8} {'seconds':>8}")
        for t in tallies:
            print(f"{t.loader:>8} {t.cases:>7} {t.ok:>7} {t.errors:>7} {len(t.failures):>8} {t.seconds:8.1f}")
        for t in tallies:
            for f in t.failures[:3]:
                print(f"--- {t.loader} failure:\n{f[:1500]}")
    print(json.dumps(res))
    return 1 if res["failures"] else 0
