"""S3/S4 overhead crane and inverted pendulum (Gans §8.3.1, Ex. 8.7, §9.3, §10.3.3)."""

from __future__ import annotations

import numpy as np

from flexdyn.cases.gans.result import CaseResult
from flexdyn.cases.gans.systems import (G, ROTOMAG, TABLE_3_1, TABLE_8_1, TABLE_8_3, crane,
                                        eig_sorted)
from flexdyn.control import (TanhLimiter, butterworth_poles, combined_system, observer_gain,
                             place, place_with_zero_gain, reference_input)
from flexdyn.control.simulate import LinearObserver, StateFeedback, simulate_closed_loop

__all__ = ["crane_move_case", "inverted_pendulum_case", "crane_observer_case",
           "crane_quintic_case", "quintic_crane_reference"]

E0 = 180.0
"""Design voltage of the Rotomag motor [V] (Eq. 8.26)."""


def crane_move_case() -> CaseResult:
    """Table 3.1 eigenvalues; §8.3.1: 5 m move, BW4 ρ = 1, with and without tanh limiting."""
    nm31 = crane(**TABLE_3_1, K=ROTOMAG["K"], R=ROTOMAG["R"])
    lin31 = nm31.linearize(np.zeros(4), [0.0])
    nums: dict = {"Table 3.1 eigenvalues (r=0.3)": eig_sorted(lin31.A)}
    nm = crane(**TABLE_8_1, K=ROTOMAG["K"], R=ROTOMAG["R"])
    lin = nm.linearize(np.zeros(4), [0.0])
    g = place(lin.A, lin.B, poles=butterworth_poles(4, radius=1.0))
    nums["Table 8.1 gains (BW4 rho=1)"] = g
    runs = {}
    for label, lim in (("unlimited", None), ("tanh-limited", TanhLimiter(E0))):
        runs[label] = simulate_closed_loop(
            plant=nm, x0=[-5.0, 0, 0, 0], t_span=(0, 30),
            feedback=StateFeedback(gain=g, limiter=lim), state_names=lin.state_names,
            input_names=("e",), title=f"§8.3.1: 5 m crane move, {label} voltage")
        r = runs[label]
        nums[f"{label}: peak voltage [V]"] = r.peak("e").value
        nums[f"{label}: max |theta| [deg]"] = np.degrees(r.max_abs("theta"))
        nums[f"{label}: settling time of y (2%) [s]"] = r.settling_time("y", target=0.0)
    figs = {f"crane_move_{k}.png": (lambda k=k: runs[k].plot(states=["y", "theta"],
                                                            degrees=["theta"], limit=E0))
            for k in runs}
    return CaseResult(name="crane-move",
                      title="S3 overhead crane, 5 m move (Gans Table 3.1, §8.3.1, Eq. 8.26)",
                      numbers=nums, figures=figs, results=runs)


def _pendulum():
    nm = crane(**TABLE_8_3, K=ROTOMAG["K"], R=ROTOMAG["R"], L=ROTOMAG["L"], inverted=True)
    return nm, nm.linearize(np.zeros(5), [0.0])


def inverted_pendulum_case() -> CaseResult:
    """Ex. 8.7 strategies A (BW5 ρ = 1.7), B (keep the fast pole, ρ = 0.22), C (g5 = 0)."""
    nm, lin = _pendulum()
    lam = eig_sorted(lin.A)
    nums: dict = {"open-loop eigenvalues": lam}
    fast = float(lam.real.min())
    gA = place(lin.A, lin.B, poles=butterworth_poles(5, radius=1.7))
    pB = np.concatenate([[fast], butterworth_poles(5, radius=0.22)[[0, 1, 3, 4]]])
    gB = place(lin.A, lin.B, poles=pB)
    p4 = butterworth_poles(4, radius=0.22)
    gC, fifth = place_with_zero_gain(lin.A, lin.B, poles=p4, zero_index=4)
    runs = {}
    for name, g, T in (("A", gA, 20.0), ("B", gB, 200.0), ("C", gC, 200.0)):
        runs[name] = simulate_closed_loop(
            plant=nm, x0=[0, np.pi / 20, 0, 0, 0], t_span=(0, T), feedback=StateFeedback(gain=g),
            rtol=1e-10, atol=1e-12, state_names=lin.state_names, input_names=("e",),
            title=f"Ex. 8.7 strategy {name}")
        nums[f"strategy {name} gains"] = g
        nums[f"strategy {name} V_max [V]"] = runs[name].peak("e").value
        nums[f"strategy {name} e(0) [V]"] = runs[name].u[0, 0]
        nums[f"strategy {name} settling time of theta [s]"] = runs[name].settling_time(
            "theta", target=0.0)
    nums["strategy C fifth pole"] = fifth
    figs = {f"pendulum_strategy_{k}.png": (lambda k=k: runs[k].plot(
        states=["y", "theta"], degrees=["theta"])) for k in runs}
    return CaseResult(name="inverted-pendulum",
                      title="S4 inverted pendulum on a cart (Gans Ex. 8.7, Table 8.4)",
                      numbers=nums, figures=figs, results=runs,
                      notes=("Table 8.3 is printed with r = 0.4 but the book's numbers need "
                             "r = 0.3; strategy B's g1 is 0.0066008 (docs/sources.md).",
                             "V_max is the largest |e| of the nonlinear simulation (peak "
                             "located on the dense solution)."))


def crane_observer_case() -> CaseResult:
    """§9.3: high-inductance crane (r = 0.4), BW5 gains, observer on the cart position."""
    nm = crane(**TABLE_8_1, K=ROTOMAG["K"], R=ROTOMAG["R"], L=ROTOMAG["L"])
    lin = nm.linearize(np.zeros(5), [0.0])
    lam = eig_sorted(lin.A)
    fast = float(lam.real.min())
    c = np.array([1.0, 0, 0, 0, 0])
    g1 = place(lin.A, lin.B, poles=butterworth_poles(5, radius=1.0))
    op = np.array([fast, -10 + 1j, -10 - 1j, -2, -3])
    k = observer_gain(lin.A, c, poles=op)
    cs = combined_system(lin.A, lin.B, C=c, G=g1, K=k)
    nums: dict = {"open-loop eigenvalues": lam, "fast pole (exact)": fast,
                  "gains (BW5 rho=1)": g1, "observer gains k": k,
                  "combined eigenvalues": cs.eigenvalues()}
    g13 = place(lin.A, lin.B, poles=butterworth_poles(5, radius=1.3))
    obs = LinearObserver(A=lin.A, B=lin.B, C=c, K=k)
    runs = {}
    for label, xh0 in (("estimate-from-measurement", [5.0, 0, 0, 0, 0]),
                       ("estimate-zero", [0.0] * 5)):
        runs[label] = simulate_closed_loop(
            plant=nm, x0=[5.0, 0, 0, 0, 0], xhat0=xh0, t_span=(0, 200),
            feedback=StateFeedback(gain=g13), observer=obs, t_eval=np.linspace(0, 200, 8001),
            state_names=lin.state_names, input_names=("e",),
            title=f"§9.3: crane from y = 5 m with an observer ({label}), BW5 ρ = 1.3")
        r = runs[label]
        nums[f"{label}: peak voltage [V]"] = r.peak("e").value
        nums[f"{label}: max |theta| [deg]"] = np.degrees(r.max_abs("theta"))
        nums[f"{label}: settling time of y (2%) [s]"] = r.settling_time("y", target=0.0)

    def poles_fig():
        from flexdyn.plotting.control import plot_poles

        return plot_poles({"gain poles": butterworth_poles(5, radius=1.0), "observer poles": op,
                           "combined (robust)": cs.eigenvalues()},
                          title="Table 9.2: poles of the combined system")

    figs = {"crane_observer_poles.png": poles_fig}
    figs.update({f"crane_observer_{k}.png": (lambda k=k: runs[k].plot(
        states=["y", "theta"], degrees=["theta"], limit=E0)) for k in runs})
    return CaseResult(name="crane-observer",
                      title="§9.3 high-inductance crane with a position observer (Gans Table 9.2)",
                      numbers=nums, figures=figs, results=runs,
                      notes=("the observer gains need the exact fast pole -399.98822758; "
                             "rounded to -399.988 the current gain becomes ~1683.",
                             "the book gives no simulation values for this case: its's "
                             "150.8 V (Fig. 9.17) is not reproduced by either initial "
                             "estimate shown here."))


def quintic_crane_reference(*, d: float, tf: float, M: float, m: float, l: float, r: float,
                            K: float):
    """Reference state of §10.3.3 for the 5-D crane (Eq. 10.29–10.34).

    Returns ``(x_r(t), ẋ_r(t))`` callables: ``y_r`` the quintic, ``θ_r = f_r2`` the solution
    of :math:`\\ddot f + (g/l)f = -\\ddot y_r/l` vanishing at both ends (Eq. 10.33–10.34), and
    :math:`i_r = (r/K)(m g θ_r - M\\ddot y_r)` (Eq. 10.32).
    """
    w = np.sqrt(G / l)
    cot = 1.0 / np.tan(w * tf / 2)
    P = -60 * d / (G**2 * tf**5) * np.array([6 * l * tf, G * tf**2 - 12 * l, -3 * G * tf,
                                             2 * G])  # ascending powers of t
    Cc = 360 * l * d / (G**2 * tf**4)
    from numpy.polynomial import polynomial as Pm

    yP = d * np.array([0, 0, 0, 10 / tf**3, -15 / tf**4, 6 / tf**5])

    def ders(coeffs, t, k):
        return Pm.polyval(t, Pm.polyder(coeffs, k)) if k else Pm.polyval(t, coeffs)

    def theta(t, k):
        trig = [np.cos(w * t) - cot * np.sin(w * t), -w * (np.sin(w * t) + cot * np.cos(w * t))]
        if k == 0:
            return ders(P, t, 0) + Cc * trig[0]
        if k == 1:
            return ders(P, t, 1) + Cc * trig[1]
        raise ValueError(k)

    def inside(t):
        return 0.0 <= t <= tf

    def x_r(t):
        if not inside(t):
            return np.array([0.0 if t < 0 else d, 0, 0, 0, 0])
        th = theta(t, 0)
        ydd = ders(yP, t, 2)
        return np.array([ders(yP, t, 0), th, ders(yP, t, 1), theta(t, 1),
                         (r / K) * (m * G * th - M * ydd)])

    def xdot_r(t):
        if not inside(t):
            return np.zeros(5)
        th, thd = theta(t, 0), theta(t, 1)
        ydd = ders(yP, t, 2)
        thdd = -(G / l) * th - ydd / l  # Eq. 10.33
        return np.array([ders(yP, t, 1), thd, ydd, thdd,
                         (r / K) * (m * G * thd - M * ders(yP, t, 3))])

    return x_r, xdot_r


def crane_quintic_case() -> CaseResult:
    """§10.3.3: move the 5-D crane 10 m in 10 s along a quintic by reference input, BW5 ρ = 1."""
    par = dict(TABLE_8_1)
    nm = crane(**par, K=ROTOMAG["K"], R=ROTOMAG["R"], L=ROTOMAG["L"])
    lin = nm.linearize(np.zeros(5), [0.0])
    d, tf = 10.0, 10.0
    x_r, xdot_r = quintic_crane_reference(d=d, tf=tf, K=ROTOMAG["K"], **par)
    ts = np.linspace(0, tf, 201)
    X = np.array([x_r(tk) for tk in ts])
    Xd = np.array([xdot_r(tk) for tk in ts])
    u_r = reference_input(lin.A, lin.B, x_r=X, xdot_r=Xd)[:, 0]  # raises if x_r is not consistent
    g = place(lin.A, lin.B, poles=butterworth_poles(5, radius=1.0))

    def feedforward(t):
        return reference_input(lin.A, lin.B, x_r=x_r(t), xdot_r=xdot_r(t))[0]

    runs = {}
    for label, start in (("on-path", x_r(0.0)), ("off-path", [-0.5, 0, 0, 0, 0])):
        runs[label] = simulate_closed_loop(
            plant=nm, x0=start, t_span=(0, 25),
            feedback=StateFeedback(gain=g, reference=x_r, feedforward=feedforward),
            state_names=lin.state_names, input_names=("e",),
            title=f"§10.3.3: quintic 10 m crane move by reference input ({label} start)")
    on, off = runs["on-path"], runs["off-path"]
    move = on.t <= tf
    nums = {"reference: max theta_r [deg]": np.degrees(np.max(np.abs(X[:, 1]))),
            "reference: theta_r rate at t=0 and t_f [rad/s]": [X[0, 3], X[-1, 3]],
            "reference input: max |u_r| [V]": float(np.max(np.abs(u_r))),
            "on-path: max |y - y_r| during the move [m]": float(np.max(np.abs(
                on.x[move, 0] - on.x_ref[move, 0]))),
            "on-path: peak voltage [V]": on.peak("e").value,
            "on-path: max |theta| [deg]": np.degrees(on.max_abs("theta")),
            "off-path (0.5 m): peak voltage [V]": off.peak("e").value,
            "off-path (0.5 m): |y - y_r| at t_f [m]": float(abs(
                off.x[np.searchsorted(off.t, tf), 0] - d)),
            "off-path (0.5 m): final y [m]": off.x[-1, 0]}
    figs = {f"crane_quintic_{k}.png": (lambda k=k: runs[k].plot(
        states=["y", "theta"], degrees=["theta"], limit=E0)) for k in runs}
    return CaseResult(name="crane-quintic",
                      title="§10.3.3 crane tracking a quintic point-to-point move (Eq. 10.29-10.35)",
                      numbers=nums, figures=figs, results=runs,
                      notes=("the on-path run starts on x_r(0); during the move its error "
                             "is due to the nonlinearity only. The book's f_r2 (Eq. 10.34) "
                             "vanishes at both ends but its rate does not, so the reference "
                             "state jumps at t = 0 and t_f.",
                             "the off-path run starts the cart at rest 0.5 m off the path, as "
                             "in Fig. 10.25."))
