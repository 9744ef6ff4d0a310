"""Timoshenko finite-element virtual prototype of the rotating link.

The paper validates ``G~(s)`` against an ABAQUS model with 100 B22 elements (3-node
planar Timoshenko beams, quadratic interpolation). This is the same kind of model:

* 3-node elements, quadratic Lagrange interpolation of ``w`` and ``psi`` (independent),
  nodes ``[w, psi]``;
* bending energy ``int EI psi'^2`` (2-point Gauss, exact), shear energy
  ``int kGA (w' - psi)^2`` with 2-point *reduced* integration (free of shear locking;
  full integration locks: 1e-3 frequency errors at 100 elements for this link);
* consistent mass ``int rhoA w^2 + rhoI psi^2`` (3-point Gauss, exact);
* hub pinned (``w_0 = 0``), tip free; the torque acts on ``psi_0``, the output is the
  absolute tip deflection ``w(L)`` (the model lives in the fixed frame, so its zero
  eigenvalue is the rigid rotation).

The linear time simulation is exact for piecewise-constant (zero-order-held) inputs:
all modes are kept and each is discretized exactly (``expm``); the rigid mode as
``theta'' = u/J``. Optional modal damping ``zeta`` (default 0: undamped like the paper's
linear runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from flexdyn.errors import InputError
from flexdyn.feedforward.link import RotatingLink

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
class ModalPlant:
    """A continuous plant in modal coordinates: ``q_i'' + 2 zeta_i w_i q_i' + w_i^2 q_i = b_i u``,
    ``y = sum c_i q_i``. A mode with ``w_i = 0`` is a rigid mode."""

    omega: np.ndarray
    zeta: np.ndarray
    b: np.ndarray
    c: np.ndarray

    def transfer(self, s) -> np.ndarray:
        """``sum c_i b_i / (s^2 + 2 zeta_i w_i s + w_i^2)`` at complex ``s``."""
        s = np.asarray(s, dtype=complex)[..., None]
        den = s**2 + 2 * self.zeta * self.omega * s + self.omega**2
        return np.sum(self.c * self.b / den, axis=-1)

    def discretize(self, *, dt: float) -> "DiscreteModalPlant":
        """Exact zero-order-hold discretization of every mode (closed form).

        With ``sigma = zeta w``, ``w_d = w sqrt(1 - zeta^2)``:
        ``Phi = e^{-sigma T} [[c + sigma/w_d s, s/w_d], [-w^2/w_d s, c - sigma/w_d s]]``,
        ``Gamma = b [(1 - Phi_11)/w^2, s e^{-sigma T}/w_d]`` (``c, s`` of ``w_d T``);
        rigid: ``[[1, T], [0, 1]]``, ``b [T^2/2, T]``.
        """
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"must be a positive number (got {dt!r})", item="plant",
                             field="dt")
        w, z = self.omega, self.zeta
        n = w.size
        Phi = np.zeros((n, 2, 2))
        Gam = np.zeros((n, 2))
        rigid = w == 0
        Phi[rigid] = [[1.0, dt], [0.0, 1.0]]
        Gam[rigid] = [0.5 * dt * dt, dt]
        f = ~rigid
        wf, zf = w[f], z[f]
        sig = zf * wf
        wd = wf * np.sqrt(1.0 - zf**2)
        ex = np.exp(-sig * dt)
        c, sn = np.cos(wd * dt), np.sin(wd * dt)
        Phi[f, 0, 0] = ex * (c + sig / wd * sn)
        Phi[f, 0, 1] = ex * sn / wd
        Phi[f, 1, 0] = -ex * wf**2 / wd * sn
        Phi[f, 1, 1] = ex * (c - sig / wd * sn)
        Gam[f, 0] = (1.0 - ex * (c + sig / wd * sn)) / wf**2
        Gam[f, 1] = ex * sn / wd
        Gam *= self.b[:, None]
        return DiscreteModalPlant(Phi=Phi, Gamma=Gam, c=self.c.copy(), dt=float(dt))


@dataclass(frozen=True, eq=False)
class DiscreteModalPlant:
    """``x_i[k+1] = Phi_i x_i[k] + Gamma_i u[k]`` (``x_i = [q_i, q_i']``), ``y = sum c_i q_i``
    (strictly proper: ``y[k]`` does not depend on ``u[k]``)."""

    Phi: np.ndarray
    Gamma: np.ndarray
    c: np.ndarray
    dt: float

    def impulse_response(self, count: int) -> np.ndarray:
        """``g[j]``, ``j = 0..count-1``: output at ``k = j`` for ``u = delta[k]`` (``g[0] = 0``)."""
        g = np.zeros(count)
        x = self.Gamma.copy()
        P = self.Phi
        for j in range(1, count):
            g[j] = self.c @ x[:, 0]
            x = np.einsum("nij,nj->ni", P, x)
        return g

    def simulate(self, u) -> np.ndarray:
        """Output from rest for the held input sequence ``u``."""
        u = np.asarray(u, dtype=float)
        g = self.impulse_response(u.size)
        return np.convolve(u, g)[: u.size]

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Block-diagonal ``(Phi, Gamma, C)`` of the whole plant (for eigenvalue checks)."""
        n = self.c.size
        Phi = sla.block_diag(*self.Phi)
        Gam = self.Gamma.reshape(2 * n, 1)
        C = np.zeros((1, 2 * n))
        C[0, 0::2] = self.c
        return Phi, Gam, C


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
        """All modes as a :class:`ModalPlant` (the rigid mode undamped)."""
        if not (isinstance(damping_ratio, (int, float)) and 0 <= damping_ratio < 1):
            raise InputError(f"must be in [0, 1) (got {damping_ratio!r})", item="fe",
                             field="damping_ratio")
        zeta = np.full(self.omega.size, float(damping_ratio))
        zeta[0] = 0.0
        b = self.modes.T @ self.force
        c = self.modes[self.tip, :].copy()
        return ModalPlant(omega=self.omega.copy(), zeta=zeta, b=b, c=c)

    def transfer(self, s) -> np.ndarray:
        """Tip deflection per hub torque (undamped), by modal superposition."""
        return self.plant().transfer(s)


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
    lam, V = sla.eigh(K, M)
    # the rigid rotation (w = z, psi = 1) is an exact null vector of K
    if abs(lam[0]) > 1e-8 * lam[1]:
        raise InputError("no rigid mode found (check boundary conditions)", item="fe")
    omega = np.sqrt(np.clip(lam, 0.0, None))
    omega[0] = 0.0
    # the rigid mode exactly (w = z, psi = 1 at every node, M-normalized): the computed
    # null vector carries an error ~ eps ||K|| / omega_1^2
    z_nodes = np.linspace(0.0, link.length, nn)
    rigid = np.empty(ndof)
    rigid[0::2], rigid[1::2] = z_nodes, 1.0
    rigid = rigid[keep]
    V[:, 0] = rigid / np.sqrt(rigid @ M @ rigid)
    return FEModel(link=link, n_elements=ne, K=K, M=M, force=force, tip=tip, omega=omega,
                   modes=V)
