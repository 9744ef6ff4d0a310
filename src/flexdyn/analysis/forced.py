"""Response of the exact chain to a piecewise-constant input, with an error estimate.

The input ``u(t) = v_j`` on ``[a_j, b_j)`` (zero elsewhere) has the Laplace transform

    U(s) = sum_j v_j (e^{-s a_j} - e^{-s b_j}) / s,

and the output ``Y(s) = H(s) U(s)`` is inverted like the impulse response
(:mod:`flexdyn.analysis.impulse`, Book 1976 Eq. (7) with the exponential window of
Dubner & Abate 1968): on the line ``s = sigma + i k dw``,

    y(t) = e^{sigma t} (dw / pi) Re[ sum_k' Y(sigma + i k dw) e^{i k dw t} ]

with the period ``T = 2 pi / dw = 4 t_max`` and ``sigma T = ln(1/tol)``. ``H`` is the exact
transfer function of the transfer-matrix core (:func:`flexdyn.analysis.ports.transfer`:
station loads or a joint's motor torque), so no mode is truncated. The error estimate
adds the aliasing ``2 tol e^{sigma t} max|y|`` and the truncation at the highest
frequency ``Omega`` (:func:`flexdyn.analysis.impulse.truncation`: the larger of the
neglected tail integrated by parts, ``e^{sigma t} max_{[Omega/2, Omega]} |Y| / (pi t)``,
and the neglected octaves estimated from the last ones kept); ``Omega`` is doubled
until that is below ``rtol max|y|`` for ``t >= 0.01 t_max``. Rigid-body motion is fine: ``y`` need not
settle inside the period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.analysis.impulse import truncation
from flexdyn.errors import InputError, NumericalError

__all__ = ["ForcedResponse", "forced_response"]

_PERIOD = 4.0
_T_REF = 0.01


@dataclass(frozen=True)
class ForcedResponse:
    """Outputs of the exact chain for a piecewise-constant input.

    Attributes
    ----------
    t : ndarray (n,)
        Times (s), uniform on ``[0, t_max]``.
    y : ndarray (n, p)
        Outputs (their own SI units).
    error : ndarray (n, p)
        Estimated absolute error of each sample (aliasing + truncation).
    error_estimate : ndarray (p,)
        Largest estimated error per output for ``t >= t_ref``.
    outputs : tuple of str
    input : str
    omega_max, sigma, t_ref : float
    unsafe : str
        Empty, or why the estimate is not to be trusted.
    """

    t: np.ndarray
    y: np.ndarray
    error: np.ndarray
    error_estimate: np.ndarray
    outputs: tuple
    input: str
    omega_max: float
    sigma: float
    t_ref: float
    unsafe: str = ""

    def to_dict(self) -> dict:
        return {"input": self.input, "outputs": list(self.outputs),
                "error_estimate": self.error_estimate.tolist(), "omega_max": self.omega_max,
                "sigma": self.sigma, "t_ref": self.t_ref, "unsafe": self.unsafe,
                "samples": int(self.t.size)}


def _input_transform(s, a, b, v, ve):
    """``U(s)`` of ``u`` linear from ``v_j`` to ``ve_j`` on ``[a_j, b_j)``; ``Re s > 0``.

    ``int_a^b u e^{-st} dt = (v e^{-sa} - ve e^{-sb}) / s + (ve - v)(e^{-sa} - e^{-sb}) / (h s^2)``.
    """
    out = np.zeros(s.shape, complex)
    for aj, bj, vj, wj in zip(a, b, v, ve):
        if bj <= aj or (vj == 0.0 and wj == 0.0):
            continue
        ea, eb = np.exp(-s * aj), np.exp(-s * bj)
        out += (vj * ea - wj * eb) / s
        if wj != vj:
            out += (wj - vj) * (ea - eb) / ((bj - aj) * s * s)
    return out


def forced_response(chain, *, input, outputs, breakpoints, values, t_max, values_end=None,
                    tol=1e-9, rtol=1e-7, n_min=4096, n_max=2 ** 18, samples_per_unit=None
                    ) -> ForcedResponse:
    """Outputs of ``chain`` for ``u = values[j]`` on ``[breakpoints[j], breakpoints[j + 1])``.

    Parameters
    ----------
    chain : Chain
    input : str
        ``"STATION:V|M"`` or ``"joint[:K]"`` (:mod:`flexdyn.analysis.ports`).
    outputs : sequence of str
        ``"STATION:QTY"`` or ``"joint[:K]"``.
    breakpoints : array_like (N + 1,)
        Increasing times (s), the first ``>= 0``.
    values : array_like (N,)
        The held input on each interval (zero after the last breakpoint).
    values_end : array_like (N,), optional
        Input at the right end of each interval: ``u`` is then linear on each interval
        (rate-bounded controls).
    t_max : float
        Duration of the response (s).
    tol, rtol : float
        Aliasing level (sets the window) and truncation target relative to ``max |y|``.
    n_min, n_max : int
        Frequencies of the first and of the largest evaluation.
    samples_per_unit : float, optional
        Minimum samples per second of the returned grid (the grid is at least this
        fine; default: whatever the frequency range needs).
    """
    from flexdyn.analysis.ports import input_port, open_chain, output_port, transfer

    if isinstance(t_max, bool) or not (isinstance(t_max, (int, float)) and np.isfinite(t_max)
                                       and t_max > 0):
        raise InputError(f"t_max must be a positive number of seconds (got {t_max!r})",
                         item="t_max")
    bp = np.asarray(breakpoints, dtype=float).ravel()
    v = np.asarray(values, dtype=float).ravel()
    ve = v if values_end is None else np.asarray(values_end, dtype=float).ravel()
    if ve.size != v.size or bp.size != v.size + 1 or np.any(np.diff(bp) < 0) or bp[0] < 0:
        raise InputError("breakpoints must be increasing, >= 0, one more than the values",
                         item="forced_response")
    outputs = (outputs,) if isinstance(outputs, str) else tuple(outputs)
    ip = input_port(chain, input)
    ops = [output_port(chain, o) for o in outputs]
    chain = open_chain(chain, [ip])
    T = _PERIOD * float(t_max)
    dw = 2.0 * np.pi / T
    sigma = np.log(1.0 / tol) / T
    t_ref = _T_REF * t_max
    n = 1 << max(int(n_min) - 1, 1).bit_length()      # a power of two (the octaves)
    if samples_per_unit:
        n = max(n, int(2 ** np.ceil(np.log2(samples_per_unit * T))))
    Y = np.empty((0, len(ops)), dtype=complex)
    while True:
        omega = dw * np.arange(n)
        s = sigma + 1j * omega
        # a doubling keeps the spacing: the frequencies already evaluated stay
        fresh = s[Y.shape[0]:]
        Y = np.concatenate([Y, transfer(chain, input=ip, outputs=ops, s=fresh)
                            * _input_transform(fresh, bp[:-1], bp[1:], v, ve)[:, None]])
        if not np.all(np.isfinite(Y)):
            raise NumericalError("the frequency response is singular on the window line",
                                 status="singular-response",
                                 advice="choose a slightly different t_max")
        c = Y.copy()
        c[0] *= 0.5
        t_full = np.arange(n) * (T / n)
        y_full = np.exp(sigma * t_full)[:, None] * (dw / np.pi) * np.real(n * np.fft.ifft(c, axis=0))
        keep = t_full <= t_max * (1 + 1e-12)
        t, y = t_full[keep], y_full[keep]
        ymax = np.max(np.abs(y[t >= t_ref]), axis=0)
        ymax = np.where(ymax > 0, ymax, 1.0)
        tail = truncation(c, y_full, sigma=sigma, dw=dw, period=T, t=t, t_ref=t_ref)
        if np.all(np.max(tail, axis=0) <= rtol * ymax) or 2 * n > n_max:
            break
        n *= 2
    unsafe = ""
    if np.any(np.max(tail, axis=0) > rtol * ymax):
        unsafe = (f"truncation at {omega[-1]:.3g} rad/s leaves an estimated error of "
                  f"{np.max(tail):.2e}")
    err = tail + 2.0 * tol * ymax[None, :] * np.exp(sigma * t)[:, None] \
        + 1e-14 * ymax[None, :] * np.exp(sigma * t)[:, None]
    return ForcedResponse(t=t, y=y, error=err, error_estimate=np.max(err[t >= t_ref], axis=0),
                          outputs=outputs, input=input, omega_max=float(omega[-1]),
                          sigma=float(sigma), t_ref=float(t_ref), unsafe=unsafe)
