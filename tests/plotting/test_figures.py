"""Figures carry units and stay readable (issue 15). Each test inspects the matplotlib
objects a plotting function returns; the bug caught is named in each docstring."""

import numpy as np
import pytest

from flexdyn.analysis import mode_shapes
from flexdyn.analysis.sweep import Sweep
from flexdyn.model import Angle, Beam, Chain, Circle, Material
from flexdyn.plotting import tmm as P

MAT = Material(E=2.0e11, G=8.0e10, density=7800.0)
LINK = Beam.from_section(length=1.0, section=Circle(radius=0.01), material=MAT)


def test_mode_shape_axes_carry_si_units_and_the_scaling():
    """Bug: axes labelled 'w (deflection)' with no unit and no statement of the scale."""
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free")
    fig = mode_shapes(chain, count=2, points=11).plot(quantities=("w", "psi", "M", "V"))
    labels = [a.get_ylabel() for a in fig.axes]
    assert labels == ["w, deflection [m]", "psi, slope [rad]", "M, moment [N m]",
                      "V, shear [N]"]
    assert "max |w| = 1 m" in fig.axes[0].get_title()
    assert fig.axes[-1].get_xlabel() == "x along the arm [m]"
    fig = mode_shapes(chain, count=1, points=5, normalize="mass").plot()
    assert fig.axes[0].get_ylabel() == "w, deflection [m / kg^0.5]"


def test_spatial_mode_plot_has_equal_axis_scaling():
    """Bug: a 3-D deformed arm drawn with each axis stretched to the same length, so a
    0.5 m link out of plane looked as long as a 1 m one."""
    chain = Chain([LINK, Angle(angle_deg=90.0, axis="x"), Angle(angle_deg=90.0, axis="z"),
                   Beam.from_section(length=0.5, section=Circle(radius=0.01), material=MAT)],
                  left="clamped", right="free", state="spatial")
    fig = mode_shapes(chain, count=2, points=7).plot()
    for ax in fig.axes:
        spans = [np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())]
        np.testing.assert_allclose(spans, spans[0], rtol=1e-12)
        np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0], 1.0)
        assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "z [m]"


def test_root_locus_start_marker_marks_the_first_parameter_value():
    """Bug: the open circle marked each branch's first appearance, so a root entering the
    region at the 3rd value looked like a starting point."""
    values = np.linspace(0.0, 1.0, 4)
    nan = np.nan + 0j
    loci = np.array([[-1 + 1j, -1.1 + 1j, -1.2 + 1j, -1.3 + 1j],
                     [nan, nan, -2 + 3j, -2.1 + 3j]])
    sw = Sweep(path="p", values=values, eigenvalues=tuple(loci.T), winding_numbers=(1, 1, 2, 2),
               loci=loci, region=(-5, 1, -1, 5), model_name="m")
    fig = sw.plot()
    ax = fig.axes[0]
    circles = [ln for ln in ax.lines if ln.get_marker() == "o"]
    late = [ln for ln in ax.lines if ln.get_marker() == "^"]
    assert [(c.get_xdata()[0], c.get_ydata()[0]) for c in circles] == [(-1.0, 1.0)]
    assert [(t.get_xdata()[0], t.get_ydata()[0]) for t in late] == [(-2.0, 3.0)]


def test_fft_samples_use_a_log_axis_for_many_samples():
    """Bug: 130k samples on a linear axis: the resonances crowd into the first pixels."""
    class R:          # the attributes fft_samples reads from a TimeResponse
        kind, sigma, model_name = "impulse", 1.0, "m"
        samples = (0.01 * np.arange(2 ** 17), 1.0 / (1.0 + 1j * np.arange(2 ** 17)))
    fig = P.fft_samples(R())
    assert all(a.get_xscale() == "log" for a in fig.axes)
    assert "log axis" in fig.axes[1].get_xlabel()
    R.samples = (0.01 * np.arange(1000), np.ones(1000, complex))
    assert fig.axes and P.fft_samples(R()).axes[0].get_xscale() == "linear"


def test_ten_lumped_modes_are_small_multiples():
    """Bug: ten mode shapes overlaid on one axis (the building) are unreadable."""
    from flexdyn.lumped.mck import MCKSystem
    from flexdyn.lumped.modal import modal_analysis

    n = 10
    K = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K[-1, -1] = 1.0
    modal = modal_analysis(MCKSystem(M=np.eye(n), K=K, name="building"))
    fig = modal.plot()
    visible = [a for a in fig.axes if a.get_visible()]
    assert len(visible) == 10
    # panel k shows mode k (2 sin((2k-1) pi/42), Gans Table: building), with units
    w = 2 * np.sin((2 * np.arange(1, 11) - 1) * np.pi / 42)
    for a, wk in zip(visible, w):
        assert a.get_title().startswith(f"mode {list(w).index(wk) + 1}: ω = {wk:.5g} rad/s")
    assert visible[0].get_ylabel() == "mass-normalized amplitude [m/kg^0.5]"
    few = modal_analysis(MCKSystem(M=np.eye(2), K=K[:2, :2], name="two")).plot()
    assert len(few.axes) == 1


def test_closed_loop_axes_carry_units():
    """Bug: the crane's states and the applied voltage were drawn without units."""
    from flexdyn.plotting.control import plot_closed_loop

    class Run:
        t = np.linspace(0, 1, 5)
        x = np.zeros((5, 2))
        u = np.zeros((5, 1))
        u_design = u
        x_ref = xhat = None
        state_names, input_names, title = ("y", "theta"), ("e",), "crane"
    fig = plot_closed_loop(Run(), degrees=("theta",))
    labels = [ln.get_label() for ln in fig.axes[0].lines]
    assert labels == ["y [m]", "theta [deg]"]
    assert fig.axes[1].get_ylabel() == "input [V]"


@pytest.mark.parametrize("case", ["crane-observer", "building"])
def test_case_figures_have_labelled_axes(case, tmp_path):
    """Every axis of a worked case's figures names its quantity with a unit in brackets."""
    from flexdyn.cases.gans import run_case
    from flexdyn.plotting import pyplot

    result = run_case(case)
    for name, make in result.figures.items():
        fig = make()
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                if label:
                    assert "[" in label and "]" in label, (name, label)
        pyplot().close(fig)
