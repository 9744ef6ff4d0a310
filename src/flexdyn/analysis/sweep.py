"""Design sweeps: certified eigenvalues against a model parameter, and root loci.

A sweep changes one field of the model file -- ``elements[1].section.outer_radius`` --
over a range, computes the certified eigenvalues in a region at every value (each
value independently, so they run in parallel: local processes by default, a
dask.distributed cluster with ``scheduler=``), then connects them into loci: the
roots at each step are assigned to the loci of the previous steps by minimum total
distance to their linear predictions (Hungarian assignment), so loci stay connected
and roots that enter or leave the region start or end a locus.
"""

from __future__ import annotations

import copy
import os
import re
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexdyn.errors import InputError

__all__ = ["parse_param", "set_path", "run_sweep", "Sweep", "track", "frequency_sweep",
           "check_scheduler_address",
           "FrequencySweep"]

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z_0-9]*)|\[(\d+)\]|\.")


def parse_param(text):
    """``PATH=START:STOP:N`` -> (path, values)."""
    if not isinstance(text, str) or "=" not in text:
        raise InputError(f"expected PATH=START:STOP:N, got {text!r}", item="--param")
    path, rng = text.split("=", 1)
    parts = rng.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise InputError(f"expected PATH=START:STOP:N with numbers, got {text!r}",
                         item="--param") from None
    if n < 1 or n > 100000 or not (np.isfinite(a) and np.isfinite(b)):
        raise InputError(f"N must be between 1 and 100000 (got {n})", item="--param")
    return path.strip(), np.linspace(a, b, n)


_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx|inproc)://)?\[?[A-Za-z0-9_.:-]+?\]?:\d{1,5}$")


def check_scheduler_address(address):
    """A dask scheduler address ``[tcp://]HOST:PORT`` (checked before any work)."""
    if not isinstance(address, str) or not _ADDRESS.match(address):
        raise InputError(f"expected a scheduler address like tcp://HOST:PORT, got {address!r}",
                         item="--scheduler")
    return address


def _tokens(path):
    out, pos = [], 0
    for m in _TOKEN.finditer(path):
        if m.start() != pos:
            raise InputError(f"malformed parameter path {path!r}", item="--param")
        pos = m.end()
        if m.group(1):
            out.append(m.group(1))
        elif m.group(2):
            out.append(int(m.group(2)))
    if pos != len(path) or not out:
        raise InputError(f"malformed parameter path {path!r}", item="--param")
    return out


def set_path(data, path, value):
    """A deep copy of the model dictionary with ``path`` set to ``value``."""
    data = copy.deepcopy(data)
    toks = _tokens(path)
    node = data
    walked = ""
    for i, t in enumerate(toks):
        last = i == len(toks) - 1
        if isinstance(t, int):
            if not isinstance(node, list) or t >= len(node):
                raise InputError(f"the path {path!r} does not exist: {walked or 'model'} has no "
                                 f"item [{t}]", item="--param")
            walked += f"[{t}]"
            if last:
                node[t] = value
            else:
                node = node[t]
        else:
            if not isinstance(node, dict) or t not in node:
                raise InputError(f"the path {path!r} does not exist: {walked or 'model'} has no "
                                 f"field '{t}'", item="--param")
            walked += ("." if walked else "") + t
            if last:
                if isinstance(node[t], (dict, list)):
                    raise InputError(f"the path {path!r} names a section, not a number",
                                     item="--param")
                node[t] = value
            else:
                node = node[t]
    return data


def _task(args):
    data, source, region = args
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.model.files import chain_from_dict

    chain = chain_from_dict(data, source=source)
    ev = eigenvalues(chain, region=region)
    return ev.values, ev.winding_number


def _stop_signals():
    import signal

    return {signal.SIGINT, signal.SIGTERM}


def _worker_init():
    """Workers leave SIGINT to the parent (no traceback per worker on Ctrl-C) and die
    quietly on SIGTERM; they start with both blocked (see :func:`_pool_map`)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _stop_signals())


def _indexed_task(item):
    i, task = item
    return i, _task(task)


@contextmanager
def _worker_pool(workers):
    """Local worker processes for the duration of a ``with`` block. On any exception in
    the block (an error, Ctrl-C, SIGTERM) the pool is terminated by the ``with``
    statement itself: no worker outlives the command or keeps its pipes open.

    SIGINT and SIGTERM are blocked while the pool starts, so that neither a worker (before
    its initializer ran) nor the parent (before the pool exists) can be interrupted half
    way; a signal that arrived meanwhile is delivered right after, inside the ``try`` (the
    pool's own threads keep them blocked, so they never take a signal away from the main
    thread)."""
    import multiprocessing
    import signal

    pool = None
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _stop_signals())
    try:
        pool = multiprocessing.get_context().Pool(processes=workers, initializer=_worker_init)
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        yield pool
        pool.close()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        if pool is not None:
            pool.terminate()
            pool.join()


def _as_completed(pool, tasks):
    """Yield ``(index, result)`` as the workers finish the tasks."""
    import multiprocessing

    results = pool.imap_unordered(_indexed_task, list(enumerate(tasks)))
    for _ in range(len(tasks)):
        while True:
            # a short timeout, not a blocking wait: a signal the kernel hands to another
            # thread (tqdm's monitor, say) only sets a flag, which the main thread acts on
            # when it next runs Python code
            try:
                item = results.next(timeout=0.2)
                break
            except multiprocessing.TimeoutError:
                continue
        yield item


def track(steps):
    """Connect root sets into loci: returns complex array (n_loci, n_steps), NaN gaps."""
    from scipy.optimize import linear_sum_assignment

    loci = []          # list of lists (per step values or nan)
    n = len(steps)
    for k, roots in enumerate(steps):
        roots = np.asarray(roots, dtype=complex)
        alive = [i for i, L in enumerate(loci) if not np.isnan(L[k - 1])] if k else []
        preds = []
        for i in alive:
            L = loci[i]
            pred = L[k - 1]
            if k >= 2 and not np.isnan(L[k - 2]):
                pred = 2 * L[k - 1] - L[k - 2]
            preds.append(pred)
        used = set()
        if alive and roots.size:
            cost = np.abs(np.array(preds)[:, None] - roots[None, :])
            ri, ci = linear_sum_assignment(cost)
            for a, b in zip(ri, ci):
                scale = max(abs(preds[a]), abs(roots[b]), 1e-12)
                if cost[a, b] <= 0.5 * scale + 1e-9:
                    loci[alive[a]][k] = roots[b]
                    used.add(b)
        for j, r in enumerate(roots):
            if j not in used:
                L = [np.nan + 0j] * n
                L[k] = r
                loci.append(L)
    return np.array(loci, dtype=complex).reshape(len(loci), n)


@dataclass(frozen=True)
class Sweep:
    """Certified eigenvalues at every parameter value, and the connected loci."""

    path: str
    values: np.ndarray
    eigenvalues: tuple
    winding_numbers: tuple
    loci: np.ndarray
    region: tuple
    model_name: str = "model"

    def to_dict(self) -> dict:
        return {"path": self.path, "values": self.values.tolist(), "region": list(self.region),
                "steps": [{"value": float(v), "winding_number": int(w),
                           "eigenvalues": [[float(z.real), float(z.imag)] for z in e]}
                          for v, e, w in zip(self.values, self.eigenvalues, self.winding_numbers)],
                "loci": [[[float(z.real), float(z.imag)] if np.isfinite(z) else None for z in L]
                         for L in self.loci]}

    def table(self) -> str:
        lines = [f"{self.model_name}: sweep of {self.path} over {len(self.values)} values, "
                 f"eigenvalues in Re [{self.region[0]:g}, {self.region[1]:g}] x Im "
                 f"[{self.region[2]:g}, {self.region[3]:g}] (certified at each value)"]
        for v, e, w in zip(self.values, self.eigenvalues, self.winding_numbers):
            lines.append(f"{v:12.6g}  N={w:<3d} " + "  ".join(
                f"{z.real:.5g}{z.imag:+.5g}j" for z in e))
        return "\n".join(lines)

    def plot(self, **kw):
        from flexdyn.plotting import tmm as P

        return P.root_locus(self, **kw)

    def write(self, out):
        """Write ``sweep.json`` and ``root_locus.png`` into ``out``: a folder (an
        :class:`~flexdyn.io.output.OutputDir` is made for it) or an open OutputDir."""
        from flexdyn.io.output import OutputDir
        from flexdyn.plotting import tmm as P

        def into(od):
            paths = [od.write_json("sweep.json", self.to_dict())]
            P.save(self.plot(), od.path / "root_locus.png")
            return paths + [od.target / "root_locus.png"]
        if isinstance(out, OutputDir):
            return into(out)
        with OutputDir(out) as od:
            return into(od)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def run_sweep(model, *, path, values, region, workers=None, scheduler=None,
              progress=True, progress_lines=False) -> Sweep:
    """Sweep ``path`` over ``values``; certified eigenvalues in ``region`` at each.

    Parameters
    ----------
    model : str, Path or dict
        Model file or its parsed dictionary.
    path : str
        e.g. ``elements[1].section.outer_radius``.
    values : sequence of float
    region : tuple
        ``(re_min, re_max, im_min, im_max)``.
    workers : int, optional
        Local processes (default: the machine's cores; 1 runs in this process).
    scheduler : str, optional
        Address of a dask.distributed scheduler (``tcp://host:8786``).
    progress : bool
        Draw a progress bar on stderr when it is a terminal.
    progress_lines : bool
        Print one line per finished value on stderr instead (``--progress``).
    """
    from flexdyn.io.yamlio import load_yaml
    from flexdyn.model.files import chain_from_dict
    from flexdyn.progress import progress as bar

    if isinstance(model, (str, Path)):
        source = str(model)
        data = load_yaml(model)
    else:
        source, data = "<model>", model
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise InputError(f"expected a positive number of worker processes, got {workers!r}",
                         item="--workers")
    if isinstance(scheduler, str):
        check_scheduler_address(scheduler)
    values = np.asarray(values, dtype=float)
    # validate the path and every value before starting any work
    datas = [set_path(data, path, float(v)) for v in values]
    for d, v in zip(datas, values):
        try:
            chain = chain_from_dict(d, source=source)
        except InputError as exc:
            raise InputError(f"at {path} = {v:g}: {exc.message}", source=exc.source,
                             item=exc.item, field=exc.field) from None
    name = chain.name
    tasks = [(d, source, tuple(region)) for d in datas]
    results = [None] * len(tasks)
    with bar(len(tasks), desc=f"sweep {path}", enabled=None if progress else False,
             lines=progress_lines) as pb:
        if scheduler:
            try:
                from dask.distributed import Client, as_completed
            except ImportError:  # pragma: no cover
                raise InputError("dask.distributed is not installed (pip install "
                                 "'flexdyn[distributed]')", item="--scheduler") from None
            try:
                client = Client(scheduler, timeout="10s") if isinstance(scheduler, str) else scheduler
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"cannot reach the dask scheduler: {exc}",
                                 item="--scheduler") from None
            futs = client.map(_task, tasks, pure=False)
            index = {f.key: i for i, f in enumerate(futs)}
            for f in as_completed(futs):
                results[index[f.key]] = f.result()
                pb.update(1)
            if isinstance(scheduler, str):
                client.close()
        else:
            n = workers or os.cpu_count() or 1
            if n <= 1 or len(tasks) == 1:
                for i, t in enumerate(tasks):
                    results[i] = _task(t)
                    pb.update(1)
            else:
                with _worker_pool(min(n, len(tasks))) as pool:
                    for i, r in _as_completed(pool, tasks):
                        results[i] = r
                        pb.update(1)
    eig = tuple(r[0] for r in results)
    return Sweep(path=path, values=values, eigenvalues=eig,
                 winding_numbers=tuple(int(r[1]) for r in results),
                 loci=track([e[e.imag >= 0] if len(e) else e for e in eig]),
                 region=tuple(region), model_name=name)


@dataclass(frozen=True)
class FrequencySweep:
    """Certified natural frequencies (the lowest ``count``) at every parameter value."""

    path: str
    values: np.ndarray
    omega: np.ndarray          # (n_values, count)
    model_name: str = "model"

    def to_dict(self) -> dict:
        return {"path": self.path, "values": self.values.tolist(), "omega": self.omega.tolist()}

    def plot(self, **kw):
        from flexdyn.plotting import tmm as P

        return P.frequency_sweep(self, **kw)


def frequency_sweep(model, *, path, values, count) -> FrequencySweep:
    """Natural frequencies against a parameter (undamped chains), certified at each value."""
    from flexdyn.analysis.frequencies import natural_frequencies
    from flexdyn.io.yamlio import load_yaml
    from flexdyn.model.files import chain_from_dict

    if isinstance(model, (str, Path)):
        source, data = str(model), load_yaml(model)
    else:
        source, data = "<model>", model
    values = np.asarray(values, dtype=float)
    rows, name = [], "model"
    for v in values:
        chain = chain_from_dict(set_path(data, path, float(v)), source=source)
        name = chain.name
        rows.append(natural_frequencies(chain, count=count).omega)
    return FrequencySweep(path=path, values=values, omega=np.array(rows), model_name=name)
