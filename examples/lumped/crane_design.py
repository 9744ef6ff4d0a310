"""From energies to a tested controller: the 5 m overhead-crane move of Gans (2015) §8.3.1.

Run:  .venv/bin/python examples/lumped/crane_design.py [--plot out.png]

1. Write T, V and the rate of work of the motor-driven crane (cart M, bob m, rod l,
   wheel radius r, DC motor K, R without inductance).
2. Derive the equations of motion, linearize at the rest state.
3. Check controllability, place fourth-order Butterworth poles (radius 1).
4. Simulate the *nonlinear* crane with the linear control, with and without tanh limiting.
"""

import argparse

import numpy as np
import sympy as sp

from flexdyn.control import TanhLimiter, butterworth_poles, controllability, place
from flexdyn.control.simulate import StateFeedback, simulate_closed_loop
from flexdyn.lumped import DCMotor
from flexdyn.lumped.lagrangian import TIME as t
from flexdyn.lumped.lagrangian import derive_equations, dynamicsymbols, motor_torque


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", help="write the limited run's figure to this PNG")
    args = ap.parse_args(argv)

    M, m, l, r, g = 100.0, 50.0, 2.0, 0.4, 9.81          # Table 8.1
    motor = DCMotor(K=0.868, R=4.0)
    y, th = dynamicsymbols("y theta")
    e, tau = sp.symbols("e tau")
    T = (M + m) * y.diff(t) ** 2 / 2 + m * l * sp.cos(th) * y.diff(t) * th.diff(t) \
        + m * l**2 * th.diff(t) ** 2 / 2
    V = -m * g * l * sp.cos(th)
    wheel = -y.diff(t) / r                                  # v = -ω r (Eq. 3.33)
    crane = derive_equations(T=T, V=V, work_rate=tau * wheel, coordinates=[y, th], inputs=[e],
                             forces={tau: motor_torque(motor, voltage=e, shaft_rate=wheel)},
                             name="overhead crane")
    for line in crane.equations_text():
        print(line)
    model = crane.numeric()
    lin = model.linearize(np.zeros(4), [0.0])
    print("open-loop eigenvalues:", np.round(np.linalg.eigvals(lin.A), 6))
    print("controllability:", controllability(lin.A, lin.B).describe())
    gain = place(lin.A, lin.B, poles=butterworth_poles(4, radius=1.0))
    print("gains:", np.round(gain, 4))
    for limiter in (None, TanhLimiter(180.0)):
        run = simulate_closed_loop(plant=model, x0=[-5.0, 0, 0, 0], t_span=(0, 30),
                                   feedback=StateFeedback(gain=gain, limiter=limiter),
                                   state_names=lin.state_names, input_names=("e",),
                                   title="5 m crane move")
        pk = run.peak("e")
        label = "tanh-limited" if limiter else "unlimited"
        print(f"{label:>12}: peak voltage {pk.value:8.2f} V at t = {pk.time:.3f} s, "
              f"max angle {np.degrees(run.max_abs('theta')):.2f} deg")
    if args.plot:
        run.plot(states=["y", "theta"], degrees=["theta"], limit=180.0).savefig(args.plot)
        print("wrote", args.plot)


if __name__ == "__main__":
    main()
