r"""Compiled count kernel: the sweep of :mod:`flexdyn.tmm.sweep` for one frequency at a
time, in numba, for the undamped real path (natural frequencies).

It runs the same algorithm as the batched numpy path -- the same primitives, the same
computational form (:func:`flexdyn.tmm.program.computational`: groups of short members
in Riccati form, long Euler-Bernoulli members and rods by their exponent-scaled closed
forms, the two sweeps meeting inside the longest member) and the same rounding-error
bounds (local errors propagated through the steps' exact sandwich products; a running
entrywise screen for intermediate pivots, the exact backward pass for the final one and
for any pivot the screen cannot certify) -- so the two paths agree to rounding, which a
test checks. It returns, per frequency, the Wittrick-Williams count, whether it is
certain, the margin ratio, and the sign and ``log|F|`` of the entire characteristic
function (for the Illinois refinement). The frequencies of a call are split into one
contiguous chunk per thread (Python threads running the compiled chunk without the GIL,
as many as ``NUMBA_NUM_THREADS``); each frequency is computed alone, so the results do
not depend on the threads. The first member or group from a free or partly constrained
end enters by its transfer matrix, as on the numpy path.

Programs it does not cover (parallel elements, rigidly carried DOFs, damping, impedances
with internal modes) stay on the numpy path. The kernel is opt-in (``FLEXDYN_KERNEL=numba``
or ``auto``, see :func:`enabled`): its first use compiles it, which takes about three CPU
minutes, and its compiled functions are cached on disk.
"""

from __future__ import annotations

import threading
from functools import lru_cache

import numpy as np

__all__ = ["available", "enabled", "encode", "count_batch"]

POINT, POINTZ, MAP, RELEASE, CONSTRAIN, MEMBER, GROUP = range(7)
F_BEND, F_ROD = 0, 1
NQ = 8             # largest number of coordinates of a state (kinds up to d = 6)
MAXSTEPS = 4096    # rounding-error history per sweep


#: with ``FLEXDYN_KERNEL=auto``, programs of at least this many operations use the kernel
#: (below it the batched numpy path is as fast and numba's import, about 0.3 s, would
#: dominate short commands)
MIN_OPS = 24


def enabled(n_ops: int = MIN_OPS) -> bool:
    """Whether to use the kernel for a program of ``n_ops`` operations: ``FLEXDYN_KERNEL``
    = ``numpy`` (default: never), ``numba`` (always where it applies), ``auto`` (programs
    of at least :data:`MIN_OPS` operations) -- when numba is installed.

    The kernel is opt-in: its first use compiles it (about three CPU minutes, then cached on
    disk), which no command should spend unasked.
    """
    import os

    mode = os.environ.get("FLEXDYN_KERNEL", "numpy").lower()
    if mode == "numpy":
        return False
    if mode == "auto" and n_ops < MIN_OPS:
        return False
    return available()


def available() -> bool:
    """True if numba can be imported (the kernel is optional)."""
    try:
        import numba  # noqa: F401
    except Exception:  # pragma: no cover - platform without numba
        return False
    return True


# ------------------------------------------------------------------------ encoding
def _even(c):
    """Coefficients (descending) of ``p(s)`` with only even powers, as a polynomial in s^2."""
    c = np.asarray(c, dtype=float)[::-1]
    return np.ascontiguousarray(c[::2][::-1])


class Unsupported(Exception):
    """The program contains an operation the kernel does not implement."""


def encode(prog):
    """Arrays describing a (computational) program for the kernel.

    Returns ``(codes, ioff, foff, ip, fp)``; raises :class:`Unsupported` for operations
    the kernel does not cover.
    """
    from flexdyn.tmm.ops import Constrain, Map, Uniform, Point, PointImpedance, Release
    from flexdyn.tmm.program import Group
    from flexdyn.tmm.fields import BendingField, RodField

    d = prog.kind.d
    codes, ioff, foff, ip, fp = [], [], [], [], []

    def fields_header(m):
        ip.append(len(m.fields))
        for p in m.fields:
            t = F_BEND if isinstance(p.field, BendingField) else F_ROD
            ip.extend([t, len(p.dofs), p.dofs[0], p.dofs[-1]])

    def field_params(m, timo_ok):
        fp.append(m.length)
        for p in m.fields:
            f = p.field
            if f.damped:
                raise Unsupported("damped field")
            if isinstance(f, BendingField):
                if f.timoshenko and not timo_ok:
                    raise Unsupported("long Timoshenko member")
                fp.extend([p.sign, f.EI, f.rhoA, f.kGA, f.rhoI])
            elif isinstance(f, RodField):
                fp.extend([1.0, f.EA, f.rho, 0.0, 0.0])
            else:  # pragma: no cover
                raise Unsupported(type(f).__name__)

    for op in prog.ops:
        codes.append(None)
        ioff.append(len(ip))
        foff.append(len(fp))
        if isinstance(op, Point):
            if op.damped:
                raise Unsupported("damper")
            codes[-1] = POINT
            P0 = op.P0 if op.P0 is not None else np.zeros((d, d))
            P2 = op.P2 if op.P2 is not None else np.zeros((d, d))
            fp.extend(np.ravel(P0))
            fp.extend(np.ravel(P2))
        elif isinstance(op, (PointImpedance, Release)):
            if op.damped:
                raise Unsupported("damped impedance")
            if np.trim_zeros(np.asarray(op.den, dtype=float), "f").size > 1:
                raise Unsupported("impedance with internal modes (its J0)")
            codes[-1] = POINTZ if isinstance(op, PointImpedance) else RELEASE
            num, den = _even(op.num), _even(op.den)
            ip.extend([op.dof, len(num), len(den)])
            fp.extend(num)
            fp.extend(den)
        elif isinstance(op, Map):
            codes[-1] = MAP
            fp.extend(np.ravel(op.R))
        elif isinstance(op, Constrain):
            codes[-1] = CONSTRAIN
            ip.append(op.rows.shape[0])
            fp.extend(np.ravel(op.rows))
        elif isinstance(op, Group):
            if op.members[0].rigid:
                raise Unsupported("rigid DOFs")
            codes[-1] = GROUP
            ip.append(len(op.members))
            fields_header(op.members[0])
            for m in op.members:
                field_params(m, True)
        elif isinstance(op, Uniform):
            if op.rigid:
                raise Unsupported("rigid DOFs")
            codes[-1] = MEMBER
            ip.append(1)
            fields_header(op)
            field_params(op, False)
        else:
            raise Unsupported(type(op).__name__)
    # records a sweep can push to its error history: a constraint one per row, a release
    # up to four (a congruence to the full state, then a release, a congruence and a Schur
    # step), a member or group up to two (a congruence and its step), points none
    pushes = 1
    for k, c in enumerate(codes):
        pushes += {CONSTRAIN: ip[ioff[k]] if c == CONSTRAIN else 0, RELEASE: 4,
                   GROUP: 2, MEMBER: 2}.get(c, 0)
    if pushes > MAXSTEPS:
        raise Unsupported("more operations than the error history holds")
    return (np.array(codes, dtype=np.int64), np.array(ioff, dtype=np.int64),
            np.array(foff, dtype=np.int64), np.array(ip, dtype=np.int64),
            np.array(fp, dtype=float))


# -------------------------------------------------------------------- compiled code
@lru_cache(maxsize=1)
def _compiled():
    """Compile (or load from the on-disk cache) the kernel's functions."""
    from flexdyn.tmm import _kernel_impl as K

    _refresh_cache(K)
    return K


def _members_digest():
    import hashlib
    from pathlib import Path

    from flexdyn.tmm import _kernel_members

    return hashlib.sha256(Path(_kernel_members.__file__).read_bytes()).hexdigest()[:20]


def _refresh_cache(K):
    """Drop the cached sweep if :mod:`~flexdyn.tmm._kernel_members` changed since it was
    compiled.

    numba invalidates a function's on-disk cache when *its own* source file changes; a
    compiled caller embeds its callees, so the sweep in ``_kernel_impl.py`` would keep
    running the old members' code after an update that changed only
    ``_kernel_members.py``. A stamp next to the cache records the members' digest; when it
    differs (or is missing) every cached function of ``_kernel_impl`` is flushed and
    recompiled on first use."""
    from pathlib import Path

    digest = _members_digest()
    cache = getattr(K._run_chunk, "_cache", None)
    path = getattr(cache, "cache_path", None)
    if not path:
        return
    stamp = Path(path) / "flexdyn_kernel_members.sha"
    try:
        old = stamp.read_text().strip()
    except OSError:
        old = None
    if old == digest:
        return
    for f in vars(K).values():
        c = getattr(f, "_cache", None)
        if c is not None and hasattr(c, "flush") and getattr(f, "py_func", None) is not None \
                and f.py_func.__module__ == K.__name__:
            c.flush()
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest + "\n")
    except OSError:     # a read-only cache: nothing was stale to begin with or cannot be
        pass


def count_batch(plan, omega, *, bound, threads=None):
    """``(counts, certain, ratio, F sign, log|F|)`` at every ``omega`` (1-D array) for a
    plan ``(d, enc_left, enc_right, m, n - m, rows_left, rows_right, AL, AR)`` prepared by
    :func:`flexdyn.tmm.program.kernel_plan`.

    The frequencies are independent: they are split into one contiguous chunk per thread
    (``threads``, default numba's ``NUMBA_NUM_THREADS``), each computed by the compiled
    :func:`~flexdyn.tmm._kernel_impl._run_chunk` without the GIL into its own slice of the
    results with its own scratch, so the results do not depend on the number of threads
    or their scheduling. (Python threads rather than a numba ``parallel`` driver: the
    parallel one doubled the kernel's first compilation, about 95 s more.)"""
    K = _compiled()
    (d, encl, encr, m, nr, rowsl, rowsr, AL, AR) = plan
    omega = np.ascontiguousarray(omega, dtype=float)
    n = omega.shape[0]
    if threads is None:
        import numba

        threads = numba.config.NUMBA_NUM_THREADS
    nchunk = max(min(n, int(threads)), 1)
    counts = np.zeros(n, dtype=np.int64)
    certain = np.ones(n, dtype=np.bool_)
    ratio = np.zeros(n)
    fsign = np.ones(n)
    flog = np.zeros(n)
    Ah, Bh, Eh, dims = _scratch(max(int(threads), 1))     # (its first nchunk sets)

    def chunk(c):
        K._run_chunk(omega, (c * n) // nchunk, ((c + 1) * n) // nchunk, d, encl, encr, m, nr,
                     rowsl, rowsr, AL, AR, bool(bound), counts, certain, ratio, fsign, flog,
                     Ah[c, 0], Bh[c, 0], Eh[c, 0], dims[c, 0], Ah[c, 1], Bh[c, 1], Eh[c, 1],
                     dims[c, 1])

    if nchunk == 1:
        chunk(0)
    else:
        list(_pool(int(threads)).map(chunk, range(nchunk)))    # (list: re-raises errors)
    return counts, certain, ratio, fsign, flog


@lru_cache(maxsize=4)
def _pool(nthreads):
    from concurrent.futures import ThreadPoolExecutor

    return ThreadPoolExecutor(max_workers=nthreads, thread_name_prefix="flexdyn-kernel")


_local = threading.local()


def _scratch(nthreads):
    """Error-history scratch for ``nthreads`` chunks (two sweeps each), allocated once per
    calling thread: about 16 MB a chunk, which zeroing per call cost 12 ms (a 1000-member
    chain's natural frequencies make some 260 calls). Every sweep writes the entries it
    reads (its start, each step, each mark), so the reuse cannot carry one call's history
    into another -- as the frequencies of one call always shared it; a test fills it with
    NaN. Per calling thread, so that concurrent callers (threaded sweeps) never share it."""
    sets = getattr(_local, "sets", None)
    if sets is None:
        sets = _local.sets = {}
    if nthreads not in sets:
        sets[nthreads] = (np.zeros((nthreads, 2, MAXSTEPS, NQ, NQ)),
                          np.zeros((nthreads, 2, MAXSTEPS, NQ, NQ)),
                          np.zeros((nthreads, 2, 2 * MAXSTEPS, NQ, NQ)),
                          np.zeros((nthreads, 2, MAXSTEPS, 4), dtype=np.int64))
    return sets[nthreads]
