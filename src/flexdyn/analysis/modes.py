"""Mode shapes of chains: the state along the arm for each natural frequency.

Method. For a certified natural frequency ``omega_k`` (multiplicity ``m``), every
member is divided into pieces of wave phase at most one (no piece matrix near a pole).
The exact forced response to ``m`` random load patterns at ``omega_k (1 + 1e-11)`` is one
global solve (two sweeps meeting at an interior node, then back-substitution,
:func:`flexdyn.tmm.program.solve`), so its resonant part -- the mode, amplified by
1e11 -- is consistent at every station, even for modes confined to one span.
Contamination by other modes is about ``1e-11 / (relative gap)``. ``m > 1`` returns
an orthonormal basis of the eigenspace (in the kinetic-energy inner product). Inside a
member the state follows from the piece's exact transfer matrix.

Verification. Each mode's Rayleigh quotient, ``omega_R^2 = U / T*``, with the strain and
reference kinetic energies of every operation derived from its own dynamic stiffness
(:meth:`flexdyn.tmm.ops.Op.energies`: members, masses, springs, joints with motor and
shaft, parallel elements), is compared with the certified frequency; a mode is
*verified* only if they agree to :data:`VERIFY_RTOL`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from flexdyn.analysis.frequencies import NaturalFrequencies, natural_frequencies
from flexdyn.errors import InputError
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.ops import Uniform
from flexdyn.tmm.program import geometry, replace_ops, solve

__all__ = ["mode_shapes", "ModeShape", "ModeShapes", "VERIFY_RTOL"]

_SHIFT = 1e-11         # relative distance of the solve from the certified eigenvalue
#: a mode is verified when its Rayleigh frequency agrees with the certified one to this
VERIFY_RTOL = 1e-6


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
        Arc length along the chain (m); points of zero-length elements repeat ``x``.
    element : ndarray (p,) of int
        Element each point belongs to (1-based; 0 = left end).
    w, psi, M, V : ndarray (p,)
        The bending state in the x-z plane (conventions of :mod:`flexdyn.tmm`).
    rayleigh_omega : float
        Frequency from the mode's Rayleigh quotient (verification).
    normalization : str
        ``max`` (largest deflection 1) or ``mass`` (modal mass 1 kg).
    state : ndarray (p, 2d)
        Local state at every point, public order (``state_names``).
    position, displacement : ndarray (p, 3) or None
        Undeformed positions and translations, global (frames and spatial chains).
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
    state: np.ndarray | None = None
    state_names: tuple = ()
    position: np.ndarray | None = None
    displacement: np.ndarray | None = None

    @property
    def rayleigh_error(self) -> float:
        """Relative difference of the Rayleigh frequency from the certified one."""
        return abs(self.rayleigh_omega - self.omega) / self.omega

    @property
    def verified(self) -> bool:
        """True if the Rayleigh quotient confirms the certified frequency."""
        return bool(np.isfinite(self.rayleigh_error) and self.rayleigh_error <= VERIFY_RTOL)

    def to_dict(self) -> dict:
        extra = {}
        if self.position is not None:
            extra = {"position": self.position.tolist(),
                     "displacement": self.displacement.tolist()}
        if self.state is not None:
            extra.update({"state_names": list(self.state_names), "state": self.state.tolist()})
        return {**extra, "mode": self.number, "omega": self.omega,
                "hz": self.omega / (2 * math.pi),
                "x": self.x.tolist(), "element": self.element.tolist(), "w": self.w.tolist(),
                "psi": self.psi.tolist(), "M": self.M.tolist(), "V": self.V.tolist(),
                "normalization": self.normalization,
                "verification": {"rayleigh_omega": self.rayleigh_omega,
                                 "relative_difference": self.rayleigh_error,
                                 "verified": self.verified,
                                 "tolerance": VERIFY_RTOL}}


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
        Largest deflection equal to one (positive), or unit modal mass.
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
        first = int(np.searchsorted(frequencies.lower, frequencies.lower[number - 1]))
        cluster = frequencies.omega[first:first + mult]
        if mult > 1 and np.ptp(cluster) > 1e-9 * omega:
            # a certified cluster of distinct eigenvalues: each mode on its own
            first, mult = number - 1, 1
        key = (first, mult)
        if key not in done:
            done[key] = _solve_modes(chain, omega, mult, points, normalize, rng)
        shapes = done[key]
        out.append(replace(shapes[min(number - 1 - first, mult - 1)], number=number))
    return ModeShapes(modes=tuple(out), frequencies=frequencies, model_name=chain.name)


def _fine(prog, omega):
    """Members cut into pieces of phase at most one at ``omega``; the node map."""
    lap = Laplace.from_omega(np.array([omega * 1.05]))

    def pieces(op):
        if isinstance(op, Uniform) and op.splittable:
            p = max(1, int(math.ceil(op.phase(lap))))
            h = op.clamped_bound(lap)
            if math.isfinite(h):
                p = max(p, int(math.ceil(op.length / h)))
            return [op.with_length(op.length / p)] * p
        return [op]

    return replace_ops(prog, pieces)


def _solve_modes(chain, omega, mult, points, normalize, rng):
    prog = chain.program
    K = prog.kind
    d = K.d
    fine, nmap = _fine(prog, omega)
    n = fine.n_ops
    loads = {j: rng.standard_normal((1, d, mult)) for j in range(1, n)} or \
        {0: rng.standard_normal((1, d, mult))}
    lap_s = Laplace.from_omega(np.array([omega * (1.0 + _SHIFT)]))
    with np.errstate(all="ignore"):
        us, fs = solve(fine, lap_s, loads=loads, nrhs=mult)
    lap = Laplace.from_omega(np.array([omega]))
    U = [u[0] for u in us]                            # (d, mult) at every fine node
    Fr = [fs[j][0] - (loads[j][0] if (j in loads and j > 0) else 0.0) for j in range(n + 1)]
    Z = [np.concatenate([U[j], Fr[j]]) for j in range(n + 1)]   # right side of node j
    samples = _samples(chain, prog, fine, nmap, Z, lap, points)
    C = np.eye(mult)
    if mult > 1:
        # orthonormal in the kinetic-energy (mass) inner product, by polarization
        eye = np.eye(mult)
        G = np.empty((mult, mult))
        for i in range(mult):
            for j in range(mult):
                G[i, j] = 0.25 * (_energies(fine, omega, U, eye[i] + eye[j])[1]
                                  - _energies(fine, omega, U, eye[i] - eye[j])[1])
        vals, vecs = np.linalg.eigh(G)
        C = vecs / np.sqrt(np.clip(vals, 1e-300, None))
    geo = geometry(fine) if K.axial is not None else None
    plane = K.bending[0]
    shapes = []
    for m in range(mult):
        vec = C[:, m]
        Uen, Ten = _energies(fine, omega, U, vec)
        zz = np.stack([z @ vec for (_, _, _, _, z) in samples])        # (p, 2d) [u; f]
        pos = disp = None
        if geo is not None:
            pos, disp = [], []
            for (node, t, _, _, z) in samples:
                p0, Rg = geo[node]
                pos.append(p0 + Rg[:, 0] * t)
                disp.append(Rg[:, list(K.t3)] @ (z @ vec)[list(K.translations)])
            pos, disp = np.array(pos), np.array(disp)
            amp_i = np.linalg.norm(disp, axis=1)
            i_max = int(np.argmax(amp_i))
            big = disp[i_max][np.argmax(np.abs(disp[i_max]))]
            scale = (np.sign(big) or 1.0) * (amp_i[i_max] or 1.0)
        else:
            w = zz[:, plane.w]
            i_max = int(np.argmax(np.abs(w)))
            scale = w[i_max] if w[i_max] != 0 else 1.0
        if normalize == "mass":
            scale = math.copysign(math.sqrt(2.0 * Ten), scale) if Ten > 0 else 1.0
        zz = zz / scale
        if disp is not None:
            disp = disp / scale
        rayleigh = math.sqrt(Uen / Ten) if Ten > 0 and Uen >= 0 else float("nan")
        sgn = plane.sign
        shapes.append(ModeShape(
            number=0, omega=omega, x=np.array([s[2] for s in samples]),
            element=np.array([s[3] for s in samples]), w=zz[:, plane.w],
            psi=sgn * zz[:, plane.psi], M=sgn * zz[:, d + plane.psi], V=zz[:, d + plane.w],
            rayleigh_omega=rayleigh, normalization=normalize,
            state=zz[:, list(K.public)], state_names=K.public_names, position=pos,
            displacement=disp))
    return shapes


def _samples(chain, prog, fine, nmap, Z, lap, points):
    """``(fine node, distance from it, arc length, element, z)`` at the sample points.

    ``points`` per member (both ends included), one point after each other element.
    """
    K = prog.kind
    x0 = np.concatenate([[0.0], np.cumsum([el.length for el in chain.elements])])
    out = [(0, 0.0, 0.0, 0, Z[0])]
    for k, el in enumerate(chain.elements, start=1):
        a, b = prog.nodes[k - 1], prog.nodes[k]       # element k's operations a..b-1
        fa, fb = nmap[a], nmap[b]
        member_ops = [j for j in range(fa, fb) if isinstance(fine.ops[j], Uniform)]
        if not member_ops or el.length == 0:
            out.append((fb, 0.0, x0[k], k, _left_state(Z, fine, fb)))
            continue
        starts = np.concatenate([[0.0], np.cumsum([fine.ops[j].length for j in range(fa, fb)])])
        for t in np.linspace(0.0, el.length, points)[1:]:
            j = fa + int(min(np.searchsorted(starts, t, side="left") - 1, fb - fa - 1))
            j = max(j, fa)
            while not isinstance(fine.ops[j], Uniform) and j + 1 < fb:
                j += 1
            dt = t - starts[j - fa]
            op = fine.ops[j]
            if dt <= 1e-12 * el.length:
                z = Z[j]
            else:
                z = op.with_length(dt).transfer(lap, K)[0] @ Z[j]
            out.append((j, dt, x0[k - 1] + t, k, z))
    return out


def _left_state(Z, fine, node):
    """State at a node as reported after an element (the right side of the node)."""
    return Z[node]


def _energies(fine, omega, U, vec):
    """Strain and reference kinetic energy of one shape (all operations' own terms)."""
    K = fine.kind
    Ut = Tt = 0.0
    cache = {}
    for j, op in enumerate(fine.ops):
        ua, ub = U[j] @ vec, U[j + 1] @ vec
        key = id(op)
        u_, t_ = _op_energy(op, K, omega, ua, ub, cache, key)
        Ut += u_
        Tt += t_
    return Ut, Tt


def _op_energy(op, K, omega, ua, ub, cache, key):
    x = op.energy_dofs(K, ua, ub)
    if x is None:
        return 0.0, 0.0
    if key not in cache:
        from flexdyn.tmm.ops import s2_derivative

        cache[key] = s2_derivative(lambda lap: op.dynamic(lap, K)[0], omega)
    P, Ps2 = cache[key]
    s2 = -omega * omega
    return 0.5 * float(x @ (P - s2 * Ps2) @ x), 0.5 * float(x @ Ps2 @ x)
