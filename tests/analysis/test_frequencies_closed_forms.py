"""Natural frequencies against closed forms (roots found here with mpmath at 40 digits).

Uniform Euler-Bernoulli beam, EI = rhoA = L = 1 so that omega = lambda^2:
cantilever cos(l)cosh(l) = -1; clamped-clamped and free-free cos(l)cosh(l) = 1;
pinned-pinned and sliding-sliding l = n pi. Timoshenko pinned-pinned: both spectra of
det([[kGA k^2 - rhoA w^2, -kGA k], [-kGA k, EI k^2 + kGA - rhoI w^2]]) = 0, k = n pi/L,
including n = 0 (w = 0, psi uniform: the shear mode at the cut-off sqrt(kGA/rhoI)).
Cantilever with tip mass M and rotary inertia J: determinant of the four boundary
conditions w(0) = w'(0) = 0, EI w''(L) = J w^2 w'(L), EI w'''(L) = -M w^2 w(L).
"""

import mpmath as mp
import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.model import Beam, Chain, PointMass, TimoshenkoBeam

mp.mp.dps = 40


def unit_beam(left, right, n_pieces=1):
    return Chain([Beam(length=1.0 / n_pieces, EI=1.0, mass_per_length=1.0)] * n_pieces,
                 left=left, right=right)


def roots_coscosh(sign, n, offset):
    out = []
    for k in range(1, n + 1):
        guess = (2 * k + offset) * mp.pi / 2
        out.append(float(mp.findroot(lambda x: mp.cos(x) - sign / mp.cosh(x), guess)))
    return np.array(out)


def test_cantilever_100_modes():
    """The acceptance case: sqrt(omega) = 1.875104068711961, 4.694091132974175, ..."""
    res = natural_frequencies(unit_beam("clamped", "free"), count=100)
    lam = np.sqrt(res.omega)
    ref = roots_coscosh(-1, 100, -1)
    assert_allclose(lam[:3], [1.875104068711961, 4.694091132974175, 7.854757438237613],
                    rtol=1e-14)
    assert_allclose(lam, ref, rtol=1e-12)
    assert res.rigid_body_modes == 0
    # asymptote (2n - 1) pi / 2
    n = np.arange(1, 101)
    assert abs(lam[-1] / ((2 * n[-1] - 1) * np.pi / 2) - 1) < 1e-15 * 100


@pytest.mark.parametrize("left,right,rigid", [("clamped", "clamped", 0), ("free", "free", 2)])
def test_cos_cosh_equal_one(left, right, rigid):
    res = natural_frequencies(unit_beam(left, right), count=60)
    assert res.rigid_body_modes == rigid
    assert_allclose(np.sqrt(res.omega), roots_coscosh(+1, 60, 1), rtol=1e-12)


@pytest.mark.parametrize("left,right,rigid", [("pinned", "pinned", 0), ("sliding", "sliding", 1)])
def test_n_pi(left, right, rigid):
    res = natural_frequencies(unit_beam(left, right, n_pieces=3), count=80)
    assert res.rigid_body_modes == rigid
    assert_allclose(np.sqrt(res.omega), np.pi * np.arange(1, 81), rtol=1e-12)


def test_timoshenko_pinned_pinned_both_spectra():
    EI, kGA, rhoA, rhoI, L = 1.0, 40.0, 1.0, 0.02, 1.0
    chain = Chain([TimoshenkoBeam(length=L, EI=EI, kGA=kGA, mass_per_length=rhoA,
                                  rotary_inertia_per_length=rhoI)], left="pinned", right="pinned")
    wmax = 400.0
    ref = [np.sqrt(kGA / rhoI)]            # n = 0: psi uniform, w = 0
    for n in range(1, 200):
        k = n * np.pi / L
        # (kGA k^2 - rhoA x)(EI k^2 + kGA - rhoI x) - (kGA k)^2 = 0,  x = omega^2
        a = rhoA * rhoI
        b = -(rhoA * (EI * k**2 + kGA) + rhoI * kGA * k**2)
        c = kGA * k**2 * (EI * k**2 + kGA) - (kGA * k) ** 2
        disc = np.sqrt(b * b - 4 * a * c)
        for x in ((-b - disc) / (2 * a), (-b + disc) / (2 * a)):
            if np.sqrt(x) < wmax:
                ref.append(np.sqrt(x))
    ref = np.sort(ref)
    res = natural_frequencies(chain, omega_max=wmax)
    assert res.omega.size == ref.size          # none missed, none spurious (second spectrum too)
    assert_allclose(res.omega, ref, rtol=1e-11)


def _tip_mass_determinant(M, J, lam):
    """4x4 boundary determinant for w = a cosh + b sinh + c cos + d sin (EI = rhoA = L = 1)."""
    x = lam
    w2 = lam**4
    C, S, c, s = mp.cosh(x), mp.sinh(x), mp.cos(x), mp.sin(x)
    # rows: w(0), w'(0), EI w''(L) - J w2 w'(L), EI w'''(L) + M w2 w(L); columns a, b, c, d
    w = [C, S, c, s]
    d1 = [lam * S, lam * C, -lam * s, lam * c]
    d2 = [lam**2 * C, lam**2 * S, -lam**2 * c, -lam**2 * s]
    d3 = [lam**3 * S, lam**3 * C, lam**3 * s, -lam**3 * c]
    A = mp.matrix([[1, 0, 1, 0], [0, lam, 0, lam],
                   [d2[i] - J * w2 * d1[i] for i in range(4)],
                   [d3[i] + M * w2 * w[i] for i in range(4)]])
    return mp.det(A)


@pytest.mark.parametrize("M,J", [(0.5, 0.0), (0.0, 0.05), (2.0, 0.1)])
def test_cantilever_with_tip_mass_and_inertia(M, J):
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0), PointMass(mass=M, inertia=J)]
                  if M > 0 else
                  [Beam(length=1.0, EI=1.0, mass_per_length=1.0), PointMass(mass=0.0, inertia=J)],
                  left="clamped", right="free")
    res = natural_frequencies(chain, count=12)
    for lam in np.sqrt(res.omega):
        ref = mp.findroot(lambda x: _tip_mass_determinant(M, J, x), mp.mpf(lam))
        assert abs(float(ref) / lam - 1) < 1e-12
    # nothing missed: the determinant changes sign exactly once between consecutive roots
    lam = np.sqrt(res.omega)
    grid = np.concatenate([[0.3 * lam[0]], 0.5 * (lam[1:] + lam[:-1])])
    signs = [mp.sign(_tip_mass_determinant(M, J, mp.mpf(x))) for x in grid]
    assert all(signs[i] != signs[i + 1] for i in range(len(signs) - 1))


def test_result_reports_its_certificate():
    """The enclosures contain the closed-form values (40-digit roots of cos cosh = -1) and
    are honest rounding-error bounds: wider than the few ulps of the old bisection, but far
    below any engineering tolerance. JSON carries them as ``lower``/``upper``."""
    res = natural_frequencies(unit_beam("clamped", "free"), count=5)
    d = res.to_dict()
    assert set(d) >= {"omega", "hz", "lower", "upper", "rigid_body_modes", "certificate"}
    ref = roots_coscosh(-1, 5, -1) ** 2
    assert np.all(res.lower <= ref) and np.all(ref <= res.upper)
    assert np.all(res.lower <= res.omega) and np.all(res.omega <= res.upper)
    assert res.max_relative_uncertainty < 1e-10
    assert_allclose(res.omega, ref, rtol=1e-14)
    assert_allclose(d["hz"], np.array(d["omega"]) / (2 * np.pi))


def test_timoshenko_low_modes_do_not_depend_on_how_many_are_asked():
    """A bisection batch spans many octaves; the doubling count follows each value's own
    frequency, so mode 1 is the same whether 5 or 60 modes are requested. Reference: the
    exact transfer matrix exp(A L) in 40-digit mpmath, pinned-free frequency determinant."""
    EI, kGA, rhoA, rhoI = 0.1666667, 6375.0, 0.78, 6.5e-6
    chain = Chain([TimoshenkoBeam(length=1.0, EI=EI, kGA=kGA, mass_per_length=rhoA,
                                  rotary_inertia_per_length=rhoI)], left="pinned", right="free")
    a = natural_frequencies(chain, count=5).omega[0]
    b = natural_frequencies(chain, count=60).omega[0]

    def det(w):
        A = mp.matrix(4, 4)
        A[0, 1], A[0, 3], A[1, 2] = 1, 1 / mp.mpf(kGA), 1 / mp.mpf(EI)
        A[2, 1], A[2, 3], A[3, 0] = -mp.mpf(rhoI) * w**2, -1, -mp.mpf(rhoA) * w**2
        T = mp.expm(A)
        return T[2, 1] * T[3, 3] - T[2, 3] * T[3, 1]     # pinned-free: M(L) = V(L) = 0
    ref = float(mp.findroot(det, mp.mpf(a)))
    assert abs(a / ref - 1) < 1e-13 and abs(b / ref - 1) < 1e-13


def test_a_chain_of_point_elements_only():
    """No members (zero length): a pinned hub inertia J behind a motor (inertia Jm, gear n,
    no controller) rotates freely -- one rigid-body mode, by hand -- and has no other
    mode; with a spring k to ground it has one, omega^2 = k / (J + n^2 Jm)."""
    from flexdyn.errors import InputError
    from flexdyn.model import Controller, GroundSpring, Joint, PointMass

    J, Jm, n = 2.0, 0.01, 5.0
    motor = Joint(controller=Controller.pid(kp=0.0), to="ground", motor_inertia=Jm,
                  gear_ratio=n)
    hub = Chain([motor, PointMass(mass=0.0, inertia=J)], left="pinned", right="free")
    assert hub.rigid_body_modes() == 1
    with pytest.raises(InputError, match="the model has 0 natural frequencies \\(point "
                                         "elements only\\), fewer than the 1 asked for"):
        natural_frequencies(hub, count=1)
    k = 30.0
    sprung = Chain([motor, GroundSpring(k=0.0, k_rot=k), PointMass(mass=0.0, inertia=J)],
                   left="pinned", right="free")
    f = natural_frequencies(sprung, count=1)
    assert sprung.rigid_body_modes() == 0
    assert abs(f.omega[0] / np.sqrt(k / (J + n * n * Jm)) - 1) < 1e-13
