r"""Stable sweep along a chain: block elimination of the dynamic stiffness matrix.

The global dynamic stiffness matrix of a chain is block tridiagonal; it is never
assembled. A :class:`SweepState` carries, at the current station, the
*generalized coordinates* ``q`` still active there, the map ``u = G q`` from them
to the station displacement ``u`` (``d`` components, see :mod:`flexdyn.tmm.kinds`), and
the condensed stiffness ``K(s)`` of everything to the left (all other coordinates
eliminated), shape ``(n_s, nq, nq)``. Operations (:mod:`flexdyn.tmm.ops`) act on the
state through a few primitives, so the sweep never branches on element type:

``add_point(P)``        a point dynamic stiffness ``P`` (``d x d``) at the station;
``constrain(c)``        a constraint ``c . u = 0`` (intermediate support);
``map(R)``              a rigid kinematic link ``u_new = R u``;
``release(Z, i)``       a new coordinate for displacement ``i`` on the right, tied to the
                        old one by an impedance ``Z`` (hinge ``k``; pin ``0``; joint ``Z(s)``);
``member(D, J0)``       a two-node member with dynamic stiffness ``D`` (``2d x 2d``); the
                        old coordinates are eliminated;
``member_partial``      a member some of whose DOFs are carried rigidly;
``member_transfer(T)``  a short member by its transfer matrix, in Riccati form;
``member_transfer_start`` the first one from a pinned or sliding end likewise.

Every elimination of a pivot block ``P`` adds the number of its negative
eigenvalues to the Wittrick-Williams count and ``log|det P|`` to the log-determinant
of the global matrix (Sylvester's law of inertia). On the undamped path
(``s = i omega``) the number of natural frequencies strictly below ``omega`` is

    J(omega) = sum_members J0_member(omega) + (negative pivots),

(Wittrick & Williams 1971), exact apart from rounding of the pivots' signs.

Rounding-error bounds (``bound=True``). Every primitive changes ``K`` by a map whose
first-order perturbation is a *sandwich*, ``dK_new = A dK B`` (a congruence, a Schur
complement ``J^T dK J`` through the computed transmission, the Riccati propagators
``(T_ff - K_new T_uf) dK M^-1``...), plus a fresh local error with an entrywise bound
``e`` (element matrices, rounding of the step; :mod:`flexdyn.tmm.bounds`). The state
keeps the list of local errors with the *exact products* of the sandwiches applied since
(``L_j e_j R_j``), so the bound of ``K`` is ``sum_j |L_j| e_j |R_j|``: absolute values are
taken once per term, after the products. A running entrywise bound would take them at
every step and, through chains that carry waves (where the products oscillate rather
than grow), overstate the error geometrically with the number of steps. Each pivot's
inertia is certain when its bound (the same sum through the pivot's own sandwich) passes
the Weyl test of :func:`flexdyn.tmm.bounds.inertia_certain`;
:attr:`SweepState.certain` records it per value of ``s``.

Two-port sweeps (``keep=d``) start with the left station's displacements as *kept*
coordinates that are never eliminated; at the end the state is the two-port dynamic
stiffness between the two end stations and the count is its clamped-clamped count
(:func:`two_port`, used for parallel branches).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.tmm.bounds import U, bschur, gamma, inertia_certain
from flexdyn.tmm.kinds import kind_of
from flexdyn.tmm.small import cmul, det2, inv2, logabs_det, mul, neg_count_sym, \
    neg_count_sym2, tr, zeros

__all__ = ["SweepState", "boundary_map", "two_port", "TwoPort"]


def boundary_map(boundary: str, kind="planar_bending") -> np.ndarray:
    """``G`` (d x nq, orthonormal columns) spanning the displacements a boundary allows."""
    K = kind_of(kind)
    return _boundary_map(boundary, K.name).copy()


@lru_cache(maxsize=64)
def _boundary_map(boundary, kind_name):
    K = kind_of(kind_name)
    rows = K.boundary_rows(boundary)
    if not rows:
        return np.eye(K.d)
    return _null_space(np.array(rows, dtype=float))


def _null_space(c: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the null space of the (few x n) constant matrix ``c``."""
    if c.size == 0:
        return np.eye(c.shape[1])
    _, sv, vt = np.linalg.svd(c)
    rank = int(np.sum(sv > 1e-12 * max(1.0, sv[0] if sv.size else 1.0)))
    return vt[rank:].T.copy()


def _safe_inv(P):
    """Batched inverse; an exactly singular block gives NaN (the caller nudges omega)."""
    try:
        return np.linalg.inv(P)
    except np.linalg.LinAlgError:
        out = np.full(P.shape, np.nan, dtype=P.dtype)
        for i in range(P.shape[0]):
            try:
                out[i] = np.linalg.inv(P[i])
            except np.linalg.LinAlgError:
                pass
        return out


def _symmax(E):
    return np.maximum(E, np.swapaxes(E, -1, -2))


class _Errors:
    """Local errors and the sandwich maps of every step (see module docstring).

    ``steps[j] = (A_j, B_j, e_j)``: step ``j`` maps ``K -> A_j K B_j`` and adds a fresh
    error bounded by ``e_j``. The bound of ``C K D`` after the last step is the backward
    sum ``sum_j |C A_n ... A_{j+1}| e_j |B_{j+1} ... B_n D|`` (exact products, one
    absolute value per term), computed in one backward pass. A running entrywise bound
    ``fwd`` (absolute values at every step: cheap, but pessimistic through long chains)
    screens the intermediate pivots; when it cannot certify one, the exact pass is done
    and ``fwd`` is refreshed from it.

    Refreshes. Every :attr:`REFRESH` steps ``fwd`` is tightened by a backward pass that
    stops at an earlier refresh ``c`` and adds that refresh's bound ``X_c`` carried
    through the exact product since (``|A_n ... A_{c+1}| X_c |B_{c+1} ... B_n|``, valid
    because ``|L dK_c R| <= |L| |dK_c| |R|``). Refresh ``r`` goes back to refresh
    ``r - lowbit(r)`` (a Fenwick tree): a pass costs ``O(lowbit(r))`` windows, all
    refreshes of a sweep ``O(n log n)`` instead of ``O(n^2)``, and the absolute values on
    the way from the start to any step are taken at most ``log2`` of the number of
    refreshes times. Pivots the screen cannot certify, and the final one, still get the
    full backward pass.
    """

    REFRESH = 16

    def __init__(self, n, nq):
        self.steps = [[None, None, np.zeros((n, nq, nq))]]
        self.fwd = np.zeros((n, nq, nq))
        self.since = 0
        #: bounds at refreshes: ``marks[r] = (step index, bound)`` (``marks[0]``: start)
        self.marks = [(0, None)]

    def step(self, A, B, e):
        """``K_new = A K B`` (+ a new local error ``e``); ``A``/``B`` may be 2-D or batched."""
        e = np.array(e, dtype=float, copy=True)
        self.steps.append([A, B, e])
        self.fwd = np.abs(A) @ self.fwd @ np.abs(B) + e
        self.since += 1
        if self.since >= self.REFRESH:
            self.refresh()

    def add(self, e):
        """A local error with no change of coordinates."""
        self.steps[-1][2] = self.steps[-1][2] + e
        self.fwd = self.fwd + e
        last, X = self.marks[-1]
        if X is not None and last == len(self.steps) - 1:
            self.marks[-1] = (last, X + e)      # the mark covers the step's whole error

    def exact(self, C=None, D=None, *, stop=0, X=None):
        """Bound of ``C dK D`` (of ``dK`` without ``C``, ``D``) by the backward pass (to
        step ``stop``, whose error is bounded by ``X``; ``X = None``: to the start)."""
        L, R = C, D
        total = None
        for j in range(len(self.steps) - 1, -1, -1):
            A, B, e = self.steps[j]
            if X is not None and j == stop:
                term = X if L is None else np.abs(L) @ X @ np.abs(R)
                return term if total is None else total + term
            term = e if L is None else np.abs(L) @ e @ np.abs(R)
            total = term if total is None else total + term
            if A is None:
                break
            L = A if L is None else L @ A
            R = B if R is None else B @ R
        return total

    def refresh(self, full=False, bound=None):
        """Tighten ``fwd`` (``full``: by the whole backward pass, or by its result
        ``bound`` when already computed) and record it as a mark."""
        r = len(self.marks)
        if bound is None:
            stop, X = (0, None) if full else self.marks[r - (r & -r)]
            bound = self.exact(stop=stop, X=X)
        self.fwd = np.minimum(self.fwd, bound)
        self.marks.append((len(self.steps) - 1, self.fwd))
        self.since = 0

    def window(self, C=None, D=None):
        """Bound of ``C dK D`` by the backward pass to the last mark (its bound carried
        through the exact product since): between the screen and the exact pass."""
        stop, X = self.marks[-1]
        return self.exact(C, D, stop=stop, X=X)

    def bound(self, C=None, D=None):
        """The exact bound (see :meth:`exact`)."""
        return self.exact(C, D)

    def screen(self, C, D):
        """The cheap (running) bound of ``C dK D``."""
        return np.abs(C) @ self.fwd @ np.abs(D)

    def copy(self):
        new = _Errors.__new__(_Errors)
        new.steps = [list(t) for t in self.steps]
        new.fwd = self.fwd
        new.since = self.since
        new.marks = list(self.marks)
        return new


class SweepState:
    """The condensed state at the current station of a left-to-right sweep.

    Parameters
    ----------
    lap : Laplace
        Batch of ``n`` values of ``s``.
    boundary : str or None
        Left boundary condition: clamped, free, pinned or sliding; ``None`` with
        ``keep`` for a two-port sweep.
    count : bool
        Accumulate the Wittrick-Williams count (undamped real path only).
    nrhs : int
        Number of load cases carried (0 for homogeneous problems).
    bound : bool
        Carry rounding-error bounds and certainty (real path).
    keep : int
        Number of kept coordinates (``d`` for a two-port sweep, else 0).
    poles : bool, optional
        Accumulate the members' pole factors (default: on the complex path only).

    Attributes
    ----------
    G : ndarray (d, nq)
        ``u = G q`` at the current station.
    K : ndarray (n, nq, nq)
        Condensed dynamic stiffness in ``q``.
    E : ndarray (n, nq, nq) or None
        Entrywise bound of the rounding error of ``K`` (computed on request).
    r : ndarray (n, nq, nrhs) or None
        Condensed loads in ``q`` (generalized forces).
    count : ndarray (n,) of int or None
    certain : ndarray (n,) of bool
    ratio : ndarray (n,)
        Largest ratio of a pivot's error margin to its smallest eigenvalue.
    logdet : ndarray (n,)
        ``log|det|`` of all eliminated pivots so far.
    phase : ndarray (n,)
        Sign (real path) or unit complex phase of that determinant.
    """

    def __init__(self, lap, boundary, *, count: bool = False, nrhs: int = 0,
                 record: bool = False, kind="planar_bending", bound: bool = False,
                 keep: int = 0, poles: bool | None = None):
        if count and not lap.real:
            raise ValueError("the Wittrick-Williams count needs the undamped real path")
        self.lap = lap
        self.dtype = lap.dtype
        self.kind = kind_of(kind)
        self.d = self.kind.d
        self.nk = int(keep)
        self.G = np.eye(self.d) if boundary is None else boundary_map(boundary, self.kind)
        nq = self.G.shape[1]
        n = lap.n
        self.K = zeros((n, nq, nq), self.dtype)
        self.bounded = bool(bound)
        self.err = _Errors(n, nq) if bound else None
        self.r = zeros((n, nq, nrhs), self.dtype) if nrhs else None
        self.count = np.zeros(n, dtype=np.int64) if count else None
        self.certain = np.ones(n, dtype=bool)
        self.ratio = np.zeros(n)
        self.logdet = np.zeros(n)
        self.phase = np.ones(n, dtype=self.dtype)
        # product of det(D_ab) of the members (their poles), for the entire
        # characteristic function det(K) / prod det(D_ab) (= det(K) prod det(T_uf))
        self.pole_logdet = np.zeros(n)
        self.pole_phase = np.ones(n, dtype=self.dtype)
        self.poles = (not lap.real) if poles is None else bool(poles)
        # With ``record``, the eliminations are kept for back-substitution:
        #   ("T", T)              q_old = T q_new
        #   ("E", Pi, Kzp, rz)    q_old = [q_new; Pi (rz - Kzp q_new)]
        #   ("X", nq)             q_old = q_new[:nq]
        #   ("M", Pi, C, rq, nk)  q_old = [q_new[:nk]; Pi (rq - C q_new)]
        #   ("S", k, G)           station k: u_k = G q
        self.ops = [] if record else None

    @property
    def E(self):
        """Entrywise bound of the rounding error of ``K`` (``None`` when not bounded)."""
        return None if self.err is None else _symmax(self.err.bound())

    def mark(self, station: int):
        """Record that the current coordinates describe ``station`` (for back-substitution)."""
        if self.ops is not None:
            self.ops.append(("S", station, self.G.copy()))

    # ------------------------------------------------------------------ helpers
    def copy(self) -> "SweepState":
        """A snapshot (arrays are never modified in place after assignment)."""
        new = object.__new__(SweepState)
        new.__dict__.update(self.__dict__)
        if self.err is not None:
            new.err = self.err.copy()
        return new

    @property
    def nq(self) -> int:
        return self.G.shape[1]

    def _account(self, P, EP):
        """Count, certainty and determinant of an eliminated pivot with bound ``EP``."""
        if P.shape[-1] == 0:
            return
        if self.count is not None:
            neg, ok, r = inertia_certain(P, EP, ratio=True)
            self.count = self.count + neg
            self.certain = self.certain & ok
            self.ratio = np.maximum(self.ratio, r)
        ph, la = logabs_det(P)
        self.logdet = self.logdet + la
        self.phase = self.phase * ph

    def _account_screened(self, P, C, D, local):
        """Account for a pivot ``P = C K D + (local)``: its bound from the running screen
        if that certifies it, else from the backward pass to the last refresh, else from
        the exact backward pass (each a valid bound; the first that certifies is used)."""
        if self.count is None:
            self._account(P, self.err.screen(C, D) + local)
            return
        EP = self.err.screen(C, D) + local
        neg, ok, r = inertia_certain(P, EP, ratio=True)
        if not np.all(ok):
            EP = np.minimum(EP, self.err.window(C, D) + local)
            neg, ok, r = inertia_certain(P, EP, ratio=True)
        if not np.all(ok):
            ident = C is None or (np.ndim(C) == 2 and C.shape[0] == C.shape[1] and
                                  np.array_equal(C, np.eye(C.shape[0])) and
                                  np.array_equal(D, C))
            full = self.err.exact()
            EP = np.minimum(EP, (full if ident else self.err.exact(C, D)) + local)
            self.err.refresh(full=True, bound=full)
            neg, ok, r = inertia_certain(P, EP, ratio=True)
        self.count = self.count + neg
        self.certain = self.certain & ok
        self.ratio = np.maximum(self.ratio, r)
        ph, la = logabs_det(P)
        self.logdet = self.logdet + la
        self.phase = self.phase * ph

    def _pivot(self, P):
        """Account for the elimination of pivot block ``P`` (no bounds); return its inverse."""
        m = P.shape[-1]
        if m == 0:
            return P
        if m == 2:
            d = det2(P)
            if self.count is not None:
                self.count = self.count + neg_count_sym2(P, d)
            absd = np.abs(d)
            with np.errstate(divide="ignore", invalid="ignore"):
                self.logdet = self.logdet + np.log(absd)
                self.phase = self.phase * np.where(absd > 0, d / np.where(absd > 0, absd, 1), 0)
            return inv2(P, d)
        if self.count is not None:
            self.count = self.count + neg_count_sym(0.5 * (P + tr(P)))
        ph, la = logabs_det(P)
        self.logdet = self.logdet + la
        self.phase = self.phase * ph
        if m == 1:
            with np.errstate(divide="ignore", invalid="ignore"):
                return 1.0 / P
        return _safe_inv(P)

    def _congruence(self, T):
        """Change coordinates ``q = T p`` (T constant, nq x np)."""
        if self.err is not None:
            aT = np.abs(T)
            self.err.step(T.T, T, gamma(T.shape[0] + 1) * (aT.T @ np.abs(self.K) @ aT))
        self.K = cmul(T.T, self.K, T)
        if self.r is not None:
            self.r = cmul(T.T, self.r)
        self.G = self.G @ T
        if self.ops is not None:
            self.ops.append(("T", T))

    def _schur_step(self, F, F_err, emb, elim, keep):
        """Eliminate coordinates ``elim`` of ``F = emb K emb^T + F0`` (``F_err`` bounds the
        error of ``F0``; ``emb`` places ``K`` in ``F``'s coordinates) and return the Schur
        complement on ``keep``, the pivot's inverse and the coupling ``C = F[elim, keep]``.
        Counts the pivot; with bounds, propagates the errors (see module docstring)."""
        P = F[:, elim][:, :, elim]
        C = F[:, elim][:, :, keep]
        R = F[:, keep][:, :, keep]
        if not elim:
            if self.err is not None:
                A = np.eye(F.shape[-1])[:, keep].T @ emb
                self.err.step(A, A.T, F_err[:, keep][:, :, keep])
            return R, P, C
        if self.err is None:
            Pi = self._pivot(P)
            X = mul(tr(C), Pi)
            return R - mul(X, C), Pi, C
        N = F.shape[-1]
        sel_e = np.eye(N)[:, elim]
        Ap = sel_e.T @ emb
        local = F_err[:, elim][:, :, elim] + gamma(2) * np.abs(P)
        self._account_screened(P, Ap, Ap.T, local)
        S, ES, Pi, _ = bschur(R, F_err[:, keep][:, :, keep], C, F_err[:, elim][:, :, keep],
                              P, F_err[:, elim][:, :, elim] + gamma(2) * np.abs(P))
        # transmission: dS = J^T dF J with J = sel_keep - sel_elim W, W = P^-1 C
        W = Pi @ C
        J = np.zeros((F.shape[0], N, len(keep)), dtype=W.dtype)
        J[:, keep, :] = np.eye(len(keep))
        J[:, elim, :] = -W
        A = np.swapaxes(J, -1, -2) @ emb
        self.err.step(A.real if not np.iscomplexobj(self.K) else A,
                      np.swapaxes(A, -1, -2), _symmax(ES))
        return S, Pi, C

    def _eliminate_trailing(self, keep: int):
        """Eliminate coordinates ``q[keep:]`` (after a change of basis)."""
        nq = self.nq
        kp, el = list(range(keep)), list(range(keep, nq))
        K = self.K
        if self.ops is not None:
            Kzp = K[:, keep:, :keep]
        F_err = np.zeros(K.shape) if self.err is not None else None
        Kn, Pi, C = self._schur_step(K, F_err, np.eye(nq), el, kp)
        if self.ops is not None:
            rz = self.r[:, keep:] if self.r is not None else None
            self.ops.append(("E", Pi, Kzp, rz))
        if self.r is not None:
            self.r = self.r[:, :keep] - mul(mul(tr(C), Pi), self.r[:, keep:])
        self.K = Kn
        self.G = self.G[:, :keep]

    def _reduce(self):
        """Eliminate active coordinates invisible at the station (keep G full column rank)."""
        nk = self.nk
        Ga = self.G[:, nk:]
        if Ga.shape[1] == 0:
            return
        u, sv, vt = np.linalg.svd(Ga)
        rank = int(np.sum(sv > 1e-12 * max(1.0, sv[0])))
        if rank == Ga.shape[1]:
            return
        T = np.eye(self.nq)
        T[nk:, nk:] = vt.T
        self._congruence(T)
        self._eliminate_trailing(nk + rank)

    # --------------------------------------------------------------- primitives
    def add_point(self, P, E=None):
        """Add a point dynamic stiffness ``P`` (n, d, d) at the station (bound ``E``)."""
        self.K = self.K + cmul(self.G.T, P, self.G)
        if self.err is not None:
            aG = np.abs(self.G)
            e = gamma(self.d + 1) * np.abs(self.K)
            if E is not None:
                e = e + aG.T @ E @ aG
            self.err.add(e)

    def add_load(self, f):
        """Add generalized loads ``f`` (n, d, nrhs) = applied forces at the station."""
        self.r = self.r + cmul(self.G.T, f)

    def add_count(self, J0, ok=None):
        """Add a member's clamped-clamped count (and its certainty)."""
        if self.count is not None and J0 is not None:
            self.count = self.count + J0
            if ok is not None:
                self.certain = self.certain & ok

    def constrain(self, c):
        """Impose ``c . u = 0`` at the station (redundant constraints are ignored)."""
        self.constrain_q(np.asarray(c, dtype=float) @ self.G)

    def constrain_q(self, row):
        """Impose ``row . q = 0`` on the coordinates; returns the change of basis ``T``
        (``q = T p``) or ``None`` if the constraint was redundant."""
        nk = self.nk
        ra, rk = row[nk:], row[:nk]
        if np.linalg.norm(ra) <= 1e-12:
            if np.linalg.norm(rk) <= 1e-12:
                return None
            raise ModelError("a parallel branch constrains its own end station (a support "
                             "before the first member of a branch)", field="branches")
        N = _null_space(ra[None, :])
        T = np.zeros((self.nq, self.nq - 1))
        T[:nk, :nk] = np.eye(nk)
        T[nk:, :nk] = -np.outer(ra, rk) / float(ra @ ra)
        T[nk:, nk:] = N
        self._congruence(T)
        return T

    def fork_join(self, branches, lap):
        """Branches (lists of operations) from the current station to a common one.

        Every branch starts at the current station with all coordinates present so far
        kept (so later branches and the rest of the chain still see them); its own
        interior is eliminated as it goes. At the end the branches' end displacements are
        tied together (constraints on the coordinates), the common end becomes the
        station, and everything no longer visible there is eliminated. The parallel
        element is thereby part of the global elimination: no two-port is formed, so
        its branches' clamped-clamped frequencies are not poles of anything.
        """
        nk0 = self.nk
        Ga = self.G.copy()
        ends = []
        for ops in branches:
            nq = self.nq
            self.nk = nq
            G = np.zeros((self.d, nq))
            G[:, :Ga.shape[1]] = Ga
            self.G = G
            for op in ops:
                op.apply(self, lap)
            ends.append(self.G.copy())
        nq = self.nq
        rows = []
        ends = [np.hstack([E, np.zeros((self.d, nq - E.shape[1]))]) for E in ends]
        for E in ends[1:]:
            rows.extend(E - ends[0])
        Gb = ends[0]
        self.nk = nk0
        self.G = Gb
        rows = np.array(rows)
        while rows.shape[0]:
            r0, rows = rows[0], rows[1:]
            if np.linalg.norm(r0) <= 1e-12 * max(1.0, np.abs(Gb).max()):
                continue
            T = self.constrain_q(r0)
            if T is not None and rows.shape[0]:
                rows = rows @ T
        self._reduce()

    def map(self, R, P=None):
        """Rigid link: add inertia ``P`` (in the old ``u``), then ``u_new = R u``."""
        if P is not None:
            self.add_point(P)
        self.G = np.asarray(R, dtype=float) @ self.G

    def release(self, k, dof=None, Ek=None):
        """New coordinate for displacement ``dof`` (default the kind's slope) on the right,
        joined by the impedance ``k`` (n,) (0: a pin) to the old one."""
        dof = self.kind.release if dof is None else dof
        nq = self.nq
        n = self.K.shape[0]
        k = np.broadcast_to(np.asarray(k), (n,))
        K = zeros((n, nq + 1, nq + 1), np.result_type(self.K, k))
        K[:, :nq, :nq] = self.K
        g = np.concatenate([-self.G[dof], [1.0]])
        gg = np.outer(g, g)
        nz = np.argwhere(gg != 0.0)
        for i, j in nz:
            K[:, i, j] += gg[i, j] * k
        if self.err is not None:
            emb = np.eye(nq + 1)[:, :nq]
            ek = np.abs(k) * gamma(2) + (np.abs(Ek) if Ek is not None else 0.0)
            self.err.step(emb, emb.T, np.abs(gg)[None] * ek[:, None, None] +
                          gamma(2) * np.abs(K))
        self.K = K
        if self.r is not None:
            r = zeros((n, nq + 1, self.r.shape[2]), self.r.dtype)
            r[:, :nq] = self.r
            self.r = r
        G = np.zeros((self.d, nq + 1))
        G[:, :nq] = self.G
        G[dof, :nq] = 0.0
        G[dof, nq] = 1.0
        self.G = G
        if self.ops is not None:
            self.ops.append(("X", nq))
        self._reduce()

    def _add_pole(self, D, pole_det, d):
        """Accumulate the member's pole factor (complex path, or when asked for)."""
        if not self.poles:
            return
        if isinstance(pole_det, tuple):
            ph, la = pole_det
        else:
            dab = pole_det if pole_det is not None else (
                det2(D[:, :d, d:]) if d == 2 else np.linalg.det(D[:, :d, d:]))
            la = np.abs(dab)
            with np.errstate(divide="ignore", invalid="ignore"):
                ph = np.where(la > 0, dab / np.where(la > 0, la, 1.0), 0.0)
                la = np.log(la)
        self.pole_logdet = self.pole_logdet + la
        self.pole_phase = self.pole_phase * ph

    def member(self, D, J0=None, pole_det=None, *, E=None, J0_ok=None):
        """Two-node member with dynamic stiffness ``D`` (n, 2d, 2d) from the station onward.

        ``pole_det`` (complex path): the entire function whose reciprocal carries the
        member's poles, ``1 / det T_uf``, or its ``(phase, log|.|)``; default ``det D_ab``.
        """
        d = self.d
        self.add_count(J0, J0_ok)
        self._add_pole(D, pole_det, d)
        G = self.G
        nq, nk = self.nq, self.nk
        n = D.shape[0]
        if nq == 0:
            if self.ops is not None:
                self.ops.append(("X", 0))
            self.K = D[:, d:, d:]
            if self.err is not None:
                self.err = _Errors(n, d)
                self.err.add(E[:, d:, d:] if E is not None else np.zeros(self.K.shape))
            if self.r is not None:
                self.r = zeros((n, d, self.r.shape[2]), self.r.dtype)
            self.G = np.eye(d)
            return
        # full matrix over [q (nq); u_b (d)]
        Daa, Dab, Dbb = D[:, :d, :d], D[:, :d, d:], D[:, d:, d:]
        dt = np.result_type(self.K, D)
        F = zeros((n, nq + d, nq + d), dt)
        if G.shape == (d, d) and np.array_equal(G, np.eye(d)):
            F[:, :nq, :nq] = self.K + Daa
            F[:, :nq, nq:] = Dab
        else:
            F[:, :nq, :nq] = self.K + cmul(G.T, Daa, G)
            F[:, :nq, nq:] = cmul(G.T, Dab)
        F[:, nq:, :nq] = tr(F[:, :nq, nq:])
        F[:, nq:, nq:] = Dbb
        F_err = None
        if self.err is not None:
            aG = np.abs(G)
            F_err = np.zeros((n, nq + d, nq + d))
            ED = E if E is not None else np.zeros(D.shape)
            F_err[:, :nq, :nq] = aG.T @ ED[:, :d, :d] @ aG + gamma(d + 1) * np.abs(F[:, :nq, :nq])
            F_err[:, :nq, nq:] = aG.T @ ED[:, :d, d:] + gamma(d) * np.abs(F[:, :nq, nq:])
            F_err[:, nq:, :nq] = tr(F_err[:, :nq, nq:])
            F_err[:, nq:, nq:] = ED[:, d:, d:]
        elim = list(range(nk, nq))
        keep = list(range(nk)) + list(range(nq, nq + d))
        emb = np.eye(nq + d)[:, :nq]
        Kn, Pi, C = self._schur_step(F, F_err, emb, elim, keep)
        if self.ops is not None:
            self.ops.append(("M", Pi, C, None if self.r is None else self.r[:, nk:], nk))
        if self.r is not None:
            rk = self.r[:, :nk]
            ra = self.r[:, nk:]
            X = mul(tr(C), Pi)
            rn = -mul(X, ra)
            rn[:, :nk] += rk
            self.r = rn
        self.K = Kn
        Gn = np.zeros((d, nk + d))
        Gn[:, nk:] = np.eye(d)
        self.G = Gn

    def at_free_start(self) -> bool:
        """Nothing swept yet from a free end: the state is the end's displacements
        (``G = I``) with zero stiffness and no loads or eliminations kept."""
        d = self.d
        return (self.nk == 0 and self.ops is None and self.r is None
                and self.G.shape == (d, d) and np.array_equal(self.G, np.eye(d))
                and not np.any(self.K) and self.logdet is not None
                and not np.any(self.logdet))

    def at_boundary_start(self) -> bool:
        """Nothing swept yet from a partly constrained end (pinned, sliding, ...): the
        state is the end's free displacements (``u = G q``, ``0 < nq < d``) with zero
        stiffness and no loads or eliminations kept."""
        d = self.d
        return (self.nk == 0 and self.ops is None and self.r is None
                and 0 < self.G.shape[1] < d and not np.any(self.K)
                and self.logdet is not None and not np.any(self.logdet))

    def member_transfer_start(self, T, Daa, *, ET=None, EDaa=None, J0=None, J0_ok=None,
                              pole_det=None):
        """The first member (or group) from a partly constrained end, by its transfer
        matrix ``T`` (``[u; f]``, (n, 2d, 2d)) and its ``D_aa = T_uf^-1 T_uu``.

        At the end ``u_a = G q`` and the reactions ``f_a = N r`` (``N`` spanning the
        constrained directions, ``G^T f_a = 0``), so ``z_a = B [q; r]`` with
        ``B = diag(G, N)`` and ``z_b = T z_a``: ``K_new = (T_f B)(T_u B)^-1`` over the
        member's far end. The stiffness form condenses ``q`` from ``D_bb - D_bq D_qq^-1
        D_qb``, whose entries (``EI/h^3``, ``kGA/h`` of a short stiff member) dwarf the
        result (the motion the end allows, against inertia): a Timoshenko member of 1e-4 of
        the chain at a sliding end lost every digit, and its chain's counts were uncertain
        at every frequency. It eliminates the same pivot, ``D_qq = G^T D_aa G``: its
        inertia enters the count, ``log|det|`` the determinant.
        """
        d = self.d
        G = self.G
        N = _null_space(G.T)
        B = np.zeros((2 * d, d))
        B[:d, :G.shape[1]] = G
        B[d:, G.shape[1]:] = N
        self.add_count(J0, J0_ok)
        TB = T @ B
        Mm, Nn = TB[:, :d, :], TB[:, d:, :]
        P = cmul(G.T, Daa, G)
        n = T.shape[0]
        # (T_u B is singular only at a natural frequency of the member held at its far
        # end, above a phase of 1.5; an exactly singular one gives NaN, an honest failure)
        if self.err is None:
            self._pivot(P)
            try:
                Kn = np.swapaxes(np.linalg.solve(np.swapaxes(Mm, -1, -2),
                                                 np.swapaxes(Nn, -1, -2)), -1, -2)
            except np.linalg.LinAlgError:
                Kn = Nn @ _safe_inv(Mm)
            self.K = 0.5 * (Kn + np.swapaxes(Kn, -1, -2))
        else:
            aG, aB = np.abs(G), np.abs(B)
            self._account(P, aG.T @ EDaa @ aG + gamma(2 * d) * (aG.T @ np.abs(Daa) @ aG))
            Mi = _safe_inv(Mm)
            Kn = Nn @ Mi
            aKn, aMi = np.abs(Kn), np.abs(Mi)
            aT = np.abs(T)
            # first order, as in member_transfer: dK = (dN - K dM) M^-1 with dN, dM the
            # errors of T_f B and T_u B (the bound of T and the rounding of the products)
            EB = ET @ aB + gamma(2 * d) * (aT @ aB)
            fresh = (EB[:, d:, :] + aKn @ EB[:, :d, :] +
                     gamma(2 * d + 2) * (np.abs(Nn) + aKn @ np.abs(Mm))) @ aMi + \
                gamma(2 * d + 2) * aKn
            Kn = 0.5 * (Kn + np.swapaxes(Kn, -1, -2))
            self.err = _Errors(n, d)
            self.err.add(_symmax(fresh))
            self.K = Kn
        self.G = np.eye(d)
        if self.poles:
            self._add_pole(None, pole_det if pole_det is not None else
                           (-1.0) ** d / (det2(T[:, :d, d:]) if d == 2 else
                                          np.linalg.det(T[:, :d, d:])), d)

    def try_full(self) -> bool:
        """Express the state in the station's displacements (``G = I``) if it can be:
        no kept or extra coordinates and ``G`` square and invertible (after rigid maps)."""
        d = self.d
        if self.nk or self.G.shape != (d, d) or self.ops is not None or self.r is not None:
            return False
        if np.array_equal(self.G, np.eye(d)):
            return True
        if abs(np.linalg.det(self.G)) < 1e-12:
            return False
        self._congruence(np.linalg.inv(self.G))
        self.G = np.eye(d)
        return True

    def member_transfer(self, T, Daa, *, ET=None, EDaa=None, pole_det=None):
        """A short member (or group) given by its transfer matrix ``T`` (``[u; f]``,
        (n, 2d, 2d)) and, for the count, its ``D_aa = T_uf^-1 T_uu``.

        Riccati form (requires :meth:`try_full`): with ``f = K u`` at the station,
        ``K_new = (T_fu + T_ff K)(T_uu + T_uf K)^-1``. For a member near the identity this
        has no cancellation, unlike the stiffness form whose entries ``EI/h^3`` dwarf
        the result. It eliminates the same pivot ``P = K + D_aa`` as the stiffness form:
        its inertia enters the count and ``log|det P|`` the determinant.
        """
        d = self.d
        K = self.K
        Tuu, Tuf, Tfu, Tff = T[:, :d, :d], T[:, :d, d:], T[:, d:, :d], T[:, d:, d:]
        Mm = Tuu + mul(Tuf, K)
        N = Tfu + mul(Tff, K)
        P = K + Daa
        if self.err is None:
            self._pivot(P)
            Kn = np.linalg.solve(np.swapaxes(Mm, -1, -2), np.swapaxes(N, -1, -2))
            self.K = 0.5 * (Kn + np.swapaxes(Kn, -1, -2))
        else:
            eye = np.eye(d)
            self._account_screened(P, eye, eye, EDaa + gamma(2) * np.abs(P))
            aK = np.abs(K)
            Euu, Euf = ET[:, :d, :d], ET[:, :d, d:]
            Efu, Eff = ET[:, d:, :d], ET[:, d:, d:]
            Mi = np.linalg.inv(Mm)
            Kn = N @ Mi
            # first order: dK_new = (dN - K_new dM) M^-1, dN = dT_fu + dT_ff K + T_ff dK,
            # dM = dT_uu + dT_uf K + T_uf dK: the old error passes through the member's own
            # propagators A = T_ff - K_new T_uf and B = M^-1 (a sandwich)
            A = Tff - Kn @ Tuf
            aKn, aMi = np.abs(Kn), np.abs(Mi)
            rnd = gamma(2 * d + 2) * (np.abs(Tfu) + np.abs(Tff) @ aK + aKn @ (
                np.abs(Tuu) + np.abs(Tuf) @ aK))
            fresh = (Efu + Eff @ aK + aKn @ (Euu + Euf @ aK) + rnd) @ aMi + \
                gamma(2 * d + 2) * aKn
            Kn = 0.5 * (Kn + np.swapaxes(Kn, -1, -2))
            self.err.step(A, Mi, _symmax(fresh))
            self.K = Kn
        if self.poles:
            self._add_pole(None, pole_det if pole_det is not None else
                           (-1.0) ** d / (det2(Tuf) if d == 2 else np.linalg.det(Tuf)), d)

    def release_full(self, Z, dof, EZ=None):
        """A release in the full state (:meth:`try_full`): the old rotation ``theta_a`` is
        eliminated at once (pivot ``K_ii + Z``) and the new one ``theta_b`` takes its place
        -- the Schur complement, over ``[theta_a; v]`` (``v = u`` with ``theta_b`` at ``i``),
        of ``F = E K E^T + Z (e_a - e_i)(e_a - e_i)^T`` where ``E`` puts ``u_i`` at
        ``theta_a``."""
        d = self.d
        n = self.K.shape[0]
        Z = np.broadcast_to(np.asarray(Z), (n,))
        emb = np.zeros((d + 1, d))
        emb[0, dof] = 1.0
        for j in range(d):
            if j != dof:
                emb[j + 1, j] = 1.0
        g = np.zeros(d + 1)
        g[0], g[dof + 1] = 1.0, -1.0
        gg = np.outer(g, g)
        F = emb @ self.K @ emb.T + gg[None] * Z[:, None, None]
        F_err = None
        if self.err is not None:
            ez = (np.abs(EZ) if EZ is not None else 0.0) + gamma(1) * np.abs(Z)
            F_err = np.abs(gg)[None] * ez[:, None, None] + gamma(2) * np.abs(F)
        keep = list(range(1, d + 1))
        with np.errstate(all="ignore"):
            S, _, _ = self._schur_step(F, F_err, emb, [0], keep)
        self.K = S

    def back_substitute(self, q):
        """Given the coordinates ``q`` (n, nq, nrhs) at the current station, recover the
        displacements ``u`` at every marked station: ``{station: u}`` (chain sweeps)."""
        out = {}
        for op in reversed(self.ops):
            kind = op[0]
            if kind == "S":
                out[op[1]] = cmul(op[2], q)
            elif kind == "T":
                q = cmul(op[1], q)
            elif kind == "E":
                _, Pi, Kzp, rz = op
                rhs = -mul(Kzp, q) if rz is None else rz - mul(Kzp, q)
                q = np.concatenate([q, mul(Pi, rhs)], axis=1)
            elif kind == "X":
                q = q[:, :op[1]]
            elif kind == "M":
                _, Pi, C, rq, nk = op
                rhs = -mul(C, q) if rq is None else rq - mul(C, q)
                q = np.concatenate([q[:, :nk], mul(Pi, rhs)], axis=1)
        return out

    def member_partial(self, D, elastic, J0=None, P_rigid=None, *, E=None, J0_ok=None,
                       pole_det=None):
        """A member whose DOFs ``elastic`` deform (dynamic stiffness ``D`` over them at both
        ends, (n, 2e, 2e)) while the others are carried rigidly (``u_b = u_a`` there, e.g.
        an axially rigid member), with the rigid part's inertia ``P_rigid`` (n, d, d)."""
        elastic = list(elastic)
        e = len(elastic)
        rigid = [i for i in range(self.d) if i not in elastic]
        if P_rigid is not None:
            self.add_point(P_rigid, 4.0 * U * np.abs(P_rigid) if self.err is not None else None)
        self.add_count(J0, J0_ok)
        self._add_pole(D, pole_det, e)
        nq = self.nq
        n = self.K.shape[0]
        GE = self.G[elastic]
        K = zeros((n, nq + e, nq + e), np.result_type(self.K, D))
        K[:, :nq, :nq] = self.K + cmul(GE.T, D[:, :e, :e], GE)
        K[:, :nq, nq:] = cmul(GE.T, D[:, :e, e:])
        K[:, nq:, :nq] = tr(K[:, :nq, nq:])
        K[:, nq:, nq:] = D[:, e:, e:]
        if self.err is not None:
            aG = np.abs(GE)
            ED = E if E is not None else np.zeros(D.shape)
            EK = np.zeros((n, nq + e, nq + e))
            EK[:, :nq, :nq] = aG.T @ ED[:, :e, :e] @ aG + gamma(e + 1) * np.abs(K[:, :nq, :nq])
            EK[:, :nq, nq:] = aG.T @ ED[:, :e, e:]
            EK[:, nq:, :nq] = tr(EK[:, :nq, nq:])
            EK[:, nq:, nq:] = ED[:, e:, e:]
            emb = np.eye(nq + e)[:, :nq]
            self.err.step(emb, emb.T, EK)
        self.K = K
        if self.r is not None:
            r = zeros((n, nq + e, self.r.shape[2]), self.r.dtype)
            r[:, :nq] = self.r
            self.r = r
        G = np.zeros((self.d, nq + e))
        G[rigid, :nq] = self.G[rigid]
        G[elastic, nq:] = np.eye(e)
        self.G = G
        if self.ops is not None:
            self.ops.append(("X", nq))
        self._reduce()

    def finish(self, boundary: str):
        """Apply the right boundary and eliminate what remains (count, logdet final)."""
        for c in self.kind.boundary_rows(boundary):
            self.constrain(c)
        if self.nq:
            if self.err is not None:
                eye = np.eye(self.nq)
                self._account(self.K, self.err.bound(eye, eye) + gamma(2) * np.abs(self.K))
            else:
                self._pivot(self.K)
            self.K = self.K[:, :0, :0]
            if self.err is not None:
                self.err = _Errors(self.K.shape[0], 0)
            self.G = self.G[:, :0]
        return self


@dataclass(frozen=True)
class TwoPort:
    """A sub-chain condensed to its end stations.

    Attributes
    ----------
    D : ndarray (n, 2d, 2d)
        Two-port dynamic stiffness over ``[u_a; u_b]``.
    J0 : ndarray (n,) int or None
        Clamped-clamped count (both end stations fixed).
    E : ndarray or None
        Rounding-error bound of ``D``.
    certain : ndarray (n,) bool
    entire : tuple
        ``(phase, log|.|)`` of the sub-chain's entire clamped-clamped characteristic
        function.
    """

    D: np.ndarray
    J0: np.ndarray | None
    E: np.ndarray | None
    certain: np.ndarray
    entire: np.ndarray | None


def two_port(ops, lap, d, *, count=False, bound=False) -> TwoPort:
    """Condense a sequence of operations to the two-port stiffness between its ends."""
    from flexdyn.tmm.kinds import KINDS

    kind = next(k for k in KINDS.values() if k.d == d)
    st = SweepState(lap, None, count=count, kind=kind, bound=bound, keep=d, poles=True)
    for op in ops:
        op.apply(st, lap)
    st._reduce()
    nk = st.nk
    Gk, Ga = st.G[:, :nk], st.G[:, nk:]
    if Ga.shape[1] != d or np.linalg.matrix_rank(Ga, tol=1e-12) < d:
        raise ModelError("a parallel branch must end with its displacements free (no support "
                         "or fixed rotation at its end)", field="branches")
    Gi = np.linalg.inv(Ga)
    T = np.zeros((nk + d, 2 * d))
    T[:nk, :d] = np.eye(nk)
    T[nk:, :d] = -Gi @ Gk
    T[nk:, d:] = Gi
    st._congruence(T)
    entire = (st.phase * np.conj(st.pole_phase), st.logdet - st.pole_logdet)
    return TwoPort(D=st.K, J0=st.count, E=st.E, certain=st.certain, entire=entire)
