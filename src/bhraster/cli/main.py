"""The `bhraster` command: one entry point, one module per subcommand."""

import argparse
import os
import sys

from ..errors import InputError

_SUBCOMMANDS = ("render", "solve", "tables", "bench", "gallery", "video", "raytrace", "compare",
               "export-scene", "serve", "view", "docs")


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
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"bhraster: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bhraster: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
