"""``flexdyn explore``: the model in the browser -- edit it, see the results change."""

from __future__ import annotations

__all__ = ["register"]


def _port(text):
    import argparse

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 0 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number 0..65535, got {text!r}")
    return v


def register(sub):
    p = sub.add_parser("explore", help="interactive explorer in the web browser")
    p.add_argument("model", help="model file (YAML)")
    p.add_argument("--host", default=None,
                   help="address to listen on (default 127.0.0.1; another address is "
                        "reachable from other machines and prints a warning)")
    p.add_argument("--port", type=_port, default=8050, help="TCP port (default 8050; 0: any)")
    p.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    p.set_defaults(func=_explore)


def _explore(args):
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as exc:   # pragma: no cover - the extra is part of `all`
        from flexdyn.errors import InputError

        raise InputError(f"the explorer needs the 'explore' extra (pip install "
                         f"'flexdyn[explore]'): {exc}", item="explore") from None
    from flexdyn.explore.server import serve

    return serve(args.model, host=args.host, port=args.port, open_browser=not args.no_browser)
