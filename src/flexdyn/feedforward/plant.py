"""Plants for the tracking simulations: modal dynamics sampled exactly under a zero-order hold.

A plant is a sum of modes ``q_i'' + 2 zeta_i w_i q_i' + w_i^2 q_i = b_i u`` with outputs
``y = sum_i c_i q_i + d u`` (``c_i`` one column per output; ``w_i = 0`` is a rigid mode).
Sources: the Timoshenko finite-element prototype (:mod:`flexdyn.feedforward.fe_model`) or
the arm itself -- :meth:`ModalPlant.from_modal_model` of a modal model of the exact chain
with every mode up to a bound and its static correction ``d``.

Sampling (:meth:`ModalPlant.discretize`) is exact for piecewise-constant inputs; outputs
are sampled just before the new input is applied, so ``y[k]`` depends on ``u[k-1]`` and
earlier: the feedthrough ``d`` enters the first sample of the pulse response.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from flexdyn.errors import InputError

__all__ = ["ModalPlant", "DiscreteModalPlant"]


@dataclass(frozen=True, eq=False)
class ModalPlant:
    """Continuous modal plant (module docstring).

    Attributes
    ----------
    omega, zeta, b : ndarray (n,)
    c : ndarray (p, n) or (n,)
        Output gains (a 1-d ``c`` is one output).
    d : ndarray (p,), optional
        Feedthrough (static correction of the modes left out).
    outputs : tuple of str
    description : str
    """

    omega: np.ndarray
    zeta: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray | None = None
    outputs: tuple = ("y",)
    description: str = "modal plant"

    def __post_init__(self):
        c = np.atleast_2d(np.asarray(self.c, dtype=float))
        object.__setattr__(self, "c", c)
        d = np.zeros(c.shape[0]) if self.d is None else np.asarray(self.d, float).reshape(-1)
        object.__setattr__(self, "d", d)
        if len(self.outputs) != c.shape[0]:
            object.__setattr__(self, "outputs", tuple(f"y{i + 1}" for i in range(c.shape[0])))

    @classmethod
    def from_modal_model(cls, mm, *, input: int = 0, description: str = "",
                         damping_ratio: float = 0.0, kelvin_voigt: float = 0.0
                         ) -> "ModalPlant":
        """An undamped :class:`~flexdyn.analysis.modal_model.ModalModel` as modes.

        Blocks ``[omega q, q']`` become ``(omega, b, c / omega)``; the rigid block
        ``x'' = B_r u``, ``y = C_r x`` one rigid mode per rigid state. Flexible modes get
        the damping ratio ``damping_ratio + kelvin_voigt omega / 2`` (stiffness-
        proportional damping ``eta K`` adds ``eta omega / 2``), capped below one.
        """
        if not mm.undamped:
            raise InputError("the plant needs an undamped modal model", item="plant")
        om, bb, cc = [], [], []
        rig = mm.states("rigid")
        rate = mm.states("rigid_rate")
        for i, j in zip(rig, rate):
            om.append(0.0)
            bb.append(mm.B[j, input])
            cc.append(mm.C[:, i])
        for i, name in enumerate(mm.state_names):
            if name.startswith("wq"):
                w = mm.A[i, i + 1]
                om.append(w)
                bb.append(mm.B[i + 1, input])
                cc.append(mm.C[:, i] * w)
        om = np.array(om)
        zeta = np.where(om > 0, np.minimum(damping_ratio + 0.5 * kelvin_voigt * om, 0.95), 0.0)
        return cls(omega=om, zeta=zeta, b=np.array(bb),
                   c=np.array(cc).T, d=mm.D[:, input].copy(), outputs=tuple(mm.outputs),
                   description=description or mm.source)

    def transfer(self, s) -> np.ndarray:
        """``sum_i c_i b_i / (s^2 + 2 zeta_i w_i s + w_i^2) + d`` at complex ``s``, shape
        ``s.shape + (p,)`` (or ``s.shape`` for one output)."""
        s = np.asarray(s, dtype=complex)[..., None]
        den = s ** 2 + 2 * self.zeta * self.omega * s + self.omega ** 2
        out = (self.b / den) @ self.c.T + self.d
        return out[..., 0] if self.c.shape[0] == 1 else out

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
        wd = wf * np.sqrt(1.0 - zf ** 2)
        ex = np.exp(-sig * dt)
        c, sn = np.cos(wd * dt), np.sin(wd * dt)
        Phi[f, 0, 0] = ex * (c + sig / wd * sn)
        Phi[f, 0, 1] = ex * sn / wd
        Phi[f, 1, 0] = -ex * wf ** 2 / wd * sn
        Phi[f, 1, 1] = ex * (c - sig / wd * sn)
        Gam[f, 0] = (1.0 - ex * (c + sig / wd * sn)) / wf ** 2
        Gam[f, 1] = ex * sn / wd
        Gam *= self.b[:, None]
        return DiscreteModalPlant(Phi=Phi, Gamma=Gam, c=self.c.copy(), dt=float(dt),
                                  d=self.d.copy(), outputs=self.outputs,
                                  description=self.description)


@dataclass(frozen=True, eq=False)
class DiscreteModalPlant:
    """``x_i[k+1] = Phi_i x_i[k] + Gamma_i u[k]`` (``x_i = [q_i, q_i']``),
    ``y[k] = sum_i c_i q_i[k] + d u[k-1]`` (sampled before ``u[k]`` is applied)."""

    Phi: np.ndarray
    Gamma: np.ndarray
    c: np.ndarray
    dt: float
    d: np.ndarray | None = None
    outputs: tuple = ("y",)
    description: str = "modal plant"

    def __post_init__(self):
        c = np.atleast_2d(np.asarray(self.c, dtype=float))
        object.__setattr__(self, "c", c)
        d = np.zeros(c.shape[0]) if self.d is None else np.asarray(self.d, float).reshape(-1)
        object.__setattr__(self, "d", d)

    @property
    def n_outputs(self) -> int:
        return self.c.shape[0]

    def output_index(self, name: str) -> int:
        return self.outputs.index(name)

    def pulse_response(self, count: int) -> np.ndarray:
        """``g[j]``, ``j = 0..count-1``, shape ``(count, p)``: outputs at ``k = j`` for the unit
        pulse ``u = delta[k]`` (``g[0] = 0``; ``g[1]`` includes ``d``)."""
        g = np.zeros((count, self.n_outputs))
        x = self.Gamma.copy()
        P = self.Phi
        for j in range(1, count):
            g[j] = self.c @ x[:, 0]
            x = np.einsum("nij,nj->ni", P, x)
        if count > 1:
            g[1] += self.d
        return g

    def simulate(self, u) -> np.ndarray:
        """Outputs from rest for the held input sequence ``u``, shape ``(len(u), p)``."""
        u = np.asarray(u, dtype=float)
        g = self.pulse_response(u.size)
        return np.column_stack([np.convolve(u, g[:, i])[: u.size] for i in range(g.shape[1])])

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Block-diagonal ``(Phi, Gamma, C, d)`` of the whole plant (for eigenvalue checks);
        ``y[k] = C x[k] + d u[k-1]``."""
        n = self.Phi.shape[0]
        Phi = sla.block_diag(*self.Phi)
        Gam = self.Gamma.reshape(2 * n, 1)
        C = np.zeros((self.n_outputs, 2 * n))
        C[:, 0::2] = self.c
        return Phi, Gam, C, self.d.copy()
