"""flexdyn analyses flexible mechanical systems from model files: certified natural frequencies, eigenvalues and responses of transfer-matrix arms, lumped systems and control, feed-forward and minimum-time slewing.

Subcommands live in modules ``flexdyn.cli.cmd_*``; each defines
``register(subparsers)`` which adds its parser(s) and sets ``func`` to a handler
``handler(args) -> int``. Modules are discovered automatically, so adding a
subcommand touches no other file. Handlers import heavy libraries (matplotlib,
python-control, sympy, casadi) inside themselves, so that quick commands start fast.

Exit codes: 0 success; 2 bad input (:class:`flexdyn.errors.InputError`, one line on
stderr, no traceback); 3 numerical trouble (:class:`flexdyn.errors.NumericalError`);
130 / 143 interrupted by SIGINT / SIGTERM (one line; output folders are left as they
were, no staging folder and no worker process survives).
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import pkgutil
import signal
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
    parser = _Parser(prog="flexdyn", description=__doc__.splitlines()[0],
                     epilog="Run 'flexdyn COMMAND --help' for the options of a command. Exit "
                            "status: 0 success, 2 bad input (one line on stderr), 3 numerical "
                            "trouble, 130/143 interrupted.")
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


class Terminated(BaseException):
    """Raised in the main thread when the process receives SIGTERM, so that every
    ``with`` block (output staging folders, worker pools) cleans up as for Ctrl-C."""


def _on_sigterm(signum, frame):
    raise Terminated()


def _silence_stdout():
    """After a failed write to stdout, point it at /dev/null so that the interpreter's
    final flush does not print a second error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(_join_negative_values(argv))
    previous = signal.getsignal(signal.SIGTERM)
    in_main = _is_main_thread()
    if in_main:
        signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        status = args.func(args)
        sys.stdout.flush()
    except InputError as exc:
        print(f"flexdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"flexdyn {args.command}: numerical trouble: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print(f"flexdyn {args.command}: interrupted (SIGINT); no output was written",
              file=sys.stderr)
        return 130
    except Terminated:
        print(f"flexdyn {args.command}: terminated (SIGTERM); no output was written",
              file=sys.stderr)
        return 143
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EIO, errno.EDQUOT, errno.EFBIG) and \
                exc.filename is None:
            _silence_stdout()
            print(f"flexdyn {args.command}: error: cannot write the output: {exc.strerror}",
                  file=sys.stderr)
            return 2
        raise
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, previous)
    return int(status or 0)


def _is_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
