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
from flexdyn.model.elements import GroundSpring, Hinge, Member, PointMass, RigidBody
from flexdyn.tmm.chainsweep import solve
from flexdyn.tmm.laplace import Laplace

__all__ = ["mode_shapes", "ModeShape", "ModeShapes"]

_LAMBDA_PIECE = 0.5
_SHIFT = 1e-11        # relative distance of the solve from the certified eigenvalue   # fine pieces: lambda = h (rhoA omega^2/EI)^(1/4) at most this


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

    @property
    def rayleigh_error(self) -> float:
        """Relative difference of the Rayleigh frequency from the certified one."""
        return abs(self.rayleigh_omega - self.omega) / self.omega

    def to_dict(self) -> dict:
        return {"mode": self.number, "omega": self.omega, "hz": self.omega / (2 * math.pi),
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
        """Draw the deformed arm for each mode (:func:`flexdyn.plotting.tmm.mode_shapes`)."""
        from flexdyn.plotting import tmm as P

        return P.mode_shapes(self, **kw)


def _fine_pieces(el, omega, points):
    if not isinstance(el, Member):
        return 1, 1
    lam = el.length * (el.mass_per_length * omega**2 / el.EI) ** 0.25
    sub = max(1, int(math.ceil(lam / (_LAMBDA_PIECE * (points - 1)))))
    sub = max(sub, int(math.ceil(el.pieces_for(omega * 1.05) / (points - 1))))
    sub = 4 * int(math.ceil(sub / 4))                # groups of four: Boole's rule
    return (points - 1) * sub, sub


def _energies(chain, w, psi, M, V):
    """Strain energy U and reference kinetic energy T* (per unit omega^2) of one shape."""
    U = 0.0
    T = 0.0
    k = 0
    els = chain.elements
    i = 0
    while i < len(els):
        el = els[i]
        if isinstance(el, Member):
            # run of identical pieces: composite quadrature
            j = i
            while j < len(els) and els[j] is el or (j < len(els) and els[j] == el):
                j += 1
            npieces = j - i
            h = el.length
            a, b = i, j                    # stations a..b
            s = slice(a, b + 1)
            kga = getattr(el, "kGA", math.inf)
            rhoI = getattr(el, "rotary_inertia_per_length", 0.0)
            fU = M[s] ** 2 / el.EI + (V[s] ** 2 / kga if math.isfinite(kga) else 0.0)
            fT = el.mass_per_length * w[s] ** 2 + rhoI * psi[s] ** 2
            if npieces % 4 == 0:
                # composite Boole (Simpson with one Richardson step), error O(h^6)
                wts = np.zeros(npieces + 1)
                for g in range(0, npieces, 4):
                    wts[g:g + 5] += np.array([7.0, 32.0, 12.0, 32.0, 7.0]) * (2.0 * h / 45.0)
            elif npieces % 2 == 0:
                wts = np.ones(npieces + 1)
                wts[1:-1:2], wts[2:-1:2] = 4.0, 2.0
                wts *= h / 3.0
            else:
                wts = np.full(npieces + 1, h)
                wts[[0, -1]] = h / 2.0
            U += 0.5 * float(np.sum(wts * fU))
            T += 0.5 * float(np.sum(wts * fT))
            i = j
            continue
        kk = i + 1                          # station after the element
        if isinstance(el, PointMass):
            T += 0.5 * (el.mass * w[kk] ** 2 + el.inertia * psi[kk] ** 2)
        elif isinstance(el, RigidBody):
            wcg = w[kk - 1] + el.cg * psi[kk - 1]
            T += 0.5 * (el.mass * wcg**2 + el.inertia_cg * psi[kk - 1] ** 2)
        elif isinstance(el, GroundSpring):
            U += 0.5 * (el.k * w[kk] ** 2 + el.k_rot * psi[kk] ** 2)
        elif isinstance(el, Hinge):
            U += 0.5 * el.k_rot * (psi[kk] - psi[kk - 1]) ** 2
        i += 1
    del k
    return U, T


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
            done[key] = _solve_modes(chain, omega, mult, points, normalize, rng)
        shapes = done[key]
        out.append(_with_number(shapes[min(number - 1 - first, mult - 1)], number))
    return ModeShapes(modes=tuple(out), frequencies=frequencies, model_name=chain.name)


def _with_number(shape, number):
    return ModeShape(number=number, omega=shape.omega, x=shape.x, element=shape.element,
                     w=shape.w, psi=shape.psi, M=shape.M, V=shape.V,
                     rayleigh_omega=shape.rayleigh_omega, normalization=shape.normalization)


def _solve_modes(chain, omega, mult, points, normalize, rng):
    plan = [_fine_pieces(el, omega, points) for el in chain.elements]
    fine, where = chain.refined([p for p, _ in plan])
    n_st = fine.n_stations
    # forced response just above the eigenvalue, one random load pattern per mode
    lap = Laplace.from_omega(np.array([omega * (1.0 + _SHIFT)]))
    loads = {k: rng.standard_normal((1, 2, mult)) for k in range(n_st)}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        us, fs = solve(fine, lap, loads=loads, nrhs=mult)
    u = np.stack([x[0] for x in us])       # (n_st, 2, mult)
    f = np.stack([x[0] for x in fs])
    scale = np.max(np.abs(u))
    u, f = u / scale, f / scale
    X = u.reshape(n_st * 2, mult)
    _, sv, vt = np.linalg.svd(X, full_matrices=False)
    C = vt.T / sv
    u = np.einsum("skm,mj->skj", u, C)
    f = np.einsum("skm,mj->skj", f, C)
    if mult > 1:
        # mass-orthonormal basis of the eigenspace (Gram matrix of T* by polarization)
        def tstar(a):
            return _energies(fine, a[:, 0], a[:, 1], a[:, 1] * 0, a[:, 1] * 0)[1]
        G = np.empty((mult, mult))
        for i in range(mult):
            for j in range(mult):
                G[i, j] = 0.25 * (tstar(u[:, :, i] + u[:, :, j]) - tstar(u[:, :, i] - u[:, :, j]))
        vals, vecs = np.linalg.eigh(G)
        C2 = vecs / np.sqrt(np.clip(vals, 1e-300, None))
        u = np.einsum("skm,mj->skj", u, C2)
        f = np.einsum("skm,mj->skj", f, C2)
    # sample P points per member, every station for other elements
    keep = []
    k = 0
    for (pieces, sub), el in zip(plan, chain.elements):
        if k == 0:
            keep.append(0)
        keep.extend(range(k + sub, k + pieces + 1, sub))
        k += pieces
    keep = np.array(keep)
    x_all = fine.station_positions()
    elem = np.array([where[i][0] for i in keep])
    shapes = []
    for j in range(mult):
        w, psi, V, M = u[:, 0, j], u[:, 1, j], f[:, 0, j], f[:, 1, j]
        U, T = _energies(fine, w, psi, M, V)
        rayleigh = math.sqrt(U / T) if T > 0 and U >= 0 else float("nan")
        if normalize == "mass":
            factor = 1.0 / math.sqrt(2.0 * T)
        else:
            i_max = int(np.argmax(np.abs(w))) if np.max(np.abs(w)) > 0 else int(
                np.argmax(np.abs(psi)))
            ref = w[i_max] if np.max(np.abs(w)) > 0 else psi[i_max]
            factor = 1.0 / ref
        if normalize == "mass":
            i_max = int(np.argmax(np.abs(w)))
            factor *= np.sign(w[i_max]) or 1.0
        shapes.append(ModeShape(number=0, omega=omega, x=x_all[keep], element=elem,
                                w=w[keep] * factor, psi=psi[keep] * factor,
                                M=M[keep] * factor, V=V[keep] * factor,
                                rayleigh_omega=rayleigh, normalization=normalize))
    return shapes
