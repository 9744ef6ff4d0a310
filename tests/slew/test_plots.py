"""Slew figures: rate-bounded controls and their rates both plotted, units on every axis."""

import numpy as np

from flexdyn.slew import solve
from flexdyn.slew.spec import problem_from_dict


def test_rate_bounded_figure_plots_controls_and_rates_with_units():
    data = {"dynamics": {"type": "mck", "M": [[1, 0], [0, 1]], "C": [[0, 0], [0, 0]],
                         "K": [[1, -1], [-1, 1]], "B": [[1], [0]]},
            "initial": {"x": [0, 0], "v": [0, 0]}, "final": {"x": [1, 1], "v": [0, 0]},
            "controls": {"lower": [-1], "upper": [1], "rate_lower": [-2], "rate_upper": [2],
                         "final": [0]}}
    p, m = problem_from_dict(data)
    sol = solve(p, method=m)
    fig = sol.plot()
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["states [m]", "states [m/s]", "controls [N]", "control rates [N/s]",
                      "deflection [m]"]
    assert fig.axes[-1].get_xlabel() == "t [s]"
    controls, rates = fig.axes[2], fig.axes[3]
    (u_line,), (r_line,) = controls.get_lines(), rates.get_lines()
    assert u_line.get_label() == "u1" and r_line.get_label() == "du1/dt"
    t = u_line.get_xdata()
    np.testing.assert_allclose(u_line.get_ydata(), sol.control(np.minimum(
        t, sol.t_final * (1 - 1e-12)))[0], atol=1e-12)
    # the control is continuous, within +-1; its rate is the bang-bang +-2 (and 0)
    assert np.max(np.abs(np.diff(u_line.get_ydata()))) < 0.05
    assert np.max(np.abs(r_line.get_ydata())) <= 2 + 1e-9
    assert np.max(np.abs(r_line.get_ydata())) > 1.99


def test_baseline_figure_has_units():
    from flexdyn.cases.wojdakowski import slew_model, three_dof_modes
    from flexdyn.plotting.slew import plot_baseline
    from flexdyn.slew.baselines import input_shaping_3dof

    dyn = slew_model(modal=False)
    mm, _ = three_dof_modes()
    fig = plot_baseline(input_shaping_3dof(dynamics=dyn, omega=mm.omega, zeta=mm.zeta,
                                           kind="ZV"), dynamics=dyn)
    assert [ax.get_ylabel() for ax in fig.axes] == ["controls [N]", "deflection [m]"]
    assert fig.axes[-1].get_xlabel() == "t [s]"
