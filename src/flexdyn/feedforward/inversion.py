"""Discrete peers of the steering-along-zeros feed-forward: stable inversion and ZPETC.

Both act on ``G_d(z) = K N^u(z) N^s(z)/D(z)`` (monic factors) and a reference
sequence ``y*`` that is at rest before and after its grid.

* **Discrete stable inversion** (the bounded, non-causal inverse; the oracle the
  steering feed-forward converges to): ``u = (1/K) D(z) [1/N^s]_causal [1/N^u]_anticausal y*``,
  computed by filtering backwards in time with ``1/N^u`` (from the steady state at
  the end), forwards with ``1/N^s``, then the advances ``D(z)``. No Diophantine
  equation is involved, so it is an independent check of (26).
* **ZPETC** (Tomizuka 1987, zero-phase-error tracking control): the uncancellable
  zeros (outside *or on* the unit circle, ``N^u``) are not inverted; their phase is
  cancelled by the reciprocal polynomial ``N~^u(z) = z^nu N^u(1/z)`` and the DC gain
  restored: ``u = z^-nu D N~^u / (K N^s N^u(1)^2) y*``, so that
  ``y = z^-nu N^u N~^u / N^u(1)^2 y*`` -- a zero-phase, unit-DC-gain filter of ``y*``.
  ZPETC needs no perturbation for zeros on the unit circle.

As in :mod:`flexdyn.feedforward.steering`, the integrator factor ``(z - 1)^k`` of ``D``
is applied exactly, as differences of ``y*``.
"""

from __future__ import annotations

import numpy as np
import numpy.polynomial.polynomial as P

from flexdyn.errors import InfeasibleError
from flexdyn.feedforward.discretize import DiscreteModel, real_poly_from_roots
from flexdyn.feedforward.filtering import advance, anticausal_inverse, apply_rational, \
    differences
from flexdyn.feedforward.zeros import split_zeros

__all__ = ["stable_inversion_discrete", "zpetc", "zpetc_preview"]


def stable_inversion_discrete(*, model: DiscreteModel, y_star, circle_tol: float = 1e-6
                              ) -> np.ndarray:
    """Bounded non-causal inverse ``u = G_d^-1 y*`` (anti-causal filtering of ``1/N^u``).

    Raises
    ------
    InfeasibleError
        If a zero lies on the unit circle (no bounded inverse).
    """
    split = split_zeros(model.zeros, tol=circle_tol)
    if split.on_circle.size:
        raise InfeasibleError(f"{split.on_circle.size} zero(s) on the unit circle: no bounded "
                              "stable inverse", status="zero-on-unit-circle",
                              advice="perturb the output as in eq. (27)")
    Nu = real_poly_from_roots(split.unstable)
    Ns = real_poly_from_roots(split.stable)
    D = model.denominator(without_integrators=True)
    y = differences(np.asarray(y_star, dtype=float), order=model.integrators)
    pad = D.size + 2
    ye = np.concatenate([y, np.full(pad, y[-1])])
    v = anticausal_inverse(ye, poly=Nu)
    w = apply_rational(v, num=[1.0], den=Ns)
    u = advance(w, poly=D)
    return u[: y.size] / model.gain


def zpetc_preview(*, model: DiscreteModel, circle_tol: float = 1e-6) -> int:
    """Samples of preview ZPETC needs: ``d + nu`` (relative degree + uncancellable zeros)."""
    split = split_zeros(model.zeros, tol=circle_tol)
    return model.relative_degree + split.unstable.size + split.on_circle.size


def zpetc(*, model: DiscreteModel, y_star, circle_tol: float = 1e-6) -> np.ndarray:
    """Zero-phase-error tracking feed-forward (Tomizuka 1987) for ``G_d``.

    Zeros with ``|z| >= 1 - circle_tol`` (in log-modulus) are uncancellable.
    """
    split = split_zeros(model.zeros, tol=circle_tol)
    bad = np.concatenate([split.unstable, split.on_circle])
    Nu = real_poly_from_roots(bad)
    Ns = real_poly_from_roots(split.stable)
    D = model.denominator(without_integrators=True)
    nu = Nu.size - 1
    Nu_rev = Nu[::-1]
    dc = float(P.polyval(1.0, Nu))
    if dc == 0.0:
        raise InfeasibleError("an uncancellable zero at z = 1: ZPETC cannot restore the DC gain",
                              status="zero-at-one")
    num = P.polymul(D, Nu_rev)
    den = np.concatenate([np.zeros(nu), Ns])
    v = differences(np.asarray(y_star, dtype=float), order=model.integrators)
    return apply_rational(v, num=num, den=den) / (model.gain * dc * dc)
