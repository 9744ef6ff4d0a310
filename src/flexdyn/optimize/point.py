"""One design point: its models and certified analyses, computed once and shared.

Every requirement of a study reads the analyses it needs from a :class:`Point`, so a
study with three constraints on the same eigenvalue region runs one region search per
design. Values come first; gradients are computed only when the solver asks.
"""

from __future__ import annotations

import numpy as np

from flexdyn.errors import ModelError

__all__ = ["Point", "stencil_gradient"]


def stencil_gradient(design, x, fn, *, variant=None) -> np.ndarray:
    """``d fn(chain(x)) / dx`` by the fourth-order central stencil of :meth:`Design.stencil`
    (for exact, cheap functions of the model: masses, static and harmonic responses)."""
    steps = design.steps(x)
    g = np.zeros(design.n)
    for i in range(design.n):
        g[i] = sum(w * fn(design.chain(xk, variant)) for xk, w in design.stencil(x, i, steps[i]))
    return g


class Point:
    """The design ``x`` of ``design`` with cached analyses."""

    def __init__(self, design, x, *, cluster_tol: float = 1e-4):
        self.design = design
        self.x = np.array(x, dtype=float)
        self.cluster_tol = cluster_tol
        self._freq = {}
        self._fgrad = {}
        self._eig = {}
        self._egrad = {}
        self.extra = {}          # further per-design results (e.g. a slew solution)
        self.evaluations = {"frequencies": 0, "eigenvalues": 0}

    def chain(self, variant=None):
        return self.design.chain(self.x, variant)

    # ------------------------------------------------------------ frequencies
    def frequencies(self, variant, count):
        """Certified natural frequencies of the variant (at least ``count`` + 1)."""
        from flexdyn.analysis.frequencies import natural_frequencies

        f = self._freq.get(variant)
        if f is None or f.omega.size < count + 1:
            chain = self.chain(variant)
            if chain.damped:
                raise ModelError("the model is damped: natural frequencies need the undamped "
                                 "structure (variant: free or locked) or an eigenvalues "
                                 "constraint", source=chain.source, item="constraints",
                                 field="variant")
            f = natural_frequencies(chain, count=count + 1)
            self.evaluations["frequencies"] += 1
            self._freq[variant] = f
        return f

    def frequency_gradient(self, variant, k, method="auto"):
        from flexdyn.optimize.sensitivity import frequency_gradients

        key = (variant, k, method)
        if key not in self._fgrad:
            f = self.frequencies(variant, k)
            (self._fgrad[key],) = frequency_gradients(self.design, self.x, f, [k],
                                                      variant=variant, method=method,
                                                      cluster_tol=self.cluster_tol)
        return self._fgrad[key]

    # ------------------------------------------------------------ eigenvalues
    def eigenvalues(self, region):
        """Certified eigenvalues in ``region`` (every root, conjugates as found)."""
        from flexdyn.analysis.eigenvalues import eigenvalues

        region = tuple(float(v) for v in region)
        ev = self._eig.get(region)
        if ev is None:
            ev = eigenvalues(self.chain(), region=region)
            self.evaluations["eigenvalues"] += 1
            self._eig[region] = ev
        return ev

    def upper_roots(self, region):
        """Indices of the roots with ``Im >= 0`` (each conjugate pair once)."""
        v = self.eigenvalues(region).values
        return [i for i, z in enumerate(v) if z.imag >= -1e-9 * max(abs(z), 1.0)]

    def eigenvalue_gradients(self, region):
        """``RootSensitivity`` of every root with ``Im >= 0`` in ``region``."""
        from flexdyn.optimize.sensitivity import contour_gradients

        region = tuple(float(v) for v in region)
        if region not in self._egrad:
            ev = self.eigenvalues(region)
            idx = self.upper_roots(region)
            self._egrad[region] = contour_gradients(self.design, self.x, ev.values,
                                                    region=region, indices=idx,
                                                    cluster_tol=self.cluster_tol)
        return self._egrad[region]
