"""Actuator limiting (Gans 2015, §8.3.1, Eq. 8.26)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError

__all__ = ["TanhLimiter", "ClipLimiter"]


@dataclass(frozen=True)
class TanhLimiter:
    """Smooth limiting :math:`e = E_0\\tanh(e_{design}/E_0)` (Eq. 8.26; E₀ = 180 V in the book).

    Callable on scalars or arrays; nearly the identity for small inputs.
    """

    limit: float

    def __post_init__(self):
        if not np.isfinite(self.limit) or self.limit <= 0:
            raise InputError(f"must be positive, got {self.limit!r}", field="limit")

    def __call__(self, u):
        return self.limit * np.tanh(np.asarray(u) / self.limit)


@dataclass(frozen=True)
class ClipLimiter:
    """Hard saturation :math:`e = \\min(\\max(e_{design}, -E_0), E_0)`."""

    limit: float

    def __post_init__(self):
        if not np.isfinite(self.limit) or self.limit <= 0:
            raise InputError(f"must be positive, got {self.limit!r}", field="limit")

    def __call__(self, u):
        return np.clip(u, -self.limit, self.limit)
