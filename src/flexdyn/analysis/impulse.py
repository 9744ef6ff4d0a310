"""Impulse and step responses by inverse FFT of the exact frequency response.

Book (1976), Eq. (7): ``h(t) ~ (dw / 2 pi) sum_k H(i k dw) e^{i k dw t}``, periodic with
period ``T = 2 pi / dw``. flexdyn evaluates the transfer function on the shifted line
``s = sigma + i omega`` (an exponential window, Dubner & Abate 1968), so that

    h(t) = e^{sigma t} (dw / pi) Re[ sum_k' H(sigma + i k dw) e^{i k dw t} ]

(first term halved). The wrap-around of the periodic sum is then attenuated by
``e^{-sigma T}`` -- the response need not settle inside the period (undamped and
rigid-body systems work) -- and the error has three parts, each estimated and
reported:

* aliasing (wrap-around): about ``tol e^{sigma t} max|h|`` with the period
  ``T = 4 t_max`` and ``sigma T = ln(1/tol)`` (plus the growth rate of an unstable
  chain, if given);
* truncation at the upper frequency ``Omega``: the larger of two estimates
  (:func:`truncation`) -- the neglected tail integrated by parts, ``|tail(t)| <~
  e^{sigma t} max_{[Omega/2, Omega]} |H| / (pi t)``, which holds for a smooth tail, and
  the neglected octaves estimated from the last ones kept (the changes since the last
  doublings of ``Omega``, from the same samples), which holds for slowly converging
  modal sums too (an undamped beam's resonances contribute like ``Omega^-1/2`` per
  octave and add up in phase at some times: there the first estimate alone was 2-3
  times too small); ``Omega`` is doubled until the estimate is below ``rtol max|h|`` for
  ``t >= 0.01 t_max`` or a size limit is reached (then the result is marked unsafe,
  with the estimate); a response that does not decay with frequency (an impulsive
  part) is marked unsafe, not hidden;
* the choice of ``dw`` follows from ``T``; Book's rule -- the period longer than the
  eigenvalues' settling times ``4 / (zeta omega_n)`` -- is reported when eigenvalues
  are supplied.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.analysis.frf import frequency_response
from flexdyn.errors import InputError

__all__ = ["impulse_response", "step_response", "TimeResponse", "per_second",
           "truncation"]


@dataclass(frozen=True)
class TimeResponse:
    """A time response with its error estimate.

    Attributes
    ----------
    t, y : ndarray
        Times (s) in ``[0, t_max]`` and the response.
    error : ndarray
        Estimated absolute error at each sample (aliasing + truncation).
    error_estimate : float
        Largest estimated error for ``t >= t_ref`` (near ``t = 0`` a Fourier sum of a
        jump converges slowly; ``t_ref = 0.01 t_max``).
    kind : str
        ``impulse`` or ``step``.
    omega_max : float
        Upper frequency used (rad/s).
    sigma : float
        Exponential window (1/s).
    unsafe : str
        Empty, or why the estimate is not trustworthy.
    """

    t: np.ndarray
    y: np.ndarray
    error: np.ndarray
    error_estimate: float
    kind: str
    omega_max: float
    sigma: float
    label: str
    units: str
    unsafe: str = ""
    model_name: str = "model"
    t_ref: float = 0.0
    samples: tuple = ()     # (omega, H(sigma + i omega)) as fed to the FFT, for plotting

    def to_dict(self) -> dict:
        return {"t": self.t.tolist(), "y": self.y.tolist(),
                "error_estimate": float(self.error_estimate), "kind": self.kind,
                "error": self.error.tolist(), "t_ref": self.t_ref,
                "omega_max": self.omega_max, "sigma": self.sigma, "unsafe": self.unsafe}

    def summary(self) -> str:
        i = int(np.argmax(np.abs(self.y)))
        lines = [f"# {self.model_name}: {self.kind} response {self.label} [{self.units}]",
                 f"# {self.t.size} samples to t = {self.t[-1]:.6g} s, peak {self.y[i]:.6g} at "
                 f"t = {self.t[i]:.6g} s, error estimate {self.error_estimate:.2e}"
                 + (f" (UNSAFE: {self.unsafe})" if self.unsafe else ""),
                 f"{'t [s]':>14} {'y':>16}"]
        step = max(1, self.t.size // 200)
        for t, y in zip(self.t[::step], self.y[::step]):
            lines.append(f"{t:14.6g} {y:16.8e}")
        return "\n".join(lines)

    def plot(self, **kw):
        from flexdyn.plotting import tmm as P

        return P.time_response(self, **kw)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def per_second(units: str) -> str:
    """Units of an impulse response: those of the transfer function per second
    (``h(t)`` is the inverse Laplace transform of ``H(s)``; the step response has the
    units of ``H``).

    Examples
    --------
    >>> per_second("m/N"), per_second("m/(N m)"), per_second("N/N")
    ('m/(N s)', 'm/(N m s)', 'N/(N s)')
    """
    if "/(" in units and units.endswith(")"):
        return units[:-1] + " s)"
    num, _, den = units.partition("/")
    return f"{num}/({den} s)" if den else f"{units}/s"


_PERIOD = 4.0      # the FFT period is this many times t_max
_T_REF = 0.01      # error estimates hold for t >= _T_REF * t_max


#: the neglected octaves of a slowly converging sum, in units of the top octave's
#: contribution (see :func:`truncation`)
SLOW = 3.0


def truncation(c, y_full, *, sigma, dw, period, t, t_ref):
    r"""Estimated error of truncating the window-line sum at its ``n`` samples ``c``.

    The larger of (i) the neglected tail integrated by parts,
    ``e^{sigma t} max_{k >= n/2} |c_k| / (pi max(t, t_ref))``, which holds for a smooth
    tail, and (ii) the neglected octaves estimated from the last ones kept: with
    ``d_j = max_{t_ref <= t' <= t_max} |y_{n/2^j}(t') - y_{n/2^(j+1)}(t')|`` (``y_m`` the
    sum of the first ``m`` samples, recomputed from the same samples: ``d_0`` is the top
    octave's contribution) and ``rho = max_j d_j / d_{j+1}`` over the last four octaves,
    the estimate is ``d_0 rho / (1 - rho)`` (the geometric tail) when ``rho < 1/2``, else
    :data:`SLOW` ``d_0``. The slow case is a modal sum: an undamped uniform cantilever's
    modes beyond ``Omega`` (modal density ``~ Omega^-1/2``, amplitudes ``4 / omega_n``)
    contribute ``~ Omega^-1/2`` per octave and come back into phase at ``t = q / pi``,
    where the neglected octaves add up to ``d_0 / (sqrt 2 - 1) = 2.41 d_0`` (measured: 2.46
    at t = 2 / pi); the by-parts tail (i) alone was 2-3 times too small there. (ii) is one
    level for all ``t``: the tail of a lightly damped modal sum does not decay with ``t``.
    ``n`` is expected to be a power of two (octaves that do not divide it are not used).

    Parameters
    ----------
    c : ndarray (n,) or (n, p)
        The samples as fed to the FFT (first one halved).
    y_full : ndarray like ``c``
        ``e^{sigma t} (dw / pi) Re[n ifft(c)]`` on ``t_k = k period / n``.
    t : ndarray
        The kept times (the first ones of ``t_k``).

    Returns
    -------
    ndarray (len(t),) or (len(t), p)
    """
    n = c.shape[0]
    t_max = t[-1] * (1 + 1e-12)

    def partial(m):
        th = np.arange(m) * (period / m)
        grow = np.exp(sigma * th)
        if c.ndim == 2:
            grow = grow[:, None]
        return th, grow * (dw / np.pi) * np.real(m * np.fft.ifft(c[:m], axis=0))

    d, finer = [], y_full
    for j in range(1, 5):
        m = n >> j
        if m < 2 or n % (1 << j):
            break
        th, y = partial(m)
        keep = (th >= t_ref) & (th <= t_max)
        d.append(np.max(np.abs(finer[:2 * m:2] - y)[keep], axis=0) if np.any(keep) else
                 np.zeros(c.shape[1:]))
        finer = y
    octave = d[0] * SLOW if d else np.zeros(c.shape[1:])
    if len(d) >= 3:
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = np.max([d[i] / d[i + 1] for i in range(len(d) - 1)], axis=0)
        geometric = np.isfinite(rho) & (rho < 0.5)
        r = np.where(geometric, rho, 0.0)
        octave = np.where(geometric, d[0] * r / (1.0 - r), octave)
    cmax = np.max(np.abs(c[n // 2:]), axis=0)
    scale = np.exp(sigma * t) / (np.pi * np.maximum(t, t_ref))
    if c.ndim == 2:
        scale = scale[:, None]
    return np.maximum(scale * cmax, octave)


def _response(chain, input, output, t_max, tol, step, n_max, growth, rtol):
    if isinstance(t_max, bool) or not (isinstance(t_max, (int, float)) and np.isfinite(t_max)
                                       and t_max > 0):
        raise InputError(f"t_max must be a positive number of seconds (got {t_max!r})",
                         item="--t-max")
    T = _PERIOD * float(t_max)
    dw = 2.0 * np.pi / T
    sigma = max(growth, 0.0) + np.log(1.0 / tol) / T
    t_ref = _T_REF * t_max

    def H(omega):
        s = sigma + 1j * omega
        h = frequency_response(chain, input=input, output=output, s=s)
        return (h.response / s if step else h.response), h
    n = 2048
    unsafe = ""
    vals = np.empty(0, dtype=complex)
    while True:
        omega = dw * np.arange(n)
        # a doubling keeps the spacing: the frequencies already evaluated stay
        fresh, meta = H(omega[vals.size:])
        vals = np.concatenate([vals, fresh])
        if not np.all(np.isfinite(vals)):
            raise InputError("the frequency response is singular on the window line; "
                             "choose another t_max", item="--t-max")
        c = vals.copy()
        c[0] *= 0.5
        t_full = np.arange(n) * (T / n)
        y_full = np.exp(sigma * t_full) * (dw / np.pi) * np.real(n * np.fft.ifft(c))
        keep = t_full <= t_max * (1 + 1e-12)
        t, y = t_full[keep], y_full[keep]
        ymax = float(np.max(np.abs(y[t >= t_ref]))) or 1.0
        # roll-off exponent over the top octave: the largest |H| of the octave below
        # against the largest of the top one (single samples would depend on where they
        # fall between lightly damped resonances)
        a = float(np.max(np.abs(vals[n // 4: n // 2])))
        b = float(np.max(np.abs(vals[n // 2:])))
        p = np.log(a / b) / np.log(2.0) if a > 0 and b > 0 else np.inf
        tail = truncation(c, y_full, sigma=sigma, dw=dw, period=T, t=t, t_ref=t_ref)
        if np.max(tail) <= rtol * ymax or n >= n_max:
            if p <= 0.0:
                unsafe = ("the frequency response does not decay with frequency; the "
                          "response has a singular (impulsive) part")
            elif np.max(tail) > rtol * ymax:
                unsafe = (f"truncation at {omega[-1]:.3g} rad/s leaves an estimated error of "
                          f"{np.max(tail):.2e}")
            break
        n *= 2
    alias = tol * ymax * np.exp(sigma * t) * 2.0
    err = tail + alias + 1e-14 * ymax * np.exp(sigma * t)
    return TimeResponse(t=t, y=y, error=err, error_estimate=float(np.max(err[t >= t_ref])),
                        kind="step" if step else "impulse", omega_max=float(omega[-1]),
                        sigma=float(sigma), label=meta.label,
                        units=meta.units if step else per_second(meta.units), unsafe=unsafe,
                        model_name=chain.name, t_ref=float(t_ref), samples=(omega, vals))


def impulse_response(chain, *, input, output, t_max, tol=1e-8, rtol=1e-6, n_max=2**20,
                     growth=0.0):
    """Impulse response of ``output`` to a unit impulse at ``input`` on ``[0, t_max]``.

    Parameters
    ----------
    chain : Chain
    input, output : str
        ``"STATION:V|M"`` and ``"STATION:w|psi|M|V"`` as in :func:`frequency_response`.
    t_max : float
        Duration (s).
    tol : float
        Relative size of the aliasing error (sets the window ``sigma``).
    rtol : float
        Target for the truncation error relative to the peak response.
    n_max : int
        Largest number of frequencies.
    growth : float
        Largest real part of the chain's eigenvalues if positive (unstable); rigid-body
        modes (poles at 0) need none.
    """
    return _response(chain, input, output, t_max, tol, False, n_max, growth, rtol)


def step_response(chain, *, input, output, t_max, tol=1e-8, rtol=1e-6, n_max=2**20,
                  growth=0.0):
    """Step response (``H(s)/s``), same method and parameters as :func:`impulse_response`."""
    return _response(chain, input, output, t_max, tol, True, n_max, growth, rtol)
