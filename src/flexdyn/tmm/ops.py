r"""The primitive operations a chain is made of (what elements compile to).

Every physical element of :mod:`flexdyn.model` is a short sequence of these
operations; the sweep, the transfer matrices, the mirror image, the energies of the
Rayleigh check and the rigid-body kinematics are defined once here, on the primitives,
so no code anywhere switches on element types.

* :class:`Point` -- a point dynamic stiffness ``P(s) = P0 + s P1 + s^2 P2`` at a station
  (masses, springs, dampers, rigid-body inertia): ``f+ = f- + P u``.
* :class:`PointImpedance` -- a rational impedance ``Z(s) = N(s)/D(s)`` on one rotation
  (a controlled joint to ground).
* :class:`Map` -- a rigid kinematic map ``u_b = R u_a`` (rigid body, turn of the axes).
* :class:`Release` -- a new rotation on the right joined to the left one by an impedance
  ``Z`` (hinge: ``k``, pin: ``0``, elbow joint: rational), ``theta_b - theta_a = M / Z``.
* :class:`Constrain` -- displacements fixed at a station (intermediate support).
* :class:`Uniform` -- a straight uniform member: fields (:mod:`flexdyn.tmm.fields`) placed
  at their DOFs, and DOFs carried rigidly (axially / torsionally rigid members).
* :class:`Composite` -- branches joined at both ends (parallel element); each branch is
  a list of operations, condensed to its two end stations by the same sweep.

Energies (undamped, ``s = i omega``, ``lambda = omega^2``). For an operation with real
symmetric dynamic stiffness ``P(lambda)`` acting on displacements ``u``, the internal
motion is stationary, so ``U - lambda T* = u^T P u / 2`` and ``dP/dlambda = -2 T* /
|u|^2``-style (Hellmann-Feynman): ``T* = u^T P_s2 u / 2`` and
``U = u^T (P - s2 P_s2) u / 2`` with ``P_s2 = dP/d(s^2)`` (a complex-step derivative).
This holds for every operation -- masses, springs, joints with motor and shaft, members,
parallel elements -- without knowing what is inside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from flexdyn.tmm.laplace import Laplace

__all__ = ["Op", "Point", "PointImpedance", "Map", "Release", "Constrain", "Uniform",
           "Composite", "NoTransfer", "s2_derivative"]

_CSTEP = 1e-30


class NoTransfer(ValueError):
    """The operation releases or constrains a state variable and has no transfer matrix."""


def s2_derivative(fun, omega):
    """``(F, dF/d(s^2))`` of a real analytic ``F(lap)`` at ``s = i omega`` (complex step)."""
    omega = float(omega)
    s2 = -omega * omega
    h = _CSTEP * max(1.0, abs(s2))
    s2c = np.array([complex(s2, h)])
    lap = Laplace(s=np.sqrt(s2c), s2=s2c, real=False)
    F = fun(lap)
    return F.real, F.imag / h


def _poly_at(c, s):
    return np.polyval(np.asarray(c, dtype=float), s)


class Op:
    """Base class of the primitives (see module docstring)."""

    #: axial extent (m); point operations have none
    length = 0.0
    #: distributed member (can be split, grouped, counted by a clamped-clamped count)
    is_member = False

    damped = False

    def apply(self, state, lap):  # pragma: no cover - abstract
        raise NotImplementedError

    def transfer(self, lap, kind):
        """Exact transfer matrix ``(n, 2d, 2d)`` in ``[u; f]`` order."""
        raise NoTransfer(f"{type(self).__name__} has no transfer matrix")

    def mirrored(self, kind) -> "Op":
        """The operation seen with x reversed (``u -> Q u``, ``f -> -Q f``)."""
        return self

    def dynamic(self, lap, kind):
        """Dynamic stiffness over the displacements the operation acts on (for energies)."""
        return None

    def energy_dofs(self, kind, ua, ub):
        """The displacement vector the dynamic stiffness of :meth:`dynamic` acts on."""
        return None

    def energies(self, kind, omega, ua, ub):
        """Strain energy ``U`` and reference kinetic energy ``T*`` at ``omega`` for the
        displacements ``ua`` before and ``ub`` after (each ``(d,)``)."""
        x = self.energy_dofs(kind, ua, ub)
        if x is None:
            return 0.0, 0.0
        P, Ps2 = s2_derivative(lambda lap: self.dynamic(lap, kind)[0], omega)
        s2 = -float(omega) ** 2
        T = 0.5 * float(x @ Ps2 @ x)
        U = 0.5 * float(x @ (P - s2 * Ps2) @ x)
        return U, T

    def kinematics(self, kind, X, new_parameter, fix):
        """Act on the rigid-motion parameter map ``u = X p`` (rigid-body mode count):
        return the map after the operation; call ``fix(rows)`` for constraints on ``p`` and
        ``new_parameter(dof)`` for a released rotation."""
        return X

    def pole_factor(self, lap):
        """Entire function whose zeros are the poles this operation adds (or ``None``)."""
        return None

    def scale(self, total_length):
        """Candidate characteristic frequencies (rad/s) of the chain, for scaling searches
        (``total_length``: the chain's length)."""
        return ()

    def undamped(self) -> "Op":
        """The operation without its damping (the default: it has none)."""
        return self


# ---------------------------------------------------------------------------- points
@dataclass(frozen=True, eq=False)
class Point(Op):
    """``P(s) = P0 + s P1 + s^2 P2`` (each ``(d, d)`` symmetric, ``None`` for zero)."""

    P0: np.ndarray | None = None
    P1: np.ndarray | None = None
    P2: np.ndarray | None = None

    @property
    def damped(self):
        return self.P1 is not None and bool(np.any(self.P1))

    def matrix(self, lap, d):
        P = np.zeros((lap.n, d, d), dtype=lap.dtype if not self.damped else complex)
        if self.P0 is not None:
            P = P + self.P0
        if self.P1 is not None and np.any(self.P1):
            P = P + lap.s[:, None, None] * self.P1
        if self.P2 is not None:
            P = P + lap.s2[:, None, None] * self.P2
        return P

    def apply(self, state, lap):
        P = self.matrix(lap, state.d)
        state.add_point(P, _point_bound(P) if state.bounded else None)

    def transfer(self, lap, kind):
        return point_transfer(self.matrix(lap, kind.d))

    def mirrored(self, kind):
        Q = kind.Q
        f = (lambda A: None if A is None else Q @ A @ Q)
        return Point(P0=f(self.P0), P1=f(self.P1), P2=f(self.P2))

    def dynamic(self, lap, kind):
        return self.matrix(lap, kind.d)

    def undamped(self):
        return Point(P0=self.P0, P2=self.P2)

    def energy_dofs(self, kind, ua, ub):
        return ua

    def kinematics(self, kind, X, new_parameter, fix):
        if self.P0 is not None and np.any(self.P0):
            fix(self.P0 @ X)
        return X

    def scale(self, total_length):
        out = []
        if self.P0 is not None and self.P2 is not None:
            k, m = np.trace(self.P0), np.trace(self.P2)
            if k > 0 and m > 0:
                out.append(math.sqrt(k / m))
        return tuple(out)


def _point_bound(P):
    from flexdyn.tmm.bounds import U

    return 4.0 * U * np.abs(P)


def point_transfer(P):
    """``[[I, 0], [P, I]]`` for a batch of point stiffnesses ``(n, d, d)``."""
    n, d = P.shape[0], P.shape[1]
    T = np.zeros((n, 2 * d, 2 * d), dtype=P.dtype)
    T[:, range(2 * d), range(2 * d)] = 1.0
    T[:, d:, :d] = P
    return T


@dataclass(frozen=True, eq=False)
class PointImpedance(Op):
    """Rational impedance ``Z = N(s)/D(s)`` on displacement ``dof`` (to ground)."""

    dof: int
    num: tuple
    den: tuple

    @property
    def damped(self):
        return _odd_powers(self.num) or _odd_powers(self.den)

    def impedance(self, lap):
        if lap.real:
            return np.asarray(_even(self.num, lap.s2) / _even(self.den, lap.s2), dtype=float)
        return _poly_at(self.num, lap.s) / _poly_at(self.den, lap.s)

    def matrix(self, lap, d):
        Z = self.impedance(lap)
        P = np.zeros((lap.n, d, d), dtype=np.result_type(Z, lap.dtype))
        P[:, self.dof, self.dof] = Z
        return P

    def apply(self, state, lap):
        P = self.matrix(lap, state.d)
        state.add_point(P, _rational_bound(self.num, self.den, lap, P) if state.bounded else None)
        if lap.real:
            state.add_count(*_internal_modes(self.den, lap))

    def transfer(self, lap, kind):
        return point_transfer(self.matrix(lap, kind.d))

    def dynamic(self, lap, kind):
        return self.matrix(lap, kind.d)

    def energy_dofs(self, kind, ua, ub):
        return ua

    def kinematics(self, kind, X, new_parameter, fix):
        z0 = _static(self.num, self.den)
        if z0 != 0.0:
            fix(X[self.dof:self.dof + 1])
        return X

    def pole_factor(self, lap):
        return _poly_at(self.den, lap.s)


def _odd_powers(c):
    c = np.asarray(c, dtype=float)[::-1]
    return bool(np.any(c[1::2] != 0))


def _even(c, s2):
    """``p(s)`` for a polynomial with only even powers, evaluated at ``s^2``."""
    c = np.asarray(c, dtype=float)[::-1][::2][::-1]
    return np.polyval(c, s2)


#: relative distance below which an internal mode's frequency and omega^2 are too close
#: for the count to say on which side of it omega lies
INTERNAL_MODE_RTOL = 1e-12


def _internal_modes(den, lap):
    r"""Wittrick-Williams ``J0`` of the network behind a rational impedance (real path).

    ``Z = N(s)/D(s)`` condenses internal degrees of freedom (a motor inertia behind a
    shaft: ``D = n^2 (J_m s^2 + k_p) + k_s``); held at its terminals, the network vibrates
    at the zeros of ``D``, ``omega_p^2`` the positive roots of ``D(s^2 = -x)``. Each such
    mode below ``omega`` is a natural frequency of the clamped network, so it counts in
    ``J(omega) = J0 + s{K}`` exactly like a member's clamped-clamped modes (Wittrick &
    Williams 1971). Returns ``(J0 (n,), certain (n,))``, ``(None, None)`` when ``D`` is
    constant; ``omega`` within :data:`INTERNAL_MODE_RTOL` of a root is uncertain.
    """
    c = np.trim_zeros(np.asarray(den, dtype=float), "f")
    ce = c[::-1][::2]                          # coefficients of s^0, s^2, s^4, ...
    if ce.size <= 1:
        return None, None
    q = (ce * (-1.0) ** np.arange(ce.size))[::-1]    # D(s^2 = -x) as a polynomial in x
    r = np.roots(q)
    r = np.real(r[(np.abs(np.imag(r)) <= 1e-12 * np.abs(r)) & (np.real(r) > 0)])
    x = -np.real(np.asarray(lap.s2))
    J0 = np.sum(x[:, None] > r[None, :], axis=1).astype(np.int64)
    ok = np.all(np.abs(x[:, None] - r[None, :]) > INTERNAL_MODE_RTOL * r[None, :], axis=1)
    return J0, ok


def _static(num, den):
    d0 = float(np.asarray(den, dtype=float)[-1])
    n0 = float(np.asarray(num, dtype=float)[-1])
    if d0 == 0.0:
        return math.inf
    return n0 / d0


def _rational_bound(num, den, lap, P):
    """Rounding bound of ``N(s)/D(s)`` by Horner (``gamma_2n`` of the magnitude sums)."""
    from flexdyn.tmm.bounds import SAFETY, U

    a = np.abs(lap.s)
    nn = np.polyval(np.abs(np.asarray(num, float)), a)
    dd = np.polyval(np.abs(np.asarray(den, float)), a)
    D = np.abs(_poly_at(den, lap.s))
    k = 2 * (len(num) + len(den)) + 4
    eps = SAFETY * k * U
    with np.errstate(all="ignore"):
        rel = eps * (nn / np.maximum(np.abs(_poly_at(num, lap.s)), 1e-300) + dd / D)
    E = np.abs(P) * np.nan_to_num(rel, nan=np.inf, posinf=np.inf)[:, None, None]
    return np.where(np.abs(P) > 0, E, 0.0)


# -------------------------------------------------------------------------- kinematics
@dataclass(frozen=True, eq=False, kw_only=True)
class Map(Op):
    """Rigid map ``u_b = R u_a`` (``R`` constant ``(d, d)``, invertible); ``rotation3`` is the
    3-D turn of the local axes it stands for (``None``: the axes keep their directions)."""

    R: np.ndarray
    length: float = 0.0
    rotation3: np.ndarray | None = None

    def apply(self, state, lap):
        state.map(self.R)

    def transfer(self, lap, kind):
        d = kind.d
        Rit = np.linalg.inv(self.R).T
        T = np.zeros((lap.n, 2 * d, 2 * d), dtype=lap.dtype)
        T[:, :d, :d] = self.R
        T[:, d:, d:] = Rit
        return T

    def mirrored(self, kind):
        Q = kind.Q
        r3 = None if self.rotation3 is None else self.rotation3.T
        return Map(R=Q @ np.linalg.inv(self.R) @ Q, length=self.length, rotation3=r3)

    def kinematics(self, kind, X, new_parameter, fix):
        return self.R @ X


@dataclass(frozen=True, eq=False)
class Release(Op):
    """New rotation ``dof`` on the right, joined by the impedance ``Z = num/den``
    (``theta_b - theta_a = f / Z``; a pin has ``num = (0,)``)."""

    dof: int
    num: tuple = (0.0,)
    den: tuple = (1.0,)

    @property
    def damped(self):
        return _odd_powers(self.num) or _odd_powers(self.den)

    @property
    def is_pin(self) -> bool:
        return not np.any(np.asarray(self.num, dtype=float))

    def impedance(self, lap):
        if self.is_pin:
            return np.zeros(lap.n, dtype=lap.dtype)
        if lap.real:
            return np.asarray(_even(self.num, lap.s2) / _even(self.den, lap.s2), dtype=float)
        return _poly_at(self.num, lap.s) / _poly_at(self.den, lap.s)

    def apply(self, state, lap):
        Z = self.impedance(lap)
        EZ = None
        if state.bounded and not self.is_pin:
            EZ = _rational_bound(self.num, self.den, lap, Z[:, None, None])[:, 0, 0]
        if state.try_full():
            state.release_full(Z, self.dof, EZ)
        else:
            state.release(Z, self.dof, EZ)
        if lap.real and not self.is_pin:
            state.add_count(*_internal_modes(self.den, lap))

    def transfer(self, lap, kind):
        if self.is_pin:
            raise NoTransfer("a pin releases the moment and has no transfer matrix")
        d = kind.d
        Z = self.impedance(lap)
        T = np.zeros((lap.n, 2 * d, 2 * d), dtype=np.result_type(Z, lap.dtype))
        T[:, range(2 * d), range(2 * d)] = 1.0
        T[:, self.dof, d + self.dof] = 1.0 / Z
        return T

    def dynamic(self, lap, kind):
        Z = self.impedance(lap)
        P = np.zeros((lap.n, 2, 2), dtype=np.result_type(Z, lap.dtype))
        P[:, 0, 0] = P[:, 1, 1] = Z
        P[:, 0, 1] = P[:, 1, 0] = -Z
        return P

    def energy_dofs(self, kind, ua, ub):
        if self.is_pin:
            return None
        return np.array([ua[self.dof], ub[self.dof]])

    def kinematics(self, kind, X, new_parameter, fix):
        if _static(self.num, self.den) == 0.0:
            return new_parameter(X, self.dof)
        return X

    def pole_factor(self, lap):
        if self.is_pin:
            return None
        return _poly_at(self.den, lap.s)


@dataclass(frozen=True, eq=False)
class Constrain(Op):
    """Displacements ``c . u = 0`` at a station (rows ``(k, d)``)."""

    rows: np.ndarray

    def apply(self, state, lap):
        for c in self.rows:
            state.constrain(c)

    def mirrored(self, kind):
        return Constrain(rows=self.rows @ kind.Q)

    def kinematics(self, kind, X, new_parameter, fix):
        fix(self.rows @ X)
        return X


# ----------------------------------------------------------------------------- members
@dataclass(frozen=True, eq=False)
class Placed:
    """A field at its DOFs: bending ``(w, psi)`` with ``psi = sign u[psi]``, or a rod ``(i,)``."""

    field: object
    dofs: tuple
    sign: float = 1.0

    def signs(self):
        k = len(self.dofs)
        s = np.ones(2 * k)
        if k == 2:
            s[1] = s[3] = self.sign
        return s


@dataclass(frozen=True, eq=False, kw_only=True)
class Uniform(Op):
    """A straight uniform member of ``length``: its fields placed at their DOFs, the
    remaining DOFs carried rigidly with inertia ``rigid_inertia[i] s^2`` (total, on DOF
    ``i``; zero when the kind has no such DOF in the member)."""

    length: float
    fields: tuple
    d: int
    rigid: tuple = ()
    rigid_inertia: tuple = ()
    splittable: bool = True
    is_member = True

    @property
    def damped(self):
        return any(p.field.damped for p in self.fields)

    @property
    def elastic(self):
        idx = sorted(i for p in self.fields for i in p.dofs)
        return idx

    def undamped(self):
        return replace(self, fields=tuple(replace(p, field=p.field.undamped())
                                          for p in self.fields))

    def with_length(self, length):
        return replace(self, length=float(length))

    def split(self, fraction):
        return self.with_length(self.length * fraction), \
            self.with_length(self.length * (1.0 - fraction))

    def phase(self, lap):
        return max(p.field.phase(lap, self.length) for p in self.fields)

    def clamped_bound(self, lap):
        return min(p.field.clamped_bound(lap) for p in self.fields)

    # -- matrices over the elastic DOFs (index positions of self.elastic, both ends)
    def _blocks(self):
        el = self.elastic
        pos = {i: k for k, i in enumerate(el)}
        return el, pos

    def _whole(self):
        """The one field's signs outer product when a single field covers every elastic DOF
        in order (its matrices are the member's, up to signs: no scatter needed)."""
        if len(self.fields) != 1:
            return None
        p = self.fields[0]
        el, pos = self._blocks()
        if [pos[i] for i in p.dofs] != list(range(len(el))):
            return None
        S = p.signs()
        return S[:, None] * S[None, :]

    def stiffness(self, lap, *, count=False, bound=False):
        """``D`` over the elastic DOFs ``[u_a(e); u_b(e)]`` (and ``J0``; ``E``, ``ok``)."""
        SS = self._whole()
        if SS is not None:
            # one field over all elastic DOFs: its matrices, signs applied (exact, +-1)
            out = self.fields[0].field.stiffness(lap, self.length, count=count, bound=bound)
            out = out if isinstance(out, tuple) else (out,)
            n, e2 = lap.n, SS.shape[0]
            D = np.empty((n, e2, e2), dtype=lap.dtype if not self.damped else complex)
            D[...] = out[0] * SS if np.any(SS < 0) else out[0]     # a new array
            res = (D,)
            if count:
                res += (np.zeros(n, dtype=np.int64) + out[1],)
            if bound:
                E = np.zeros((n, e2, e2))
                E[...] = out[2 if count else 1]
                ok = np.ones(n, dtype=bool)
                res += (E, ok & out[3] if count else ok)
            return res if len(res) > 1 else D
        el, pos = self._blocks()
        e = len(el)
        n = lap.n
        D = np.zeros((n, 2 * e, 2 * e), dtype=lap.dtype if not self.damped else complex)
        E = np.zeros((n, 2 * e, 2 * e)) if bound else None
        J0 = np.zeros(n, dtype=np.int64) if count else None
        ok = np.ones(n, dtype=bool)
        for p in self.fields:
            out = p.field.stiffness(lap, self.length, count=count, bound=bound)
            out = out if isinstance(out, tuple) else (out,)
            Db = out[0]
            k = 1
            if count:
                J0 = J0 + out[1]
                k = 2
            idx = [pos[i] for i in p.dofs] + [e + pos[i] for i in p.dofs]
            S = p.signs()
            r, c = np.ix_(idx, idx)
            D[:, r, c] = Db * S[:, None] * S[None, :]
            if bound:
                E[:, r, c] = out[k]
                if count:
                    ok = ok & out[k + 1]
        res = (D,) + ((J0,) if count else ()) + ((E, ok) if bound else ())
        return res if len(res) > 1 else D

    def elastic_transfer(self, lap, *, bound=False):
        """Transfer matrix over the elastic DOFs ``[u(e); f(e)]`` (short members)."""
        SS = self._whole()
        if SS is not None:
            # one field over all elastic DOFs: its matrix, signs applied (exact, +-1)
            out = self.fields[0].field.transfer(lap, self.length, bound=bound)
            Tb, Eb = out if bound else (out, None)
            n, e2 = lap.n, SS.shape[0]
            T = np.empty((n, e2, e2), dtype=lap.dtype if not self.damped else complex)
            T[...] = Tb * SS if np.any(SS < 0) else Tb               # a new array
            if not bound:
                return T
            E = np.zeros((n, e2, e2))
            E[...] = Eb
            return T, E
        el, pos = self._blocks()
        e = len(el)
        T = np.zeros((lap.n, 2 * e, 2 * e), dtype=lap.dtype if not self.damped else complex)
        E = np.zeros((lap.n, 2 * e, 2 * e)) if bound else None
        for p in self.fields:
            out = p.field.transfer(lap, self.length, bound=bound)
            Tb, Eb = out if bound else (out, None)
            idx = [pos[i] for i in p.dofs] + [e + pos[i] for i in p.dofs]
            S = p.signs()
            r, c = np.ix_(idx, idx)
            T[:, r, c] = Tb * S[:, None] * S[None, :]
            if bound:
                E[:, r, c] = Eb
        return (T, E) if bound else T

    def pole(self, lap):
        """``(phase, log|.|)`` of ``det D_ab`` over the elastic DOFs: ``(-1)^e / prod
        det T_uf`` of the fields (each computed stably, see the fields)."""
        ph = np.ones(lap.n, dtype=lap.dtype if not self.damped else complex)
        la = np.zeros(lap.n)
        for p in self.fields:
            fp, fl = p.field.log_det_tuf(lap, self.length)
            ph = ph * (1.0 / fp)
            la = la - fl
        e = len(self.elastic)
        return ph * (-1.0) ** e, la

    def rigid_point(self, lap):
        """Inertia of the rigidly carried DOFs as a point stiffness ``(n, d, d)``."""
        P = np.zeros((lap.n, self.d, self.d), dtype=lap.dtype)
        for i, m in zip(self.rigid, self.rigid_inertia):
            P[:, i, i] = m * lap.s2
        return P

    def apply(self, state, lap):
        count = state.count is not None
        bound = state.bounded
        out = self.stiffness(lap, count=count, bound=bound)
        out = out if isinstance(out, tuple) else (out,)
        D = out[0]
        J0 = out[1] if count else None
        E, ok = (out[-2], out[-1]) if bound else (None, None)
        pole = self.pole(lap) if state.poles else None
        if self.rigid:
            P = self.rigid_point(lap)
            state.member_partial(D, self.elastic, J0, P, E=E, J0_ok=ok, pole_det=pole)
        elif self.phase(lap) <= 1.5 and (state.at_free_start() or state.at_boundary_start()):
            # from a free end the condensed stiffness D_bb - D_ba D_aa^-1 D_ab cancels
            # (an axial EA / L against the member's inertia); the Riccati step from K = 0,
            # T_fu T_uu^-1 of the exact transfer matrix, has no cancellation -- and likewise
            # from a pinned or sliding end (the motion it allows, see member_transfer_start).
            # The pivot (D_aa) and J0 are the stiffness form's. Below a phase of 1.5 T_uu is
            # far from singular (the free end's first pole is at a phase of 1.875) and T has
            # no growth to lose digits to.
            d = state.d
            Daa, EDaa = D[:, :d, :d], (E[:, :d, :d] if bound else None)
            out = self.elastic_transfer(lap, bound=bound)
            T, ET = out if bound else (out, None)
            if state.at_free_start():
                state.add_count(J0, ok)
                state.member_transfer(T, Daa, ET=ET, EDaa=EDaa, pole_det=pole)
            else:
                state.member_transfer_start(T, Daa, ET=ET, EDaa=EDaa, J0=J0, J0_ok=ok,
                                            pole_det=pole)
        else:
            state.member(D, J0, pole_det=pole, E=E, J0_ok=ok)

    def transfer(self, lap, kind):
        d = kind.d
        el = self.elastic
        Te = self.elastic_transfer(lap)
        T = np.zeros((lap.n, 2 * d, 2 * d), dtype=Te.dtype)
        idx = list(el) + [d + i for i in el]
        r, c = np.ix_(idx, idx)
        T[:, r, c] = Te
        for i, m in zip(self.rigid, self.rigid_inertia):
            T[:, i, i] = 1.0
            T[:, d + i, d + i] = 1.0
            T[:, d + i, i] = m * lap.s2
        return T

    def dynamic(self, lap, kind):
        d = kind.d
        el = self.elastic
        De = self.stiffness(lap)
        D = np.zeros((lap.n, 2 * d, 2 * d), dtype=De.dtype)
        idx = list(el) + [d + i for i in el]
        r, c = np.ix_(idx, idx)
        D[:, r, c] = De
        for i, m in zip(self.rigid, self.rigid_inertia):
            D[:, i, i] += m * lap.s2       # whole inertia with the (equal) end values
        return D

    def energy_dofs(self, kind, ua, ub):
        x = np.concatenate([ua, ub])
        for i in self.rigid:
            x[kind.d + i] = 0.0            # counted once (at a)
        return x

    def kinematics(self, kind, X, new_parameter, fix):
        return kind.rigid_link(self.length) @ X

    def scale(self, total_length):
        return tuple(p.field.scale(max(total_length, self.length)) for p in self.fields)


# --------------------------------------------------------------------------- composite
#: relative difference below which two branches' end motions count as equal (the
#: tolerance :class:`flexdyn.model.Parallel` accepts their lengths with)
BRANCH_RTOL = 1e-9


@dataclass(frozen=True, eq=False, kw_only=True)
class Composite(Op):
    """Branches (tuples of operations) joined at both end stations (parallel element).

    In a sweep the branches are part of the global elimination
    (:meth:`flexdyn.tmm.sweep.SweepState.fork_join`): every branch's interior is eliminated
    with the chain, its end displacements are tied together, so the count needs no
    clamped-clamped term of the element and nothing of it is a pole. Its two-port
    dynamic stiffness (for its transfer matrix and energies) is the sum of the branches'
    (:func:`flexdyn.tmm.sweep.two_port`).
    """

    branches: tuple
    length: float
    d: int = 2
    is_member = True
    splittable = False

    @property
    def damped(self):
        return any(op.damped for b in self.branches for op in b)

    def two_ports(self, lap, *, count=False, bound=False):
        from flexdyn.tmm.sweep import two_port

        return [two_port(b, lap, self.d, count=count, bound=bound) for b in self.branches]

    def stiffness(self, lap, *, count=False, bound=False):
        parts = self.two_ports(lap, count=count, bound=bound)
        D = sum(p.D for p in parts)
        res = [D]
        if count:
            res.append(sum(p.J0 for p in parts))
        if bound:
            res.append(sum(p.E for p in parts))
            ok = np.ones(lap.n, bool)
            for p in parts:
                ok = ok & p.certain
            res.append(ok)
        return tuple(res) if len(res) > 1 else D

    def apply(self, state, lap):
        state.fork_join(self.branches, lap)

    def transfer(self, lap, kind):
        return transfer_from_stiffness(self.stiffness(lap))

    def dynamic(self, lap, kind):
        return self.stiffness(lap)

    def energy_dofs(self, kind, ua, ub):
        return np.concatenate([ua, ub])

    def mirrored(self, kind):
        return Composite(branches=tuple(tuple(op.mirrored(kind) for op in reversed(b))
                                        for b in self.branches),
                         length=self.length, d=self.d)

    def kinematics(self, kind, X, new_parameter, fix):
        """Every branch carries the start's motion through its own operations (its
        releases add parameters, its ground springs and supports constrain them); the
        branches' end motions must be equal.

        The branches' maps are compared within the tolerance their lengths are accepted
        with (:class:`flexdyn.model.Parallel`: equal to 1e-9): lengths summed in another
        order differ in the last bit, and that difference, taken as a constraint, would
        remove a rigid-body mode (every constraint row is normalized, so a 1e-16 row
        weighs as much as a support)."""
        def pad(Y, n):
            if Y.shape[1] == n:
                return Y
            Z = np.zeros((Y.shape[0], n))
            Z[:, :Y.shape[1]] = Y
            return Z

        end = None
        for b in self.branches:
            Y = X
            for op in b:
                Y = op.kinematics(kind, Y, new_parameter, fix)
            if end is None:
                end = Y
            else:
                n = max(end.shape[1], Y.shape[1])
                A, B = pad(Y, n), pad(end, n)
                diff = A - B
                mag = np.maximum(np.abs(A), np.abs(B))
                col = np.max(mag, axis=0, keepdims=True)
                diff[np.abs(diff) <= BRANCH_RTOL * np.maximum(mag, 1e-6 * col)] = 0.0
                fix(diff)
                end = B
            X = pad(X, max(X.shape[1], end.shape[1]))
        return end

    def scale(self, total_length):
        return tuple(s for b in self.branches for op in b for s in op.scale(total_length))

    def undamped(self):
        return Composite(branches=tuple(tuple(op.undamped() for op in b)
                                        for b in self.branches), length=self.length, d=self.d)


def transfer_from_stiffness(D):
    """``[u; f]_b = T [u; f]_a`` from a two-port stiffness ``(n, 2d, 2d)`` (inverts ``D_ab``)."""
    d = D.shape[-1] // 2
    Daa, Dab, Dba, Dbb = D[:, :d, :d], D[:, :d, d:], D[:, d:, :d], D[:, d:, d:]
    iDab = np.linalg.inv(Dab)
    T = np.empty(D.shape, dtype=D.dtype)
    T[:, :d, :d] = -iDab @ Daa            # u_b = D_ab^-1 (-f_a - D_aa u_a)
    T[:, :d, d:] = -iDab
    T[:, d:, :d] = Dba + Dbb @ T[:, :d, :d]
    T[:, d:, d:] = Dbb @ T[:, :d, d:]
    return T
