"""The shared NLP pieces: CasADi warnings are captured, scaling leaves the answer alone."""

import numpy as np

from flexdyn.slew.nlp import ConstraintStack, Scaling, run_ipopt, solver_options


def test_casadi_warning_is_captured_not_printed(capfd):
    # three consistent equalities on two unknowns: CasADi warns "NLP is overconstrained"
    # on stderr (seen between the progress lines of `flexdyn slew-study`)
    import casadi as ca

    w = ca.MX.sym("w", 2)
    stack = ConstraintStack()
    stack.add("x", w[0] - 1, 0.0, 0.0, "final")
    stack.add("y", w[1] - 2, 0.0, 0.0, "final")
    stack.add("x + y", w[0] + w[1] - 3, 0.0, 0.0, "final")
    opts = solver_options(tol=1e-10, max_iter=50, verbose=False, ipopt_options=None)
    out = run_ipopt("t", w=w, J=w[0] ** 2 + w[1] ** 2, stack=stack, x0=np.zeros(2),
                    lbx=np.full(2, -np.inf), ubx=np.full(2, np.inf), opts=opts,
                    scaling=Scaling(x=[1.0], u=[1.0], t=1.0), n_points=2, N=0, n_phases=0)
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""
    assert out.warnings == ("NLP is overconstrained: There are 3 equality constraints but "
                            "only 2 variables.",)
    assert out.status == "Not_Enough_Degrees_Of_Freedom" and not out.success
