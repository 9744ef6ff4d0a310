"""Complex eigenvalue search (issue: closed loop): flexdyn vs cxroots 3.2, and the sweep.

1. Box search on the same characteristic functions and boxes: wall time, function
   evaluations (points), roots found, agreement. cxroots gets F(s) scaled by a constant
   (same roots) and no derivative; install it with ``pip install cxroots`` (a
   benchmark-only peer, not a flexdyn dependency).
2. The Book design-study sweep (tube radius, 11 values) with 1 and 2 local processes and
   a dask LocalCluster.

Run: ``python bench/run_all.py eigenvalues``.
"""

from __future__ import annotations

import time

import numpy as np

from flexdyn.analysis.eigenvalues import characteristic_function, eigenvalues
from flexdyn.cases import book
from flexdyn.model import Beam, Chain, Controller, Joint, PointMass, TimoshenkoBeam


def cases():
    kv = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=0.01)],
               left="clamped", right="free")
    arm = Chain([Joint(controller=Controller.pid(kp=400.0, kd=20.0), motor_inertia=0.05),
                 Beam(length=0.5, EI=10.0, mass_per_length=1.0, kelvin_voigt=0.002),
                 PointMass(mass=0.5, inertia=0.01),
                 Joint(to="link", controller=Controller.pid(kp=50.0, kd=1.0, ki=20.0)),
                 TimoshenkoBeam(length=0.4, EI=8.0, kGA=500.0, mass_per_length=0.8,
                                rotary_inertia_per_length=0.001, damping_per_length=0.3)],
                left="pinned", right="free")
    # (name, chain, region, run the peer): cxroots needed 206 s and 502 s on the first two
    # (December 2026) and had not finished the Book arm after an hour (a RootError while
    # subdividing), so the peer runs on the first two only
    return [("Kelvin-Voigt cantilever", kv, (-100.0, 1.0, 0.5, 130.0), True),
            ("two-joint controlled arm", arm, (-60.0, 1.0, 0.5, 150.0), True),
            ("Book arm r = 0.04 (9 el.)", book.chain(0.04), (-400.0, 10.0, 0.5, 3000.0), False)]


def run_cxroots(chain, region):
    from cxroots import Rectangle

    F = characteristic_function(chain, region)
    x0, x1, y0, y1 = region
    c = complex(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    ref = F(np.array([c]))[1][0]
    count = [0]

    def f(z):
        scalar = np.ndim(z) == 0
        z = np.asarray(z, dtype=complex)
        count[0] += z.size
        ph, la = F(z.ravel())
        out = (ph * np.exp(la - ref)).reshape(z.shape)
        return complex(out) if scalar else out
    t = time.perf_counter()
    res = Rectangle([x0, x1], [y0, y1]).roots(f, guess_roots_symmetry=None, verbose=False)
    return time.perf_counter() - t, count[0], np.array(res.roots, dtype=complex)


def main():
    import warnings

    warnings.filterwarnings("ignore")
    try:
        import cxroots  # noqa: F401
        have = True
    except ImportError:
        have = False
    print("Box search: certified eigenvalues, flexdyn vs cxroots")
    print(f"{'case':28s} {'method':9s} {'time [s]':>9s} {'evals':>9s} {'roots':>6s} "
          f"{'max |diff|/|s|':>14s} {'time ratio':>10s}")
    import sys

    skip_peer = "--no-peer" in sys.argv
    for name, chain, region, peer in cases():
        eigenvalues(chain, region=region)              # warm caches
        t = time.perf_counter()
        ev = eigenvalues(chain, region=region)
        t_fd = time.perf_counter() - t
        print(f"{name:28s} {'flexdyn':9s} {t_fd:9.3f} {ev.evaluations:9d} {len(ev.values):6d} "
              f"{'':>14s} {1.0:10.2f}")
        if have and peer and not skip_peer:
            try:
                t_cx, n_cx, r_cx = run_cxroots(chain, region)
                diff = max((np.min(np.abs(r_cx - v)) / abs(v) for v in ev.values),
                           default=0.0) if r_cx.size else float("nan")
                print(f"{'':28s} {'cxroots':9s} {t_cx:9.3f} {n_cx:9d} {r_cx.size:6d} "
                      f"{diff:14.1e} {t_cx / t_fd:10.1f}")
            except Exception as exc:  # a peer's failure is a result too
                print(f"{'':28s} {'cxroots':9s} failed: {type(exc).__name__}: {exc}")
    if not have:
        print("(cxroots not installed: pip install cxroots)")

    from flexdyn.analysis.sweep import run_sweep

    data = book.model_dict(0.04)
    # one tube section shared by the four tubes (as the YAML anchor in the example does)
    sec = data["elements"][1]["section"]
    for e in data["elements"]:
        if e.get("type") == "timoshenko_beam":
            e["section"] = sec
    values = np.linspace(0.03, 0.08, 11)
    region = (-400.0, 10.0, -1.3, 3000.0)
    print("\nBook sweep: tube radius 0.03..0.08 m, 11 values")
    print(f"{'runner':24s} {'time [s]':>9s} {'ratio to 1 process':>19s}")
    t1 = None
    for label, kw in (("1 local process", {"workers": 1}), ("2 local processes", {"workers": 2})):
        t = time.perf_counter()
        run_sweep(data, path="elements[1].section.outer_radius", values=values, region=region,
                  progress=False, **kw)
        dt = time.perf_counter() - t
        t1 = t1 or dt
        print(f"{label:24s} {dt:9.2f} {dt / t1:19.2f}")
    try:
        from dask.distributed import Client, LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cl, \
                Client(cl) as client:
            t = time.perf_counter()
            run_sweep(data, path="elements[1].section.outer_radius", values=values,
                      region=region, scheduler=client, progress=False)
            dt = time.perf_counter() - t
        print(f"{'dask LocalCluster (2)':24s} {dt:9.2f} {dt / t1:19.2f}")
    except ImportError:
        print("(dask.distributed not installed)")


if __name__ == "__main__":
    main()
