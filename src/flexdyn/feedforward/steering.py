"""Steering-along-zeros feed-forward (Marconi, Marro & Melchiorri 2001), paper eq. (26).

For ``G_d(z) = K N^u(z) N^s(z) / D(z)`` (``N^u``, ``N^s``, ``D`` monic; ``N^u`` the zeros
outside, ``N^s`` those inside the unit circle) the exact inverse splits as

    D/(N^u N^s) = A/N^s + B/N^u,          A N^u + B N^s = D                 (26, first)

``A/N^s`` is a causal stable filter; ``B/N^u`` is stable only anti-causally,
``B/N^u = sum_{j>=0} c_j z^j`` with ``|c_j| ~ |z_u|^-j``. Truncating that series after
``k_pre`` terms is the second equation,

    B = P N^u + B_0 z^k_pre                                                  (26, second)

(the paper writes ``P = z P_pre``), so that the feed-forward

    u = (1/K) [A(z)/N^s(z) + P(z)] y*

uses the reference ``k_pre`` samples ahead (the *pre-action*: the state is steered
along the zero directions before the motion starts) and differs from the stable
inverse by ``-(1/K) z^k_pre B_0/N^u y*``, of size ``~ |z_u|^-k_pre``. The delay
``z^-d`` of the paper for the relative degree ``d = deg D - deg N`` appears here as a
preview of ``d`` samples in ``A/N^s`` (improper by ``d``): the reference is known in
advance, so the output follows ``y*`` itself and all methods are compared on the
same reference.

Zeros on the unit circle have no stable inverse: they are reported
(:class:`flexdyn.errors.InfeasibleError`) unless the perturbed output (27),
``y^ = y + eps u``, i.e. ``G^_d = (N + eps D)/D``, moves them off the circle
(:func:`choose_epsilon`).

Integrators (poles at ``z = 1``, the image of the rigid mode) are kept as an exact
factor, ``D = (z - 1)^k D~``: the differences ``(z - 1)^k y*`` are taken first (exact
integer coefficients) and (26) is solved with ``D~`` in place of ``D``. This is the
same inverse, but ``D(1) = 0`` holds exactly: with expanded coefficients the
rounding of ``D(1)``, divided by the small ``N(1)`` of zeros clustered near ``z = 1``,
leaves a steady torque at rest that the rigid mode integrates into a drift; and the
truncation error ``z^k_pre B_0/N^u`` then acts on ``(z - 1)^k y*``, so on the model it
causes a bounded tracking error ``~ |z_u|^-k_pre`` instead of a drift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InfeasibleError, InputError
from flexdyn.feedforward.diophantine import DiophantineSolution, solve_diophantine, \
    solve_truncation
from flexdyn.feedforward.discretize import DiscreteModel, real_poly_from_roots
from flexdyn.feedforward.filtering import advance, apply_rational, differences, \
    series_coefficients
from flexdyn.feedforward.zeros import ZeroSplit, split_zeros

__all__ = ["SteeringDesign", "design_steering", "choose_epsilon", "pre_action_length",
           "MAX_PRE_ACTION"]

#: Longest pre-action (samples) accepted.
MAX_PRE_ACTION = 1_000_000
#: Up to this size the second equation of (26) is solved with the dense Sylvester
#: matrix; above it by the equivalent block-triangular substitution.
DENSE_LIMIT = 1500


def pre_action_length(*, min_unstable_modulus: float, accuracy: float) -> int:
    """``k_pre = ceil(log(1/accuracy) / log |z_u|_min)``: ``|z_u|^-k_pre <= accuracy``."""
    if not (0 < accuracy < 1):
        raise InputError(f"must be between 0 and 1 (got {accuracy!r})", item="steering",
                         field="accuracy")
    if not np.isfinite(min_unstable_modulus):
        return 0
    return int(math.ceil(math.log(1.0 / accuracy) / math.log(min_unstable_modulus)))


def choose_epsilon(*, model: DiscreteModel, tol: float = 1e-6, margin: float | None = None,
                   max_ratio: float = 10.0) -> float:
    """Smallest ``|eps|`` of (27) that moves every zero at least ``margin`` off the unit circle.

    Candidates ``eps = +/- g 1.1^-j`` with ``g = max(|K|, |G_d(-1)|)`` (the model's
    high-frequency size), searched from small to large, up to ``max_ratio * g``.
    ``margin`` (in ``| log |z| |``) defaults to half the smallest distance of the other
    zeros from the circle (so the moved zeros at most double the pre-action), but at
    least ``1e-3``.

    Returns 0 if no zero is within ``tol`` of the circle.

    Raises
    ------
    InfeasibleError
        If no candidate achieves the margin.
    """
    split = split_zeros(model.zeros, tol=tol)
    if split.on_circle.size == 0:
        return 0.0
    if margin is None:
        off = np.concatenate([split.stable, split.unstable])
        d = np.abs(np.log(np.abs(off))) if off.size else np.array([0.02])
        margin = max(1e-3, min(0.05, 0.5 * float(np.min(d))))
    g = max(abs(model.gain), float(abs(model.evaluate(np.array([-1.0 + 0j]))[0])))
    mags = g * max_ratio * 1.1 ** -np.arange(0, 260)
    for mag in mags[::-1]:
        for sign in (1.0, -1.0):
            eps = sign * mag
            zhat = model.perturbed(eps).zeros
            if zhat.size and np.min(np.abs(np.log(np.abs(zhat)))) >= margin:
                return float(eps)
    where = ", ".join(f"{abs(z):.6g} at {np.angle(z):+.4g} rad" for z in split.on_circle[:4])
    raise InfeasibleError(
        f"no output perturbation |eps| (27) up to {max_ratio:g} x {g:.3g} moves the "
        f"unit-circle zeros ({where}) at least {margin:.3g} off the circle: on an undamped "
        "model they slide along it until two of them meet",
        advice="use ZPETC, the static-correction form, or another sampling time")


@dataclass(frozen=True, eq=False)
class SteeringDesign:
    """A steering-along-zeros feed-forward for a discrete model.

    Attributes
    ----------
    model : DiscreteModel
        The model inverted: ``G_d`` perturbed by ``epsilon`` (27).
    nominal : DiscreteModel
        ``G_d`` before the perturbation.
    epsilon : float
    split : ZeroSplit
        Zeros of ``model`` by the unit circle.
    gain : float
        ``K``, leading coefficient of ``N``.
    Nu, Ns, D : ndarray
        Monic ascending polynomials; ``D`` without the integrator factor ``(z - 1)^k``.
    integrators : int
        ``k``: poles at ``z = 1``.
    A, B, P, B0 : ndarray
        Solutions of (26) with ``D`` (``P = z P_pre``).
    k_pre : int
        Pre-action length (samples).
    accuracy : float or None
        Requested ``|z_u|^-k_pre`` (None if ``k_pre`` was given).
    residuals : tuple of float
        Relative residuals of the two Diophantine equations.
    """

    model: DiscreteModel
    nominal: DiscreteModel
    epsilon: float
    split: ZeroSplit
    gain: float
    Nu: np.ndarray
    Ns: np.ndarray
    D: np.ndarray
    integrators: int
    A: np.ndarray
    B: np.ndarray
    P: np.ndarray
    B0: np.ndarray
    k_pre: int
    accuracy: float | None
    residuals: tuple

    @property
    def delay(self) -> int:
        """Relative degree ``d`` of the inverted model (preview of ``A/N^s``)."""
        return self.model.relative_degree

    @property
    def dt(self) -> float:
        return self.model.dt

    @property
    def pre_action_samples(self) -> int:
        """Samples of preview: ``u[k]`` uses ``y*`` up to ``k + pre_action_samples``.

        ``max(k_pre - 1 + k, d)`` with ``k`` the integrators (differences ``(z - 1)^k``)
        and ``d`` the relative degree; the input starts at most this many samples before
        the first sample at which the reference leaves rest.
        """
        if self.Nu.size <= 1:
            return self.delay
        return max(self.k_pre - 1 + self.integrators, self.delay)

    @property
    def truncation_level(self) -> float:
        """``|z_u|_min^-k_pre`` (0 without unstable zeros: the inverse is then causal)."""
        m = self.split.min_unstable_modulus
        return 0.0 if not np.isfinite(m) else float(m ** -self.k_pre)

    def feedforward(self, y_star) -> np.ndarray:
        """``u = (1/K) [A/N^s + P] (z - 1)^k y*`` on the grid of ``y_star`` (at rest before
        and after the grid)."""
        y = differences(np.asarray(y_star, dtype=float), order=self.integrators)
        u = apply_rational(y, num=self.A, den=self.Ns)
        if self.P.size and np.any(self.P):
            u = u + advance(y, poly=self.P)
        return u / self.gain

    def truncation_series(self, *, rtol: float = 1e-17) -> np.ndarray:
        """Anti-causal impulse response of ``B_0/N^u`` (``h_j``, until negligible)."""
        if self.Nu.size <= 1:
            return np.zeros(1)
        m = self.split.min_unstable_modulus
        count = int(math.ceil(math.log(1.0 / rtol) / math.log(m))) + 8 * self.Nu.size
        return series_coefficients(num=self.B0, den=self.Nu, count=min(count, 2_000_000))

    def truncation_bound(self, y_star) -> float:
        """Rigorous bound on ``max |u - u_stable|``: ``||h||_1 max|v| / |K|`` with ``h`` of
        :meth:`truncation_series` and ``v = (z - 1)^k y*``."""
        v = differences(np.asarray(y_star, dtype=float), order=self.integrators)
        return float(np.sum(np.abs(self.truncation_series())) * np.max(np.abs(v))
                     / abs(self.gain))

    def summary(self) -> dict:
        return {"epsilon": self.epsilon, "k_pre": self.k_pre, "delay": self.delay,
                "pre_action_s": self.pre_action_samples * self.dt,
                "min_unstable_zero_modulus": self.split.min_unstable_modulus,
                "n_unstable_zeros": int(self.split.unstable.size),
                "n_stable_zeros": int(self.split.stable.size),
                "truncation_level": self.truncation_level,
                "diophantine_residuals": list(self.residuals), "gain": self.gain}


def design_steering(*, model: DiscreteModel, accuracy: float | None = 1e-6,
                    k_pre: int | None = None, epsilon: float = 0.0,
                    circle_tol: float = 1e-6) -> SteeringDesign:
    """Design the steering-along-zeros feed-forward (26) for ``G_d + epsilon``.

    Parameters
    ----------
    model : DiscreteModel
        ``G_d = N/D``.
    accuracy : float, optional
        Target ``|z_u|_min^-k_pre`` (used when ``k_pre`` is None).
    k_pre : int, optional
        Pre-action length (samples), overriding ``accuracy``.
    epsilon : float
        Output perturbation of (27).
    circle_tol : float
        Zeros with ``| log |z| | <= circle_tol`` count as on the unit circle.

    Raises
    ------
    InfeasibleError
        A zero on (or within ``circle_tol`` of) the unit circle, typically with
        ``epsilon = 0``: the inverse would not be bounded. The message suggests an
        ``epsilon`` (eq. 27).
    """
    if not (isinstance(epsilon, (int, float)) and math.isfinite(epsilon)):
        raise InputError(f"must be a finite number (got {epsilon!r})", item="steering",
                         field="epsilon")
    hat = model.perturbed(epsilon)
    split = split_zeros(hat.zeros, tol=circle_tol)
    if split.on_circle.size:
        where = ", ".join(f"{z.real:.6g}{z.imag:+.6g}j" for z in split.on_circle[:4])
        try:
            hint = f"e.g. epsilon = {choose_epsilon(model=model, tol=circle_tol):.3g}"
        except InfeasibleError:
            hint = "no perturbation found; use ZPETC instead"
        raise InfeasibleError(
            f"{split.on_circle.size} zero(s) of G_d{' + eps' if epsilon else ''} on the unit "
            f"circle ({where}) with epsilon = {epsilon:g}: no bounded stable inverse",
            status="zero-on-unit-circle",
            advice=f"perturb the output as in eq. (27), {hint}")
    Nu = real_poly_from_roots(split.unstable)
    Ns = real_poly_from_roots(split.stable)
    D = hat.denominator(without_integrators=True)
    n, nu, ns = D.size - 1, Nu.size - 1, Ns.size - 1
    residuals = []
    if nu == 0:
        A, B = D.copy(), np.zeros(1)
        Pp, B0, k = np.zeros(0), np.zeros(1), 0
    else:
        deg_a = max(max(n, nu + ns - 1) - nu, 0)
        s1: DiophantineSolution = solve_diophantine(a=Nu, b=Ns, c=D, deg_x=deg_a,
                                                    deg_y=nu - 1)
        A, B = s1.x, s1.y
        residuals.append(s1.residual)
        if k_pre is None:
            if accuracy is None:
                raise InputError("give accuracy or k_pre", item="steering", field="accuracy")
            k = max(1, pre_action_length(min_unstable_modulus=split.min_unstable_modulus,
                                         accuracy=accuracy))
        else:
            if isinstance(k_pre, bool) or not isinstance(k_pre, (int, np.integer)) or k_pre < 1:
                raise InputError(f"must be a positive integer (got {k_pre!r})",
                                 item="steering", field="k_pre")
            k = int(k_pre)
        if k > MAX_PRE_ACTION:
            raise InfeasibleError(
                f"k_pre = {k} samples ({k * hat.dt:.4g} s) for |z_u|min = "
                f"{split.min_unstable_modulus:.8g}: an unstable zero too close to the unit "
                "circle", status="pre-action-too-long",
                advice="lower the accuracy, change the sampling time or the model form")
        if k + nu <= DENSE_LIMIT:
            zk = np.zeros(k + 1)
            zk[k] = 1.0
            s2 = solve_diophantine(a=Nu, b=zk, c=B, deg_x=k - 1, deg_y=nu - 1)
        else:
            s2 = solve_truncation(a=Nu, c=B, k=k)
        Pp, B0 = s2.x, s2.y
        residuals.append(s2.residual)
    return SteeringDesign(model=hat, nominal=model, epsilon=float(epsilon), split=split,
                          gain=hat.gain, Nu=Nu, Ns=Ns, D=D, integrators=hat.integrators, A=A, B=B, P=Pp, B0=B0, k_pre=k,
                          accuracy=accuracy if k_pre is None else None,
                          residuals=tuple(residuals))
