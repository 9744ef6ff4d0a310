"""Phases and meshes of a transcription, and the Radau collocation tables.

A mesh is a sequence of :class:`Phase` objects. Each phase has a free duration (a
decision variable, so switching times are optimized: "switch-time refinement"), a
partition of that duration into intervals (``fractions``), and a *mode* per control:
``"free"`` (one value per interval, within the bounds) or ``"lower"``/``"upper"``
(fixed at the bound over the whole phase -- a bang arc). Controls are piecewise
constant per interval, which makes the propagation used for verification exact for
linear plants (zero-order hold).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Phase", "Mesh", "RadauTables", "radau_tables"]

MODES = ("free", "lower", "upper")


@dataclass(frozen=True, eq=False)
class Phase:
    """One phase: ``fractions`` (sum 1) of a free duration, controls' ``modes``.

    ``boundary`` lists path-constraint rows held at a bound on the whole phase (a
    boundary arc found by :mod:`flexdyn.slew.arcs`): the shooting transcription imposes
    them as equalities at the phase's nodes and their derivatives of order below the
    constraint's relative degree at its entry node (tangency).
    """

    fractions: np.ndarray
    modes: tuple[str, ...]
    duration_guess: float
    boundary: tuple = ()  # ((path index, row, value), ...) held on this phase (boundary arc)

    def __post_init__(self):
        f = np.asarray(self.fractions, dtype=float).ravel()
        if f.size < 1 or np.any(f <= 0):
            raise ValueError("phase fractions must be positive")
        object.__setattr__(self, "fractions", f / f.sum())
        for mode in self.modes:
            if mode not in MODES:
                raise ValueError(f"unknown control mode {mode!r}")

    @property
    def intervals(self) -> int:
        return self.fractions.size


@dataclass(frozen=True, eq=False)
class Mesh:
    """A sequence of phases (see module docstring)."""

    phases: tuple[Phase, ...]

    @classmethod
    def uniform(cls, *, intervals: int, n_controls: int, t_final: float) -> "Mesh":
        """One free phase of ``intervals`` equal intervals."""
        return cls((Phase(np.ones(intervals), ("free",) * n_controls, t_final),))

    @property
    def n_intervals(self) -> int:
        return sum(p.intervals for p in self.phases)

    def interval_phase(self) -> np.ndarray:
        """Phase index of each interval (shape ``(N,)``)."""
        return np.concatenate([np.full(p.intervals, k) for k, p in enumerate(self.phases)])

    def interval_lengths(self, durations: np.ndarray) -> np.ndarray:
        """Interval lengths for the given phase durations (shape ``(N,)``)."""
        return np.concatenate([d * p.fractions for d, p in zip(durations, self.phases)])

    def describe(self) -> list[dict]:
        """Plain description (for reports)."""
        return [{"intervals": p.intervals, "modes": list(p.modes),
                 **({"boundary": [list(b[:2]) for b in p.boundary]} if p.boundary else {})}
                for p in self.phases]


@dataclass(frozen=True, eq=False)
class RadauTables:
    r"""Radau IIA collocation of degree ``d`` on ``[0, 1]``.

    ``tau``: points ``[0, tau_1..tau_d]`` (``tau_d = 1``); ``C[r, j]``: derivative of
    the Lagrange basis ``l_r`` at ``tau_j`` (so ``h xdot(tau_j) = sum_r C[r, j] x_r``);
    ``b``: quadrature weights of the ``d`` collocation points.
    """

    degree: int
    tau: np.ndarray
    C: np.ndarray
    b: np.ndarray

    def basis(self, s: np.ndarray) -> np.ndarray:
        """Lagrange basis of the ``d+1`` points evaluated at ``s`` -> ``(len(s), d+1)``."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        tau = self.tau
        L = np.ones((s.size, tau.size))
        for r in range(tau.size):
            for k in range(tau.size):
                if k != r:
                    L[:, r] *= (s - tau[k]) / (tau[r] - tau[k])
        return L


def radau_tables(degree: int) -> RadauTables:
    """Tables of :class:`RadauTables` for ``degree`` (1..9)."""
    import casadi as ca

    tau = np.concatenate([[0.0], np.array(ca.collocation_points(degree, "radau"), dtype=float)])
    d = degree
    C = np.zeros((d + 1, d + 1))
    for r in range(d + 1):
        coeffs = np.poly1d([1.0])
        for k in range(d + 1):
            if k != r:
                coeffs *= np.poly1d([1.0, -tau[k]]) / (tau[r] - tau[k])
        der = np.polyder(coeffs)
        C[r, :] = der(tau)
    b = np.zeros(d)
    pts = tau[1:]
    for j in range(d):
        coeffs = np.poly1d([1.0])
        for k in range(d):
            if k != j:
                coeffs *= np.poly1d([1.0, -pts[k]]) / (pts[j] - pts[k])
        integ = np.polyint(coeffs)
        b[j] = integ(1.0) - integ(0.0)
    return RadauTables(degree=d, tau=tau, C=C, b=b)
