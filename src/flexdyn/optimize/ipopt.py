"""IPOPT (bundled with CasADi) on the study's scaled problem, through CasADi callbacks.

The objective and the requirement components are black-box :class:`casadi.Callback`
functions whose Jacobians are further callbacks returning the exact gradients of
:mod:`flexdyn.optimize.sensitivity`; the Hessian is IPOPT's limited-memory quasi-Newton
approximation. Every accepted iterate is reported through IPOPT's iteration callback.
"""

from __future__ import annotations

import numpy as np

__all__ = ["solve_ipopt"]


def _callbacks(ca):
    class Fn(ca.Callback):
        """``fn(u) -> (m,)`` with Jacobian ``jac(u) -> (m, n)``."""

        def __init__(self, name, fn, jac, n, m):
            ca.Callback.__init__(self)
            self.fn, self.jac, self.n, self.m = fn, jac, n, m
            self.construct(name, {})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(self.n, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(self.m, 1)

        def eval(self, arg):
            return [ca.DM(np.atleast_1d(self.fn(np.array(arg[0]).ravel())))]

        def has_jacobian(self, *args):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            self._j = Jac(name, self.jac, self.n, self.m)
            return self._j

    class Jac(ca.Callback):
        def __init__(self, name, jac, n, m):
            ca.Callback.__init__(self)
            self.jac, self.n, self.m = jac, n, m
            self.construct(name, {})

        def get_n_in(self):
            return 2

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(self.n, 1) if i == 0 else ca.Sparsity.dense(self.m, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(self.m, self.n)

        def eval(self, arg):
            J = np.asarray(self.jac(np.array(arg[0]).ravel()), float).reshape(self.m, self.n)
            return [ca.DM(J)]

    class Iter(ca.Callback):
        def __init__(self, nx, ng, record):
            ca.Callback.__init__(self)
            self.nx, self.ng, self.record = nx, ng, record
            self.construct("iterations", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            if name in ("x", "lam_x"):
                return ca.Sparsity.dense(self.nx)
            if name in ("g", "lam_g"):
                return ca.Sparsity.dense(self.ng)
            return ca.Sparsity(0, 0)

        def eval(self, arg):
            self.record(np.array(arg[0]).ravel())
            return [0]

    return Fn, Iter


def solve_ipopt(prob, u0, *, max_iter, tol):
    """Solve the scaled problem ``prob`` (see :mod:`flexdyn.optimize.solver`) from ``u0``.

    Returns ``(u, success, iterations, message)``.
    """
    import casadi as ca

    Fn, Iter = _callbacks(ca)
    n = u0.size
    m = prob.c(u0).size
    f = Fn("objective", prob.f, lambda u: prob.gf(u)[None, :], n, 1)
    x = ca.MX.sym("u", n)
    nlp = {"x": x, "f": f(x)}
    keep = [f]
    if m:
        c = Fn("requirements", prob.c, prob.jc, n, m)
        nlp["g"] = c(x)
        keep.append(c)
    it = Iter(n, m, lambda u: prob.record(np.clip(u, 0.0, 1.0)))
    keep.append(it)
    opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": int(max_iter),
            "ipopt.tol": float(tol), "ipopt.print_level": 0, "print_time": False,
            "ipopt.sb": "yes", "iteration_callback": it,
            "ipopt.bound_relax_factor": 0.0}
    solver = ca.nlpsol("study", "ipopt", nlp, opts)
    args = {"x0": u0, "lbx": 0.0, "ubx": 1.0}
    if m:
        args.update(lbg=0.0, ubg=np.inf)
    sol = solver(**args)
    stats = solver.stats()
    u = np.clip(np.array(sol["x"]).ravel(), 0.0, 1.0)
    status = str(stats.get("return_status", ""))
    success = status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    del keep
    return u, success, int(stats.get("iter_count", 0)), status
