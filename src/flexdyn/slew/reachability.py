r"""What the controls can reach, decided before any NLP is built.

**Reachable subspace.** For :math:`\dot x = A x + B u` the states the controls can move
span :math:`\mathcal R = \mathrm{span}[B, AB, \dots, A^{n-1}B]` (Kalman), computed here by
an orthonormalised Krylov sequence (each new direction orthogonalised against the
basis; :math:`A` normalised to unit 2-norm, directions below ``rtol`` dropped). With
:math:`Q` an orthonormal basis of :math:`\mathcal R^\perp`, :math:`z = Q x` obeys
:math:`\dot z = Q A x` (:math:`Q B = 0`, :math:`\mathcal R` is :math:`A`-invariant); if
the initial state has :math:`Q A x_0 = 0`, :math:`z` never moves, and a target with
:math:`Q x_f \ne Q x_0` is unreachable whatever the control and the time. For nonlinear
dynamics the same holds for the states that the structural Jacobian of :math:`f` (its
linearization at *every* point) does not connect to any control, provided they start at
rest, :math:`f_S(x_0) = 0`: they evolve by themselves and stay put.

**Minimum-energy bound on the minimum time.** Write the controls about the centre
:math:`c` of their box, :math:`u = c + R\tilde u`, :math:`|\tilde u_k| \le 1`, and
:math:`\delta = x - x_0`: :math:`\dot\delta = A\delta + d + \tilde B\tilde u` with
:math:`d = A x_0 + B c`, :math:`\tilde B = B R`. Reaching :math:`\delta_f = x_f - x_0` at
:math:`T` needs :math:`\int_0^T \|\tilde u\|^2 dt \ge E(T) = r^T W(T)^{-1} r`, with the
controllability Gramian :math:`W(T) = \int_0^T e^{As}\tilde B\tilde B^T e^{A^Ts} ds`
(Van Loan 1978: :math:`\exp([[-A, \tilde B\tilde B^T], [0, A^T]] T)`) and
:math:`r = \delta_f - \int_0^T e^{As} ds\, d` (the minimum-norm control, e.g. Kailath
1980, Sec. 2.3). Every admissible control has :math:`\int\|\tilde u\|^2 \le m T`, so
:math:`E(T) > m T` proves :math:`T` too short. When :math:`d = 0` (the start is an
equilibrium), :math:`r` is constant and :math:`W` grows, so :math:`E` decreases and the
crossing :math:`E(T^*) = m T^*` is a rigorous lower bound :math:`T^* \le t_f^{min}`
(two-mass issue-6 problem: 3.899 vs 4.2179; double integrator 12^{1/4} = 1.861 vs 2).
The same computation gives the default final-time guess and the state magnitudes that
scale the NLP (:func:`problem_scaling`), so a problem and its nondimensional form are
solved alike.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from flexdyn.errors import InfeasibleError

__all__ = ["reachable_subspace", "check_reachable", "time_lower_bound", "time_estimate",
           "problem_scaling", "GUESS_FACTOR"]

#: default final-time guess = GUESS_FACTOR x the minimum-energy bound (the bound is
#: 5-10 % below the minimum on the double integrator and mass-spring chains)
GUESS_FACTOR = 1.1


def reachable_subspace(A: np.ndarray, B: np.ndarray, *, rtol: float = 1e-10) -> np.ndarray:
    """Orthonormal basis ``(n, r)`` of the reachable subspace of ``(A, B)`` (module docstring)."""
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    n = A.shape[0]
    nA = np.linalg.norm(A, 2)
    An = A / nA if nA > 0 else A
    nB = np.linalg.norm(B, axis=0)
    Bn = B[:, nB > 0] / nB[nB > 0]
    basis = np.zeros((n, 0))
    new = Bn
    for _ in range(n + 1):
        for _pass in range(2):  # orthogonalise twice (classical Gram-Schmidt, re-orthogonalised)
            new = new - basis @ (basis.T @ new)
        if new.size == 0:
            break
        U, s, _ = np.linalg.svd(new, full_matrices=False)
        keep = s > rtol
        if not np.any(keep):
            break
        basis = np.hstack([basis, U[:, keep]])
        if basis.shape[1] >= n:
            break
        new = An @ U[:, keep]
    return basis


def _rref(Q: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Reduced row-echelon form of the rows of ``Q`` (readable coordinate combinations)."""
    M = np.array(Q, float)
    rows, cols = M.shape
    r = 0
    for c in range(cols):
        if r >= rows:
            break
        p = r + int(np.argmax(np.abs(M[r:, c])))
        if abs(M[p, c]) <= tol:
            continue
        M[[r, p]] = M[[p, r]]
        M[r] /= M[r, c]
        for i in range(rows):
            if i != r:
                M[i] -= M[i, c] * M[r]
        r += 1
    M[np.abs(M) <= tol] = 0.0
    return M[:r]


def _combination(row: np.ndarray, names) -> str:
    """``row . x`` written with the state names, e.g. ``x2``, ``x1 - 0.5 x2``."""
    out = ""
    for coef, name in zip(row, names):
        if coef == 0:
            continue
        mag = abs(coef)
        term = name if np.isclose(mag, 1.0, rtol=1e-9) else f"{mag:.4g} {name}"
        out += (("-" if coef < 0 else "") + term) if not out else \
            ((" - " if coef < 0 else " + ") + term)
    return out


def _structural_unreachable(dyn) -> np.ndarray:
    """States not connected to any control through the sparsity of the Jacobians of ``f``."""
    import casadi as ca

    f = dyn.casadi_function()
    x = ca.SX.sym("x", dyn.n_states)
    u = ca.SX.sym("u", dyn.n_controls)
    xdot = f(x, u)
    Jx = np.array(ca.DM(ca.jacobian(xdot, x).sparsity(), 1)) != 0  # Jx[i, j]: x_j drives x_i
    Ju = np.array(ca.DM(ca.jacobian(xdot, u).sparsity(), 1)) != 0
    reached = Ju.any(axis=1)
    while True:
        more = reached | (Jx[:, reached].any(axis=1))
        if np.array_equal(more, reached):
            return np.nonzero(~reached)[0]
        reached = more


def _final_reachable(problem, x0: np.ndarray, R: np.ndarray, tol: float) -> bool:
    """Whether some ``x0 + R c`` meets every final condition (to ``tol`` of each row's scale)."""
    from scipy.optimize import linprog

    rows, lo, hi = [], [], []
    for c in problem.final:
        s = c.scale()
        for i in range(c.G.shape[0]):
            g = c.G[i]
            slack = tol * max(s[i], np.max(np.abs(g)) * np.max(np.abs(x0)), 1e-300)
            rows.append(g @ R)
            lo.append(c.lower[i] - g @ x0 - slack)
            hi.append(c.upper[i] - g @ x0 + slack)
    if not rows:
        return True
    G = np.array(rows)
    lo, hi = np.array(lo), np.array(hi)
    if R.shape[1] == 0:
        return bool(np.all(lo <= 0) and np.all(hi >= 0))
    A_ub = np.vstack([G[np.isfinite(hi)], -G[np.isfinite(lo)]])
    b_ub = np.concatenate([hi[np.isfinite(hi)], -lo[np.isfinite(lo)]])
    res = linprog(np.zeros(R.shape[1]), A_ub=A_ub, b_ub=b_ub,
                  bounds=[(None, None)] * R.shape[1], method="highs")
    return res.status != 2  # 2: infeasible


def _unreachable(problem):
    """``(Q, x0, model)`` when some coordinates ``Q x`` provably never move, else ``None``."""
    dyn = problem.dynamics
    x0 = problem.fixed_initial_state()
    if x0 is None:
        return None
    n = dyn.n_states
    scale = max(float(np.max(np.abs(x0))), 1.0)
    if dyn.linear is not None:
        A, B = dyn.linear
        R = reachable_subspace(A, B)
        if R.shape[1] >= n:
            return None
        Q = scipy.linalg.null_space(R.T).T
        if np.max(np.abs(Q @ A @ x0)) > 1e-12 * max(np.linalg.norm(A, 2), 1e-300) * scale:
            return None  # the unreachable part drifts: where it ends depends on t_f
        return Q, x0, R, "the reachable subspace of the linear model"
    S = _structural_unreachable(dyn)
    if S.size == 0:
        return None
    f0 = dyn.rhs(x0, np.zeros(dyn.n_controls))[S]
    if np.max(np.abs(f0)) > 1e-12 * scale:
        return None
    E = np.eye(n)
    return E[S], x0, E[:, np.setdiff1d(np.arange(n), S)], \
        "the states the controls drive through the model's Jacobian (at every state)"


def check_reachable(problem) -> None:
    """Raise :class:`InfeasibleError` (status ``uncontrollable``) for an unreachable target.

    The message is one line naming the coordinates the controls cannot move and, when the
    final state is fixed, those the target would need to change (module docstring).
    """
    found = _unreachable(problem)
    if found is None:
        return
    Q, x0, R, where = found
    if _final_reachable(problem, x0, R, 1e-9):
        return
    names = problem.dynamics.state_names
    Qr = _rref(Q)
    stuck = ", ".join(_combination(q, names) for q in Qr)
    xf = problem.fixed_final_state()
    if xf is not None:
        dz = Qr @ (xf - x0)
        moved = [f"{_combination(q, names)} by {v:.6g}" for q, v in zip(Qr, dz)
                 if abs(v) > 1e-9 * max(1.0, np.max(np.abs(xf - x0)))]
        need = "change " + ", ".join(moved)
    else:
        need = "move them"
    raise InfeasibleError(
        f"problem '{problem.name}': the target is outside {where}: the controls cannot "
        f"move {stuck}, and the final conditions need to {need}",
        status="uncontrollable",
        advice="actuate these coordinates or free them in the final conditions")


# ---------------------------------------------------------------------- energy bound


def _linear_model(problem):
    """``(A, Bt, d, x0, xf, m_eff, exact)`` of the module docstring, or ``None``.

    Linear dynamics as they are; nonlinear ones linearized at ``(x0, c)`` (``exact``
    false: the result is then a guess, never a bound).
    """
    lo, hi = problem.control_lower, problem.control_upper
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return None
    c = 0.5 * (lo + hi)
    Rw = 0.5 * (hi - lo)
    x0f = problem.fixed_initial_state()
    xff = problem.fixed_final_state()
    exact = x0f is not None and xff is not None
    x0 = x0f if x0f is not None else problem.endpoint_guess("initial")
    xf = xff if xff is not None else problem.endpoint_guess("final")
    dyn = problem.dynamics
    if dyn.linear is not None:
        A, B = dyn.linear
        d = A @ x0 + B @ c
    else:
        import casadi as ca

        exact = False
        x = ca.SX.sym("x", dyn.n_states)
        u = ca.SX.sym("u", dyn.n_controls)
        xdot = dyn.casadi_function()(x, u)
        jac = ca.Function("linearization", [x, u], [ca.jacobian(xdot, x), ca.jacobian(xdot, u), xdot])
        A, B, d = (np.asarray(v, float) for v in jac(x0, c))
        d = d.ravel()
    keep = Rw > 0
    if not np.any(keep):
        return None
    return A, B[:, keep] * Rw[keep], d, x0, xf, int(np.sum(keep)), exact


def _gramian_and_drift(A, Bt, d, T):
    """``W(T)``, ``e^{A^T s}``-ready blocks and the drift ``int_0^T e^{As} ds d``."""
    n = A.shape[0]
    Z = np.block([[-A, Bt @ Bt.T], [np.zeros((n, n)), A.T]]) * T
    F = scipy.linalg.expm(Z)
    eAT = F[n:, n:].T
    W = eAT @ F[:n, n:]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n] = A * T
    aug[:n, n] = d * T
    drift = scipy.linalg.expm(aug)[:n, n]
    return 0.5 * (W + W.T), eAT, drift


def _energy(W, r, *, with_condition: bool = False):
    """:math:`r^T W^{-1} r` on the range of ``W`` (``inf`` if ``r`` leaves it); with
    ``with_condition`` also the condition number of the diagonally scaled ``W`` on the
    directions used."""
    D = np.sqrt(np.maximum(np.diag(W), 0.0))
    D = np.where(D > 0, D, 1.0)
    Ws = W / np.outer(D, D)
    rs = r / D
    lam, V = np.linalg.eigh(Ws)
    big = lam > 1e-13 * max(float(np.max(lam)), 1e-300)
    coef = V.T @ rs
    if np.linalg.norm(coef[~big]) > 1e-8 * max(np.linalg.norm(rs), 1e-300):
        E = np.inf
    else:
        E = float(np.sum(coef[big] ** 2 / lam[big]))
    if with_condition:
        return E, float(np.max(lam) / np.min(lam[big]))
    return E


def _crossing(model) -> float | None:
    """The ``T`` with ``E(T) = m T`` (bracketed from ``T = 1`` by doubling or halving)."""
    A, Bt, d, x0, xf, m, _ = model
    target = xf - x0
    if not np.any(target) and not np.any(d):
        return None

    def excess(T):
        W, _, drift = _gramian_and_drift(A, Bt, d, T)
        return _energy(W, target - drift) - m * T

    with np.errstate(all="ignore"):
        lo = hi = 1.0
        if excess(1.0) > 0:
            for _ in range(80):
                hi *= 2.0
                if excess(hi) <= 0:
                    break
            else:
                return None
            lo = hi / 2
        else:
            for _ in range(80):
                lo /= 2.0
                if excess(lo) > 0:
                    break
            else:
                return None
            hi = lo * 2
        while hi / lo > 1 + 1e-9:
            mid = np.sqrt(lo * hi)
            lo, hi = (mid, hi) if excess(mid) > 0 else (lo, mid)
    return float(lo)


def time_lower_bound(problem) -> float | None:
    r"""A proven lower bound :math:`T^* \le t_f^{min}` (module docstring), or ``None``.

    Needs linear dynamics, finite control bounds, fixed initial and final states and an
    initial state at equilibrium under the centre control (``d = 0``).
    """
    model = _linear_model(problem)
    if model is None or not model[6]:
        return None
    A, Bt, d, x0, xf, m, _ = model
    if np.max(np.abs(d)) > 1e-12 * max(np.linalg.norm(A, 2) * np.max(np.abs(x0)), 1e-300):
        return None
    T = _crossing(model)
    if T is None:
        return None
    # claim it only where the numbers hold: just below the crossing the energy must be
    # finite, above m T, and computed from a well-conditioned Gramian
    W, _, _ = _gramian_and_drift(A, Bt, d, T)
    E, cond = _energy(W, xf - x0, with_condition=True)
    if not (np.isfinite(E) and E >= m * T * (1 - 1e-6) and cond < 1e10):
        return None
    return T


def time_estimate(problem) -> float | None:
    """The minimum-energy crossing as an estimate of the minimum time (or ``None``)."""
    model = _linear_model(problem)
    return None if model is None else _crossing(model)


def _trajectory(model, T: float, points: int = 41) -> np.ndarray | None:
    r"""States ``(n, points)`` of the minimum-energy transfer in ``T``:
    :math:`\delta(t) = \Gamma_d(t) + W(t) e^{A^T (T - t)} \eta`, :math:`W(T)\eta = r`
    (``None`` when the target is not reachable in ``T`` on this model)."""
    A, Bt, d, x0, xf, _, _ = model
    W_T, _, drift_T = _gramian_and_drift(A, Bt, d, T)
    r = xf - x0 - drift_T
    if not np.isfinite(_energy(W_T, r)):
        return None
    D = np.sqrt(np.maximum(np.diag(W_T), 0.0))
    D = np.where(D > 0, D, 1.0)
    eta = np.linalg.lstsq(W_T / np.outer(D, D), r / D, rcond=1e-12)[0] / D
    out = []
    for t in np.linspace(0.0, T, points):
        W_t, _, drift_t = _gramian_and_drift(A, Bt, d, t)
        out.append(x0 + drift_t + W_t @ (scipy.linalg.expm(A.T * (T - t)) @ eta))
    return np.array(out).T


#: magnitudes within this factor of 1 are left unscaled (IPOPT's defaults suit them)
UNSCALED_RANGE = 100.0


def _snap(s: np.ndarray) -> np.ndarray:
    """1 within :data:`UNSCALED_RANGE` of 1, else the nearest power of two (exact in
    floating point, so scaling adds no rounding)."""
    s = np.asarray(s, float)
    p2 = 2.0 ** np.round(np.log2(s))
    return np.where((s >= 1 / UNSCALED_RANGE) & (s <= UNSCALED_RANGE), 1.0, p2)


def problem_scaling(problem, t_scale: float):
    """:class:`~flexdyn.slew.nlp.Scaling` from the problem: time ``t_scale``, controls
    their bound, states the peaks of the minimum-energy transfer in ``t_scale`` (and
    of the endpoints), each at least 1e-3 of the largest (1 if all vanish); each
    magnitude within a factor :data:`UNSCALED_RANGE` of 1 is left at 1 and the others
    are rounded to a power of two (so problems of ordinary magnitudes are solved
    exactly as without scaling, and badly scaled ones as their nondimensional form,
    within a factor of 2)."""
    from flexdyn.slew.nlp import Scaling

    lo, hi = problem.control_lower, problem.control_upper
    su = np.maximum(np.where(np.isfinite(lo), np.abs(lo), 0.0),
                    np.where(np.isfinite(hi), np.abs(hi), 0.0))
    su = np.where(su > 0, su, 1.0)
    n = problem.n_states
    peak = np.maximum(np.abs(problem.endpoint_guess("initial")),
                      np.abs(problem.endpoint_guess("final")))
    model = _linear_model(problem)
    if model is not None:
        with np.errstate(all="ignore"):
            X = _trajectory(model, t_scale)
        if X is not None and np.all(np.isfinite(X)):
            peak = np.maximum(peak, np.max(np.abs(X), axis=1))
    top = float(np.max(peak)) if n else 0.0
    sx = np.ones(n) if top == 0 else np.maximum(peak, 1e-3 * top)
    return Scaling(x=_snap(sx), u=_snap(su), t=float(_snap(np.array([t_scale]))[0]))
