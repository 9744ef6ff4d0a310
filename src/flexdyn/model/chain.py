"""A chain model: boundary conditions and elements from left to right.

Stations: station 0 is the left end, station ``k`` is just after element ``k``
(1-based), station ``n`` (``"right"``) is the right end. A load "at station k" acts
at the junction between elements ``k`` and ``k + 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from flexdyn.errors import InputError, ModelError
from flexdyn.model.elements import Element, GroundSpring, Hinge, Member, Pin, PointMass, \
    RigidBody, Support

__all__ = ["Chain", "BOUNDARY_KINDS"]

BOUNDARY_KINDS = ("clamped", "free", "pinned", "sliding")


@dataclass(frozen=True, eq=False)
class Chain:
    """A planar bending chain.

    Parameters
    ----------
    elements : sequence of Element
        Left to right.
    left, right : str
        Boundary conditions: ``clamped`` (w = psi = 0), ``free`` (M = V = 0),
        ``pinned`` (w = M = 0) or ``sliding`` (psi = V = 0).
    name : str
        Used in reports.
    source : str, optional
        File the chain was read from (named in error messages).
    analyses : dict, optional
        The model file's ``analyses:`` section (used by ``flexdyn run``).
    """

    elements: tuple
    left: str = "clamped"
    right: str = "free"
    name: str = "model"
    source: str | None = None
    analyses: dict | None = field(default=None, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "elements", tuple(self.elements))
        for side in ("left", "right"):
            kind = getattr(self, side)
            if kind not in BOUNDARY_KINDS:
                raise ModelError(f"unknown boundary condition {kind!r}; expected one of "
                                 f"{', '.join(BOUNDARY_KINDS)}", source=self.source,
                                 item="boundary", field=side)
        if not self.elements:
            raise ModelError("the chain has no elements", source=self.source, item="elements")
        for i, el in enumerate(self.elements):
            if not isinstance(el, Element):
                raise ModelError(f"is not an element (got {type(el).__name__})",
                                 source=self.source, item=f"elements[{i}]")
        self._check_structure()

    # ------------------------------------------------------------------ checks
    def _err(self, i, message, fieldname="type"):
        el = self.elements[i]
        return ModelError(message, source=self.source, item=f"elements[{i}] ({el.type_name})",
                          field=fieldname)

    def _check_structure(self):
        els = self.elements
        n = len(els)

        def rot_free_end(side):
            return getattr(self, side) in ("free", "pinned")

        def neutral(el):
            # zero-length element that neither resists nor carries rotation
            return (isinstance(el, PointMass) and el.inertia == 0) or (
                isinstance(el, GroundSpring) and el.k_rot == 0 and el.c_rot == 0) or isinstance(
                el, Support)

        from flexdyn.model.joints import Joint

        # a pin (or an elbow joint) whose slope on one side is attached to nothing
        for i, el in enumerate(els):
            if isinstance(el, Joint) and el.to == "link":
                j = i + 1
                while j < n and neutral(els[j]):
                    j += 1
                k = i - 1
                while k >= 0 and neutral(els[k]):
                    k -= 1
                if (j >= n and self.right in ("free", "pinned")) or (
                        k < 0 and self.left in ("free", "pinned")):
                    raise self._err(i, "an elbow joint (to: link) at a free end drives nothing; "
                                       "use to: ground at a supported base, or add the link")
                continue
            if not isinstance(el, Pin):
                continue
            j = i - 1
            while j >= 0 and neutral(els[j]):
                j -= 1
            if j < 0 and rot_free_end("left"):
                raise self._err(i, f"a pin at the {self.left} left end leaves a massless, "
                                   "unrestrained rotation (a pin at a free end)")
            if j >= 0 and isinstance(els[j], Pin):
                raise self._err(i, f"two pins (elements[{j}] and elements[{i}]) with nothing "
                                   "between them that carries rotation")
            j = i + 1
            while j < n and neutral(els[j]):
                j += 1
            if j >= n and rot_free_end("right"):
                raise self._err(i, f"a pin at the {self.right} right end leaves a massless, "
                                   "unrestrained rotation (a pin at a free end)")
        if not any(isinstance(el, (Member, PointMass, RigidBody)) for el in els):
            raise ModelError("the chain has no mass (no beam, mass or rigid body)",
                             source=self.source, item="elements")

    # --------------------------------------------------------------- geometry
    @property
    def n_elements(self) -> int:
        return len(self.elements)

    @property
    def n_stations(self) -> int:
        return len(self.elements) + 1

    @property
    def total_length(self) -> float:
        return float(sum(el.length for el in self.elements))

    def station_positions(self) -> np.ndarray:
        """x (m) of stations 0..n."""
        return np.concatenate([[0.0], np.cumsum([el.length for el in self.elements])])

    @property
    def damped(self) -> bool:
        return any(el.damped for el in self.elements)

    def station_index(self, spec, *, what: str = "station") -> int:
        """Resolve ``0..n``, ``"left"``, ``"right"`` (or a string of an int) to an index."""
        n = self.n_elements
        if isinstance(spec, str):
            text = spec.strip().lower()
            if text == "left":
                return 0
            if text in ("right", "tip", "end"):
                return n
            try:
                spec = int(text)
            except ValueError:
                raise InputError(f"station {spec!r} is not an integer 0..{n}, 'left' or "
                                 "'right'", item=what) from None
        if isinstance(spec, bool) or not isinstance(spec, (int, np.integer)):
            raise InputError(f"station {spec!r} is not an integer", item=what)
        if spec < 0 or spec > n:
            raise InputError(f"station {spec} is out of range 0..{n} (the chain has {n} "
                             "elements)", item=what)
        return int(spec)

    # ---------------------------------------------------------- derived chains
    def mirrored(self) -> "Chain":
        """The chain seen from its right end (x -> L - x)."""
        return replace(self, elements=tuple(el.mirrored() for el in reversed(self.elements)),
                       left=self.right, right=self.left, analyses=None)

    def with_elements(self, elements) -> "Chain":
        return replace(self, elements=tuple(elements))

    def refined(self, pieces) -> tuple["Chain", list[tuple[int, float]]]:
        """Split member ``i`` into ``pieces[i]`` equal parts.

        Returns the refined chain and, for each of its stations, ``(element, x_local)``:
        the original element index (1-based, 0 for the left end) the station ends, and
        its distance from that element's left end.
        """
        new = []
        where = [(0, 0.0)]
        for i, (el, p) in enumerate(zip(self.elements, pieces), start=1):
            parts = el.refine(int(p)) if p > 1 else (el,)
            x = 0.0
            for part in parts:
                new.append(part)
                x += part.length
                where.append((i, x))
            where[-1] = (i, el.length)
        return replace(self, elements=tuple(new), analyses=None), where

    # -------------------------------------------------------- rigid-body modes
    def rigid_body_modes(self) -> int:
        """Number of zero-frequency (rigid-body / mechanism) modes, from kinematics.

        Zero-energy motions are piecewise linear: ``w(x) = w0 + psi0 x + sum_p dpsi_p
        (x - x_p)`` over pins ``p`` left of ``x``. Boundary conditions, supports,
        ground springs and hinges (``dpsi = 0``) are linear constraints on
        ``(w0, psi0, dpsi_1..)``; the count is the dimension of their null space.
        """
        from flexdyn.model.joints import Joint

        def static_z(el):
            N, D = el.impedance_polys()
            d0 = np.polyval(D, 0.0)
            return np.inf if d0 == 0 else np.polyval(N, 0.0) / d0

        L = max(self.total_length, 1e-300)
        pins = [i for i, el in enumerate(self.elements) if isinstance(el, Pin) or (
            isinstance(el, Joint) and el.to == "link" and static_z(el) == 0)]
        npar = 2 + len(pins)
        rows = []
        x = 0.0
        active = []  # pin parameter indices acting at the current station

        def state_row(xpos, comp):
            r = np.zeros(npar)
            if comp == "w":
                r[0], r[1] = 1.0, xpos / L
                for j, xp in active:
                    r[2 + j] = (xpos - xp) / L
            else:
                r[1] = 1.0
                for j, _ in active:
                    r[2 + j] = 1.0
            return r

        bc = {"clamped": ("w", "psi"), "pinned": ("w",), "sliding": ("psi",), "free": ()}
        for comp in bc[self.left]:
            rows.append(state_row(0.0, comp))
        for i, el in enumerate(self.elements):
            if i in pins:
                active.append((pins.index(i), x))
            elif isinstance(el, Joint) and el.to == "ground" and static_z(el) != 0:
                rows.append(state_row(x, "psi"))
            elif isinstance(el, Support):
                rows.append(state_row(x, "w"))
            elif isinstance(el, GroundSpring):
                if el.k > 0 or el.c > 0:
                    rows.append(state_row(x, "w"))
                if el.k_rot > 0 or el.c_rot > 0:
                    rows.append(state_row(x, "psi"))
            x += el.length
        for comp in bc[self.right]:
            rows.append(state_row(x, comp))
        if not rows:
            return npar
        A = np.array(rows)
        sv = np.linalg.svd(A, compute_uv=False)
        rank = int(np.sum(sv > 1e-10 * max(1.0, sv[0])))
        return npar - rank

    def frequency_scale(self) -> float:
        """A characteristic angular frequency (rad/s) used to scale searches."""
        L = max(self.total_length, 1e-12)
        cands = []
        for el in self.elements:
            if isinstance(el, Member):
                cands.append((math.pi / L) ** 2 * math.sqrt(el.EI / el.mass_per_length))
        if not cands:
            m = sum(getattr(el, "mass", 0.0) for el in self.elements) or 1.0
            k = [el.k for el in self.elements if isinstance(el, GroundSpring) and el.k > 0]
            k += [el.k_rot for el in self.elements if isinstance(el, (GroundSpring,)) and el.k_rot > 0]
            k += [el.k_rot for el in self.elements if isinstance(el, Hinge)]
            cands.append(math.sqrt(min(k) / m) if k else 1.0)
        return float(min(cands))
