"""Feed-forward benchmarks (issue 5): the paper's link in both readings of its moduli.

Cases (each a full :func:`flexdyn.feedforward.study.run_study` on the 100-element FE plant):

1. printed moduli (E = 200e6), eq. (25) as printed, matched pole-zero, eps auto (paper);
2. printed moduli, static-correction form (no unit-circle zeros, no eps);
3. steel (E = 200e9) with the paper's Ts = 0.005 s and (25) as printed;
4. steel, static form, Ts = 0.005 s (three of the four modes above Nyquist);
5. steel with the motion time and Ts scaled by 1/sqrt(1000) and the PD gains scaled to
   match (kp x 1000, kd x sqrt(1000)): the same dimensionless problem as case 1.

The reference is 0.5 m in 1.5 s (cases 1-4).

Prints one table row per case: RMS tip errors on the FE plant, the acceptance ratio
RMS(PD alone)/RMS(steering + PD), eps, k_pre, G~ vs FE, modal vs TMM frequencies, time.

Run: ``python bench/run_all.py feedforward`` (or ``make bench``).
"""

from __future__ import annotations

import math
import time

from flexdyn.cases.macchelli import PAPER_PD, macchelli_reference, macchelli_settings
from flexdyn.errors import NumericalError
from flexdyn.feedforward.study import run_study

METHODS = ("steering", "steering_zoh", "stable_inversion", "dcp", "zpetc", "feedback")


def _cases():
    # every case with the paper's tip PD (kp = 0.55, kd = 0.001) as its loop
    k = math.sqrt(1000.0)
    pd = (PAPER_PD,)
    yield "1 printed, (25), matched", macchelli_settings(reading="printed", methods=METHODS,
                                                        loops=pd)
    yield "2 printed, static form", macchelli_settings(reading="printed", form="static",
                                                      methods=METHODS, loops=pd)
    yield "3 steel, (25), Ts=5 ms", macchelli_settings(reading="steel", methods=METHODS,
                                                      loops=pd)
    # (the ZOH model of this case has unstable zeros at 1 + 2.5e-5: no steering_zoh)
    yield "4 steel, static, Ts=5 ms", macchelli_settings(
        reading="steel", form="static", methods=tuple(m for m in METHODS if m != "steering_zoh"),
        loops=pd)
    yield "5 steel, time-scaled", macchelli_settings(
        reading="steel", methods=METHODS, reference=macchelli_reference(time_scale=1 / k),
        sampling_time=0.005 / k, settle=2.0 / k,
        loops=({"kind": "tip_pd", "kp": PAPER_PD["kp"] * 1000, "kd": PAPER_PD["kd"] * k},))


def main():
    head = (f"{'case':<26} {'steer+PD':>10} {'steer':>10} {'steer_zoh':>10} {'dcp':>10} "
            f"{'zpetc':>9} {'PD alone':>10} {'ratio':>7} {'eps':>10} {'k_pre':>6} "
            f"{'G~/FE':>8} {'f vs TMM':>8} {'rho(PD)':>10} {'time':>6}")
    print("RMS tip error on the FE plant [m]; ratio = RMS(PD alone)/RMS(steering + PD)")
    print(head)
    for name, settings in _cases():
        t = time.perf_counter()
        try:
            st = run_study(settings=settings)
        except NumericalError as exc:
            print(f"{name:<26} failed after {time.perf_counter() - t:.1f} s: {exc}")
            continue
        el = time.perf_counter() - t

        def r(m, fb):
            try:
                return st.metric(m, loop=st.default_loop if fb else None).rms_error
            except KeyError:
                return float("nan")

        loop = st.loops.get(st.default_loop, {})

        print(f"{name:<26} {r('steering', True):10.3e} {r('steering', False):10.3e} "
              f"{r('steering_zoh', False):10.3e} {r('dcp', False):10.3e} "
              f"{r('zpetc', False):9.2e} {r('feedback', True):10.3e} {st.rms_ratio():7.1f} "
              f"{st.epsilon:10.3g} {st.design.k_pre:6d} {st.validation.rel_rms_total:8.2e} "
              f"{st.frequencies.modal_vs_tmm.max():8.1e} {loop.get('spectral_radius', float('nan')):10.7f} "
              f"{el:6.1f}")
    print("\nconvergence of G~ to the transfer-matrix FRF (dimensionless; same for both readings):")
    print(st.convergence.table() if st.convergence is not None else "")


if __name__ == "__main__":
    main()
