"""Atomic file output: nothing half-written is ever left at the destination path.

Every file bhraster writes for the user (images, tables, exports) goes through `atomic_open`: the
data is written to a temporary file in the destination folder and renamed over the path only once
it is complete; on any error the temporary file is removed and the destination is untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_open(path, suffix: str = ".tmp"):
    """Context manager yielding a binary file object; on a clean exit the file replaces `path`
    (with the usual permissions, 0666 & ~umask), on an exception it is deleted."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=suffix, dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp creates 0600
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_atomic(path, data: bytes) -> None:
    """Write `data` to `path` atomically (see atomic_open)."""
    with atomic_open(path) as fh:
        fh.write(data)
