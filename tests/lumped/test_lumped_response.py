"""Receptance, residues, state space: cross-method agreement (closed forms, python-control)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.errors import IllConditionedError, InputError
from flexdyn.lumped import (MCKSystem, frf, harmonic_response, modal_analysis, receptance,
                            residues, to_statespace)


def sample():
    return MCKSystem.from_chain(masses=[1, 1, 1, 1, 0.02], springs=[1, 1, 1, 1, 50],
                                dampers=[0.2, 0.2, 0.2, 0.2, 0])


def test_receptance_inverts_dynamic_stiffness():
    s = sample()
    w = np.array([0.1, 0.7, 2.0, 49.0])
    H = receptance(s, omega=w)
    Z = s.K[None] - w[:, None, None] ** 2 * s.M[None] + 1j * w[:, None, None] * s.C[None]
    assert_allclose(Z @ H, np.broadcast_to(np.eye(5), H.shape), atol=1e-9)


def test_receptance_modal_sum_for_proportional_damping():
    s = MCKSystem.from_chain(masses=[2, 1, 1], springs=[3, 2, 1])
    s = s.with_damping(0.03 * s.K)
    r = modal_analysis(s)
    w = np.linspace(0.1, 3, 9)
    ref = sum(np.outer(r.modes[:, i], r.modes[:, i])[None]
              / (r.omega[i] ** 2 - w[:, None, None] ** 2
                 + 2j * r.zeta[i] * r.omega[i] * w[:, None, None]) for i in range(3))
    assert_allclose(receptance(s, omega=w), ref, rtol=1e-10)


def test_residues_reproduce_receptance():
    s = sample()
    res = residues(s)
    w = np.array([0.3, 1.0, 1.9, 50.0])
    assert_allclose(res.evaluate(1j * w), receptance(s, omega=w), rtol=1e-8, atol=1e-12)
    assert res.eigenvalues.shape == (10,)


def test_residues_refuse_defective_rigid_body_system():
    s = MCKSystem.from_chain(masses=[1, 1], springs=[1], ends="free-free")
    with pytest.raises(IllConditionedError):
        residues(s)


def test_undamped_resonance_is_reported_not_returned():
    s = MCKSystem(M=[[1.0]], K=[[4.0]])
    with pytest.raises(IllConditionedError, match="resonance"):
        receptance(s, omega=[2.0])


def test_statespace_matches_receptance_for_all_output_kinds():
    s = sample()
    w = np.array([0.2, 1.3, 51.0])
    H = receptance(s, omega=w) @ s.B
    for kind, factor in (("displacement", 1), ("velocity", 1j * w), ("acceleration", -w**2)):
        sys = to_statespace(s, outputs=kind)
        G = np.stack([sys(1j * wk) for wk in w])
        assert_allclose(G, np.asarray(factor).reshape(-1, 1, 1) * H, rtol=1e-8, atol=1e-12)
    with pytest.raises(InputError):
        to_statespace(s, outputs="jerk")


def test_harmonic_response_satisfies_equation():
    s = MCKSystem.from_chain(masses=[1, 2], springs=[3, 1], dampers=[0.1, 0.2],
                             B=[[1], [0]])
    w = np.array([0.5, 1.5])
    Q = harmonic_response(s, omega=w, force=[2.0])
    for k, wk in enumerate(w):
        Z = s.K - wk**2 * s.M + 1j * wk * s.C
        assert_allclose(Z @ Q[k], s.B @ [2.0], atol=1e-12)
    with pytest.raises(InputError):
        harmonic_response(s, omega=w, force=[1.0, 2.0])


def test_frf_shape_and_outputs():
    s = sample()
    res = frf(s, omega=np.logspace(-1, 2, 50), outputs=[[0, 0, 0, -1, 1]])
    assert res.values.shape == (50, 1, 5)
    H = receptance(s, omega=res.omega)
    assert_allclose(res.values[:, 0, :], H[:, 4, :] - H[:, 3, :], rtol=1e-12)
