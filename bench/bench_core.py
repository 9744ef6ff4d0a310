"""Core v2 benchmarks (issue 10): certified frequencies and eigenvalues, side by side.

Cases (one run, same machine, best of ``REPEAT``):

1. a random 1000-member Euler-Bernoulli chain (clamped-free, members about 1e-3 of the
   length, EI and mass per length varying 4x, a small point mass after every 50th member),
   100 modes: the whole ``flexdyn frequencies --count 100 --json`` command on the numpy path
   and with the compiled kernel (one run each: minutes); peer: sparse FE (Hermite cubics, 2 per member, consistent
   mass) with ``scipy.sparse.linalg.eigsh`` shift-invert. Error: each flexdyn value is
   checked by the 60-digit determinant of ``tests/reference/mp_tmm.py`` (sign change across
   ``omega (1 -+ 1e-9)``, and across flexdyn's own enclosure; every 10th mode for the
   1000-member chain, every mode elsewhere); the FE error is against flexdyn's values;
2. ``flexdyn frequencies examples/book_arm.yaml --count 5`` (whole command); reference the
   same mp determinant;
3. a uniform cantilever, 100 modes (whole command); reference the roots of
   ``cos x cosh x = -1`` in mpmath; peer: the same sparse FE with 400 elements;
4. 10 eigenvalues of a 100-member Kelvin-Voigt chain with PD joints (library call);
   reference: roots of the independent determinant ``tests/reference/mp_chain.py`` found
   from each value;
5. a 1e5-point frequency response of the 1000-member chain (library call).

Run: ``python bench/run_all.py core`` (``--quick``: cases 2-4 only; ``BENCH_NO_KERNEL=1``:
without the compiled kernel, e.g. to measure an older version through ``PYTHONPATH``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mpmath as mp
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
import yaml

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.analysis.frf import frequency_response
from flexdyn.model import Beam, Chain, Controller, Joint, chain_from_dict

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tests.reference import fe, mp_chain, mp_tmm  # noqa: E402

REPEAT = 3


def chain1000_dict(seed=2026, n=1000):
    rng = np.random.default_rng(seed)
    lens = 0.5 + rng.random(n)
    lens /= lens.sum()
    els = []
    for i in range(n):
        els.append({"type": "beam", "length": float(lens[i]), "EI": float(1 + 3 * rng.random()),
                    "mass_per_length": float(1 + 3 * rng.random())})
        if i % 50 == 49:
            els.append({"type": "mass", "mass": float(2e-3 * rng.random()), "inertia": 0.0})
    return {"name": "chain1000", "boundary": {"left": "clamped", "right": "free"},
            "elements": els}


def command(args, env_extra=None, repeat=REPEAT):
    env = dict(os.environ, MPLBACKEND="Agg", **(env_extra or {}))
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "flexdyn", *args], env=env,
                           capture_output=True, text=True, check=True)
        best = min(best, time.perf_counter() - t)
        out = json.loads(r.stdout)
    return best, out


def sparse_fe(chain, k, per_member):
    """Sparse Hermite-cubic FE (consistent mass) of a clamped-free chain of Euler-Bernoulli
    members and point masses, ``eigsh`` shift-invert at 0: (seconds, omega)."""
    from flexdyn.model import PointMass

    rows, cols, kv, mv = [], [], [], []
    node = 0
    for el in chain.elements:
        if isinstance(el, PointMass):
            i = 2 * node
            rows += [i, i + 1]
            cols += [i, i + 1]
            kv += [0.0, 0.0]
            mv += [el.mass, el.inertia]
            continue
        ke, me = fe.beam_matrices(el.EI, el.mass_per_length, el.length / per_member)
        for _ in range(per_member):
            idx = np.arange(2 * node, 2 * node + 4)
            rows += list(np.repeat(idx, 4))
            cols += list(np.tile(idx, 4))
            kv += list(ke.ravel())
            mv += list(me.ravel())
            node += 1
    n = 2 * (node + 1)
    t = time.perf_counter()
    K = sp.csc_matrix((kv, (rows, cols)), shape=(n, n))[2:, 2:]
    M = sp.csc_matrix((mv, (rows, cols)), shape=(n, n))[2:, 2:]
    lam = sla.eigsh(K, k=k, M=M, sigma=0.0, which="LM", return_eigenvectors=False)
    return time.perf_counter() - t, np.sqrt(np.sort(lam))


def mp_checks(chain, d, every=1):
    """(largest rel. distance bracketed among 1e-13..1e-9, number inside own enclosure),
    on every ``every``-th mode."""
    worst, inside = 0.0, 0
    for w, lo, hi in list(zip(d["omega"], d["lower"], d["upper"]))[::every]:
        rel = 1e-13
        while rel <= 1e-9 and not mp_tmm.brackets_root(chain, w, rel=rel):
            rel *= 10
        worst = max(worst, rel)
        with mp.workdps(mp_tmm._digits(chain, hi)):
            inside += mp_tmm.sign(chain, lo) != mp_tmm.sign(chain, hi)
    return worst, inside


def row(case, t, err, t_peer, err_peer):
    peer = f"{t_peer:9.3f} {err_peer:10.1e} {t / t_peer:7.2f}" if t_peer else \
        f"{'-':>9s} {'-':>10s} {'-':>7s}"
    print(f"{case:48s} {t:9.3f} {err:>10s} {peer}", flush=True)


def main():
    quick = "--quick" in sys.argv
    try:
        import numba
        threads = numba.config.NUMBA_NUM_THREADS
    except ImportError:  # pragma: no cover
        threads = "-"
    print(f"compiled kernel threads: {threads}; peer: eigsh with "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    print(f"{'case':48s} {'time [s]':>9s} {'error':>10s} {'peer [s]':>9s} {'peer err':>10s} "
          f"{'ratio':>7s}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if not quick:
            d = chain1000_dict()
            (tmp / "chain1000.yaml").write_text(yaml.safe_dump(d))
            chain = chain_from_dict(d)
            t_fe, w_fe = sparse_fe(chain, 100, per_member=2)
            modes = ("numpy",) if os.environ.get("BENCH_NO_KERNEL") else ("numpy", "numba")
            for mode in modes:
                t, out = command(["frequencies", str(tmp / "chain1000.yaml"), "--count", "100",
                                  "--json"], {"FLEXDYN_KERNEL": mode}, repeat=1)
                if mode == "numpy":      # the 60-digit checks: modes 1, 11, ..., 91
                    err, inside = mp_checks(chain, out, every=10)
                fe_err = float(np.max(np.abs(w_fe / np.array(out["omega"]) - 1)))
                row(f"1000-member chain, 100 modes ({mode})", t,
                    f"<={err:.0e} {inside}/10", t_fe, fe_err)
        book = ROOT / "examples" / "book_arm.yaml"
        t, out = command(["frequencies", str(book), "--count", "5", "--json"])
        from flexdyn.model import load_model
        err, inside = mp_checks(load_model(book), out)
        row("book_arm --count 5 (whole command)", t, f"<={err:.0e} {inside}/5", None, None)

        (tmp / "cant.yaml").write_text("boundary: {left: clamped, right: free}\nelements:\n"
                                       "  - {type: beam, length: 1, EI: 1, mass_per_length: 1}\n")
        t, out = command(["frequencies", str(tmp / "cant.yaml"), "--count", "100", "--json"])
        with mp.workdps(40):
            ref = np.array([float(mp.findroot(lambda x: mp.cos(x) + 1 / mp.cosh(x),
                                              (2 * k - 1) * mp.pi / 2)) ** 2
                            for k in range(1, 101)])
        err = float(np.max(np.abs(np.array(out["omega"]) / ref - 1)))
        cant = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped",
                     right="free")
        t_fe, w_fe = sparse_fe(cant, 100, per_member=400)
        row("cantilever, 100 modes (whole command)", t, f"{err:.1e}", t_fe,
            float(np.max(np.abs(w_fe / ref - 1))))

        # 100 Kelvin-Voigt members, a PD joint to ground and a PD joint every 25 members
        rng = np.random.default_rng(5)
        els, items = [], []
        for i in range(100):
            if i % 25 == 0:
                kp, kd = float(50 + 50 * rng.random()), float(0.5 + rng.random())
                to = "ground" if i == 0 else "link"
                els.append(Joint(controller=Controller.pid(kp=kp, kd=kd), to=to))
                items.append(("pd_joint", to, kp, kd, 0.0, 1.0, None))
            Lm, EI, m = 0.01, float(1 + rng.random()), float(1 + rng.random())
            els.append(Beam(length=Lm, EI=EI, mass_per_length=m, kelvin_voigt=1e-4))
            items.append(("beam_kv", Lm, EI, m, 1e-4))
        kv = Chain(els, left="pinned", right="free")
        ref_chain = ("pinned", "free", items)
        region = (-60.0, 1.0, 0.5, 1200.0)
        best = np.inf
        for _ in range(REPEAT):
            t0 = time.perf_counter()
            ev = eigenvalues(kv, region=region)
            best = min(best, time.perf_counter() - t0)
        with mp.workdps(40):
            errs = [abs(complex(mp.findroot(lambda s: mp_chain.determinant_s(ref_chain, s),
                                            mp.mpc(v), verify=False)) - v) / abs(v)
                    for v in ev.values]
        row(f"100-member KV chain, PD joints: {len(ev.values)} eigenvalues", best,
            f"{max(errs):.1e}", None, None)

        if not quick:
            omega = np.linspace(0.1, 5000.0, 100_000)
            best = np.inf
            for _ in range(REPEAT):
                t0 = time.perf_counter()
                frequency_response(chain, input="right:V", output="right:w", omega=omega)
                best = min(best, time.perf_counter() - t0)
            row("1000-member chain, FRF at 1e5 frequencies", best, "-", None, None)


if __name__ == "__main__":
    main()
