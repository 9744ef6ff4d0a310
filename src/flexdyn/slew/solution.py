"""The solution of a slew problem: sample states, controls, constraints on any grid.

A :class:`SlewSolution` wraps the raw transcription numbers. Controls are piecewise
constant per interval (right-continuous); states are the collocation polynomials;
costates are the multiplier estimates at the collocation points. ``verification`` is
computed at construction by :func:`flexdyn.slew.verify.verify` and always reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexdyn.slew.collocation import TranscriptionResult

__all__ = ["SlewSolution"]


@dataclass(eq=False)
class SlewSolution:
    """Result of :func:`flexdyn.slew.solve` (immutable by convention).

    Attributes
    ----------
    raw : TranscriptionResult
        The last (refined) NLP solve.
    history : list of dict
        One entry per solve: mesh size, phases, t_f, IPOPT status, time.
    status : str
        ``"optimal"`` (refined and verified), ``"optimal-unrefined"``, ...
    verification : Verification
    """

    raw: TranscriptionResult
    history: list = field(default_factory=list)
    status: str = "optimal"
    verification: object = None
    solve_time: float = 0.0
    convergence: dict | None = None
    original: object = None  # the rate-bounded problem solved in augmented form
    arm: object = None       # ArmVerification: the solution on the exact arm (slew.chain)

    # -- basic quantities -------------------------------------------------------------
    @property
    def problem(self):
        return self.raw.problem

    @property
    def t_final(self) -> float:
        return self.raw.t_final

    @property
    def objective(self) -> float:
        return self.raw.objective

    @property
    def t_nodes(self) -> np.ndarray:
        """Interval boundaries, shape ``(N+1,)``."""
        return self.raw.t_nodes

    @property
    def controls(self) -> np.ndarray:
        """Piecewise-constant controls, shape ``(m, N)``."""
        return self.raw.U

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nodes = self.t_nodes
        t = np.clip(np.asarray(t, dtype=float), 0.0, nodes[-1])
        idx = np.searchsorted(nodes, t, side="right") - 1
        idx = np.clip(idx, 0, len(nodes) - 2)
        h = self.raw.h[idx]
        s = np.where(h > 0, (t - nodes[idx]) / np.where(h > 0, h, 1.0), 0.0)
        return idx, s

    def control(self, t) -> np.ndarray:
        """Controls at times ``t`` (shape ``(m, len(t))``), zero after ``t_f``.

        With control-rate bounds (``original`` set) these are the continuous,
        piecewise-linear controls (states of the augmented problem); the rates are
        :meth:`control_rate`.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.original is not None:
            n = self.original.n_states
            u = self.state(np.minimum(t, self.t_final))[n:]
            return np.where(t[None, :] > self.t_final, 0.0, u)
        idx, _ = self._locate(t)
        u = self.raw.U[:, idx]
        return np.where(t[None, :] > self.t_final, 0.0, u)

    def control_rate(self, t) -> np.ndarray:
        """Control rates at ``t`` (piecewise constant; rate-bounded problems only)."""
        if self.original is None:
            raise ValueError("the problem has no control-rate bounds")
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx, _ = self._locate(t)
        return self.raw.U[:, idx]

    def state(self, t) -> np.ndarray:
        """States at times ``t`` in ``[0, t_f]`` from the collocation polynomials -> ``(n, len(t))``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if hasattr(self.raw, "state_at"):  # exact shooting: propagate from the left node
            return self.raw.state_at(t)
        idx, s = self._locate(t)
        d = self.raw.tables.degree
        L = self.raw.tables.basis(s)  # (len(t), d+1)
        X = self.raw.X
        cols = idx[:, None] * d + np.arange(d + 1)[None, :]
        return np.einsum("tr,ntr->nt", L, X[:, cols])

    def group(self, name: str, t) -> np.ndarray:
        """Values of a named state group (e.g. ``"x"``, a deflection) at ``t``."""
        return self.problem.dynamics.group(name) @ self.state(t)

    def constraint(self, name: str, t) -> np.ndarray:
        """Values ``G x(t)`` of the named path/endpoint constraint at ``t``."""
        for c in self.problem.path + self.problem.initial + self.problem.final:
            if c.name == name:
                return c.G @ self.state(t)
        raise KeyError(name)

    def sample(self, t) -> dict:
        """Dict of ``t``, ``states``, ``controls`` and each path constraint's values."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = {"t": t, "states": self.state(t), "controls": self.control(t)}
        for c in self.problem.path:
            out[c.name] = c.G @ out["states"]
        return out

    # -- necessary conditions ---------------------------------------------------------
    @property
    def t_collocation(self) -> np.ndarray:
        """Times of the collocation points, shape ``(N, d)``."""
        return self.raw.t_points[1:].reshape(-1, self.raw.tables.degree)

    @property
    def costates(self) -> np.ndarray:
        """Costate estimates at the collocation points, shape ``(n, N, d)``."""
        return self.raw.costates

    def hamiltonian(self) -> np.ndarray:
        r""":math:`H = w_e u^T u + \lambda^T f(x, u)` at the collocation points ``(N, d)``."""
        f = self.problem.dynamics.casadi_function()
        d = self.raw.tables.degree
        N = self.raw.U.shape[1]
        Xc = self.raw.X[:, 1:]
        Uc = np.repeat(self.raw.U, d, axis=1)
        F = np.asarray(f.map(N * d)(Xc, Uc))
        lam = self.raw.costates.reshape(self.problem.n_states, N * d)
        H = np.sum(lam * F, axis=0) + self.problem.objective.effort * np.sum(Uc ** 2, axis=0)
        return H.reshape(N, d)

    def switching_function(self) -> np.ndarray:
        r""":math:`\sigma = \partial H/\partial u = 2 w_e u + (\partial f/\partial u)^T \lambda`, ``(m, N, d)``."""
        import casadi as ca

        dyn = self.problem.dynamics
        x = ca.SX.sym("x", dyn.n_states)
        u = ca.SX.sym("u", dyn.n_controls)
        fu = ca.Function("fu", [x, u], [ca.jacobian(dyn.casadi_function()(x, u), u)])
        d = self.raw.tables.degree
        N = self.raw.U.shape[1]
        lam = self.raw.costates
        sig = np.zeros((dyn.n_controls, N, d))
        for i in range(N):
            for j in range(d):
                J = np.asarray(fu(self.raw.X[:, 1 + i * d + j], self.raw.U[:, i]))
                sig[:, i, j] = J.T @ lam[:, i, j]
        sig += 2 * self.problem.objective.effort * self.raw.U[:, :, None]
        return sig

    # -- reporting ----------------------------------------------------------------------
    def final_controls(self) -> np.ndarray:
        """Control values at ``t_f`` (shape ``(m,)``; continuous with rate bounds)."""
        return self.control(np.array([self.t_final]))[:, 0]

    def notes(self) -> list[str]:
        """Remarks the user should read beside the numbers (one line each).

        With control-rate bounds the controls are continuous, and unless
        ``controls.final`` is given their values at ``t_f`` are free: the optimum may end
        with a control at its bound. The verification then holds that value after
        ``t_f`` (rate zero), so the reported spillover is the response to it.
        """
        orig = self.original
        if orig is None:
            return []
        given = orig.final_control or (None,) * orig.n_controls
        uf = self.final_controls()
        lo, hi = orig.control_lower, orig.control_upper
        rng = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
        names = orig.dynamics.control_names
        ends = [f"{names[k]} = {uf[k]:.4g}" for k in range(orig.n_controls)
                if given[k] is None and abs(uf[k]) > 1e-6 * rng[k]]
        if not ends:
            return []
        return [f"the controls end at {', '.join(ends)} (no controls.final given: the end "
                f"values are free); after t_f the verification holds them (rate 0), so the "
                f"spillover is the response to that force; give controls.final, e.g. 0, "
                f"to end at zero"]

    def summary(self) -> dict:
        """JSON-able summary: ``t_final``, ``status``, ``verification`` and the solves."""
        return {"problem": self.problem.name, "t_final": self.t_final, "status": self.status,
                "objective": self.objective, "solve_time": self.solve_time,
                "verification": self.verification.to_dict() if self.verification else None,
                "final_controls": self.final_controls(), "notes": self.notes(),
                "convergence": self.convergence,
                "mesh": {"intervals": int(self.raw.U.shape[1]),
                         "degree": self.raw.tables.degree,
                         "phases": len(self.raw.mesh.phases)},
                "history": self.history,
                **({"arm": self.arm.to_dict()} if self.arm is not None else {})}

    def plot(self, *, path=None):
        """Figure of states, controls and deflections (delegates to :mod:`flexdyn.plotting.slew`)."""
        from flexdyn.plotting.slew import plot_solution

        return plot_solution(self, path=path)
