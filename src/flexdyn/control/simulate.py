"""Closed-loop simulation of a nonlinear plant with a linear controller and observer.

Gans (2015) §8.3 (linear control on the nonlinear plant, Eq. 8.26 limiting), §9.2.2
(Eq. 9.17: observer of the deviation :math:`x - x_0`), §10.2.2.1 (Eq. 10.21: tracking)::

    u      = u0 - G (x̂ - x_r(t)) - G_r x_r(t) + u_r(t)        (x̂ = x - x0 without observer)
    u_app  = limiter(u)                                       (optional, e.g. E0 tanh(u/E0))
    ẋ      = plant(t, x, u_app)
    x̂̇     = (A - K C) x̂ + B (u_app - u0) + K C (x - x0)      (observer, if any)

The observer receives the input actually applied (after limiting). Integration by
``scipy.integrate.solve_ivp`` with user tolerances; the result keeps the dense solution so
that peaks are located to the integration accuracy, not to the sampling grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from flexdyn.errors import ConvergenceError, InputError

__all__ = ["StateFeedback", "LinearObserver", "ClosedLoopResult", "Peak",
           "simulate_closed_loop", "reference_from_dynamics"]


def _row_matrix(G, m=None):
    G = np.asarray(G, dtype=float)
    return G.reshape(1, -1) if G.ndim == 1 else G


@dataclass(frozen=True, eq=False)
class StateFeedback:
    """Linear state feedback about an operating point, with optional tracking terms.

    Parameters
    ----------
    gain : array_like, shape (n,) or (m, n)
        ``G`` in ``u = u0 − G(x − x0 − x_r) …``.
    x_eq, u_eq : array_like, optional
        Operating point (zero by default).
    reference : callable ``t -> x_r``, optional
        Desired deviation from ``x_eq`` (Eq. 10.21).
    reference_gain : array_like, optional
        ``G_r`` of the reference-dynamics method (Eq. 10.10).
    feedforward : callable ``t -> u_r``, optional
        Reference input (Eq. 10.4, 10.28).
    limiter : callable, optional
        Applied to the total input (Eq. 8.26).
    """

    gain: np.ndarray
    x_eq: np.ndarray | None = None
    u_eq: np.ndarray | None = None
    reference: Callable | None = None
    reference_gain: np.ndarray | None = None
    feedforward: Callable | None = None
    limiter: Callable | None = None

    def __post_init__(self):
        G = _row_matrix(self.gain)
        if not np.all(np.isfinite(G)):
            raise InputError("gain contains NaN or infinity", field="gain")
        object.__setattr__(self, "gain", G)
        m, n = G.shape
        x0 = np.zeros(n) if self.x_eq is None else np.asarray(self.x_eq, float).ravel()
        u0 = np.zeros(m) if self.u_eq is None else np.atleast_1d(np.asarray(self.u_eq, float))
        if x0.size != n:
            raise InputError(f"must have {n} entries", field="x_eq")
        if u0.size != m:
            raise InputError(f"must have {m} entries", field="u_eq")
        object.__setattr__(self, "x_eq", x0)
        object.__setattr__(self, "u_eq", u0)
        if self.reference_gain is not None:
            Gr = _row_matrix(self.reference_gain)
            if Gr.shape != G.shape:
                raise InputError(f"must have shape {G.shape}", field="reference_gain")
            object.__setattr__(self, "reference_gain", Gr)

    def design_input(self, t: float, xdev_est: np.ndarray) -> np.ndarray:
        """Input before limiting, from the (estimated) deviation ``x − x0``."""
        u = self.u_eq.copy()
        xr = None
        if self.reference is not None:
            xr = np.asarray(self.reference(t), dtype=float).ravel()
            u -= self.gain @ (xdev_est - xr)
            if self.reference_gain is not None:
                u -= self.reference_gain @ xr
        else:
            u -= self.gain @ xdev_est
        if self.feedforward is not None:
            u += np.atleast_1d(np.asarray(self.feedforward(t), dtype=float))
        return u

    def apply_limit(self, u: np.ndarray) -> np.ndarray:
        return np.asarray(self.limiter(u), dtype=float) if self.limiter is not None else u


@dataclass(frozen=True, eq=False)
class LinearObserver:
    """Full-order observer of the deviation state (Eq. 9.2, 9.17).

    ``x̂̇ = (A − K C) x̂ + B (u − u0) + K C (x − x0)``; ``C`` (p×n) selects the measurement.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    K: np.ndarray

    def __post_init__(self):
        A = np.asarray(self.A, dtype=float)
        n = A.shape[0]
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", np.asarray(self.B, dtype=float).reshape(n, -1))
        C = np.asarray(self.C, dtype=float).reshape(-1, n)
        object.__setattr__(self, "C", C)
        object.__setattr__(self, "K", np.asarray(self.K, dtype=float).reshape(n, C.shape[0]))

    def rate(self, xhat, du, y) -> np.ndarray:
        return (self.A - self.K @ self.C) @ xhat + self.B @ du + self.K @ y


@dataclass(frozen=True)
class Peak:
    """Extreme value of a signal: ``value`` (signed) at ``time``."""

    value: float
    time: float


@dataclass(frozen=True, eq=False)
class ClosedLoopResult:
    """Time histories of a closed-loop simulation.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
    x : ndarray, shape (n_t, N)
        Plant state.
    xhat : ndarray, shape (n_t, N) or None
        Observer estimate of the deviation ``x − x0``.
    u : ndarray, shape (n_t, m)
        Input applied (after limiting).
    u_design : ndarray, shape (n_t, m)
        Input before limiting.
    x_ref : ndarray, shape (n_t, N) or None
        ``x0 + x_r(t)`` when tracking.
    state_names, input_names : tuple of str
    """

    t: np.ndarray
    x: np.ndarray
    xhat: np.ndarray | None
    u: np.ndarray
    u_design: np.ndarray
    x_ref: np.ndarray | None
    state_names: tuple
    input_names: tuple
    title: str = ""
    _dense: Any = field(default=None, repr=False)
    _input_of: Any = field(default=None, repr=False)

    def signal(self, name: str | int) -> np.ndarray:
        """A state (by name or index), an input (by name) or ``"u"`` (first input)."""
        if isinstance(name, (int, np.integer)):
            return self.x[:, int(name)]
        if name == "u":
            return self.u[:, 0]
        if name in self.state_names:
            return self.x[:, self.state_names.index(name)]
        if name in self.input_names:
            return self.u[:, self.input_names.index(name)]
        raise InputError(f"unknown signal (states: {', '.join(self.state_names)}; inputs: "
                         f"{', '.join(self.input_names)})", field=str(name))

    def _value_at(self, name, tt):
        z = self._dense(tt)
        N = self.x.shape[1]
        if isinstance(name, (int, np.integer)):
            return z[int(name)]
        if name in self.state_names:
            return z[self.state_names.index(name)]
        j = 0 if name == "u" else self.input_names.index(name)
        return self._input_of(tt, z)[j] if N else 0.0

    def peak(self, name: str | int = "u") -> Peak:
        """Largest |value| of a signal, refined on the dense solution."""
        y = self.signal(name)
        k = int(np.argmax(np.abs(y)))
        if self._dense is None or k in (0, y.size - 1):
            return Peak(value=float(y[k]), time=float(self.t[k]))
        lo, hi = self.t[max(k - 1, 0)], self.t[min(k + 1, y.size - 1)]
        sign = np.sign(y[k]) or 1.0
        r = minimize_scalar(lambda s: -sign * float(self._value_at(name, s)), bounds=(lo, hi),
                            method="bounded", options={"xatol": 1e-10 * max(1.0, hi)})
        val = float(self._value_at(name, r.x))
        if abs(val) < abs(y[k]):
            return Peak(value=float(y[k]), time=float(self.t[k]))
        return Peak(value=val, time=float(r.x))

    def max_abs(self, name: str | int) -> float:
        """Largest |value| of a signal (refined)."""
        return abs(self.peak(name).value)

    def settling_time(self, name: str | int, *, band: float = 0.02,
                      target: float | None = None) -> float:
        """Time after which the signal stays within ``band`` × its largest deviation.

        ``target`` defaults to the final value. Returns ``inf`` if it never settles
        inside the simulated interval (last sample outside the band).
        """
        y = self.signal(name)
        tgt = y[-1] if target is None else target
        dev = np.abs(y - tgt)
        ref = np.max(dev)
        if ref == 0:
            return float(self.t[0])
        outside = np.nonzero(dev > band * ref)[0]
        if outside.size == 0:
            return float(self.t[0])
        k = outside[-1]
        if k == y.size - 1:
            return float("inf")
        return float(self.t[k + 1])

    def plot(self, *, states: Sequence | None = None, degrees: Sequence = (),
             limit: float | None = None, units=None):
        """States and input (delegates to :func:`flexdyn.plotting.control.plot_closed_loop`)."""
        from flexdyn.plotting.control import plot_closed_loop

        return plot_closed_loop(self, states=states, degrees=degrees, limit=limit, units=units)


def reference_from_dynamics(A_r, *, x_r0) -> Callable:
    """``t -> expm(A_r t) x_r0``: the reference state of Eq. 10.8."""
    from scipy.linalg import expm

    Ar = np.asarray(A_r, dtype=float)
    x0 = np.asarray(x_r0, dtype=float).ravel()
    if Ar.shape != (x0.size, x0.size):
        raise InputError(f"A_r must be {x0.size}x{x0.size}", field="A_r")
    return lambda t: expm(Ar * t) @ x0


def simulate_closed_loop(*, plant, x0, t_span, feedback, observer: LinearObserver | None = None,
                         xhat0=None, t_eval=None, rtol: float = 1e-8, atol: float = 1e-10,
                         method: str = "LSODA", max_step: float = np.inf,
                         state_names: Sequence[str] | None = None,
                         input_names: Sequence[str] | None = None,
                         title: str = "", blowup: float = 1e8) -> ClosedLoopResult:
    """Integrate the closed loop.

    Parameters
    ----------
    plant : callable ``(t, x, u) -> ẋ`` or an object with ``.rhs`` (e.g. ``NumericModel``)
    x0 : array_like, shape (N,)
        Initial plant state (full state, not the deviation).
    t_span : (t0, tf)
    feedback : StateFeedback or callable ``(t, x) -> u``
        A callable is a full nonlinear control law (feedback linearization, computed
        torque) that sees the true state.
    observer : LinearObserver, optional
        Then the feedback uses the estimate ``x̂`` (needs a :class:`StateFeedback`).
    xhat0 : array_like, optional
        Initial estimate (zero deviation by default).
    t_eval : array_like, optional
        Output times (default 2001 points).
    rtol, atol, method, max_step
        Passed to ``scipy.integrate.solve_ivp``.
    blowup : float
        The run stops with :class:`ConvergenceError` when any state exceeds
        ``blowup · (1 + max|x0|)`` (a diverging closed loop).

    Raises
    ------
    ConvergenceError
        The integrator failed (e.g. the state blew up: the control does not work from
        this initial condition).
    """
    rhs_plant, x0, law, xh0 = _check_loop(plant, x0, feedback, observer, xhat0)
    t0, tf = (float(v) for v in t_span)
    if not tf > t0:
        raise InputError("t_span must be increasing", field="t_span")
    if t_eval is None:
        t_eval = np.linspace(t0, tf, 2001)
    inputs, rhs = _loop_functions(rhs_plant, x0.size, feedback, law, observer)
    z0 = np.concatenate([x0, xh0])
    sol = _integrate(rhs, (t0, tf), z0, t_eval=t_eval, rtol=rtol, atol=atol, method=method,
                     max_step=max_step, blowup=blowup)
    return _result(sol, inputs, law, x0.size, observer is not None, state_names, input_names,
                   title)


def _check_loop(plant, x0, feedback, observer, xhat0):
    """``(rhs_plant, x0, law, xhat0)`` of the closed loop, with one-line input errors."""
    rhs_plant = plant.rhs if hasattr(plant, "rhs") else plant
    if not callable(rhs_plant):
        raise InputError("plant must be callable (t, x, u) or have .rhs", field="plant")
    x0 = np.asarray(x0, dtype=float).ravel()
    N = x0.size
    law = feedback if isinstance(feedback, StateFeedback) else None
    if law is None and not callable(feedback):
        raise InputError("feedback must be a StateFeedback or a callable (t, x) -> u",
                         field="feedback")
    if law is not None and law.gain.shape[1] != N:
        raise InputError(f"gain has {law.gain.shape[1]} columns but the state has {N}",
                         field="gain")
    if observer is not None and law is None:
        raise InputError("an observer needs a StateFeedback law", field="observer")
    nh = N if observer is not None else 0
    xh0 = np.zeros(nh) if observer is not None and xhat0 is None else (
        np.asarray(xhat0, float).ravel() if observer is not None else np.zeros(0))
    if xh0.size != nh:
        raise InputError(f"must have {nh} entries", field="xhat0")
    return rhs_plant, x0, law, xh0


def _loop_functions(rhs_plant, N, feedback, law, observer):
    """``inputs(t, z) -> (u applied, u designed)`` and the loop's ``rhs(t, z)``
    (``z = [x, x_hat]``)."""
    def inputs(t, z):
        x = z[:N]
        if law is None:
            u = np.atleast_1d(np.asarray(feedback(t, x), dtype=float))
            return u, u
        est = z[N:] if observer is not None else x - law.x_eq
        ud = law.design_input(t, est)
        return law.apply_limit(ud), ud

    def rhs(t, z):
        u, _ = inputs(t, z)
        dx = np.asarray(rhs_plant(t, z[:N], u), dtype=float)
        if observer is None:
            return dx
        y = observer.C @ (z[:N] - law.x_eq)
        dxh = observer.rate(z[N:], u - law.u_eq, y)
        return np.concatenate([dx, dxh])

    return inputs, rhs


def _integrate(rhs, t_span, z0, *, t_eval, rtol, atol, method, max_step, blowup):
    """``solve_ivp`` with a divergence event; failures are :class:`ConvergenceError`."""
    bound = blowup * (1.0 + float(np.max(np.abs(z0))) if z0.size else 1.0)

    def diverged(t, z):
        return bound - float(np.max(np.abs(z)))

    diverged.terminal = True
    with np.errstate(over="raise", invalid="raise"):
        try:
            sol = solve_ivp(rhs, t_span, z0, method=method, t_eval=t_eval, rtol=rtol,
                            atol=atol, dense_output=True, max_step=max_step,
                            events=diverged)
        except (FloatingPointError, np.linalg.LinAlgError) as exc:
            raise ConvergenceError(f"integration failed: {exc}",
                                   advice="the control does not hold the plant from this "
                                          "initial state, or tighten tolerances") from None
    if sol.status == 1:
        raise ConvergenceError(f"the state diverged (|x| > {bound:.3g}) at t = "
                               f"{sol.t_events[0][0]:.6g}",
                               advice="the control does not hold the plant from this "
                                      "initial state")
    if sol.status != 0:
        raise ConvergenceError(f"integration stopped at t = {sol.t[-1]:.6g}: {sol.message}",
                               advice="the state probably diverged; check the design")
    return sol


def _result(sol, inputs, law, N, observed, state_names, input_names, title):
    """The :class:`ClosedLoopResult` of an integration (inputs re-evaluated at the samples)."""
    Z = sol.y.T
    U, UD = [], []
    for tk, zk in zip(sol.t, Z):
        a, d = inputs(tk, zk)
        U.append(a)
        UD.append(d)
    U, UD = np.array(U), np.array(UD)
    xref = None
    if law is not None and law.reference is not None:
        xref = np.array([law.x_eq + np.asarray(law.reference(tk), float) for tk in sol.t])
    sn = tuple(state_names) if state_names else tuple(f"x{i + 1}" for i in range(N))
    m = U.shape[1]
    inn = tuple(input_names) if input_names else tuple(f"u{j + 1}" for j in range(m))
    return ClosedLoopResult(t=sol.t, x=Z[:, :N], xhat=Z[:, N:] if observed else None,
                            u=U, u_design=UD, x_ref=xref, state_names=sn, input_names=inn,
                            title=title, _dense=sol.sol, _input_of=lambda tt, z: inputs(tt, z)[0])
