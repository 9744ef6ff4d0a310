"""Planar serial chains with revolute joints as Lagrangian systems (Gans 2015, §3.4, §11.2).

Link ``i`` (1…N) has absolute angle :math:`\\theta_i`, length :math:`l_i`, mass :math:`m_i`,
centre of mass at the fraction :math:`c_i` of its length and moment of inertia :math:`I_i`
about its centre of mass. Joint positions :math:`p_i = p_{i-1} + l_i d(\\theta_i)` with
:math:`d(\\theta) = (\\cos\\theta, \\sin\\theta)` for angles from the horizontal (robot arms,
Gans Eq. 11.31) or :math:`(\\sin\\theta, -\\cos\\theta)` for angles from the downward vertical
(pendulums). :math:`T = \\sum \\tfrac12 m_i|\\dot r_{ci}|^2 + \\tfrac12 I_i\\dot\\theta_i^2`,
:math:`V = \\sum m_i g\\, z_{ci}` (Eq. 11.30). Joint ``i`` carries the torque
:math:`\\tau_i` of link ``i−1`` on link ``i`` (ground = link 0), so
:math:`\\dot W = \\sum_i \\tau_i(\\dot\\theta_i - \\dot\\theta_{i-1})` (the book's
:math:`\\tau_{01} - \\tau_{12}` etc. in Eq. 11.33).
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

from flexdyn.errors import InputError
from flexdyn.lumped.lagrangian import LagrangianSystem, derive_equations, dynamicsymbols

__all__ = ["planar_chain"]


def _values(name, values, n):
    if values is None:
        return None
    vals = list(values)
    if len(vals) != n:
        raise InputError(f"needs {n} values (one per link), got {len(vals)}",
                         item="planar chain", field=name)
    return [sp.sympify(v) for v in vals]


def planar_chain(*, masses: Sequence, lengths: Sequence, g=9.81, com: Sequence | None = None,
                 inertias: Sequence | None = None, reference: str = "horizontal",
                 actuated: Sequence[int] | None = None, names: str = "theta",
                 damping: Sequence | None = None) -> LagrangianSystem:
    """A planar N-link chain with revolute joints.

    Parameters
    ----------
    masses, lengths : sequence (numbers or sympy symbols), length N
    g : number or symbol
        Gravity (acting along −z).
    com : sequence, optional
        Centre-of-mass fractions along each link (0.5: uniform rods, the default;
        1.0 with zero inertia: point-mass pendulum bobs).
    inertias : sequence, optional
        Moments of inertia about the centres of mass (default uniform rods,
        :math:`m l^2/12`, when ``com`` is omitted; zero otherwise).
    reference : {"horizontal", "down"}
        Angles measured counter-clockwise from the horizontal, or from the downward
        vertical (pendulums; θ = 0 hanging).
    actuated : sequence of int, optional
        Joints (0-based) with torque inputs ``tau1 …``; all joints by default, ``()`` for
        none.
    damping : sequence, optional
        Viscous joint damping :math:`F = \\sum \\tfrac12 c_i(\\dot\\theta_i-\\dot\\theta_{i-1})^2`.

    Returns
    -------
    LagrangianSystem
    """
    m = _values("masses", masses, len(list(masses)))
    n = len(m)
    if n == 0:
        raise InputError("needs at least one link", item="planar chain", field="masses")
    ln = _values("lengths", lengths, n)
    if com is None:
        c = [sp.Rational(1, 2)] * n
        inertia = [m[i] * ln[i] ** 2 / 12 for i in range(n)] if inertias is None else \
            _values("inertias", inertias, n)
    else:
        c = _values("com", com, n)
        inertia = [sp.Integer(0)] * n if inertias is None else _values("inertias", inertias, n)
    if reference not in ("horizontal", "down"):
        raise InputError("expected 'horizontal' or 'down'", item="planar chain",
                         field="reference")
    th = list(dynamicsymbols(f"{names}1:{n + 1}"))
    t = dynamicsymbols._t
    if reference == "horizontal":
        def d(a):
            return sp.cos(a), sp.sin(a)
    else:
        def d(a):
            return sp.sin(a), -sp.cos(a)
    gg = sp.sympify(g)
    px, pz = sp.Integer(0), sp.Integer(0)
    T = sp.Integer(0)
    V = sp.Integer(0)
    for i in range(n):
        dx, dz = d(th[i])
        cx, cz = px + c[i] * ln[i] * dx, pz + c[i] * ln[i] * dz
        T += m[i] * (cx.diff(t) ** 2 + cz.diff(t) ** 2) / 2 + inertia[i] * th[i].diff(t) ** 2 / 2
        V += m[i] * gg * cz
        px, pz = px + ln[i] * dx, pz + ln[i] * dz
    rel = [th[0].diff(t)] + [th[i].diff(t) - th[i - 1].diff(t) for i in range(1, n)]
    joints = list(range(n)) if actuated is None else list(actuated)
    for j in joints:
        if not 0 <= j < n:
            raise InputError(f"joint index {j} out of range 0..{n - 1}", item="planar chain",
                             field="actuated")
    taus = [sp.Symbol(f"tau{j + 1}") for j in joints]
    W = sum((tau * rel[j] for tau, j in zip(taus, joints)), sp.Integer(0))
    F = sp.Integer(0)
    if damping is not None:
        cd = _values("damping", damping, n)
        F = sum((cd[i] * rel[i] ** 2 / 2 for i in range(n)), sp.Integer(0))
    T = sp.expand(sp.trigsimp(sp.expand(T)))
    return derive_equations(T=T, V=V, F=F, work_rate=W, coordinates=th, inputs=taus,
                            name=f"planar {n}-link chain")
