"""Mode shapes of chains: ``w, psi, M, V`` along the arm for each natural frequency.

Method. For a certified natural frequency ``omega_k`` (multiplicity ``m``), every
member is divided into pieces short enough that no piece has a clamped-clamped
frequency near ``omega_k`` (no piece stiffness is near a pole). The exact forced
response to ``m`` random load patterns at ``omega_k (1 + 1e-11)`` is one global
solve (two sweeps meeting at an interior node, then back-substitution,
:func:`flexdyn.tmm.chainsweep.solve`), so its resonant part -- the mode, amplified
by 1e11 -- is consistent at every station, even for modes confined to one span.
Contamination by other modes is about ``1e-11 / (relative gap)``. ``m > 1`` returns
an orthonormal basis of the eigenspace.

Verification. Each mode's Rayleigh quotient, ``omega_R^2 = U / T*`` with the strain
energy ``U = 1/2 int(M^2/EI + V^2/kGA) + springs`` and the reference kinetic energy
``T* = 1/2 int(rhoA w^2 + rhoI psi^2) + masses`` by composite Boole quadrature on
the fine pieces, is compared with the certified frequency and reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexdyn.analysis.frequencies import NaturalFrequencies, natural_frequencies
from flexdyn.errors import InputError
from flexdyn.model.elements import GroundSpring, Hinge, Member, Pin, PointMass, RigidBody, \
    Support
from flexdyn.tmm.chainsweep import solve
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.uniform import batched_transfer

__all__ = ["mode_shapes", "ModeShape", "ModeShapes"]

_SHIFT = 1e-11         # relative distance of the solve from the certified eigenvalue
_QUAD_PHASE = 0.05     # quadrature spacing: wave phase per interval at most this


@dataclass(frozen=True)
class ModeShape:
    """One mode shape sampled along the chain.

    Attributes
    ----------
    number : int
        Mode number (1 = lowest nonzero frequency).
    omega : float
        Certified natural frequency (rad/s).
    x : ndarray (p,)
        Positions (m); points of zero-length elements repeat ``x``.
    element : ndarray (p,) of int
        Element each point belongs to (1-based; 0 = left end).
    w, psi, M, V : ndarray (p,)
        State along the chain (conventions of :mod:`flexdyn.tmm`).
    rayleigh_omega : float
        Frequency from the mode's Rayleigh quotient (verification).
    normalization : str
        ``max`` (largest |w| = 1) or ``mass`` (modal mass 1 kg).
    """

    number: int
    omega: float
    x: np.ndarray
    element: np.ndarray
    w: np.ndarray
    psi: np.ndarray
    M: np.ndarray
    V: np.ndarray
    rayleigh_omega: float
    normalization: str
    state: np.ndarray | None = None          # (p, 2d) local states (frames, spatial)
    state_names: tuple = ()
    position: np.ndarray | None = None       # (p, 3) undeformed positions, global
    displacement: np.ndarray | None = None   # (p, 3) translations, global

    @property
    def rayleigh_error(self) -> float:
        """Relative difference of the Rayleigh frequency from the certified one."""
        return abs(self.rayleigh_omega - self.omega) / self.omega

    def to_dict(self) -> dict:
        extra = {}
        if self.state is not None:
            extra = {"state_names": list(self.state_names), "state": self.state.tolist(),
                     "position": self.position.tolist(),
                     "displacement": self.displacement.tolist()}
        return {**extra, "mode": self.number, "omega": self.omega,
                "hz": self.omega / (2 * math.pi),
                "x": self.x.tolist(), "element": self.element.tolist(), "w": self.w.tolist(),
                "psi": self.psi.tolist(), "M": self.M.tolist(), "V": self.V.tolist(),
                "normalization": self.normalization,
                "verification": {"rayleigh_omega": self.rayleigh_omega,
                                 "relative_difference": self.rayleigh_error}}


@dataclass(frozen=True)
class ModeShapes:
    """Mode shapes and the frequencies they belong to."""

    modes: tuple
    frequencies: NaturalFrequencies
    model_name: str = "model"

    def __iter__(self):
        return iter(self.modes)

    def __len__(self):
        return len(self.modes)

    def __getitem__(self, i):
        return self.modes[i]

    def to_dict(self) -> dict:
        return {"modes": [m.to_dict() for m in self.modes]}

    def plot(self, **kw):
        """Draw each mode: w, psi, M, V along a straight chain
        (:func:`flexdyn.plotting.tmm.mode_shapes`), or the deformed arm of a frame or a
        spatial chain (:func:`flexdyn.plotting.tmm.deformed_arm`)."""
        from flexdyn.plotting import tmm as P

        if self.modes and self.modes[0].position is not None:
            kw.pop("quantities", None)
            return P.deformed_arm(self, **kw)
        return P.mode_shapes(self, **kw)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def mode_shapes(chain, *, modes=None, count: int | None = None, points: int = 41,
                normalize: str = "max", frequencies: NaturalFrequencies | None = None,
                seed: int = 0) -> ModeShapes:
    """Mode shapes of an undamped chain.

    Parameters
    ----------
    chain : Chain
    modes : sequence of int, optional
        Mode numbers (1-based, nonzero frequencies). Default: ``1..count``.
    count : int, optional
        Number of lowest modes (default 3 when ``modes`` is not given).
    points : int
        Points per member (including both ends), >= 2.
    normalize : {"max", "mass"}
        Largest ``|w|`` equal to one (positive), or unit modal mass.
    frequencies : NaturalFrequencies, optional
        Reuse certified frequencies.
    seed : int
        Seed of the random starting loads (results do not depend on it beyond rounding).
    """
    if any(el.type_name == "parallel" for el in chain.elements):
        from flexdyn.errors import ModelError

        raise ModelError("mode shapes of chains with parallel elements are not supported "
                         "(frequencies, eigenvalues and responses are)", source=chain.source,
                         item="elements")
    if normalize not in ("max", "mass"):
        raise InputError(f"normalize must be 'max' or 'mass' (got {normalize!r})",
                         field="normalize")
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise InputError(f"points must be an integer >= 2 (got {points!r})", field="points")
    if modes is None:
        count = 3 if count is None else count
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise InputError(f"count must be a positive integer (got {count!r})", field="count")
        modes = list(range(1, count + 1))
    modes = [int(m) for m in modes]
    if any(m < 1 for m in modes):
        raise InputError("mode numbers start at 1", field="mode")
    need = max(modes)
    if frequencies is None or frequencies.omega.size < need:
        frequencies = natural_frequencies(chain, count=need)
    rng = np.random.default_rng(seed)
    out = []
    done = {}
    for number in modes:
        omega = float(frequencies.omega[number - 1])
        mult = int(frequencies.multiplicity[number - 1])
        first = int(np.searchsorted(frequencies.omega, frequencies.lower[number - 1] * (1 - 1e-15)))
        key = (first, mult)
        if key not in done:
            if chain.state == "planar_bending":
                done[key] = _solve_modes(chain, omega, mult, points, normalize, rng)
            else:
                from flexdyn.analysis.modes_frames import solve_modes_general

                done[key] = solve_modes_general(chain, omega, mult, points, normalize, rng,
                                                ModeShape)
        shapes = done[key]
        out.append(_with_number(shapes[min(number - 1 - first, mult - 1)], number))
    return ModeShapes(modes=tuple(out), frequencies=frequencies, model_name=chain.name)


def _with_number(shape, number):
    from dataclasses import replace

    return replace(shape, number=number)


def _phase(el, omega):
    """Wave phase of a member at ``omega`` (bending, and shear for Timoshenko)."""
    lam = el.length * (el.mass_per_length * omega**2 / el.EI) ** 0.25
    kga = getattr(el, "kGA", math.inf)
    if math.isfinite(kga):
        lam = max(lam, el.length * omega * math.sqrt(el.mass_per_length / kga))
    return lam


def _computational_chain(chain, omega):
    """Members split into pieces of phase <= 1 (no piece near a stiffness pole), short
    consecutive pieces regrouped into segments (well conditioned).

    Returns the chain and, per computational element, the covered parts
    ``(original element index k, x_start in element k, piece)``.
    """
    from flexdyn.tmm.segments import Segment, _fits

    items = []
    for k, el in enumerate(chain.elements, start=1):
        if isinstance(el, Member):
            p = max(int(math.ceil(_phase(el, omega))), el.pieces_for(omega * 1.05), 1)
            piece = el.refine(p)[0]
            items.extend((k, i * piece.length, piece) for i in range(p))
        else:
            items.append((k, 0.0, el))
    elements, parts, run = [], [], []

    def flush():
        if run:
            elements.append(run[0][2] if len(run) == 1 else Segment([r[2] for r in run]))
            parts.append(list(run))
            run.clear()

    for it in items:
        if isinstance(it[2], Member):
            if run and not _fits([r[2] for r in run] + [it[2]], omega**2, False):
                flush()
            run.append(it)
            continue
        flush()
        elements.append(it[2])
        parts.append([it])
    flush()
    return chain.with_elements(elements), parts


def _state(u, f):
    """[w, psi, M, V] from u = [w, psi] and f = [V, M] (each (2, mult))."""
    return np.concatenate([u, f[1:2], f[0:1]], axis=0)


def _partial_states(piece, lap, z0, xs):
    """States at distances ``xs`` from the start of a member piece, from its start state."""
    xs = np.asarray(xs, dtype=float)
    out = [z0] * len(xs)
    pos = np.flatnonzero(xs > 0)
    if pos.size:
        terms = piece.field_terms(lap)
        T = batched_transfer([terms] * pos.size, list(xs[pos]))[:, 0]
        for i, t in zip(pos, T):
            out[i] = t @ z0
    return out


def _solve_modes(chain, omega, mult, points, normalize, rng):
    comp, parts = _computational_chain(chain, omega)
    n_st = comp.n_stations
    lap_s = Laplace.from_omega(np.array([omega * (1.0 + _SHIFT)]))
    loads = {k: rng.standard_normal((1, 2, mult)) for k in range(1, n_st - 1)}
    if not loads:
        loads = {0: rng.standard_normal((1, 2, mult))}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        us, fs = solve(comp, lap_s, loads=loads, nrhs=mult)
    lap = Laplace.from_omega(np.array([omega]))
    grids = {}        # original member k -> (grid, states)
    after = {}        # original element k -> state just after it
    for j, (el, plist) in enumerate(zip(comp.elements, parts)):
        f = fs[j][0] if (j == 0 or j not in loads) else fs[j][0] - loads[j][0]
        z = _state(us[j][0], f)
        if j == 0:
            after[0] = z
        if not isinstance(el, Member):
            k = plist[0][0]
            if isinstance(el, (Pin, Support)):
                after[k] = _state(us[j + 1][0], fs[j + 1][0])
            else:
                after[k] = el.transfer(lap)[0] @ z
            continue
        for k, xs, piece in plist:
            orig = chain.elements[k - 1]
            L = orig.length
            if k not in grids:
                nq = max(points - 1, int(math.ceil(_phase(orig, omega) / _QUAD_PHASE)))
                nq = (points - 1) * int(math.ceil(nq / (points - 1)))
                nq = nq if nq % 4 == 0 else nq * (4 // math.gcd(nq, 4))
                grids[k] = (np.linspace(0.0, L, nq + 1), [None] * (nq + 1))
            grid, states = grids[k]
            pts = [i for i, x in enumerate(grid)
                   if states[i] is None and xs - 1e-12 * L <= x <= xs + piece.length + 1e-12 * L]
            for i, v in zip(pts, _partial_states(piece, lap, z, [grid[i] - xs for i in pts])):
                states[i] = v
            z = piece.transfer(lap)[0] @ z
            if abs(xs + piece.length - L) <= 1e-12 * L:
                after[k] = z
    # P points per member; the station after every other element
    xs_all, el_all, Z = [0.0], [0], [after[0]]
    x0 = chain.station_positions()
    for k, el in enumerate(chain.elements, start=1):
        if k in grids:
            grid, states = grids[k]
            step = (len(grid) - 1) // (points - 1)
            for i in range(step, len(grid), step):
                xs_all.append(x0[k - 1] + grid[i])
                el_all.append(k)
                Z.append(states[i])
        else:
            xs_all.append(x0[k])
            el_all.append(k)
            Z.append(after[k])
    Z = np.stack(Z)                                   # (p, 4, mult)
    C = np.eye(mult)
    if mult > 1:
        # orthonormal in the kinetic-energy (mass) inner product, by polarization
        def tstar(vec):
            return _energies(chain, grids, after, lambda z: z @ vec)[1]
        G = np.empty((mult, mult))
        eye = np.eye(mult)
        for i in range(mult):
            for j in range(mult):
                G[i, j] = 0.25 * (tstar(eye[i] + eye[j]) - tstar(eye[i] - eye[j]))
        vals, vecs = np.linalg.eigh(G)
        C = vecs / np.sqrt(np.clip(vals, 1e-300, None))
    shapes = []
    for j in range(mult):
        vec = C[:, j]
        U, T = _energies(chain, grids, after, lambda z: z @ vec)
        zz = np.stack([z @ vec for z in Z])           # (p, 4)
        w = zz[:, 0]
        i_max = int(np.argmax(np.abs(w)))
        if normalize == "mass":
            factor = (np.sign(w[i_max]) or 1.0) / math.sqrt(2.0 * T)
        else:
            factor = 1.0 / w[i_max] if w[i_max] != 0 else 1.0
        zz = zz * factor
        rayleigh = math.sqrt(U / T) if T > 0 and U >= 0 else float("nan")
        shapes.append(ModeShape(number=0, omega=omega, x=np.array(xs_all),
                                element=np.array(el_all), w=zz[:, 0], psi=zz[:, 1],
                                M=zz[:, 2], V=zz[:, 3], rayleigh_omega=rayleigh,
                                normalization=normalize))
    return shapes


def _energies(chain, grids, after, col):
    """Strain energy ``U`` and reference kinetic energy ``T*`` of one shape.

    ``col(z)`` extracts the shape from a state ``(4, mult)``. Members are integrated
    by composite Boole quadrature on their grids (error O(h^6)).
    """
    U = 0.0
    T = 0.0
    for k, el in enumerate(chain.elements, start=1):
        zb = col(after[k])
        za = col(after[k - 1])
        if isinstance(el, Member):
            grid, states = grids[k]
            Z = np.array([col(z) for z in states])
            h = grid[1] - grid[0]
            nq = len(grid) - 1
            wts = np.zeros(nq + 1)
            for g in range(0, nq, 4):
                wts[g:g + 5] += np.array([7.0, 32.0, 12.0, 32.0, 7.0]) * (2.0 * h / 45.0)
            kga = getattr(el, "kGA", math.inf)
            rhoI = getattr(el, "rotary_inertia_per_length", 0.0)
            fU = Z[:, 2] ** 2 / el.EI + (Z[:, 3] ** 2 / kga if math.isfinite(kga) else 0.0)
            fT = el.mass_per_length * Z[:, 0] ** 2 + rhoI * Z[:, 1] ** 2
            U += 0.5 * float(np.sum(wts * fU))
            T += 0.5 * float(np.sum(wts * fT))
        elif isinstance(el, PointMass):
            T += 0.5 * (el.mass * zb[0] ** 2 + el.inertia * zb[1] ** 2)
        elif isinstance(el, RigidBody):
            wcg = za[0] + el.cg * za[1]
            T += 0.5 * (el.mass * wcg**2 + el.inertia_cg * za[1] ** 2)
        elif isinstance(el, GroundSpring):
            U += 0.5 * (el.k * zb[0] ** 2 + el.k_rot * zb[1] ** 2)
        elif isinstance(el, Hinge):
            U += 0.5 * el.k_rot * (zb[1] - za[1]) ** 2
    return U, T
