"""Short members and short parallel elements by their transfer matrices less the rigid link.

Reference: :mod:`tests.reference.mp_chain` (50-digit mpmath, its own field matrices --
Krylov functions for Euler-Bernoulli members, ``expm`` for Timoshenko members -- and its
own parallel condensation through the branches' two-port stiffness), sharing no code with
:mod:`flexdyn.tmm.uniform` or :mod:`flexdyn.tmm.short_parallel`. Asserted: every entry's
true value inside the computed one's error bound, and the entries' relative accuracy
(which the stiffness form loses for short members: ``EI/h^3`` against the inertia).
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from flexdyn.model import Beam, Chain, GroundSpring, Hinge, Parallel, PointMass, TimoshenkoBeam
from flexdyn.tmm.kinds import kind_of
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.ops import Composite
from flexdyn.tmm.short_parallel import parallel_transfer
from flexdyn.tmm.uniform import short_excess
from tests.reference import mp_chain

P = [0, 1, 3, 2]          # [w, psi, V, M] <-> the reference's [w, psi, M, V]


def _link(h):
    """The reference's rigid link in [w, psi, M, V]: w_b = w_a + h psi_a, M_b = M_a - h V_a."""
    L = mp.eye(4)
    L[0, 1] = h
    L[2, 3] = -h
    return L


def _inside(X, E, ref, rtol, k):
    """Every entry of ``X`` within its bound ``E`` of the reference ``ref(i, j)`` and to
    ``rtol`` relative."""
    for i in range(X.shape[0]):
        for j in range(X.shape[1]):
            r = ref(i, j)
            err = abs(mp.mpf(float(X[i, j])) - r)
            assert err <= E[i, j], (k, i, j, float(err), E[i, j])
            assert err <= rtol * abs(r) + 1e-300, (k, i, j, float(err / abs(r)))


@pytest.mark.parametrize("timoshenko", [False, True])
@pytest.mark.parametrize("h", [0.3, 1e-3, 1e-5])
def test_a_short_members_transfer_less_the_rigid_link_keeps_its_relative_accuracy(h, timoshenko):
    """``T - L(h)`` at three frequencies (phase 0.04 to 0.6): every entry within its bound
    of the reference's and to 1e-14 relative -- the entries near 1 and near ``h`` of ``T``
    cancel against the link in the reference's 50 digits, not in flexdyn's doubles."""
    mp.mp.dps = 50
    EI, rhoA = 1.3, 2.0
    kGA, rhoI = (30.0 * EI / h**2, 1e-3 * h**2) if timoshenko else (np.inf, 0.0)
    omega = np.array([1e-3, 0.05, 0.25]) / h**2
    lap = Laplace.from_omega(omega)
    D, E = short_excess(EI=EI, kGA=kGA, mass_term=rhoA * lap.s2, rhoI_s2=rhoI * lap.s2,
                        length=h, bound=True)
    for k, w in enumerate(omega):
        w2 = mp.mpf(float(w)) ** 2
        T = (mp_chain._timo(h, EI, kGA, rhoA, rhoI, w2) if timoshenko else
             mp_chain._eb(h, EI, rhoA, w2)) - _link(mp.mpf(h))
        _inside(D[k], E[k], lambda i, j: T[P[i], P[j]], 1e-14, k)


def _parallel(h):
    b = lambda L: (Beam(length=L, EI=1.0, mass_per_length=1.0),  # noqa: E731
                   ("beam", L, 1.0, 1.0))
    t = (TimoshenkoBeam(length=0.4 * h, EI=1.2, kGA=3.0 / h**2, mass_per_length=0.9,
                        rotary_inertia_per_length=0.003),
         ("timo", 0.4 * h, 1.2, 3.0 / h**2, 0.9, 0.003))
    br1 = [b(h / 3), (PointMass(mass=0.3 * h, inertia=0.01 * h**3), ("mass", 0.3 * h, 0.01 * h**3)),
           b(2 * h / 3)]
    br2 = [(Hinge(k_rot=40.0), ("hinge", 40.0)), t,
           (GroundSpring(k=5.0, k_rot=0.0), ("spring", 5.0, 0.0)), b(0.6 * h)]
    par = Parallel(branches=[[e for e, _ in br1], [e for e, _ in br2]])
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0), par], left="clamped",
                  right="free")
    comp = next(op for op in chain.program.ops if type(op) is Composite)
    return comp, kind_of(chain.program.kind), [[r for _, r in br1], [r for _, r in br2]]


@pytest.mark.parametrize("h", [0.3, 1e-3, 1e-5])
def test_a_short_parallel_elements_transfer_matrix_against_the_reference(h):
    """Two branches (beams and a point mass; a hinge, a Timoshenko member, a ground
    spring and a beam) of length ``h``: the transfer matrix from the factored branches
    against the reference's (the branches' two-port stiffnesses summed and turned back
    into a transfer matrix, in 50 digits): every entry inside its bound, to 1e-13
    relative; ``D_aa`` (the pivot the count takes) likewise against the reference's sum
    of the branches' ``D_aa``; the clamped-clamped count zero (no branch mode this low)."""
    mp.mp.dps = 50
    comp, kind, ref_branches = _parallel(h)
    omega = np.array([0.5, 7.0, 20.0]) * (0.3 / h if h < 0.3 else 1.0)
    lap = Laplace.from_omega(omega)
    T, ET, Daa, EDaa, J0, ok, _ = parallel_transfer(comp, lap, kind, bound=True)
    assert np.all(J0 == 0) and np.all(ok)
    for k, w in enumerate(omega):
        w2 = mp.mpf(float(w)) ** 2
        R = mp_chain._parallel(ref_branches, w2)
        Dref = mp.matrix(2, 2)
        for br in ref_branches:
            Tb = mp.eye(4)
            for item in br:
                Tb = mp_chain._transfer(item, w2)[0] * Tb
            Dref += mp_chain._stiffness(Tb)[0:2, 0:2]
        _inside(T[k], ET[k], lambda i, j: R[P[i], P[j]], 1e-13, k)
        _inside(Daa[k], EDaa[k], lambda i, j: Dref[i, j], 1e-13, k)
