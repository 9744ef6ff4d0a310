"""Computed-torque tracking for fully actuated chains (Gans 2015, §11.2).

With :math:`M(q)\\ddot q = f_0(q,\\dot q) + G(q)u` from the Lagrangian, the input

.. math:: u = G^{-1}\\left[M(q)\\left(\\ddot q_r - 2\\zeta_i\\omega_i\\dot e - \\omega_i^2 e\\right)
          - f_0(q, \\dot q)\\right],\\qquad e = q - q_r

makes every error obey :math:`\\ddot e_i + 2\\zeta_i\\omega_i\\dot e_i + \\omega_i^2 e_i = 0`
exactly (the book's summary list in §11.2). ``G`` is the Jacobian of the generalized
forces with respect to the inputs (for joint torques with absolute angles, the
triangular map of :math:`\\tau_{01} - \\tau_{12}`, …).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import sympy as sp

from flexdyn.control.tracking import QuinticReference
from flexdyn.errors import IllConditionedError, InputError

__all__ = ["ComputedTorque", "computed_torque", "quintic_joint_reference"]


def quintic_joint_reference(*, start, stop, duration: float) -> Callable:
    """``t -> (q_r, q̇_r, q̈_r)`` moving every joint along the quintic of Eq. 11.35."""
    a = np.asarray(start, dtype=float).ravel()
    b = np.asarray(stop, dtype=float).ravel()
    if a.shape != b.shape:
        raise InputError("start and stop need the same length", field="stop")
    refs = [QuinticReference(start=float(x), stop=float(y), duration=duration)
            for x, y in zip(a, b)]

    def ref(t):
        return tuple(np.array([float(q(t, k)) for q in refs]) for k in range(3))

    return ref


@dataclass(frozen=True, eq=False)
class ComputedTorque:
    """Computed-torque law; call as ``u = law(t, x)`` with ``x = [q, q̇]``."""

    model: object
    zeta: np.ndarray
    omega: np.ndarray
    reference: Callable

    def __call__(self, t: float, x) -> np.ndarray:
        n = self.model.n
        x = np.asarray(x, dtype=float)
        q, qd = x[:n], x[n:2 * n]
        qr, qdr, qddr = (np.asarray(v, dtype=float) for v in self.reference(t))
        e, ed = q - qr, qd - qdr
        v = qddr - 2 * self.zeta * self.omega * ed - self.omega**2 * e
        M = self.model.mass(q)
        zero_u = np.zeros(self.model.n_inputs)
        f0 = self.model.force(q, qd, (), zero_u)
        _, Ju = self.model.jacobians(np.concatenate([q, qd]), zero_u)
        Gm = Ju[:n]
        if np.linalg.cond(Gm) > 1e12:
            raise IllConditionedError(f"input matrix singular at t = {t:.6g}",
                                      advice="the chain must be fully actuated")
        return np.linalg.solve(Gm, M @ v - f0)

    def error_closed_form(self, t, e0, ed0) -> np.ndarray:
        """Exact error :math:`e(t)` of :math:`\\ddot e + 2\\zeta\\omega\\dot e + \\omega^2 e = 0`
        (underdamped or critically damped joints), for checking simulations."""
        t = np.asarray(t, dtype=float)[:, None]
        z, w = self.zeta[None, :], self.omega[None, :]
        e0, ed0 = np.asarray(e0, float)[None, :], np.asarray(ed0, float)[None, :]
        out = np.empty((t.shape[0], z.shape[1]))
        for j in range(z.shape[1]):
            zj, wj = float(z[0, j]), float(w[0, j])
            if zj < 1:
                wd = wj * np.sqrt(1 - zj**2)
                c1 = e0[0, j]
                c2 = (ed0[0, j] + zj * wj * e0[0, j]) / wd
                out[:, j] = np.exp(-zj * wj * t[:, 0]) * (c1 * np.cos(wd * t[:, 0]) +
                                                          c2 * np.sin(wd * t[:, 0]))
            elif zj == 1:
                out[:, j] = np.exp(-wj * t[:, 0]) * (e0[0, j] + (ed0[0, j] + wj * e0[0, j]) *
                                                     t[:, 0])
            else:
                s1 = -wj * (zj - np.sqrt(zj**2 - 1))
                s2 = -wj * (zj + np.sqrt(zj**2 - 1))
                A = (ed0[0, j] - s2 * e0[0, j]) / (s1 - s2)
                out[:, j] = A * np.exp(s1 * t[:, 0]) + (e0[0, j] - A) * np.exp(s2 * t[:, 0])
        return out


def computed_torque(model, *, zeta, omega_n, reference: Callable | None = None,
                    target=None) -> ComputedTorque:
    """Build a computed-torque law for a ``NumericModel`` of a fully actuated chain.

    Parameters
    ----------
    model : flexdyn.lumped.lagrangian.NumericModel
        No first-order (electrical) states; as many inputs as coordinates.
    zeta, omega_n : float or array_like (n,)
        Damping ratio and natural frequency of each joint's error.
    reference : callable ``t -> (q_r, q̇_r, q̈_r)``, optional
    target : array_like (n,), optional
        A constant reference (Ex. 11.4) when ``reference`` is not given.

    Raises
    ------
    InputError
        Extra states, input count ≠ coordinate count, inputs entering nonlinearly, or
        neither/both of ``reference`` and ``target``.
    """
    sysm = model.system
    n = sysm.n
    if sysm.extra_states:
        raise InputError("computed torque needs torque inputs (no first-order states)",
                         field="model")
    if len(sysm.inputs) != n:
        raise InputError(f"needs one input per coordinate ({n}), got {len(sysm.inputs)}",
                         field="model")
    for u in sysm.inputs:
        if any(sp.simplify(sp.diff(fi, u, 2)) != 0 for fi in sysm.forcing):
            raise InputError(f"input {u} enters the equations nonlinearly", field="model")
    z = np.broadcast_to(np.asarray(zeta, dtype=float), (n,)).copy()
    w = np.broadcast_to(np.asarray(omega_n, dtype=float), (n,)).copy()
    if np.any(w <= 0) or np.any(z < 0):
        raise InputError("need omega_n > 0 and zeta >= 0", field="omega_n")
    if (reference is None) == (target is None):
        raise InputError("give exactly one of reference= or target=", field="reference")
    if reference is None:
        qt = np.asarray(target, dtype=float).ravel()
        if qt.size != n:
            raise InputError(f"must have {n} entries", field="target")

        def reference(t, qt=qt):
            return qt, np.zeros(n), np.zeros(n)

    return ComputedTorque(model=model, zeta=z, omega=w, reference=reference)
