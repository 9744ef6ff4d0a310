"""Modal state-space models: repeated roots, rigid-body modes anywhere, MIMO, every state kind.

References: (1) closed-form modes of a pinned-free Euler-Bernoulli beam (frequency equation
tan(beta L) = tanh(beta L), modes and their norms in closed form, the tail of the series by
the Hurwitz zeta function), written here and sharing no code with flexdyn; (2) the exact
frequency response of the transfer-matrix core (the quantity the model represents).
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq
from scipy.special import zeta

from flexdyn.analysis.frf import frequency_response
from flexdyn.analysis.modal_model import ModalModel, modal_model
from flexdyn.errors import InputError
from flexdyn.model import Beam, Chain, PointMass
from flexdyn.model.files import chain_from_dict

EI, RHOA, L = 2.0, 1.5, 1.2


def _pinned_free_reference(n_keep, n_exact=150):
    """Closed-form modes of the pinned-free beam: (omega_k, P_k = phi_k(L)^2), rigid R2,
    and the static correction sum_{k > n_keep} P_k / omega_k^2 (exact tail)."""
    roots = [brentq(lambda x: np.tan(x) - np.tanh(x), (k + 0.25) * np.pi - 0.3,
                    (k + 0.25) * np.pi + 0.1) for k in range(1, n_exact + 1)]
    bl = np.array(roots)
    b = bl / L
    sn, cs, cth = np.sin(bl), np.cos(bl), 1.0 / np.tanh(bl)
    inv_sh2 = np.exp(-2 * bl) * 4 / (1 - np.exp(-2 * bl)) ** 2       # 1 / sinh^2
    norm = RHOA * (L / 2 - np.sin(2 * bl) / (4 * b) + sn * (cth * sn - cs) / b
                   + sn ** 2 * (cth / (2 * b) - L * inv_sh2 / 2))
    P = (2 * sn) ** 2 / norm
    omega = b ** 2 * np.sqrt(EI / RHOA)
    # beyond n_exact: beta_k L = (k + 1/4) pi to exponential accuracy, P_k = 4 / (rhoA L)
    tail = 4.0 / (L * EI) * (L / np.pi) ** 4 * zeta(4, n_exact + 1.25)
    static = float(np.sum(P[n_keep:] / omega[n_keep:] ** 2) + tail)
    return omega, P, 3.0 / (RHOA * L), static


def _pinned_free():
    return Chain([Beam(length=L, EI=EI, mass_per_length=RHOA)], left="pinned", right="free")


def test_pinned_free_beam_matches_the_closed_form_modes_and_static_correction():
    """Frequencies, residues P_k, the rigid-body coefficient 3/(rhoA L) and D against the
    closed form; D is the flexibility with the rigid-body mode projected out (the old
    evaluation H(s0) - H_modal(s0) near s = 0 cancelled it away)."""
    n = 4
    omega, P, R2, static = _pinned_free_reference(n)
    mm = modal_model(_pinned_free(), inputs=["right:V"], outputs=["right:w"], modes=n)
    assert mm.rigid_body_modes == 1 and mm.state_roles[:2] == ("rigid", "rigid_rate")
    assert_allclose(np.abs(mm.eigenvalues), omega[:n], rtol=1e-13)
    assert_allclose(np.real(2j * np.abs(mm.eigenvalues) * mm.residues[:, 0, 0]), P[:n],
                    rtol=1e-10)
    s = np.array([0.37j * omega[0]])                 # the rigid block alone: R2 / s^2
    rigid = mm.C[:, :2] @ np.linalg.solve(s[0] * np.eye(2) - mm.A[:2, :2], mm.B[:2])
    assert_allclose(rigid[0, 0] * s[0] ** 2, R2, rtol=1e-11)
    assert_allclose(mm.D[0, 0], static, rtol=1e-8)


@pytest.mark.parametrize("n", [1, 3, 6])
def test_static_correction_is_the_tail_of_the_modal_series(n):
    _, _, _, static = _pinned_free_reference(n)
    mm = modal_model(_pinned_free(), inputs=["right:V"], outputs=["right:w"], modes=n)
    assert_allclose(mm.D[0, 0], static, rtol=1e-8)


def _check_frf(chain, mm, band=0.5, tol=1e-6, points=200, pointwise=False):
    """Largest error of the model on (0, band * truncation] against the exact FRF,
    relative to the largest |H| of the channel (pointwise: to |H| at each frequency)."""
    w = np.linspace(0.02, band, points) * mm.truncation
    Hm = mm.response(w)
    worst = 0.0
    for j, inp in enumerate(mm.inputs):
        for i, out in enumerate(mm.outputs):
            ex = frequency_response(chain, input=inp, output=out, omega=w).response
            if not np.any(ex):              # a channel the boundary conditions hold at zero
                assert np.max(np.abs(Hm[:, i, j])) == 0
                continue
            err = np.abs(Hm[:, i, j] - ex)
            ref = np.abs(ex) if pointwise else np.max(np.abs(ex))
            worst = max(worst, float(np.max(err / ref)))
    assert worst <= tol, worst
    return worst


def test_two_identical_spans_double_roots_take_their_residue_once():
    """pinsup: every root is double; one input and one output see each as one mode."""
    chain = chain_from_dict({"boundary": {"left": "clamped", "right": "free"}, "elements": [
        {"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}, {"type": "pin"},
        {"type": "support"}, {"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}]})
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=4)
    assert list(mm.multiplicity) == [2, 2] and mm.rigid_body_modes == 1
    assert mm.n_states == 2 + 2 * 2            # rigid block + one block per double root
    _check_frf(chain, mm, tol=2e-5)           # static correction: (w / w_next)^2 D
    # the old construction (full residue per listed mode) was 2x wrong: make sure the
    # kept part alone is right on its own (without static correction, near a resonance)
    bare = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=4,
                       static_correction=False)
    w = np.array([0.999, 1.001]) * abs(mm.eigenvalues[0])
    ex = frequency_response(chain, input="right:V", output="right:w", omega=w).response
    assert_allclose(bare.response(w)[:, 0, 0], ex, rtol=2e-3)


@pytest.mark.parametrize("modes", [2, 4])
def test_interior_rigid_body_mode_static_term_does_not_cancel(modes):
    """rb2: a stiff last link rotating about an interior support."""
    chain = chain_from_dict({"boundary": {"left": "clamped", "right": "free"}, "elements": [
        {"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}, {"type": "pin"},
        {"type": "support"},
        {"type": "beam", "length": 0.5, "section": {"shape": "tube", "outer_radius": 0.04,
                                                     "wall": 0.004},
         "material": {"E": 70.0e9, "G": 26.0e9, "density": 2700}}]})
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=modes)
    assert mm.rigid_body_modes == 1
    # the first span's modes do not move the tip: no states for them
    assert mm.n_states == 2
    assert abs(mm.D[0, 0]) < 1e-6                    # the stiff tube's own flexibility
    _check_frf(chain, mm, tol=1e-7, pointwise=True)


def test_spatial_round_tube_double_roots_mimo_rank_two():
    """Bending in two planes: each root double. One force per plane sees both modes
    (rank-2 residue, two blocks); one force sees one."""
    chain = chain_from_dict({"state": "spatial", "boundary": {"left": "clamped", "right": "free"},
                             "elements": [{"type": "beam", "length": 1.0, "section": {
                                 "shape": "tube", "outer_radius": 0.025, "wall": 0.003},
                                 "material": {"E": 70.0e9, "G": 26.0e9, "density": 2700}},
                                 {"type": "mass", "mass": 1.0, "inertia": 0.001}]})
    siso = modal_model(chain, inputs=["right:Vz"], outputs=["right:w"], modes=4)
    assert list(siso.multiplicity[:2]) == [2, 2]
    assert siso.n_states == 2 * siso.eigenvalues.size
    _check_frf(chain, siso, tol=1e-6)
    mimo = modal_model(chain, inputs=["right:Vy", "right:Vz"], outputs=["right:v", "right:w"],
                       modes=4)
    assert mimo.n_states == 4 * mimo.eigenvalues.size      # two blocks per double root
    _check_frf(chain, mimo, tol=1e-6)
    # cross-plane channels vanish
    assert np.max(np.abs(mimo.response([30.0])[0, 0, 1])) < 1e-12 * np.max(np.abs(mimo.response([30.0])))


def test_planar_frame_two_link_arm_mimo():
    from pathlib import Path

    from flexdyn.model.files import load_model

    chain = load_model(Path(__file__).parents[2] / "examples" / "two_link_arm_90.yaml")
    mm = modal_model(chain, inputs=["right:N", "right:V"], outputs=["right:u", "right:w", "2:psi"],
                     modes=6)
    assert mm.rigid_body_modes == 0
    _check_frf(chain, mm, tol=6e-5)           # measured 2.9e-5: the (w / w_next)^2 D term


@pytest.mark.parametrize("left,right,rigid,tol", [
    ("free", "free", 2, 5e-6), ("sliding", "free", 1, 1e-7),
    # a couple at a pinned end and its own rotation: residues grow like beta_k^2, the
    # static remainder converges like 1/N and its (w/w_next)^2 term stays at 1.5e-4
    ("pinned", "free", 1, 3e-4)])
def test_rigid_body_modes_at_the_ends_mimo(left, right, rigid, tol):
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0), PointMass(mass=0.3)],
                  left=left, right=right)
    mm = modal_model(chain, inputs=["right:V", "left:M"], outputs=["right:w", "left:psi", "1:w"],
                     modes=5)
    assert mm.rigid_body_modes == rigid
    assert 1 <= len(mm.states("rigid")) <= rigid
    _check_frf(chain, mm, tol=tol)


def test_damped_chain_and_python_control_boundary():
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=0.004),
                   PointMass(mass=0.2)], left="clamped", right="free")
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=4)
    assert np.all(mm.eigenvalues.real < 0)
    _check_frf(chain, mm, tol=1e-5)
    ss = mm.statespace()
    assert ss.nstates == mm.n_states and ss.input_labels == ["right:V"]
    w = np.array([3.0, 30.0])
    assert_allclose(np.array([complex(ss(1j * x)) for x in w]), mm.response(w)[:, 0, 0],
                    rtol=1e-12)
    assert_allclose(np.sort_complex(mm.poles()), np.sort_complex(np.linalg.eigvals(mm.A)),
                    rtol=1e-10)


def test_from_residues_realizes_the_partial_fractions():
    """One mode and a rigid part, undamped: C (sI - A)^-1 B + D = R2/s^2 + P/(s^2+w^2) + D."""
    w = 3.0
    P = np.array([[2.0, -1.0], [4.0, -2.0]])          # rank one
    mm = ModalModel.from_residues(roots=[1j * w], residues=[P / (2j * w)], inputs=["a", "b"],
                                  outputs=["y", "z"], rigid=(np.eye(2), np.zeros((2, 2))),
                                  D=0.1 * np.ones((2, 2)), undamped=True, rigid_body_modes=2)
    assert mm.n_states == 4 + 2
    s = np.array([0.5j, 2.0 + 1.0j])
    want = (np.eye(2)[None] / s[:, None, None] ** 2 + P[None] / (s[:, None, None] ** 2 + w * w)
            + 0.1)
    assert_allclose(mm.response(s=s), want, rtol=1e-13)
    assert mm.state_names[:4] == ("r1", "r2", "r1_dot", "r2_dot")


def test_zeros_of_an_undamped_model_in_s_squared():
    """Tip force to tip deflection of a cantilever with a tip mass: zeros are the
    clamped-pinned frequencies (anti-resonances), on the imaginary axis."""
    from flexdyn.analysis.frequencies import natural_frequencies

    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free")
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=16)
    z = mm.zeros()
    assert np.all(z.real == 0)
    pinned = natural_frequencies(Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)],
                                       left="clamped", right="pinned"), count=2).omega
    up = np.sort(z.imag[z.imag > 0])
    # the static correction keeps the error at (w_zero / w_17)^4 level
    assert_allclose(up[:2], pinned, rtol=1e-7)


def test_bad_requests():
    chain = _pinned_free()
    with pytest.raises(InputError, match="modes must be a positive integer"):
        modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=0)
    with pytest.raises(InputError, match="station"):
        modal_model(chain, inputs=["7:V"], outputs=["right:w"], modes=2)
    with pytest.raises(InputError, match="exactly one of modes and omega_max"):
        modal_model(chain, inputs=["right:V"], outputs=["right:w"])


def test_omega_max_keeps_every_mode_below():
    from flexdyn.analysis.frequencies import natural_frequencies

    chain = _pinned_free()
    f = natural_frequencies(chain, count=8).omega
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], omega_max=0.5 * (f[5] + f[6]))
    assert_allclose(np.abs(mm.eigenvalues), f[:6], rtol=1e-14)
    assert mm.next_root >= f[5]


def test_joint_input_is_the_motor_torque_with_the_loop_opened():
    """Rigid shaft: a hub inertia J_p behind a gear n with motor inertia J_m (closed form
    n / ((J_p + n^2 J_m) s^2)); with a beam: n times the couple input of the chain whose
    joint has no controller (the PD of the model file is removed, a rigid-body mode appears)."""
    Jp, Jm, n = 2.0, 0.01, 5.0
    joint = {"type": "joint", "to": "ground", "motor_inertia": Jm, "gear_ratio": n,
             "controller": {"kp": 100.0, "kd": 3.0}}
    hub = chain_from_dict({"boundary": {"left": "pinned", "right": "free"},
                           "elements": [joint, {"type": "mass", "mass": 0.0, "inertia": Jp}]})
    mm = modal_model(hub, inputs=["joint"], outputs=["joint", "2:psi"], modes=2)
    s = np.array([0.7j, 3.0 + 2.0j])
    want = n / ((Jp + n * n * Jm) * s ** 2)
    assert_allclose(mm.response(s=s)[:, :, 0], np.column_stack([want, want]), rtol=1e-12)
    beam = {"type": "beam", "length": 0.8, "EI": 3.0, "mass_per_length": 1.2}
    arm = chain_from_dict({"boundary": {"left": "pinned", "right": "free"},
                           "elements": [joint, beam]})
    opened = chain_from_dict({"boundary": {"left": "pinned", "right": "free"},
                              "elements": [dict(joint, controller={"kp": 0.0}), beam]})
    mm = modal_model(arm, inputs=["joint:0"], outputs=["right:w", "joint"], modes=3)
    assert mm.rigid_body_modes == 1
    # the same arm with its PD in the loop (a couple at the joint's station): no rigid mode
    assert modal_model(arm, inputs=["1:M"], outputs=["right:w"], modes=3,
                       region=(-40.0, 1.0, -1.0, 60.0)).rigid_body_modes == 0
    w = np.linspace(0.3, 0.5 * mm.truncation, 40)
    for i, out in enumerate(["right:w", "1:psi"]):
        ex = n * frequency_response(opened, input="1:M", output=out, omega=w).response
        assert np.max(np.abs(mm.response(w)[:, i, 0] - ex)) <= 1e-5 * np.max(np.abs(ex))


def test_elbow_joint_ports_are_equal_and_opposite_couples():
    from flexdyn.analysis.ports import input_port, output_port, transfer

    beam = {"type": "beam", "length": 0.5, "EI": 2.0, "mass_per_length": 1.0}
    chain = chain_from_dict({"boundary": {"left": "clamped", "right": "free"}, "elements": [
        beam, {"type": "joint", "to": "link", "gear_ratio": 2.0, "controller": {"kp": 50.0}},
        beam]})
    p = input_port(chain, "joint")
    assert p.terms == (("2:M", 1.0), ("1:M", -1.0)) and p.joint == 1
    q = output_port(chain, "joint:1")
    assert q.terms == (("2:psi", 1.0), ("1:psi", -1.0))
    s = np.array([2.0j, 7.0j])
    H = transfer(chain, input=p, outputs=[output_port(chain, "right:w")], s=s)[:, 0]
    ref = 2.0 * (frequency_response(chain, input="2:M", output="right:w", s=s).response
                 - frequency_response(chain, input="1:M", output="right:w", s=s).response)
    assert_allclose(H, ref, rtol=1e-14)
    with pytest.raises(InputError, match=r"elements\[0\] is not a joint"):
        input_port(chain, "joint:0")


@pytest.mark.parametrize("elements,left,modes", [
    ([{"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}, {"type": "pin"},
      {"type": "support"}, {"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}],
     "clamped", 4),                                                       # pinsup
    ([{"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}], "pinned", 4),
    ([{"type": "beam", "length": 0.5, "EI": 1.0, "mass_per_length": 1.0},
      {"type": "mass", "mass": 0.3, "inertia": 0.01}, {"type": "hinge", "k_rot": 50.0},
      {"type": "beam", "length": 0.5, "EI": 2.0, "mass_per_length": 1.0}], "clamped", 3),
])
def test_error_estimate_bounds_the_truncation_error(elements, left, modes):
    """|H - H_model| against the exact FRF below half the truncation frequency is the
    estimate |residual_s2| w^2 / (1 - (w / w_next)^2) to within 2 % (measured 0.5 %): the
    model says how accurate it is (e.g. pinsup with 4 modes: 2.6e-5 at 25 rad/s, so 1e-6
    there needs more modes)."""
    chain = chain_from_dict({"boundary": {"left": left, "right": "free"}, "elements": elements})
    mm = modal_model(chain, inputs=["right:V"], outputs=["right:w"], modes=modes)
    w = np.linspace(0.02, 0.5, 60) * mm.truncation
    ex = frequency_response(chain, input="right:V", output="right:w", omega=w).response
    err = np.abs(mm.response(w)[:, 0, 0] - ex)
    est = mm.error_estimate(w)[:, 0, 0]
    assert np.all(err <= 1.02 * est)
    big = est > 100 * mm.error_floor
    assert np.all(err[big] >= 0.9 * est[big])          # and it is not a loose bound
    assert "estimated truncation error" in mm.summary()
