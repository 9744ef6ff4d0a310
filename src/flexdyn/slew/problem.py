r"""The declarative slew problem (what to solve), kept apart from how it is solved.

.. math::

    \min\; w_t\, t_f + w_e \int_0^{t_f} u^T u\, dt \quad\text{s.t.}\quad
    \dot x = f(x, u),\; G_0 x(0) \in [l_0, u_0],\; G_f x(t_f) \in [l_f, u_f],\;
    u_L \le u \le u_U,\; l_p \le G_p x(t) \le u_p,\; l_c \le c(x, u) \le u_c

(Wojdakowski 2015, eqs. 4.1-4.2 and 4.25). Every constraint is a named
:class:`LinearConstraint` on a linear combination of the states, so physical
quantities can be constrained in any coordinates (e.g. ``x = V q`` of eq. 4.32).
Nonlinear path constraints (e.g. the fictitious-torque equalities of eq. 5.30) are
:class:`NonlinearPathConstraint`. Nothing here imports casadi or evaluates strings.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from flexdyn.errors import InputError

__all__ = [
    "LinearConstraint",
    "NonlinearPathConstraint",
    "Objective",
    "TimeSpec",
    "VerificationPlant",
    "SlewProblem",
    "group_constraint",
]


def _vec(value, n: int, *, name: str, item: str) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    arr = arr.ravel()
    if arr.size != n:
        raise InputError(f"expected {n} values, got {arr.size}", item=item, field=name)
    if np.any(np.isnan(arr)):
        raise InputError("contains NaN", item=item, field=name)
    return arr


@dataclass(frozen=True, eq=False)
class LinearConstraint:
    r"""Named constraint :math:`l \le G x \le u` (``G``: ``k x n``; ``l = u`` fixes).

    ``-inf``/``inf`` entries leave a side free.
    """

    name: str
    G: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        G = np.atleast_2d(np.asarray(self.G, dtype=float))
        object.__setattr__(self, "G", G)
        k = G.shape[0]
        object.__setattr__(self, "lower", _vec(self.lower, k, name="lower", item=self.name))
        object.__setattr__(self, "upper", _vec(self.upper, k, name="upper", item=self.name))

    def violation(self, X: np.ndarray) -> np.ndarray:
        """Violation (>= 0) of each row at states ``X`` (shape ``(n, P)``) -> ``(k, P)``."""
        Y = self.G @ X
        lo = np.where(np.isfinite(self.lower), self.lower, -np.inf)[:, None]
        hi = np.where(np.isfinite(self.upper), self.upper, np.inf)[:, None]
        return np.maximum(np.maximum(lo - Y, Y - hi), 0.0)

    def scale(self) -> np.ndarray:
        """Magnitude used for relative violations: ``max(|l|, |u|)`` over finite sides, else 1."""
        vals = np.stack([np.where(np.isfinite(self.lower), np.abs(self.lower), 0.0),
                         np.where(np.isfinite(self.upper), np.abs(self.upper), 0.0)])
        s = vals.max(axis=0)
        return np.where(s > 0, s, 1.0)


@dataclass(frozen=True, eq=False)
class NonlinearPathConstraint:
    r"""Named path constraint :math:`l \le c(x, u) \le u` with ``c`` a casadi builder.

    ``builder(x, u)`` uses casadi operations and returns a ``k``-vector.
    """

    name: str
    builder: Callable
    size: int
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "lower", _vec(self.lower, self.size, name="lower", item=self.name))
        object.__setattr__(self, "upper", _vec(self.upper, self.size, name="upper", item=self.name))


@dataclass(frozen=True)
class Objective:
    r"""``J = time * t_f + effort * \int u^T u dt`` (thesis eq. 4.25 has effort 200)."""

    time: float = 1.0
    effort: float = 0.0

    def __post_init__(self):
        for name in ("time", "effort"):
            v = float(getattr(self, name))
            if not np.isfinite(v) or v < 0:
                raise InputError("must be a finite number >= 0", item="objective", field=name)
        if self.time == 0 and self.effort == 0:
            raise InputError("time and effort weights are both zero", item="objective",
                             field="time")


@dataclass(frozen=True)
class TimeSpec:
    """Final time: free in ``[lower, upper]`` (fixed when ``lower == upper``); ``guess``."""

    guess: float | None = None
    lower: float = 0.0
    upper: float = np.inf

    def __post_init__(self):
        if self.lower < 0 or self.upper < self.lower:
            raise InputError(f"need 0 <= lower <= upper, got [{self.lower}, {self.upper}]",
                             item="time", field="lower")

    @property
    def fixed(self) -> bool:
        return self.lower == self.upper


@dataclass(frozen=True, eq=False)
class VerificationPlant:
    r"""The "full" dynamics a solution is verified on, when they differ from the design model.

    ``x_plant = state_map @ x`` and ``u_plant = input_map @ u`` (e.g. the nonlinear
    double-gimbal model for the modal fictitious-torque design of thesis eq. 5.30:
    only the real torques are applied, the fictitious ones are discarded).
    """

    dynamics: object
    state_map: np.ndarray
    input_map: np.ndarray
    name: str = "plant"

    def __post_init__(self):
        S = np.atleast_2d(np.asarray(self.state_map, dtype=float))
        if S.shape[0] != S.shape[1] or np.linalg.matrix_rank(S) < S.shape[0]:
            raise InputError("state map must be square and invertible", item=self.name,
                             field="state_map")
        object.__setattr__(self, "state_map", S)
        object.__setattr__(self, "input_map", np.atleast_2d(np.asarray(self.input_map, float)))


@dataclass(frozen=True, eq=False)
class SlewProblem:
    r"""A minimum-time (plus effort) slew problem.

    Parameters
    ----------
    dynamics : LinearDynamics or NonlinearDynamics
    initial, final : tuple of LinearConstraint
        Endpoint conditions (fixed, free or bounded).
    control_lower, control_upper : ndarray, shape (m,)
    path : tuple of LinearConstraint
        Constraints at every time (state boxes, deflections ``row @ x``).
    nonlinear_path : tuple of NonlinearPathConstraint
    objective : Objective
    time : TimeSpec
    name : str
    plant : VerificationPlant, optional
        Full (e.g. nonlinear) dynamics used by the verification instead of ``dynamics``.
    control_rate_lower, control_rate_upper : ndarray, shape (m,), optional
        Bounds on :math:`\dot u` (controls then continuous, piecewise linear; see
        :mod:`flexdyn.slew.rates`).
    initial_control, final_control : tuple of float or None, optional
        Control values at ``t = 0`` / ``t_f`` (``None`` entries free); need rate bounds.
    arm : ArmSlew, optional
        The structure a modal design model came from (:mod:`flexdyn.slew.chain`): the
        solution is then also verified on the exact arm.
    """

    dynamics: object
    initial: tuple = ()
    final: tuple = ()
    control_lower: np.ndarray | None = None
    control_upper: np.ndarray | None = None
    path: tuple = ()
    nonlinear_path: tuple = ()
    objective: Objective = field(default_factory=Objective)
    time: TimeSpec = field(default_factory=TimeSpec)
    name: str = "slew"
    plant: VerificationPlant | None = None
    control_rate_lower: np.ndarray | None = None
    control_rate_upper: np.ndarray | None = None
    initial_control: tuple | None = None
    final_control: tuple | None = None
    arm: object = None

    def __post_init__(self):
        m = self.dynamics.n_controls
        if self.control_rate_lower is not None or self.control_rate_upper is not None:
            rl = np.full(m, -np.inf) if self.control_rate_lower is None else self.control_rate_lower
            ru = np.full(m, np.inf) if self.control_rate_upper is None else self.control_rate_upper
            rl = _vec(rl, m, name="rate_lower", item="controls")
            ru = _vec(ru, m, name="rate_upper", item="controls")
            if np.any(rl > ru):
                raise InputError("rate lower bound above the upper bound", item="controls",
                                 field="rate_lower")
            object.__setattr__(self, "control_rate_lower", rl)
            object.__setattr__(self, "control_rate_upper", ru)
        for attr in ("initial_control", "final_control"):
            v = getattr(self, attr)
            if v is not None:
                v = tuple(None if e is None else float(e) for e in np.atleast_1d(
                    np.asarray(v, dtype=object)))
                if len(v) != m:
                    raise InputError(f"expected {m} values, got {len(v)}", item="controls",
                                     field=attr.split("_")[0])
                if self.control_rate_lower is None:
                    raise InputError("initial/final control values need rate bounds",
                                     item="controls", field=attr.split("_")[0])
                object.__setattr__(self, attr, v)
        lo = np.full(m, -np.inf) if self.control_lower is None else self.control_lower
        hi = np.full(m, np.inf) if self.control_upper is None else self.control_upper
        lo = _vec(lo, m, name="lower", item="controls")
        hi = _vec(hi, m, name="upper", item="controls")
        object.__setattr__(self, "control_lower", lo)
        object.__setattr__(self, "control_upper", hi)
        for attr in ("initial", "final", "path", "nonlinear_path"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        n = self.dynamics.n_states
        for c in self.initial + self.final + self.path:
            if c.G.shape[1] != n:
                raise InputError(f"acts on {c.G.shape[1]} states, the dynamics have {n}",
                                 item=c.name, field="G")

    @property
    def has_rate_bounds(self) -> bool:
        """Whether control-rate bounds are set (solved by :mod:`flexdyn.slew.rates`)."""
        return self.control_rate_lower is not None

    @property
    def n_states(self) -> int:
        return self.dynamics.n_states

    @property
    def n_controls(self) -> int:
        return self.dynamics.n_controls

    def with_changes(self, **changes) -> "SlewProblem":
        """A copy with some fields replaced (problems are immutable)."""
        return replace(self, **changes)

    def fixed_initial_state(self) -> np.ndarray | None:
        """The initial state if the initial conditions fix every state, else ``None``."""
        return _fixed_state(self.initial, self.n_states)

    def fixed_final_state(self) -> np.ndarray | None:
        """The final state if the final conditions fix every state, else ``None``."""
        return _fixed_state(self.final, self.n_states)

    def endpoint_guess(self, which: str) -> np.ndarray:
        """Least-squares state satisfying the fixed/bounded rows of ``initial``/``final``."""
        cons = self.initial if which == "initial" else self.final
        rows, vals = [], []
        for c in cons:
            for i in range(c.G.shape[0]):
                lo, hi = c.lower[i], c.upper[i]
                if np.isfinite(lo) and np.isfinite(hi):
                    target = 0.5 * (lo + hi)
                elif np.isfinite(lo):
                    target = lo
                elif np.isfinite(hi):
                    target = hi
                else:
                    continue
                rows.append(c.G[i])
                vals.append(target)
        if not rows:
            return np.zeros(self.n_states)
        sol, *_ = np.linalg.lstsq(np.array(rows), np.array(vals), rcond=None)
        return sol


def _fixed_state(cons, n) -> np.ndarray | None:
    rows, vals = [], []
    for c in cons:
        for i in range(c.G.shape[0]):
            if c.lower[i] == c.upper[i]:
                rows.append(c.G[i])
                vals.append(c.lower[i])
    if not rows:
        return None
    G = np.array(rows)
    if np.linalg.matrix_rank(G) < n:
        return None
    sol, *_ = np.linalg.lstsq(G, np.array(vals), rcond=None)
    return sol


def group_constraint(dynamics, *, on: str, lower, upper, name: str | None = None,
                     row=None, entries=None) -> LinearConstraint:
    """Constraint on the named group ``on`` of ``dynamics`` (optionally one ``row`` of it).

    Parameters
    ----------
    on : str
        Group name (``"x"``, ``"v"``, ``"q"``, a deflection...) or a state name.
    lower, upper : float or array
        Bounds (``lower == upper`` fixes; ``None`` entries are free).
    row : sequence of float, optional
        Constrain the combination ``row @ group`` instead of the group itself.
    entries : sequence of int, optional
        Keep only these rows of the group.
    """
    G = np.asarray(dynamics.group(on), dtype=float)
    label = on
    if entries is not None:
        G = G[list(entries)]
        label = f"{on}{list(entries)}"
    if row is not None:
        r = np.asarray(row, dtype=float).ravel()
        if r.size != G.shape[0]:
            raise InputError(f"row has {r.size} entries, '{on}' has {G.shape[0]}",
                             item=name or on, field="row")
        G = r[None, :] @ G
        label = f"{list(r)} . {on}"
    k = G.shape[0]

    def fill(v, default):
        if v is None:
            return np.full(k, default)
        arr = np.array([default if e is None else e for e in np.atleast_1d(np.asarray(v, dtype=object))],
                       dtype=float)
        return np.full(k, arr[0]) if arr.size == 1 else arr

    return LinearConstraint(name=name or label, G=G, lower=fill(lower, -np.inf),
                            upper=fill(upper, np.inf))
