"""Modal state-space models: certified eigenvalues, exact residues, a static correction.

For inputs ``j`` (forces or couples at stations) and outputs ``i`` (state variables at
stations) the exact transfer matrix has the Laurent/partial-fraction form

    H(s) = R_2 / s^2 + R_1 / s  +  sum_k [ R_k / (s - s_k) + conj ]  +  (regular part)

(Book 1976: "the information obtained is identical to that contained in a model in
modal coordinates"). The eigenvalues ``s_k`` are certified
(:func:`flexdyn.analysis.frequencies.natural_frequencies` for undamped chains, with
exact multiplicities; :func:`flexdyn.analysis.eigenvalues.eigenvalues` otherwise).
Every coefficient is a contour integral of the exact frequency response on a circle
(trapezoidal rule: exponentially accurate, error ``~ (r/d)^N`` for ``N`` points, radius
``r`` and distance ``d`` to the next singularity):

* residue of a root ``s_k`` of multiplicity ``mu``: ``R_k = (1/2 pi i) oint H ds`` -- the
  *whole* residue matrix of the root, of rank ``<= mu``. It is split over the root's
  modes by its singular value decomposition, ``R_k = sum_{j<=rank} c_j b_j^T``: one
  block of states per rank-one term (a root of multiplicity two seen by one input and
  one output is one block, not two blocks with the full residue each);
* the Laurent coefficients at ``s = 0``: ``R_2 = (1/2 pi i) oint s H ds``,
  ``R_1 = (1/2 pi i) oint H ds`` and the constant term ``a_0 = (1/2 pi i) oint H/s ds``
  on a circle around the origin inside the lowest flexible root. ``a_0`` is the
  flexibility with the rigid-body modes taken out, obtained without subtracting two
  large numbers (evaluating ``H`` near ``s = 0`` and removing ``R_2/s^2`` cancels all
  its digits when a rigid-body mode is present);
* static correction (the truncated modes' contribution at ``s = 0``):
  ``D = a_0 - H_kept(0)`` with ``H_kept(0) = -C_f A_f^{-1} B_f`` of the kept flexible
  blocks (the rigid block has no constant term).

Realization (block diagonal; ``state_roles`` names each state):

* rigid-body part: ``x_r' = v_r``, ``v_r' = B_r u``, ``y = R_2 B_r^T x_r + R_1 B_r^T v_r``
  with ``B_r`` an orthonormal basis of the row space of ``[R_2; R_1]``
  (``C (sI - A)^{-1} B = R_2/s^2 + R_1/s`` exactly);
* an undamped root ``s = i omega`` (real ``P = 2 i omega R = c b^T``): states
  ``[omega q, q']`` with ``q'' + omega^2 q = b^T u``, ``y = c q`` (``c b^T / (s^2 + omega^2)``);
* a damped complex root ``sigma + i omega``: ``A = [[sigma, -omega], [omega, sigma]]``,
  ``B = [Re b^T; Im b^T]``, ``C = [2 Re c, -2 Im c]``; a real root one state.

Units are SI: the inputs' and outputs' own units (``flexdyn.analysis.frf.UNITS``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexdyn.analysis.frf import frequency_response
from flexdyn.errors import InputError, NumericalError

__all__ = ["modal_model", "ModalModel", "pencil_zeros"]

_CIRCLE = 32      # points on a residue circle
_CIRCLE0 = 64     # points on the circle around s = 0
_RANK_TOL = 1e-9  # singular values below this fraction of the largest are zero


@dataclass(frozen=True)
class ModalModel:
    """A real modal state-space model and how it was built.

    Attributes
    ----------
    A, B, C, D : ndarray
        ``x' = A x + B u``, ``y = C x + D u``; ``D`` is the static correction (zero without).
    eigenvalues : ndarray complex
        The distinct roots kept (closed upper half plane, ascending ``|s|``; conjugates
        implied). Rigid-body modes are counted in ``rigid_body_modes``, not listed.
    multiplicity : ndarray of int
        Multiplicity of each root (certified count).
    residues : ndarray (n_roots, n_out, n_in) complex
        The residue matrix of each root.
    inputs, outputs : tuple of str
    rigid_body_modes : int
        Zero-frequency modes of the structure.
    truncation : float
        Largest ``|s|`` of the kept roots (rad/s).
    next_root : float
        ``|s|`` (rad/s) of the first root that was not kept, or a lower bound of it
        (``inf`` when unknown).
    static_correction : bool
    state_roles : tuple of str
        Per state: ``rigid``, ``rigid_rate`` or ``flexible``.
    state_root : ndarray of int
        Per state: index into ``eigenvalues`` (``-1`` for the rigid-body states).
    source : str
        How the coefficients were obtained.
    residual_s2 : ndarray (n_out, n_in) or None
        ``s^2`` Taylor coefficient at ``s = 0`` of ``H - H_model`` (the modes left out, beyond
        the static correction): :meth:`error_estimate`.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    eigenvalues: np.ndarray
    residues: np.ndarray
    inputs: tuple
    outputs: tuple
    rigid_body_modes: int
    truncation: float
    model_name: str = "model"
    multiplicity: np.ndarray | None = None
    static_correction: bool = True
    state_roles: tuple = ()
    state_root: np.ndarray | None = None
    next_root: float = float("inf")
    source: str = ""
    state_names: tuple = ()
    undamped: bool = False
    residual_s2: np.ndarray | None = None
    error_floor: float = 0.0

    # ------------------------------------------------------------ construction
    @classmethod
    def from_residues(cls, *, roots, residues, inputs, outputs, rigid=None, D=None,
                      multiplicity=None, undamped=False, rigid_body_modes=0,
                      next_root=float("inf"), model_name="model", static_correction=None,
                      source="") -> "ModalModel":
        """Realize ``rigid + sum_k R_k/(s - s_k) + conj + D`` (see the module docstring).

        Parameters
        ----------
        roots : array_like complex (n,)
            Distinct roots, ``Im >= 0``.
        residues : array_like complex (n, p, m)
        inputs, outputs : sequence of str
        rigid : tuple (R2, R1) of (p, m) arrays, optional
            Laurent coefficients of the pole at ``s = 0``.
        D : array_like (p, m), optional
            Feedthrough (static correction).
        multiplicity : array_like of int, optional
            Bounds the rank of each residue (default 1 for every root).
        undamped : bool
            The roots are ``i omega`` and ``2 i omega R`` is real: second-order blocks.
        """
        inputs, outputs = tuple(inputs), tuple(outputs)
        p, m = len(outputs), len(inputs)
        roots = np.asarray(roots, dtype=complex).reshape(-1)
        res = np.asarray(residues, dtype=complex).reshape(roots.size, p, m)
        mult = np.ones(roots.size, int) if multiplicity is None else \
            np.asarray(multiplicity, int).reshape(-1)
        blocks, roles, owner, names = [], [], [], []
        if rigid is not None:
            blk = _rigid_block(np.real(rigid[0]), np.real(rigid[1]), m)
            if blk is not None:
                blocks.append(blk)
                q = blk[0].shape[0] // 2
                roles += ["rigid"] * q + ["rigid_rate"] * q
                owner += [-1] * (2 * q)
                names += [f"r{j + 1}" for j in range(q)] + [f"r{j + 1}_dot" for j in range(q)]
        # residues negligible at s = 0 against the largest: modes not seen by these I/O
        weight = np.array([np.max(np.abs(R)) / max(abs(v), 1e-300) for v, R in zip(roots, res)]) \
            if roots.size else np.zeros(0)
        wmax = float(np.max(weight)) if weight.size else 0.0
        for k, (v, R) in enumerate(zip(roots, res)):
            if wmax == 0.0 or weight[k] <= 1e-14 * wmax:
                continue
            terms = _root_blocks(v, R, int(mult[k]), undamped)
            for j, (a, b, c) in enumerate(terms):
                blocks.append((a, b, c))
                roles += ["flexible"] * a.shape[0]
                owner += [k] * a.shape[0]
                tag = f"{k + 1}" + (chr(ord("a") + j) if len(terms) > 1 else "")
                names += ([f"wq{tag}", f"q{tag}_dot"] if undamped else
                          [f"z{tag}"] if a.shape[0] == 1 else [f"z{tag}_re", f"z{tag}_im"])
        A, B, C = _assemble(blocks, p, m)
        Dm = np.zeros((p, m)) if D is None else np.real(np.asarray(D, dtype=complex)).reshape(p, m)
        return cls(A=A, B=B, C=C, D=Dm, eigenvalues=roots, residues=res, inputs=inputs,
                   outputs=outputs, rigid_body_modes=int(rigid_body_modes),
                   truncation=float(np.max(np.abs(roots))) if roots.size else 0.0,
                   model_name=model_name, multiplicity=mult,
                   static_correction=bool(D is not None if static_correction is None
                                          else static_correction),
                   state_roles=tuple(roles), state_root=np.array(owner, int),
                   next_root=float(next_root), source=source, state_names=tuple(names),
                   undamped=bool(undamped))

    # --------------------------------------------------------------- queries
    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def frequencies(self) -> np.ndarray:
        """``|s_k|`` of the kept roots (rad/s), repeated by multiplicity."""
        return np.repeat(np.abs(self.eigenvalues), self._mult())

    @property
    def damping_ratios(self) -> np.ndarray:
        """``-Re s_k / |s_k|`` of the kept roots, repeated by multiplicity."""
        v = self.eigenvalues
        z = np.where(np.abs(v) > 0, -v.real / np.where(np.abs(v) > 0, np.abs(v), 1.0), 0.0)
        return np.repeat(z, self._mult())

    def _mult(self):
        return np.ones(self.eigenvalues.size, int) if self.multiplicity is None \
            else self.multiplicity

    def states(self, role: str) -> np.ndarray:
        """Indices of the states of one role (``rigid``, ``rigid_rate``, ``flexible``)."""
        return np.array([i for i, r in enumerate(self.state_roles) if r == role], int)

    def statespace(self):
        """The model as a python-control ``StateSpace`` (with input/output/state labels)."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, inputs=list(self.inputs),
                          outputs=list(self.outputs), states=list(self.state_names))

    def response(self, omega=None, *, s=None) -> np.ndarray:
        """``H(s) = C (sI - A)^{-1} B + D`` at ``s`` (or ``i omega``), shape ``(n_s, n_out, n_in)``.

        Evaluated block by block (the blocks are 1x1, 2x2 and the rigid block), batched.
        """
        s = 1j * np.asarray(omega, dtype=float) if s is None else np.asarray(s, dtype=complex)
        s = s.reshape(-1)
        out = np.broadcast_to(self.D, (s.size,) + self.D.shape).astype(complex)
        for sl in _block_slices(self.A):
            a = self.A[sl, sl]
            q = a.shape[0]
            M = s[:, None, None] * np.eye(q)[None] - a[None]
            with np.errstate(divide="ignore", invalid="ignore"):
                X = np.linalg.solve(M, np.broadcast_to(self.B[sl], (s.size,) + self.B[sl].shape))
            out = out + self.C[:, sl][None] @ X
        return out

    def error_estimate(self, omega) -> np.ndarray:
        """Estimated ``|H - H_model|`` at ``omega`` (rad/s), shape ``(n, n_out, n_in)``.

        With the static correction the modes left out contribute
        ``sum_k P_k s^2 / (omega_k^2 (s^2 + omega_k^2))`` ~ ``residual_s2 s^2``, grown by the
        first of them: ``|residual_s2| omega^2 / (1 - (omega / next_root)^2)``. Without the
        static correction, ``|D_static|`` is the leading term and is not estimated here.
        ``error_floor`` adds the rounding level of the contour integrals (``1e-10`` of the
        largest ``|H|`` on the circle around ``s = 0``).
        """
        if self.residual_s2 is None:
            raise InputError("this model has no residual estimate (built without the "
                             "static correction)", item="error_estimate")
        w = np.asarray(omega, dtype=float).reshape(-1)
        grow = 1.0 / np.maximum(1.0 - (w / self.next_root) ** 2, 1e-300) \
            if np.isfinite(self.next_root) else np.ones(w.size)
        return np.abs(self.residual_s2)[None] * (w ** 2 * grow)[:, None, None] + self.error_floor

    def frd(self, omega):
        """python-control ``FRD`` of the model at ``omega`` (rad/s)."""
        import control

        H = self.response(omega)
        return control.frd(np.moveaxis(H, 0, -1), np.asarray(omega, dtype=float))

    def zeros(self, *, output: int = 0, input: int = 0) -> np.ndarray:
        """Transmission zeros of one channel (complex, sorted by real then imaginary part).

        For an undamped model ``H`` is a function of ``lambda = s^2`` only; its zeros are
        ``s = +/- sqrt(lambda_i)`` with ``lambda_i`` the invariant zeros of the
        first-order-in-``lambda`` realization (Rosenbrock pencil, :func:`pencil_zeros`),
        which keeps zero pairs exactly on the imaginary axis. Otherwise the pencil of ``(A, B, C, D)`` itself.
        """
        b = self.B[:, [input]]
        c = self.C[[output], :]
        d = self.D[[output]][:, [input]]
        if not self.undamped:
            z = pencil_zeros(self.A, b, c, d)
            return z[np.lexsort((z.imag, z.real))]
        # lambda-realization: rigid states -> pole at lambda = 0, modes -> -omega^2
        diag, bl, cl = [], [], []
        for sl in _block_slices(self.A):
            a = self.A[sl, sl]
            if self.state_roles[sl.start] == "rigid":   # [[0, I], [0, 0]]: R2 B^T / lambda
                r = a.shape[0] // 2
                for j in range(r):
                    diag.append(0.0)
                    bl.append(b[sl][r + j, 0])
                    cl.append(c[0, sl][j])
            else:                                        # [[0, w], [-w, 0]]
                w = a[0, 1]
                diag.append(-w * w)
                bl.append(b[sl][1, 0])
                cl.append(c[0, sl][0] * w)
        ref = max(max((abs(x) for x in diag), default=1.0), 1e-300)
        lam = pencil_zeros(np.diag(np.array(diag) / ref), np.array(bl)[:, None],
                           np.array(cl)[None, :] / ref, d) * ref
        out = []
        for v in lam:
            if abs(v.imag) <= 1e-12 * abs(v):
                v = v.real
                r = np.sqrt(abs(v))
                out += [r, -r] if v > 0 else [1j * r, -1j * r]
            else:
                r = np.sqrt(complex(v))
                out += [r, -r]
        out = np.array(out, dtype=complex)
        return out[np.lexsort((out.imag, out.real))]

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` as known exactly (kept roots and conjugates, rigid zeros)."""
        out = []
        for sl in _block_slices(self.A):
            a = self.A[sl, sl]
            if self.state_roles[sl.start] == "rigid":
                out += [0j] * a.shape[0]
            elif a.shape[0] == 1:
                out.append(complex(a[0, 0]))
            elif self.undamped:
                out += [1j * a[0, 1], -1j * a[0, 1]]
            else:
                out += [complex(a[0, 0], a[1, 0]), complex(a[0, 0], -a[1, 0])]
        return np.array(out, dtype=complex)

    def summary(self) -> str:
        lines = [f"{self.model_name}: modal model with {self.n_states} states, "
                 f"{int(np.sum(self._mult()))} modes (+{self.rigid_body_modes} rigid-body), "
                 f"truncated above |s| = {self.truncation:.6g} rad/s"
                 + (", static correction D" if self.static_correction else ", no static correction"),
                 f"inputs: {', '.join(self.inputs)}; outputs: {', '.join(self.outputs)}"]
        for s, mu in zip(self.eigenvalues, self._mult()):
            lines.append(f"  s = {s.real:.10g} {s.imag:+.10g}j" + (f"  (x{mu})" if mu > 1 else ""))
        if self.residual_s2 is not None and self.truncation > 0:
            w = 0.5 * self.truncation
            est = float(np.max(self.error_estimate([w])))
            lines.append(f"estimated truncation error |H - H_model| at half the truncation "
                         f"frequency ({w:.6g} rad/s): {est:.3e} (first mode left out at "
                         f"{self.next_root:.6g} rad/s)")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
                "D": self.D.tolist(), "inputs": list(self.inputs), "outputs": list(self.outputs),
                "states": list(self.state_names), "state_roles": list(self.state_roles),
                "eigenvalues": [[float(v.real), float(v.imag)] for v in self.eigenvalues],
                "multiplicity": [int(k) for k in self._mult()],
                "frequencies_hz": (np.abs(self.eigenvalues) / (2 * np.pi)).tolist(),
                "rigid_body_modes": self.rigid_body_modes, "truncation_rad_s": self.truncation,
                "static_correction": self.static_correction, "source": self.source}

    def save(self, path):
        """Write ``.npz`` (A, B, C, D, eigenvalues) or ``.json``."""
        path = Path(path)
        if path.suffix == ".json":
            from flexdyn.io.output import atomic_write_text

            atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")
        elif path.suffix == ".npz":
            np.savez(path, A=self.A, B=self.B, C=self.C, D=self.D, eigenvalues=self.eigenvalues,
                     multiplicity=self._mult())
        else:
            raise InputError(f"unknown model file type {path.suffix!r}; use .npz or .json",
                             item="FILE")

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


# ---------------------------------------------------------------------------- realization


def pencil_zeros(A, B, C, D, *, infinite_ratio: float = 1e10) -> np.ndarray:
    """Finite invariant zeros of a SISO ``(A, B, C, D)``: the finite generalized eigenvalues
    of the Rosenbrock pencil ``[[A, B], [C, D]] - lambda [[I, 0], [0, 0]]`` (QZ), after
    scaling ``B`` and ``C`` to unit norm. Eigenvalues beyond ``infinite_ratio (1 + max
    |eig A|)`` or with ``|beta| <= eps |alpha|`` are the zeros at infinity."""
    import scipy.linalg as sla

    A, B, C, D = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (A, B, C, D))
    n = A.shape[0]
    nb = np.linalg.norm(B) or 1.0
    nc = np.linalg.norm(C) or 1.0
    M = np.block([[A, B / nb], [C / nc, D / (nb * nc)]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    ab = sla.eig(M, N, right=False, homogeneous_eigvals=True)
    alpha, beta = ab[0], ab[1]
    scale = 1.0 + (np.max(np.abs(np.linalg.eigvals(A))) if n else 0.0)
    finite = np.abs(beta) > np.finfo(float).eps * np.abs(alpha)
    lam = np.full(alpha.shape, np.inf, dtype=complex)
    lam[finite] = alpha[finite] / beta[finite]
    z = lam[finite & (np.abs(lam) < infinite_ratio * scale)]
    tol = 1e3 * np.finfo(float).eps * np.maximum(1.0, np.abs(z))
    z = np.where(np.abs(z.imag) <= tol, z.real + 0j, z)
    return z[np.lexsort((z.imag, z.real))]


def _rigid_block(R2, R1, m):
    """``(A, B, C)`` of ``R2/s^2 + R1/s`` with the fewest states, or None if both vanish."""
    S = np.vstack([R2, R1])
    if not np.any(S):
        return None
    _, sv, vh = np.linalg.svd(S)
    r = int(np.sum(sv > _RANK_TOL * sv[0]))
    Br = vh[:r]                                    # (r, m), orthonormal rows
    A = np.zeros((2 * r, 2 * r))
    A[:r, r:] = np.eye(r)
    B = np.vstack([np.zeros((r, m)), Br])
    C = np.hstack([R2 @ Br.T, R1 @ Br.T])
    return A, B, C


def _split(R, mult):
    """Rank-one terms ``c_j b_j^T`` of ``R`` (at most ``mult`` of them)."""
    u, sv, vh = np.linalg.svd(R)
    if sv.size == 0 or sv[0] == 0:
        return []
    r = min(int(np.sum(sv > _RANK_TOL * sv[0])), max(mult, 1))
    return [(u[:, j] * np.sqrt(sv[j]), vh[j] * np.sqrt(sv[j])) for j in range(r)]


def _root_blocks(v, R, mult, undamped):
    """State blocks of one root (one per rank-one term of its residue)."""
    out = []
    if undamped:
        w = float(abs(v))
        P = 2j * w * R                              # c b^T / (s^2 + w^2), real
        if np.max(np.abs(P.imag)) > 1e-6 * max(np.max(np.abs(P.real)), 1e-300):
            raise NumericalError(f"the residue at s = {v:.6g} is not that of an undamped mode "
                                 f"(relative imaginary part {np.max(np.abs(P.imag)) / np.max(np.abs(P)):.1e})",
                                 status="residue-not-real")
        for c, b in _split(np.real(P), mult):
            out.append((np.array([[0.0, w], [-w, 0.0]]), np.vstack([np.zeros_like(b), b]),
                        np.column_stack([c / w, np.zeros_like(c)])))
        return out
    if abs(v.imag) <= 1e-12 * max(abs(v), 1e-300):
        for c, b in _split(np.real(R), mult):
            out.append((np.array([[v.real]]), b[None, :], c[:, None]))
        return out
    for c, b in _split(R, mult):
        out.append((np.array([[v.real, -v.imag], [v.imag, v.real]]), np.vstack([b.real, b.imag]),
                    np.column_stack([2 * c.real, -2 * c.imag])))
    return out


def _assemble(blocks, p, m):
    n = sum(a.shape[0] for a, _, _ in blocks)
    A, B, C = np.zeros((n, n)), np.zeros((n, m)), np.zeros((p, n))
    k = 0
    for a, b, c in blocks:
        q = a.shape[0]
        A[k:k + q, k:k + q] = a
        B[k:k + q] = b
        C[:, k:k + q] = c
        k += q
    return A, B, C


def _block_slices(A):
    """Slices of the diagonal blocks of a block-diagonal ``A`` (connected components)."""
    n = A.shape[0]
    out, start = [], 0
    while start < n:
        end = start + 1
        while True:
            nz = np.nonzero(A[start:end, end:])[1]
            nz2 = np.nonzero(A[end:, start:end])[0]
            reach = max(nz.max() + 1 if nz.size else 0, nz2.max() + 1 if nz2.size else 0)
            if reach == 0:
                break
            end += reach
        out.append(slice(start, end))
        start = end
    return out


# ---------------------------------------------------------------------------- the chain


def _undamped_counterpart(chain):
    """The chain without damping (each element's own :meth:`undamped`)."""
    return chain.undamped()


@dataclass(frozen=True)
class _Roots:
    values: np.ndarray          # distinct kept roots, Im >= 0
    multiplicity: np.ndarray
    rigid: int                  # rigid-body modes
    avoid: np.ndarray           # other singularities to keep the circles away from
    next_root: float            # |s| of the first root not kept (or a lower bound)
    boundary: tuple | None      # search rectangle of a damped chain
    source: str = field(default="")


def _group(values, multiplicity, lower=None, upper=None):
    """Distinct roots and their multiplicities from a list repeated by multiplicity.

    Entries that are equal (or whose certified enclosures overlap) are one root; its
    multiplicity is the larger of the count of entries and the reported multiplicity.
    """
    values = np.asarray(values, dtype=complex)
    vals, mult = [], []
    i = 0
    while i < values.size:
        j = i + 1
        while j < values.size and (values[j] == values[i] or abs(values[j] - values[i])
                                   <= 1e-12 * abs(values[i]) or
                                   (lower is not None and lower[j] <= upper[i])):
            j += 1
        vals.append(values[i])
        mult.append(max(j - i, int(multiplicity[i])))
        i = j
    return np.array(vals, dtype=complex), np.array(mult, int)


def _undamped_roots(chain, modes, omega_max):
    from flexdyn.analysis.frequencies import natural_frequencies

    if omega_max is not None:
        f = natural_frequencies(chain, omega_max=omega_max)
        vals, mult = _group(1j * f.omega, f.multiplicity, f.lower, f.upper)
        nxt = float(f.bound)
    else:
        try:
            f = natural_frequencies(chain, count=modes + 1)
        except (NumericalError, InputError):
            # a chain with fewer modes than requested (point elements only): all of them
            f = _all_frequencies(chain, modes + 1)
        vals, mult = _group(1j * f.omega, f.multiplicity, f.lower, f.upper)
        # keep whole roots until `modes` modes are kept
        kept, total = 0, 0
        while kept < vals.size and total < modes:
            total += mult[kept]
            kept += 1
        nxt = float(abs(vals[kept])) if kept < vals.size else float(f.bound)
        vals, mult = vals[:kept], mult[:kept]
    avoid = np.array([1j * nxt, -1j * nxt]) if np.isfinite(nxt) else np.zeros(0, complex)
    return _Roots(values=vals, multiplicity=mult, rigid=int(f.rigid_body_modes), avoid=avoid,
                  next_root=nxt, boundary=None, source=f.certificate)


def _all_frequencies(chain, count):
    from flexdyn.analysis.frequencies import natural_frequencies

    w = 10.0 * chain.frequency_scale()
    for _ in range(8):
        f = natural_frequencies(chain, omega_max=w)
        if f.omega.size >= count:
            break
        w *= 100.0
    return f


def _damped_roots(chain, modes, region, omega_max=None):
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.analysis.frequencies import natural_frequencies

    if region is None:
        if omega_max is not None:
            top = float(omega_max)
        else:
            ref = natural_frequencies(_undamped_counterpart(chain), count=modes or 6)
            top = 1.5 * float(ref.omega[-1])
        left = -top
        # Kelvin-Voigt damping: eigenvalues accumulate at s = -1/eta; stay to its right
        etas = [getattr(el, "kelvin_voigt", 0.0) for el in chain.elements]
        etas = [e for e in etas if e > 0]
        if etas:
            left = max(left, -0.5 / max(etas))
        region = (left, 0.05 * top, -0.0123 * top, top)
    ev = eigenvalues(chain, region=region)
    allv, allm = _group(ev.values, ev.multiplicity)
    scale = max(float(np.max(np.abs(allv))) if allv.size else 1.0, 1e-300)
    zero = np.abs(allv) <= 1e-9 * scale
    rigid = int(np.sum(allm[zero]) // 2)
    up = ~zero & (allv.imag >= 0)
    vals, mult = allv[up], allm[up]
    order = np.argsort(np.abs(vals), kind="stable")
    vals, mult = vals[order], mult[order]
    nxt = float("inf")
    if modes is not None:
        kept, total = 0, 0
        while kept < vals.size and total < modes:
            total += mult[kept]
            kept += 1
        if kept < vals.size:
            nxt = float(abs(vals[kept]))
        vals, mult = vals[:kept], mult[:kept]
    others = allv[~zero]
    return _Roots(values=vals, multiplicity=mult, rigid=rigid, avoid=np.concatenate(
        [others, np.conj(others)]), next_root=nxt, boundary=tuple(region),
        source="argument principle on the certified region "
               f"{tuple(float(x) for x in region)}")


def _radius(v, roots: _Roots):
    """A quarter of the distance from ``v`` to every other singularity (and the region edge)."""
    others = np.concatenate([roots.values, np.conj(roots.values), roots.avoid, [0.0]])
    d = np.abs(others - v)
    d = d[d > 1e-12 * max(abs(v), 1e-300)]
    r = 0.25 * float(np.min(d)) if d.size else 0.25 * abs(v)
    if roots.boundary is not None:
        a, b, c, e = roots.boundary
        edge = min(v.real - a, b - v.real, v.imag - c, e - v.imag)
        r = min(r, 0.5 * max(edge, 0.0)) if edge > 0 else r
    return r


def _sampler(chain, inputs, outputs):
    from flexdyn.analysis.ports import transfer

    def H(z):
        out = np.empty((z.size, len(outputs), len(inputs)), complex)
        for j, inp in enumerate(inputs):
            out[:, :, j] = transfer(chain, input=inp, outputs=outputs, s=z)
        if not np.all(np.isfinite(out)):
            raise NumericalError("the frequency response is not finite on a residue circle",
                                 status="singular-response")
        return out
    return H


def modal_model(chain, *, inputs, outputs, modes=None, omega_max=None, region=None,
                static_correction: bool = True) -> ModalModel:
    """Modal state-space model of ``chain`` from ``inputs`` to ``outputs``.

    Parameters
    ----------
    chain : Chain
    inputs : sequence of str
        ``"STATION:V"`` (force) or ``"STATION:M"`` (couple) (frames: their forces), or
        ``"joint[:K]"``: a joint's motor torque with its controller removed
        (:mod:`flexdyn.analysis.ports`; the model is then that of the opened chain).
    outputs : sequence of str
        ``"STATION:w|psi|M|V"`` (frames: their dofs and forces), or ``"joint[:K]"``
        (the joint angle).
    modes : int, optional
        Number of lowest flexible modes (by ``|s|``, counted with multiplicity) to keep;
        a multiple root is kept whole. Rigid-body modes are always kept.
    omega_max : float, optional
        Keep every mode below this frequency (rad/s) instead (undamped chains).
    region : tuple, optional
        Search rectangle ``(re_min, re_max, im_min, im_max)`` of a damped chain (default
        from the undamped counterpart).
    static_correction : bool
        Add the truncated modes' contribution at ``s = 0`` as ``D`` (module docstring).

    Returns
    -------
    ModalModel
    """
    inputs = (inputs,) if isinstance(inputs, str) else tuple(inputs)
    outputs = (outputs,) if isinstance(outputs, str) else tuple(outputs)
    if not inputs or not outputs:
        raise InputError("give at least one input and one output", item="modal_model")
    if modes is not None and (isinstance(modes, bool) or not isinstance(modes, (int, np.integer))
                              or modes < 1):
        raise InputError(f"modes must be a positive integer (got {modes!r})", item="--modes")
    if (modes is None) == (omega_max is None) and not chain.damped:
        raise InputError("give exactly one of modes and omega_max", item="modal_model")
    if omega_max is not None and not (np.isfinite(omega_max) and omega_max > 0):
        raise InputError(f"omega_max must be a positive number (got {omega_max!r})",
                         item="modal_model")
    from flexdyn.analysis.ports import input_port, open_chain, output_port

    in_ports = [input_port(chain, t, what="--input") for t in inputs]
    out_ports = [output_port(chain, t, what="--output") for t in outputs]
    chain = open_chain(chain, in_ports)
    undamped = not chain.damped
    if undamped:
        if region is not None:
            raise InputError("an undamped chain takes modes or omega_max, not a region",
                             item="region")
        roots = _undamped_roots(chain, int(modes) if modes is not None else None, omega_max)
    else:
        roots = _damped_roots(chain, modes, region, omega_max)
    if roots.values.size == 0 and roots.rigid == 0:
        raise NumericalError("no modes found", status="no-modes")
    H = _sampler(chain, in_ports, out_ports)
    th = np.exp(2j * np.pi * (np.arange(_CIRCLE) + 0.5) / _CIRCLE)
    res = np.empty((roots.values.size, len(outputs), len(inputs)), complex)
    for k, v in enumerate(roots.values):
        r = _radius(v, roots)
        dz = r * th
        Hc = H(v + dz)
        res[k] = np.mean(Hc * dz[:, None, None], axis=0)
        # a pole whose share of H on the circle is at rounding level is not seen by these I/O
        res[k][np.abs(res[k]) <= 1e-9 * r * np.max(np.abs(Hc))] = 0.0
        second = np.mean(Hc * (dz ** 2)[:, None, None], axis=0)
        if np.max(np.abs(second)) > 1e-6 * r * r * np.max(np.abs(Hc)):
            raise NumericalError(f"the root s = {v:.8g} is a pole of order > 1 (a defective "
                                 "eigenvalue): no modal model", status="defective-eigenvalue")
    # Laurent coefficients at s = 0 on a circle inside the lowest root
    lowest = np.min(np.abs(np.concatenate([roots.values, roots.avoid]))) \
        if roots.values.size or roots.avoid.size else 1.0
    r0 = 0.5 * float(lowest)
    th0 = np.exp(2j * np.pi * (np.arange(_CIRCLE0) + 0.5) / _CIRCLE0)
    z0 = r0 * th0
    H0 = H(z0)
    a0 = np.mean(H0, axis=0)
    R1 = np.mean(H0 * z0[:, None, None], axis=0)
    R2 = np.mean(H0 * (z0 ** 2)[:, None, None], axis=0)
    R3 = np.mean(H0 * (z0 ** 3)[:, None, None], axis=0)
    if np.max(np.abs(R3)) > 1e-6 * r0 ** 3 * np.max(np.abs(H0)):
        raise NumericalError("the pole at s = 0 has order > 2", status="rigid-pole-order")
    rigid = (R2.real, R1.real) if roots.rigid else None
    model = ModalModel.from_residues(
        roots=roots.values, residues=res, inputs=inputs, outputs=outputs, rigid=rigid,
        multiplicity=roots.multiplicity, undamped=undamped, rigid_body_modes=roots.rigid,
        next_root=roots.next_root, model_name=chain.name, static_correction=False,
        source=f"roots: {roots.source}; residues: {_CIRCLE}-point contour integrals of the "
               "exact frequency response")
    if not static_correction:
        return model
    kept0, kept2 = _flexible_at_zero(model)
    D = np.real(a0) - kept0
    a2 = np.mean(H0 / (z0 ** 2)[:, None, None], axis=0)
    return ModalModel(**{**model.__dict__, "D": D, "static_correction": True,
                         "residual_s2": np.real(a2) - kept2,
                         "error_floor": 1e-10 * float(np.max(np.abs(H0)))})


def _flexible_at_zero(model: ModalModel):
    """Taylor coefficients of the kept flexible blocks at ``s = 0``: ``-C_f A_f^{-1} B_f``
    (constant) and ``-C_f A_f^{-3} B_f`` (``s^2``)."""
    out0 = np.zeros(model.D.shape)
    out2 = np.zeros(model.D.shape)
    for sl in _block_slices(model.A):
        if model.state_roles[sl.start] != "flexible":
            continue
        a = model.A[sl, sl]
        x1 = np.linalg.solve(a, model.B[sl])
        out0 -= model.C[:, sl] @ x1
        out2 -= model.C[:, sl] @ np.linalg.solve(a, np.linalg.solve(a, x1))
    return out0, out2
