"""Command line: ``python -m workbench <command> ...``.

Each command lives in ``workbench/commands/<name>.py`` and exposes
``add_parser(subparsers)`` and ``main(args) -> int``. Bad input (ConfigError) is printed
as one clear message and exits with status 2, never as a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .model import ConfigError

COMMANDS = ["simulate", "validate", "elasticity", "stitch-calibrate", "run", "store", "report"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m workbench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        importlib.import_module(f"workbench.commands.{name.replace('-', '_')}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: finished runs are kept in the store", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
