"""Serving the explorer: the socket, uvicorn, the browser, a clean stop on Ctrl-C.

The listening socket is created here, not by uvicorn, so the address it binds is the
one checked: a loopback address unless the caller passed ``host`` explicitly (the
command line's ``--host``), and then a warning is printed. Nothing else (no
environment variable, no configuration file) chooses the address.
"""

from __future__ import annotations

import ipaddress
import socket
import sys

from flexdyn.errors import InputError

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "bind", "is_loopback", "serve"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8050


def is_loopback(host: str) -> bool:
    """True for ``localhost`` and addresses in 127.0.0.0/8 or ``::1``."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def bind(host: str | None, port: int) -> tuple[socket.socket, str]:
    """A listening TCP socket on ``host:port``; ``host=None`` means 127.0.0.1.

    Returns the socket and the host it is bound to. Only an explicit ``host`` may be a
    non-loopback address.
    """
    explicit = host is not None
    host = DEFAULT_HOST if host is None else str(host)
    if not (isinstance(port, int) and 0 <= port <= 65535):
        raise InputError(f"expected a port number 0..65535 (got {port!r})", item="--port")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InputError(f"cannot resolve host {host!r}: {exc.strerror}", item="--host") from None
    family, _, _, _, addr = infos[0]
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(addr)
    except OSError as exc:
        sock.close()
        raise InputError(f"cannot listen on {host}:{port}: {exc.strerror}", item="--port") from None
    bound = sock.getsockname()[0]
    if not explicit and not is_loopback(bound):   # pragma: no cover - defensive
        sock.close()
        raise InputError(f"refusing to listen on {bound} without --host", item="--host")
    sock.listen(64)
    sock.setblocking(False)
    return sock, bound


def serve(model, *, host: str | None = None, port: int = DEFAULT_PORT,
          open_browser: bool = True, out=None) -> int:
    """Serve the explorer for ``model`` (a model file path) until Ctrl-C.

    Parameters
    ----------
    model : str or Path
        Model file (YAML); it is validated before anything is served.
    host : str, optional
        Address to listen on; default 127.0.0.1. A non-loopback ``host`` prints a warning:
        anyone who can reach it can drive the server's computations.
    port : int
        TCP port (0: any free port; the address is printed).
    open_browser : bool
        Open the page in the default web browser.
    """
    import uvicorn

    from flexdyn.explore.app import MAX_MESSAGE_BYTES, Explorer, create_app
    from flexdyn.explore.model_state import ModelState
    from flexdyn.explore.worker import context

    out = out or sys.stdout
    state = ModelState.from_file(model)
    explorer = Explorer(state)
    sock, bound = bind(host, port)
    context()     # the forkserver with flexdyn's analyses loaded, before the first edit
    remote = not is_loopback(bound)
    if remote:
        print(f"flexdyn explore: warning: listening on {bound}, not on a loopback address: "
              "anyone who can reach this machine can use the explorer", file=sys.stderr)
    port = sock.getsockname()[1]
    shown = f"[{bound}]" if ":" in bound else bound
    url = f"http://{'127.0.0.1' if bound in ('0.0.0.0', '::') else shown}:{port}/"

    def ready():   # uvicorn handles Ctrl-C from here on
        print(f"flexdyn explore: {state.source} at {url} (Ctrl-C to stop)", file=out,
              flush=True)
        if open_browser:
            import threading
            import webbrowser

            threading.Timer(0.3, webbrowser.open, args=(url,)).start()

    app = create_app(explorer, allowed_hosts=["*"] if remote else None, on_ready=ready)
    config = uvicorn.Config(app, log_level="warning", ws_max_size=MAX_MESSAGE_BYTES,
                            lifespan="on", timeout_graceful_shutdown=3, access_log=False,
                            ws="auto")
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:   # Ctrl-C before uvicorn took over the signal
        pass
    finally:
        explorer.shutdown()
        sock.close()
    print("flexdyn explore: stopped", file=out, flush=True)
    return 0
