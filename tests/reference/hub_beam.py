"""Closed form of the symmetric families of a hub with identical radial appendages (tests only).

The structure: a hub node of zero radius with mass ``M`` and rotary inertia ``J`` carrying
``n`` identical Euler-Bernoulli appendages (``L, EI, EA, rhoA``) at equal angles
``360/n`` degrees (``n >= 2``), each clamped to the hub at its root and free at its tip --
``tri_spacecraft`` of :mod:`graph_cases` is ``n = 3``. Written from the field equations,
sharing nothing with flexdyn.

Rotational family
-----------------
Look for the modes in which the hub turns by ``phi`` and does not translate, every
appendage bending alike in its own axes: ``w_k(x) = w(x)`` (``x`` from the root, ``w`` along
the appendage's local z, the axis turned +90 degrees from its x), no axial motion.

* Root kinematics (zero radius, rigid joint): ``w(0) = 0``, ``w'(0) = phi``.
* Hub translation: appendage ``k`` pushes the hub with its root shear along its own local
  z, ``e_z,k`` at ``theta_k + 90`` degrees. All shears are equal and the ``e_z,k`` of equally
  spaced appendages add up to zero: the hub's translation equations hold with zero hub
  translation for any ``M``; the axial forces are zero (no axial motion).
* Hub rotation: by virtual work the moment the hub applies to an appendage at its root is
  ``-EI w''(0)`` (the generalised force conjugate to ``w'(0)`` in
  ``int EI w'' v'' dx = [EI w'' v' - EI w''' v]_0^L + int EI w'''' v dx``), so the hub
  feels ``+EI w''(0)`` from each: ``-omega^2 J phi = n EI w''(0)``, i.e. for ONE appendage
  ``EI w''(0) = -omega^2 (J/n) w'(0)``: a beam pinned (``w = 0``) at the root, restrained
  there by the rotary inertia ``J/n``, free at the tip (``w''(L) = w'''(L) = 0``).

With ``beta^4 = rhoA omega^2 / EI``, ``lambda = beta L``, ``xi = x / L``,
``w = A cos(lambda xi) + B sin(lambda xi) + C cosh(lambda xi) + D sinh(lambda xi)`` and
``mu = J / (n rhoA L^3)`` (so that ``omega^2 (J/n) / EI * L = mu lambda^4``), the four
conditions, each divided by a power of ``lambda``, are::

    w(0) = 0                          [ 1,          0,           1,          0         ]
    (w'' + mu lambda^4 w')(0) = 0     [-1,          mu lambda^3, 1,          mu lambda^3]
    w''(1) = 0                        [-cos,       -sin,         cosh,       sinh      ]
    w'''(1) = 0                       [ sin,       -cos,         sinh,       cosh      ]

(functions of ``lambda``), whose determinant is
``2 [mu lambda^3 (1 + cos lambda cosh lambda) + sin lambda cosh lambda - cos lambda sinh lambda]``.
The frequency equation is therefore::

    mu lambda^3 (1 + cos(lambda) cosh(lambda)) + sin(lambda) cosh(lambda) - cos(lambda) sinh(lambda) = 0,
    omega = lambda^2 sqrt(EI / (rhoA L^4)).

Limits: ``mu = 0`` gives the pinned-free beam ``tan lambda = tanh lambda``; ``mu -> inf``
the clamped-free beam ``1 + cos cosh = 0``. ``omega = 0`` (``lambda = 0``, the factor
``lambda^7`` dropped above) is the rigid rotation of the whole free structure, not listed.
:func:`determinant4` evaluates the 4x4 determinant itself, for a check of the reduction.

Axial family
------------
The appendages stretching alike (``u_k(x) = u(x)``, no bending) also leave the hub at rest:
the axial root forces are equal and the ``e_x,k`` add up to zero. Each is a clamped-free rod:
``omega = (2j - 1) pi / (2 L) sqrt(EA / rhoA)``.

Both families are singly degenerate in the n-fold symmetric spectrum; the modes in which
the hub translates come in pairs (double roots) and are not given here.
"""

from __future__ import annotations

import functools

import mpmath as mp

DPS = 40


def frequency_function(lam, mu):
    """``mu lam^3 (1 + cos cosh) + sin cosh - cos sinh``, divided by ``cosh lam`` (same roots)."""
    lam, mu = mp.mpf(lam), mp.mpf(mu)
    c, s, t, sech = mp.cos(lam), mp.sin(lam), mp.tanh(lam), mp.sech(lam)
    return mu * lam**3 * (sech + c) + s - c * t


def determinant4(lam, mu):
    """The 4x4 determinant of the four boundary conditions (see the module docstring)."""
    lam, mu = mp.mpf(lam), mp.mpf(mu)
    c, s, C, S = mp.cos(lam), mp.sin(lam), mp.cosh(lam), mp.sinh(lam)
    m3 = mu * lam**3
    return mp.det(mp.matrix([[1, 0, 1, 0], [-1, m3, 1, m3], [-c, -s, C, S], [s, -c, S, C]]))


@functools.lru_cache(maxsize=None)
def _lambdas(mu_key, n, dps):
    with mp.workdps(dps):
        mu = mp.mpf(mu_key)
        roots = []
        step = mp.mpf(1) / 50           # roots are about pi apart: a fine sign scan
        def g(x):                       # same roots, O(1) for any mu
            return frequency_function(x, mu) / (1 + mu * x**3)

        a = step
        fa = g(a)
        while len(roots) < n:
            b = a + step
            fb = g(b)
            if fa == 0:
                roots.append(a)
            elif fa * fb < 0:
                lo, hi = a, b
                for _ in range(400):       # bisection: certain, and fast enough here
                    m = (lo + hi) / 2
                    if g(m) * fa > 0:
                        lo = m
                    else:
                        hi = m
                    if hi - lo < mp.mpf(10) ** (-dps - 2) * hi:
                        break
                roots.append((lo + hi) / 2)
            a, fa = b, fb
        return tuple(roots[:n])


def rotational_lambdas(mu, n=6, dps=DPS):
    """The lowest ``n`` positive roots ``lambda = beta L`` of the rotational-family equation."""
    with mp.workdps(dps + 10):
        key = mp.nstr(mp.mpf(mu), dps + 5)
    return list(_lambdas(key, n, dps))


def rotational_family(J, L, EI, rhoA, n_arms=3, n=6, dps=DPS):
    """Lowest ``n`` elastic frequencies (rad/s, mpf) in which the hub turns and stays in place."""
    with mp.workdps(dps):
        L, EI, rhoA, J = (mp.mpf(v) for v in (L, EI, rhoA, J))
        mu = J / (n_arms * rhoA * L**3)
        return [lam**2 * mp.sqrt(EI / (rhoA * L**4)) for lam in rotational_lambdas(mu, n, dps)]


def axial_family(L, EA, rhoA, n=3, dps=DPS):
    """Lowest ``n`` frequencies (rad/s, mpf) of the appendages stretching alike (hub at rest)."""
    with mp.workdps(dps):
        L, EA, rhoA = (mp.mpf(v) for v in (L, EA, rhoA))
        return [(2 * j - 1) * mp.pi / (2 * L) * mp.sqrt(EA / rhoA) for j in range(1, n + 1)]


def spacecraft_families(hub, n=6, dps=DPS):
    """``{"rotational": [...], "axial": [...]}`` for a dict like ``graph_cases.TRI_SPACECRAFT_HUB``.

    Only frequencies up to the ``n``-th rotational one are returned in the axial list.
    """
    rot = rotational_family(hub["J"], hub["L"], hub["EI"], hub["rhoA"], hub["n_arms"], n, dps)
    ax = [w for w in axial_family(hub["L"], hub["EA"], hub["rhoA"], n, dps) if w <= rot[-1]]
    return {"rotational": rot, "axial": ax}
