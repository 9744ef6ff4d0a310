"""Design optimization (issue 13): gradient cost and accuracy against finite differences,
and the optimizers side by side.

1. Eigenvalue gradients of the Book arm (6 design variables, the closed-loop roots of
   ``examples/book_arm_optimize.yaml``'s region): the contour form (implicit
   differentiation of the characteristic function) against the peer, central differences
   of the certified eigenvalue search (2 searches per variable), and a Richardson
   (4-search) difference as the reference. Free-frequency gradients: the energy form and
   the contour form against central differences of the certified frequencies.
2. The tube study (closed form) and the Book study with SLSQP, IPOPT and trust-constr:
   time, iterations, error of the optimum radius / agreement with SLSQP.

Run: ``python bench/run_all.py optimize`` (add ``--quick`` to skip the Book study solves).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _book():
    from flexdyn.optimize import load_study

    return load_study(ROOT / "examples" / "book_arm_optimize.yaml")


def _eig_fd(design, x, region, roots, rel, richardson=False):
    from flexdyn.analysis.eigenvalues import eigenvalues

    def at(y):
        v = eigenvalues(design.chain(y), region=region).values
        return np.array([v[np.argmin(np.abs(v - z))] for z in roots])
    G = np.zeros((roots.size, design.n), complex)
    for i in range(design.n):
        h = rel * abs(x[i])
        e = np.zeros(design.n)
        e[i] = h
        if richardson:
            G[:, i] = (8 * (at(x + e) - at(x - e)) - (at(x + 2 * e) - at(x - 2 * e))) / (12 * h)
        else:
            G[:, i] = (at(x + e) - at(x - e)) / (2 * h)
    return G


def gradients():
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.analysis.frequencies import natural_frequencies
    from flexdyn.optimize.sensitivity import contour_gradients, frequency_gradients

    st = _book()
    d, x = st.design, st.design.start
    region = st.constraints[0].region
    ev = eigenvalues(d.chain(x), region=region)
    up = [i for i, z in enumerate(ev.values) if z.imag >= 0]
    roots = ev.values[up]
    ref = _eig_fd(d, x, region, roots, 3e-4, richardson=True)
    rows = []
    t = time.perf_counter()
    G = np.array([s.gradient for s in contour_gradients(d, x, ev.values, region=region,
                                                        indices=up)])
    rows.append(("contour form (implicit)", time.perf_counter() - t, G))
    t = time.perf_counter()
    F = _eig_fd(d, x, region, roots, 1e-5)
    rows.append(("peer: central differences of the search", time.perf_counter() - t, F))
    print("Book arm, closed-loop eigenvalue gradients (2 roots x 6 variables); reference: "
          "Richardson differences of the certified search")
    print(f"{'method':42s} {'time [s]':>9s} {'max rel. error':>15s} {'time ratio':>10s}")
    base = rows[1][1]
    for name, sec, g in rows:
        err = np.max(np.abs(g - ref)) / np.max(np.abs(ref))
        print(f"{name:42s} {sec:9.3f} {err:15.2e} {sec / base:10.3f}")
    f = natural_frequencies(d.chain(x, "free"), count=2)
    rows = []
    for method in ("energy", "contour"):
        t = time.perf_counter()
        ((g, _),) = frequency_gradients(d, x, f, [1], variant="free", method=method)
        rows.append((f"{method} form", time.perf_counter() - t, g))
    t = time.perf_counter()
    fd = []
    for i in range(d.n):
        h = 1e-4 * abs(x[i])
        e = np.zeros(d.n)
        e[i] = h
        fd.append((natural_frequencies(d.chain(x + e, "free"), count=1).omega[0]
                   - natural_frequencies(d.chain(x - e, "free"), count=1).omega[0]) / (2 * h))
    fd = np.array(fd)
    rows.append(("peer: central differences (certified)", time.perf_counter() - t, fd))
    print("\nBook arm, first free frequency gradient (6 variables); reference: the peer")
    print(f"{'method':42s} {'time [s]':>9s} {'max rel. diff.':>15s} {'time ratio':>10s}")
    base = rows[-1][1]
    for name, sec, g in rows:
        err = np.max(np.abs(g - fd)) / np.max(np.abs(fd))
        print(f"{name:42s} {sec:9.3f} {err:15.2e} {sec / base:10.3f}")


def solvers(quick):
    import tempfile

    from flexdyn.optimize import load_study, optimize

    tmp = Path(tempfile.mkdtemp())
    (tmp / "tube.yaml").write_text(
        "boundary: {left: clamped, right: free}\nelements:\n  - {type: beam, length: 1.0, "
        "section: {shape: tube, outer_radius: 0.05, wall: 0.005}, material: {E: 70e9, "
        "G: 26e9, density: 2700}}\n")
    (tmp / "s.yaml").write_text(
        "model: tube.yaml\nvariables:\n  - {path: 'elements[0].section.outer_radius', lower: "
        "0.005, upper: 0.1, start: 0.05}\nlinks:\n  - {path: 'elements[0].section.wall', of: "
        "'elements[0].section.outer_radius', factor: 0.1}\nobjective: {minimize: mass}\n"
        "constraints:\n  - {frequency: 1, min: 200.0}\n")
    b1 = 1.8751040687119611
    r_star = 200.0 / (b1**2 * math.sqrt(70e9 * (1 - 0.9**4) / (4 * 2700 * 0.19)))
    print("\nOptimizers: tube (closed form) and the Book study (agreement with SLSQP)")
    print(f"{'study':10s} {'method':13s} {'time [s]':>9s} {'iterations':>10s} {'error':>10s}")
    for method in ("slsqp", "ipopt", "trust-constr"):
        st = load_study(tmp / "s.yaml").with_changes(method=method)
        t = time.perf_counter()
        r = optimize(st)
        sec = time.perf_counter() - t
        err = abs(r.variables["elements[0].section.outer_radius"] / r_star - 1)
        print(f"{'tube':10s} {method:13s} {sec:9.2f} {r.iterations:10d} {err:10.1e}")
    if quick:
        return
    ref = None
    for method in ("slsqp", "ipopt", "trust-constr"):
        st = _book().with_changes(method=method)
        t = time.perf_counter()
        r = optimize(st)
        sec = time.perf_counter() - t
        x = np.array(list(r.variables.values()))
        ref = x if ref is None else ref
        err = float(np.max(np.abs(x / ref - 1)))
        print(f"{'Book':10s} {method:13s} {sec:9.2f} {r.iterations:10d} {err:10.1e}  "
              f"{r.status}, {r.objective:.8f} kg")


def main():
    quick = "--quick" in sys.argv
    gradients()
    solvers(quick)


if __name__ == "__main__":
    main()
