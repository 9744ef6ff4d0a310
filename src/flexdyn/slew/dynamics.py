"""Dynamics for slew problems: linear (M-C-K, modal, rigid+flex) and nonlinear.

Every dynamics object exposes the same small interface used by the transcription and
the verification:

* ``n_states``, ``n_controls``, ``state_names``, ``control_names``;
* ``casadi_function()`` -- an SX ``Function('f', [x, u], [xdot])`` (built once; the
  transcription ``.map``-s it over the collocation points, see dependencies.md);
* ``rhs(x, u)`` -- numpy evaluation for the integrators;
* ``groups`` -- named linear maps ``G`` (``k x n``) with ``value = G @ x``, so that
  initial/final conditions and path constraints can be written on physical
  quantities (``x``, ``v``, a deflection ``V q``) whatever the state coordinates;
* ``deflection`` -- the name of the group measured for spillover (or ``None``);
* ``linear`` -- ``(A, B)`` for linear dynamics, else ``None`` (exact propagation).

The M-C-K helpers are small (first-order form and modal transformation of Wojdakowski
2015, Ch. II, eqs. 2.x and 4.17-4.23); the modes come from :func:`flexdyn.lumped.modal_analysis`
and a state-space model of a structure from :func:`flexdyn.analysis.modal_model`
(:mod:`flexdyn.slew.chain`), so there is one modal-model type in flexdyn.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np
import scipy.linalg

from flexdyn.errors import ModelError

__all__ = [
    "LinearDynamics",
    "NonlinearDynamics",
    "as_matrix",
    "mck_dynamics",
    "modal_transformation",
    "modal_dynamics",
    "rigid_flex_dynamics",
    "modal_rigid_flex_dynamics",
]


def as_matrix(value, *, name: str, shape: tuple[int | None, int | None] | None = None,
              item: str = "dynamics") -> np.ndarray:
    """Convert ``value`` to a finite float matrix, checking its shape (names ``name``)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError("expected a matrix of numbers", item=item, field=name) from None
    if arr.ndim == 1 and shape is not None and shape[1] == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2:
        raise ModelError(f"expected a 2-D matrix, got {arr.ndim}-D", item=item, field=name)
    if shape is not None:
        for k, want in enumerate(shape):
            if want is not None and arr.shape[k] != want:
                raise ModelError(f"expected shape {tuple(s if s is not None else '*' for s in shape)}"
                                 f", got {arr.shape}", item=item, field=name)
    if not np.all(np.isfinite(arr)):
        raise ModelError("contains NaN or infinity", item=item, field=name)
    return arr


class _DynamicsBase:
    """Shared behaviour: groups, names, casadi function caching."""

    n_states: int
    n_controls: int
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    groups: Mapping[str, np.ndarray]
    deflection: str | None
    flex_groups: tuple[str, ...]
    linear: tuple[np.ndarray, np.ndarray] | None

    def unit_of(self, name: str) -> str:
        """SI unit of a state or group (``""`` if unknown or mixed), from ``state_units``."""
        units = tuple(getattr(self, "state_units", ()) or ())
        if len(units) != self.n_states:
            return ""
        G = self.group(name)
        used = {units[j] for j in np.nonzero(np.any(np.abs(G) > 0, axis=0))[0]}
        return used.pop() if len(used) == 1 else ""

    def control_unit(self, k: int) -> str:
        """SI unit of control ``k`` (``""`` if unknown), from ``control_units``."""
        units = tuple(getattr(self, "control_units", ()) or ())
        return units[k] if len(units) == self.n_controls else ""

    def group(self, name: str) -> np.ndarray:
        """The matrix ``G`` of group ``name`` (``value = G @ x``)."""
        if name in self.groups:
            return self.groups[name]
        if name in self.state_names:
            g = np.zeros((1, self.n_states))
            g[0, self.state_names.index(name)] = 1.0
            return g
        raise ModelError(f"unknown quantity '{name}'; known: "
                         f"{', '.join(list(self.groups) + list(self.state_names))}",
                         item="dynamics", field="on")


@dataclass(frozen=True, eq=False)
class LinearDynamics(_DynamicsBase):
    r"""Linear time-invariant dynamics :math:`\dot x = A x + B u`.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    state_names, control_names : tuple of str
    groups : mapping of str to ndarray (k, n)
        Named linear outputs (see module docstring).
    deflection : str, optional
        Group used to measure flexible motion (spillover, peak deflection).
    flex_groups : tuple of str
        Groups that must vanish for "zero terminal flex".
    state_units, control_units : tuple of str
        SI unit of each state and control (``()``: unknown), for labels.
    """

    A: np.ndarray
    B: np.ndarray
    state_names: tuple[str, ...] = ()
    control_names: tuple[str, ...] = ()
    groups: Mapping[str, np.ndarray] = field(default_factory=dict)
    deflection: str | None = None
    flex_groups: tuple[str, ...] = ()
    description: str = "linear"
    state_units: tuple[str, ...] = ()
    control_units: tuple[str, ...] = ()

    def __post_init__(self):
        A = as_matrix(self.A, name="A")
        n = A.shape[0]
        A = as_matrix(A, name="A", shape=(n, n))
        B = as_matrix(self.B, name="B", shape=(n, None))
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)
        if not self.state_names:
            object.__setattr__(self, "state_names", tuple(f"x{i + 1}" for i in range(n)))
        if not self.control_names:
            object.__setattr__(self, "control_names",
                               tuple(f"u{i + 1}" for i in range(B.shape[1])))
        object.__setattr__(self, "_fn", None)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def n_controls(self) -> int:
        return self.B.shape[1]

    @property
    def linear(self):
        return self.A, self.B

    def rhs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``A x + B u`` for ``x`` of shape (n,) and ``u`` of shape (m,)."""
        return self.A @ x + self.B @ u

    def casadi_function(self):
        """SX function ``f(x, u) -> A x + B u``."""
        if self._fn is None:
            import casadi as ca

            x = ca.SX.sym("x", self.n_states)
            u = ca.SX.sym("u", self.n_controls)
            xdot = ca.mtimes(ca.DM(self.A), x) + ca.mtimes(ca.DM(self.B), u)
            object.__setattr__(self, "_fn", ca.Function("f", [x, u], [xdot]))
        return self._fn

    @classmethod
    def from_statespace(cls, sys, **kw) -> "LinearDynamics":
        """The states and inputs of a python-control ``StateSpace`` (its labels as names;
        its outputs become groups ``y<i>`` or their labels). ``kw``: the other fields."""
        A, B, C = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C))
        groups = dict(kw.pop("groups", {}))
        labels = list(getattr(sys, "output_labels", [])) or [f"y{i + 1}" for i in range(C.shape[0])]
        for i, name in enumerate(labels):
            groups.setdefault(str(name), C[[i]])
        kw.setdefault("state_names", tuple(getattr(sys, "state_labels", ())) or ())
        kw.setdefault("control_names", tuple(getattr(sys, "input_labels", ())) or ())
        return cls(A=A, B=B, groups=groups, **kw)

    def statespace(self, *, outputs=None):
        """A python-control ``StateSpace`` (outputs: the named groups, default every state)."""
        import control

        names = list(outputs) if outputs is not None else None
        C = np.vstack([self.group(g) for g in names]) if names else np.eye(self.n_states)
        out = [f"{g}[{i}]" if self.group(g).shape[0] > 1 else g for g in names
               for i in range(self.group(g).shape[0])] if names else list(self.state_names)
        return control.ss(self.A, self.B, C, np.zeros((C.shape[0], self.n_controls)),
                          states=list(self.state_names), inputs=list(self.control_names),
                          outputs=out)

    def step(self, h: float) -> tuple[np.ndarray, np.ndarray]:
        r"""Exact zero-order-hold discretization over a step ``h``.

        :math:`x(t+h) = e^{Ah} x(t) + \int_0^h e^{As} ds\, B u` computed from the
        exponential of the augmented matrix ``[[A, B], [0, 0]] h`` (Van Loan).
        """
        n, m = self.B.shape
        aug = np.zeros((n + m, n + m))
        aug[:n, :n] = self.A * h
        aug[:n, n:] = self.B * h
        E = scipy.linalg.expm(aug)
        return E[:n, :n], E[:n, n:]


@dataclass(frozen=True, eq=False)
class NonlinearDynamics(_DynamicsBase):
    """Nonlinear dynamics :math:`\\dot x = f(x, u)` given by a symbolic builder.

    Parameters
    ----------
    builder : callable
        ``builder(x, u) -> xdot`` written with ``casadi`` operations on SX vectors
        (``casadi.sin`` etc.); it is called once to build an SX ``Function``.
    n_states, n_controls : int
    state_names, control_names, groups, deflection, flex_groups, state_units, control_units
        As for :class:`LinearDynamics`.
    """

    builder: Callable
    n_states: int
    n_controls: int
    state_names: tuple[str, ...] = ()
    control_names: tuple[str, ...] = ()
    groups: Mapping[str, np.ndarray] = field(default_factory=dict)
    deflection: str | None = None
    flex_groups: tuple[str, ...] = ()
    description: str = "nonlinear"
    state_units: tuple[str, ...] = ()
    control_units: tuple[str, ...] = ()

    def __post_init__(self):
        if not self.state_names:
            object.__setattr__(self, "state_names",
                               tuple(f"x{i + 1}" for i in range(self.n_states)))
        if not self.control_names:
            object.__setattr__(self, "control_names",
                               tuple(f"u{i + 1}" for i in range(self.n_controls)))
        object.__setattr__(self, "_fn", None)

    @property
    def linear(self):
        return None

    @classmethod
    def from_casadi(cls, function, *, state_names=(), control_names=(), groups=None,
                    deflection=None, flex_groups=()) -> "NonlinearDynamics":
        """Wrap a user ``casadi.Function`` ``f(x, u) -> xdot``."""
        n = int(function.size1_in(0))
        m = int(function.size1_in(1))
        return cls(builder=lambda x, u: function(x, u), n_states=n, n_controls=m,
                   state_names=tuple(state_names), control_names=tuple(control_names),
                   groups=dict(groups or {}), deflection=deflection,
                   flex_groups=tuple(flex_groups), description="user casadi")

    @classmethod
    def from_sympy(cls, *, states, controls, rhs, groups=None, deflection=None,
                   flex_groups=()) -> "NonlinearDynamics":
        """Build from sympy symbols and expressions (``rhs[i]`` is d states[i]/dt)."""
        import casadi as ca
        import sympy

        fn = sympy.lambdify([list(states), list(controls)], list(rhs),
                            modules=[{"sin": ca.sin, "cos": ca.cos, "tan": ca.tan,
                                      "exp": ca.exp, "sqrt": ca.sqrt, "log": ca.log,
                                      "Abs": ca.fabs, "tanh": ca.tanh}, "math"])

        def builder(x, u):
            out = fn([x[i] for i in range(len(states))], [u[j] for j in range(len(controls))])
            return ca.vertcat(*out)

        return cls(builder=builder, n_states=len(states), n_controls=len(controls),
                   state_names=tuple(str(s) for s in states),
                   control_names=tuple(str(c) for c in controls),
                   groups=dict(groups or {}), deflection=deflection,
                   flex_groups=tuple(flex_groups), description="user sympy")

    def casadi_function(self):
        """SX function ``f(x, u) -> xdot`` (built once)."""
        if self._fn is None:
            import casadi as ca

            x = ca.SX.sym("x", self.n_states)
            u = ca.SX.sym("u", self.n_controls)
            xdot = ca.vertcat(self.builder(x, u))
            if xdot.shape != (self.n_states, 1):
                raise ModelError(f"dynamics returned shape {xdot.shape}, expected "
                                 f"({self.n_states}, 1)", item="dynamics", field="builder")
            object.__setattr__(self, "_fn", ca.Function("f", [x, u], [xdot]))
        return self._fn

    def rhs(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.asarray(self.casadi_function()(x, u)).ravel()


# ----------------------------------------------------------------------------- M-C-K


def _translational(n: int, m: int, *, blocks: int) -> dict:
    """Units of M-C-K models (SI, translational): positions m, velocities m/s, forces N;
    ``blocks`` alternating position/velocity blocks of ``n`` states."""
    units = ()
    for b in range(blocks):
        units += ("m" if b % 2 == 0 else "m/s",) * n
    return {"state_units": units, "control_units": ("N",) * m}


def _mck_check(M, C, K, B):
    M = as_matrix(M, name="M")
    n = M.shape[0]
    M = as_matrix(M, name="M", shape=(n, n))
    C = as_matrix(C, name="C", shape=(n, n))
    K = as_matrix(K, name="K", shape=(n, n))
    B = as_matrix(B, name="B", shape=(n, None))
    try:
        np.linalg.cholesky(0.5 * (M + M.T))
    except np.linalg.LinAlgError:
        raise ModelError("mass matrix is not symmetric positive definite",
                         item="dynamics", field="M") from None
    return M, C, K, B


def mck_dynamics(*, M, C, K, B) -> LinearDynamics:
    r"""First-order form of :math:`M\ddot x + C\dot x + K x = B u`.

    State ``[x, v]`` (positions then velocities):
    :math:`A = [[0, I], [-M^{-1}K, -M^{-1}C]]`, :math:`B_1 = [0; M^{-1}B]`
    (Wojdakowski 2015, eq. 4.11). Groups: ``x``, ``v`` and each ``x<i>``/``v<i>``.
    """
    M, C, K, B = _mck_check(M, C, K, B)
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    Bf = np.vstack([np.zeros((n, B.shape[1])), Minv @ B])
    eye = np.eye(2 * n)
    Pf = _flex_projector(M, K)
    Z = np.zeros((n, n))
    groups = {"x": eye[:n], "v": eye[n:], "flex": np.hstack([Pf, Z]),
              "flexdot": np.hstack([Z, Pf])}
    names = tuple(f"x{i + 1}" for i in range(n)) + tuple(f"v{i + 1}" for i in range(n))
    return LinearDynamics(A=A, B=Bf, state_names=names, groups=groups, deflection="flex",
                          flex_groups=("flex", "flexdot"), description="mck (physical)",
                          **_translational(n, B.shape[1], blocks=2))


def _flex_projector(M, K) -> np.ndarray:
    r"""Positions minus their rigid-body part: :math:`I - V_r (V_r^T M V_r)^{-1} V_r^T M`.

    ``V_r`` spans the null space of ``K`` (rigid modes); for a grounded system it is the
    identity (deflection = displacement from the unforced equilibrium).
    """
    n = M.shape[0]
    w, V = np.linalg.eigh(0.5 * (K + K.T))
    Vr = V[:, np.abs(w) <= 1e-10 * max(1.0, np.max(np.abs(w)))]
    if Vr.shape[1] == 0:
        return np.eye(n)
    return np.eye(n) - Vr @ np.linalg.solve(Vr.T @ M @ Vr, Vr.T @ M)


def modal_transformation(*, M, C, K, normalize: str = "first"):
    r"""Modal transformation ``x = V q`` of ``(M, C, K)`` (Wojdakowski 2015, Ch. II B, E).

    The undamped modes come from :func:`flexdyn.lumped.modal_analysis` (mass-normalized,
    ``omega`` ascending); ``normalize="first"`` rescales each column so that its first
    entry of significant magnitude is 1 (the thesis' scaling, eqs. 3.4 and 5.26, which
    the modal bounds of eqs. 4.28-4.31 refer to), ``"mass"`` keeps :math:`V^T M V = I`.

    Returns
    -------
    modal : flexdyn.lumped.ModalResult
        The modal analysis (omega, zeta, proportional, ...).
    V : ndarray (n, n)
        The scaled mode shapes; :math:`\bar M = V^T M V`, :math:`\bar C = V^T C V`,
        :math:`\bar K = V^T K V`.
    """
    from flexdyn.lumped import MCKSystem, modal_analysis

    M, C, K, _ = _mck_check(M, C, K, np.zeros((np.shape(M)[0], 1)))
    sys = MCKSystem(M=0.5 * (M + M.T), C=C, K=0.5 * (K + K.T), B=np.zeros((M.shape[0], 1)))
    r = modal_analysis(sys, rigid_tol=1e-12)
    V = r.modes.copy()
    if normalize == "first":
        for j in range(V.shape[1]):
            col = V[:, j]
            k = int(np.argmax(np.abs(col) > 1e-9 * np.max(np.abs(col))))
            V[:, j] = col / col[k]
    elif normalize != "mass":
        raise ModelError("expected 'first' or 'mass'", item="modal", field="normalize")
    return r, V


def modal_dynamics(*, M, C, K, B) -> LinearDynamics:
    r"""M-C-K system in modal coordinates, state ``[q, qdot]``.

    :math:`\bar M \ddot q + \bar C \dot q + \bar K q = V^T B u` (Wojdakowski 2015, eq.
    4.17; for non-proportional damping the full :math:`\bar C` is kept). Groups ``x``
    (``V q``), ``v`` (``V qdot``), ``q``, ``qdot``, and ``flex``/``flexdot``, the physical
    positions/velocities minus their rigid-body part as in :func:`mck_dynamics`
    (``P_f V q``: the flexible modes' share), which is the deflection measured for peak
    deflection and spillover, so both forms report the same numbers.
    """
    M, C, K, B = _mck_check(M, C, K, B)
    _, V = modal_transformation(M=M, C=C, K=K)
    n = M.shape[0]
    Minv = np.linalg.inv(V.T @ M @ V)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ (V.T @ K @ V), -Minv @ (V.T @ C @ V)]])
    Bf = np.vstack([np.zeros((n, B.shape[1])), Minv @ V.T @ B])
    Z = np.zeros((n, n))
    I = np.eye(n)
    PfV = _flex_projector(M, K) @ V
    groups = {"x": np.hstack([V, Z]), "v": np.hstack([Z, V]),
              "q": np.hstack([I, Z]), "qdot": np.hstack([Z, I]),
              "flex": np.hstack([PfV, Z]), "flexdot": np.hstack([Z, PfV])}
    names = tuple(f"q{i + 1}" for i in range(n)) + tuple(f"qdot{i + 1}" for i in range(n))
    return LinearDynamics(A=A, B=Bf, state_names=names, groups=groups, deflection="flex",
                          flex_groups=("flex", "flexdot"), description="mck (modal)",
                          **_translational(n, B.shape[1], blocks=2))


def rigid_flex_dynamics(*, M, C, K, B) -> LinearDynamics:
    r"""Rigid translation plus flexible motion about a moving equilibrium (thesis eq. 3.9).

    State ``[X, Xdot, x, xdot]``: :math:`\ddot X = M^{-1} B u` and
    :math:`M\ddot x + C\dot x + Kx = B u` (the 12-state form of Wojdakowski 2015, eq.
    4.15/4.16 for three masses; the printed A matrix lost its rows, see
    docs/slew.md, "Thesis values and corrections"). Groups ``X``, ``Xdot``, ``x``, ``xdot``, ``y = X + x``;
    deflection group ``x``; zero terminal flex sets ``x`` and ``xdot``.
    """
    M, C, K, B = _mck_check(M, C, K, B)
    n = M.shape[0]
    m = B.shape[1]
    Minv = np.linalg.inv(M)
    Z = np.zeros((n, n))
    I = np.eye(n)
    A = np.block([[Z, I, Z, Z], [Z, Z, Z, Z], [Z, Z, Z, I], [Z, Z, -Minv @ K, -Minv @ C]])
    Bf = np.vstack([np.zeros((n, m)), Minv @ B, np.zeros((n, m)), Minv @ B])
    E = np.eye(4 * n)
    groups = {"X": E[:n], "Xdot": E[n:2 * n], "x": E[2 * n:3 * n], "xdot": E[3 * n:],
              "y": E[:n] + E[2 * n:3 * n]}
    names = (tuple(f"X{i + 1}" for i in range(n)) + tuple(f"Xdot{i + 1}" for i in range(n))
             + tuple(f"x{i + 1}" for i in range(n)) + tuple(f"xdot{i + 1}" for i in range(n)))
    return LinearDynamics(A=A, B=Bf, state_names=names, groups=groups, deflection="x",
                          flex_groups=("x", "xdot"), description="rigid + flex (physical)",
                          **_translational(n, m, blocks=4))


def modal_rigid_flex_dynamics(*, M, C, K, B) -> LinearDynamics:
    r"""Rigid translation plus flexible motion in modal coordinates (thesis eq. 4.24).

    State ``[X, Xdot, q, qdot]``; ``x = V q``;
    :math:`\ddot q_r = (V^T B u)_r/\bar m_r - (\bar c_r \dot q_r + \bar k_r q_r)/\bar m_r`
    (eq. 4.23). Groups as :func:`rigid_flex_dynamics` plus ``q``, ``qdot``; the
    physical deflection ``x`` is the group ``V q``.
    """
    M, C, K, B = _mck_check(M, C, K, B)
    _, V = modal_transformation(M=M, C=C, K=K)
    n = M.shape[0]
    m = B.shape[1]
    Minv = np.linalg.inv(M)
    Mbi = np.linalg.inv(V.T @ M @ V)
    Z = np.zeros((n, n))
    I = np.eye(n)
    A = np.block([[Z, I, Z, Z], [Z, Z, Z, Z], [Z, Z, Z, I],
                  [Z, Z, -Mbi @ (V.T @ K @ V), -Mbi @ (V.T @ C @ V)]])
    Bf = np.vstack([np.zeros((n, m)), Minv @ B, np.zeros((n, m)), Mbi @ V.T @ B])
    E = np.eye(4 * n)
    V4 = np.zeros((n, 4 * n))
    V4[:, 2 * n:3 * n] = V
    Vd = np.zeros((n, 4 * n))
    Vd[:, 3 * n:] = V
    groups = {"X": E[:n], "Xdot": E[n:2 * n], "q": E[2 * n:3 * n], "qdot": E[3 * n:],
              "x": V4, "xdot": Vd, "y": E[:n] + V4}
    names = (tuple(f"X{i + 1}" for i in range(n)) + tuple(f"Xdot{i + 1}" for i in range(n))
             + tuple(f"q{i + 1}" for i in range(n)) + tuple(f"qdot{i + 1}" for i in range(n)))
    return LinearDynamics(A=A, B=Bf, state_names=names, groups=groups, deflection="x",
                          flex_groups=("q", "qdot"), description="rigid + flex (modal)",
                          **_translational(n, m, blocks=4))
