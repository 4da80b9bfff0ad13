"""A store of reference traces on disk: the ray tracer's result for a scene and camera does not depend
on the rasterizer, so `bhraster compare --reference-cache DIR` and `bhraster bench compare` keep it
(docs/ground-truth.md).

Layout: DIR/<key>/centre.npz (the centre pass: every TraceResult array and its compute time) and
DIR/<key>/cov-<first>-<end>.npz (one chunk of the coverage pass's rays: their classes and compute
time), each written to a temporary file and renamed, so that a run cut short leaves only whole files
and the next run resumes after the last chunk written. key = SHA-256 of the pickled scene and camera,
the sub-samples per side, the integration steps, the chunk size, the geometry threshold and the source
text of the tracer, its kernels, its BVH and the exact solver: any change to one of them traces afresh.
Unreadable files count as missing.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickle
from dataclasses import fields
from pathlib import Path

import numpy as np

#: the source files whose text enters the key (relative to the package bhraster)
_SOURCES = ("raytrace/tracer.py", "raytrace/kernel.py", "raytrace/bvh.py", "raytrace/frames.py", "scene/camera.py",
            "physics/solver.py", "raytrace/kerr_tracer.py", "raytrace/kerr_kernel.py", "physics/kerr.py")


def default_folder() -> Path:
    """<cache>/references: BHRASTER_CACHE_DIR if set, else the user cache folder of bhraster."""
    env = os.environ.get("BHRASTER_CACHE_DIR")
    if env:
        return Path(env) / "references"
    import platformdirs

    return Path(platformdirs.user_cache_dir("bhraster")) / "references"


def reference_key(scene, camera, n: int, h: float, eta: float, chunk: int) -> str:
    """Hex SHA-256 of everything a reference trace depends on (module docstring)."""
    from .frames import T_MASK, TOL

    root = Path(__file__).resolve().parents[1]
    sha = hashlib.sha256()
    sha.update(pickle.dumps((scene, camera), protocol=4))
    sha.update(repr((int(n), float(h), float(eta), int(chunk), float(TOL), float(T_MASK))).encode())
    for rel in _SOURCES:
        sha.update((root / rel).read_bytes())
    return sha.hexdigest()


class ReferenceStore:
    """The files of one reference trace: DIR/<key>/ (module docstring)."""

    def __init__(self, folder, scene, camera, n: int, h: float, eta: float, chunk: int):
        self.path = Path(folder) / reference_key(scene, camera, n, h, eta, chunk)

    def _write(self, name: str, **arrays) -> None:
        from ..atomic import atomic_open

        self.path.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        with atomic_open(self.path / name, suffix=".npz") as fh:
            fh.write(buf.getvalue())

    def _read(self, name: str):
        try:
            with np.load(self.path / name, allow_pickle=False) as z:
                return {k: z[k] for k in z.files}
        except (OSError, ValueError, KeyError, EOFError):
            return None

    def load_centre(self):
        """The centre pass's TraceResult (coverage fields empty), or None."""
        from .tracer import TraceResult

        z = self._read("centre.npz")
        names = [f.name for f in fields(TraceResult) if f.name not in _COVERAGE_FIELDS]
        if z is None or any(k not in z for k in names):
            return None
        kw = {k: (float(z[k]) if k == "seconds" else z[k]) for k in names}
        return TraceResult(**kw)

    def save_centre(self, res) -> None:
        from .tracer import TraceResult

        self._write("centre.npz", **{f.name: np.asarray(getattr(res, f.name)) for f in fields(TraceResult)
                                     if f.name not in _COVERAGE_FIELDS})

    def load_chunk(self, i0: int, i1: int):
        """(classes (i1 − i0,) bool, compute seconds) of the coverage rays i0..i1−1, or None."""
        z = self._read(f"cov-{i0:09d}-{i1:09d}.npz")
        if z is None or "geometry" not in z or len(z["geometry"]) != i1 - i0:
            return None
        return z["geometry"].astype(bool), float(z["seconds"])

    def save_chunk(self, i0: int, i1: int, geometry, seconds: float) -> None:
        self._write(f"cov-{i0:09d}-{i1:09d}.npz", geometry=np.asarray(geometry, bool), seconds=np.float64(seconds))


#: TraceResult fields the coverage pass fills (not part of centre.npz)
_COVERAGE_FIELDS = ("coverage", "subsamples", "refined", "coverage_seconds", "coverage_rays", "reused")
