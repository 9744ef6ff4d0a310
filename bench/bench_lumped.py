"""Timings of the lumped/control building blocks (run: .venv/bin/python bench/bench_lumped.py).

Each line: what, problem size, best-of-N wall time. Nothing is asserted; the numbers show
where time goes (sympy derivations and stiff simulations dominate, linear algebra is cheap).
"""

from __future__ import annotations

import time

import numpy as np


def best(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    from flexdyn.control import butterworth_poles, controllability, place
    from flexdyn.control.simulate import StateFeedback, simulate_closed_loop
    from flexdyn.lumped import MCKSystem, frf, impulse_matrix, modal_analysis
    from flexdyn.lumped.chains import planar_chain

    rows = []
    for n in (10, 100, 400):
        s = MCKSystem.from_chain(masses=np.ones(n), springs=np.ones(n))
        s = s.with_damping(0.01 * s.K)
        rows.append((f"modal_analysis, proportional chain", n, best(lambda: modal_analysis(s))))
    s = MCKSystem.from_chain(masses=np.ones(50), springs=np.ones(50), dampers=[0.1] + [0] * 49)
    w = np.linspace(0.01, 2.0, 2000)
    rows.append(("frf, 2000 frequencies, non-proportional", 50, best(lambda: frf(s, omega=w))))
    t = np.linspace(0, 100, 2001)
    rows.append(("impulse_matrix, expm stepping, 2001 times", 50,
                 best(lambda: impulse_matrix(s, t=t))))
    A = np.diag(np.ones(9), 1)
    A[-1] = np.linspace(-1, 1, 10)
    b = np.zeros(10)
    b[-1] = 1
    rows.append(("place_siso (balanced Ackermann + verification)", 10,
                 best(lambda: place(A, b, poles=butterworth_poles(10, radius=2.0)))))
    rows.append(("controllability staircase", 10, best(lambda: controllability(A, b))))
    rows.append(("planar_chain derivation (sympy)", 3,
                 best(lambda: planar_chain(masses=[1] * 3, lengths=[1] * 3, g=1), repeat=1)))
    chain = planar_chain(masses=[1] * 3, lengths=[1] * 3, g=1)
    rows.append(("numeric model (lambdify with cse)", 3, best(lambda: chain.numeric(),
                                                               repeat=1)))
    from flexdyn.cases.gans.systems import TABLE_8_1, crane

    nm = crane(**TABLE_8_1, L=0.01)
    lin = nm.linearize(np.zeros(5), [0.0])
    g = place(lin.A, lin.B, poles=butterworth_poles(5, radius=1.0))
    rows.append(("nonlinear 5-D crane, 30 s closed loop (LSODA)", 5, best(
        lambda: simulate_closed_loop(plant=nm, x0=[-5, 0, 0, 0, 0], t_span=(0, 30),
                                     feedback=StateFeedback(gain=g)))))
    width = max(len(r[0]) for r in rows)
    for what, n, sec in rows:
        print(f"{what:<{width}}  n={n:<4d} {sec * 1e3:10.2f} ms")


if __name__ == "__main__":
    main()
