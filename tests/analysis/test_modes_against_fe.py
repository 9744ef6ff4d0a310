"""Mode shapes of a mixed chain against an independent finite-element model
(tests/reference/fe.py: Hermite cubic beams, consistent mass; its eigenvectors converge
at O(h^4)). Both are mass-normalized, so the station deflections must agree up to sign.

Bug caught: a wrong shape that still satisfies the boundary conditions and its own
Rayleigh quotient (the test of the same name in test_frf_and_modes.py checks only those),
e.g. a mis-scaled normalization or a shape from the wrong branch of a hinge or a pin.
"""

import numpy as np
import scipy.linalg as sl

from flexdyn.analysis import mode_shapes
from flexdyn.model import Beam, Chain, Hinge, Pin, PointMass, RigidBody, Support
from tests.reference import fe


def _arm():
    return Chain([Beam(length=0.4, EI=3.0, mass_per_length=1.2),
                  PointMass(mass=0.5, inertia=0.01), Hinge(k_rot=30.0),
                  Beam(length=0.3, EI=2.0, mass_per_length=0.8), Support(),
                  Beam(length=0.3, EI=1.0, mass_per_length=0.5), Pin(),
                  Beam(length=0.2, EI=1.0, mass_per_length=0.5),
                  RigidBody(mass=0.4, inertia_cg=0.003, length=0.1, cg=0.03)],
                 left="clamped", right="free")


def _fe_station_deflections(chain, count, per_member):
    K, M, N, stations = fe.assemble(chain, per_member=per_member)
    vals, vecs = sl.eigh(N.T @ K @ N, N.T @ M @ N)      # vecs^T (N^T M N) vecs = I
    elastic = vals > 1e-3          # flexdyn numbers modes after the rigid-body ones (0)
    vals, vecs = vals[elastic], vecs[:, elastic]
    q = N @ vecs[:, :count]
    w = np.array([[(T @ q[idx, j])[0] for idx, T in stations] for j in range(count)])
    return np.sqrt(vals[:count]), w


def _flexdyn_station_deflections(shapes, n_elements):
    out = []
    for m in shapes:
        at = [0] + [int(np.flatnonzero(m.element == k)[-1]) for k in range(1, n_elements + 1)]
        out.append(m.w[at])
    return np.array(out)


def test_mass_normalized_mode_shapes_match_finite_elements():
    """The span beyond the pin swings rigidly (one rigid-body mode, which flexdyn counts
    apart and FE finds at omega ~ 0); the three lowest elastic modes are compared."""
    chain = _arm()
    shapes = mode_shapes(chain, count=3, points=5, normalize="mass")
    ours = _flexdyn_station_deflections(shapes, chain.n_elements)
    errors = []
    for per_member in (10, 20):
        omega, ref = _fe_station_deflections(chain, 3, per_member)
        np.testing.assert_allclose(omega, [m.omega for m in shapes], rtol=1e-4)
        sign = np.sign(np.sum(ours * ref, axis=1, keepdims=True))
        errors.append(np.abs(ours - sign * ref).max() / np.abs(ours).max())
    assert errors[1] < 1e-7, errors          # measured 3.2e-8 (20 per member)
    assert errors[1] < errors[0] / 8            # and shrinks as FE converges (O(h^4))
