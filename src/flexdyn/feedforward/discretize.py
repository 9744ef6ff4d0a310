"""Discrete-time models: matched pole-zero mapping (own implementation) and zero-order hold.

Matched pole-zero (Franklin, Powell & Workman, *Digital Control*, sec. 6.3.3), as
used by the paper (Section 5, ``Ts = 0.005 s``)::

    poles  p_i -> exp(p_i T),   finite zeros z_i -> exp(z_i T),
    zeros at infinity -> z = -1 (all but one by default: discrete relative degree 1),
    gain: the low-frequency behaviour is matched, also with integrators:
          lim_{s->0} s^k G(s) = lim_{z->1} ((z-1)/T)^k G_d(z),   k = #poles - #zeros at s = 0.

python-control 0.10.2's ``c2d(method='matched')`` matches the DC gain and therefore
returns NaN for a plant with a pole at ``s = 0``; the Laurent-coefficient match above
has no such problem (for ``k = 0`` it is the usual DC match).

Zero-order hold: ``Phi = e^{A T}``, ``Gamma = int_0^T e^{A t} dt B`` from the matrix
exponential of ``[[A, B], [0, 0]] T`` (exact for piecewise-constant inputs).

Polynomial conventions: coefficients in *ascending* powers of ``z``
(``numpy.polynomial.polynomial``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.polynomial.polynomial as P
import scipy.linalg as sla

from flexdyn.errors import InputError, NumericalError
from flexdyn.feedforward import statespace as SS
from flexdyn.feedforward.zeros import invariant_zeros

__all__ = ["DiscreteModel", "matched", "zoh", "zpk_realization", "INFINITE_ZEROS",
           "real_poly_from_roots"]

#: Where the zeros at infinity of a strictly proper plant go under the matched mapping.
INFINITE_ZEROS = ("minus_one", "all", "none")


def real_poly_from_roots(roots, *, gain: float = 1.0) -> np.ndarray:
    """Ascending real coefficients of ``gain * prod (z - r)`` (roots closed under conjugation)."""
    roots = np.asarray(roots, dtype=complex)
    c = P.polyfromroots(roots) if roots.size else np.array([1.0 + 0j])
    scale = np.max(np.abs(c))
    if np.max(np.abs(c.imag)) > 1e-9 * scale:
        raise NumericalError("roots are not closed under complex conjugation",
                             status="complex-polynomial")
    return gain * c.real


def _pair_up(roots):
    """Split roots into conjugate pairs (upper half-plane member) and real roots."""
    roots = np.asarray(roots, dtype=complex)
    tol = 1e-9
    real = [float(r.real) for r in roots if abs(r.imag) <= tol * max(1.0, abs(r))]
    upper = [r for r in roots if r.imag > tol * max(1.0, abs(r))]
    lower = [r for r in roots if r.imag < -tol * max(1.0, abs(r))]
    if len(upper) != len(lower):
        raise NumericalError("roots are not closed under complex conjugation",
                             status="complex-roots")
    return upper, sorted(real)


def zpk_realization(*, zeros, poles, gain: float, dt: float | None):
    """Real state-space realization of ``gain * prod(x - z)/prod(x - p)`` (proper).

    A series connection of first- and second-order sections in controllable form;
    each section pairs a conjugate pole pair (or two real poles) with up to two zeros.
    """
    zu, zr = _pair_up(zeros)
    pu, pr = _pair_up(poles)
    nz = 2 * len(zu) + len(zr)
    n = 2 * len(pu) + len(pr)
    if nz > n:
        raise InputError(f"improper model: {nz} zeros and {n} poles", item="zpk_realization")
    # pole groups (quadratic or linear) and zero groups, as monic ascending polynomials
    pg = [np.array([abs(p) ** 2, -2 * p.real, 1.0]) for p in pu]
    pr = list(pr)
    while len(pr) >= 2:
        a, b = pr.pop(0), pr.pop(0)
        pg.append(np.array([a * b, -(a + b), 1.0]))
    if pr:
        pg.append(np.array([-pr[0], 1.0]))
    zg = [np.array([abs(z) ** 2, -2 * z.real, 1.0]) for z in zu]
    zr = list(zr)
    while len(zr) >= 2:
        a, b = zr.pop(0), zr.pop(0)
        zg.append(np.array([a * b, -(a + b), 1.0]))
    singles = [np.array([-z, 1.0]) for z in zr]
    # assign numerators: quadratics to quadratic pole groups first, then singles
    nums = [np.array([1.0]) for _ in pg]
    order = sorted(range(len(pg)), key=lambda i: -len(pg[i]))
    for q in zg:
        for i in order:
            if len(nums[i]) == 1 and len(pg[i]) == 3:
                nums[i] = q
                break
        else:
            raise NumericalError("could not pair zeros with poles", status="pairing")
    for s1 in singles:
        for i in order:
            if len(nums[i]) < len(pg[i]):
                nums[i] = P.polymul(nums[i], s1)
                break
        else:
            raise NumericalError("could not pair zeros with poles", status="pairing")
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    C = np.zeros((1, n))
    # series connection: u -> section 1 -> section 2 -> ... -> gain
    pos = 0
    Cprev = np.zeros((1, 0))
    Dprev = 1.0
    blocks = []
    for num, den in zip(nums, pg):
        k = len(den) - 1
        num = np.concatenate([num, np.zeros(len(den) - len(num))])
        d_s = num[k]                       # feedthrough (den monic)
        c_s = num[:k] - d_s * den[:k]      # ascending
        As = np.zeros((k, k))
        if k == 2:
            As[0, 1] = 1.0
            As[1, :] = -den[:2]
        else:
            As[0, 0] = -den[0]
        Bs = np.zeros((k, 1))
        Bs[-1, 0] = 1.0
        blocks.append((As, Bs, c_s[None, :], d_s, k))
    for As, Bs, Cs, ds, k in blocks:
        sl = slice(pos, pos + k)
        A[sl, sl] = As
        # input of this section = output of the previous cascade = Cprev x_prev + Dprev u
        if pos:
            A[sl, :pos] = Bs @ Cprev
        B[sl] = Bs * Dprev
        Cnew = np.zeros((1, pos + k))
        Cnew[:, :pos] = ds * Cprev
        Cnew[:, pos:pos + k] = Cs
        Cprev = Cnew
        Dprev = ds * Dprev
        pos += k
    C[:, :] = gain * Cprev
    return SS.ss(A, B, C, [[gain * Dprev]], dt)


def _probe_point(roots, *, discrete):
    rad = 1.0 + (np.max(np.abs(roots)) if len(roots) else 1.0)
    return 2.0 * rad * np.exp(0.7j) if discrete else 2.0 * rad * np.exp(0.3j)


def _gain_from_value(value, at, zeros, poles):
    k = value * np.prod(at - np.asarray(poles)) / np.prod(at - np.asarray(zeros))
    if abs(k.imag) > 1e-6 * abs(k):
        raise NumericalError(f"gain is not real ({k})", status="complex-gain")
    return float(k.real)


@dataclass(frozen=True, eq=False)
class DiscreteModel:
    """A discrete SISO model in pole/zero form, ``G_d(z) = gain prod(z - zeta)/prod(z - pi)``.

    Attributes
    ----------
    zeros, poles : ndarray (complex)
    gain : float
        Leading coefficient of the numerator ``N(z)`` (the denominator is monic).
    dt : float
        Sampling time (s).
    method : str
        ``matched``, ``zoh`` or ``...+eps`` after the perturbation (27).
    epsilon : float
        Output perturbation ``eps`` of eq. (27) already applied.
    continuous_zeros : ndarray or None
        Finite zeros of the continuous model (matched: before the mapping).
    """

    zeros: np.ndarray
    poles: np.ndarray
    gain: float
    dt: float
    method: str
    epsilon: float = 0.0
    continuous_zeros: np.ndarray | None = None
    _realization: object = field(default=None, repr=False)

    @property
    def relative_degree(self) -> int:
        """``deg D - deg N`` (the delay ``d`` of the paper)."""
        return int(self.poles.size - self.zeros.size)

    @property
    def integrators(self) -> int:
        """Number of poles exactly at ``z = 1`` (the images of ``s = 0``)."""
        return int(np.sum(self.poles == 1.0))

    def numerator(self) -> np.ndarray:
        """``N(z)``, ascending coefficients."""
        return real_poly_from_roots(self.zeros, gain=self.gain)

    def denominator(self, *, without_integrators: bool = False) -> np.ndarray:
        """``D(z)`` (monic), ascending coefficients.

        With ``without_integrators`` the factor ``(z - 1)^k`` of the :attr:`integrators`
        is left out: ``D = (z - 1)^k D~``. Keeping it apart makes ``D(1) = 0`` exact,
        which expanded coefficients do not (a rounding error in ``D(1)`` becomes a
        steady torque, integrated twice by the plant).
        """
        if without_integrators:
            return real_poly_from_roots(self.poles[self.poles != 1.0])
        return real_poly_from_roots(self.poles)

    def evaluate(self, z) -> np.ndarray:
        """``G_d(z)`` at complex points (products of root factors, no polynomial expansion)."""
        z = np.asarray(z, dtype=complex)
        num = np.prod(z[..., None] - self.zeros, axis=-1) if self.zeros.size else 1.0
        den = np.prod(z[..., None] - self.poles, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.gain * num / den

    def frequency_response(self, omega) -> np.ndarray:
        """``G_d(e^{j omega T})`` at ``omega`` (rad/s)."""
        return self.evaluate(np.exp(1j * np.asarray(omega, dtype=float) * self.dt))

    def realization(self):
        """A real state-space realization (the exact one for ZOH, sections otherwise)."""
        if self._realization is not None:
            return self._realization
        return zpk_realization(zeros=self.zeros, poles=self.poles, gain=self.gain, dt=self.dt)

    def perturbed(self, epsilon: float) -> "DiscreteModel":
        """``G^_d = G_d + eps = (N + eps D)/D``: the perturbed output of eq. (27).

        The new zeros are the invariant zeros of the realization with feedthrough
        ``D + eps`` (Rosenbrock pencil); the poles are unchanged.
        """
        eps = float(epsilon)
        if eps == 0.0:
            return self
        ss = self.realization()
        ss_hat = SS.with_feedthrough(ss, SS.feedthrough(ss) + eps)
        zeros = invariant_zeros(ss_hat)
        at = _probe_point(np.concatenate([zeros, self.poles]), discrete=True)
        gain = _gain_from_value(self.evaluate(at) + eps, at, zeros, self.poles)
        return replace(self, zeros=zeros, gain=gain, method=f"{self.method}+eps",
                       epsilon=self.epsilon + eps, _realization=ss_hat)


def _snap_zero(values, scale, tol=1e-7):
    v = np.asarray(values, dtype=complex).copy()
    v[np.abs(v) <= tol * scale] = 0.0
    return v


def matched(ss, *, dt: float, zeros=None, poles=None,
            infinite_zeros: str = "minus_one") -> DiscreteModel:
    """Matched pole-zero equivalent of a continuous SISO model.

    Parameters
    ----------
    ss : control.StateSpace
        Continuous model.
    dt : float
        Sampling time ``T`` (s).
    zeros, poles : array_like, optional
        Continuous finite zeros / poles when known exactly (e.g. from the modal model);
        otherwise from the Rosenbrock pencil and ``eig(A)``.
    infinite_zeros : {"minus_one", "all", "none"}
        ``r - 1`` (default), ``r`` or none of the ``r`` zeros at infinity go to ``z = -1``.

    Returns
    -------
    DiscreteModel
    """
    if SS.is_discrete(ss):
        raise InputError("the model is already discrete", item="matched", field="dt")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"must be a positive number (got {dt!r})", item="matched", field="dt")
    if infinite_zeros not in INFINITE_ZEROS:
        raise InputError(f"must be one of {', '.join(INFINITE_ZEROS)} (got {infinite_zeros!r})",
                         item="matched", field="infinite_zeros")
    p = np.asarray(np.linalg.eigvals(ss.A) if poles is None else poles, dtype=complex)
    z = np.asarray(invariant_zeros(ss) if zeros is None else zeros, dtype=complex)
    scale = 1.0 + np.max(np.abs(np.concatenate([p, z]))) if p.size + z.size else 1.0
    p, z = _snap_zero(p, scale), _snap_zero(z, scale)
    r = p.size - z.size
    if r < 0:
        raise InputError("improper model (more zeros than poles)", item="matched")
    # continuous high-frequency gain from one evaluation away from all roots
    at = _probe_point(np.concatenate([p, z]), discrete=False)
    kc = _gain_from_value(complex(SS.evaluate(ss, np.array([at]))[0]), at, z, p)
    k = int(np.sum(p == 0) - np.sum(z == 0))
    laurent = kc * np.prod(-z[z != 0]) / np.prod(-p[p != 0])
    if abs(laurent.imag) > 1e-8 * abs(laurent):
        raise NumericalError("low-frequency coefficient is not real", status="complex-gain")
    laurent = laurent.real
    n_inf = {"minus_one": max(r - 1, 0), "all": r, "none": 0}[infinite_zeros]
    pd = np.exp(p * dt)
    pd[p == 0] = 1.0
    zd = np.concatenate([np.exp(z * dt), -np.ones(n_inf)])
    zd[: z.size][z == 0] = 1.0
    gain = laurent * dt**k * np.prod(1.0 - pd[p != 0]) / np.prod(1.0 - zd[np.concatenate(
        [z != 0, np.ones(n_inf, bool)])])
    if abs(gain.imag) > 1e-8 * abs(gain):
        raise NumericalError("discrete gain is not real", status="complex-gain")
    return DiscreteModel(zeros=zd, poles=pd, gain=float(gain.real), dt=float(dt),
                         method="matched", continuous_zeros=z)


def zoh(ss, *, dt: float, poles=None) -> DiscreteModel:
    """Zero-order-hold equivalent (exact for piecewise-constant inputs).

    ``[[Phi, Gamma], [0, 1]] = expm([[A, B], [0, 0]] T)``; zeros from the pencil of
    ``(Phi, Gamma, C, D)``, poles ``exp(p T)`` of the continuous poles ``p`` (given, or
    ``eig(A)`` with near-zero values snapped to 0, so that integrators map exactly to
    ``z = 1``), gain from one evaluation of the realization.
    """
    if SS.is_discrete(ss):
        raise InputError("the model is already discrete", item="zoh", field="dt")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"must be a positive number (got {dt!r})", item="zoh", field="dt")
    n = SS.order(ss)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = ss.A
    M[:n, n:] = ss.B
    E = sla.expm(M * dt)
    sd = SS.ss(E[:n, :n], E[:n, n:], ss.C, ss.D, float(dt))
    zeros = invariant_zeros(sd)
    p = np.asarray(np.linalg.eigvals(ss.A) if poles is None else poles, dtype=complex)
    p = _snap_zero(p, 1.0 + (np.max(np.abs(p)) if p.size else 0.0))
    poles = np.exp(p * dt)
    poles[p == 0] = 1.0
    at = _probe_point(np.concatenate([zeros, poles]), discrete=True)
    gain = _gain_from_value(complex(SS.evaluate(sd, np.array([at]))[0]), at, zeros, poles)
    return DiscreteModel(zeros=zeros, poles=poles, gain=gain, dt=float(dt), method="zoh",
                         _realization=sd)
