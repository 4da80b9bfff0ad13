"""The `bhraster` command: one entry point, one module per subcommand.

Exit status: 0 success, 2 bad input (one line `bhraster: error: ...` on standard error), 1 a machine
problem (no GPU), 130 after SIGINT and 143 after SIGTERM (one line `bhraster: interrupted (SIG...)`).
A signal unwinds the program like an exception, so every output file being written (always under a
temporary name, see bhraster.atomic) is removed and no partial file is left behind.
"""

import argparse
import os
import signal
import sys
import threading

from .. import interrupt
from ..errors import InputError, InputWarning
from ..interrupt import Terminated

_SUBCOMMANDS = ("render", "solve", "tables", "bench", "gallery", "video", "raytrace", "compare",
               "export-scene", "serve", "view", "docs")




def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Every Python warning as one line on standard error: `bhraster: warning: ...`; a library's own
    warning (numpy, trimesh, ...) carries its category, never a source line or a file path."""
    text = str(message).strip().splitlines()
    text = text[0] if text else category.__name__
    if not issubclass(category, InputWarning):
        text = f"{category.__name__}: {text}"
    _final_line(f"bhraster: warning: {text}")


class _LineTrackingStream:
    """Standard error, remembering whether the last character written ended a line (a progress bar
    leaves the cursor after a carriage return), so that a final message starts on a line of its own."""

    def __init__(self, stream):
        self._stream = stream
        self.at_line_start = True

    def write(self, text):
        if text:
            self.at_line_start = text.endswith("\n")
        return self._stream.write(text)

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _final_line(text: str) -> None:
    """Print `text` on standard error as one line, after ending a progress bar's line if needed."""
    err = sys.stderr
    if not getattr(err, "at_line_start", True):
        err.write("\n")
    print(text, file=err)


def build_parser() -> argparse.ArgumentParser:
    import importlib

    parser = argparse.ArgumentParser(
        prog="bhraster",
        description="Rasterize ordinary 3D scenes as seen near a Schwarzschild black hole.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in _SUBCOMMANDS:
        importlib.import_module(f"{__package__}.{name.replace('-', '_')}").add_parser(sub)
    return parser


def main(argv=None) -> int:
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")  # silences a harmless EGL probe warning
    import warnings

    saved = sys.stderr, warnings.showwarning, sys.unraisablehook
    sys.stderr, warnings.showwarning = _LineTrackingStream(sys.stderr), _show_warning
    if threading.current_thread() is threading.main_thread():
        interrupt.install()
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except InputError as exc:
        _final_line(f"bhraster: error: {exc}")
        return 2
    except KeyboardInterrupt:
        _final_line("bhraster: interrupted (SIGINT)")
        return 128 + signal.SIGINT
    except Terminated:
        _final_line("bhraster: interrupted (SIGTERM)")
        return 128 + signal.SIGTERM
    finally:
        sys.stderr, warnings.showwarning, sys.unraisablehook = saved


if __name__ == "__main__":
    sys.exit(main())
