"""Print the frame-graph reference table: mp_graph's lowest modes of every case of
graph_cases, the OpenSees peer's converged values and their differences (tests only).

    python -m tests.reference.graph_report [--spatial] [n_modes] [case ...]

(``--spatial``: the SPATIAL_CASES with mp_graph3d and the 3-D OpenSees model.)
"""

from __future__ import annotations

import sys
import time

import mpmath as mp

from tests.reference import graph_cases as C
from tests.reference import mp_graph as G
from tests.reference import mp_graph3d as G3
from tests.reference import opensees_peer as P


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    spatial = "--spatial" in argv
    argv = [a for a in argv if a != "--spatial"]
    n = int(argv.pop(0)) if argv and argv[0].isdigit() else 12
    cases = C.SPATIAL_CASES if spatial else C.CASES
    ref = G3 if spatial else G
    peer_fn = P.converged_frequencies3d if spatial else P.converged_frequencies
    names = argv or list(cases)
    peer = P.available()
    if not peer:
        print(f"(OpenSees peer unavailable: {P.why_unavailable()})")
    for name in names:
        t = time.perf_counter()
        f = ref.case_frequencies(name, n)
        t_mp = time.perf_counter() - t
        line = f"{name}: rigid {ref.case_rigid_modes(name)}, {ref.__name__.split('.')[-1]} {t_mp:.2f} s"
        if peer:
            t = time.perf_counter()
            r = peer_fn(cases[name], n)
            line += f", OpenSees {time.perf_counter() - t:.2f} s (rigid {r.n_rigid})"
        print(line)
        print(f"  {'mode':>4} {'mp_graph omega [rad/s]':>32}" +
              (f" {'OpenSees (extrap.)':>20} {'est. err':>9} {'diff':>9}" if peer else ""))
        for i, w in enumerate(f):
            row = f"  {i + 1:4d} {mp.nstr(w, 28):>32}"
            if peer and i < len(r.frequencies):
                x, e = r.frequencies[i], r.errors[i]
                row += f" {x:20.12f} {e / float(w):9.1e} {(x - float(w)) / float(w):9.1e}"
            print(row)


if __name__ == "__main__":
    main()
