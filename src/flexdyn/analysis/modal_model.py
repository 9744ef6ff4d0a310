"""Modal state-space models from certified eigenvalues and exact residues.

For each chosen input ``j`` (a force or couple at a station) and output ``i`` (a state
variable at a station) the exact transfer function has the partial-fraction form

    H_ij(s) = sum_k R_ij,k / (s - s_k)  (+ conjugates)  (+ R2_ij / s^2 + R1_ij / s)

(Book 1976: "the information obtained is identical to that contained in a model in
modal coordinates"). The eigenvalues ``s_k`` are certified
(:func:`flexdyn.analysis.frequencies.natural_frequencies` for undamped chains,
:func:`flexdyn.analysis.eigenvalues.eigenvalues` otherwise), and each residue is the
contour integral ``R = (1/2 pi i) oint H(s) ds`` on a small circle around ``s_k``
evaluated with the exact frequency response (trapezoidal rule: exponentially
accurate). A simple eigenvalue has a rank-one residue matrix ``R = c b^T``; a complex
pair becomes the real 2-state block ``A = [[sigma, -omega], [omega, sigma]]``,
``B = [Re b^T; Im b^T]``, ``C = [2 Re c, -2 Im c]``; a real eigenvalue one state; a
rigid-body double pole at 0 the pair ``x1' = x2, x2' = u``. The truncated modes'
static contribution is added as the feed-through ``D = H(s0) - H_modal(s0)`` at
``s0 = 0`` (or near it for rigid-body systems): the static (DC) correction.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexdyn.analysis.frf import frequency_response
from flexdyn.errors import InputError, NumericalError

__all__ = ["modal_model", "ModalModel"]

_CIRCLE = 32


@dataclass(frozen=True)
class ModalModel:
    """A real modal state-space model and how it was built.

    Attributes
    ----------
    A, B, C, D : ndarray
        State-space matrices (``D`` is the static correction).
    eigenvalues : ndarray complex
        Modes included (upper half plane and real axis; conjugates implied).
    residues : ndarray (n_modes, n_out, n_in) complex
    inputs, outputs : tuple of str
    rigid_body_modes : int
    truncation : float
        Largest ``|s|`` of the included modes (rad/s).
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

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def statespace(self):
        """The model as a python-control ``StateSpace``."""
        import control

        return control.ss(self.A, self.B, self.C, self.D)

    def response(self, omega=None, *, s=None) -> np.ndarray:
        """``H(s)`` of the model, shape ``(n_s, n_out, n_in)``."""
        s = 1j * np.asarray(omega, dtype=float) if s is None else np.asarray(s, dtype=complex)
        n = self.n_states
        out = np.empty((s.size, self.C.shape[0], self.B.shape[1]), complex)
        for k, z in enumerate(s.ravel()):
            out[k] = self.C @ np.linalg.solve(z * np.eye(n) - self.A, self.B) + self.D
        return out

    def frd(self, omega):
        """python-control ``FRD`` of the model at ``omega`` (rad/s)."""
        import control

        H = self.response(omega)
        return control.frd(np.moveaxis(H, 0, -1), np.asarray(omega, dtype=float))

    def summary(self) -> str:
        lines = [f"{self.model_name}: modal model with {self.n_states} states, "
                 f"{len(self.eigenvalues)} modes (+{self.rigid_body_modes} rigid-body), "
                 f"truncated above |s| = {self.truncation:.6g} rad/s, static correction D",
                 f"inputs: {', '.join(self.inputs)}; outputs: {', '.join(self.outputs)}"]
        for s in self.eigenvalues:
            lines.append(f"  s = {s.real:.10g} {s.imag:+.10g}j")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(),
                "D": self.D.tolist(), "inputs": list(self.inputs), "outputs": list(self.outputs),
                "eigenvalues": [[float(v.real), float(v.imag)] for v in self.eigenvalues],
                "rigid_body_modes": self.rigid_body_modes, "truncation_rad_s": self.truncation}

    def save(self, path):
        """Write ``.npz`` (A, B, C, D, eigenvalues) or ``.json``."""
        path = Path(path)
        if path.suffix == ".json":
            from flexdyn.io.output import atomic_write_text

            atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")
        elif path.suffix == ".npz":
            np.savez(path, A=self.A, B=self.B, C=self.C, D=self.D, eigenvalues=self.eigenvalues)
        else:
            raise InputError(f"unknown model file type {path.suffix!r}; use .npz or .json",
                             item="FILE")

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def _undamped_counterpart(chain):
    from dataclasses import replace

    from flexdyn.model.elements import Beam, GroundSpring, TimoshenkoBeam
    from flexdyn.model.joints import Controller, Joint

    els = []
    for el in chain.elements:
        if isinstance(el, (Beam, TimoshenkoBeam)) and el.damped:
            el = replace(el, kelvin_voigt=0.0, damping_per_length=0.0)
        elif isinstance(el, GroundSpring) and el.damped:
            el = replace(el, c=0.0, c_rot=0.0) if (el.k or el.k_rot) else None
        elif isinstance(el, Joint) and el.damped:
            kp = float(np.polyval(el.controller.num, 0.0) / np.polyval(el.controller.den, 0.0)) \
                if np.polyval(el.controller.den, 0.0) != 0 else 1e12
            el = replace(el, controller=Controller.pid(kp=max(kp, 0.0)))
        if el is not None:
            els.append(el)
    return chain.with_elements(els)


def _modes(chain, modes, region):
    """Eigenvalues to include: (complex array in the closed upper half plane, rigid count)."""
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.analysis.frequencies import natural_frequencies

    if not chain.damped:
        if region is not None:
            raise InputError("an undamped chain takes modes=N, not a region", item="region")
        f = natural_frequencies(chain, count=modes)
        return 1j * f.omega, f.rigid_body_modes
    if region is None:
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
    vals = ev.values[ev.values.imag >= 0]
    if np.any(ev.multiplicity > 1):
        raise NumericalError("multiple eigenvalues in the region: the modal model needs "
                             "simple ones", status="multiple-eigenvalue")
    vals = vals[np.argsort(np.abs(vals))]
    if modes is not None:
        vals = vals[:modes]
    return vals, 0


def modal_model(chain, *, inputs, outputs, modes=None, region=None,
                static_correction: bool = True) -> ModalModel:
    """Modal state-space model of ``chain`` from ``inputs`` to ``outputs``.

    Parameters
    ----------
    chain : Chain
    inputs : sequence of str
        ``"STATION:V"`` (force) or ``"STATION:M"`` (couple).
    outputs : sequence of str
        ``"STATION:w|psi|M|V"``.
    modes : int, optional
        Number of lowest modes (by ``|s|``) to keep.
    region : tuple, optional
        Search region for damped chains (default from the undamped counterpart).
    static_correction : bool
        Add ``D = H(s0) - H_modal(s0)`` for the truncated modes.
    """
    inputs = tuple(inputs)
    outputs = tuple(outputs)
    if not inputs or not outputs:
        raise InputError("give at least one input and one output", item="modal_model")
    if modes is not None and (isinstance(modes, bool) or not isinstance(modes, int) or modes < 1):
        raise InputError(f"modes must be a positive integer (got {modes!r})", item="--modes")
    vals, rigid = _modes(chain, modes, region)
    if vals.size == 0 and rigid == 0:
        raise NumericalError("no modes found", status="no-modes")
    p, m = len(outputs), len(inputs)
    # circles around every eigenvalue, radius a quarter of the nearest distance
    allv = np.concatenate([vals, np.conj(vals), [0.0] if rigid else []])
    rad = []
    for v in vals:
        d = np.abs(allv - v)
        d = d[d > 0]
        rad.append(0.25 * min(d.min() if d.size else abs(v), abs(v) if v != 0 else 1.0))
    th = np.exp(2j * np.pi * (np.arange(_CIRCLE) + 0.5) / _CIRCLE)
    pts = [v + r * th for v, r in zip(vals, rad)]
    r0 = 0.25 * (np.min(np.abs(vals)) if vals.size else 1.0)
    if rigid:
        pts.append(r0 * th)
    z = np.concatenate(pts) if pts else np.zeros(0, complex)
    s_static = 0.0 if not rigid else 1e-3 * r0
    H = np.empty((z.size, p, m), complex)
    H0 = np.empty((p, m), complex)
    for j, inp in enumerate(inputs):
        for i, out in enumerate(outputs):
            H[:, i, j] = frequency_response(chain, input=inp, output=out, s=z).response
            H0[i, j] = frequency_response(chain, input=inp, output=out,
                                          s=np.array([s_static + 0j])).response[0]
    res = np.empty((vals.size, p, m), complex)
    for k, (v, r) in enumerate(zip(vals, rad)):
        blk = H[k * _CIRCLE:(k + 1) * _CIRCLE]
        res[k] = np.mean(blk * (r * th)[:, None, None], axis=0)
    A_blocks, B_rows, C_cols = [], [], []
    for v, R in zip(vals, res):
        u, sv, vh = np.linalg.svd(R)
        if sv.size > 1 and sv[1] > 1e-6 * sv[0]:
            raise NumericalError(f"the residue at s = {v:.6g} has rank > 1 (a multiple "
                                 "eigenvalue?)", status="residue-rank")
        c = u[:, 0] * np.sqrt(sv[0])
        b = vh[0] * np.sqrt(sv[0])          # R = c b^T
        if abs(v.imag) <= 1e-12 * max(abs(v), 1.0):
            A_blocks.append(np.array([[v.real]]))
            B_rows.append(np.real(b)[None, :] * np.sign(np.real(c[np.argmax(np.abs(c))])) )
            C_cols.append(np.abs(np.real(c))[:, None] * np.sign(np.real(c))[:, None]
                          * np.sign(np.real(c[np.argmax(np.abs(c))])))
            # real residue: R real = c b^T with c, b real up to a common phase
            cr = np.real(c * np.exp(-1j * np.angle(c[np.argmax(np.abs(c))])))
            br = np.real(b * np.exp(1j * np.angle(c[np.argmax(np.abs(c))])))
            B_rows[-1], C_cols[-1] = br[None, :], cr[:, None]
        else:
            A_blocks.append(np.array([[v.real, -v.imag], [v.imag, v.real]]))
            B_rows.append(np.vstack([b.real, b.imag]))
            C_cols.append(np.column_stack([2 * c.real, -2 * c.imag]))
    if rigid:
        blk = H[vals.size * _CIRCLE:]
        R1 = np.mean(blk * (r0 * th)[:, None, None], axis=0)
        R2 = np.mean(blk * ((r0 * th) ** 2)[:, None, None], axis=0)
        A_blocks.append(np.block([[np.zeros((m, m)), np.eye(m)], [np.zeros((m, m)),
                                                                  np.zeros((m, m))]]))
        B_rows.append(np.vstack([np.zeros((m, m)), np.eye(m)]))
        C_cols.append(np.hstack([np.real(R2), np.real(R1)]))
    n = sum(a.shape[0] for a in A_blocks)
    A = np.zeros((n, n))
    B = np.zeros((n, m))
    C = np.zeros((p, n))
    k = 0
    for a, b, c in zip(A_blocks, B_rows, C_cols):
        q = a.shape[0]
        A[k:k + q, k:k + q] = a
        B[k:k + q] = b
        C[:, k:k + q] = c
        k += q
    model = ModalModel(A=A, B=B, C=C, D=np.zeros((p, m)), eigenvalues=vals, residues=res,
                       inputs=inputs, outputs=outputs, rigid_body_modes=rigid,
                       truncation=float(np.max(np.abs(vals))) if vals.size else 0.0,
                       model_name=chain.name)
    if static_correction:
        Hm = model.response(s=np.array([s_static + 0j]))[0]
        D = np.real(H0 - Hm)
        model = ModalModel(A=A, B=B, C=C, D=D, eigenvalues=vals, residues=res, inputs=inputs,
                           outputs=outputs, rigid_body_modes=rigid, truncation=model.truncation,
                           model_name=chain.name)
    return model
