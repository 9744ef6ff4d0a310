"""Timoshenko finite-element virtual prototype of the rotating link.

The paper validates ``G~(s)`` against an ABAQUS model with 100 B22 elements (3-node
planar Timoshenko beams, quadratic interpolation). This is the same kind of model:

* 3-node elements, quadratic Lagrange interpolation of ``w`` and ``psi`` (independent),
  nodes ``[w, psi]``;
* bending energy ``int EI psi'^2`` (2-point Gauss, exact), shear energy
  ``int kGA (w' - psi)^2`` with 2-point *reduced* integration (free of shear locking;
  full integration locks: 1e-3 frequency errors at 100 elements for this link);
* consistent mass ``int rhoA w^2 + rhoI psi^2`` (3-point Gauss, exact);
* hub pinned (``w_0 = 0``), tip free; the torque acts on ``psi_0``, the outputs are the
  absolute tip deflection ``w(L)`` and the hub rotation ``psi_0`` (the model lives in the
  fixed frame, so its zero eigenvalue is the rigid rotation);
* the rigid rotation is known from the boundary conditions (``w = z``, ``psi = 1`` at every
  node, an exact null vector of ``K``): the flexible modes are the eigenpairs of the pencil
  restricted to its ``M``-orthogonal complement, so no eigenvalue has to be recognised as
  zero by a threshold (for a slender link ``eps ||K||`` exceeds ``1e-8 lambda_1``).

The linear time simulation is exact for piecewise-constant (zero-order-held) inputs:
all modes are kept and each is discretized exactly (``expm``); the rigid mode as
``theta'' = u/J``. Optional modal damping ``zeta`` (default 0: undamped like the paper's
linear runs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from flexdyn.errors import InputError, NumericalError
from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.plant import DiscreteModalPlant, ModalPlant

__all__ = ["FEModel", "timoshenko_fe", "ModalPlant", "DiscreteModalPlant"]


def _element_matrices(link: RotatingLink, le: float):
    """6x6 stiffness and mass of one 3-node element, dofs ``[w0, psi0, w1, psi1, w2, psi2]``."""
    g3, w3 = np.polynomial.legendre.leggauss(3)
    g2, w2 = np.polynomial.legendre.leggauss(2)

    def N(x):
        return np.array([0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)])

    def dN(x):
        return np.array([x - 0.5, -2.0 * x, x + 0.5]) * (2.0 / le)

    iw, ip = [0, 2, 4], [1, 3, 5]
    ke = np.zeros((6, 6))
    me = np.zeros((6, 6))
    jac = 0.5 * le
    for x, wt in zip(g3, w3):
        n = N(x)
        me[np.ix_(iw, iw)] += link.mass_per_length * np.outer(n, n) * wt * jac
        me[np.ix_(ip, ip)] += link.rotary_inertia_per_length * np.outer(n, n) * wt * jac
    for x, wt in zip(g2, w2):
        d, n = dN(x), N(x)
        ke[np.ix_(ip, ip)] += link.EI * np.outer(d, d) * wt * jac
        bvec = np.zeros(6)
        bvec[iw], bvec[ip] = d, -n
        ke += link.kGA * np.outer(bvec, bvec) * wt * jac
    return ke, me


@dataclass(frozen=True, eq=False)
class FEModel:
    """Assembled FE model of the link (hub ``w`` removed).

    Attributes
    ----------
    link : RotatingLink
    n_elements : int
    K, M : ndarray (n_dof, n_dof)
    force : ndarray (n_dof,)
        Unit hub torque (on ``psi_0``).
    tip : int
        Index of ``w(L)``.
    omega : ndarray
        All natural frequencies, ascending, the first (rigid) set to exactly 0.
    modes : ndarray (n_dof, n_dof)
        Mass-normalized mode shapes (columns).
    """

    link: RotatingLink
    n_elements: int
    K: np.ndarray
    M: np.ndarray
    force: np.ndarray
    tip: int
    omega: np.ndarray
    modes: np.ndarray

    def frequencies(self, count: int) -> np.ndarray:
        """The lowest ``count`` nonzero natural frequencies (rad/s)."""
        return self.omega[1:count + 1].copy()

    def plant(self, *, damping_ratio: float = 0.0) -> ModalPlant:
        """All modes as a :class:`ModalPlant` (the rigid mode undamped), outputs the tip
        position ``right:w`` and the hub rotation ``0:psi``."""
        if not (isinstance(damping_ratio, (int, float)) and 0 <= damping_ratio < 1):
            raise InputError(f"must be in [0, 1) (got {damping_ratio!r})", item="fe",
                             field="damping_ratio")
        zeta = np.full(self.omega.size, float(damping_ratio))
        zeta[0] = 0.0
        b = self.modes.T @ self.force
        c = np.vstack([self.modes[self.tip, :], self.modes[0, :]])
        return ModalPlant(omega=self.omega.copy(), zeta=zeta, b=b, c=c,
                          outputs=("right:w", "0:psi"),
                          description=f"Timoshenko FE prototype, {self.n_elements} elements")

    def transfer(self, s) -> np.ndarray:
        """Tip deflection per hub torque (undamped), by modal superposition."""
        return self.plant().transfer(s)[..., 0]


def timoshenko_fe(*, link: RotatingLink, n_elements: int = 100) -> FEModel:
    """Assemble and solve the FE model (see the module docstring).

    Examples
    --------
    >>> link = RotatingLink.from_section(length=1.0, E=200e6, G=75e6, density=7800.0,
    ...                                  width=0.01, height=0.01, shear_coefficient=0.85)
    >>> fe = timoshenko_fe(link=link, n_elements=20)
    >>> round(float(fe.frequencies(1)[0]), 4)
    7.1252
    """
    if isinstance(n_elements, bool) or not isinstance(n_elements, (int, np.integer)) \
            or not 1 <= n_elements <= 2000:
        raise InputError(f"must be an integer 1..2000 (got {n_elements!r})", item="fe",
                         field="n_elements")
    ne = int(n_elements)
    nn = 2 * ne + 1
    ndof = 2 * nn
    ke, me = _element_matrices(link, link.length / ne)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    for e in range(ne):
        d = slice(4 * e, 4 * e + 6)
        K[d, d] += ke
        M[d, d] += me
    keep = np.arange(1, ndof)                    # drop w_0 (pinned hub)
    K, M = K[np.ix_(keep, keep)], M[np.ix_(keep, keep)]
    force = np.zeros(ndof - 1)
    force[0] = 1.0                               # psi_0 is the first kept dof
    tip = ndof - 3                               # w of the last node (index 2 nn - 2 - 1)
    # the rigid rotation from the boundary conditions: w = z, psi = 1 at every node
    z_nodes = np.linspace(0.0, link.length, nn)
    rigid = np.empty(ndof)
    rigid[0::2], rigid[1::2] = z_nodes, 1.0
    rigid = rigid[keep]
    rigid = rigid / np.sqrt(rigid @ M @ rigid)
    resid = np.linalg.norm(K @ rigid) / (np.linalg.norm(K, 1) * np.linalg.norm(rigid))
    if resid > 1e3 * ndof * np.finfo(float).eps:        # cannot happen for this assembly
        raise NumericalError(f"the rigid rotation is not a null vector of K (relative "
                             f"residual {resid:.1e})", status="fe-rigid-mode")
    # flexible modes: the pencil on the M-orthogonal complement of the rigid mode
    Q = sla.null_space((M @ rigid)[None, :])                 # ndof x (ndof - 1)
    lam, W = sla.eigh(Q.T @ K @ Q, Q.T @ M @ Q)
    V = np.column_stack([rigid, Q @ W])
    omega = np.concatenate([[0.0], np.sqrt(np.clip(lam, 0.0, None))])
    return FEModel(link=link, n_elements=ne, K=K, M=M, force=force, tip=tip, omega=omega,
                   modes=V)
