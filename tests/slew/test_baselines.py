"""Input shaping and computed-torque baselines."""

import numpy as np
import pytest

from flexdyn.slew import LinearDynamics
from flexdyn.slew.baselines import input_shaping_3dof, shaper
from flexdyn.slew.verify import propagate


@pytest.mark.parametrize("kind", ["ZV", "ZVD", "EI"])
def test_shaper_amplitudes_sum_to_one(kind):
    A, t = shaper(kind, omega=2.0, zeta=0.1)
    assert abs(A.sum() - 1) < 1e-12 and t[0] == 0


@pytest.mark.parametrize("kind", ["ZV", "ZVD"])
def test_shaped_step_leaves_no_residual_vibration(kind):
    # damped oscillator x'' + 2 z w x' + w^2 x = w^2 u; shaped unit step -> x(t) -> 1 exactly
    w, z = 1.3, 0.2
    dyn = LinearDynamics(A=[[0, 1], [-w * w, -2 * z * w]], B=[[0], [w * w]])
    A, ts = shaper(kind, omega=w, zeta=z)
    nodes = np.concatenate([ts, [ts[-1] + 30.0]])
    U = np.cumsum(A)[None, :]
    t, X = propagate(dyn, x0=[0, 0], t_nodes=nodes, U=U, substeps=200)
    after = t >= ts[-1]
    assert np.max(np.abs(X[0, after] - 1)) < 1e-12


def test_input_shaping_3dof_reaches_target_without_spillover():
    from flexdyn.cases.wojdakowski import slew_model, three_dof_modes

    mm, _ = three_dof_modes()
    r = input_shaping_3dof(dynamics=slew_model(modal=False), omega=mm.omega, zeta=mm.zeta,
                           kind="ZV")
    assert r.final_error < 1e-9
    assert r.spillover < 1e-9 and r.peak_torque <= 1.5
