"""SIGINT and SIGTERM as exceptions that always stop a command, with cleanups run.

SIGINT raises KeyboardInterrupt and SIGTERM raises `Terminated` in the main thread, wherever it is. When
that happens inside a weakref callback or a `__del__`, Python cannot propagate the exception: it reports
it as "unraisable" (a multi-line message on standard error) and carries on. `install()` replaces that
report with a note of the signal, and the loops that make files (video frames, gallery scenes, table
chunks) call `check()`, which raises the noted exception there, so the command still stops with one line.
"""

from __future__ import annotations

import signal
import sys

_pending: list[BaseException] = []
_default_hook = sys.unraisablehook


class Terminated(BaseException):
    """Raised in the main thread by SIGTERM (like KeyboardInterrupt for SIGINT), so that cleanups run."""


def _raise_terminated(signum, frame):
    raise Terminated(signum)


def _unraisable(info):
    if isinstance(info.exc_value, (KeyboardInterrupt, Terminated)):
        _pending.append(info.exc_value)  # swallowed by a callback: raised again at the next check()
        return
    _default_hook(info)


def install() -> None:
    """SIGTERM -> Terminated (unless a handler is set already), swallowed interrupts kept for check()."""
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _raise_terminated)
    sys.unraisablehook = _unraisable


def check() -> None:
    """Raise the interrupt that a callback swallowed since the last check, if any."""
    if _pending:
        raise _pending.pop(0)
