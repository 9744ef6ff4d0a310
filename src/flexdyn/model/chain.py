"""A chain model: boundary conditions and elements from left to right.

Stations: station 0 is the left end, station ``k`` is just after element ``k``
(1-based), station ``n`` (``"right"``) is the right end. A load "at station k" acts
at the junction between elements ``k`` and ``k + 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from flexdyn.errors import InputError, ModelError
from flexdyn.model.elements import Element
from flexdyn.tmm.kinds import KINDS
from flexdyn.tmm.program import Program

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
    state: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "elements", tuple(self.elements))
        object.__setattr__(self, "state", self._infer_state())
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

    def _infer_state(self):
        kinds = ("planar_bending", "planar_frame", "spatial")
        if self.state is not None and self.state not in kinds:
            raise ModelError(f"unknown state {self.state!r}; expected one of {', '.join(kinds)}",
                             source=self.source, item="state")
        order = {k: i for i, k in enumerate(kinds)}
        need = [(order[el.required_state], i) for i, el in enumerate(self.elements)
                if el.required_state is not None]
        inferred = kinds[max(need)[0]] if need else "planar_bending"
        if self.state is None:
            return inferred
        if order[self.state] < order[inferred]:
            i = next(i for r, i in need if r > order[self.state])
            what = "angles" if inferred == "planar_frame" else "out-of-plane axes"
            raise ModelError(f"needs state {inferred} (the chain has {what}); got {self.state}",
                             source=self.source, item=f"elements[{i}]", field="type")
        return self.state

    @property
    def kind(self):
        """The :class:`flexdyn.tmm.kinds.Kind` of the chain's state."""
        return KINDS[self.state]

    @cached_property
    def program(self) -> Program:
        """The chain compiled to the primitives of :mod:`flexdyn.tmm.ops`."""
        K = self.kind
        ops, nodes = [], [0]
        for i, el in enumerate(self.elements):
            try:
                ops.extend(el.ops(K))
            except ModelError as exc:
                raise ModelError(exc.message, source=self.source,
                                 item=f"elements[{i}] ({el.type_name})",
                                 field=exc.field) from None
            nodes.append(len(ops))
        return Program(K, self.left, self.right, tuple(ops), tuple(nodes))

    # ------------------------------------------------------------------ checks
    def _err(self, i, message, fieldname="type"):
        el = self.elements[i]
        return ModelError(message, source=self.source, item=f"elements[{i}] ({el.type_name})",
                          field=fieldname)

    def _check_structure(self):
        """Releases with nothing to move, and a chain with no mass (one-line errors).

        Elements say what they are for this check (``rotation_role``): a pin or an elbow
        joint whose rotation on one side reaches a free (or pinned) end through elements
        that neither carry nor resist rotation, or two pins with only such elements
        between them, leave a massless, unrestrained rotation.
        """
        els = self.elements
        n = len(els)

        def rot_free_end(side):
            return getattr(self, side) in ("free", "pinned")

        def neutral(el):
            return el.rotation_role == "neutral"

        def skip(i, step):
            j = i + step
            while 0 <= j < n and neutral(els[j]):
                j += step
            return j

        for i, el in enumerate(els):
            role = el.rotation_role
            if role == "elbow":
                j, k = skip(i, 1), skip(i, -1)
                if (j >= n and rot_free_end("right")) or (k < 0 and rot_free_end("left")):
                    raise self._err(i, "an elbow joint (to: link) at a free end drives nothing; "
                                       "use to: ground at a supported base, or add the link")
                continue
            if role != "pin":
                continue
            j = skip(i, -1)
            if j < 0 and rot_free_end("left"):
                raise self._err(i, f"a pin at the {self.left} left end leaves a massless, "
                                   "unrestrained rotation (a pin at a free end)")
            if j >= 0 and els[j].rotation_role == "pin":
                raise self._err(i, f"two pins (elements[{j}] and elements[{i}]) with nothing "
                                   "between them that carries rotation")
            j = skip(i, 1)
            if j >= n and rot_free_end("right"):
                raise self._err(i, f"a pin at the {self.right} right end leaves a massless, "
                                   "unrestrained rotation (a pin at a free end)")
        if not self._has_mass():
            raise ModelError("the chain has no mass (no beam, mass or rigid body)",
                             source=self.source, item="elements")

    def _has_mass(self) -> bool:
        """Some operation has inertia (its dynamic stiffness changes with frequency)."""
        from flexdyn.tmm.laplace import Laplace

        K = self.kind
        one, zero = Laplace.from_omega(np.array([1.0])), Laplace.from_omega(np.array([0.0]))
        for op in self.program.ops:
            if op.is_member:
                return True
            # an integrator's impedance is infinite at zero frequency: it differs (no warning)
            with np.errstate(divide="ignore", invalid="ignore"):
                P1 = op.dynamic(one, K)
                if P1 is not None and np.any(P1 != op.dynamic(zero, K)):
                    return True
        return False

    # --------------------------------------------------------------- geometry
    @property
    def summary(self) -> str:
        """One line for reports: elements, boundary conditions, length."""
        return (f"{self.n_elements} elements, boundary {self.left}-{self.right}, total "
                f"length {self.total_length:.6g} m")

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

    def layout(self):
        """The undeformed geometry (:func:`flexdyn.model.layout.chain_layout`)."""
        from flexdyn.model.layout import chain_layout

        return chain_layout(self)

    def max_phase(self, lap):
        """``(phase, item)``: the largest member wave phase at ``lap`` and the element."""
        prog = self.program
        worst, where = 0.0, None
        for i, op in enumerate(prog.ops):
            if op.is_member and hasattr(op, "phase"):
                with np.errstate(all="ignore"):      # an infinite phase is refused
                    ph = op.phase(lap)
                ph = math.inf if np.isnan(ph) else float(ph)
                if ph > worst:
                    worst, where = ph, i
        if where is None:
            return worst, None
        k = int(np.searchsorted(np.asarray(prog.nodes), where, side="right")) - 1
        return worst, f"elements[{k}] ({self.elements[k].type_name})"

    # ---------------------------------------------------------- derived chains
    def mirrored(self) -> "Chain":
        """The chain seen from its right end (x -> L - x)."""
        return replace(self, elements=tuple(el.mirrored() for el in reversed(self.elements)),
                       left=self.right, right=self.left, analyses=None, state=self.state)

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
        """Number of zero-frequency (rigid-body / mechanism) modes, from kinematics
        (:func:`flexdyn.tmm.program.rigid_modes_of`)."""
        return self.program.rigid_body_modes()

    def frequency_scale(self) -> float:
        """A characteristic angular frequency (rad/s) used to scale searches."""
        return self.program.frequency_scale()

    def undamped(self) -> "Chain":
        """The chain without damping (each element's :meth:`Element.undamped`)."""
        els = [e for e in (el.undamped() for el in self.elements) if e is not None]
        return replace(self, elements=tuple(els), analyses=None)
