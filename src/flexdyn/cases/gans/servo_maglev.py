"""S1 servo (Ex. 8.5, 9.1, 10.1) and S2 magnetic suspension (Ex. 3.16, 8.6, 11.2)."""

from __future__ import annotations

import numpy as np
import sympy as sp

from flexdyn.cases.gans.result import CaseResult
from flexdyn.cases.gans.systems import (G, ROTOMAG, TABLE_8_2, TABLE_11_1, eig_sorted, maglev,
                                        maglev_equilibrium, servo)
from flexdyn.control import (butterworth_poles, combined_system, observer_gain, place,
                             reference_dynamics)
from flexdyn.control.simulate import (LinearObserver, StateFeedback, reference_from_dynamics,
                                      simulate_closed_loop)
from flexdyn.lumped.motor import RPM, DCMotor

__all__ = ["servo_case", "maglev_case"]


def servo_case() -> CaseResult:
    """S1 servo: motor from nameplate, Ex. 8.5 move, Ex. 9.1 observer, Ex. 10.1 tracking."""
    motor = DCMotor.from_nameplate(voltage=180, speed=1500 * RPM, power=1500, current=11)
    nums: dict = {
        "Rotomag back emf e_b [V]": 1500 / 11,
        "Rotomag K [V s]": motor.K,
        "Rotomag R [ohm]": motor.R,
        "Rotomag no-load speed [rad/s]": motor.no_load_speed(180),
    }
    # Ex. 8.5: K = 0.868, R = 4, I = 10, poles -1 ± j, move π/2
    nm = servo(I=10.0, K=ROTOMAG["K"], R=ROTOMAG["R"])
    lin = nm.linearize(np.zeros(2), [0.0])
    g = place(lin.A, lin.B, poles=[-1 + 1j, -1 - 1j])
    move = simulate_closed_loop(plant=nm, x0=[-np.pi / 2, 0.0], t_span=(0, 10),
                                feedback=StateFeedback(gain=g), state_names=lin.state_names,
                                input_names=("e",), title="Ex. 8.5: servo moving π/2")
    nums["Ex 8.5 gains g"] = g
    nums["Ex 8.5 e(0) [V]"] = move.u[0, 0]
    nums["Ex 8.5 settling time 2% [s]"] = move.settling_time("theta", target=0.0)
    # Ex. 9.1: K = alpha = 1 (I = R = 1), gain poles BW4 upper/lower, observer the others
    nm1 = servo(I=1.0, K=1.0, R=1.0)
    lin1 = nm1.linearize(np.zeros(2), [0.0])
    p4 = butterworth_poles(4, radius=1.0)
    g1 = place(lin1.A, lin1.B, poles=p4[[0, 3]])
    c = np.array([1.0, 0.0])
    k1 = observer_gain(lin1.A, c, poles=p4[[1, 2]])
    cs = combined_system(lin1.A, lin1.B, C=c, G=g1, K=k1)
    obs = simulate_closed_loop(plant=nm1, x0=[np.pi / 20, 0.0], t_span=(0, 15),
                               feedback=StateFeedback(gain=g1),
                               observer=LinearObserver(A=lin1.A, B=lin1.B, C=c, K=k1),
                               state_names=lin1.state_names, input_names=("e",),
                               title="Ex. 9.1: servo with a position observer")
    nums["Ex 9.1 gains g"] = g1
    nums["Ex 9.1 observer gains k (corrected)"] = k1
    nums["Ex 9.1 combined eigenvalues"] = cs.eigenvalues()
    nums["Ex 9.1 final estimate error"] = float(np.max(np.abs(obs.x[-1] - obs.xhat[-1])))
    # Ex. 10.1: track sin(2πt), poles -1 ± j
    w = 2 * np.pi
    Ar = np.array([[0, 1], [-w**2, 0]])
    des = reference_dynamics(lin.A, lin.B, C=c, G=g, A_r=Ar)
    track = simulate_closed_loop(plant=nm, x0=[0.0, 0.0], t_span=(0, 10),
                                 feedback=StateFeedback(gain=g, reference=reference_from_dynamics(
                                     Ar, x_r0=[0.0, w]), reference_gain=des.g_r),
                                 state_names=lin.state_names, input_names=("e",),
                                 title="Ex. 10.1: servo tracking sin 2πt")
    late = track.t > 8
    nums["Ex 10.1 reference gains g_r"] = des.g_r
    nums["Ex 10.1 max |E|"] = float(np.max(np.abs(des.E)))
    nums["Ex 10.1 tracking error after 8 s"] = float(np.max(np.abs(
        track.x[late, 0] - track.x_ref[late, 0])))
    figs = {
        "servo_move.png": lambda: move.plot(states=["theta"]),
        "servo_observer.png": lambda: obs.plot(states=["theta", "dtheta"]),
        "servo_tracking.png": lambda: track.plot(states=["theta"]),
    }
    return CaseResult(name="servo", title="S1 servo (Gans Ex. 8.5, 9.1, 10.1; §3.5.1 motor)",
                      numbers=nums, figures=figs,
                      results={"move": move, "observer": obs, "tracking": track},
                      notes=("Ex. 9.1: the book's k2 has a sign error and Table 9.1 is wrong "
                             "(docs/sources.md); the combined eigenvalues are the union of the "
                             "gain and observer poles (separation principle).",))


def _maglev_linear(model, z0):
    eq = maglev_equilibrium(model, z0)
    lin = model.linearize(eq.x, eq.u)
    return eq, lin


def maglev_case() -> CaseResult:
    """S2: Ex. 3.16 equilibrium, Table 8.2 / Ex. 8.6 linear control, Ex. 11.2 nonlinear."""
    p416 = TABLE_11_1
    nm4 = maglev(m=p416["m"], n=p416["n"], Cn=p416["Cn"], R=p416["R"], L=p416["L"])
    eq4, lin4 = _maglev_linear(nm4, p416["z0"])
    nums: dict = {"Ex 3.16 i0 [A]": eq4.x[2], "Ex 3.16 e0 [V]": eq4.u[0],
                  "Ex 3.16 eigenvalues": eig_sorted(lin4.A)}
    p = TABLE_8_2
    nm2 = maglev(m=p["m"], n=p["n"], Cn=p["Cn"], R=p["R"], L=p["L"])
    eq2, lin2 = _maglev_linear(nm2, p["z0"])
    nums["Table 8.2 eigenvalues"] = eig_sorted(lin2.A)
    g = place(lin2.A, lin2.B, poles=butterworth_poles(3, radius=10.0))
    nums["Ex 8.6 gains (BW3 rho=10)"] = g
    radii = np.linspace(1.0, 30.0, 59)
    gains = np.array([place(lin2.A, lin2.B, poles=butterworth_poles(3, radius=r)) for r in radii])
    runs = {}
    for z_start in (-0.45, -0.55):
        x0 = eq2.x.copy()
        x0[0] = z_start
        runs[z_start] = simulate_closed_loop(
            plant=nm2, x0=x0, t_span=(0, 3), feedback=StateFeedback(gain=g, x_eq=eq2.x,
                                                                    u_eq=eq2.u),
            state_names=lin2.state_names, input_names=("e",),
            title=f"Ex. 8.6: ball released at z = {z_start}")
        nums[f"Ex 8.6 from z={z_start}: final z"] = runs[z_start].x[-1, 0]
        nums[f"Ex 8.6 from z={z_start}: peak e [V]"] = runs[z_start].peak("e").value
    # Ex. 11.2: feedback linearization from 0.01 below the magnet (Table 11.1)
    from flexdyn.control.feedback_linearization import feedback_linearization

    x1, x2, x3 = sp.symbols("x1 x2 x3", real=True)
    m, C, n, L, R, z0 = (p416[k] for k in ("m", "Cn", "n", "L", "R", "z0"))
    i0 = float(eq4.x[2])
    fl = feedback_linearization(f=[x2, C * (i0 + x3) ** 2 / (m * (z0 + x1) ** n) - G,
                                   -R / L * x3], b=[0, 0, 1 / L], h=x1, states=[x1, x2, x3],
                                poles=butterworth_poles(3, radius=1.0))

    def plant_dev(t, x, u):
        return nm4.rhs(t, x + eq4.x, u + eq4.u)

    start = np.array([-0.01 - z0, 0.0, np.sqrt(m * G * 0.01**n / C) - i0])
    fl_run = simulate_closed_loop(plant=plant_dev, x0=start, t_span=(0, 15), feedback=fl,
                                  rtol=1e-10, atol=1e-12, state_names=("z'", "dz'", "i'"),
                                  input_names=("e'",),
                                  title="Ex. 11.2: feedback linearization from z = -0.01")
    nums["Ex 11.2 final z"] = fl_run.x[-1, 0] + z0
    nums["Ex 11.2 peak |e| [V]"] = float(np.max(np.abs(fl_run.u[:, 0] + eq4.u[0])))

    def gains_fig():
        from flexdyn.plotting.control import plot_sweep

        units = ("V/m", "V s/m", "V/A")      # gains on [z, dz, i]
        return plot_sweep(radii, {f"g{j + 1} [{units[j]}]": gains[:, j] for j in range(3)},
                          xlabel="pole-circle radius ρ [rad/s]", ylabel="gain [SI]",
                          title="Fig. 8.14: magnetic suspension gains vs ρ")

    figs = {"maglev_gains.png": gains_fig,
            "maglev_from_-0.45.png": lambda: runs[-0.45].plot(states=["z"]),
            "maglev_from_-0.55.png": lambda: runs[-0.55].plot(states=["z"]),
            "maglev_feedback_linearization.png": lambda: fl_run.plot(states=["z'"])}
    return CaseResult(name="maglev",
                      title="S2 magnetic suspension (Gans Ex. 3.16, Table 8.2, Ex. 8.6, 11.2)",
                      numbers=nums, figures=figs, results={"runs": runs, "fl": fl_run},
                      notes=("eigenvalues ±sqrt(n g/|z0|), -R/L (the printed sqrt(R/-z0) is "
                             "wrong, docs/sources.md); the book's voltages imply Cn = 0.1, the "
                             "z trajectories do not depend on Cn.",))
