r"""Stable sweep along a chain: block elimination of the dynamic stiffness matrix.

The global dynamic stiffness matrix of a chain is block tridiagonal; it is never
assembled. A :class:`SweepState` carries, at the current station, the
*generalized coordinates* ``q`` still active there, the map ``u = G q`` from them
to the station displacement ``u = [w, psi]``, and the condensed stiffness ``K(s)``
of everything to the left (all other coordinates eliminated), shape ``(n_s, nq, nq)``.
Elements act on the state through five primitives, so the sweep never branches
on element type:

``add_point(P)``   a point element with 2x2 dynamic stiffness ``P`` at the station;
``constrain(c)``   a constraint ``c . u = 0`` (intermediate support: ``c = [1, 0]``);
``map(R, P)``      a rigid kinematic link ``u_new = R u`` (rigid body), with its
                   inertia ``P`` added at the old station first;
``release(k)``     a new slope coordinate on the right, tied by a rotational spring
                   ``k`` (hinge; ``k = 0`` is a pin): ``psi`` jumps by ``M / k``;
``member(D, J0)``  a two-node member with 4x4 dynamic stiffness ``D``; the old
                   coordinates are eliminated.

Every elimination of a pivot block ``P`` adds the number of its negative
eigenvalues to the Wittrick-Williams count and ``log|det P|`` to the log-determinant
of the global matrix (Sylvester's law of inertia). On the undamped path
(``s = i omega``) the number of natural frequencies strictly below ``omega`` is

    J(omega) = sum_members J0_member(omega) + (negative pivots),

(Wittrick & Williams 1971), exact apart from rounding of the pivots' signs.
"""

from __future__ import annotations

import numpy as np

from flexdyn.tmm.kinds import kind_of
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.small import cmul, det2, inv2, logabs_det, mul, neg_count_sym, neg_count_sym2, \
    tr, zeros

__all__ = ["SweepState", "boundary_map"]

def boundary_map(boundary: str, kind="planar_bending") -> np.ndarray:
    """``G`` (d x nq, orthonormal columns) spanning the displacements a boundary allows."""
    K = kind_of(kind)
    rows = K.boundary_rows(boundary)
    if not rows:
        return np.eye(K.d)
    c = np.array(rows, dtype=float)
    _, sv, vt = np.linalg.svd(c)
    rank = int(np.sum(sv > 1e-12))
    return vt[rank:].T.copy()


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


class SweepState:
    """The condensed state at the current station of a left-to-right sweep.

    Parameters
    ----------
    lap : Laplace
        Batch of ``n`` values of ``s``.
    boundary : str
        Left boundary condition: clamped, free, pinned or sliding.
    count : bool
        Accumulate the Wittrick-Williams count (undamped real path only).
    nrhs : int
        Number of load cases carried (0 for homogeneous problems).

    Attributes
    ----------
    G : ndarray (2, nq)
        ``u = G q`` at the current station (full column rank).
    K : ndarray (n, nq, nq)
        Condensed dynamic stiffness in ``q``.
    r : ndarray (n, nq, nrhs) or None
        Condensed loads in ``q`` (generalized forces).
    count : ndarray (n,) of int or None
    logdet : ndarray (n,)
        ``log|det|`` of all eliminated pivots so far.
    phase : ndarray (n,)
        Sign (real path) or unit complex phase of that determinant.
    """

    def __init__(self, lap: Laplace, boundary: str, *, count: bool = False, nrhs: int = 0,
                 record: bool = False, kind="planar_bending"):
        if count and not lap.real:
            raise ValueError("the Wittrick-Williams count needs the undamped real path")
        self.lap = lap
        self.dtype = lap.dtype
        self.kind = kind_of(kind)
        self.d = self.kind.d
        self.G = boundary_map(boundary, self.kind)
        nq = self.G.shape[1]
        n = lap.n
        self.K = zeros((n, nq, nq), self.dtype)
        self.r = zeros((n, nq, nrhs), self.dtype) if nrhs else None
        self.count = np.zeros(n, dtype=np.int64) if count else None
        self.logdet = np.zeros(n)
        self.phase = np.ones(n, dtype=self.dtype)
        # product of det(D_ab) of the members (their poles), for the entire
        # characteristic function det(K) / prod det(D_ab) (= det(K) prod det(T_uf))
        self.pole_logdet = np.zeros(n)
        self.pole_phase = np.ones(n, dtype=self.dtype)
        self.element_index = 0  # set by the caller, for messages
        # With ``record``, the eliminations are kept for back-substitution:
        #   ("T", T)              q_old = T q_new
        #   ("E", Pi, Kzp, rz)    q_old = [q_new; Pi (rz - Kzp q_new)]
        #   ("X", nq)             q_old = q_new[:nq]
        #   ("M", Pi, C, rq)      q_old = Pi (rq - C u_new)
        #   ("S", k, G)           station k: u_k = G q
        self.ops = [] if record else None

    def mark(self, station: int):
        """Record that the current coordinates describe ``station`` (for back-substitution)."""
        if self.ops is not None:
            self.ops.append(("S", station, self.G.copy()))

    # ------------------------------------------------------------------ helpers
    def copy(self) -> "SweepState":
        """A shallow snapshot (arrays are never modified in place after assignment)."""
        new = object.__new__(SweepState)
        new.__dict__.update(self.__dict__)
        return new

    @property
    def nq(self) -> int:
        return self.G.shape[1]

    def _pivot(self, P):
        """Account for the elimination of pivot block ``P``; return its inverse."""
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
        self.K = cmul(T.T, self.K, T)
        if self.r is not None:
            self.r = cmul(T.T, self.r)
        self.G = self.G @ T
        if self.ops is not None:
            self.ops.append(("T", T))

    def _eliminate_trailing(self, keep: int):
        """Eliminate coordinates ``q[keep:]`` (after a change of basis)."""
        K = self.K
        Kpp, Kpz = K[:, :keep, :keep], K[:, :keep, keep:]
        Kzz = K[:, keep:, keep:]
        Pi = self._pivot(Kzz)
        X = mul(Kpz, Pi)
        if self.ops is not None:
            rz = self.r[:, keep:] if self.r is not None else None
            self.ops.append(("E", Pi, K[:, keep:, :keep], rz))
        self.K = Kpp - mul(X, tr(Kpz))
        if self.r is not None:
            self.r = self.r[:, :keep] - mul(X, self.r[:, keep:])
        self.G = self.G[:, :keep]

    def _reduce(self):
        """Eliminate coordinates invisible at the station (keep G full column rank)."""
        u, sv, vt = np.linalg.svd(self.G)
        rank = int(np.sum(sv > 1e-12 * max(1.0, sv[0])))
        if rank == self.nq:
            return
        self._congruence(vt.T)
        self._eliminate_trailing(rank)

    # --------------------------------------------------------------- primitives
    def add_point(self, P):
        """Add a point element's dynamic stiffness ``P`` (n, 2, 2) at the station."""
        self.K = self.K + cmul(self.G.T, P, self.G)

    def add_load(self, f):
        """Add generalized loads ``f`` (n, 2, nrhs) = applied ``[F, C]`` at the station."""
        self.r = self.r + cmul(self.G.T, f)

    def add_count(self, J0):
        """Add a member's clamped-clamped count."""
        if self.count is not None and J0 is not None:
            self.count = self.count + J0

    def constrain(self, c):
        """Impose ``c . u = 0`` at the station (redundant constraints are ignored)."""
        row = np.asarray(c, dtype=float) @ self.G
        if np.linalg.norm(row) <= 1e-12:
            return
        self._congruence(_null_space(row[None, :]))

    def map(self, R, P=None):
        """Rigid link: add inertia ``P`` (in the old ``u``), then ``u_new = R u``."""
        if P is not None:
            self.add_point(P)
        self.G = np.asarray(R, dtype=float) @ self.G

    def release(self, k, dof=None):
        """New rotation coordinate on the right (DOF ``dof``, default the kind's slope),
        spring ``k`` (n,) or 0 to the old one."""
        dof = self.kind.release if dof is None else dof
        nq = self.nq
        n = self.K.shape[0]
        K = zeros((n, nq + 1, nq + 1), np.result_type(self.K, np.asarray(k)))
        K[:, :nq, :nq] = self.K
        g = np.concatenate([-self.G[dof], [1.0]])
        k = np.broadcast_to(np.asarray(k), (n,))
        gg = np.outer(g, g)
        for i in range(nq + 1):
            for j in range(nq + 1):
                if gg[i, j] != 0.0:
                    K[:, i, j] += gg[i, j] * k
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

    def member(self, D, J0=None, pole_det=None):
        """Two-node member with dynamic stiffness ``D`` (n, 4, 4) from the station onward.

        ``pole_det`` (complex path): the entire function whose reciprocal carries the
        member's poles, ``1 / det T_uf``; default ``det D_ab``. Composite members whose
        internal clamped modes are not all poles of ``D_ab`` give their own.
        """
        G = self.G
        d = self.d
        Daa, Dab = D[:, :d, :d], D[:, :d, d:]
        Dbb = D[:, d:, d:]
        self.add_count(J0)
        if not self.lap.real:
            if pole_det is not None:
                dab = pole_det
            elif d == 2:
                dab = det2(Dab)
            else:
                dab = np.linalg.det(Dab)
            adab = np.abs(dab)
            with np.errstate(divide="ignore", invalid="ignore"):
                self.pole_logdet = self.pole_logdet + np.log(adab)
                self.pole_phase = self.pole_phase * np.where(adab > 0, dab / np.where(
                    adab > 0, adab, 1.0), 0.0)
        if self.nq == 0:
            if self.ops is not None:
                self.ops.append(("X", 0))
            self.K = Dbb
            if self.r is not None:
                self.r = zeros((D.shape[0], d, self.r.shape[2]), self.r.dtype)
        else:
            if G.shape == (d, d) and np.array_equal(G, np.eye(d)):
                P, C = self.K + Daa, Dab
            else:
                P = self.K + cmul(G.T, Daa, G)
                C = cmul(G.T, Dab)             # (n, nq, 2)
            Pi = self._pivot(P)
            X = mul(tr(C), Pi)                 # (n, 2, nq)
            if self.ops is not None:
                self.ops.append(("M", Pi, C, self.r))
            self.K = Dbb - mul(X, C)
            if self.r is not None:
                self.r = -mul(X, self.r)
        self.G = np.eye(d)

    def back_substitute(self, q):
        """Given the coordinates ``q`` (n, nq, nrhs) at the current station, recover the
        displacements ``u = [w, psi]`` at every marked station: ``{station: u}``."""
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
                _, Pi, C, rq = op
                rhs = -mul(C, q) if rq is None else rq - mul(C, q)
                q = mul(Pi, rhs)
        return out

    def member_partial(self, D, elastic, J0=None, P_rigid=None):
        """A member whose DOFs ``elastic`` deform (dynamic stiffness ``D`` over them at both
        ends, (n, 2e, 2e)) while the others are carried rigidly (``u_b = u_a`` there, e.g.
        an axially rigid member), with the rigid part's inertia ``P_rigid`` (n, d, d)."""
        elastic = list(elastic)
        e = len(elastic)
        rigid = [i for i in range(self.d) if i not in elastic]
        if P_rigid is not None:
            self.add_point(P_rigid)
        self.add_count(J0)
        Daa, Dab, Dbb = D[:, :e, :e], D[:, :e, e:], D[:, e:, e:]
        if not self.lap.real:
            dab = np.linalg.det(Dab) if e != 2 else det2(Dab)
            adab = np.abs(dab)
            with np.errstate(divide="ignore", invalid="ignore"):
                self.pole_logdet = self.pole_logdet + np.log(adab)
                self.pole_phase = self.pole_phase * np.where(adab > 0, dab / np.where(
                    adab > 0, adab, 1.0), 0.0)
        nq = self.nq
        n = self.K.shape[0]
        GE = self.G[elastic]
        K = zeros((n, nq + e, nq + e), np.result_type(self.K, D))
        K[:, :nq, :nq] = self.K + cmul(GE.T, Daa, GE)
        K[:, :nq, nq:] = cmul(GE.T, Dab)
        K[:, nq:, :nq] = tr(K[:, :nq, nq:])
        K[:, nq:, nq:] = Dbb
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
            self._pivot(self.K)
            self.K = self.K[:, :0, :0]
            self.G = self.G[:, :0]
        return self
