"""Benchmark of flexdyn.slew: each Table 1 / Table 2 case and the analytic peers.

Prints: case, solve time, t_f, verification error (max of relative final-condition
error and path violation), the relative change of t_f in the last interval-halving
round of the convergence check (shooting only), baseline name and value, ratio
t_f / baseline, status. The
baseline is the thesis' value (Table 1/2 as corrected in docs/sources.md), the
closed form for the analytic cases, and python-control's ``control.optimal``
(bisection on the horizon, piecewise-constant inputs) as a peer.

Run: ``.venv/bin/python bench/bench_slew.py [--quick] [--no-peer]``.
"""

from __future__ import annotations

import argparse
import os
import time

# as the CLI does: threaded BLAS on small matrices is much slower on a loaded machine
# (set before numpy loads OpenBLAS; bench/run_all.py runs other benchmarks first)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def _row(case, secs, tf, err, base_name, base, conv=float("nan"), status=""):
    ratio = tf / base if base else float("nan")
    print(f"{case:<26} {secs:8.2f} {tf:14.9f} {err:10.1e} {conv:10.1e}  {base_name:<26} "
          f"{base:10.5f} {ratio:8.5f}  {status}", flush=True)


def _ours(problem):
    from flexdyn.slew import solve

    t0 = time.perf_counter()
    sol = solve(problem)
    secs = time.perf_counter() - t0
    v = sol.verification
    sol.bench_conv = (sol.convergence or {}).get("change_rel", float("nan"))
    return sol, secs, max(v.final_error_rel, v.path_violation_rel)


def _control_optimal_min_time(A, B, x0, xf, umax, t_hi, *, N=40, tol=1e-3):
    """Bisect the horizon T; feasible if control.optimal reaches xf (|x(T)-xf| < 1e-3)."""
    import control
    import control.optimal as opt

    sys = control.ss(A, B, np.eye(A.shape[0]), 0)
    cons = [opt.input_range_constraint(sys, [-umax], [umax])]

    def feasible(T):
        t = np.linspace(0, T, N + 1)
        term = [opt.state_range_constraint(sys, xf - 1e-4, xf + 1e-4)]
        cost = opt.quadratic_cost(sys, None, 1e-6 * np.eye(1))
        res = opt.solve_ocp(sys, t, x0, cost, cons, terminal_constraints=term,
                            minimize_method="SLSQP", minimize_options={"maxiter": 200},
                            print_summary=False)
        return bool(res.success) and np.max(np.abs(res.states[:, -1] - xf)) < 1e-3

    lo, hi = 0.0, t_hi
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="analytic cases and P1, P11 only")
    ap.add_argument("--no-peer", action="store_true", help="skip control.optimal")
    args = ap.parse_args(argv)
    from flexdyn.cases.wojdakowski import TABLE1, TABLE2, problem
    from flexdyn.slew import LinearConstraint, LinearDynamics, SlewProblem, TimeSpec, mck_dynamics
    from flexdyn.slew.analytic import two_mass_bang_bang

    print(f"{'case':<26} {'solve s':>8} {'t_f':>14} {'verif err':>10} {'halving':>10}  "
          f"{'baseline':<26} {'value':>10} {'ratio':>8}  status")
    # analytic cases
    di = SlewProblem(dynamics=LinearDynamics(A=[[0, 1], [0, 0]], B=[[0], [1]]),
                     initial=(LinearConstraint("initial", np.eye(2), 0, 0),),
                     final=(LinearConstraint("final", np.eye(2), [1, 0], [1, 0]),),
                     control_lower=[-1], control_upper=[1], time=TimeSpec(guess=1.0))
    sol, secs, err = _ours(di)
    _row("double integrator", secs, sol.t_final, err, "closed form 2 sqrt(D/a)", 2.0,
         sol.bench_conv, sol.status)
    tm = mck_dynamics(M=np.eye(2), C=np.zeros((2, 2)), K=[[1, -1], [-1, 1]], B=[[1], [0]])
    tmp = SlewProblem(dynamics=tm, initial=(LinearConstraint("initial", np.eye(4), 0, 0),),
                      final=(LinearConstraint("final", np.eye(4), [1, 1, 0, 0], [1, 1, 0, 0]),),
                      control_lower=[-1], control_upper=[1], time=TimeSpec(guess=4.0))
    sol, secs, err = _ours(tmp)
    ref = two_mass_bang_bang(d=1.0).t_final
    _row("two-mass bang-bang", secs, sol.t_final, err, "switching equations", ref,
         sol.bench_conv, sol.status)
    from flexdyn.slew.analytic import two_mass_deflection_limited

    tml = tmp.with_changes(path=(LinearConstraint("x1-x2", [[1, -1, 0, 0]], -0.3, 0.3),))
    sol, secs, err = _ours(tml)
    ref_l = two_mass_deflection_limited(d=1.0, limit=0.3, guess=[0.65, 0.37, 0.73, 0.63,
                                                                 0.63, 0.73, 0.37, 0.65]).sum()
    _row("two-mass |x1-x2| <= 0.3", secs, sol.t_final, err, "junction equations", ref_l,
         sol.bench_conv, sol.status)
    _badly_scaled(args)
    if not args.no_peer:
        for name, A, B, x0, xf, th in (
                ("double integrator", np.array([[0., 1], [0, 0]]), np.array([[0.], [1]]),
                 np.zeros(2), np.array([1.0, 0]), 4.0),
                ("two-mass bang-bang", tm.A, tm.B, np.zeros(4), np.array([1.0, 1, 0, 0]), 8.0)):
            t0 = time.perf_counter()
            try:
                T = _control_optimal_min_time(A, B, x0, xf, 1.0, th)
                secs = time.perf_counter() - t0
                ours = 2.0 if name == "double integrator" else ref
                _row(f"control.optimal: {name}", secs, T, float("nan"), "flexdyn t_f", ours)
            except Exception as exc:  # noqa: BLE001 - a peer failing is reported, not fatal
                print(f"control.optimal: {name}: failed ({exc})")
    cases = ("P1", "P11") if args.quick else (
        "P1", "P2", "P3", "P4", "P4e", "P5", "P5e", "P6", "P7", "P8", "P10", "P11", "P12")
    for name in cases:
        sol, secs, err = _ours(problem(name))
        base = (TABLE1.get(name) or TABLE2.get(name) or TABLE2["P11"]).t_final
        label = "thesis" if name != "P8" else "thesis (P11, same problem)"
        _row(name, secs, sol.t_final, err, label, base, sol.bench_conv, sol.status)


def _chain3(*, m=1.0, k=1.0, d=1.0, guess=None):
    """Three-mass chain, force on mass 1, |u| <= 1, rest-to-rest move d (repro
    slew_badly_scaled.yaml is m = 1000, k = 1.6, d = 0.625: the unit chain x 25 in time)."""
    from flexdyn.slew import LinearConstraint, SlewProblem, TimeSpec, mck_dynamics

    K = k * np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]])
    dyn = mck_dynamics(M=m * np.eye(3), C=np.zeros((3, 3)), K=K, B=[[1], [0], [0]])
    xf = np.array([d, d, d, 0, 0, 0])
    return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", np.eye(6), 0, 0),),
                       final=(LinearConstraint("final", np.eye(6), xf, xf),),
                       control_lower=[-1], control_upper=[1], time=TimeSpec(guess=guess))


def _badly_scaled(args):
    """The badly scaled chain without a guess, beside the unit chain x 25 (the reference)
    and, unless --quick, the previous defaults (guess 10 s, no scaling) as the peer."""
    from flexdyn.slew import Collocation, solve

    unit = solve(_chain3())
    ref = 25.0 * unit.t_final
    runs = [("badly scaled, no guess", _chain3(m=1000, k=1.6, d=0.625), None),
            ("badly scaled, guess 160", _chain3(m=1000, k=1.6, d=0.625, guess=160.0), None)]
    if not args.quick:
        runs.append(("badly scaled, old defaults", _chain3(m=1000, k=1.6, d=0.625, guess=10.0),
                     Collocation(scale=False)))
    for label, prob, method in runs:
        t0 = time.perf_counter()
        sol = solve(prob, method=method)
        secs = time.perf_counter() - t0
        v = sol.verification
        _row(label, secs, sol.t_final, max(v.final_error_rel, v.path_violation_rel),
             "25 x unit chain", ref, (sol.convergence or {}).get("change_rel", float("nan")),
             sol.status)


if __name__ == "__main__":
    main()
