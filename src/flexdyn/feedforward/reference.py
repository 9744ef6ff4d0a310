"""Rest-to-rest tip references and their smoothness.

A reference moves the tip from ``0`` to ``distance`` in ``duration`` seconds, starting
at ``t = 0``, at rest before and after. Kinds and their continuity class ``C^m``
(derivatives ``0..m`` continuous everywhere, including the start and the end):

* ``polynomial`` with ``smoothness = m`` (``1 <= m <= 8``): the degree ``2m + 1``
  polynomial with ``m`` vanishing derivatives at both ends,
  ``s(tau) = tau^(m+1) sum_{k=0}^{m} binom(m+k, k) (1 - tau)^k`` (``m = 2``: the quintic);
* ``cosine``: ``(1 - cos(pi tau))/2`` -- ``C^1`` (the acceleration jumps);
* ``ramp``: constant velocity -- ``C^0``;
* ``step``: ``C^-1``.

Inverting a plant whose input-to-output relative degree is ``r`` produces the
``r``-th derivative of the reference in the input; the torque is bounded and starts
from zero only if the reference is ``C^r``. A torque-to-position plant has ``r >= 2``
(Newton), whatever its truncated model says: see :func:`check_smoothness`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.polynomial.polynomial as P

from flexdyn.errors import InputError

__all__ = ["RestToRest", "REFERENCE_KINDS", "check_smoothness"]

REFERENCE_KINDS = ("polynomial", "cosine", "ramp", "step")


def _unit_polynomial(m: int) -> np.ndarray:
    """Ascending coefficients of ``s(tau)`` for smoothness ``m``."""
    s = np.zeros(1)
    one_minus = np.array([1.0, -1.0])
    for k in range(m + 1):
        s = P.polyadd(s, math.comb(m + k, k) * P.polypow(one_minus, k))
    return P.polymul(np.concatenate([np.zeros(m + 1), [1.0]]), s)


@dataclass(frozen=True, kw_only=True)
class RestToRest:
    """A rest-to-rest reference ``y*(t)`` of the tip position (m).

    Parameters
    ----------
    distance : float
        Total tip travel (m), nonzero.
    duration : float
        Motion time (s), > 0; the motion occupies ``0 <= t <= duration``.
    kind : str
        One of :data:`REFERENCE_KINDS`.
    smoothness : int
        ``m`` for the ``polynomial`` kind (ignored otherwise).
    """

    distance: float
    duration: float
    kind: str = "polynomial"
    smoothness: int = 3

    def __post_init__(self):
        if not (isinstance(self.distance, (int, float)) and math.isfinite(self.distance)
                and self.distance != 0):
            raise InputError(f"must be a nonzero finite number (got {self.distance!r})",
                             item="reference", field="distance")
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration)
                and self.duration > 0):
            raise InputError(f"must be a positive number (got {self.duration!r})",
                             item="reference", field="duration")
        if self.kind not in REFERENCE_KINDS:
            raise InputError(f"must be one of {', '.join(REFERENCE_KINDS)} (got {self.kind!r})",
                             item="reference", field="kind")
        if self.kind == "polynomial" and not (isinstance(self.smoothness, int)
                                              and 1 <= self.smoothness <= 8):
            raise InputError(f"must be an integer 1..8 (got {self.smoothness!r})",
                             item="reference", field="smoothness")

    @property
    def continuity(self) -> int:
        """``m`` such that the reference is ``C^m`` (``-1`` for a step)."""
        return {"polynomial": self.smoothness, "cosine": 1, "ramp": 0, "step": -1}[self.kind]

    def evaluate(self, t, *, derivative: int = 0) -> np.ndarray:
        """``d^k y*/dt^k`` at times ``t`` (s); one-sided values at the corners."""
        t = np.asarray(t, dtype=float)
        tau = np.clip(t / self.duration, 0.0, 1.0)
        inside = (t >= 0) & (t <= self.duration)
        k = int(derivative)
        scale = self.distance / self.duration**k
        if self.kind == "polynomial":
            c = P.polyder(_unit_polynomial(self.smoothness), k) if k else \
                _unit_polynomial(self.smoothness)
            v = P.polyval(tau, c)
        elif self.kind == "cosine":
            if k == 0:
                v = 0.5 * (1.0 - np.cos(np.pi * tau))
            else:
                v = -0.5 * np.pi**k * np.cos(np.pi * tau + k * np.pi / 2.0)
        elif self.kind == "ramp":
            v = tau if k == 0 else (np.ones_like(tau) if k == 1 else np.zeros_like(tau))
        else:
            v = (t >= 0).astype(float) if k == 0 else np.zeros_like(tau)
            return scale * v
        if k == 0:
            return scale * np.where(t > self.duration, 1.0, np.where(t < 0, 0.0, v))
        return scale * np.where(inside, v, 0.0)

    def describe(self) -> str:
        what = (f"degree-{2 * self.smoothness + 1} polynomial" if self.kind == "polynomial"
                else self.kind)
        return (f"{what} rest-to-rest, {self.distance:g} m in {self.duration:g} s "
                f"(C^{self.continuity})")


def check_smoothness(reference: RestToRest, *, required: int, source: str | None = None,
                     what: str = "the plant") -> None:
    """Raise a one-line :class:`InputError` if ``reference`` is not ``C^required``.

    Parameters
    ----------
    reference : RestToRest
    required : int
        Relative degree to be inverted (``>= 2`` for torque to position).
    source : str, optional
        Config file named in the message.
    """
    if reference.continuity < required:
        raise InputError(
            f"a {reference.kind} reference is only C^{reference.continuity}, but inverting "
            f"{what} (relative degree {required}) needs a C^{required} reference: the "
            f"feed-forward would contain the jump of its derivative of order "
            f"{reference.continuity + 1}; use kind 'polynomial' with smoothness >= {required}",
            source=source, item="reference", field="smoothness"
            if reference.kind == "polynomial" else "kind")
