"""What a study can minimize or bound: each quantity's value, gradient and certificate.

Every quantity maps a :class:`~flexdyn.optimize.point.Point` to a value (from the
certified analyses), its gradient with respect to the design variables, and a
certificate (how the value is known). Quantities:

* ``mass`` -- total mass (kg): members ``rhoA L``, point masses, rigid bodies;
* ``member_mass`` -- the distributed members' mass only (the structure a design sizes);
* ``field PATH`` / ``ratio [A, B]`` -- a model field's value, or the ratio of two (e.g. a
  tube's wall to its radius, for a local-buckling limit); exact, linear in the links;
* ``tip_inertia`` -- moment of inertia (kg m^2) about the left end of the whole arm
  moving as one rigid body (what a base joint drives: members ``int rhoA x^2 + rhoI``,
  masses ``m x^2 + J``, rigid bodies ``m x_cg^2 + J_cg``);
* ``frequency k`` -- the k-th nonzero natural frequency (rad/s, certified by the
  Wittrick-Williams count), of the model or its undamped ``free``/``locked`` structure;
* ``settling time`` -- ``4 / sigma`` with ``sigma`` the smallest decay rate ``-Re s`` of
  the certified eigenvalues in a region (Book 1976: ``t_s ~ 4 / (zeta omega_n)`` per
  root pair);
* ``static deflection`` -- ``|H(0)| F`` of an output under a static load ``F``;
* ``FRF peak`` -- ``max |H(i omega)|`` over a band (grid plus bounded Brent refinement);
* ``slew time`` -- the verified minimum time of a rest-to-rest slew of the arm
  (:func:`flexdyn.slew.problem_from_chain`, verified on the exact arm);
* weighted sums of these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError, NumericalError
from flexdyn.optimize.point import stencil_gradient

__all__ = ["Quantity", "Mass", "MemberMass", "Field", "Ratio", "TipInertia", "Frequency", "SettlingTime",
           "StaticDeflection", "FRFPeak", "SlewTime", "WeightedSum", "chain_mass",
           "chain_tip_inertia"]


def _elements_flat(elements):
    for el in elements:
        if el.type_name == "parallel":
            for b in el.branches:
                yield from _elements_flat(b)
        else:
            yield el


def chain_mass(chain) -> float:
    """Total mass (kg) of a chain (parallel branches included): each element carried by a
    unit translation, ``2 T*`` from its own terms."""
    from flexdyn.tmm.kinds import kind_of
    from flexdyn.tmm.program import rigid_inertia

    K = kind_of(chain.state)
    e = np.eye(K.d)[K.transverse[0]]
    return sum(rigid_inertia(el.ops(K), K, e) for el in _elements_flat(chain.elements))


def chain_tip_inertia(chain) -> float:
    """Rigid-body moment of inertia about the left end (kg m^2), along a straight chain:
    the chain turned rigidly by a unit angle, ``2 T*`` from the elements' own terms
    (members ``int rhoA x^2 + rhoI``, masses ``m x^2 + J``, rigid bodies
    ``m d_cg^2 + J_cg``, a joint to ground its reflected motor inertia)."""
    from flexdyn.tmm.kinds import kind_of
    from flexdyn.tmm.program import rigid_rotation_inertia

    for el in chain.elements:
        if el.type_name in ("parallel", "angle"):
            raise InputError("tip_inertia needs a straight chain without parallel elements",
                             item="objective", field="tip_inertia")
    K = kind_of(chain.state)
    # undamped: a joint's controller at its static gain (no integrator pole at s = 0)
    ops = [op for el in chain.elements if el.undamped() is not None
           for op in el.undamped().ops(K)]
    return rigid_rotation_inertia(ops, K, K.rotation_dof(None))


class Quantity:
    """Base class: ``value(point) -> (value, certificate)``, ``gradient(point)``."""

    label = "quantity"
    unit = ""

    def value(self, pt):  # pragma: no cover - abstract
        raise NotImplementedError

    def gradient(self, pt) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class Mass(Quantity):
    """Total mass of the model (kg)."""

    label = "mass"
    unit = "kg"

    def value(self, pt):
        return chain_mass(pt.chain()), {"method": "sum of element masses (exact)"}

    def gradient(self, pt):
        return stencil_gradient(pt.design, pt.x, chain_mass)


def chain_member_mass(chain) -> float:
    """Mass (kg) of the distributed members only."""
    return sum(el.mass_per_length * el.length for el in _elements_flat(chain.elements)
               if el.distributed)


@dataclass(frozen=True)
class MemberMass(Quantity):
    """Mass of the distributed members (kg): the structure, without lumped masses."""

    label = "member_mass"
    unit = "kg"

    def value(self, pt):
        return chain_member_mass(pt.chain()), {"method": "sum of rhoA L over the members "
                                               "(exact)"}

    def gradient(self, pt):
        return stencil_gradient(pt.design, pt.x, chain_member_mass)


def _field_value(design, x, path):
    from flexdyn.optimize.design import _walk

    vals = design.values(x)
    if path in vals:
        return vals[path]
    parent, key = _walk(design.model, path, "field")
    return float(parent[key])


def _field_gradient(design, x, path):
    # variables and links are affine in x: unit differences are exact
    base = _field_value(design, x, path)
    g = np.zeros(design.n)
    for i in range(design.n):
        y = np.array(x, float)
        y[i] += 1.0
        g[i] = _field_value(design, y, path) - base
    return g


@dataclass(frozen=True)
class Field(Quantity):
    """The value of a numeric model field (a variable, a link or a fixed field)."""

    path: str
    unit = ""

    @property
    def label(self):
        return f"field {self.path}"

    def value(self, pt):
        return _field_value(pt.design, pt.x, self.path), {"method": "model field (exact)"}

    def gradient(self, pt):
        return _field_gradient(pt.design, pt.x, self.path)


@dataclass(frozen=True)
class Ratio(Quantity):
    """``field(numerator) / field(denominator)``."""

    numerator: str
    denominator: str
    unit = ""

    @property
    def label(self):
        return f"ratio {self.numerator} / {self.denominator}"

    def value(self, pt):
        a = _field_value(pt.design, pt.x, self.numerator)
        b = _field_value(pt.design, pt.x, self.denominator)
        return a / b, {"method": "ratio of model fields (exact)"}

    def gradient(self, pt):
        a = _field_value(pt.design, pt.x, self.numerator)
        b = _field_value(pt.design, pt.x, self.denominator)
        return (_field_gradient(pt.design, pt.x, self.numerator) / b
                - a / b**2 * _field_gradient(pt.design, pt.x, self.denominator))


@dataclass(frozen=True)
class TipInertia(Quantity):
    """Moment of inertia about the left end, the arm rigid (kg m^2)."""

    label = "tip_inertia"
    unit = "kg m^2"

    def value(self, pt):
        return chain_tip_inertia(pt.chain()), {"method": "rigid-body inertia about the left "
                                               "end (exact)"}

    def gradient(self, pt):
        return stencil_gradient(pt.design, pt.x, chain_tip_inertia)


@dataclass(frozen=True)
class Frequency(Quantity):
    """The ``k``-th nonzero natural frequency (rad/s) of the model or its ``variant``."""

    k: int
    variant: str | None = None
    gradient_method: str = "auto"
    unit = "rad/s"

    @property
    def label(self):
        return f"frequency[{self.k}]" + (f" ({self.variant})" if self.variant else "")

    def value(self, pt):
        f = pt.frequencies(self.variant, self.k)
        i = self.k - 1
        cert = {"method": "Wittrick-Williams count on the exact dynamic stiffness",
                "enclosure": [float(f.lower[i]), float(f.upper[i])],
                "complete_below_rad_s": float(f.bound), "multiplicity": int(f.multiplicity[i]),
                "rigid_body_modes": int(f.rigid_body_modes)}
        return float(f.omega[i]), cert

    def gradient(self, pt):
        g, _ = pt.frequency_gradient(self.variant, self.k, self.gradient_method)
        return g

    def gradient_certificate(self, pt):
        _, s = pt.frequency_gradient(self.variant, self.k, self.gradient_method)
        return {"method": s.method, "cluster": s.cluster, **s.certificate}


@dataclass(frozen=True)
class SettlingTime(Quantity):
    """``4 / min(-Re s)`` over the certified eigenvalues in ``region`` (s)."""

    region: tuple
    label = "settling_time"
    unit = "s"

    def _slowest(self, pt):
        ev = pt.eigenvalues(self.region)
        idx = pt.upper_roots(self.region)
        if not idx:
            raise NumericalError(f"no eigenvalue in the region {_region_text(self.region)}: "
                                 "the settling time is undefined", status="no-eigenvalues")
        j = max(range(len(idx)), key=lambda q: ev.values[idx[q]].real)
        return ev, idx, j

    def value(self, pt):
        ev, idx, j = self._slowest(pt)
        sigma = -ev.values[idx[j]].real
        if sigma <= 0:
            raise NumericalError("an eigenvalue in the region is not decaying (Re s >= 0): "
                                 "the settling time is infinite", status="unstable")
        return 4.0 / sigma, {"method": "4 / decay rate of the slowest certified eigenvalue",
                             "region": list(self.region), "winding_number": ev.winding_number,
                             "slowest": [float(ev.values[idx[j]].real),
                                         float(ev.values[idx[j]].imag)]}

    def gradient(self, pt):
        ev, idx, j = self._slowest(pt)
        sens = pt.eigenvalue_gradients(self.region)[j]
        sigma = -ev.values[idx[j]].real
        return 4.0 / sigma**2 * np.real(sens.gradient)


def _region_text(r):
    return ":".join(f"{v:g}" for v in r)


def _harmonic(chain, inp, out, omega):
    from flexdyn.analysis.frf import frequency_response

    return frequency_response(chain, input=inp, output=out, omega=np.atleast_1d(omega)).response


@dataclass(frozen=True)
class StaticDeflection(Quantity):
    """``|H(0)| force``: the static ``output`` under a static ``force`` at ``load``."""

    load: str
    output: str
    force: float = 1.0
    variant: str | None = None
    label = "static_deflection"
    unit = ""

    def _fn(self, chain):
        h = _harmonic(chain, self.load, self.output, 0.0)[0]
        if not np.isfinite(h):
            raise NumericalError("the static response is unbounded (a rigid-body motion or "
                                 "mechanism: no static equilibrium)", status="no-static-solution")
        return abs(h) * abs(self.force)

    def value(self, pt):
        v = self._fn(pt.chain(self.variant))
        return v, {"method": "exact static solve of the transfer-matrix chain (s = 0)",
                   "load": self.load, "output": self.output, "force": self.force}

    def gradient(self, pt):
        return stencil_gradient(pt.design, pt.x, self._fn, variant=self.variant)


@dataclass(frozen=True)
class FRFPeak(Quantity):
    """``max |H(i omega)|`` over ``omega`` in the band (grid of ``points``, log spaced when
    ``log``), refined by bounded Brent at every grid maximum."""

    input: str
    output: str
    band: tuple
    points: int = 400
    log: bool = True
    label = "frf_peak"
    unit = ""

    def _grid(self):
        lo, hi = self.band
        return np.geomspace(lo, hi, self.points) if self.log and lo > 0 else \
            np.linspace(lo, hi, self.points)

    def _peak(self, chain):
        from scipy.optimize import minimize_scalar

        w = self._grid()
        mag = np.abs(_harmonic(chain, self.input, self.output, w))
        if not np.all(np.isfinite(mag)):
            raise NumericalError("the frequency response is unbounded in the band (an "
                                 "undamped resonance)", status="unbounded-response")
        best_w, best = float(w[int(np.argmax(mag))]), float(np.max(mag))
        for i in np.flatnonzero((mag[1:-1] >= mag[:-2]) & (mag[1:-1] >= mag[2:])) + 1:
            r = minimize_scalar(lambda o: -abs(_harmonic(chain, self.input, self.output, o)[0]),
                                bounds=(w[i - 1], w[i + 1]), method="bounded",
                                options={"xatol": 1e-10 * w[i], "maxiter": 200})
            if -r.fun > best:
                best, best_w = float(-r.fun), float(r.x)
        return best, best_w

    def value(self, pt):
        peak, w = self._peak(pt.chain())
        return peak, {"method": f"max of |H| on {self.points} frequencies refined by bounded "
                                "Brent (exact responses; a resonance narrower than the grid "
                                "spacing can be missed)", "omega_peak": w}

    def gradient(self, pt):
        # envelope theorem: at the peak frequency the omega-derivative vanishes (or the
        # peak sits at a band edge), so d peak / dx = d |H(omega*)| / dx at fixed omega*
        _, w = self._peak(pt.chain())
        return stencil_gradient(pt.design, pt.x,
                                lambda ch: abs(_harmonic(ch, self.input, self.output, w)[0]))


@dataclass(frozen=True)
class WeightedSum(Quantity):
    """``sum_j weight_j q_j``."""

    terms: tuple          # ((weight, Quantity), ...)
    label = "weighted_sum"
    unit = ""

    def value(self, pt):
        total, parts = 0.0, []
        for w, q in self.terms:
            v, _ = q.value(pt)
            total += w * v
            parts.append({"quantity": q.label, "weight": w, "value": v})
        return total, {"method": "weighted sum", "terms": parts}

    def gradient(self, pt):
        return sum(w * q.gradient(pt) for w, q in self.terms)


@dataclass(frozen=True)
class SlewTime(Quantity):
    """Verified minimum time (s) of a rest-to-rest slew of the arm, by the slew capability.

    :func:`flexdyn.slew.problem_from_chain` on the model (or its ``variant``): the modal
    model with the rigid-body modes and ``modes`` flexible modes, the ``input`` (default
    ``joint``: the joint's motor torque with its controller removed) bounded by
    ``|u| <= torque``, from rest to rest with the ``output`` (default ``joint``, the joint
    angle) moved by ``angle``; solved and verified on the exact arm by
    :func:`flexdyn.slew.chain.solve_on_arm`. The gradient is a central difference of the
    verified ``t_f`` (step ``1e-3`` relative, warm-started); the slew solver's own
    convergence (``t_f`` to about 1e-9) limits it to about 1e-5 relative.
    """

    angle: float
    torque: float
    modes: int = 1
    input: str = "joint"
    output: str = "joint"
    variant: str | None = None
    label = "slew_time"
    unit = "s"

    def _solve(self, chain, warm=None):
        from flexdyn.slew.chain import problem_from_chain, solve_on_arm

        prob = problem_from_chain(chain, input=self.input, outputs={"slewed": self.output},
                                  modes=self.modes,
                                  controls={"lower": [-self.torque], "upper": [self.torque]},
                                  final={"rest": True, "outputs": {"slewed": self.angle}})
        sol = solve_on_arm(prob, warm_start=warm)
        if not str(sol.status).startswith("optimal"):
            raise NumericalError(f"the slew solve ended with status {sol.status!r}",
                                 status="slew-failed")
        return sol

    def _base(self, pt):
        key = ("slew", self)
        sol = pt.extra.get(key)
        if sol is None:
            sol = self._solve(pt.chain(self.variant))
            pt.extra[key] = sol
        return sol

    def value(self, pt):
        sol = self._base(pt)
        return float(sol.t_final), {"method": "minimum-time slew on the arm's modal model, "
                                              "verified on the exact arm (flexdyn.slew)",
                                    "status": str(sol.status)}

    def gradient(self, pt):
        d, x = pt.design, pt.x
        base = self._base(pt)
        g = np.zeros(d.n)
        for i, h in enumerate(d.steps(x)):
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            g[i] = (self._solve(d.chain(xp, self.variant), base).t_final
                    - self._solve(d.chain(xm, self.variant), base).t_final) / (2 * h)
        return g
