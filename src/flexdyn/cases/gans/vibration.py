"""Modal cases: building (Tables 4.2, 4.3), four-DOF chain with accelerometer (Table 5.1),
quarter car, double and triple pendulum (Ex. 6.10)."""

from __future__ import annotations

import numpy as np

from flexdyn.cases.gans.result import CaseResult
from flexdyn.cases.gans.systems import eig_sorted
from flexdyn.lumped import (MCKSystem, frf, harmonic_response, impulse_matrix,
                            modal_analysis)
from flexdyn.lumped.chains import planar_chain

__all__ = ["building_case", "accelerometer_case", "quarter_car_case", "double_pendulum_case",
           "triple_pendulum_case"]


def building_case() -> CaseResult:
    """Ex. 4.2: ten storeys, m = k = 1, C = 2ηK with η = 0.01, ground forcing k y_G e1."""
    base = MCKSystem.from_chain(masses=[1.0] * 10, springs=[1.0] * 10, name="building",
                                B=np.eye(10)[:, :1])
    s = base.with_damping(0.02 * base.K)
    r = modal_analysis(s)
    V1 = r.modes / r.modes[0]  # the book scales modes to a unit first component
    alpha = np.linalg.solve(V1, np.eye(10)[:, 0])
    z = r.zeta
    peaks = np.abs(alpha) / (r.omega**2 * 2 * z * np.sqrt(1 - z**2))
    floors = np.abs(harmonic_response(s, omega=[r.omega[0]], force=[1.0])[0])
    w = np.linspace(0.05, 2.2, 3000)
    res = frf(s, omega=w, modal=r)
    nums = {"omega / sqrt(k/m)": r.omega, "alpha_i (x1e-3)": alpha * 1e3,
            "Table 4.2 peak modal amplitudes": peaks,
            "Table 4.3 floor amplitudes at omega_1": floors}
    figs = {"building_frf.png": lambda: res.plot(),
            "building_modes.png": lambda: r.plot(modes=[0, 1, 2, 3])}
    return CaseResult(name="building", title="Ten-storey building (Gans Ex. 4.2, Tables 4.1-4.3)",
                      numbers=nums, figures=figs, results={"modal": r, "frf": res})


def accelerometer_case() -> CaseResult:
    """Ex. 4.3a / 5.1: fixed-free chain of four, then an accelerometer μ = 0.02, κ = 50."""
    four = MCKSystem.from_chain(masses=[1] * 4, springs=[1] * 4, name="four-DOF chain")
    r4 = modal_analysis(four)
    nums: dict = {"four-DOF omega": r4.omega, "four-DOF K0(4,4)": four.K[3, 3]}
    results = {"four": r4}
    for eta in (0.1, 0.02):
        c = 2 * eta
        s = MCKSystem.from_chain(masses=[1, 1, 1, 1, 0.02], springs=[1, 1, 1, 1, 50],
                                 dampers=[c, c, c, c, 0], B=np.eye(5)[:, :1],
                                 name=f"accelerometer eta={eta}")
        r = modal_analysis(s)
        nums[f"eta={eta}: natural frequencies"] = r.omega
        nums[f"eta={eta}: damping ratios"] = r.zeta
        results[eta] = (s, r)
    s02, r02 = results[0.02]
    w = np.linspace(0.05, 2.5, 2500)
    sensor = frf(s02, omega=w, outputs=[[0, 0, 0, -1, 1]], output_names=["y5 - y4"], modal=r02)
    t = np.linspace(0, 60, 1201)
    h = impulse_matrix(results[0.1][0], t=t, modal=results[0.1][1])[:, :, 0]

    def impulse_fig():
        from flexdyn.plotting.lumped import plot_time_histories

        return plot_time_histories(t, {f"y{i + 1}": h[:, i] for i in range(5)},
                                   title="Ex. 4.3a-type blow at mass 1 (eta = 0.1)",
                                   ylabel="displacement per unit impulse [m/(N s)]")

    figs = {"accelerometer_signal.png": lambda: sensor.plot(),
            "accelerometer_impulse.png": impulse_fig}
    return CaseResult(name="accelerometer",
                      title="Four-DOF chain with an accelerometer (Gans Ex. 5.1, Table 5.1)",
                      numbers=nums, figures=figs, results=results,
                      notes=("K0(4,4) = 1 for the fixed-free chain (printed 2).",))


def quarter_car_case() -> CaseResult:
    """Quarter car: m1 = 0.194, m2 = 2.479 lb s²/in, k1 = 1198, k3 = 143 lb/in, c3 = 15.06."""
    s = MCKSystem.from_chain(masses=[0.194, 2.479], springs=[1198, 143], dampers=[0, 15.06],
                             B=[[1198.0], [0.0]], name="quarter car")
    s = MCKSystem(M=s.M, K=s.K, C=s.C, B=s.B, name="quarter car", dofs=("wheel", "body"))
    r = modal_analysis(s)
    res = frf(s, omega=np.logspace(0, 2.5, 1500), modal=r)
    nums = {"eigenvalues": r.eigenvalues, "natural frequencies [rad/s]": r.omega,
            "damping ratios": r.zeta, "proportional damping": r.proportional}
    return CaseResult(name="quarter-car", title="Quarter car (Gans Ch. 4/6 example)",
                      numbers=nums, figures={"quarter_car_frf.png": lambda: res.plot()},
                      results={"modal": r, "frf": res},
                      notes=("FRF input: road displacement through the tyre (force k1 y_road).",))


def _pendulum_modes(n, masses, lengths, actuated=()):
    s = planar_chain(masses=masses, lengths=lengths, g=1.0, com=[1.0] * n, reference="down",
                     actuated=actuated)
    nm = s.numeric()
    lin = nm.linearize(np.zeros(2 * n), np.zeros(len(actuated)))
    return s, nm, lin


def double_pendulum_case() -> CaseResult:
    """Unit double pendulum (modes, periods) and Ex. 6.10 (m1 = 1, m2 = 2, l1 = 2, l2 = 1)."""
    from flexdyn.control.simulate import simulate_closed_loop

    s, nm, lin = _pendulum_modes(2, [1, 1], [1, 1])
    r = modal_analysis(lin.to_mck(name="double pendulum"))
    nums: dict = {"s^2": -r.omega**2, "modes (theta2/theta1)": r.modes[1] / r.modes[0],
                  "periods": 2 * np.pi / r.omega}
    _, _, lin2 = _pendulum_modes(2, [1, 2], [2, 1], actuated=(0,))
    nums["Ex 6.10 eigenvalues"] = eig_sorted(lin2.A)
    # nonlinear free motion from the first mode at small amplitude vs the linear mode
    amp = 0.01
    x0 = np.concatenate([amp * r.modes[:, 0] / r.modes[0, 0], [0, 0]])
    t = np.linspace(0, 3 * 2 * np.pi / r.omega[0], 601)
    run = simulate_closed_loop(plant=nm, x0=x0, t_span=(0, t[-1]), t_eval=t,
                               feedback=lambda tt, x: np.zeros(0), rtol=1e-10, atol=1e-13,
                               state_names=lin.state_names, title="double pendulum, mode 1")
    linear = np.outer(np.cos(r.omega[0] * t), x0[:2])
    nums["mode-1 motion: max |nonlinear - linear| / amplitude"] = float(
        np.max(np.abs(run.x[:, :2] - linear)) / amp)

    def fig():
        from flexdyn.plotting.lumped import plot_time_histories

        return plot_time_histories(t, {"theta1 nonlinear": run.x[:, 0],
                                       "theta2 nonlinear": run.x[:, 1],
                                       "theta1 linear mode": linear[:, 0],
                                       "theta2 linear mode": linear[:, 1]},
                                   title="Double pendulum released in mode 1 (0.01 rad)",
                                   ylabel="angle [rad]")

    return CaseResult(name="double-pendulum", title="Double pendulum (Gans §3.4, Ex. 6.10)",
                      numbers=nums, figures={"double_pendulum_mode1.png": fig,
                                             "double_pendulum_modes.png": lambda: r.plot()},
                      results={"modal": r, "run": run},
                      notes=("printed periods 11.6098 and 4.8089 are wrong (8.2094, 3.4004); "
                             "Ex. 6.10's -2.3407j is -2.03407j (docs/sources.md).",))


def triple_pendulum_case() -> CaseResult:
    """Identical triple pendulum: ω'⁶ − 9ω'⁴ + 18ω'² − 6 = 0 and its modes."""
    _, _, lin = _pendulum_modes(3, [1, 1, 1], [1, 1, 1])
    r = modal_analysis(lin.to_mck(name="triple pendulum"))
    nums = {"omega'": r.omega, "modes (unit first angle)": (r.modes / r.modes[0]).T,
            "characteristic polynomial roots": np.sqrt(np.sort(np.roots([1, -9, 18, -6]).real))}
    return CaseResult(name="triple-pendulum", title="Triple pendulum (Gans §4.1)",
                      numbers=nums, figures={"triple_pendulum_modes.png": lambda: r.plot()},
                      results={"modal": r})
