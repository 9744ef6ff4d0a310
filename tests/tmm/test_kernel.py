"""The compiled (numba) count kernel against the batched numpy path it mirrors.

Reference: the numpy path of :func:`flexdyn.tmm.program.count_below` (an independent
implementation of the same sweep, vectorised over frequency rather than compiled per
frequency). The two must give the same Wittrick-Williams counts and the same certainty
at every frequency, and the natural frequencies they lead to must agree to 1e-13 relative
(both are certified; each enclosure must contain the other's value). Bugs caught: any
divergence of the kernel's primitives, its rounding-error bounds or its encoding of a
program (a dropped point element, a wrong member form, a mirrored sweep that meets at
the wrong node).

Slow: the first use of the kernel compiles it (about three CPU minutes, then cached).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from flexdyn.analysis.frequencies import natural_frequencies  # noqa: E402
from flexdyn.model import Beam, Chain, PointMass, load_model  # noqa: E402
from flexdyn.tmm import kernel  # noqa: E402
from flexdyn.tmm.program import count_below, kernel_plan  # noqa: E402

REPRO = __import__("pathlib").Path(__file__).resolve().parents[2] / "examples"


def _random_chain(n, seed):
    rng = np.random.default_rng(seed)
    els = []
    for i in range(n):
        els.append(Beam(length=float(1e-3 * (0.5 + rng.random())), EI=float(1 + 3 * rng.random()),
                        mass_per_length=float(1 + 3 * rng.random())))
        if i % 50 == 49:
            els.append(PointMass(mass=float(1e-4 * rng.random()), inertia=0.0))
    return Chain(els, left="clamped", right="free")


CHAINS = {
    "random 300-member chain": lambda: _random_chain(300, 7),
    "book arm": lambda: load_model(REPRO / "book_arm.yaml"),
    "spatial arm": lambda: load_model(REPRO / "spatial_arm.yaml"),
}


def _compiled_plan(monkeypatch, chain, omega):
    """The kernel's plan of ``chain``'s band up to ``max(omega)`` (the kernel switched on)."""
    monkeypatch.setenv("FLEXDYN_KERNEL", "numba")
    kernel_plan.cache_clear()
    plan = kernel_plan(chain.program, float(np.max(omega) ** 2), 0)
    assert plan is not None
    return plan


def _same(first, *others):
    """Every result array of ``others`` bit-identical to ``first``'s."""
    for r in others:
        for a, b in zip(first, r):
            np.testing.assert_array_equal(a, b)


def _both(monkeypatch, fn):
    out = {}
    for mode in ("numpy", "numba"):
        monkeypatch.setenv("FLEXDYN_KERNEL", mode)
        kernel_plan.cache_clear()
        out[mode] = fn()
    kernel_plan.cache_clear()
    return out["numpy"], out["numba"]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CHAINS))
def test_kernel_counts_equal_the_numpy_path(name, monkeypatch):
    chain = CHAINS[name]()
    prog = chain.program
    f = natural_frequencies(chain, count=6)
    omega = np.concatenate([np.linspace(0.0, 1.2 * f.omega[-1], 401)[1:], f.omega * (1 + 1e-9),
                            f.omega * (1 - 1e-9)])
    monkeypatch.setenv("FLEXDYN_KERNEL", "numba")
    kernel_plan.cache_clear()
    assert kernel_plan(prog, float(omega.max() ** 2), 0) is not None or name == "spatial arm"
    (c0, ok0, _), (c1, ok1, _) = _both(
        monkeypatch, lambda: count_below(prog, omega, certify=True, ratio=True))
    np.testing.assert_array_equal(c1[ok0 & ok1], c0[ok0 & ok1])
    assert ok1.mean() > 0.99 and ok0.mean() > 0.99
    assert (np.diff(c1[:400]) >= 0).all()


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CHAINS))
def test_kernel_frequencies_equal_the_numpy_path(name, monkeypatch):
    chain = CHAINS[name]()
    f0, f1 = _both(monkeypatch, lambda: natural_frequencies(chain, count=8))
    np.testing.assert_allclose(f1.omega, f0.omega, rtol=1e-13)
    assert (f1.lower <= f0.omega).all() and (f0.omega <= f1.upper).all()
    assert (f0.lower <= f1.omega).all() and (f1.omega <= f0.upper).all()


def test_a_changed_members_file_drops_the_cached_sweep(monkeypatch, tmp_path):
    """numba re-validates a cache against the function's own file only; the sweep embeds
    the members' code from ``_kernel_members.py``. With a stamp that does not match the
    members' digest, every cached function of ``_kernel_impl`` is flushed and the stamp
    renewed; with a matching stamp nothing is flushed. (Stand-in dispatchers: no
    compilation.)"""
    import types

    flushed = []

    class FakeCache:
        cache_path = str(tmp_path)

        def __init__(self, name):
            self.name = name

        def flush(self):
            flushed.append(self.name)

    def fake(name):
        def py_func():
            pass
        py_func.__module__ = "fake_impl"
        return types.SimpleNamespace(_cache=FakeCache(name), py_func=py_func)

    K = types.ModuleType("fake_impl")
    K._run_chunk, K.sweep = fake("_run_chunk"), fake("sweep")
    (tmp_path / "flexdyn_kernel_members.sha").write_text("stale\n")
    kernel._refresh_cache(K)
    assert sorted(flushed) == ["_run_chunk", "sweep"]
    assert (tmp_path / "flexdyn_kernel_members.sha").read_text().strip() == \
        kernel._members_digest()
    flushed.clear()
    kernel._refresh_cache(K)
    assert flushed == []


def test_a_program_longer_than_the_error_history_stays_on_the_numpy_path():
    """The kernel's error history holds ``MAXSTEPS`` records and it does not check bounds:
    a program whose records could exceed it (here 2101 ungrouped members, two records
    each) is refused by ``encode`` (then counted on the numpy path), one that fits is
    encoded."""
    from flexdyn.tmm.program import _split_for

    long = Chain([Beam(length=1e-3, EI=1.0, mass_per_length=1.0)] * 2100 +
                 [Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free")
    with pytest.raises(kernel.Unsupported, match="error history"):
        kernel.encode(_split_for(long.program, 0.0, 0)[0])
    short = Chain([Beam(length=1e-3, EI=1.0, mass_per_length=1.0)] * 1000 +
                  [Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free")
    assert len(kernel.encode(_split_for(short.program, 0.0, 0)[0])[0]) >= 1000


def test_kernel_is_opt_in(monkeypatch):
    """Default: never compile unasked (its first compile costs about three CPU minutes)."""
    monkeypatch.delenv("FLEXDYN_KERNEL", raising=False)
    assert kernel.enabled(10**6) is False
    monkeypatch.setenv("FLEXDYN_KERNEL", "auto")
    assert kernel.enabled(kernel.MIN_OPS - 1) is False
    assert kernel.enabled(kernel.MIN_OPS) is kernel.available()


@pytest.mark.slow
def test_kernel_results_do_not_depend_on_the_number_of_threads(monkeypatch):
    """The compiled driver splits the frequencies into one chunk per thread: counts,
    certainty, margins and the characteristic function must be bit-identical with 1, 2
    and 5 threads (each frequency is computed alone; a shared scratch array between
    threads would make them differ)."""
    omega = np.linspace(1.0, 4000.0, 37)
    plan = _compiled_plan(monkeypatch, _random_chain(300, 11), omega)
    for bound in (False, True):
        _same(*[kernel.count_batch(plan, omega, bound=bound, threads=t) for t in (1, 2, 5)])
    kernel_plan.cache_clear()


@pytest.mark.slow
def test_concurrent_callers_do_not_share_the_kernels_scratch(monkeypatch):
    """The scratch is reused across calls; two threads counting at the same time (threaded
    sweeps, the explorer's server) must each get results bit-identical to a call made
    alone -- a scratch shared between callers would mix their error histories."""
    from concurrent.futures import ThreadPoolExecutor

    omegas = [np.linspace(1.0, 4000.0, 40), np.linspace(2.0, 3000.0, 40)]
    plans = [_compiled_plan(monkeypatch, _random_chain(300, 11), omegas[0]),
             _compiled_plan(monkeypatch, _random_chain(200, 3), omegas[1])]
    alone = [kernel.count_batch(p, w, bound=True, threads=2) for p, w in zip(plans, omegas)]
    with ThreadPoolExecutor(max_workers=4) as ex:
        futs = [ex.submit(kernel.count_batch, plans[k % 2], omegas[k % 2], bound=True,
                          threads=2) for k in range(8)]
        together = [f.result() for f in futs]
    for k, r in enumerate(together):
        _same(alone[k % 2], r)
    kernel_plan.cache_clear()


@pytest.mark.slow
def test_kernel_results_do_not_depend_on_what_its_scratch_held(monkeypatch):
    """The error-history scratch is allocated once and reused by every call: a sweep must
    write every entry it reads. Scratch filled with NaN (dimensions -1) and with huge
    values must give results bit-identical to fresh zeros (a bound that read a stale
    step or mark would turn NaN or change)."""
    from flexdyn.tmm import _kernel_impl as K

    omega = np.linspace(1.0, 4000.0, 23)
    plan = _compiled_plan(monkeypatch, _random_chain(300, 11), omega)
    d, encl, encr, m, nr, rowsl, rowsr, AL, AR = plan

    def scratch(fill):
        Ah, Bh, Eh, dims = kernel._scratch(2)
        x = [0.0, np.nan, 1e300][fill]
        return (np.full_like(Ah, x), np.full_like(Bh, x), np.full_like(Eh, x),
                np.full_like(dims, [0, -1, 10**15][fill]))

    for bound in (False, True):
        runs = []
        for fill in (0, 1, 2):
            n = omega.size
            out = (np.zeros(n, dtype=np.int64), np.ones(n, dtype=bool), np.zeros(n),
                   np.ones(n), np.zeros(n))
            Ah, Bh, Eh, dims = scratch(fill)
            K._run_chunk(omega, 0, n, d, encl, encr, m, nr, rowsl, rowsr, AL, AR, bound,
                         *out, Ah[0, 0], Bh[0, 0], Eh[0, 0], dims[0, 0], Ah[0, 1], Bh[0, 1],
                         Eh[0, 1], dims[0, 1])
            runs.append(out)
        _same(*runs)
    kernel_plan.cache_clear()


@pytest.mark.slow
def test_the_lean_search_agrees_on_both_paths(monkeypatch):
    """The lean search (a 300-member chain asked for 14 modes: 14 x 7 x ~306 > LEAN_WORK)
    runs Brent on the values the counts' sweeps keep (``count_and_value``, which the
    kernel computes in the same pass): its counts and signs equal the numpy path's, and
    the frequencies agree within each other's enclosures. A kernel returning the value of
    another form or the count of another sweep would break one of these."""
    from flexdyn.analysis import frequencies as freq

    chain = _random_chain(300, 5)
    prog = chain.program
    seen = []
    real = freq.certify_brackets
    monkeypatch.setattr(freq, "certify_brackets",
                        lambda *a, **k: seen.append(k.get("lean")) or real(*a, **k))
    f0, f1 = _both(monkeypatch, lambda: natural_frequencies(chain, count=14))
    assert seen == [True, True]
    np.testing.assert_allclose(f1.omega, f0.omega, rtol=1e-12)
    assert (f1.lower <= f0.omega).all() and (f0.omega <= f1.upper).all()
    assert (f0.lower <= f1.omega).all() and (f1.omega <= f0.upper).all()
    omega = np.concatenate([np.linspace(1.0, 1.1 * f0.omega[-1], 97), f0.omega * (1 + 1e-8)])
    (c0, s0, l0), (c1, s1, l1) = _both(monkeypatch, lambda: prog.count_and_value(omega))
    np.testing.assert_array_equal(c1, c0)
    np.testing.assert_array_equal(s1, s0)
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("left", ["sliding", "pinned"])
@pytest.mark.parametrize("kind", ["timo", "beam"])
def test_a_short_stiff_member_at_a_partly_constrained_end_keeps_its_digits_compiled(
        left, kind, monkeypatch):
    """The kernel enters the first member or group from a free or partly constrained end
    by its transfer matrix as the numpy path does (``_transfer_start``): it condensed them
    in stiffness form and gave the harness's 1e-4 member at a sliding end enclosures 0.11
    wide (9e-8 at a pinned end; honest, but every digit lost). The harness test itself on
    the compiled path: containment against the independent multiprecision determinant and
    enclosures below 1e-8."""
    import tests.analysis.test_stress_harness as harness

    monkeypatch.setenv("FLEXDYN_KERNEL", "numba")
    kernel_plan.cache_clear()
    harness.test_a_short_stiff_member_at_a_sliding_or_pinned_end_keeps_its_digits(left, kind)
    kernel_plan.cache_clear()
