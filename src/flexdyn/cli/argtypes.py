"""Argument types shared by the subcommands: numbers checked by the parser, before any work.

Each raises :class:`argparse.ArgumentTypeError`, which argparse prints as one line naming
the option, with exit code 2. Limits on what a user types come from :mod:`flexdyn.limits`.
"""

from __future__ import annotations

import argparse
import math

__all__ = ["positive_int", "positive_float", "PLOT_HELP"]

PLOT_HELP = ("also draw the figure into FILE (the suffix picks the format: .png, .pdf, .svg, "
             "...; the folder must exist)")


def positive_int(limit=None, what="values"):
    """An argparse type: a positive integer, at most ``limit`` if given (``what`` names the
    quantity in the limit's message)."""

    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") \
                from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
        if limit is not None and v > limit:
            from flexdyn.limits import limit_message

            raise argparse.ArgumentTypeError(limit_message(v, limit=limit, what=what))
        return v
    return parse


def positive_float(text):
    """An argparse type: a finite positive number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v
