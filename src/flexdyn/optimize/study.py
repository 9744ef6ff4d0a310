"""A design study: variables over a model, an objective and requirements.

Python form (the same objects a study file builds)::

    from flexdyn.optimize import Study, Variable, Link, Objective, Bound, Mass, Frequency
    study = Study.from_model(
        model="tube.yaml",
        variables=[Variable(path="elements[0].section.outer_radius", lower=0.005,
                            upper=0.1, start=0.05)],
        links=[Link(path="elements[0].section.wall", of="elements[0].section.outer_radius",
                    factor=0.1)],
        objective=Objective(quantity=Mass()),
        constraints=[Bound(quantity=Frequency(k=1), min=200.0)])
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexdyn.errors import InputError

__all__ = ["Objective", "Study", "Evaluation"]


@dataclass(frozen=True, kw_only=True)
class Objective:
    """``minimize`` or ``maximize`` a quantity."""

    quantity: object
    sense: str = "minimize"

    def __post_init__(self):
        if self.sense not in ("minimize", "maximize"):
            raise InputError(f"must be minimize or maximize (got {self.sense!r})",
                             item="objective")

    @property
    def label(self):
        return f"{self.sense} {self.quantity.label}"


class Evaluation:
    """Objective and every requirement at one design (values exact, gradients lazy)."""

    def __init__(self, study, x):
        from flexdyn.optimize.point import Point

        self.study = study
        self.point = Point(study.design, x, cluster_tol=study.cluster_tolerance)
        self.x = self.point.x
        self.objective, self.objective_certificate = study.objective.quantity.value(self.point)
        self.entries = []
        for i, c in enumerate(study.constraints):
            self.entries.extend(c.entries(self.point, i))
        self._gf = None
        self._jc = None

    @property
    def max_violation(self) -> float:
        """Largest violation relative to its bound's scale (0 when feasible)."""
        return max((e.scaled_violation for e in self.entries), default=0.0)

    @property
    def most_violated(self):
        if not self.entries:
            return None
        e = max(self.entries, key=lambda e: e.scaled_violation)
        return e if e.scaled_violation > 0 else None

    def components(self) -> np.ndarray:
        if not self.entries:
            return np.zeros(0)
        return np.concatenate([e.components for e in self.entries])

    def objective_gradient(self) -> np.ndarray:
        if self._gf is None:
            self._gf = np.asarray(self.study.objective.quantity.gradient(self.point), float)
        return self._gf

    def component_jacobian(self) -> np.ndarray:
        if self._jc is None:
            n = self.study.design.n
            rows = [e.grad_fn() for e in self.entries]
            self._jc = np.vstack(rows) if rows else np.zeros((0, n))
        return self._jc


@dataclass(frozen=True, kw_only=True)
class Study:
    """Variables (a :class:`~flexdyn.optimize.design.Design`), objective, constraints and
    solver settings. Build it from a study file (:func:`flexdyn.optimize.load_study`) or
    with :meth:`from_model`."""

    design: object
    objective: Objective
    constraints: tuple = ()
    method: str = "slsqp"
    max_iterations: int = 100
    tolerance: float = 1e-10
    cluster_tolerance: float = 1e-4
    feasibility_tolerance: float = 1e-8
    name: str = "study"
    source: str = "<study>"
    report: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.method not in ("slsqp", "trust-constr", "ipopt"):
            raise InputError(f"must be slsqp, trust-constr or ipopt (got {self.method!r})",
                             item="solver", field="method")

    @classmethod
    def from_model(cls, *, model, variables, objective, links=(), constraints=(),
                   anchors="shared", **kw) -> "Study":
        """A study over ``model`` (a model file path or its dictionary)."""
        from flexdyn.io.yamlio import load_yaml
        from flexdyn.optimize.design import Design

        if isinstance(model, (str, Path)):
            data, source = load_yaml(model), str(model)
        else:
            data, source = model, "<model>"
        design = Design(model=data, variables=variables, links=links, source=source,
                        anchors=anchors)
        return cls(design=design, objective=objective, constraints=tuple(constraints), **kw)

    def evaluate(self, x=None) -> Evaluation:
        """Objective and requirements at ``x`` (default: the start)."""
        return Evaluation(self, self.design.start if x is None else x)

    def with_changes(self, **kw) -> "Study":
        from dataclasses import replace

        return replace(self, **kw)
