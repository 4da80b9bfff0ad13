"""SIGINT / SIGTERM during the commands that write files: exit status 130 / 143, one line
`bhraster: interrupted (SIG...)` on standard error, no traceback, and no partial or temporary file
left in the output folder (nor in the table cache).

Two ways of sending the signal, both real signals handled by the real CLI:
- from outside, once the command has shown progress on standard error (video: frames written to
  ffmpeg; tables build: rays being solved);
- from inside, by a harness that runs the CLI and sends the signal to its own process in the middle
  of writing the first output file (half its bytes are in the temporary file): the worst moment,
  reached deterministically.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

SRC = str(Path(__file__).resolve().parents[1] / "src")
EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}

# Runs `bhraster ARGV...` with the signal (argv[1]) sent by the process to itself halfway through the
# first write into an atomic_open temporary file; the ray tables come from the "test" preset.
HARNESS = r"""
import contextlib, os, signal, sys
import bhraster.atomic as atomic
sig = getattr(signal, sys.argv[1])
real_open = atomic.atomic_open

class HalfThenSignal:
    def __init__(self, fh):
        self.fh = fh
    def write(self, data):
        data = bytes(data)
        if atomic.SIGNALLED or len(data) < 2:
            return self.fh.write(data)
        atomic.SIGNALLED = True
        self.fh.write(data[: len(data) // 2])
        self.fh.flush()
        print("harness: signal sent", file=sys.stderr, flush=True)
        os.kill(os.getpid(), sig)
        return self.fh.write(data[len(data) // 2:])
    def __getattr__(self, name):
        return getattr(self.fh, name)

@contextlib.contextmanager
def signalling_open(path, suffix=".tmp"):
    with real_open(path, suffix) as fh:
        yield HalfThenSignal(fh)

atomic.SIGNALLED = False
atomic.atomic_open = signalling_open
import bhraster.tables as tables
real_get = tables.get_tables
tables.get_tables = lambda orders=(0, 1), size="default", **kw: real_get(orders, "test", **kw)
from bhraster.cli.main import main
rc = main(sys.argv[2:])
print(f"harness: signalled={atomic.SIGNALLED}", file=sys.stderr)
sys.exit(rc)
"""


def _env(cache=None):
    env = dict(os.environ, PYTHONPATH=SRC, XDG_RUNTIME_DIR="/tmp")
    if cache is not None:
        env["BHRASTER_CACHE_DIR"] = str(cache)
    return env


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def _check_interrupted(rc, stderr, sig):
    lines = [ln for ln in stderr.replace("\r", "\n").splitlines() if ln.strip()]
    assert "Traceback" not in stderr, stderr
    assert rc == EXIT[sig], stderr
    mine = [ln for ln in lines if ln.startswith("bhraster:")]
    assert mine == [f"bhraster: interrupted ({sig.name})"], stderr


def _run_harness(sig, argv, cache=None):
    p = subprocess.run([sys.executable, "-c", HARNESS, sig.name, *argv], capture_output=True, text=True,
                       env=_env(cache), timeout=300)
    assert "harness: signal sent" in p.stderr, p.stderr  # the signal came while a file was half-written
    return p


def _no_temporaries(folder: Path):
    left = [f for f in _files(folder) if Path(f).name.startswith(".")]
    assert left == [], left


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_video_signal_after_frames(tmp_path, sig):
    """An external signal once frames are flowing to ffmpeg: no video, no temporary file."""
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "bhraster.cli.main", "video", "default", "--flat", "--path",
                             "orbit", "--seconds", "60", "--fps", "24", "--width", "64", "--height", "36",
                             "-o", str(out / "v.mp4")], stderr=subprocess.PIPE, stdout=subprocess.PIPE,
                            env=_env(), text=False)
    seen = b""
    try:
        while b"/1440" not in seen or not any(f.startswith(".v-") for f in _files(out)):
            chunk = proc.stderr.read1(4096)
            assert chunk, f"exited early: {seen.decode(errors='replace')}"
            seen += chunk
        assert any(f.startswith(".v-") for f in _files(out))  # the video was being written
        proc.send_signal(sig)
        _, rest = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    _check_interrupted(proc.returncode, (seen + rest).decode(errors="replace"), sig)
    assert _files(out) == []


def test_tables_build_sigint_while_solving(tmp_path):
    """SIGINT while the table build is solving rays (numba): nothing in the cache folder."""
    cache = tmp_path / "cache"
    proc = subprocess.Popen([sys.executable, "-m", "bhraster.cli.main", "tables", "build", "--size", "test"],
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, env=_env(cache))
    seen = b""
    try:
        while b"ray/s" not in seen:
            chunk = proc.stderr.read1(4096)
            assert chunk, f"exited early: {seen.decode(errors='replace')}"
            seen += chunk
        proc.send_signal(signal.SIGINT)
        _, rest = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    _check_interrupted(proc.returncode, (seen + rest).decode(errors="replace"), signal.SIGINT)
    assert not cache.exists() or _files(cache) == []


def test_tables_build_sigterm_mid_write_keeps_old_file(tmp_path, test_tables):
    """SIGTERM halfway through writing the table file (--force over a valid one): the old file stays,
    byte for byte, and no temporary file is left."""
    from bhraster.tables import table_path

    # A private cache holding a copy of the valid table: other test workers write to the shared one.
    cache = tmp_path / "cache"
    cache.mkdir()
    shared = table_path(test_tables.spec)
    (cache / shared.name).write_bytes(shared.read_bytes())
    before = {f: (cache / f).read_bytes() for f in _files(cache)}
    p = _run_harness(signal.SIGTERM, ["tables", "build", "--size", "test", "--force"], cache=cache)
    _check_interrupted(p.returncode, p.stderr, signal.SIGTERM)
    assert {f: (cache / f).read_bytes() for f in _files(cache)} == before


def test_tables_export_sigint_mid_write(tmp_path, test_tables):
    out = tmp_path / "web-tables"
    p = _run_harness(signal.SIGINT, ["tables", "export", "--size", "test", "-o", str(out)])
    _check_interrupted(p.returncode, p.stderr, signal.SIGINT)
    _no_temporaries(out)
    assert "manifest.json" not in _files(out)  # the page never sees an incomplete export


def test_export_scene_sigterm_mid_write(tmp_path):
    out = tmp_path / "scene"
    p = _run_harness(signal.SIGTERM, ["export-scene", "default", "--width", "64", "--height", "36", "-o", str(out)])
    _check_interrupted(p.returncode, p.stderr, signal.SIGTERM)
    _no_temporaries(out)
    assert "scene.json" not in _files(out)


@pytest.mark.gpu
def test_gallery_sigint_mid_png(tmp_path, test_tables, gpu_device):
    out = tmp_path / "gallery"
    p = _run_harness(signal.SIGINT, ["gallery", "--width", "64", "--height", "36", "--out", str(out)])
    _check_interrupted(p.returncode, p.stderr, signal.SIGINT)
    assert _files(out) == []  # the first PNG was being written


def test_harness_without_signal_handling_leaves_a_temporary(tmp_path):
    """Negative control: with SIGTERM at its default action (no handler) the same half-written
    export leaves its temporary file behind, so the checks above can fail."""
    out = tmp_path / "scene"
    script = HARNESS.replace("from bhraster.cli.main import main",
                             "import bhraster.cli.main as m; m.signal.signal = lambda *a: None; main = m.main")
    p = subprocess.run([sys.executable, "-c", script, "SIGTERM", "export-scene", "default", "--width", "64",
                        "--height", "36", "-o", str(out)], capture_output=True, text=True, env=_env(), timeout=300)
    assert p.returncode == -signal.SIGTERM
    assert any(Path(f).name.startswith(".") for f in _files(out))
