"""Transfer-matrix core benchmarks (issue: foundation).

1. First 50 natural frequencies of a 10-element stepped beam: flexdyn (certified) vs a
   finite-element model with scipy.linalg.eigh (Hermite cubic, consistent mass) at
   several meshes. Error = max relative error of the 50 frequencies against the
   mpmath 60-digit transfer-matrix determinant (roots bracketed to 1e-12).
2. Frequency response of a 10-element chain at 10^5 frequencies: library call and the
   whole ``flexdyn frf ... --json`` command.
3. ``flexdyn frequencies cantilever.yaml --count 100 --json`` wall time.

Run: ``python bench/run_all.py tmm`` (or ``make bench``).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.model import Beam, Chain

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.reference import fe, mp_tmm  # noqa: E402


def stepped(n=10):
    return Chain([Beam(length=0.1, EI=1.0 + 0.15 * i, mass_per_length=1.0 + 0.05 * i)
                  for i in range(n)], left="clamped", right="free")


def best_of(fn, repeat=3):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def reference_error(chain, omega):
    """Largest relative distance to a certified root of the 60-digit determinant."""
    worst = 0.0
    for w in omega:
        rel = 1e-13
        while not mp_tmm.brackets_root(chain, w, rel=rel):
            rel *= 10
            if rel > 1:
                break
        worst = max(worst, rel)
    return worst


def main():
    chain = stepped()
    t_fd, res = best_of(lambda: natural_frequencies(chain, count=50))
    ref = res.omega
    err_fd = reference_error(chain, ref)
    rows = [("flexdyn (certified)", t_fd, err_fd, 1.0)]
    for per in (4, 16, 64):
        t_fe, f = best_of(lambda: fe.frequencies(chain, per_member=per))
        err = float(np.max(np.abs(f[:50] / ref - 1))) if f.size >= 50 else float("nan")
        rows.append((f"FE scipy eigh, {per} el/member ({10 * per * 2} dof)", t_fe, err,
                     t_fe / t_fd))
    print("First 50 natural frequencies, 10-element stepped cantilever")
    print(f"{'method':44s} {'time [s]':>9s} {'max rel err':>12s} {'time/flexdyn':>12s}")
    for name, t, e, r in rows:
        print(f"{name:44s} {t:9.4f} {e:12.1e} {r:12.2f}")

    omega = np.linspace(0.1, 5000.0, 100_000)
    t_frf, _ = best_of(lambda: frequency_response(chain, input="right:V", output="right:w",
                                                  omega=omega))
    with tempfile.TemporaryDirectory() as d:
        model = Path(d) / "chain.yaml"
        lines = ["name: stepped", "boundary: {left: clamped, right: free}", "elements:"]
        lines += [f"  - {{type: beam, length: 0.1, EI: {1.0 + 0.15 * i}, mass_per_length: "
                  f"{1.0 + 0.05 * i}}}" for i in range(10)]
        model.write_text("\n".join(lines) + "\n")
        cant = Path(d) / "cantilever.yaml"
        cant.write_text("boundary: {left: clamped, right: free}\nelements:\n"
                        "  - {type: beam, length: 1, EI: 1, mass_per_length: 1}\n")
        env = dict(os.environ, MPLBACKEND="Agg")

        def cmd(args):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "flexdyn", *args], check=True, env=env,
                           stdout=subprocess.DEVNULL)
            return time.perf_counter() - t
        t_cli = min(cmd(["frf", str(model), "--input", "right:V", "--output", "right:w",
                         "--omega", "0.1:5000:100000", "--json"]) for _ in range(3))
        t_freq = min(cmd(["frequencies", str(cant), "--count", "100", "--json"])
                     for _ in range(3))
    print("\nFrequency response, 10-element chain, 10^5 frequencies")
    print(f"{'what':44s} {'time [s]':>9s} {'target [s]':>10s}")
    print(f"{'frequency_response() call':44s} {t_frf:9.3f} {'':>10s}")
    print(f"{'flexdyn frf ... --json (whole command)':44s} {t_cli:9.3f} {1.0:10.1f}")
    print(f"{'flexdyn frequencies --count 100 --json':44s} {t_freq:9.3f} {2.0:10.1f}")


if __name__ == "__main__":
    main()
