"""Table files: one binary file per table set in the user cache directory.

Layout: the magic line, an 8-byte little-endian header length, a JSON header (format version,
spec, array shapes and offsets, sha256 of the payload), then the float32 payload.  Files are
written to a temporary name and renamed, so a reader never sees half a file; the checksum is
verified on every load, and a corrupt or foreign file raises TableFileError with one line.
"""

import hashlib
import json
import os
import struct
from pathlib import Path

import numpy as np

from ..atomic import atomic_open
from .spec import FORMAT_VERSION

MAGIC = b"BHRASTER-TABLES\n"


class TableFileError(Exception):
    """A table file that cannot be used (missing, truncated, corrupt, foreign or outdated)."""


def cache_dir() -> Path:
    env = os.environ.get("BHRASTER_CACHE_DIR")
    if env:
        return Path(env) / "tables"
    import platformdirs

    return Path(platformdirs.user_cache_dir("bhraster")) / "tables"


def write_tables(path: Path, key: str, arrays: dict, meta: dict) -> None:
    """Atomically write named float32 arrays with a checksummed header."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    entries = []
    offset = 0
    blobs = []
    digest = hashlib.sha256()
    for name, arr in arrays.items():
        arr = np.ascontiguousarray(arr, dtype="<f4")
        raw = arr.tobytes()
        entries.append({"name": name, "shape": list(arr.shape), "offset": offset,
                        "nbytes": len(raw)})
        offset += len(raw)
        digest.update(raw)
        blobs.append(raw)
    header = json.dumps({"format": FORMAT_VERSION, "key": key, "arrays": entries,
                         "sha256": digest.hexdigest(), "meta": meta}).encode()
    with atomic_open(path) as f:
        f.write(MAGIC)
        f.write(struct.pack("<Q", len(header)))
        f.write(header)
        for raw in blobs:
            f.write(raw)


def read_tables(path: Path, key: str | None = None):
    """(arrays, meta) from a table file; TableFileError naming the problem otherwise."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TableFileError(f"cannot read table file {path}: {exc.strerror}") from None
    if not data.startswith(MAGIC):
        raise TableFileError(f"{path} is not a bhraster table file (bad magic)")
    try:
        (hlen,) = struct.unpack_from("<Q", data, len(MAGIC))
        start = len(MAGIC) + 8
        header = json.loads(data[start:start + hlen])
    except (struct.error, ValueError, UnicodeDecodeError):
        raise TableFileError(f"{path}: table header is corrupt or truncated") from None
    if header.get("format") != FORMAT_VERSION:
        raise TableFileError(f"{path}: table format {header.get('format')} is not the supported "
                             f"format {FORMAT_VERSION}")
    if key is not None and header.get("key") != key:
        raise TableFileError(f"{path}: the file holds tables {header.get('key')!r}, "
                             f"not {key!r}")
    payload = memoryview(data)[start + hlen:]
    total = sum(e["nbytes"] for e in header["arrays"])
    if len(payload) != total:
        raise TableFileError(f"{path}: table file is truncated ({len(payload)} of {total} "
                             f"payload bytes)")
    if hashlib.sha256(payload).hexdigest() != header["sha256"]:
        raise TableFileError(f"{path}: table checksum mismatch (the file is corrupt)")
    arrays = {}
    for e in header["arrays"]:
        raw = payload[e["offset"]:e["offset"] + e["nbytes"]]
        arrays[e["name"]] = np.frombuffer(raw, dtype="<f4").reshape(e["shape"])
    return arrays, header.get("meta", {})
