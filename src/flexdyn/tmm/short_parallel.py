r"""Short parallel elements entered by their transfer matrix (a re-evaluation form).

A parallel element (:class:`flexdyn.tmm.ops.Composite`) is normally part of the global
elimination (:meth:`flexdyn.tmm.sweep.SweepState.fork_join`): its branches' members enter
in stiffness form. When the element is a small fraction of the chain its members'
stiffnesses (``EI/h^3``) exceed what the rest of the chain presents at the element by many
orders, the Schur complements cancel, and the count's pivots are uncertain at every
frequency (the stress harness's remaining refusals: no certain count near zero). A single
short member avoids this in Riccati form (:meth:`~flexdyn.tmm.sweep.SweepState.member_transfer`),
by its transfer matrix; this module gives a parallel element of short members one, with
its error bound, so that it enters the same way.

Every branch's transfer matrix is factored as ``T_i = L(h) (I + W_i)``, ``L(h)`` the rigid
link over the element's length ``h`` (the same for every branch) and ``W_i`` small: members
contribute ``T - L`` computed without its leading terms
(:func:`flexdyn.tmm.uniform.short_excess`), point elements and joints ``T - I``, each moved
to the element's start by the exact identity ``L(h_k) (I + Y_k) = L(x_{k+1}) (I + Z_k)
L(-x_k)``, ``Z_k = L(-x_k) Y_k L(x_k)`` (``x_k`` the exact, rational, position of the
operation; the rounding of its floating-point value is bounded), and the product
``I + W_i = prod (I + Z_k)`` is formed as ``W <- Z + W + Z W``. The branch's own length
``x_{end}`` differs from ``h`` by ``delta_i`` (lengths accepted equal to 1e-9), carried as
``L(delta_i)``. With the blocks ``W_i = [[a_i, b_i], [c_i, d_i]]`` (``[u; f]``), the branches
share the end displacements and add their forces:

    b = S^-1,  S = sum b_i^-1,   a = b sum b_i^-1 a_i,
    c = sum c_i + sum d_i b_i^-1 (a - a_i),   d = sum d_i b_i^-1 b,

(``sum b_i^-1 (a - a_i) = 0`` exactly, so ``c`` has no term that cancels), ``T = L(h) (I +
W)`` and ``D_aa = T_uf^-1 T_uu = sum b_i^-1 (I + a_i)``, the sum of the branches' own
``D_aa``. The element's clamped-clamped count is the sum of its branches' (clamped at both
ends they are independent), from their own sweeps (:func:`flexdyn.tmm.sweep.two_port`).
Bounds: the rules of :mod:`flexdyn.tmm.bounds`.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from flexdyn.tmm.bounds import U, badd, binv, bmul, gamma
from flexdyn.tmm.ops import (Composite, Map, Point, PointImpedance, Release, Uniform,
                             _point_bound, _rational_bound)

__all__ = ["ShortParallel", "parallel_transfer", "with_short_parallels", "PHASE"]

#: largest member phase (rad) for which a member enters as one series piece here
PHASE = 1.0


class ShortParallel(Composite):
    """A parallel element entered by its transfer matrix where the sweep allows it (the
    real path, the state in the station's displacements or at a pinned or sliding start,
    every branch operation supported, every member short); elsewhere as
    :class:`Composite`."""

    def apply(self, state, lap):
        if lap.real and not self.damped:
            out = parallel_transfer(self, lap, state.kind, bound=state.bounded,
                                    count=state.count is not None, entire=state.poles)
            # (the first element from a pinned or sliding end enters like a first member:
            # :meth:`~flexdyn.tmm.sweep.SweepState.member_transfer_start`)
            start = out is not None and state.at_boundary_start()
            if out is not None and (start or state.try_full()):
                T, ET, Daa, EDaa, J0, ok, entire = out
                neutral = None
                if state.poles:
                    # the branches' interiors, eliminated in their own sweeps: their
                    # entire clamped-clamped functions are factors of the chain's; the
                    # element adds no pole factor of its own (as in the global elimination)
                    state.phase = state.phase * entire[0]
                    state.logdet = state.logdet + entire[1]
                    neutral = (np.ones(lap.n), np.zeros(lap.n))
                if start:
                    state.member_transfer_start(T, Daa, ET=ET, EDaa=EDaa, J0=J0, J0_ok=ok,
                                                pole_det=neutral)
                else:
                    state.add_count(J0, ok)
                    state.member_transfer(T, Daa, ET=ET, EDaa=EDaa, pole_det=neutral)
                return
        super().apply(state, lap)

    def mirrored(self, kind):
        c = super().mirrored(kind)
        return ShortParallel(branches=c.branches, length=c.length, d=c.d)

    def undamped(self):
        c = super().undamped()
        return ShortParallel(branches=c.branches, length=c.length, d=c.d)


def with_short_parallels(prog):
    """``prog`` with its parallel elements as :class:`ShortParallel` (cached on it), or
    ``None`` when it has none."""
    cached = prog.__dict__.get("_short_parallels", False)
    if cached is not False:
        return cached
    from flexdyn.tmm.program import replace_ops

    new = None
    if any(type(op) is Composite for op in prog.ops):
        new = replace_ops(prog, lambda op: [ShortParallel(branches=op.branches, length=op.length,
                                                          d=op.d)]
                          if type(op) is Composite else [op])[0]
    prog.__dict__["_short_parallels"] = new
    return new


def _link4(kind):
    N = np.asarray(kind.link, dtype=float)
    d = N.shape[0]
    N4 = np.zeros((2 * d, 2 * d))
    N4[:d, :d] = N
    N4[d:, d:] = -N.T
    return N4


def _L(N4, x):
    """``L(x) = diag(R, R^-T)``, ``R = I + x link`` (``link`` nilpotent: exact in ``x``)."""
    return np.eye(N4.shape[0]) + x * N4


def _excess(op, lap, kind, N4):
    """``(Y, E_Y, h)``: the operation's ``T = L(h) (I + Y)`` (``Y = None``: zero), or
    ``None`` when not supported."""
    d = kind.d
    n = lap.n
    if type(op) is Uniform:
        from flexdyn.tmm.fields import BendingField
        from flexdyn.tmm.uniform import short_excess

        SS = op._whole()
        if op.rigid or SS is None or np.any(SS < 0) or op.elastic != list(range(d)) or \
                not isinstance(op.fields[0].field, BendingField) or 2 * d != 4:
            return None
        if op.phase(lap) > PHASE:
            return None
        EI, kGA, mass, rot = op.fields[0].field.terms(lap)
        Dm, EDm = short_excess(EI=EI, kGA=kGA, mass_term=mass, rhoI_s2=rot,
                               length=op.length, bound=True)
        Li = _L(N4, -op.length)
        aL = np.abs(Li)
        return Li @ Dm, aL @ EDm + gamma(3) * (aL @ np.abs(Dm)), op.length
    if type(op) in (Point, PointImpedance):
        P = op.matrix(lap, d)
        EP = _point_bound(P) if type(op) is Point else \
            _rational_bound(op.num, op.den, lap, P)
        if not np.all(np.isfinite(P)) or not np.all(np.isfinite(EP)):
            return None
        Y = np.zeros((n, 2 * d, 2 * d), dtype=P.dtype)
        E = np.zeros((n, 2 * d, 2 * d))
        Y[:, d:, :d] = P
        E[:, d:, :d] = EP
        return Y, E, 0.0
    if type(op) is Release and not op.is_pin:
        Z = np.asarray(op.impedance(lap))
        EZ = _rational_bound(op.num, op.den, lap, Z[:, None, None])[:, 0, 0]
        with np.errstate(all="ignore"):
            rel = EZ / np.abs(Z)
            c = 1.0 / Z
            ec = np.abs(c) * rel / (1.0 - rel) + U * np.abs(c)
        if not (np.all(np.isfinite(c)) and np.all(rel < 0.5)):
            return None
        Y = np.zeros((n, 2 * d, 2 * d))
        E = np.zeros((n, 2 * d, 2 * d))
        Y[:, op.dof, d + op.dof] = c
        E[:, op.dof, d + op.dof] = ec
        return Y, E, 0.0
    if type(op) is Map and np.array_equal(op.R, kind.rigid_link(op.length)):
        return None, None, op.length
    return None


def _moved(Y, EY, x_hat, N4):
    """``Z = L(-x) Y L(x)`` at the rational position ``x`` given as its nearest float
    ``x_hat`` (``|x - x_hat| <= u x_hat``), with its bound."""
    aN = np.abs(N4)
    YN, NY, NYN = Y @ N4, N4 @ Y, N4 @ Y @ N4
    Z = Y + x_hat * (YN - NY) - x_hat * x_hat * NYN
    aY = np.abs(Y)
    mag1 = aY @ aN + aN @ aY
    mag2 = aN @ aY @ aN
    k = N4.shape[0]
    EZ = EY + x_hat * (EY @ aN + aN @ EY) + x_hat * x_hat * (aN @ EY @ aN) + \
        gamma(2 * k + 3) * (aY + x_hat * mag1 + x_hat * x_hat * mag2) + \
        U * x_hat * mag1 + 3.0 * U * x_hat * x_hat * mag2
    return Z, EZ


def _branch(ops, lap, kind, N4, h):
    """``(W, E_W)`` of one branch (``T = L(h) (I + W)``), or ``None``."""
    n, k = lap.n, N4.shape[0]
    W = np.zeros((n, k, k))
    EW = np.zeros((n, k, k))
    x = Fraction(0)
    for op in ops:
        out = _excess(op, lap, kind, N4)
        if out is None:
            return None
        Y, EY, length = out
        if Y is not None:
            Z, EZ = _moved(Y, EY, float(x), N4)
            ZW, EZW = bmul(Z, EZ, W, EW)
            S1, ES1 = badd(Z, EZ, W, EW)
            W, EW = badd(S1, ES1, ZW, EZW)
        x += Fraction(float(length))
    delta = float(x - Fraction(float(h)))
    if delta:
        # T_i = L(h) L(delta) (I + W): W' = W + delta N4 (I + W)
        aN = np.abs(N4)
        X = N4 @ W
        EX = aN @ EW + gamma(k) * (aN @ np.abs(W))
        V = delta * (N4 + X)
        EV = abs(delta) * EX + 2.0 * U * abs(delta) * (aN + np.abs(X))
        W, EW = badd(W, EW, V, EV)
    return W, EW


def parallel_transfer(comp, lap, kind, *, bound=True, count=True, entire=False):
    """``(T, E_T, D_aa, E_Daa, J0, certain, entire)`` of a short parallel element (see the
    module docstring; ``J0`` with ``count``, ``entire`` -- the ``(phase, log|.|)`` of the
    branches' entire clamped-clamped functions -- with ``entire``, else ``None``), or
    ``None`` when an operation of a branch is not supported or a member is not short."""
    from flexdyn.tmm.sweep import two_port

    d = kind.d
    N4 = _link4(kind)
    h = float(comp.length)
    parts = []
    for b in comp.branches:
        out = _branch(b, lap, kind, N4, h)
        if out is None:
            return None
        parts.append(out)
    S = ES = Ra = ERa = Daa = EDaa = None
    blocks = []
    for W, EW in parts:
        a, b, c, dd = W[:, :d, :d], W[:, :d, d:], W[:, d:, :d], W[:, d:, d:]
        Ea, Eb, Ec, Ed = EW[:, :d, :d], EW[:, :d, d:], EW[:, d:, :d], EW[:, d:, d:]
        Bi, EBi = binv(b, Eb)
        Ba, EBa = bmul(Bi, EBi, a, Ea)
        Di, EDi = badd(Bi, EBi, Ba, EBa)              # b_i^-1 (I + a_i)
        if S is None:
            S, ES, Ra, ERa, Daa, EDaa = Bi, EBi, Ba, EBa, Di, EDi
        else:
            S, ES = badd(S, ES, Bi, EBi)
            Ra, ERa = badd(Ra, ERa, Ba, EBa)
            Daa, EDaa = badd(Daa, EDaa, Di, EDi)
        blocks.append((a, Ea, c, Ec, dd, Ed, Bi, EBi))
    bp, Ebp = binv(S, ES)
    ap, Eap = bmul(bp, Ebp, Ra, ERa)
    cp = Ecp = dp = Edp = None
    for a, Ea, c, Ec, dd, Ed, Bi, EBi in blocks:
        diff, Ediff = badd(ap, Eap, a, Ea, sign=-1.0)
        X, EX = bmul(Bi, EBi, diff, Ediff)
        dX, EdX = bmul(dd, Ed, X, EX)
        ci, Eci = badd(c, Ec, dX, EdX)
        Xb, EXb = bmul(Bi, EBi, bp, Ebp)
        di, Edi = bmul(dd, Ed, Xb, EXb)
        if cp is None:
            cp, Ecp, dp, Edp = ci, Eci, di, Edi
        else:
            cp, Ecp = badd(cp, Ecp, ci, Eci)
            dp, Edp = badd(dp, Edp, di, Edi)
    n = lap.n
    W = np.empty((n, 2 * d, 2 * d))
    EW = np.empty((n, 2 * d, 2 * d))
    W[:, :d, :d], W[:, :d, d:], W[:, d:, :d], W[:, d:, d:] = ap, bp, cp, dp
    EW[:, :d, :d], EW[:, :d, d:], EW[:, d:, :d], EW[:, d:, d:] = Eap, Ebp, Ecp, Edp
    Lh = _L(N4, h)
    aL = np.abs(Lh)
    LW = Lh @ W
    T = Lh + LW
    ET = aL @ EW + gamma(2 * d + 1) * (aL @ np.abs(W)) + U * np.abs(T)
    J0 = np.zeros(n, dtype=np.int64) if count else None
    ok = np.ones(n, dtype=bool)
    ent = (np.ones(n), np.zeros(n)) if entire else None
    if count or entire:
        for b in comp.branches:
            tp = two_port(b, lap, d, count=count, bound=count and bound)
            if count:
                J0 = J0 + tp.J0
                ok = ok & tp.certain
            if entire:
                ent = (ent[0] * np.real(tp.entire[0]), ent[1] + tp.entire[1])
    ok = ok & np.all(np.isfinite(ET), axis=(-1, -2)) & np.all(np.isfinite(EDaa), axis=(-1, -2))
    if not bound:
        ET = EDaa = None
    return T, ET, Daa, EDaa, J0, ok, ent
