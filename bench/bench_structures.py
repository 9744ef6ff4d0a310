"""Structures (issue 14): flexdyn's certified frequencies against converged OpenSees, side by side.

Cases (``tests/reference/graph_cases.py``): the two-bay portal, the three-appendage
spacecraft and the pinned triangle as planar frames; the portal and the spacecraft as
space frames. Per case, in one run on the same machine:

* flexdyn: ``natural_frequencies(structure, count=10)`` (library call, best of 3), its
  largest relative error against the 40-digit graph reference
  (``tests/reference/mp_graph.py`` / ``mp_graph3d.py``, which share no code with flexdyn);
* OpenSees (elasticBeamColumn, consistent mass): 8, 16, 32 and 64 elements per member
  and Richardson extrapolation (``tests/reference/opensees_peer.py``, in a child process);
  its time is the sum of the four levels' solves as measured in this process, its error
  against the same reference;
* ratio: OpenSees time / flexdyn time.

Run: ``python bench/run_all.py structures``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from flexdyn.analysis import natural_frequencies  # noqa: E402
from tests.analysis.test_structures import spatial_structure_of, structure_of  # noqa: E402
from tests.reference import graph_cases as gc  # noqa: E402
from tests.reference import mp_graph, mp_graph3d, opensees_peer  # noqa: E402

N = 10
REPEAT = 3


def _best(fn):
    best, out = np.inf, None
    for _ in range(REPEAT):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    print(f"{'case':34s} {'flexdyn [s]':>11s} {'error':>9s} {'OpenSees [s]':>12s} "
          f"{'OS error':>9s} {'ratio':>7s}")
    cases = [(n, False) for n in ("two_bay_portal", "tri_spacecraft", "triangle_pinned")] + \
        [(n, True) for n in ("portal_3d", "tri_spacecraft_3d")]
    peer = opensees_peer.available()
    for name, spatial in cases:
        s = spatial_structure_of(name) if spatial else structure_of(name)
        t, f = _best(lambda: natural_frequencies(s, count=N))
        case = gc.spatial_case(name) if spatial else gc.case(name)
        ref = np.array([float(r) for r in (mp_graph3d.frequencies(case, N) if spatial
                                           else mp_graph.frequencies(case, N))])
        err = float(np.max(np.abs(f.omega / ref - 1)))
        if peer:
            t0 = time.perf_counter()
            conv = (opensees_peer.converged_frequencies3d if spatial else
                    opensees_peer.converged_frequencies)(case, n_modes=N)
            t_os = time.perf_counter() - t0
            os_err = float(np.max(np.abs(np.asarray(conv.frequencies[:N]) / ref - 1)))
            print(f"{name + (' (3-D)' if spatial else ' (2-D)'):34s} {t:11.3f} {err:9.1e} "
                  f"{t_os:12.3f} {os_err:9.1e} {t_os / t:7.2f}", flush=True)
        else:
            print(f"{name:34s} {t:11.3f} {err:9.1e} {'-':>12s} {'-':>9s} {'-':>7s}  "
                  f"({opensees_peer.why_unavailable()})", flush=True)


if __name__ == "__main__":
    main()
