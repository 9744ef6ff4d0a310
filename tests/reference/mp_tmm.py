"""Independent high-precision reference: classical transfer matrices in mpmath.

Written for the tests only, deliberately different from flexdyn's method: the
state ``z = [w, psi, M, V]`` is carried as a linear function of the unknown
boundary values and of the unknown jumps at pins (slope jump) and supports
(reaction), ``z = Z c``. Each release adds one unknown and one condition
(``M = 0`` at a pin, ``w = 0`` at a support); the right boundary adds two
conditions. The frequency determinant is the determinant of the condition matrix
-- an entire function of omega (no poles), evaluated with 60+ significant digits
so that the product of transfer matrices keeps its accuracy at high modes.

Conventions are those of flexdyn (see ``flexdyn.tmm``), built from the field
equations, not from flexdyn's code.
"""

from __future__ import annotations

import mpmath as mp

from flexdyn.model import elements as E

DPS = 60


def _member_T(el, w2):
    """exp(A L) for  w' = psi + V/kGA, psi' = M/EI, M' = -rhoI w2 psi - V, V' = -rhoA w2 w."""
    EI = mp.mpf(el.EI)
    kGA = mp.mpf(getattr(el, "kGA", mp.inf))
    rhoA = mp.mpf(el.mass_per_length)
    rhoI = mp.mpf(getattr(el, "rotary_inertia_per_length", 0.0))
    A = mp.matrix(4, 4)
    A[0, 1] = 1
    A[0, 3] = 0 if kGA == mp.inf else 1 / kGA
    A[1, 2] = 1 / EI
    A[2, 1] = -rhoI * w2
    A[2, 3] = -1
    A[3, 0] = -rhoA * w2
    return mp.expm(A * mp.mpf(el.length))


def _eb_T(el, w2):
    """EB: A^4 = beta^4 I, so exp(A L) = c0 I + c1 A + c2 A^2 + c3 A^3 (Krylov functions)."""
    EI, rhoA, L = mp.mpf(el.EI), mp.mpf(el.mass_per_length), mp.mpf(el.length)
    A = mp.matrix(4, 4)
    A[0, 1] = 1
    A[1, 2] = 1 / EI
    A[2, 3] = -1
    A[3, 0] = -rhoA * w2
    if w2 == 0:
        return mp.eye(4) + A * L + A * A * L**2 / 2 + A * A * A * L**3 / 6
    beta = (rhoA * w2 / EI) ** mp.mpf(0.25)
    x = beta * L
    C, c, S, s = mp.cosh(x), mp.cos(x), mp.sinh(x), mp.sin(x)
    c0 = (C + c) / 2
    c1 = (S + s) / (2 * beta)
    c2 = (C - c) / (2 * beta**2)
    c3 = (S - s) / (2 * beta**3)
    A2 = A * A
    return c0 * mp.eye(4) + c1 * A + c2 * A2 + c3 * A2 * A


def _point_T(P):
    T = mp.eye(4)
    T[3, 0], T[3, 1] = P[0][0], P[0][1]
    T[2, 0], T[2, 1] = P[1][0], P[1][1]
    return T


def _transfer(el, w2):
    if isinstance(el, E.Beam):
        return _eb_T(el, w2)
    if isinstance(el, E.TimoshenkoBeam):
        return _member_T(el, w2)
    if isinstance(el, E.PointMass):
        return _point_T([[-mp.mpf(el.mass) * w2, 0], [0, -mp.mpf(el.inertia) * w2]])
    if isinstance(el, E.GroundSpring):
        return _point_T([[mp.mpf(el.k), 0], [0, mp.mpf(el.k_rot)]])
    if isinstance(el, E.Hinge):
        T = mp.eye(4)
        T[1, 2] = 1 / mp.mpf(el.k_rot)
        return T
    if isinstance(el, E.RigidBody):
        m, c, J, l = (mp.mpf(el.mass), mp.mpf(el.cg), mp.mpf(el.inertia_cg), mp.mpf(el.length))
        # u_b = R u_a, [V, M]_b = R^-T ([V, M]_a - w2 Mrb u_a)
        Mrb = [[m, m * c], [m * c, m * c * c + J]]
        T = mp.matrix(4, 4)
        T[0, 0], T[0, 1], T[1, 1] = 1, l, 1
        F = [[-w2 * Mrb[0][0], -w2 * Mrb[0][1]], [-w2 * Mrb[1][0], -w2 * Mrb[1][1]]]
        # R^-T = [[1, 0], [-l, 1]] acting on (V, M)
        V_row = [F[0][0], F[0][1]]
        M_row = [F[1][0] - l * F[0][0], F[1][1] - l * F[0][1]]
        T[3, 0], T[3, 1], T[3, 3], T[3, 2] = V_row[0], V_row[1], 1, 0
        T[2, 0], T[2, 1], T[2, 3], T[2, 2] = M_row[0], M_row[1], -l, 1
        return T
    raise TypeError(el)


_LEFT_FREE = {"clamped": (2, 3), "free": (0, 1), "pinned": (1, 3), "sliding": (0, 2)}
_ZERO = {"clamped": (0, 1), "free": (2, 3), "pinned": (0, 2), "sliding": (1, 3)}


def _digits(chain, omega):
    """Working digits: the product of transfer matrices grows like exp(total phase)."""
    phase = 0.0
    for el in chain.elements:
        if isinstance(el, (E.Beam, E.TimoshenkoBeam)):
            phase += el.length * (el.mass_per_length * float(omega) ** 2 / el.EI) ** 0.25
            kga = getattr(el, "kGA", None)
            if kga:
                phase += el.length * float(omega) * (el.mass_per_length / kga) ** 0.5
    return max(DPS, 40 + int(0.45 * phase))


def determinant(chain, omega):
    """Frequency determinant at ``omega`` (entire in omega; mpmath number)."""
    with mp.workdps(_digits(chain, omega)):
        w2 = mp.mpf(omega) ** 2
        free = _LEFT_FREE[chain.left]
        Z = mp.matrix(4, 2)
        Z[free[0], 0] = 1
        Z[free[1], 1] = 1
        rows = []
        for el in chain.elements:
            if isinstance(el, E.Pin):
                rows.append([Z[2, j] for j in range(Z.cols)])          # M = 0
                Zn = mp.matrix(4, Z.cols + 1)
                for i in range(4):
                    for j in range(Z.cols):
                        Zn[i, j] = Z[i, j]
                Zn[1, Z.cols] = 1                                        # slope jump
                Z = Zn
                continue
            if isinstance(el, E.Support):
                rows.append([Z[0, j] for j in range(Z.cols)])          # w = 0
                Zn = mp.matrix(4, Z.cols + 1)
                for i in range(4):
                    for j in range(Z.cols):
                        Zn[i, j] = Z[i, j]
                Zn[3, Z.cols] = 1                                        # reaction
                Z = Zn
                continue
            Z = _transfer(el, w2) * Z
        for i in _ZERO[chain.right]:
            rows.append([Z[i, j] for j in range(Z.cols)])
        n = Z.cols
        # rows from before a new unknown was added have implicit zeros there
        M = mp.matrix(n, n)
        for r, row in enumerate(rows):
            for j, v in enumerate(row):
                M[r, j] = v
        return mp.det(M)


def brackets_root(chain, omega, *, rel):
    """True if the determinant changes sign across ``omega (1 -+ rel)``."""
    with mp.workdps(_digits(chain, omega)):
        a = mp.mpf(omega) * (1 - mp.mpf(rel))
        b = mp.mpf(omega) * (1 + mp.mpf(rel))
        return mp.sign(determinant(chain, a)) != mp.sign(determinant(chain, b))


def refine_root(chain, omega_guess, *, rel=1e-10):
    """Root of the determinant near ``omega_guess`` (bisection on sign, then secant)."""
    with mp.workdps(DPS):
        a = mp.mpf(omega_guess) * (1 - mp.mpf(rel))
        b = mp.mpf(omega_guess) * (1 + mp.mpf(rel))
        fa, fb = determinant(chain, a), determinant(chain, b)
        if mp.sign(fa) == mp.sign(fb):
            return None
        for _ in range(200):
            m = (a + b) / 2
            fm = determinant(chain, m)
            if mp.sign(fm) == mp.sign(fa):
                a, fa = m, fm
            else:
                b, fb = m, fm
            if (b - a) / b < mp.mpf(10) ** (-25):
                break
        return (a + b) / 2


def sign(chain, omega):
    return int(mp.sign(determinant(chain, omega)))


# ----------------------------------------------------------------- complex s (damped)
def _s_member_T(el, s):
    f = 1 + mp.mpf(getattr(el, "kelvin_voigt", 0.0)) * s
    EI = mp.mpf(el.EI) * f
    q = mp.mpf(el.mass_per_length) * s * s + mp.mpf(getattr(el, "damping_per_length", 0.0)) * s
    A = mp.matrix(4, 4)
    A[0, 1] = 1
    A[1, 2] = 1 / EI
    A[2, 3] = -1
    A[3, 0] = q
    if isinstance(el, E.TimoshenkoBeam):
        A[0, 3] = 1 / (mp.mpf(el.kGA) * f)
        A[2, 1] = mp.mpf(el.rotary_inertia_per_length) * s * s
        return mp.expm(A * mp.mpf(el.length))
    beta = (-q / EI) ** mp.mpf(0.25)
    x = beta * mp.mpf(el.length)
    C, c, S, sn = mp.cosh(x), mp.cos(x), mp.sinh(x), mp.sin(x)
    A2 = A * A
    return ((C + c) / 2) * mp.eye(4) + ((S + sn) / (2 * beta)) * A + \
        ((C - c) / (2 * beta**2)) * A2 + ((S - sn) / (2 * beta**3)) * A2 * A


def _impedance(joint, s):
    N, D = joint.impedance_polys()
    return mp.polyval([mp.mpf(float(v)) for v in N], s) / mp.polyval([mp.mpf(float(v)) for v in D], s)


def _s_transfer(el, s):
    from flexdyn.model.joints import Joint

    if isinstance(el, (E.Beam, E.TimoshenkoBeam)):
        return _s_member_T(el, s)
    if isinstance(el, E.PointMass):
        return _point_T([[mp.mpf(el.mass) * s * s, 0], [0, mp.mpf(el.inertia) * s * s]])
    if isinstance(el, E.GroundSpring):
        return _point_T([[mp.mpf(el.k) + mp.mpf(el.c) * s, 0],
                         [0, mp.mpf(el.k_rot) + mp.mpf(el.c_rot) * s]])
    if isinstance(el, E.Hinge):
        T = mp.eye(4)
        T[1, 2] = 1 / mp.mpf(el.k_rot)
        return T
    if isinstance(el, Joint):
        Z = _impedance(el, s)
        if el.to == "ground":
            return _point_T([[0, 0], [0, Z]])
        T = mp.eye(4)
        T[1, 2] = 1 / Z
        return T
    if isinstance(el, E.RigidBody):
        return _transfer(el, -s * s)
    raise TypeError(el)


def determinant_s(chain, s, dps=50, entire=False):
    """Frequency determinant at complex ``s`` (damped and controlled chains).

    With ``entire`` it is multiplied by the denominators of the joints' entries (``D_Z``
    of base joints, whose ``Z`` appears; ``N_Z`` of elbow joints, whose ``1/Z`` appears)
    so that it has no poles and its winding number counts eigenvalues.
    """
    from flexdyn.model.joints import Joint

    factor = 1
    with mp.workdps(dps):
        s = mp.mpc(s)
        free = _LEFT_FREE[chain.left]
        Z = mp.matrix(4, 2)
        Z[free[0], 0] = 1
        Z[free[1], 1] = 1
        rows = []
        for el in chain.elements:
            if isinstance(el, (E.Pin, E.Support)):
                rows.append([Z[2 if isinstance(el, E.Pin) else 0, j] for j in range(Z.cols)])
                Zn = mp.matrix(4, Z.cols + 1)
                for i in range(4):
                    for j in range(Z.cols):
                        Zn[i, j] = Z[i, j]
                Zn[1 if isinstance(el, E.Pin) else 3, Z.cols] = 1
                Z = Zn
                continue
            Z = _s_transfer(el, s) * Z
            if entire and isinstance(el, Joint):
                N, D = el.impedance_polys()
                poly = D if el.to == "ground" else N
                factor *= mp.polyval([mp.mpf(float(v)) for v in poly], s)
        for i in _ZERO[chain.right]:
            rows.append([Z[i, j] for j in range(Z.cols)])
        n = Z.cols
        M = mp.matrix(n, n)
        for r, row in enumerate(rows):
            for j, v in enumerate(row):
                M[r, j] = v
        return mp.det(M) * factor


def complex_root(chain, guess, dps=50):
    """Root of the complex determinant near ``guess`` (mpmath secant), as a Python complex."""
    with mp.workdps(dps):
        g = mp.mpc(guess)
        r = mp.findroot(lambda z: determinant_s(chain, z, dps), (g, g * (1 + mp.mpf(10) ** -7)),
                        solver="secant", tol=mp.mpf(10) ** (-30))
        return complex(r)
