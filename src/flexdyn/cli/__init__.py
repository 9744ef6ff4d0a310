"""The ``flexdyn`` command.

Subcommands live in modules ``flexdyn.cli.cmd_*``; each defines
``register(subparsers)`` which adds its parser(s) and sets ``func`` to a handler
``handler(args) -> int``. Modules are discovered automatically, so adding a
subcommand touches no other file. Handlers import heavy libraries (matplotlib,
python-control, sympy, casadi) inside themselves, so that quick commands start fast.

Exit codes: 0 success; 2 bad input (:class:`flexdyn.errors.InputError`, one line on
stderr, no traceback); 3 numerical trouble (:class:`flexdyn.errors.NumericalError`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

# The command line is our own process: skip pydantic's plugin discovery, which scans
# every installed distribution's entry points (~0.15 s) and no flexdyn command uses.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
# flexdyn's linear algebra is on small matrices, where threaded BLAS on a few cores is
# slower than one thread; the command line is our own process, so default to one.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from flexdyn import __version__
from flexdyn.errors import InputError, NumericalError

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are one line and exit with status 2."""

    def error(self, message):  # noqa: D102
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every discovered subcommand."""
    parser = _Parser(prog="flexdyn", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"flexdyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    package = importlib.import_module(__name__)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(sub)
    return parser


# options whose values may start with "-" (e.g. --region -60:1:-1:150)
_NEGATIVE_OK = ("--region", "--eigenvalues", "--omega", "--param")


def _join_negative_values(argv):
    out = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in _NEGATIVE_OK and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and ":" in argv[i + 1]:
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(_join_negative_values(argv))
    try:
        status = args.func(args)
    except InputError as exc:
        print(f"flexdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"flexdyn {args.command}: numerical trouble: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("flexdyn: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
