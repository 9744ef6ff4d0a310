"""Modal model of the rotating Timoshenko link: frequency equations, modes, eq. (25).

Source: Macchelli & Melchiorri, "A formal method for improving the transient behavior
of a nonlinear flexible link" (the seed text), Sections 3-4, with Huang's (1961)
parametrization (their Table 1). The printed formulas are partly garbled; what is
used here is re-derived below and cross-checked against the transfer-matrix core in
``tests/feedforward/test_modal.py``.

Parametrization (Table 1, with the missing ``A`` restored)::

    b = L^2 sqrt(rhoA/EI) omega,  r^2 = I/(A L^2),  s^2 = EI/(kGA L^2),  q = sqrt((r^2-s^2)^2 + 4/b^2)
    alpha^2 = (-(r^2+s^2) + q)/2,  beta^2 = ((r^2+s^2) + q)/2

Regime 1 (``alpha^2 >= 0``, i.e. ``omega <= sqrt(kGA/rhoI)``) and regime 2
(``alpha = j alpha'``). With ``xi = z/L`` the free vibrations of (5) are spanned by
``sinh/cosh(b alpha xi)`` (``sin/cos(b alpha' xi)``) and ``sin/cos(b beta xi)`` with
``Psi`` tied to ``W`` by the ``C'`` relations of the paper. The homogeneous boundary
conditions of (18) -- ``w(0) = 0, M(0) = 0, Q(L) = 0, M(L) = 0`` (pinned-free) --
force ``C1 = C3 = 0`` (the printed ``C3 = -C1`` with ``C1`` as free factor is a garble;
``w(0) = M(0) = 0`` give ``C1 + C3 = 0`` and ``(alpha^2 + beta^2) C1 = 0``), so

    regime 1: W = c_a alpha sinh(b alpha xi)/cosh(b alpha) + c_b sin(b beta xi)           (22)
              Psi = (b/L) [c_a (alpha^2+s^2) cosh(b alpha xi)/cosh(b alpha)
                           + c_b (beta^2-s^2)/beta cos(b beta xi)]
    regime 2: W = -c_a alpha' sin(b alpha' xi) + c_b sin(b beta xi)                       (23)
              Psi = (b/L) [c_a (s^2-alpha'^2) cos(b alpha' xi) + c_b (beta^2-s^2)/beta cos(b beta xi)]

and ``Q(L) = M(L) = 0`` has a nonzero ``(c_a, c_b)`` iff (scaled forms of (20), (21))

    F1(b) = (beta^2 - s^2) sin(b beta) - alpha (alpha^2+s^2)/beta tanh(b alpha) cos(b beta) = 0
    F2(b) = (beta^2 - s^2) cos(b alpha') sin(b beta) + alpha' (s^2-alpha'^2)/beta sin(b alpha') cos(b beta) = 0

``F1 = (20) alpha / ((alpha^2+beta^2) cosh(b alpha))`` and ``F2 = -(21) alpha'/(beta^2 - alpha'^2)``
(the printed ``cos(b alpha)`` in (21) is ``cos(b alpha')``); both tend to
``(beta^2-s^2) sin(b beta)`` at the switch, so ``F`` is continuous in ``b``.

Forced response (8)-(14) with the shape function (19), ``g_2w = 0``,
``g_2psi = (z - L)^2/(2 EI L)``, and coefficients (12), (13). Green's identity for the
Timoshenko operator gives (derived here, checked in the tests)::

    G*_2n = -omega_n^2 G_2n + Psi_n(0)/m_n,     m_n = int (rhoA W_n^2 + rhoI Psi_n^2) dz

so each term of (25) is ``W_n(L) Psi_n(0)/(m_n (s^2 + omega_n^2)) - W_n(L) G_2n``: the
exact modal expansion of the pinned-free beam plus a feedthrough. Summed over all
modes the feedthroughs tend to ``+G_0 L`` with ``G_0 L = rhoI L^3 / (6 EI J_theta)``
(the rigid-mode component of ``g_2``, which (16)-(17) drop), so (25) converges to the
exact transfer function *plus the constant* ``G_0 L`` (tiny: ``r0^2/L^2`` relative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from flexdyn.errors import ConvergenceError, InputError
from flexdyn.feedforward.link import RotatingLink

__all__ = ["HuangParameters", "huang_parameters", "frequency_equation", "modal_frequencies",
           "mode_shape", "shape_function", "forcing_coefficients", "static_flexibility",
           "paper_offset",
           "LinkModes", "link_modes", "FORMS"]

#: Truncations of (25): ``paper`` -- (25) verbatim, with the feedthrough
#: ``-sum G_2n W_n(L)``; ``modal`` -- the plain modal truncation (no feedthrough);
#: ``static`` -- the modal truncation plus the residual flexibility of the omitted
#: modes (static correction, exact at s = 0).
FORMS = ("paper", "modal", "static")


@dataclass(frozen=True)
class HuangParameters:
    """Huang's parameters (Table 1) at frequencies ``omega`` (arrays of the same shape).

    ``alpha_sq`` may be negative (regime 2, ``alpha = j alpha'``, ``alpha' = sqrt(-alpha_sq)``).
    """

    b: np.ndarray
    r2: float
    s2: float
    alpha_sq: np.ndarray
    beta: np.ndarray

    @property
    def regime(self) -> np.ndarray:
        """1 below the cutoff ``sqrt(kGA/rhoI)`` (eq. 20), 2 above it (eq. 21)."""
        return np.where(self.alpha_sq >= 0, 1, 2)

    @property
    def alpha(self) -> np.ndarray:
        """``alpha`` (regime 1) or ``alpha'`` (regime 2), both >= 0."""
        return np.sqrt(np.abs(self.alpha_sq))


def huang_parameters(*, link: RotatingLink, omega) -> HuangParameters:
    """Table 1 of the paper (after Huang 1961) at ``omega`` (rad/s, > 0)."""
    omega = np.asarray(omega, dtype=float)
    b = link.b_per_omega * omega
    r2, s2 = link.huang_r2, link.huang_s2
    with np.errstate(divide="ignore"):
        q = np.sqrt((r2 - s2) ** 2 + 4.0 / b**2)
    return HuangParameters(b=b, r2=r2, s2=s2, alpha_sq=0.5 * (q - (r2 + s2)),
                           beta=np.sqrt(0.5 * (q + (r2 + s2))))


def _F(hp: HuangParameters) -> np.ndarray:
    b, s2, be, a = hp.b, hp.s2, hp.beta, hp.alpha
    reg1 = hp.alpha_sq >= 0
    f1 = (be**2 - s2) * np.sin(b * be) - a * (hp.alpha_sq + s2) / be * np.tanh(b * a) * np.cos(b * be)
    f2 = (be**2 - s2) * np.cos(b * a) * np.sin(b * be) + \
        a * (s2 + hp.alpha_sq) / be * np.sin(b * a) * np.cos(b * be)
    return np.where(reg1, f1, f2)


def frequency_equation(*, link: RotatingLink, omega) -> np.ndarray:
    """Scaled frequency function ``F(b(omega))`` of eqs. (20)/(21); roots = natural frequencies.

    Real and continuous in ``omega`` across the regime switch (see module docstring).
    """
    return _F(huang_parameters(link=link, omega=omega))


def _phase(link, omega):
    hp = huang_parameters(link=link, omega=omega)
    return float(hp.b * hp.beta + hp.b * hp.alpha * (hp.alpha_sq < 0))


def modal_frequencies(*, link: RotatingLink, count: int) -> np.ndarray:
    """The lowest ``count`` nonzero natural frequencies (rad/s) from eqs. (20)/(21).

    Method: march in ``omega`` with steps that advance the wave phases ``b beta`` and
    ``b alpha'`` by at most ``pi/32`` (so no sign change of ``F`` is stepped over),
    then Brent's method on each sign change (to a few ulps).
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise InputError(f"count must be a positive integer (got {count!r})", field="count")
    scale = 1.0 / link.b_per_omega          # omega for b = 1
    w = 1e-3 * scale
    f_prev = float(frequency_equation(link=link, omega=w))
    ph_prev = _phase(link, w)
    step = 1e-3 * scale
    roots: list[float] = []
    dph_max = math.pi / 32.0
    for _ in range(200_000 + 400 * count):
        w_new = w + step
        ph_new = _phase(link, w_new)
        if ph_new - ph_prev > dph_max:
            step *= 0.5
            continue
        f_new = float(frequency_equation(link=link, omega=w_new))
        if f_prev == 0.0:
            roots.append(w)
        elif f_prev * f_new < 0.0:
            roots.append(brentq(lambda x: float(frequency_equation(link=link, omega=x)), w,
                                w_new, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=200))
        if len(roots) >= count:
            return np.array(roots[:count])
        if ph_new - ph_prev < 0.25 * dph_max:
            step *= 1.5
        w, f_prev, ph_prev = w_new, f_new, ph_new
    raise ConvergenceError(f"found only {len(roots)} of {count} natural frequencies",
                           advice="request fewer modes")


def mode_shape(*, link: RotatingLink, omega: float, z) -> tuple[np.ndarray, ...]:
    """Unnormalized mode ``(W, Psi, W', Psi')`` at ``z`` for a root ``omega`` of (20)/(21).

    Eqs. (22)/(23) with ``C1 = C3 = 0`` (pinned hub); ``(c_a, c_b)`` is the null vector of
    the tip conditions ``Q(L) = 0``, ``M(L) = 0`` taken from the better-scaled row.
    Derivatives are with respect to ``z``. Conventions: ``Q = kGA (W' - Psi)``,
    ``M = -EI Psi'``.
    """
    hp = huang_parameters(link=link, omega=np.array([omega], dtype=float))
    b, s2, be = float(hp.b[0]), hp.s2, float(hp.beta[0])
    a, a2 = float(hp.alpha[0]), float(hp.alpha_sq[0])
    L = link.length
    xi = np.asarray(z, dtype=float) / L
    if a2 >= 0:
        # scaled by 1/cosh(b alpha): sinh(b a xi)/cosh(b a) etc. computed without overflow
        e1 = np.exp(b * a * (xi - 1.0))
        e2 = np.exp(-b * a * (xi + 1.0))
        den = 1.0 + math.exp(-2.0 * b * a)
        sh, ch = (e1 - e2) / den, (e1 + e2) / den
        Wa, Pa = a * sh, (b / L) * (a2 + s2) * ch
        dWa, dPa = (b / L) * a2 * ch, (b / L) ** 2 * a * (a2 + s2) * sh
        Qa1, Ma1 = -s2, a * (a2 + s2) * math.tanh(b * a)
    else:
        sn, cs = np.sin(b * a * xi), np.cos(b * a * xi)
        Wa, Pa = -a * sn, (b / L) * (s2 + a2) * cs
        dWa, dPa = -(b / L) * a * a * cs, -(b / L) ** 2 * a * (s2 + a2) * sn
        Qa1, Ma1 = -s2 * math.cos(b * a), -a * (s2 + a2) * math.sin(b * a)
    sb, cb = np.sin(b * be * xi), np.cos(b * be * xi)
    Wb, Pb = sb, (b / L) * (be**2 - s2) / be * cb
    dWb, dPb = (b / L) * be * cb, -(b / L) ** 2 * (be**2 - s2) * sb
    Qb1, Mb1 = s2 / be * math.cos(b * be), -(be**2 - s2) * math.sin(b * be)
    # null vector of [[Qa1, Qb1], [Ma1, Mb1]] from the row of larger norm
    if math.hypot(Qa1, Qb1) >= math.hypot(Ma1, Mb1):
        ca, cb_ = Qb1, -Qa1
    else:
        ca, cb_ = Mb1, -Ma1
    W = ca * Wa + cb_ * Wb
    Psi = ca * Pa + cb_ * Pb
    return W, Psi, ca * dWa + cb_ * dWb, ca * dPa + cb_ * dPb


def shape_function(*, link: RotatingLink, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (19): ``g_2psi = (z - L)^2/(2 EI L)`` and its first two derivatives (``g_2w = 0``).

    ``g_2`` satisfies (9) for the boundary operators (18): ``w(0) = 0``,
    ``M(0) = -EI g_2psi'(0) = 1``, ``Q(L) = -kGA g_2psi(L) = 0``, ``M(L) = 0``.
    """
    z = np.asarray(z, dtype=float)
    L, EI = link.length, link.EI
    return (z - L) ** 2 / (2 * EI * L), (z - L) / (EI * L), np.full_like(z, 1.0 / (EI * L))


def static_flexibility(*, link: RotatingLink) -> float:
    """Elastic tip compliance at ``s = 0``: ``lim (G(s) - L/(J_theta s^2))`` (m/(N m)).

    Quasi-static inertia relief: under ``theta'' = u/J_theta`` the beam carries
    ``Q' = rhoA z theta''``, ``M' = Q - rhoI theta''`` (paper signs); the deflection
    orthogonal to the rigid mode (17) has the tip value (derived with sympy)::

        L^2 rhoA (56 EI L^2 rhoA - 840 EI rhoI - 11 L^4 kGA rhoA - 49 L^2 kGA rhoI)
        / (280 EI kGA (L^2 rhoA + 3 rhoI)^2)

    (``-11 L^2/(280 EI)`` in the Euler-Bernoulli limit).
    """
    L, EI, kGA = link.length, link.EI, link.kGA
    rA, rI = link.mass_per_length, link.rotary_inertia_per_length
    num = L**2 * rA * (56 * EI * L**2 * rA - 840 * EI * rI - 11 * L**4 * kGA * rA
                       - 49 * L**2 * kGA * rI)
    return num / (280 * EI * kGA * (L**2 * rA + 3 * rI) ** 2)


def paper_offset(*, link: RotatingLink) -> float:
    """``G_0 L = rhoI L^3/(6 EI J_theta)``: the constant by which the full series (25)
    exceeds the exact transfer function (see the module docstring)."""
    L = link.length
    return link.rotary_inertia_per_length * L**3 / (6.0 * link.EI * link.J_theta)


def forcing_coefficients(*, link: RotatingLink, W, Psi, weights, g_w, g_psi
                         ) -> tuple[float, float]:
    """``(G_in, G*_in)`` of eqs. (12), (13) for one mode and one shape function ``g_i``.

    ::

        G_in  = int (g_iw W_n + r0^2 g_ipsi Psi_n) dz / int (W_n^2 + r0^2 Psi_n^2) dz
        G*_in = int { kG/rho (g_iw'' - g_ipsi') W_n
                      + r0^2 [E/rho g_ipsi'' + kG/(rho r0^2) (g_iw' - g_ipsi)] Psi_n } dz
                / int (W_n^2 + r0^2 Psi_n^2) dz

    with ``kG/rho = kGA/rhoA`` and ``E r0^2/rho = EI/rhoA``.

    Parameters
    ----------
    link : RotatingLink
    W, Psi : ndarray (n,)
        The mode at the quadrature nodes.
    weights : ndarray (n,)
        Quadrature weights on ``[0, L]``.
    g_w, g_psi : tuple of three ndarrays (n,)
        The shape function and its first two derivatives at the nodes.
    """
    r0 = link.r0_squared
    kG = link.kGA / link.mass_per_length
    Er0 = link.EI / link.mass_per_length
    gw, dgw, ddgw = g_w
    gp, dgp, ddgp = g_psi
    den = float(weights @ (W**2 + r0 * Psi**2))
    num = float(weights @ (gw * W + r0 * gp * Psi))
    num_star = float(weights @ (kG * (ddgw - dgp) * W + (Er0 * ddgp + kG * (dgw - gp)) * Psi))
    return num / den, num_star / den


def _quadrature(link, omega):
    hp = huang_parameters(link=link, omega=np.array([omega]))
    phase = float(hp.b[0] * (hp.beta[0] + hp.alpha[0]))
    panels = max(4, int(math.ceil(2.0 * phase / math.pi)))
    x, wq = np.polynomial.legendre.leggauss(16)
    edges = np.linspace(0.0, link.length, panels + 1)
    h = np.diff(edges)
    z = (edges[:-1, None] + 0.5 * h[:, None] * (x[None] + 1.0)).ravel()
    w = (0.5 * h[:, None] * wq[None]).ravel()
    return z, w


@dataclass(frozen=True, eq=False)
class LinkModes:
    """Modes of the rotating link: frequencies, shapes, coefficients (12)-(13), and (25).

    :meth:`modal_model` gives the truncated (25) as the project's one modal model.

    Modes are mass-normalized (``m_n = 1``) with ``W_n(L) > 0``.

    Attributes
    ----------
    link : RotatingLink
    omega : ndarray (N,)
        Natural frequencies from (20)/(21), rad/s.
    regime : ndarray (N,) of int
        1 (eq. 20) or 2 (eq. 21).
    W_tip, Psi_hub : ndarray (N,)
        ``W_n(L)`` and ``Psi_n(0)``.
    G2, G2_star : ndarray (N,)
        Coefficients (12) and (13) for the hub torque input (``i = 2``).
    """

    link: RotatingLink
    omega: np.ndarray
    regime: np.ndarray
    W_tip: np.ndarray
    Psi_hub: np.ndarray
    G2: np.ndarray
    G2_star: np.ndarray
    _shapes: tuple = field(repr=False, default=())

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def J_theta(self) -> float:
        return self.link.J_theta

    @property
    def green_residual(self) -> np.ndarray:
        """``(G*_2n + omega_n^2 G_2n - Psi_n(0)) / Psi_n(0)``: zero by Green's identity."""
        return (self.G2_star + self.omega**2 * self.G2 - self.Psi_hub) / self.Psi_hub

    def shapes(self, z, *, mode: int) -> tuple[np.ndarray, np.ndarray]:
        """Mass-normalized ``(W_n, Psi_n)`` of mode ``mode`` (1-based) at ``z`` (m)."""
        if not 1 <= mode <= self.n_modes:
            raise InputError(f"mode must be between 1 and {self.n_modes} (got {mode!r})",
                             field="mode")
        W, P = mode_shape(link=self.link, omega=float(self.omega[mode - 1]), z=z)[:2]
        return W * self._shapes[mode - 1], P * self._shapes[mode - 1]

    def _n(self, n_modes):
        n = self.n_modes if n_modes is None else int(n_modes)
        if n < 0 or n > self.n_modes:
            raise InputError(f"n_modes must be between 0 and {self.n_modes} (got {n_modes!r})",
                             field="n_modes")
        return n

    def feedthrough(self, *, n_modes: int | None = None, form: str = "paper") -> float:
        """The constant term of the truncated model for ``form`` (see :data:`FORMS`)."""
        n = self._n(n_modes)
        if form == "paper":
            return float(-np.sum(self.G2[:n] * self.W_tip[:n]))
        if form == "modal":
            return 0.0
        if form == "static":
            return float(static_flexibility(link=self.link)
                         - np.sum(self.W_tip[:n] * self.Psi_hub[:n] / self.omega[:n] ** 2))
        raise InputError(f"unknown form {form!r}; expected one of {', '.join(FORMS)}",
                         field="form")

    def _input_gains(self, n, form):
        if form == "paper":
            return self.G2_star[:n] + self.omega[:n] ** 2 * self.G2[:n]
        return self.Psi_hub[:n]

    def transfer(self, s, *, n_modes: int | None = None, form: str = "paper") -> np.ndarray:
        """``G~(s)`` of eq. (25) truncated to ``n_modes``, at complex ``s`` (any shape).

        ``paper``: ``L/(J s^2) + sum W_n(L) (G*_2n - G_2n s^2)/(s^2 + omega_n^2)``.
        """
        n = self._n(n_modes)
        s = np.asarray(s, dtype=complex)
        s2 = s[..., None] ** 2
        L = self.link.length
        if form == "paper":
            terms = self.W_tip[:n] * (self.G2_star[:n] - self.G2[:n] * s2) / (s2 + self.omega[:n] ** 2)
            return L / (self.J_theta * s**2) + terms.sum(axis=-1)
        terms = self.W_tip[:n] * self.Psi_hub[:n] / (s2 + self.omega[:n] ** 2)
        return L / (self.J_theta * s**2) + terms.sum(axis=-1) + self.feedthrough(n_modes=n,
                                                                                 form=form)

    def modal_model(self, *, n_modes: int = 4, form: str = "paper"):
        """The truncated (25) as a :class:`flexdyn.analysis.modal_model.ModalModel`.

        Rigid part ``L/(J s^2)``, modes ``W_n(L) beta_n / (s^2 + omega_n^2)`` with
        ``beta_n = G*_2n + omega_n^2 G_2n`` (paper) or ``Psi_n(0)`` (modal, static), and the
        constant term of ``form`` as ``D``: input the hub couple ``0:M``, output ``right:w``.
        """
        from flexdyn.analysis.modal_model import ModalModel

        n = self._n(n_modes)
        D = self.feedthrough(n_modes=n, form=form)          # validates form
        w = self.omega[:n]
        P = self.W_tip[:n] * self._input_gains(n, form)
        return ModalModel.from_residues(
            roots=1j * w, residues=(P / (2j * w))[:, None, None], inputs=("0:M",),
            outputs=("right:w",), rigid=(np.array([[self.link.length / self.J_theta]]),
                                         np.zeros((1, 1))),
            D=np.array([[D]]), undamped=True, rigid_body_modes=1,
            next_root=float(self.omega[n]) if n < self.n_modes else float("inf"),
            model_name=self.link.name, static_correction=form == "static",
            source=f"Macchelli & Melchiorri eq. (25), form {form!r}")

    def zeros(self, *, n_modes: int = 4, form: str = "paper") -> np.ndarray:
        """Transmission zeros of the truncated model, computed in ``lambda = s^2``
        (:meth:`flexdyn.analysis.modal_model.ModalModel.zeros`): real ``lambda < 0`` give
        zero pairs exactly on the imaginary axis."""
        return self.modal_model(n_modes=n_modes, form=form).zeros()


def link_modes(*, link: RotatingLink, n_modes: int = 4) -> "LinkModes":
    """Frequencies, mass-normalized modes and coefficients (12), (13) of the first modes.

    The integrals (12), (13) use composite 16-point Gauss-Legendre quadrature with
    panels shorter than a quarter wavelength (errors at rounding level).

    Examples
    --------
    >>> from flexdyn.feedforward.link import RotatingLink
    >>> link = RotatingLink.from_section(length=1.0, E=200e6, G=75e6, density=7800.0,
    ...                                  width=0.01, height=0.01, shear_coefficient=0.85)
    >>> m = link_modes(link=link, n_modes=2)
    >>> [round(float(w), 6) for w in m.omega]
    [7.125188, 23.076497]
    """
    omega = modal_frequencies(link=link, count=n_modes)
    rA, rI = link.mass_per_length, link.rotary_inertia_per_length
    hp = huang_parameters(link=link, omega=omega)
    W_tip, Psi_hub, G2, G2s, shapes = [], [], [], [], []
    for w in omega:
        z, wq = _quadrature(link, w)
        W, P, dW, dP = mode_shape(link=link, omega=w, z=z)
        m = float(wq @ (rA * W**2 + rI * P**2))
        Wl, P0 = mode_shape(link=link, omega=w, z=np.array([link.length, 0.0]))[:2]
        scale = 1.0 / math.sqrt(m)
        if Wl[0] < 0:
            scale = -scale
        W, P = W * scale, P * scale
        g, dg, ddg = shape_function(link=link, z=z)
        zero = np.zeros_like(z)
        Gi, Gis = forcing_coefficients(link=link, W=W, Psi=P, weights=wq,
                                       g_w=(zero, zero, zero), g_psi=(g, dg, ddg))
        G2.append(Gi)
        G2s.append(Gis)
        W_tip.append(float(Wl[0] * scale))
        Psi_hub.append(float(P0[1] * scale))
        shapes.append(scale)
    return LinkModes(link=link, omega=omega, regime=hp.regime.astype(int),
                      W_tip=np.array(W_tip), Psi_hub=np.array(Psi_hub), G2=np.array(G2),
                      G2_star=np.array(G2s), _shapes=tuple(shapes))
