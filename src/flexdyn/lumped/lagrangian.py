"""Equations of motion from energies by the Euler–Lagrange process (Gans 2015, §3.2–3.3, 6.3).

The user gives, in generalized coordinates :math:`q_i(t)` (``sympy.physics.mechanics``
``dynamicsymbols``), the kinetic energy ``T``, potential energy ``V``, Rayleigh dissipation
function ``F`` and the rate of work :math:`\\dot W = \\sum_i Q_i\\dot q_i` of the external
(non-conservative) forces. The equations

.. math:: \\frac{d}{dt}\\frac{\\partial L}{\\partial\\dot q_i} - \\frac{\\partial L}{\\partial q_i}
          = Q_i - \\frac{\\partial F}{\\partial\\dot q_i}, \\qquad L = T - V,
          \\qquad Q_i = \\frac{\\partial\\dot W}{\\partial\\dot q_i}

are formed with :class:`sympy.physics.mechanics.LagrangesMethod` (which returns
:math:`M(q)\\ddot q = f_L`), then the generalized forces and dissipation are added.
Force symbols in ``Ẇ`` (e.g. a motor torque ``τ``) are held constant while
differentiating and replaced afterwards through ``forces={τ: expression}`` — this is the
book's convention (a motor torque depends on the speed, but it is a *given* force in the
rate of work). First-order states (e.g. a motor current with inductance) are appended
with ``extra_states={i: di/dt}``.

State ordering everywhere: :math:`x = [q;\\ \\dot q;\\ z]` with ``z`` the extra states.
Linearization follows Gans Eq. 3.47 / §6.3: at an equilibrium, :math:`M_0 = M(q_0)`
(= ∂²T/∂q̇∂q̇), :math:`K_0 = -\\partial f/\\partial q` (= ∂²V/∂q∂q − ∂Q/∂q),
:math:`C_0 = -\\partial f/\\partial\\dot q` (= ∂²F/∂q̇∂q̇ − ∂Q/∂q̇), and ``A, B`` are the
Jacobians of the first-order right-hand side.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, dynamicsymbols

from flexdyn.errors import ConvergenceError, InputError, ModelError
from flexdyn.lumped.mck import MCKSystem

__all__ = ["derive_equations", "LagrangianSystem", "NumericModel", "Linearization",
           "Equilibrium", "motor_torque", "dynamicsymbols", "TIME"]

TIME = dynamicsymbols._t
"""The time symbol used by ``dynamicsymbols``."""


def _name(f) -> str:
    return getattr(getattr(f, "func", f), "__name__", str(f))


def _plain(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


@dataclass(frozen=True, eq=False)
class LagrangianSystem:
    """Equations of motion :math:`M(q)\\ddot q = f(q, \\dot q, z, u)`, :math:`\\dot z = h(q, \\dot q, z, u)`.

    Attributes
    ----------
    coordinates : tuple of sympy functions of time
    inputs : tuple of sympy symbols
    mass_matrix : sympy.Matrix, shape (n, n)
    forcing : sympy.Matrix, shape (n, 1)
    extra_states : tuple of sympy functions of time
    extra_rhs : sympy.Matrix, shape (k, 1)
    parameters : tuple of sympy symbols
        Every other free symbol; numeric values are given to :meth:`numeric`.
    T, V, F, work_rate : sympy expressions
        The energies as given (force symbols already replaced in ``work_rate``'s
        generalized forces ``Q``).
    Q : sympy.Matrix
        Generalized forces :math:`\\partial\\dot W/\\partial\\dot q` after substitution.
    """

    coordinates: tuple
    inputs: tuple
    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    extra_states: tuple
    extra_rhs: sp.Matrix
    parameters: tuple
    T: Any
    V: Any
    F: Any
    Q: sp.Matrix
    name: str = "lagrangian system"

    @property
    def n(self) -> int:
        """Number of generalized coordinates."""
        return len(self.coordinates)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the first-order state ``[q, q̇, z]``."""
        q = [_name(c) for c in self.coordinates]
        return tuple(q + [f"d{c}" for c in q] + [_name(z) for z in self.extra_states])

    def equations(self) -> list:
        """The equations of motion as ``sympy.Eq`` objects, ``(M q̈)_i = f_i``."""
        qdd = sp.Matrix([c.diff(TIME, 2) for c in self.coordinates])
        lhs = self.mass_matrix * qdd
        eqs = [sp.Eq(lhs[i], self.forcing[i]) for i in range(self.n)]
        eqs += [sp.Eq(z.diff(TIME), self.extra_rhs[j]) for j, z in enumerate(self.extra_states)]
        return eqs

    def equations_text(self) -> list[str]:
        """The equations of motion as readable lines, ``lhs = rhs``, with ``q`` for
        :math:`q(t)`, ``q'`` and ``q''`` for its derivatives (``sympy.Eq`` prints
        ``Derivative(q(t), (t, 2))``).

        Examples
        --------
        >>> x = dynamicsymbols("x")
        >>> m, k, f = sp.symbols("m k f")
        >>> s = derive_equations(T=m * x.diff()**2 / 2, V=k * x**2 / 2, work_rate=f * x.diff(),
        ...                      coordinates=[x], inputs=[f])
        >>> s.equations_text()
        ["m*x'' = f - k*x"]
        """
        sub = {}
        for c in (*self.coordinates, *self.extra_states):
            n = _name(c)
            sub[c.diff(TIME, 2)] = sp.Symbol(f"{n}''")
            sub[c.diff(TIME)] = sp.Symbol(f"{n}'")
        plain = {c: sp.Symbol(_name(c)) for c in (*self.coordinates, *self.extra_states)}
        lines = []
        for eq in self.equations():
            lhs, rhs = (sp.simplify(side).subs(sub).subs(plain) for side in (eq.lhs, eq.rhs))
            lines.append(f"{sp.sstr(lhs)} = {sp.sstr(rhs)}")
        return lines

    def symbols(self) -> dict:
        """Plain symbols standing for q, q̇, z (used by the numeric functions)."""
        q = [_plain(_name(c)) for c in self.coordinates]
        qd = [_plain("d" + _name(c)) for c in self.coordinates]
        z = [_plain(_name(c)) for c in self.extra_states]
        return {"q": q, "qd": qd, "z": z}

    def to_plain(self, expr):
        """Replace q̇(t), q(t), z(t) by plain symbols (derivatives first)."""
        s = self.symbols()
        sub = {c.diff(TIME): s["qd"][i] for i, c in enumerate(self.coordinates)}
        expr = sp.sympify(expr).subs(sub)
        sub2 = {c: s["q"][i] for i, c in enumerate(self.coordinates)}
        sub2.update({c: s["z"][j] for j, c in enumerate(self.extra_states)})
        return expr.subs(sub2)

    def numeric(self, params: Mapping | None = None) -> "NumericModel":
        """Fast numpy functions with the parameters substituted.

        Raises
        ------
        InputError
            A parameter is missing, unknown or not a finite number.
        """
        params = dict(params or {})
        byname = {str(p): p for p in self.parameters}
        values = {}
        for key, val in params.items():
            sym = key if isinstance(key, sp.Symbol) else byname.get(str(key))
            if sym is None or sym not in self.parameters:
                raise InputError(f"unknown parameter (the model has: "
                                 f"{', '.join(sorted(byname)) or 'none'})",
                                 item=self.name, field=str(key))
            try:
                v = float(val)
            except (TypeError, ValueError):
                raise InputError(f"expected a number, got {val!r}", item=self.name,
                                 field=str(key)) from None
            if not np.isfinite(v):
                raise InputError("must be finite", item=self.name, field=str(key))
            values[sym] = v
        missing = [str(p) for p in self.parameters if p not in values]
        if missing:
            raise InputError(f"missing value for parameter(s) {', '.join(missing)}",
                             item=self.name, field=missing[0])
        return NumericModel.build(self, values)


def motor_torque(motor, *, voltage, shaft_rate, current=None):
    """Torque expression of a :class:`flexdyn.lumped.motor.DCMotor` for ``forces={τ: …}``.

    Without inductance: :math:`K(e - K\\omega)/R` (Eq. 3.30). With inductance pass the
    current state ``current`` (a dynamicsymbol) and add
    ``extra_states={current: motor.current_rate(current, voltage, shaft_rate)}``; the
    torque is then :math:`K i`.
    """
    if current is None:
        if motor.has_inductance:
            raise InputError("this motor has an inductance: pass current= and an extra "
                             "state", item="motor_torque", field="current")
        return motor.torque(voltage, shaft_rate)
    return motor.torque_from_current(current)


def derive_equations(*, T, V=0, F=0, work_rate=0, coordinates: Sequence,
                     inputs: Sequence = (), forces: Mapping | None = None,
                     extra_states: Mapping | None = None,
                     name: str = "lagrangian system") -> LagrangianSystem:
    """Derive the equations of motion from T, V, F and the rate of work.

    Parameters
    ----------
    T, V, F : sympy expressions
        Kinetic and potential energies and Rayleigh dissipation function, in the
        coordinates (``dynamicsymbols``), their rates and parameters.
    work_rate : sympy expression
        :math:`\\dot W = \\sum Q_i\\dot q_i`, linear in the rates; force symbols in it are
        held constant while differentiating.
    coordinates : sequence of ``dynamicsymbols``
    inputs : sequence of sympy symbols
        Control inputs (voltages, torques …).
    forces : mapping symbol → expression, optional
        Substitutions applied to the generalized forces after differentiation.
    extra_states : mapping dynamicsymbol → expression, optional
        First-order states and their rates (e.g. motor currents).

    Returns
    -------
    LagrangianSystem

    Raises
    ------
    InputError
        A coordinate is not a function of time, does not appear in T, V or F, the rate of
        work is not linear in the rates, or an input does not appear.
    ModelError
        A coordinate's rate does not appear in T (singular mass matrix).

    Examples
    --------
    >>> x = dynamicsymbols("x")
    >>> m, k, c, f = sp.symbols("m k c f")
    >>> s = derive_equations(T=m * x.diff()**2 / 2, V=k * x**2 / 2, F=c * x.diff()**2 / 2,
    ...                      work_rate=f * x.diff(), coordinates=[x], inputs=[f])
    >>> s.equations()[0]
    Eq(m*Derivative(x(t), (t, 2)), -c*Derivative(x(t), t) + f - k*x(t))
    """
    qs = _checked_coordinates(coordinates, name)
    T, V, F, W = (sp.sympify(e) for e in (T, V, F, work_rate))
    qd = [q.diff(TIME) for q in qs]
    _check_energies(T, V, F, qs, qd, name)
    inputs = tuple(inputs)
    for u in inputs:
        if not isinstance(u, sp.Symbol):
            raise InputError(f"input '{u}' must be a sympy Symbol", item=name, field="inputs")
    Q = _generalized_forces(W, qd, forces, name)
    extra = _checked_extra_states(extra_states, name)
    Mm, fL = _lagrange_equations(T, V, F, qs, qd, Q)
    h = sp.Matrix([sp.sympify(extra[z]) for z in extra]) if extra else sp.zeros(0, 1)
    used = fL.free_symbols | h.free_symbols
    for u in inputs:
        if u not in used:
            raise InputError(f"input '{u}' does not appear in the equations of motion",
                             item=name, field="inputs")
    params = (Mm.free_symbols | fL.free_symbols | h.free_symbols) - {TIME, *inputs}
    return LagrangianSystem(coordinates=tuple(qs), inputs=inputs, mass_matrix=Mm, forcing=fL,
                            extra_states=tuple(extra), extra_rhs=h,
                            parameters=tuple(sorted(params, key=str)),
                            T=T, V=V, F=F, Q=Q, name=name)


def _checked_coordinates(coordinates, name) -> list:
    """The generalized coordinates: distinct functions of time."""
    qs = list(coordinates)
    if not qs:
        raise InputError("give at least one generalized coordinate", item=name,
                         field="coordinates")
    for q in qs:
        if not (isinstance(q, sp.Function) or isinstance(q, sp.core.function.AppliedUndef)) \
                or q.args != (TIME,):
            raise InputError(f"'{q}' is not a function of time: use "
                             "sympy.physics.mechanics.dynamicsymbols", item=name,
                             field="coordinates")
    if len(set(qs)) != len(qs):
        raise InputError("coordinates repeat", item=name, field="coordinates")
    return qs


def _check_energies(T, V, F, qs, qd, name) -> None:
    """Every coordinate appears in the energies, and its rate in T (else M is singular)."""
    energy = T + V + F
    for q, v in zip(qs, qd):
        if not (energy.has(q) or energy.has(v)):
            raise InputError(f"coordinate '{_name(q)}' does not appear in T, V or F "
                             "(wrong symbol, or a coordinate the model does not need)",
                             item=name, field="coordinates")
    for q, v in zip(qs, qd):
        if not T.has(v):
            raise ModelError(f"the kinetic energy does not depend on the rate of "
                             f"'{_name(q)}': the mass matrix is singular", item=name,
                             field="T")


def _generalized_forces(W, qd, forces, name) -> sp.Matrix:
    """:math:`Q_i = \\partial \\dot W / \\partial \\dot q_i` with the forces held as
    symbols (the rate of work must be linear in the rates), then ``forces`` substituted."""
    Q = sp.Matrix([sp.diff(W, v) for v in qd])
    for i in range(len(qd)):
        for w in qd:
            if sp.simplify(sp.diff(Q[i], w)) != 0:
                raise InputError("the rate of work must be linear in the rates "
                                 "(sum of force x velocity with the forces held as symbols; "
                                 "put speed-dependent forces in 'forces=')", item=name,
                                 field="work_rate")
    return Q.subs(dict(forces)) if forces else Q


def _checked_extra_states(extra_states, name) -> dict:
    """First-order states (dynamicsymbols) and their rates."""
    extra = dict(extra_states or {})
    for z in extra:
        if not isinstance(z, sp.core.function.AppliedUndef) or z.args != (TIME,):
            raise InputError(f"extra state '{z}' must be a dynamicsymbol", item=name,
                             field="extra_states")
    return extra


def _lagrange_equations(T, V, F, qs, qd, Q):
    """Mass matrix and forcing of :math:`M \\ddot q = f`: sympy's ``LagrangesMethod`` on
    :math:`L = T - V`, plus the generalized forces minus the Rayleigh dissipation
    :math:`\\partial F / \\partial \\dot q`."""
    lm = LagrangesMethod(T - V, qs)
    lm.form_lagranges_equations()
    dissip = sp.Matrix([sp.diff(F, v) for v in qd])
    return sp.Matrix(lm.mass_matrix), sp.Matrix(lm.forcing) + Q - dissip


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium ``(x0, u0)`` with the largest residual of the equations."""

    x: np.ndarray
    u: np.ndarray
    residual: float


@dataclass(frozen=True, eq=False)
class Linearization:
    """Linearized equations at an equilibrium (Gans Eq. 3.46–3.47, §6.3).

    Attributes
    ----------
    M0, C0, K0 : ndarray, shape (n, n)
        :math:`M_0\\ddot q + C_0\\dot q + K_0 q = \\dots` (``C0``, ``K0`` may be
        non-symmetric when forces depend on the state, e.g. motors, follower loads).
    A : ndarray, shape (N, N), B : ndarray, shape (N, m)
        :math:`\\dot x = Ax + Bu` in deviations from ``x0``, ``u0``.
    x0, u0 : ndarray
    state_names, input_names : tuple of str
    """

    M0: np.ndarray
    C0: np.ndarray
    K0: np.ndarray
    A: np.ndarray
    B: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    state_names: tuple
    input_names: tuple
    Bq: np.ndarray = field(default=None)

    def to_mck(self, *, name: str = "linearized") -> MCKSystem:
        """The second-order model (only without extra states and with symmetric K0, C0)."""
        n = self.M0.shape[0]
        if self.A.shape[0] != 2 * n:
            raise InputError("the model has first-order states; use to_statespace()",
                             field="extra_states")
        return MCKSystem(M=self.M0, C=self.C0, K=self.K0,
                         B=self.Bq if self.Bq is not None and self.Bq.size else None,
                         name=name, dofs=self.state_names[:n])

    def to_statespace(self, *, C=None):
        """``control.StateSpace`` of the linearization (full state output by default)."""
        import control

        N = self.A.shape[0]
        Cm = np.eye(N) if C is None else np.atleast_2d(np.asarray(C, dtype=float))
        D = np.zeros((Cm.shape[0], self.B.shape[1]))
        return control.ss(self.A, self.B, Cm, D, states=list(self.state_names),
                          inputs=list(self.input_names) or None)


@dataclass(frozen=True, eq=False)
class NumericModel:
    """Numeric (numpy) version of a :class:`LagrangianSystem` for simulation.

    ``rhs(t, x, u)`` returns :math:`\\dot x` for the state ``x = [q, q̇, z]`` (shape (N,));
    ``mass(q)``, ``force(q, qd, z, u)`` evaluate ``M`` and ``f``.
    """

    system: LagrangianSystem
    values: dict
    _mass: Any
    _force: Any
    _extra: Any
    _jac: Any
    _V: Any

    @classmethod
    def build(cls, system: LagrangianSystem, values: dict) -> "NumericModel":
        s = system.symbols()
        args = [s["q"], s["qd"], s["z"], list(system.inputs)]
        M = system.to_plain(system.mass_matrix.subs(values))
        f = system.to_plain(system.forcing.subs(values))
        h = system.to_plain(system.extra_rhs.subs(values)) if system.extra_states else None
        mass = sp.lambdify(args, M, modules="numpy", cse=True)
        force = sp.lambdify(args, f, modules="numpy", cse=True)
        extra = sp.lambdify(args, h, modules="numpy", cse=True) if h is not None else None
        xs = s["q"] + s["qd"] + s["z"]
        us = list(system.inputs)
        rows = f.col_join(h) if h is not None else f
        J = [rows.jacobian(xs), rows.jacobian(us) if us else sp.zeros(rows.shape[0], 0)]
        jac = sp.lambdify(args, J, modules="numpy", cse=True)
        Vn = sp.lambdify(args, system.to_plain(sp.sympify(system.V).subs(values)),
                         modules="numpy")
        return cls(system=system, values=values, _mass=mass, _force=force, _extra=extra,
                   _jac=jac, _V=Vn)

    @property
    def n(self) -> int:
        return self.system.n

    @property
    def n_states(self) -> int:
        return 2 * self.system.n + len(self.system.extra_states)

    @property
    def n_inputs(self) -> int:
        return len(self.system.inputs)

    def _split(self, x, u):
        n, k = self.n, len(self.system.extra_states)
        x = np.asarray(x, dtype=float)
        u = np.zeros(self.n_inputs) if u is None else np.atleast_1d(np.asarray(u, float))
        return list(x[:n]), list(x[n:2 * n]), list(x[2 * n:2 * n + k]), list(u)

    def mass(self, q) -> np.ndarray:
        return np.asarray(self._mass(list(q), [0.0] * self.n,
                                     [0.0] * len(self.system.extra_states),
                                     [0.0] * self.n_inputs), dtype=float)

    def force(self, q, qd, z=(), u=()) -> np.ndarray:
        return np.asarray(self._force(list(q), list(qd), list(z),
                                      list(u) or [0.0] * self.n_inputs), dtype=float).ravel()

    def potential(self, q) -> float:
        return float(self._V(list(q), [0.0] * self.n, [0.0] * len(self.system.extra_states),
                             [0.0] * self.n_inputs))

    def rhs(self, t, x, u=None) -> np.ndarray:
        """:math:`\\dot x` for ``x = [q, q̇, z]`` and input ``u``."""
        q, qd, z, uu = self._split(x, u)
        M = np.asarray(self._mass(q, qd, z, uu), dtype=float)
        f = np.asarray(self._force(q, qd, z, uu), dtype=float).ravel()
        qdd = np.linalg.solve(M, f)
        out = [np.asarray(qd, float), qdd]
        if self._extra is not None:
            out.append(np.asarray(self._extra(q, qd, z, uu), dtype=float).ravel())
        return np.concatenate(out)

    def residual(self, x, u=None) -> np.ndarray:
        """Equilibrium residual ``[f(q, q̇, z, u); h(...)]``."""
        q, qd, z, uu = self._split(x, u)
        r = [np.asarray(self._force(q, qd, z, uu), dtype=float).ravel()]
        if self._extra is not None:
            r.append(np.asarray(self._extra(q, qd, z, uu), dtype=float).ravel())
        return np.concatenate(r)

    def jacobians(self, x, u=None) -> tuple[np.ndarray, np.ndarray]:
        """``∂[f; h]/∂x`` and ``∂[f; h]/∂u`` at ``(x, u)``."""
        q, qd, z, uu = self._split(x, u)
        Jx, Ju = self._jac(q, qd, z, uu)
        Jx = np.asarray(Jx, dtype=float)
        return Jx, np.asarray(Ju, dtype=float).reshape(Jx.shape[0], self.n_inputs)

    def equilibrium(self, *, u=None, fixed: Mapping | None = None, unknowns: Sequence = (),
                    guess: Mapping | None = None, tol: float = 1e-9) -> Equilibrium:
        """Solve :math:`f(q, 0, z, u) = 0`, :math:`h(q, 0, z, u) = 0`.

        Parameters
        ----------
        u : array_like, optional
            Inputs (zero by default); entries named in ``unknowns`` are solved for.
        fixed : mapping name → value, optional
            Coordinates held at given values (then as many inputs must be unknowns).
        unknowns : sequence of str
            Inputs to solve for.
        guess : mapping name → value, optional
            Start of the search; among several exact solutions the nearest is returned.

        Raises
        ------
        InputError
            No equilibrium exists (the equations have no real solution), or the unknown
            count does not match the equation count, or an unknown name.
        ConvergenceError
            The numerical search failed (no conclusion about existence).
        """
        sysm = self.system
        s = sysm.symbols()
        names_x = [_name(c) for c in sysm.coordinates] + [_name(z) for z in sysm.extra_states]
        sym_x = s["q"] + s["z"]
        names_u = [str(v) for v in sysm.inputs]
        fixed = dict(fixed or {})
        guess = dict(guess or {})
        for key in list(fixed) + list(guess):
            if key not in names_x and key not in names_u:
                raise InputError(f"unknown name (states: {', '.join(names_x)}; inputs: "
                                 f"{', '.join(names_u) or 'none'})", item="equilibrium",
                                 field=str(key))
        u_vals = np.zeros(len(names_u)) if u is None else np.atleast_1d(np.asarray(u, float))
        if u_vals.size != len(names_u):
            raise InputError(f"expected {len(names_u)} inputs", item="equilibrium", field="u")
        for name in unknowns:
            if name not in names_u:
                raise InputError("not an input of the model", item="equilibrium",
                                 field=str(name))
        unk_syms, unk_names = [], []
        sub = {v: 0 for v in s["qd"]}
        for name, sym in zip(names_x, sym_x):
            if name in fixed:
                sub[sym] = float(fixed[name])
            else:
                unk_syms.append(sym)
                unk_names.append(name)
        for j, name in enumerate(names_u):
            if name in unknowns:
                unk_syms.append(sysm.inputs[j])
                unk_names.append(name)
            else:
                sub[sysm.inputs[j]] = float(fixed.get(name, u_vals[j]))
        rows = sysm.to_plain(sysm.forcing.subs(self.values))
        if sysm.extra_states:
            rows = rows.col_join(sysm.to_plain(sysm.extra_rhs.subs(self.values)))
        eqs = [sp.simplify(e) for e in rows.subs(sub)]
        eqs = [e for e in eqs if e != 0]
        g0 = np.array([float(guess.get(nm, 0.0)) for nm in unk_names])
        # unknowns absent from every equation (e.g. a cart position) stay at the guess
        active = [i for i, sym in enumerate(unk_syms) if any(e.has(sym) for e in eqs)]
        if len(eqs) > len(active):
            raise InputError(f"{len(eqs)} equilibrium equations but only {len(active)} "
                             f"unknowns ({', '.join(unk_names[i] for i in active) or 'none'}"
                             "): fix fewer values or solve for an input", item="equilibrium",
                             field="unknowns")
        sol = g0.copy()
        if eqs:
            a_syms = [unk_syms[i] for i in active]
            a_names = [unk_names[i] for i in active]
            part = self._solve_symbolic(eqs, a_syms, a_names, g0[active])
            if part is None:
                part = self._solve_numeric(eqs, a_syms, a_names, g0[active], tol)
            sol[active] = part
        # assemble
        x = np.zeros(self.n_states)
        uu = u_vals.astype(float).copy()
        vals = dict(zip(unk_names, sol))
        n = self.n
        for i, nm in enumerate(names_x):
            v = float(fixed[nm]) if nm in fixed else vals[nm]
            idx = i if i < n else n + i  # extra states sit after q̇
            x[idx] = v
        for j, nm in enumerate(names_u):
            if nm in vals:
                uu[j] = vals[nm]
            elif nm in fixed:
                uu[j] = float(fixed[nm])
        res = float(np.max(np.abs(self.residual(x, uu)))) if self.n_states else 0.0
        return Equilibrium(x=x, u=uu, residual=res)

    @staticmethod
    def _solve_symbolic(eqs, syms, names, g0):
        if len(syms) > 3:
            return None
        try:
            sols = sp.solve(eqs, syms, dict=True)
        except (NotImplementedError, ValueError, TypeError):
            return None
        if sols is None:
            return None
        real = []
        for d in sols:
            if any(s not in d for s in syms):
                return None  # a family of solutions: let the numeric solver pick one
            try:
                vec = np.array([complex(sp.N(d[s])) for s in syms])
            except (TypeError, ValueError):
                return None
            if np.all(np.isfinite(vec)) and np.all(np.abs(vec.imag) <= 1e-12 *
                                                   (1 + np.abs(vec.real))):
                real.append(vec.real)
        if not real:
            raise InputError(f"no equilibrium exists: the equations have no real solution "
                             f"for {', '.join(names)}", item="equilibrium", field=names[0])
        real.sort(key=lambda v: float(np.linalg.norm(v - g0)))
        return real[0]

    @staticmethod
    def _solve_numeric(eqs, syms, names, g0, tol):
        from scipy.optimize import root

        fun = sp.lambdify([syms], eqs, modules="numpy")
        jac = sp.lambdify([syms], sp.Matrix(eqs).jacobian(syms), modules="numpy")
        r = root(lambda v: np.asarray(fun(v), float).ravel(), g0,
                 jac=lambda v: np.asarray(jac(v), float), method="hybr")
        res = np.max(np.abs(np.asarray(fun(r.x), float)))
        scale = 1.0 + max(np.max(np.abs(np.asarray(fun(g0), float))), 0.0)
        if not r.success or res > tol * scale:
            raise ConvergenceError(f"no equilibrium found near the guess for "
                                   f"{', '.join(names)} (residual {res:.3g})",
                                   advice="give a better guess= or fix a coordinate")
        return r.x

    def linearize(self, x0, u0=None, *, tol: float = 1e-8) -> Linearization:
        """Jacobian linearization at an equilibrium (Gans §6.3).

        Raises
        ------
        InputError
            ``(x0, u0)`` is not an equilibrium (residual above ``tol`` times the size of
            the terms), or has wrong size.
        ModelError
            The mass matrix is singular at ``q0``.
        """
        x0 = np.asarray(x0, dtype=float).ravel()
        if x0.size != self.n_states:
            raise InputError(f"must have {self.n_states} entries {self.system.state_names}",
                             item="linearize", field="x0")
        u0 = np.zeros(self.n_inputs) if u0 is None else np.atleast_1d(np.asarray(u0, float))
        n = self.n
        if np.any(x0[n:2 * n] != 0):
            raise InputError("an equilibrium has zero rates", item="linearize", field="x0")
        res = self.residual(x0, u0)
        Jx, Ju = self.jacobians(x0, u0)
        scale = 1.0 + np.max(np.abs(Jx)) * (1.0 + np.max(np.abs(x0))) + \
            (np.max(np.abs(Ju)) * (1.0 + np.max(np.abs(u0))) if Ju.size else 0.0)
        if np.max(np.abs(res)) > tol * scale:
            i = int(np.argmax(np.abs(res)))
            raise InputError(f"not an equilibrium: equation {i + 1} has residual "
                             f"{res[i]:.3g} (use equilibrium() to find one)",
                             item="linearize", field="x0")
        M0 = self.mass(x0[:n])
        if np.linalg.cond(M0) > 1e12:
            raise ModelError("the mass matrix is singular at this configuration",
                             item="linearize", field="x0")
        Fq, Fqd = Jx[:n, :n], Jx[:n, n:2 * n]
        k = len(self.system.extra_states)
        N = 2 * n + k
        A = np.zeros((N, N))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n, :] = np.linalg.solve(M0, Jx[:n, :])
        if k:
            A[2 * n:, :] = Jx[n:, :]
        B = np.zeros((N, self.n_inputs))
        if self.n_inputs:
            B[n:2 * n, :] = np.linalg.solve(M0, Ju[:n, :])
            if k:
                B[2 * n:, :] = Ju[n:, :]
        return Linearization(M0=M0, C0=-Fqd, K0=-Fq, A=A, B=B, x0=x0, u0=u0,
                             state_names=self.system.state_names,
                             input_names=tuple(str(v) for v in self.system.inputs),
                             Bq=Ju[:n, :] if self.n_inputs else np.zeros((n, 0)))
