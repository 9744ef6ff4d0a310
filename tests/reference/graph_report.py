"""Print the frame-graph reference table: mp_graph's lowest modes of every case of
graph_cases, the OpenSees peer's converged values and their differences (tests only).

    python -m tests.reference.graph_report [n_modes] [case ...]
"""

from __future__ import annotations

import sys
import time

import mpmath as mp

from tests.reference import graph_cases as C
from tests.reference import mp_graph as G
from tests.reference import opensees_peer as P


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    n = int(argv.pop(0)) if argv and argv[0].isdigit() else 12
    names = argv or list(C.CASES)
    peer = P.available()
    if not peer:
        print(f"(OpenSees peer unavailable: {P.why_unavailable()})")
    for name in names:
        t = time.perf_counter()
        f = G.case_frequencies(name, n)
        t_mp = time.perf_counter() - t
        line = f"{name}: rigid {G.case_rigid_modes(name)}, mp_graph {t_mp:.2f} s"
        if peer:
            t = time.perf_counter()
            r = P.converged_frequencies(C.CASES[name], n)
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
