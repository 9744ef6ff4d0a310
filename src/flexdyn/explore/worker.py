"""The explorer's computations in a child process (so a stale one can be stopped at once).

Each job is one child process, forked from a server that has flexdyn's analyses
imported already (``multiprocessing`` ``forkserver`` context with this module
preloaded: starting a job costs a fork, not an import). The child sends messages on
a pipe -- one per finished panel, progress of a sweep -- and the parent terminates it
when a newer edit or a cancel makes it stale. Messages are tuples:

``("result", panel, data)``, ``("error", panel, kind, text)`` with ``kind`` ``input``
(the command line's ``error:`` text) or ``numerical`` (its ``numerical trouble:``
text), ``("progress", panel, done, total, data)`` and ``("done",)``.
"""

from __future__ import annotations

import multiprocessing
import os
import time

# imported here so that forked children start with them loaded
import numpy as np  # noqa: F401

from flexdyn.analysis import eigenvalues as _ev, frequencies as _fr, frf as _frf  # noqa: F401
from flexdyn.analysis import impulse as _imp, modes as _modes, sweep as _sw  # noqa: F401
from flexdyn.errors import InputError, NumericalError
from flexdyn.explore import compute
from flexdyn.model import files as _files  # noqa: F401

__all__ = ["context", "child_main"]

_CONTEXT = None


def context():
    """The multiprocessing context of the explorer's jobs (forkserver, this module preloaded)."""
    global _CONTEXT
    if _CONTEXT is None:
        from multiprocessing import forkserver

        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload([__name__])
        forkserver.ensure_running()     # start it (and its imports) now, not at the first job
        _CONTEXT = ctx
    return _CONTEXT


def _send_error(conn, panel, exc):
    if isinstance(exc, InputError):
        conn.send(("error", panel, "input", str(exc)))
    elif isinstance(exc, NumericalError):
        conn.send(("error", panel, "numerical", f"numerical trouble: {exc}"))
    else:   # a bug: say so, do not hide it
        conn.send(("error", panel, "internal", f"internal error: {type(exc).__name__}: {exc}"))


def _update(conn, data, source, view, panels):
    from flexdyn.model.files import chain_from_dict

    chain = chain_from_dict(data, source=source)
    freqs = None
    for panel in panels:
        t = time.perf_counter()
        try:
            if panel == "frequencies":
                freqs, out = compute.frequencies(chain, count=view["count"])
            elif panel == "spectrum":
                from flexdyn.cli.cmd_closedloop import parse_region

                out = compute.eigen(chain, region=parse_region(view["region"],
                                                               what="region"))
            elif panel == "modes":
                out = compute.modes(chain, count=view["modes"], points=view["points"],
                                    freqs=freqs)
            elif panel == "frf":
                f = view["frf"]
                out = compute.frf(chain, input=f["input"], output=f["output"],
                                  omega=f.get("omega"), log=f.get("log", True), freqs=freqs)
            elif panel == "response":
                r = view["response"]
                out = compute.response(chain, input=r["input"], output=r["output"],
                                       t_max=r["t_max"], step=r.get("step", False))
            else:  # pragma: no cover - the server sends only known panels
                raise ValueError(f"unknown panel {panel!r}")
        except Exception as exc:  # noqa: BLE001 - reported to the page
            _send_error(conn, panel, exc)
            continue
        out["seconds"] = time.perf_counter() - t
        conn.send(("result", panel, out))


def _search(conn, data, source, region):
    from flexdyn.model.files import chain_from_dict

    chain = chain_from_dict(data, source=source)
    t = time.perf_counter()
    try:
        out = compute.eigen(chain, region=region)
    except Exception as exc:  # noqa: BLE001
        _send_error(conn, "eigen", exc)
        return
    out["seconds"] = time.perf_counter() - t
    conn.send(("result", "eigen", out))


def _sweep(conn, data, source, path, values, region):
    steps, done = [], []
    for k, v in enumerate(values):
        try:
            roots, _ = compute.sweep_step(data, source=source, path=path, value=v,
                                          region=region)
        except Exception as exc:  # noqa: BLE001
            _send_error(conn, "sweep", exc)
            return
        steps.append(roots)
        done.append(v)
        conn.send(("progress", "sweep", k + 1, len(values), compute.sweep_loci(done, steps)))
    out = compute.sweep_loci(done, steps)
    out.update(path=path, region=list(region))
    conn.send(("result", "sweep", out))


def child_main(conn, kind, payload):
    """Entry point of a job's child process."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        {"update": _update, "search": _search, "sweep": _sweep}[kind](conn, **payload)
        conn.send(("done",))
    except Exception as exc:  # noqa: BLE001 - e.g. the model itself (validated before)
        _send_error(conn, kind, exc)
        conn.send(("done",))
    finally:
        conn.close()
